// The result files of `soilprobe fem` (docs/fem-demo.md), written atomically with
// provenance by rank 0:
//   biaxial.csv       the schema's biaxial columns (common/response_schema.hpp), then the
//                     FE extras: newton_iterations, max_shear_strain,
//                     min_acoustic_det_normalized, sigma_zz_Pa;
//   summary.json      the biaxial summary (common/biaxial_summary.hpp) plus the run's
//                     size and timing;
//   convergence.json  every attempted increment with its Newton residual history.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/provenance.hpp"
#include "common/result_files.hpp"
#include "fem_demo/biaxial_problem.hpp"

namespace soilprobe::fem {

/// The biaxial.csv table of a run: one row per recorded state, schema columns first.
CsvTable biaxial_csv_table(const BiaxialResult& result);

/// The convergence history as JSON: [{increment, axial_strain, d_axial_strain, converged,
/// cutback_reason, seconds, iterations: [{iteration, residual_norm, relative, alpha}]}].
nlohmann::json convergence_json(const BiaxialResult& result);

/// Mean Newton iterations per converged increment and mean seconds per attempt.
struct RunStatistics {
  double newton_iterations_per_increment = 0;
  double seconds_per_increment = 0;
  int converged_increments = 0;
  int cutbacks = 0;
};
RunStatistics run_statistics(const BiaxialResult& result);

/// Writes biaxial.csv, summary.json and convergence.json into `out`.
void write_biaxial_outputs(const std::filesystem::path& out, const BiaxialResult& result,
                           const std::string& material_name, double lateral_pressure,
                           const Provenance& provenance);

}  // namespace soilprobe::fem

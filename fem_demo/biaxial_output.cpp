#include "fem_demo/biaxial_output.hpp"

#include "common/biaxial_summary.hpp"
#include "common/error.hpp"
#include "common/response_schema.hpp"

namespace soilprobe::fem {

namespace extra {
inline constexpr const char* newton_iterations = "newton_iterations";
inline constexpr const char* max_shear_strain = "max_shear_strain";
inline constexpr const char* min_acoustic_det = "min_acoustic_det_normalized";
inline constexpr const char* sigma_zz = "sigma_zz_Pa";
}  // namespace extra

CsvTable biaxial_csv_table(const BiaxialResult& result) {
  std::vector<std::string> columns = schema::biaxial_columns();
  for (const char* c : {extra::newton_iterations, extra::max_shear_strain,
                        extra::min_acoustic_det, extra::sigma_zz})
    columns.emplace_back(c);
  CsvTable table(columns);
  for (const BiaxialState& s : result.states) {
    schema::BiaxialRow row;
    row.axial_strain = -s.eps_yy;
    row.lateral_strain = -s.eps_xx;
    row.sigma_a_Pa = -s.sigma_yy;
    row.sigma_l_Pa = -s.sigma_xx;
    row.void_ratio = s.void_ratio;
    std::vector<double> values = row.values();
    values.push_back(s.newton_iterations);
    values.push_back(s.max_shear_strain);
    values.push_back(s.min_acoustic_det);
    values.push_back(s.sigma_zz);
    table.add_row(values);
  }
  return table;
}

nlohmann::json convergence_json(const BiaxialResult& result) {
  nlohmann::json increments = nlohmann::json::array();
  for (const IncrementLog& inc : result.increments) {
    nlohmann::json its = nlohmann::json::array();
    for (const NewtonIteration& it : inc.iterations)
      its.push_back({{"iteration", it.iteration},
                     {"residual_norm", it.residual_norm},
                     {"relative", it.relative},
                     {"alpha", it.line_search_alpha}});
    increments.push_back({{"increment", inc.increment},
                          {"axial_strain", inc.axial_strain},
                          {"d_axial_strain", inc.d_axial_strain},
                          {"converged", inc.converged},
                          {"cutback_reason", inc.cutback_reason},
                          {"seconds", inc.seconds},
                          {"iterations", its}});
  }
  return increments;
}

RunStatistics run_statistics(const BiaxialResult& result) {
  RunStatistics s;
  double iterations = 0, seconds = 0;
  for (const IncrementLog& inc : result.increments) {
    seconds += inc.seconds;
    if (inc.converged) {
      ++s.converged_increments;
      iterations += static_cast<double>(inc.iterations.size()) - 1.0;
    } else {
      ++s.cutbacks;
    }
  }
  if (s.converged_increments > 0) {
    s.newton_iterations_per_increment = iterations / s.converged_increments;
    s.seconds_per_increment = seconds / s.converged_increments;
  }
  return s;
}

void write_biaxial_outputs(const std::filesystem::path& out, const BiaxialResult& result,
                           const std::string& material_name, double lateral_pressure,
                           const Provenance& provenance) {
  const CsvTable table = biaxial_csv_table(result);
  table.write(out / schema::kBiaxialCsv, provenance);

  nlohmann::json summary = nlohmann::json::object();
  if (table.rows() >= 4) {
    try {
      summary = summarize_biaxial(table, (out / schema::kBiaxialCsv).string()).to_json();
    } catch (const ComputationError& e) {
      // A curve without a finite summary (e.g. a purely elastic law has no peak) is still
      // a result: say why the summary is missing instead of losing the run.
      summary["summary_error"] = e.what();
    }
  }
  const RunStatistics stats = run_statistics(result);
  summary[schema::key::program] = "biaxial";
  summary[schema::key::material] = material_name;
  summary[schema::key::lateral_Pa] = lateral_pressure;
  summary["fem"] = {{"cells", result.n_cells},
                    {"dofs", result.n_dofs},
                    {"mpi_ranks", result.mpi_ranks},
                    {"seconds", result.seconds},
                    {"assembly_seconds", result.assembly_seconds},
                    {"solve_seconds", result.solve_seconds},
                    {"assemblies", result.assemblies},
                    {"solves", result.solves},
                    {"completed", result.completed},
                    {"ended_at_limit_point", result.ended_at_limit_point},
                    {"stop_reason", result.stop_reason},
                    {"converged_increments", stats.converged_increments},
                    {"cutbacks", stats.cutbacks},
                    {"newton_iterations_per_increment", stats.newton_iterations_per_increment},
                    {"seconds_per_increment", stats.seconds_per_increment}};
  write_json_result(out / schema::kSummaryJson, summary, provenance);
  write_json_result(out / "convergence.json", {{"increments", convergence_json(result)}},
                    provenance);
}

}  // namespace soilprobe::fem

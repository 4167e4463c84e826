// The summary of a biaxial test (paper "Simulation results"; docs/point-driver.md): friction
// angle, dilatancy angle, initial Poisson ratio and peak stress ratio, computed the same way
// from any biaxial table (DEM, point driver, FE), so that the numbers are comparable.
//
// Definitions (2D, compression-positive measures of conventions.hpp):
//  * peak stress ratio (q/p)_peak = max over the rows of q/p;
//  * friction angle: sin(phi) = (q/p)_peak, the 2D Mohr–Coulomb relation
//    (sigma_1 - sigma_2)/(sigma_1 + sigma_2) = sin(phi);
//  * dilatancy angle: sin(psi) = max over the curve of (-de/dgamma), the maximum dilatant
//    rate (e compaction-positive, so dilation is de < 0 while gamma grows); a test that
//    never dilates gives psi <= 0, from its least contractant rate;
//  * initial Poisson ratio: nu = -d(lateral_strain)/d(axial_strain) from the initial slope
//    (the paper: "from the initial slope of the curve of volumetric strains versus axial
//    strain", de/d(axial) = 1 - nu). This is the in-plane 2D ratio the DEM measures. For a
//    plane-strain continuum with 3D Poisson ratio nu3, it equals nu3/(1 - nu3); the summary
//    also reports nu3 = nu/(1 + nu) as poisson_initial_plane_strain;
//  * initial Young modulus (2D): d sigma_a / d(axial_strain) from the initial slope.
// Derivatives are least-squares slopes over windows of rows (noise-robust for DEM data).
#pragma once

#include <nlohmann/json.hpp>

#include "common/response_schema.hpp"
#include "common/result_files.hpp"

namespace soilprobe {

struct BiaxialSummaryOptions {
  /// The initial slopes use the rows with axial_strain <= initial_fraction * (axial strain at
  /// peak), but at least `min_initial_rows` rows (beyond the first).
  double initial_fraction = 0.05;
  int min_initial_rows = 3;
  /// Half-width in rows of the least-squares window for de/dgamma (0: automatic, 2% of rows,
  /// at least 1).
  int rate_half_window = 0;
};

struct BiaxialSummary {
  double peak_q_over_p = 0;
  double peak_p_Pa = 0, peak_q_Pa = 0, axial_strain_at_peak = 0;
  double friction_angle_deg = 0;
  double dilatancy_angle_deg = 0;
  double poisson_initial = 0;
  double poisson_initial_plane_strain = 0;
  double young_initial_Pa = 0;
  /// The summary.json payload under the schema's keys (response_schema.hpp).
  nlohmann::json to_json() const;
};

/// Summarises a table with at least the biaxial columns of response_schema.hpp, rows in
/// loading order, strains from the start of axial loading. Throws InputError naming
/// `where` if columns are missing or fewer than 4 rows are given, and ComputationError if
/// the data give no finite answer (e.g. q/p > 1 outside the arcsine's domain).
BiaxialSummary summarize_biaxial(const CsvTable& table, const std::string& where,
                                 const BiaxialSummaryOptions& options = {});

/// The yield point of one reload curve of Tatsuoka's procedure (loading::YieldProbing):
/// rows of yield.csv of one direction, in reload order, the first at the unloaded state.
/// The incremental compliance of row k is |(de, dgamma)_k - (de, dgamma)_{k-1}| /
/// |(p, q)_k - (p, q)_{k-1}|; the yield point is the start of the first increment whose
/// compliance exceeds `compliance_ratio` times the first increment's.
struct YieldPointEstimate {
  bool found = false;
  std::size_t row = 0;  ///< index into the curve
  double reload_Pa = 0, p_Pa = 0, q_Pa = 0;
};
YieldPointEstimate detect_yield_point(const std::vector<schema::YieldRow>& curve,
                                      double compliance_ratio);

}  // namespace soilprobe

// The quasi-static check (paper "Discrete model": the loading time t0 is long enough when
// halving it changes the response by less than 5 %; docs/dem-experiments.md). Two runs of the same
// experiment, one with t0 and one with t0/2, compared by
//
//     relative change = max_k |d eps_k(t0) - d eps_k(t0/2)| / max_k |d eps_k(t0)|,
//
// d eps = (de, dgamma) of run k (a probe direction, a stair step, a row of a curve): the
// largest deviation measured against the largest response, so that directions with an
// almost vanishing response do not dominate by division by ~0.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "dem/stress_probe.hpp"

namespace soilprobe::dem {

struct QuasiStaticCheck {
  double relative_change = 0.0;
  double threshold = 0.05;
  bool passed = false;
  int compared = 0;
  nlohmann::json to_json() const;
};

/// Compares pairs (de, dgamma) of the t0 run and the t0/2 run, element by element.
QuasiStaticCheck compare_responses(const std::vector<std::pair<double, double>>& full,
                                   const std::vector<std::pair<double, double>>& half,
                                   double threshold = 0.05);

/// The same for two envelopes (RVE strain, or the frame's if `walls`).
QuasiStaticCheck compare_envelopes(const std::vector<ProbeResponse>& full,
                                   const std::vector<ProbeResponse>& half, bool walls,
                                   double threshold = 0.05);

/// The quasi-static check of a biaxial test on what a user reads from it: the friction and
/// dilatancy angles and the initial Poisson ratio of the test at t0 against t0/2 (twice the
/// strain rate), with the curve (e, q/p) compared up to the peak. Passes when the angles
/// move by at most 1 degree, the Poisson ratio by at most 5 % and the curve by at most 5 %.
struct BiaxialQuantities {
  double friction_deg = 0, dilatancy_deg = 0, poisson = 0;
};
struct BiaxialRateCheck {
  double d_friction_deg = 0, d_dilatancy_deg = 0;  ///< t0/2 minus t0
  double poisson_relative = 0;                     ///< (nu(t0/2) - nu(t0)) / |nu(t0)|
  double curve_relative_change = 0;                ///< compare_responses to the peak
  static constexpr double kAngleTolerance = 1.0, kPoissonTolerance = 0.05, kCurveTolerance = 0.05;
  bool passed = false;
  nlohmann::json to_json() const;
};
BiaxialRateCheck compare_biaxial_summaries(const BiaxialQuantities& full, const BiaxialQuantities& half,
                                           double curve_relative_change);

}  // namespace soilprobe::dem

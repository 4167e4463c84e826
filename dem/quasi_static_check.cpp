#include "dem/quasi_static_check.hpp"

#include <cmath>

#include "common/error.hpp"

namespace soilprobe::dem {

nlohmann::json QuasiStaticCheck::to_json() const {
  return {{"relative_change", relative_change},
          {"threshold", threshold},
          {"passed", passed},
          {"compared", compared},
          {"definition", "max_k |d eps_k(t0) - d eps_k(t0/2)| / max_k |d eps_k(t0)|"}};
}

QuasiStaticCheck compare_responses(const std::vector<std::pair<double, double>>& full,
                                   const std::vector<std::pair<double, double>>& half,
                                   double threshold) {
  if (full.size() != half.size() || full.empty())
    throw InputError("quasi-static check: the t0 and t0/2 runs have " + std::to_string(full.size()) +
                     " and " + std::to_string(half.size()) + " responses; need the same number > 0");
  double dev = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < full.size(); ++k) {
    dev = std::max(dev, std::hypot(full[k].first - half[k].first, full[k].second - half[k].second));
    scale = std::max(scale, std::hypot(full[k].first, full[k].second));
  }
  if (!(scale > 0.0))
    throw ComputationError("quasi-static check: every response of the t0 run is zero");
  QuasiStaticCheck q;
  q.relative_change = dev / scale;
  q.threshold = threshold;
  q.passed = q.relative_change < threshold;
  q.compared = static_cast<int>(full.size());
  return q;
}

QuasiStaticCheck compare_envelopes(const std::vector<ProbeResponse>& full,
                                   const std::vector<ProbeResponse>& half, bool walls,
                                   double threshold) {
  auto pairs = [walls](const std::vector<ProbeResponse>& rs) {
    std::vector<std::pair<double, double>> v;
    for (const auto& r : rs) v.emplace_back(walls ? r.de_walls : r.de, walls ? r.dgamma_walls : r.dgamma);
    return v;
  };
  return compare_responses(pairs(full), pairs(half), threshold);
}

}  // namespace soilprobe::dem

namespace soilprobe::dem {

nlohmann::json BiaxialRateCheck::to_json() const {
  return {{"d_friction_angle_deg", d_friction_deg},
          {"d_dilatancy_angle_deg", d_dilatancy_deg},
          {"poisson_relative_change", poisson_relative},
          {"curve_to_peak_relative_change", curve_relative_change},
          {"tolerances",
           {{"angles_deg", kAngleTolerance}, {"poisson_relative", kPoissonTolerance}, {"curve", kCurveTolerance}}},
          {"passed", passed},
          {"definition",
           "the test at t0/2 (twice the strain rate) minus the test at t0; the curve (e, q/p) compared up to "
           "the peak of the t0 test"}};
}

BiaxialRateCheck compare_biaxial_summaries(const BiaxialQuantities& full, const BiaxialQuantities& half,
                                           double curve_relative_change) {
  BiaxialRateCheck c;
  c.d_friction_deg = half.friction_deg - full.friction_deg;
  c.d_dilatancy_deg = half.dilatancy_deg - full.dilatancy_deg;
  c.poisson_relative = (half.poisson - full.poisson) / std::abs(full.poisson);
  c.curve_relative_change = curve_relative_change;
  // NaN anywhere (a Poisson ratio of zero) fails the check.
  c.passed = std::abs(c.d_friction_deg) <= BiaxialRateCheck::kAngleTolerance &&
             std::abs(c.d_dilatancy_deg) <= BiaxialRateCheck::kAngleTolerance &&
             std::abs(c.poisson_relative) <= BiaxialRateCheck::kPoissonTolerance &&
             curve_relative_change <= BiaxialRateCheck::kCurveTolerance;
  return c;
}

}  // namespace soilprobe::dem

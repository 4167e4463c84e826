// Tatsuoka's yield-surface procedure on the DEM (paper "Yield function"; docs/dem-experiments.md;
// loading::YieldProbing of common/loading_program.hpp): load at constant lateral stress to
// the yield point, unload along theta = 225 deg by `unload`, and from that unloaded state
// (cloned) reload in each direction theta by a stress distance `reload_length`.
//
// A reload is cut into `increments` smooth ramps (dem/stress_path_loading.hpp), each
// followed by relaxation, so every point of the curve is an equilibrium state; the curve
// records the demanded (p, q), the distance travelled and the frame strain (de, dgamma)
// from the unloaded state. A reload past what the sample can carry (the relaxation does not
// converge: the sample flows) ends the curve at the last equilibrium point, as the point
// driver ends it where the law fails: that is a result of the probing, not an error.
//
// The yield point of a curve is found as the point driver finds it
// (detect_yield_point of common/biaxial_summary.hpp, the secant-compliance ratio), so that
// `soilprobe drive yield` and `soilprobe yield` fill yield_points.csv alike; the
// slope-change test of calibration/yield_detection.hpp (sharp kink or smooth softening) is
// applied to the same curves by `soilprobe yield` and `soilprobe calibrate --yield`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/biaxial_summary.hpp"
#include "common/loading_program.hpp"
#include "common/response_schema.hpp"
#include "dem/campaign.hpp"
#include "dem/stress_path_loading.hpp"

namespace soilprobe::dem {

struct YieldSettings {
  LoadingSettings loading = [] {
    LoadingSettings s;
    s.alpha4 = 400.0;
    s.relaxation = experiment_equilibrium();
    return s;
  }();
  int increments = 12;  ///< ramps per reload (>= 10 for the slope-change test)
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
};

/// One reload curve. rows[0] is the unloaded state (reload 0, strain 0).
struct ReloadResult {
  double theta_deg = 0.0;
  std::vector<schema::YieldRow> rows;
  bool complete = true;     ///< false: the sample did not reach equilibrium at some point
  std::string stopped_by;   ///< why the curve ended early ("" when complete)
  LoadingRecord cost;
  double seconds = 0.0;
  /// The distance actually reached (the last row's reload_Pa).
  double reached_Pa() const { return rows.back().reload_Pa; }
  /// The yield point by the compliance ratio (detect_yield_point).
  YieldPointEstimate yield_point(double compliance_ratio) const;
  nlohmann::json to_json() const;
  static ReloadResult from_json(const nlohmann::json& j);
};

/// The reload in direction theta [rad] from a copy of `unloaded` (the relaxed state after
/// the unloading; not modified). With a checkpoint (dem/run_checkpoint.hpp) the reload
/// saves itself after its points and continues, bit for bit, from a checkpoint of the same
/// inputs.
ReloadResult run_reload(const Simulation& unloaded, const loading::YieldProbing& program,
                        double theta_rad, const YieldSettings& settings,
                        RunCheckpoint* checkpoint = nullptr);

/// Every direction of program.directions() as one campaign (keys "reload_NNN", each with a
/// checkpoint in the campaign's folder); pending runs are absent from the result.
std::vector<ReloadResult> run_yield_probing(const Simulation& unloaded,
                                            const loading::YieldProbing& program,
                                            const YieldSettings& settings, const Campaign& campaign,
                                            const CampaignOptions& options,
                                            CampaignReport* report = nullptr);

}  // namespace soilprobe::dem

// The superposition test of the DEM (paper "Superposition principle"; docs/dem-experiments.md;
// loading::StairPath of common/loading_program.hpp): from a relaxed state at `from`, a
// stair-like path of alternating isotropic (dp = ds) and pure-shear (dq = ds) steps up to
// (from.p + extent, from.q + extent), for several step sizes ds, and the proportional path
// between the same end points as the reference gamma0(e).
//
// Every step is a smooth ramp of the wall stresses followed by relaxation
// (dem/stress_path_loading.hpp), so each recorded point is an equilibrium state; a half
// step can be split into `increments_per_half_step` such ramps for a finer path. The
// reference path is cut into `reference_increments` ramps. The strains are those of the
// frame (the walls), from the start state, compression-positive (conventions.hpp): a path
// of 0.4 p travels strains of 1e-3 and more, beyond what an incremental RVE measure is for.
//
// Every path (the reference and each step size) starts from its own copy of the start
// state: they are the runs of a campaign (dem/campaign.hpp), in parallel and resumable.
// Delta_eps = max_e |gamma(e) - gamma0(e)| and its extrapolation to zero step are the
// analysis of these paths (calibration/superposition.hpp, app/cmd_stairs.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/loading_program.hpp"
#include "common/response_schema.hpp"
#include "dem/campaign.hpp"
#include "dem/stress_path_loading.hpp"

namespace soilprobe::dem {

struct StairSettings {
  /// alpha4 of every ramp and the relaxation criterion after it.
  LoadingSettings loading = [] {
    LoadingSettings s;
    s.alpha4 = 400.0;
    s.relaxation = experiment_equilibrium();
    return s;
  }();
  int increments_per_half_step = 1;  ///< ramps per isotropic or shear half step
  int reference_increments = 20;     ///< ramps of the proportional reference path
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
};

/// One path: the reference (step_Pa = 0) or a stair path. rows[0] is the start (0 strain).
struct StairPathResult {
  double step_Pa = 0.0;  ///< the step actually taken (extent / stairs); 0: the reference
  int stairs = 0;        ///< isotropic + shear pairs (0 for the reference)
  std::vector<schema::StairPathRow> rows;  ///< demanded (p, q), frame (e, gamma)
  LoadingRecord cost;
  double seconds = 0.0;
  nlohmann::json to_json() const;
  static StairPathResult from_json(const nlohmann::json& j);
};

/// The proportional reference path from a copy of `start` (not modified). With a
/// checkpoint (dem/run_checkpoint.hpp) the path saves itself after its points and continues
/// from a checkpoint of the same inputs: the rows are bit-identical to an uninterrupted
/// path's (the caller removes the checkpoint when it has stored the result).
StairPathResult run_reference_path(const Simulation& start, const loading::StairPath& program,
                                   const StairSettings& settings,
                                   RunCheckpoint* checkpoint = nullptr);

/// The stair path of the requested step `step_Pa` (rounded so that extent/step is whole,
/// loading::StairPath::stairs()) from a copy of `start`; the checkpoint as above.
StairPathResult run_stair_path(const Simulation& start, const loading::StairPath& program,
                               double step_Pa, const StairSettings& settings,
                               RunCheckpoint* checkpoint = nullptr);

/// The reference and every step size of `program` as one campaign (keys "reference",
/// "stairs_0001", ..., named by the number of stairs), each path with a checkpoint in the
/// campaign's folder. Element 0 of the result is the reference, then the step sizes in
/// program order; pending runs (another rank's, --max-runs) are absent, so a complete
/// result has 1 + steps_Pa.size() elements.
std::vector<StairPathResult> run_stairs(const Simulation& start, const loading::StairPath& program,
                                        const StairSettings& settings, const Campaign& campaign,
                                        const CampaignOptions& options,
                                        CampaignReport* report = nullptr);

}  // namespace soilprobe::dem

// Stress probes and strain response envelopes (paper "Incremental response"; docs/dem-experiments.md;
// loading::StressProbe / loading::ProbeEnvelope of common/loading_program.hpp).
//
// A probe starts from a COPY of a relaxed state at (p, q) (a clone: numerical simulations
// allow the same sample to be loaded many times), ramps the wall stresses by
// dp = A p cos(theta), dq = A p sin(theta) with the smooth r(t), relaxes, and measures the
// strain increment. The strain is the RVE's (dem/rve.hpp; an RVE of diameter d around the
// centre of the frame, made at the probe's start state: the reference of the increment);
// the strain of the frame (the walls' displacements) is reported beside it. Both as the
// compression-positive pair of conventions.hpp: de = -(deps_xx + deps_yy),
// dgamma = deps_xx - deps_yy.
//
// Relaxation after a probe: the stress increment is a tiny fraction of the stress, so the
// wall criterion (relative to the stress) must be tighter than the increment: the probe
// uses the smaller of the criterion's tolerance and `wall_fraction_of_increment` times the
// relative amplitude. The start state must be relaxed as strictly (experiment_equilibrium()),
// else the probe measures the creep of the start state.
//
// Drift-corrected probes (hold_ratio > 0): a sheared granular state creeps (its contacts keep
// sliding at the strict criterion's thresholds for thousands of t_s), so "relax until still"
// may never end, and the strain of a probe of amplitude 1e-4 p is of the size of the creep.
// With a hold, every probe runs for the same time, the ramp t0/2 then hold_ratio t_s at the
// target stress, and so does a reference clone whose walls keep the start stress; the
// probe's strain is its own minus the reference's (the creep over the same time, from the
// same bits). What remains is the response to the increment, to first order in it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/loading_program.hpp"
#include "dem/campaign.hpp"
#include "dem/rve.hpp"
#include "dem/stress_path_loading.hpp"

namespace soilprobe::dem {

struct ProbeSettings {
  /// alpha4 of the probe ramp and the relaxation criterion (default: experiment_equilibrium()).
  LoadingSettings loading = [] {
    LoadingSettings s;
    s.alpha4 = 400.0;
    s.relaxation = experiment_equilibrium();
    return s;
  }();
  double rve_diameter_ell = 16.0;      ///< RVE diameter in units of ell (paper: 16)
  double wall_fraction_of_increment = 0.02;  ///< see the file comment
  /// > 0: a fixed hold of hold_ratio t_s after the ramp instead of the relaxation, and the
  /// strain of the unloaded reference clone subtracted (see the file comment).
  double hold_ratio = 0.0;
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
};

/// The response to one probe.
struct ProbeResponse {
  double theta_deg = 0.0;
  double dp_Pa = 0.0, dq_Pa = 0.0;    ///< imposed increment
  double de = 0.0, dgamma = 0.0;      ///< RVE strain increment
  double de_walls = 0.0, dgamma_walls = 0.0;  ///< strain of the frame
  double dp_measured_Pa = 0.0, dq_measured_Pa = 0.0;  ///< RVE stress increment
  /// The reference clone's strain subtracted from (de, dgamma) and the frame's (held
  /// probes; zero otherwise).
  double de_drift = 0.0, dgamma_drift = 0.0, de_walls_drift = 0.0, dgamma_walls_drift = 0.0;
  /// The dashpots' part of the sample's stress at the probe's end (dem/rve.hpp StressParts,
  /// compression-positive p and q; not drift-corrected): what of the stress the walls hold is
  /// viscous rather than the springs'. Near zero when the probe has come to rest.
  double p_viscous_Pa = 0.0, q_viscous_Pa = 0.0;
  LoadingRecord cost;
  double seconds = 0.0;               ///< wall-clock time of the run
  nlohmann::json to_json() const;
  static ProbeResponse from_json(const nlohmann::json& j);
};

/// The compression-positive (de, dgamma) of the frame between two states of one sample.
std::pair<double, double> frame_strain(const Simulation& from, const Simulation& to);

/// One probe from a copy of `start` (which is not modified), of relative amplitude
/// `amplitude` (of start's demanded p) in direction theta [rad].
ProbeResponse run_probe(const Simulation& start, double amplitude, double theta_rad,
                        const ProbeSettings& settings);

/// The drift of a held probe: subtracts `reference` (the amplitude-0 run of the same
/// settings) from r's strains and stress increments and records it in the *_drift fields.
void subtract_drift(ProbeResponse& r, const ProbeResponse& reference);

/// Every probe of the envelope from copies of `start`, as a campaign (parallel over
/// `options.workers`, resumable in `campaign`'s folder). Pending runs (another MPI rank's,
/// or max_new_runs reached) are absent from the result. With a hold (hold_ratio > 0) the
/// campaign also runs the reference clone (key "probe_reference") first and returns the
/// drift-corrected responses; without it, none until the reference is done.
std::vector<ProbeResponse> run_envelope(const Simulation& start, const loading::ProbeEnvelope& program,
                                        const ProbeSettings& settings, const Campaign& campaign,
                                        const CampaignOptions& options,
                                        CampaignReport* report = nullptr);

}  // namespace soilprobe::dem

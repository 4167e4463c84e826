// Stress paths of the DEM experiments, in the shared loading vocabulary
// (common/loading_program.hpp; paper "Simulation results"; docs/dem-experiments.md).
//
// Every move between two stress states is the paper's smooth ramp of the wall stresses,
// sigma(t) = sigma_i + (sigma_f - sigma_i) r(t), r(t) = (1 - cos(2 pi t/t0))/2 over t0/2
// (AxisControl::smooth_ramp of dem/walls.hpp), followed by relaxation to equilibrium
// (dem/relaxation.hpp, its criterion stated there). In the biaxial
// geometry of conventions.hpp the lateral stress is the x axis (left/right walls) and the
// axial stress the y axis: sigma_x = p - q, sigma_y = p + q (compressive).
//
// Reaching a state (p, q) follows the vocabulary: isotropically to p - q, then at constant
// lateral stress (theta = 45 deg) to (p, q). Each leg is one ramp + relaxation.
#pragma once

#include <functional>
#include <string>

#include "common/loading_program.hpp"
#include "dem/relaxation.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// How the DEM moves between stress states.
struct LoadingSettings {
  /// Loading time t0 of one ramp in units of t_s (the ramp lasts t0/2): the paper's alpha4.
  double alpha4 = 2000.0;
  RelaxationCriterion relaxation;
  /// Throw ComputationError if a relaxation does not converge (else: log a warning).
  bool require_equilibrium = true;
  void validate(const std::string& where) const;
};

/// Called now and then during a ramp or relaxation (progress displays).
using StepObserver = std::function<void(const Simulation&)>;

/// What a ramp and its relaxation cost.
struct LoadingRecord {
  double ramp_time_s = 0.0, relax_time_s = 0.0;
  long ramp_steps = 0, relax_steps = 0;
  bool converged = false;
  void add(const LoadingRecord& other);
};

/// The stress the walls demand now (compressive), as (p, q) of the biaxial geometry.
loading::StressPoint demanded_stress_point(const Simulation& sim);
/// The stress the walls feel now (compressive), as (p, q).
loading::StressPoint wall_stress_point(const Simulation& sim);

/// One smooth ramp from the demanded stresses to `target`, then relaxation. `what` names
/// the step in errors and logs.
LoadingRecord ramp_and_relax(Simulation& sim, const loading::StressPoint& target,
                             const LoadingSettings& settings, const std::string& what,
                             const StepObserver& observer = {});

/// The same smooth ramp (t0 = alpha4 t_s), then hold_ratio t_s at `target`, whatever the
/// state does (the fixed duration of a drift-corrected probe, dem/stress_probe.hpp). The
/// hold counts as the record's relaxation.
LoadingRecord ramp_and_hold(Simulation& sim, const loading::StressPoint& target, double alpha4,
                            double hold_ratio, const std::string& what, const StepObserver& observer = {});

/// From the current (any) state to `target` along the vocabulary's route: isotropic to
/// p = target.p - target.q, then at constant lateral stress to target. Legs of zero length
/// are skipped; a sample already at `target` is only relaxed.
///
/// With a checkpoint (dem/run_checkpoint.hpp; its fingerprint must name `sim`'s state, the
/// target and the settings) the relaxations save the state and the clock at their checks
/// (at most every interval of the checkpoint): the relaxation of a creeping sheared state
/// can last 60 000 t_s (6 M steps). An approach that finds a checkpoint of its inputs
/// continues from it instead of from `sim` (the legs before it are not walked again), and
/// ends in the same bits as an uninterrupted one.
LoadingRecord bring_to_stress(Simulation& sim, const loading::StressPoint& target,
                              const LoadingSettings& settings, const StepObserver& observer = {},
                              RunCheckpoint* checkpoint = nullptr);

}  // namespace soilprobe::dem

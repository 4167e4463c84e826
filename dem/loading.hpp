// Driving a DEM sample through its walls: the loading programs the experiments use
// (paper Sec. "Simulation results"; docs/dem-engine.md).
//
//  * smooth_stress_ramp(): from the current wall stresses to new ones with the paper's
//    modulation r(t) = (1 - cos(2 pi t / t0))/2 over t in [0, t0/2];
//  * relax_to_equilibrium(): keep the stresses and step until the assembly is at rest by a
//    stated criterion (EquilibriumCriterion);
//  * start_cyclic_loading(): the densification load [p_c + q_c sin(2 pi t/t0)] W on the
//    horizontal walls and [p_c + q_c cos(2 pi t/t0)] H on the vertical walls.
// Each program is stored in the Simulation's AxisControl (data, saved in state files), so
// a run continued from a state file reproduces the program exactly.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>

#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// When a sample counts as relaxed to static equilibrium. All three must hold at a check:
///   kinetic energy  <= kinetic_ratio  x  sum_c |F_c|^2 / (2 k_n)   (the elastic energy scale)
///   mean |net force on a particle| <= unbalanced_ratio x mean |contact force|
///   |wall stress - demanded| <= wall_stress_tolerance x demanded (stress-controlled axes)
/// Or, with strain_rate > 0, the frame has stopped instead of the grains: over one check
/// interval the frame's strain changed by at most strain_rate per t_s (largest of
/// |d eps_xx|, |d eps_yy|), and the wall stress error holds. A sheared packing creeps and
/// rattles long after its frame has come to rest to the precision an increment needs; the
/// kinetic and unbalanced ratios then measure the rattlers, not the strain.
struct EquilibriumCriterion {
  double kinetic_ratio = 1e-4;
  double unbalanced_ratio = 1e-2;
  double wall_stress_tolerance = 1e-2;
  double check_interval_ratio = 5.0;  ///< time between checks / t_s
  double max_time_ratio = 2e4;        ///< give up after this time / t_s
  double strain_rate = 0.0;           ///< > 0: the frame criterion above [1/t_s]
};

struct RelaxationResult {
  bool converged = false;
  double duration = 0.0;  ///< simulated time spent [s]
  std::int64_t steps = 0;
  EquilibriumMeasures measures;
  double frame_strain_rate = 0.0;  ///< per t_s over the last check (strain-rate criterion only)
};

/// Called now and then with the simulation (for progress displays and checkpoints).
using StepObserver = std::function<void(const Simulation&)>;

/// Where a relaxation stands at one of its checks: when and at which step it began (its
/// time limit and its counts run from there). With the state saved at that check it is all
/// a relaxation needs to go on as if never stopped (a check leaves nothing else behind: the
/// frame criterion's reference is the frame at the check).
struct RelaxationClock {
  double t_start = 0.0;
  std::int64_t s_start = 0;
  nlohmann::json to_json() const { return {{"t_start", t_start}, {"s_start", s_start}}; }
  static RelaxationClock from_json(const nlohmann::json& j) { return {j.at("t_start"), j.at("s_start")}; }
};

/// A relaxation that can be stopped and continued (for the checkpoint of a long approach,
/// dem/run_checkpoint.hpp): `at_check`, if set, is called after every check that did not end
/// the relaxation, with the simulation and the clock (save both there); `from`, if set,
/// continues the relaxation of that clock, `sim` being the state saved at that check.
struct RelaxationResume {
  const RelaxationClock* from = nullptr;
  std::function<void(const Simulation&, const RelaxationClock&)> at_check;
};

/// Steps until the criterion holds (returns converged = true) or max_time passes
/// (converged = false; the caller decides whether that is an error). A relaxation continued
/// through `resume.from` takes the same steps, checks and outcome, bit for bit, as the one
/// that was stopped.
RelaxationResult relax_to_equilibrium(Simulation& sim, const EquilibriumCriterion& criterion,
                                      const StepObserver& observer = {},
                                      const RelaxationResume& resume = {});

/// Ramps both axes (stress-controlled from now on) from the stresses they demand now to
/// sigma_x_to (vertical walls) and sigma_y_to (horizontal walls) [Pa, compressive] with
/// r(t) over t0/2, and advances the simulation to the end of the ramp.
void smooth_stress_ramp(Simulation& sim, double sigma_x_to, double sigma_y_to, double t0,
                        const StepObserver& observer = {});

/// Sets the cyclic densification load with period t0 starting now (does not advance).
void start_cyclic_loading(Simulation& sim, double p_c, double q_c, double t0);

/// Advances to t_end calling the observer every `every` steps.
void advance_observed(Simulation& sim, double t_end, const StepObserver& observer,
                      std::int64_t every = 1000);

}  // namespace soilprobe::dem

// Relaxation to static equilibrium for the DEM experiments (paper "Simulation results":
// every loading between two stress states is followed by relaxation; docs/dem-experiments.md).
//
// The walls keep their program (a constant stress after a ramp) and the simulation runs
// until, at a check (every check_interval_ratio t_s), all three dimensionless measures hold:
//
//   kinetic energy    E_kin <= kinetic_ratio x E_el,  E_el = sum_c |F_c|^2 / (2 k_n)
//                     (the energy a contact force F stores in a normal spring k_n)
//   unbalanced force  mean |net force on a particle| <= unbalanced_ratio x mean |F_c|
//   wall stress       max |wall stress - demanded| / demanded <= wall_stress_tolerance
//
// ONE criterion: RelaxationCriterion IS the engine's EquilibriumCriterion (dem/loading.hpp;
// same fields, same defaults) and relax() runs the engine's relax_to_equilibrium(), which
// evaluates the measures with Simulation::equilibrium(). This file only adds what the
// experiments need on top: input validation naming the command-line keys, the JSON of the
// criterion (it enters campaign fingerprints), a readable outcome, and the STRICT
// criterion of incremental experiments: a state relaxed to a kinetic ratio of 1e-4 still
// creeps by strains of ~1e-3 at q/p = 0.3 (docs/dem-experiments.md); increments are
// measured only after the creep has died out, at unbalanced and wall ratios ~1e-8
// (experiment_equilibrium()).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dem/loading.hpp"
#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// The engine's criterion (fields and defaults from EquilibriumCriterion) with the
/// experiments' validation and JSON.
struct RelaxationCriterion : EquilibriumCriterion {
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
};

/// The strict criterion of the incremental experiments (probes, stairs, yield reloads).
RelaxationCriterion experiment_equilibrium();

struct RelaxationRatios {
  double kinetic = 0.0, unbalanced = 0.0, wall = 0.0;
  double frame_strain_rate = 0.0;  ///< per t_s over the last check (strain-rate criterion)
};
/// The three measures of the current state (infinite without contacts).
RelaxationRatios relaxation_ratios(const Simulation& sim);

struct RelaxationOutcome {
  bool converged = false;
  double duration = 0.0;  ///< simulated time [s]
  std::int64_t steps = 0;
  RelaxationRatios ratios;
  std::string describe() const;
};

/// Steps until the criterion holds or max_time passes (converged = false): the engine's
/// relax_to_equilibrium() after validate(). `observer`, if set, is called every 1000 steps.
/// `resume` as for relax_to_equilibrium (a relaxation that is saved at its checks and
/// continued from such a save).
RelaxationOutcome relax(Simulation& sim, const RelaxationCriterion& criterion,
                        const std::function<void(const Simulation&)>& observer = {},
                        const RelaxationResume& resume = {});

}  // namespace soilprobe::dem

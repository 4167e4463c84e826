#include "dem/relaxation.hpp"

#include <cmath>
#include <cstdio>

#include "common/error.hpp"

namespace soilprobe::dem {

void RelaxationCriterion::validate(const std::string& where) const {
  auto positive = [&](double v, const char* key) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(describe_bad_value(where, key, "a finite value > 0", std::to_string(v)));
  };
  positive(kinetic_ratio, "relax-kinetic");
  positive(unbalanced_ratio, "relax-unbalanced");
  positive(wall_stress_tolerance, "relax-wall");
  positive(check_interval_ratio, "relax-check");
  positive(max_time_ratio, "relax-max");
  if (!(strain_rate >= 0.0) || !std::isfinite(strain_rate))
    throw InputError(describe_bad_value(where, "relax-strain-rate", ">= 0 per t_s (0: not used)",
                                        std::to_string(strain_rate)));
}

nlohmann::json RelaxationCriterion::to_json() const {
  return {{"kinetic_ratio", kinetic_ratio},
          {"unbalanced_ratio", unbalanced_ratio},
          {"wall_stress_tolerance", wall_stress_tolerance},
          {"check_interval_ratio", check_interval_ratio},
          {"max_time_ratio", max_time_ratio},
          {"strain_rate", strain_rate}};
}

RelaxationCriterion experiment_equilibrium() {
  RelaxationCriterion c;
  c.kinetic_ratio = 1e-7;
  c.unbalanced_ratio = 1e-8;
  c.wall_stress_tolerance = 1e-8;
  c.check_interval_ratio = 50.0;
  c.max_time_ratio = 3e4;
  return c;
}

RelaxationRatios relaxation_ratios(const Simulation& sim) {
  const EquilibriumMeasures m = sim.equilibrium();
  RelaxationRatios r;
  r.wall = m.max_wall_stress_error;
  if (m.contacts == 0) {
    r.kinetic = r.unbalanced = INFINITY;
    return r;
  }
  r.kinetic = m.kinetic_ratio();
  r.unbalanced = m.unbalanced_ratio();
  return r;
}

std::string RelaxationOutcome::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s after %lld steps (kinetic ratio %.3g, unbalanced ratio %.3g, wall stress error %.3g, "
                "frame strain rate %.3g per t_s)",
                converged ? "converged" : "NOT converged", static_cast<long long>(steps),
                ratios.kinetic, ratios.unbalanced, ratios.wall, ratios.frame_strain_rate);
  return buf;
}

RelaxationOutcome relax(Simulation& sim, const RelaxationCriterion& c,
                        const std::function<void(const Simulation&)>& observer,
                        const RelaxationResume& resume) {
  c.validate("relaxation");
  const RelaxationResult r = relax_to_equilibrium(sim, c, observer, resume);
  RelaxationOutcome out;
  out.converged = r.converged;
  out.duration = r.duration;
  out.steps = r.steps;
  out.ratios = relaxation_ratios(sim);
  out.ratios.frame_strain_rate = r.frame_strain_rate;
  return out;
}

}  // namespace soilprobe::dem

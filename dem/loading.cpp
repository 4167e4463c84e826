#include "dem/loading.hpp"

#include <algorithm>
#include <cmath>

#include "common/conventions.hpp"
#include "common/error.hpp"

namespace soilprobe::dem {

void advance_observed(Simulation& sim, double t_end, const StepObserver& observer,
                      std::int64_t every) {
  std::int64_t k = 0;
  while (sim.time() < t_end) {
    sim.step();
    if (observer && ++k % every == 0) observer(sim);
  }
}

RelaxationResult relax_to_equilibrium(Simulation& sim, const EquilibriumCriterion& c,
                                      const StepObserver& observer, const RelaxationResume& resume) {
  if (!(c.check_interval_ratio > 0) || !(c.max_time_ratio > 0) || !(c.kinetic_ratio > 0) ||
      !(c.unbalanced_ratio > 0) || !(c.wall_stress_tolerance > 0) || !(c.strain_rate >= 0) ||
      !std::isfinite(c.strain_rate))
    throw InputError("equilibrium criterion: every ratio and time must be > 0 (strain_rate >= 0)");
  const double ts = sim.parameters().t_s();
  const RelaxationClock clock =
      resume.from ? *resume.from : RelaxationClock{sim.time(), sim.step_count()};
  const double t_start = clock.t_start;
  const std::int64_t s_start = clock.s_start;
  const double t_max = t_start + c.max_time_ratio * ts;
  RelaxationResult r;
  double w0 = sim.width(), h0 = sim.height(), t0 = sim.time();
  while (sim.time() < t_max) {
    advance_observed(sim, std::min(t_max, sim.time() + c.check_interval_ratio * ts), observer);
    r.measures = sim.equilibrium();
    bool at_rest = false;
    if (c.strain_rate > 0) {
      const double w = sim.width(), h = sim.height();
      const double rate = std::max(std::abs(w - w0) / w0, std::abs(h - h0) / h0) / ((sim.time() - t0) / ts);
      r.frame_strain_rate = rate;
      at_rest = r.measures.contacts > 0 && rate <= c.strain_rate &&
                r.measures.max_wall_stress_error <= c.wall_stress_tolerance;
      w0 = w;
      h0 = h;
      t0 = sim.time();
    } else {
      at_rest = r.measures.contacts > 0 && r.measures.kinetic_ratio() <= c.kinetic_ratio &&
                r.measures.unbalanced_ratio() <= c.unbalanced_ratio &&
                r.measures.max_wall_stress_error <= c.wall_stress_tolerance;
    }
    if (at_rest) {
      r.converged = true;
      break;
    }
    if (resume.at_check && sim.time() < t_max) resume.at_check(sim, clock);
  }
  r.duration = sim.time() - t_start;
  r.steps = sim.step_count() - s_start;
  return r;
}

void smooth_stress_ramp(Simulation& sim, double sigma_x_to, double sigma_y_to, double t0,
                        const StepObserver& observer) {
  if (!(t0 > 0) || !std::isfinite(t0))
    throw InputError(describe_bad_value("stress ramp", "t0", "a finite loading time > 0 [s]",
                                        std::to_string(t0)));
  const double now = sim.time();
  // Start from the stress each axis demands now (for a displacement-controlled axis: the
  // stress its walls currently feel), so the load is continuous.
  auto current = [&](Axis a) {
    return sim.axis_control(a).mode == AxisMode::Stress ? sim.demanded_stress(a)
                                                        : sim.wall_stress(a);
  };
  const double sx = current(Axis::X), sy = current(Axis::Y);
  sim.set_axis_control(Axis::X, AxisControl::smooth_ramp(sx, sigma_x_to, now, 0.5 * t0));
  sim.set_axis_control(Axis::Y, AxisControl::smooth_ramp(sy, sigma_y_to, now, 0.5 * t0));
  advance_observed(sim, now + 0.5 * t0, observer);
}

void start_cyclic_loading(Simulation& sim, double p_c, double q_c, double t0) {
  if (!(t0 > 0) || !std::isfinite(t0) || !std::isfinite(p_c) || !std::isfinite(q_c))
    throw InputError("cyclic loading: p_c, q_c must be finite and t0 > 0");
  const double now = sim.time();
  // Horizontal walls (axis y): p_c + q_c sin(2 pi t/t0); vertical walls (axis x):
  // p_c + q_c cos(2 pi t/t0) = p_c + q_c sin(2 pi t/t0 + pi/2).
  sim.set_axis_control(Axis::Y, AxisControl::cyclic(p_c, q_c, t0, 0.0, now));
  sim.set_axis_control(Axis::X, AxisControl::cyclic(p_c, q_c, t0, 0.5 * kPi, now));
}

}  // namespace soilprobe::dem

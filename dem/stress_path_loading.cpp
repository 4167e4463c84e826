#include "dem/stress_path_loading.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/error.hpp"
#include "common/log.hpp"

namespace soilprobe::dem {

void LoadingSettings::validate(const std::string& where) const {
  if (!(alpha4 > 0.0) || !std::isfinite(alpha4))
    throw InputError(describe_bad_value(where, "alpha4", "a loading time t0/t_s > 0",
                                        std::to_string(alpha4)));
}

void LoadingRecord::add(const LoadingRecord& o) {
  ramp_time_s += o.ramp_time_s;
  relax_time_s += o.relax_time_s;
  ramp_steps += o.ramp_steps;
  relax_steps += o.relax_steps;
  converged = o.converged;
}

loading::StressPoint demanded_stress_point(const Simulation& sim) {
  auto s = [&](Axis a) {
    return sim.axis_control(a).mode == AxisMode::Stress ? sim.demanded_stress(a)
                                                        : sim.wall_stress(a);
  };
  return loading::StressPoint::from_axial_lateral(s(Axis::Y), s(Axis::X));
}

loading::StressPoint wall_stress_point(const Simulation& sim) {
  return loading::StressPoint::from_axial_lateral(sim.wall_stress(Axis::Y), sim.wall_stress(Axis::X));
}

namespace {

// The smooth ramp of the wall stresses from what the axes demand now to `target`, over
// t0/2 = alpha4 t_s / 2 (the shared first half of ramp_and_relax and ramp_and_hold).
LoadingRecord smooth_ramp_to(Simulation& sim, const loading::StressPoint& target, double alpha4,
                             const std::string& what, const StepObserver& observer) {
  if (!(target.sigma_l_Pa() > 0.0) || !(target.sigma_a_Pa() > 0.0))
    throw InputError(what + ": target stress (p, q) = (" + std::to_string(target.p_Pa) + ", " +
                     std::to_string(target.q_Pa) +
                     ") Pa has a non-compressive principal stress; need |q| < p");
  LoadingRecord rec;
  const double t0 = alpha4 * sim.parameters().t_s();
  const std::int64_t s0 = sim.step_count();
  const double time0 = sim.time();
  // From the stress each axis demands now (a displacement-controlled axis: the stress its
  // walls feel), so that the load is continuous.
  const loading::StressPoint from = demanded_stress_point(sim);
  sim.set_axis_control(Axis::X, AxisControl::smooth_ramp(from.sigma_l_Pa(), target.sigma_l_Pa(), time0, 0.5 * t0));
  sim.set_axis_control(Axis::Y, AxisControl::smooth_ramp(from.sigma_a_Pa(), target.sigma_a_Pa(), time0, 0.5 * t0));
  const double t_end = time0 + 0.5 * t0;
  const double chunk = 50.0 * sim.parameters().t_s();
  while (sim.time() < t_end) {
    sim.advance_to(std::min(t_end, sim.time() + chunk));
    if (observer) observer(sim);
  }
  rec.ramp_time_s = sim.time() - time0;
  rec.ramp_steps = static_cast<long>(sim.step_count() - s0);
  return rec;
}

}  // namespace

LoadingRecord ramp_and_hold(Simulation& sim, const loading::StressPoint& target, double alpha4,
                            double hold_ratio, const std::string& what, const StepObserver& observer) {
  if (!(alpha4 > 0.0) || !(hold_ratio >= 0.0) || !std::isfinite(alpha4 + hold_ratio))
    throw InputError(what + ": the ramp's alpha4 must be > 0 and the hold >= 0 (t_s)");
  LoadingRecord rec = smooth_ramp_to(sim, target, alpha4, what, observer);
  const double time1 = sim.time();
  const std::int64_t s1 = sim.step_count();
  sim.advance_to(time1 + hold_ratio * sim.parameters().t_s());
  rec.relax_time_s = sim.time() - time1;
  rec.relax_steps = static_cast<long>(sim.step_count() - s1);
  rec.converged = true;  // nothing to converge: a fixed duration
  return rec;
}

LoadingRecord ramp_and_relax(Simulation& sim, const loading::StressPoint& target,
                             const LoadingSettings& settings, const std::string& what,
                             const StepObserver& observer) {
  settings.validate(what);
  settings.relaxation.validate(what);
  LoadingRecord rec = smooth_ramp_to(sim, target, settings.alpha4, what, observer);
  const RelaxationOutcome r = relax(sim, settings.relaxation, observer);
  rec.relax_time_s = r.duration;
  rec.relax_steps = static_cast<long>(r.steps);
  rec.converged = r.converged;
  if (!r.converged) {
    const std::string msg = what + ": no equilibrium within " +
                            std::to_string(settings.relaxation.max_time_ratio) + " t_s: " +
                            r.describe() + "; raise --relax-max or loosen the tolerances";
    if (settings.require_equilibrium) throw ComputationError(msg);
    spdlog::warn("{}", msg);
  }
  return rec;
}

namespace {

nlohmann::json record_to_json(const LoadingRecord& r) {
  return {{"ramp_time_s", r.ramp_time_s}, {"relax_time_s", r.relax_time_s},
          {"ramp_steps", r.ramp_steps}, {"relax_steps", r.relax_steps}};
}
LoadingRecord record_from_json(const nlohmann::json& j) {
  LoadingRecord r;
  r.ramp_time_s = j.at("ramp_time_s");
  r.relax_time_s = j.at("relax_time_s");
  r.ramp_steps = j.at("ramp_steps");
  r.relax_steps = j.at("relax_steps");
  return r;
}

}  // namespace

LoadingRecord bring_to_stress(Simulation& sim, const loading::StressPoint& target,
                              const LoadingSettings& settings, const StepObserver& observer,
                              RunCheckpoint* checkpoint) {
  // The legs of the route, decided from the state the approach starts from.
  struct Leg {
    loading::StressPoint to;
    bool ramp;  // false: relax only (the sample demands the target already)
    std::string what;
  };
  std::vector<Leg> legs;
  const loading::StressPoint now = demanded_stress_point(sim);
  const loading::StressPoint iso{target.sigma_l_Pa(), 0.0};
  const double tol = 1e-9 * std::max(1.0, std::abs(target.p_Pa));
  auto at = [&](const loading::StressPoint& a, const loading::StressPoint& b) {
    return std::abs(a.p_Pa - b.p_Pa) <= tol && std::abs(a.q_Pa - b.q_Pa) <= tol;
  };
  if (at(now, target)) {
    // Already there (e.g. a state saved at the target): only relax.
    legs.push_back({target, false, "relaxation at the start stress"});
  } else {
    if (!at(now, iso))
      legs.push_back({iso, true, "isotropic compression to p = " + std::to_string(iso.p_Pa) + " Pa"});
    if (std::abs(target.q_Pa) > tol || legs.empty())
      legs.push_back({target, true,
                      "loading at constant lateral stress to (p, q) = (" +
                          std::to_string(target.p_Pa) + ", " + std::to_string(target.q_Pa) + ") Pa"});
  }
  settings.validate("approach");
  settings.relaxation.validate("approach");

  // A checkpoint of this approach: the leg it was relaxing, the records of the legs before
  // it and of its ramp, and the relaxation's clock.
  LoadingRecord rec;
  std::size_t first_leg = 0;
  LoadingRecord resumed_leg;
  RelaxationClock resumed_clock;
  bool resuming = false;
  if (checkpoint) {
    if (const auto saved = checkpoint->resume(sim)) {
      const nlohmann::json& j = *saved;
      first_leg = j.at("leg");
      if (first_leg >= legs.size())
        throw ComputationError(checkpoint->progress_file().string() +
                               ": a checkpoint of another approach; delete it");
      rec = record_from_json(j.at("before"));
      resumed_leg = record_from_json(j.at("leg_record"));
      resumed_clock = RelaxationClock::from_json(j.at("clock"));
      resuming = true;
      spdlog::info("approach: resuming the relaxation of leg {} of {} ({}) after {} steps "
                   "(checkpoint {})",
                   first_leg + 1, legs.size(), legs[first_leg].what,
                   sim.step_count() - resumed_clock.s_start,
                   checkpoint->progress_file().filename().string());
    }
  }
  for (std::size_t k = first_leg; k < legs.size(); ++k) {
    const Leg& leg = legs[k];
    LoadingRecord leg_rec;
    RelaxationResume resume;
    if (resuming && k == first_leg) {
      leg_rec = resumed_leg;
      resume.from = &resumed_clock;
    } else if (leg.ramp) {
      leg_rec = smooth_ramp_to(sim, leg.to, settings.alpha4, leg.what, observer);
    }
    if (checkpoint)
      resume.at_check = [&](const Simulation& s, const RelaxationClock& clock) {
        checkpoint->maybe_save(s, [&] {
          return nlohmann::json{{"leg", k},
                                {"before", record_to_json(rec)},
                                {"leg_record", record_to_json(leg_rec)},
                                {"clock", clock.to_json()}};
        });
      };
    const RelaxationOutcome r = relax(sim, settings.relaxation, observer, resume);
    leg_rec.relax_time_s = r.duration;
    leg_rec.relax_steps = static_cast<long>(r.steps);
    leg_rec.converged = r.converged;
    if (!r.converged) {
      const std::string msg = leg.what + ": no equilibrium within " +
                              std::to_string(settings.relaxation.max_time_ratio) + " t_s: " +
                              r.describe() + "; raise --relax-max or loosen the tolerances";
      if (settings.require_equilibrium) throw ComputationError(msg);
      spdlog::warn("{}", msg);
    }
    rec.add(leg_rec);
  }
  return rec;
}

}  // namespace soilprobe::dem

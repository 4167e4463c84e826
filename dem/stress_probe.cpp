#include "dem/stress_probe.hpp"

#include <chrono>
#include <cmath>

#include "common/conventions.hpp"
#include "common/error.hpp"

namespace soilprobe::dem {

void ProbeSettings::validate(const std::string& where) const {
  loading.validate(where);
  if (!(rve_diameter_ell > 0.0))
    throw InputError(describe_bad_value(where, "rve-diameter", "> 0 (units of ell)",
                                        std::to_string(rve_diameter_ell)));
  if (!(hold_ratio >= 0.0) || !std::isfinite(hold_ratio))
    throw InputError(describe_bad_value(where, "hold", ">= 0 (units of t_s)", std::to_string(hold_ratio)));
  if (!(wall_fraction_of_increment > 0.0))
    throw InputError(describe_bad_value(where, "wall_fraction_of_increment", "> 0",
                                        std::to_string(wall_fraction_of_increment)));
}

nlohmann::json ProbeSettings::to_json() const {
  return {{"alpha4", loading.alpha4},
          {"rve_diameter_ell", rve_diameter_ell},
          {"wall_fraction_of_increment", wall_fraction_of_increment},
          {"relaxation", loading.relaxation.to_json()},
          {"require_equilibrium", loading.require_equilibrium},
          {"hold_ratio", hold_ratio}};
}

nlohmann::json ProbeResponse::to_json() const {
  return {{"theta_deg", theta_deg},       {"dp_Pa", dp_Pa},
          {"dq_Pa", dq_Pa},               {"de", de},
          {"dgamma", dgamma},             {"de_walls", de_walls},
          {"dgamma_walls", dgamma_walls}, {"dp_measured_Pa", dp_measured_Pa},
          {"dq_measured_Pa", dq_measured_Pa},
          {"ramp_steps", cost.ramp_steps}, {"relax_steps", cost.relax_steps},
          {"converged", cost.converged},  {"seconds", seconds},
          {"de_drift", de_drift},         {"dgamma_drift", dgamma_drift},
          {"de_walls_drift", de_walls_drift}, {"dgamma_walls_drift", dgamma_walls_drift},
          {"p_viscous_Pa", p_viscous_Pa}, {"q_viscous_Pa", q_viscous_Pa}};
}

ProbeResponse ProbeResponse::from_json(const nlohmann::json& j) {
  ProbeResponse r;
  r.theta_deg = j.at("theta_deg");
  r.dp_Pa = j.at("dp_Pa");
  r.dq_Pa = j.at("dq_Pa");
  r.de = j.at("de");
  r.dgamma = j.at("dgamma");
  r.de_walls = j.at("de_walls");
  r.dgamma_walls = j.at("dgamma_walls");
  r.dp_measured_Pa = j.at("dp_measured_Pa");
  r.dq_measured_Pa = j.at("dq_measured_Pa");
  r.cost.ramp_steps = j.at("ramp_steps");
  r.cost.relax_steps = j.at("relax_steps");
  r.cost.converged = j.at("converged");
  r.seconds = j.at("seconds");
  r.de_drift = j.value("de_drift", 0.0);
  r.dgamma_drift = j.value("dgamma_drift", 0.0);
  r.de_walls_drift = j.value("de_walls_drift", 0.0);
  r.dgamma_walls_drift = j.value("dgamma_walls_drift", 0.0);
  r.p_viscous_Pa = j.value("p_viscous_Pa", 0.0);
  r.q_viscous_Pa = j.value("q_viscous_Pa", 0.0);
  return r;
}

std::pair<double, double> frame_strain(const Simulation& from, const Simulation& to) {
  Eigen::Matrix2d eps = Eigen::Matrix2d::Zero();
  eps(0, 0) = (to.width() - from.width()) / from.width();
  eps(1, 1) = (to.height() - from.height()) / from.height();
  const EGamma eg = biaxial_egamma(eps);
  return {eg.e, eg.gamma};
}

ProbeResponse run_probe(const Simulation& start, double amplitude, double theta_rad,
                        const ProbeSettings& settings) {
  const auto clock0 = std::chrono::steady_clock::now();
  settings.validate("probe");
  const loading::StressPoint at = demanded_stress_point(start);
  ProbeResponse r;
  r.theta_deg = rad_to_deg(theta_rad);
  r.dp_Pa = amplitude * at.p_Pa * std::cos(theta_rad);
  r.dq_Pa = amplitude * at.p_Pa * std::sin(theta_rad);

  Simulation sim = start;  // the clone
  sim.set_threads(1);
  // One step at the start stress first: a Simulation restored from a state file has no
  // force evaluation yet (no contacts to average), and doing the step always keeps a probe
  // from a loaded state bit-identical to one from the state in memory.
  sim.step();
  const Eigen::Vector2d centre(0.5 * (sim.wall_position(kLeftWall) + sim.wall_position(kRightWall)),
                               0.5 * (sim.wall_position(kBottomWall) + sim.wall_position(kTopWall)));
  const Rve rve(sim, centre, settings.rve_diameter_ell * sim.parameters().ell);
  const Eigen::Matrix2d sigma0 = rve.stress(sim);

  const loading::StressPoint target{at.p_Pa + r.dp_Pa, at.q_Pa + r.dq_Pa};
  char what[96];
  std::snprintf(what, sizeof what, "probe theta = %.1f deg", r.theta_deg);
  if (settings.hold_ratio > 0.0) {
    // The ramp, then the hold at the target; no relaxation criterion (file comment).
    r.cost = ramp_and_hold(sim, target, settings.loading.alpha4, settings.hold_ratio, what);
  } else {
    ProbeSettings s = settings;
    const double tight = settings.wall_fraction_of_increment * amplitude;
    s.loading.relaxation.wall_stress_tolerance =
        std::min(s.loading.relaxation.wall_stress_tolerance, tight);
    r.cost = ramp_and_relax(sim, target, s.loading, what);
  }

  const RveDeformation d = rve.deformation(sim);
  const EGamma eg = biaxial_egamma(d.strain);
  r.de = eg.e;
  r.dgamma = eg.gamma;
  std::tie(r.de_walls, r.dgamma_walls) = frame_strain(start, sim);
  const PQ pq0 = biaxial_pq(sigma0), pq1 = biaxial_pq(rve.stress(sim));
  r.dp_measured_Pa = pq1.p - pq0.p;
  r.dq_measured_Pa = pq1.q - pq0.q;
  const Eigen::Matrix2d viscous = sample_stress_parts(sim).viscous();  // tension-positive
  r.p_viscous_Pa = -0.5 * viscous.trace();
  r.q_viscous_Pa = 0.5 * (viscous(0, 0) - viscous(1, 1));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  return r;
}

void subtract_drift(ProbeResponse& r, const ProbeResponse& reference) {
  r.de_drift = reference.de;
  r.dgamma_drift = reference.dgamma;
  r.de_walls_drift = reference.de_walls;
  r.dgamma_walls_drift = reference.dgamma_walls;
  r.de -= reference.de;
  r.dgamma -= reference.dgamma;
  r.de_walls -= reference.de_walls;
  r.dgamma_walls -= reference.dgamma_walls;
  r.dp_measured_Pa -= reference.dp_measured_Pa;
  r.dq_measured_Pa -= reference.dq_measured_Pa;
}

std::vector<ProbeResponse> run_envelope(const Simulation& start, const loading::ProbeEnvelope& program,
                                        const ProbeSettings& settings, const Campaign& campaign,
                                        const CampaignOptions& options, CampaignReport* report) {
  program.validate("probe envelope");
  settings.validate("probe envelope");
  const std::vector<double> thetas = program.thetas();
  std::vector<CampaignRun> runs;
  const bool held = settings.hold_ratio > 0.0;
  if (held)
    runs.push_back({"probe_reference", [&start, &settings] { return run_probe(start, 0.0, 0.0, settings).to_json(); }});
  for (std::size_t k = 0; k < thetas.size(); ++k) {
    const double theta = thetas[k];
    runs.push_back({Campaign::numbered_key("probe_", k), [&start, &program, &settings, theta] {
                      return run_probe(start, program.amplitude, theta, settings).to_json();
                    }});
  }
  if (!held) return campaign.run_decoded<ProbeResponse>(runs, options, report);
  const auto results = campaign.run(runs, options, report);
  // Without the reference (pending on another rank, or past max_new_runs) no response can
  // be corrected yet: none is returned, and the finished ones count as pending.
  if (!results.front()) {
    if (report)
      for (std::size_t k = 1; k < results.size(); ++k) report->pending += results[k] ? 1 : 0;
    return {};
  }
  const ProbeResponse reference = ProbeResponse::from_json(*results.front());
  std::vector<ProbeResponse> out;
  for (std::size_t k = 1; k < results.size(); ++k)
    if (results[k]) {
      out.push_back(ProbeResponse::from_json(*results[k]));
      subtract_drift(out.back(), reference);
    }
  return out;
}

}  // namespace soilprobe::dem

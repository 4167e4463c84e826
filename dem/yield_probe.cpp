#include "dem/yield_probe.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "dem/stress_probe.hpp"

namespace soilprobe::dem {

void YieldSettings::validate(const std::string& where) const {
  loading.validate(where);
  loading.relaxation.validate(where);
  if (increments < 2)
    throw InputError(describe_bad_value(where, "increments", ">= 2 ramps per reload",
                                        std::to_string(increments)));
}

nlohmann::json YieldSettings::to_json() const {
  return {{"alpha4", loading.alpha4},
          {"relaxation", loading.relaxation.to_json()},
          {"require_equilibrium", loading.require_equilibrium},
          {"increments", increments}};
}

YieldPointEstimate ReloadResult::yield_point(double compliance_ratio) const {
  return detect_yield_point(rows, compliance_ratio);
}

nlohmann::json ReloadResult::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows) rs.push_back({r.reload_Pa, r.p_Pa, r.q_Pa, r.de, r.dgamma});
  return {{"theta_deg", theta_deg},   {"rows", rs},
          {"complete", complete},     {"stopped_by", stopped_by},
          {"ramp_steps", cost.ramp_steps}, {"relax_steps", cost.relax_steps},
          {"seconds", seconds}};
}

ReloadResult ReloadResult::from_json(const nlohmann::json& j) {
  ReloadResult r;
  r.theta_deg = j.at("theta_deg");
  for (const auto& x : j.at("rows"))
    r.rows.push_back(schema::YieldRow{r.theta_deg, x.at(0), x.at(1), x.at(2), x.at(3), x.at(4)});
  r.complete = j.at("complete");
  r.stopped_by = j.at("stopped_by");
  r.cost.ramp_steps = j.at("ramp_steps");
  r.cost.relax_steps = j.at("relax_steps");
  r.seconds = j.at("seconds");
  return r;
}

ReloadResult run_reload(const Simulation& unloaded, const loading::YieldProbing& prog,
                        double theta_rad, const YieldSettings& settings, RunCheckpoint* checkpoint) {
  const auto clock0 = std::chrono::steady_clock::now();
  prog.validate("yield");
  settings.validate("yield");
  ReloadResult res;
  res.theta_deg = rad_to_deg(theta_rad);
  // A checkpoint of this reload (saved after its points): continue from it, bit for bit.
  Simulation sim = unloaded;
  sim.set_threads(1);  // one core per run: the campaign runs the directions in parallel
  double seconds_before = 0.0;
  if (checkpoint) {
    if (const auto saved = checkpoint->resume(sim)) {
      res = ReloadResult::from_json(*saved);
      if (res.rows.empty() || res.rows.size() > static_cast<std::size_t>(settings.increments) + 1 ||
          res.theta_deg != rad_to_deg(theta_rad))
        throw ComputationError(checkpoint->progress_file().string() +
                               ": a checkpoint of another reload; delete it");
      seconds_before = res.seconds;
      spdlog::info("yield: reload theta = {:.1f} deg resumes after point {} of {}", res.theta_deg,
                   res.rows.size() - 1, settings.increments);
    }
  }
  // The reload starts from the demanded stress of the unloaded state (not of a resumed one).
  const loading::StressPoint b = demanded_stress_point(unloaded);
  if (res.rows.empty()) res.rows.push_back({res.theta_deg, 0.0, b.p_Pa, b.q_Pa, 0.0, 0.0});
  auto elapsed = [&] {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  };
  LoadingSettings ls = settings.loading;
  ls.require_equilibrium = true;  // a non-converged relaxation ends the curve (below)
  for (int k = static_cast<int>(res.rows.size()); k <= settings.increments; ++k) {
    const double s = prog.reload_length_Pa * k / settings.increments;
    const loading::StressPoint target{b.p_Pa + s * std::cos(theta_rad),
                                      b.q_Pa + s * std::sin(theta_rad)};
    char what[128];
    std::snprintf(what, sizeof what, "yield: reload theta = %.1f deg, point %d of %d", res.theta_deg,
                  k, settings.increments);
    if (!(target.sigma_l_Pa() > 0.0) || !(target.sigma_a_Pa() > 0.0)) {
      // A principal stress would turn tensile: a granular sample cannot be loaded there.
      res.complete = false;
      res.stopped_by = std::string(what) + ": the target has a non-compressive principal stress";
      break;
    }
    try {
      res.cost.add(ramp_and_relax(sim, target, ls, what));
    } catch (const ComputationError& e) {
      // The sample flows (no equilibrium at this stress): the curve ends at the last
      // equilibrium point, the state beyond it is not recorded.
      res.complete = false;
      res.stopped_by = e.what();
      spdlog::info("{}", e.what());
      break;
    }
    const auto [de, dg] = frame_strain(unloaded, sim);
    res.rows.push_back({res.theta_deg, s, target.p_Pa, target.q_Pa, de, dg});
    if (checkpoint && k < settings.increments)
      checkpoint->maybe_save(sim, [&] {
        res.seconds = elapsed();
        return res.to_json();
      });
  }
  res.seconds = elapsed();
  return res;
}

std::vector<ReloadResult> run_yield_probing(const Simulation& unloaded,
                                            const loading::YieldProbing& prog,
                                            const YieldSettings& settings, const Campaign& campaign,
                                            const CampaignOptions& options, CampaignReport* report) {
  prog.validate("yield");
  settings.validate("yield");
  const std::vector<double> dirs = prog.directions();
  std::vector<CampaignRun> runs;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const double th = dirs[k];
    const std::string key = Campaign::numbered_key("reload_", k);
    runs.push_back({key, [&unloaded, &prog, &settings, &campaign, th, key] {
                      RunCheckpoint cp = campaign.checkpoint(key);
                      return run_reload(unloaded, prog, th, settings, &cp).to_json();
                    }});
  }
  return campaign.run_decoded<ReloadResult>(runs, options, report);
}

}  // namespace soilprobe::dem

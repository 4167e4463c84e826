#include "dem/stair_test.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "common/error.hpp"
#include "common/log.hpp"
#include "dem/stress_probe.hpp"

namespace soilprobe::dem {

void StairSettings::validate(const std::string& where) const {
  loading.validate(where);
  loading.relaxation.validate(where);
  if (increments_per_half_step < 1)
    throw InputError(describe_bad_value(where, "increments", ">= 1 ramps per half step",
                                        std::to_string(increments_per_half_step)));
  if (reference_increments < 2)
    throw InputError(describe_bad_value(where, "reference-increments", ">= 2 ramps",
                                        std::to_string(reference_increments)));
}

nlohmann::json StairSettings::to_json() const {
  return {{"alpha4", loading.alpha4},
          {"relaxation", loading.relaxation.to_json()},
          {"require_equilibrium", loading.require_equilibrium},
          {"increments_per_half_step", increments_per_half_step},
          {"reference_increments", reference_increments}};
}

nlohmann::json StairPathResult::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows) rs.push_back({r.p_Pa, r.q_Pa, r.e, r.gamma});
  return {{"step_Pa", step_Pa},          {"stairs", stairs},
          {"rows", rs},                  {"ramp_steps", cost.ramp_steps},
          {"relax_steps", cost.relax_steps}, {"seconds", seconds}};
}

StairPathResult StairPathResult::from_json(const nlohmann::json& j) {
  StairPathResult r;
  r.step_Pa = j.at("step_Pa");
  r.stairs = j.at("stairs");
  for (const auto& x : j.at("rows"))
    r.rows.push_back(schema::StairPathRow{r.step_Pa, x.at(0), x.at(1), x.at(2), x.at(3)});
  r.cost.ramp_steps = j.at("ramp_steps");
  r.cost.relax_steps = j.at("relax_steps");
  r.cost.converged = true;
  r.seconds = j.at("seconds");
  return r;
}

namespace {

// Walks a clone of `start` through `targets` (each reached by one ramp + relaxation) and
// records the equilibrium state after each. With a checkpoint, the walk saves its state and
// rows after each point (at most every interval of the checkpoint) and a walk that finds a
// checkpoint of its inputs continues from it: the rows are the same bits as those of an
// uninterrupted walk (the state file restores every derivative and spring).
StairPathResult walk(const Simulation& start, const std::vector<loading::StressPoint>& targets,
                     double step_Pa, int stairs, const StairSettings& settings,
                     const std::string& what, RunCheckpoint* checkpoint) {
  const auto clock0 = std::chrono::steady_clock::now();
  StairPathResult res;
  res.step_Pa = step_Pa;
  res.stairs = stairs;
  Simulation sim = start;
  sim.set_threads(1);  // one core per run: the campaign runs the paths in parallel
  double seconds_before = 0.0;
  if (checkpoint) {
    if (const auto saved = checkpoint->resume(sim)) {
      res = StairPathResult::from_json(*saved);
      if (res.rows.empty() || res.rows.size() > targets.size() + 1 || res.step_Pa != step_Pa)
        throw ComputationError(checkpoint->progress_file().string() +
                               ": a checkpoint of another path (" + std::to_string(res.rows.size()) +
                               " rows); delete it");
      seconds_before = res.seconds;
      spdlog::info("{}: resuming after point {} of {} (checkpoint {})", what, res.rows.size() - 1,
                   targets.size(), checkpoint->progress_file().filename().string());
    }
  }
  if (res.rows.empty()) {
    const loading::StressPoint s0 = demanded_stress_point(sim);
    res.rows.push_back({step_Pa, s0.p_Pa, s0.q_Pa, 0.0, 0.0});
  }
  auto elapsed = [&] {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  };
  for (std::size_t k = res.rows.size() - 1; k < targets.size(); ++k) {
    char w[160];
    std::snprintf(w, sizeof w, "%s, point %zu of %zu (p, q) = (%.6g, %.6g) Pa", what.c_str(), k + 1,
                  targets.size(), targets[k].p_Pa, targets[k].q_Pa);
    res.cost.add(ramp_and_relax(sim, targets[k], settings.loading, w));
    const auto [e, g] = frame_strain(start, sim);
    res.rows.push_back({step_Pa, targets[k].p_Pa, targets[k].q_Pa, e, g});
    if (checkpoint && k + 1 < targets.size())
      checkpoint->maybe_save(sim, [&] {
        res.seconds = elapsed();
        return res.to_json();
      });
  }
  res.seconds = elapsed();
  return res;
}

}  // namespace

StairPathResult run_reference_path(const Simulation& start, const loading::StairPath& prog,
                                   const StairSettings& settings, RunCheckpoint* checkpoint) {
  prog.validate("stairs");
  settings.validate("stairs");
  const loading::StressPoint b = demanded_stress_point(start);
  std::vector<loading::StressPoint> targets;
  const int n = settings.reference_increments;
  for (int k = 1; k <= n; ++k) {
    const double t = prog.extent_Pa * k / n;
    targets.push_back({b.p_Pa + t, b.q_Pa + t});
  }
  return walk(start, targets, 0.0, 0, settings, "stairs: proportional reference", checkpoint);
}

StairPathResult run_stair_path(const Simulation& start, const loading::StairPath& prog,
                               double step_Pa, const StairSettings& settings,
                               RunCheckpoint* checkpoint) {
  prog.validate("stairs");
  settings.validate("stairs");
  const int stairs = prog.stairs(step_Pa);
  const double ds = prog.extent_Pa / stairs;
  const loading::StressPoint b = demanded_stress_point(start);
  const int m = settings.increments_per_half_step;
  std::vector<loading::StressPoint> targets;
  for (int k = 1; k <= stairs; ++k) {
    const double p_from = b.p_Pa + (k - 1) * ds, q_from = b.q_Pa + (k - 1) * ds;
    for (int i = 1; i <= m; ++i) targets.push_back({p_from + ds * i / m, q_from});  // isotropic
    for (int i = 1; i <= m; ++i) targets.push_back({p_from + ds, q_from + ds * i / m});  // shear
  }
  char what[96];
  std::snprintf(what, sizeof what, "stairs: step %.6g Pa", ds);
  return walk(start, targets, ds, stairs, settings, what, checkpoint);
}

std::vector<StairPathResult> run_stairs(const Simulation& start, const loading::StairPath& prog,
                                        const StairSettings& settings, const Campaign& campaign,
                                        const CampaignOptions& options, CampaignReport* report) {
  prog.validate("stairs");
  settings.validate("stairs");
  std::vector<CampaignRun> runs;
  // Every path keeps a checkpoint in the campaign's folder (the 0.01 p0 path of the paper's
  // series walks 80 relaxed points), removed when its result is stored.
  runs.push_back({"reference", [&] {
                    RunCheckpoint cp = campaign.checkpoint("reference");
                    return run_reference_path(start, prog, settings, &cp).to_json();
                  }});
  // A stair path is named by its number of stairs (the step it walks is extent / stairs), not
  // by its place in the list: a campaign extended by smaller steps reuses the paths it has.
  std::vector<int> named;
  for (double step : prog.steps_Pa) {
    const int stairs = prog.stairs(step);
    if (std::find(named.begin(), named.end(), stairs) != named.end())
      throw InputError("stairs: two step sizes give the same " + std::to_string(stairs) +
                       " stairs over the extent " + std::to_string(prog.extent_Pa) +
                       " Pa; give distinct steps");
    named.push_back(stairs);
    const std::string key = Campaign::numbered_key("stairs_", static_cast<std::size_t>(stairs), 4);
    runs.push_back({key, [&start, &prog, &settings, &campaign, step, key] {
                      RunCheckpoint cp = campaign.checkpoint(key);
                      return run_stair_path(start, prog, step, settings, &cp).to_json();
                    }});
  }
  return campaign.run_decoded<StairPathResult>(runs, options, report);
}

}  // namespace soilprobe::dem

// soilprobe yield: Tatsuoka's yield-surface procedure on a DEM sample (paper "Yield
// function"; docs/dem-experiments.md; dem/yield_probe.hpp). The same options, files and columns as
// `soilprobe drive yield`, so `soilprobe calibrate --yield` reads either:
//
//   soilprobe yield --state sample/ --p 160e3 --q 80e3 --unload 0.1 --reload 0.3 --directions 24
//       -> yield.csv (the reload curves), yield_points.csv (one row per direction: the
//          yield point by the compliance ratio --yield-ratio, as the point driver finds it),
//          summary.json (+ the slope-change test of calibration/yield_detection.hpp per
//          direction: a sharp kink or a smooth softening)
//
// The sample is loaded at constant lateral stress to (p, q), unloaded by dp = dq = -unload p,
// relaxed (that state is cached), and every reload direction is an independent run from a
// clone of it: a parallel, resumable campaign (`--workers`, `--max-runs`, `mpirun -n K`).
#include <cmath>

#include "app/dem_experiment_options.hpp"
#include "calibration/yield_detection.hpp"
#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "dem/yield_probe.hpp"

namespace {

using namespace soilprobe;
namespace fs = std::filesystem;

class YieldCommand final : public cli::Command {
 public:
  std::string name() const override { return "yield"; }
  std::string summary() const override {
    return "load-unload-reload of a DEM sample in several directions (Tatsuoka's yield-surface "
           "procedure), yield points by the change of slope";
  }
  void add_options(cli::CommandOptions& o) override {
    dem_.add(o, true);
    o.add("p", p_, "mean stress p of the yield point reached by loading [Pa] (0: 160e3)", 0.0, 1e12);
    o.add("q", q_, "deviatoric stress q of the yield point [Pa] (-1: 0.5 p)", -1.0, 1e12);
    o.add("unload", unload_, "unloading Delta_p = Delta_q, relative to p", 0.0, 0.99);
    o.add("reload", reload_, "reload length |d sigma| in (p, q), relative to p", 1e-9, 10.0);
    o.add("directions", directions_, "number of reload directions (0: 24)", 0, 100000);
    o.add("yield-ratio", yield_ratio_,
          "compliance ratio marking the yield point on a reload curve", 1.0 + 1e-9, 1e6);
    o.add("increments", increments_, "DEM: ramps (each relaxed) per reload (0: 12)", 0, 100000);
  }

  int run(const cli::CommandContext& ctx) override {
    const fs::path state_file = dem_.state_file();
    Provenance prov = ctx.provenance();
    prov.add_input(state_file);

    loading::YieldProbing prog;
    prog.yield_point.p_Pa = p_ > 0 ? p_ : 160e3;
    prog.yield_point.q_Pa = q_ >= 0 ? q_ : 0.5 * prog.yield_point.p_Pa;
    prog.unload_Pa = unload_ * prog.yield_point.p_Pa;
    prog.reload_length_Pa = reload_ * prog.yield_point.p_Pa;
    prog.yield_compliance_ratio = yield_ratio_;
    const int n = directions_ > 0 ? directions_ : 24;
    for (int k = 0; k < n; ++k) prog.reload_directions_rad.push_back(2.0 * kPi * k / n);
    prog.validate("yield");

    dem::YieldSettings settings;
    settings.loading = dem_.probe_settings().loading;
    settings.increments = increments_ > 0 ? increments_ : 12;
    settings.validate("yield");

    const dem::LoadingSettings approach = dem_.approach_settings();
    const loading::StressPoint u = prog.unloaded_point();
    const nlohmann::json start_key = {
        {"state_sha256", prov.inputs.back().sha256}, {"yield_p_Pa", prog.yield_point.p_Pa},
        {"yield_q_Pa", prog.yield_point.q_Pa},        {"unload_Pa", prog.unload_Pa},
        {"approach_alpha4", approach.alpha4},         {"criterion", approach.relaxation.to_json()},
        {"control", dem_.control_json()}, {"version", version_string()}};
    const std::string start_fp = sha256_hex(start_key.dump());
    const dem::Simulation unloaded = app::cached_start_state(ctx.out / "runs", start_fp, [&](dem::RunCheckpoint& checkpoint) {
      dem::Simulation sim = dem_.load_start(state_file);
      sim.set_threads(dem_.worker_count());
      spdlog::info("yield: loading the sample to (p, q) = ({:.6g}, {:.6g}) Pa", prog.yield_point.p_Pa,
                   prog.yield_point.q_Pa);
      dem::bring_to_stress(sim, prog.yield_point, approach, {}, &checkpoint);
      if (prog.unload_Pa > 0) {
        spdlog::info("yield: unloading to (p, q) = ({:.6g}, {:.6g}) Pa", u.p_Pa, u.q_Pa);
        dem::ramp_and_relax(sim, u, approach, "yield: unloading");
      }
      return sim;
    });

    const nlohmann::json key = {{"start", start_fp}, {"settings", settings.to_json()},
                                {"reload_Pa", prog.reload_length_Pa}, {"directions", n}};
    const dem::Campaign campaign(ctx.out / "runs", sha256_hex(key.dump()));
    Progress progress("yield", n);
    dem::CampaignOptions o = dem_.campaign_options();
    o.progress = [&](int done, int) { progress.update(done); };
    dem::CampaignReport rep;
    const std::vector<dem::ReloadResult> curves = dem::run_yield_probing(unloaded, prog, settings, campaign, o, &rep);
    progress.finish();
    spdlog::info("yield: {} reloads computed, {} reused, {} gathered from other ranks, {} pending",
                 rep.computed, rep.reused, rep.gathered, rep.pending);
    const app::MpiSession& mpi = app::MpiSession::get();
    const bool complete = mpi.broadcast(rep.pending == 0 ? "1" : "0") == "1";
    if (mpi.rank() != 0) return 0;
    if (!complete) {
      spdlog::warn("yield: {} of {} reloads pending (--max-runs); rerun to finish", rep.pending, n);
      return 0;
    }

    CsvTable table = schema::yield_table();
    CsvTable points = schema::yield_point_table();
    nlohmann::json verdicts = nlohmann::json::array();
    int found = 0, sharp = 0, incomplete = 0;
    long steps = 0;
    double seconds = 0;
    for (const auto& c : curves) {
      for (const auto& r : c.rows) table.add_row(r.values());
      const YieldPointEstimate y = c.yield_point(prog.yield_compliance_ratio);
      found += y.found;
      incomplete += !c.complete;
      points.add_row(schema::YieldPointRow{c.theta_deg, y.reload_Pa, y.p_Pa, y.q_Pa, y.found ? 1.0 : 0.0,
                                           c.reached_Pa()}
                         .values());
      // The slope-change test (calibration/yield_detection.hpp) on |d eps| along the reload,
      // the measure `calibrate --yield` uses; it needs enough points on both sides of a kink.
      calibration::ReloadCurve rc;
      rc.theta_rad = deg_to_rad(c.theta_deg);
      for (const auto& r : c.rows) {
        rc.x.push_back(r.reload_Pa);
        rc.y.push_back(std::hypot(r.de, r.dgamma));
      }
      nlohmann::json v = {{"theta_deg", c.theta_deg}, {"complete", c.complete}};
      try {
        const calibration::YieldVerdict yv = calibration::detect_yield(rc);
        sharp += yv.sharp;
        v["slope_change"] = yv.to_json();
      } catch (const InputError& e) {
        v["slope_change"] = e.what();
      }
      if (!c.complete) v["stopped_by"] = c.stopped_by;
      verdicts.push_back(v);
      steps += c.cost.ramp_steps + c.cost.relax_steps;
      seconds += c.seconds;
    }
    table.write(ctx.out / schema::kYieldCsv, prov);
    points.write(ctx.out / schema::kYieldPointsCsv, prov);
    const nlohmann::json summary = {{schema::key::program, "yield"},
                                    {schema::key::material, "dem"},
                                    {"yield_points_found", found},
                                    {"sharp_yield_points", sharp},
                                    {"reloads_stopped_early", incomplete},
                                    {"directions", n},
                                    {"p_Pa", prog.yield_point.p_Pa},
                                    {"q_Pa", prog.yield_point.q_Pa},
                                    {"unloaded_p_Pa", u.p_Pa},
                                    {"unloaded_q_Pa", u.q_Pa},
                                    {"strain_measure", "walls"},
                                    {"alpha4", settings.loading.alpha4},
                                    {"void_ratio", unloaded.void_ratio()},
                                    {"particles", unloaded.size()},
                                    {"dem_steps", steps},
                                    {"run_cpu_seconds", seconds},
                                    {"directions_detail", verdicts}};
    write_json_result(ctx.out / schema::kSummaryJson, summary, prov);
    spdlog::info("yield: {} of {} directions with a yield point (compliance ratio {}), {} sharp; wrote {}",
                 found, n, prog.yield_compliance_ratio, sharp, ctx.out.string());
    return 0;
  }

 private:
  app::DemExperimentOptions dem_;
  double p_ = 0.0, q_ = -1.0, unload_ = 0.1, reload_ = 0.3, yield_ratio_ = 2.0;
  int directions_ = 0, increments_ = 0;
};

SOILPROBE_REGISTER_COMMAND(YieldCommand);

}  // namespace

// soilprobe stairs: the superposition test of a DEM sample (paper "Superposition
// principle"; docs/dem-experiments.md; dem/stair_test.hpp). The same options, files and columns as
// `soilprobe drive stairs`, so `soilprobe calibrate --stairs` reads either:
//
//   soilprobe stairs --state sample/ --p 640e3 --extent 0.4 --steps 0.4,0.2,0.1,0.05
//       -> stairs.csv (step_Pa, step_over_p0, stairs, delta_eps, + DEM columns),
//          stair_paths.csv (every path, the reference with step_Pa = 0), summary.json
//          (delta_eps_intercept, delta_eps_slope_per_Pa: Delta_eps extrapolated to step 0)
//   ... --quasi-static-check   -> also quasi_static_check.json (t0 vs t0/2, every path point)
//
// The reference and every step size are independent runs from clones of the relaxed start
// state: a parallel, resumable campaign (`--workers`, `--max-runs`, `mpirun -n K`).
#include <algorithm>
#include <cmath>

#include "app/dem_experiment_options.hpp"
#include "calibration/superposition.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "dem/quasi_static_check.hpp"
#include "dem/stair_test.hpp"

namespace {

using namespace soilprobe;
namespace fs = std::filesystem;

// Delta_eps of every stair path against the reference (calibration/superposition.hpp).
std::vector<double> deviations(const std::vector<dem::StairPathResult>& paths) {
  calibration::StrainPath ref;
  for (const auto& r : paths[0].rows) {
    ref.e.push_back(r.e);
    ref.gamma.push_back(r.gamma);
  }
  for (std::size_t i = 1; i < ref.e.size(); ++i)
    if ((ref.e[i] - ref.e[i - 1]) * (ref.e.back() - ref.e.front()) <= 0) {
      spdlog::warn("stairs: the volumetric strain of the proportional path is not monotonic "
                   "(point {}): gamma0(e) is read on the path sorted by e", i);
      break;
    }
  std::vector<double> out;
  for (std::size_t k = 1; k < paths.size(); ++k) {
    calibration::StrainPath st;
    for (const auto& r : paths[k].rows) {
      st.e.push_back(r.e);
      st.gamma.push_back(r.gamma);
    }
    out.push_back(calibration::max_strain_deviation(st, ref));
  }
  return out;
}

// The extrapolation to zero step as `drive stairs` does it (constitutive/point_driver.cpp):
// a least-squares line through the smaller half of the step sizes (at least two), because
// Delta_eps is linear in the step only asymptotically. Returns (intercept, slope).
std::pair<double, double> small_step_line(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<std::size_t> order(x.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  const std::size_t n = std::min(order.size(), std::max<std::size_t>(2, (order.size() + 1) / 2));
  if (n < 2) return {y.front(), 0.0};
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += x[order[k]];
    my += y[order[k]];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sxy += (x[order[k]] - mx) * (y[order[k]] - my);
    sxx += (x[order[k]] - mx) * (x[order[k]] - mx);
  }
  const double slope = sxx > 0 ? sxy / sxx : 0.0;
  return {my - slope * mx, slope};
}

class StairsCommand final : public cli::Command {
 public:
  std::string name() const override { return "stairs"; }
  std::string summary() const override {
    return "superposition test of a DEM sample: stair-like paths of several step sizes "
           "against the proportional path, Delta_eps extrapolated to zero step";
  }
  void add_options(cli::CommandOptions& o) override {
    dem_.add(o, true);
    o.add("p", p_, "mean stress p0 [Pa] where the paths start (0: 640e3)", 0.0, 1e12);
    o.add("q", q_, "deviatoric stress q [Pa] where the paths start (-1: 0)", -1.0, 1e12);
    o.add("extent", extent_, "total dp = total dq of the path, relative to p0", 1e-9, 10.0);
    o.add("steps", steps_, "step sizes Delta_sigma, relative to p0 (0.4,0.2,... or 0.4 0.2 ...)");
    o.add("increments", increments_, "DEM: ramps (each relaxed) per isotropic or shear half step (0: 1)",
          0, 100000);
    o.add("reference-increments", reference_increments_,
          "DEM: ramps (each relaxed) of the proportional reference path", 2, 100000);
  }

  int run(const cli::CommandContext& ctx) override {
    const fs::path state_file = dem_.state_file();
    Provenance prov = ctx.provenance();
    prov.add_input(state_file);

    loading::StairPath prog;
    prog.from.p_Pa = p_ > 0 ? p_ : 640e3;
    prog.from.q_Pa = q_ >= 0 ? q_ : 0.0;
    prog.extent_Pa = extent_ * prog.from.p_Pa;
    prog.steps_Pa.clear();
    for (double s : steps_) prog.steps_Pa.push_back(s * prog.from.p_Pa);
    prog.validate("stairs");

    dem::StairSettings settings;
    settings.loading = dem_.probe_settings().loading;
    settings.increments_per_half_step = increments_ > 0 ? increments_ : 1;
    settings.reference_increments = reference_increments_;
    settings.validate("stairs");

    const dem::LoadingSettings approach = dem_.approach_settings();
    const nlohmann::json start_key = {
        {"state_sha256", prov.inputs.back().sha256}, {"p_Pa", prog.from.p_Pa}, {"q_Pa", prog.from.q_Pa},
        {"approach_alpha4", approach.alpha4}, {"criterion", approach.relaxation.to_json()},
        {"control", dem_.control_json()}, {"version", version_string()}};
    const std::string start_fp = sha256_hex(start_key.dump());
    const dem::Simulation start = app::cached_start_state(ctx.out / "runs", start_fp, [&](dem::RunCheckpoint& checkpoint) {
      dem::Simulation sim = dem_.load_start(state_file);
      sim.set_threads(dem_.worker_count());
      spdlog::info("stairs: bringing the sample to (p, q) = ({:.6g}, {:.6g}) Pa", prog.from.p_Pa,
                   prog.from.q_Pa);
      dem::bring_to_stress(sim, prog.from, approach, {}, &checkpoint);
      return sim;
    });

    const app::MpiSession& mpi = app::MpiSession::get();
    const bool writer = mpi.rank() == 0;
    auto campaign = [&](const dem::StairSettings& s, const std::string& sub, bool& complete) {
      // Not the step list: every path is a run named by its stairs count (dem::run_stairs), so
      // adding a step size computes that path only.
      const nlohmann::json key = {{"start", start_fp}, {"settings", s.to_json()},
                                  {"extent_Pa", prog.extent_Pa}};
      const dem::Campaign c(ctx.out / sub, sha256_hex(key.dump()));
      const int total = static_cast<int>(prog.steps_Pa.size()) + 1;
      Progress progress("stairs " + sub, total);
      dem::CampaignOptions o = dem_.campaign_options();
      o.progress = [&](int done, int) { progress.update(done); };
      dem::CampaignReport rep;
      auto r = dem::run_stairs(start, prog, s, c, o, &rep);
      progress.finish();
      spdlog::info("stairs {}: {} paths computed, {} reused, {} gathered from other ranks, {} pending", sub,
                   rep.computed, rep.reused, rep.gathered, rep.pending);
      complete = mpi.broadcast(rep.pending == 0 ? "1" : "0") == "1";
      if (!complete && writer)
        spdlog::warn("stairs {}: {} of {} paths pending (--max-runs); rerun to finish", sub, rep.pending, rep.runs);
      return r;
    };
    bool complete = false;
    const std::vector<dem::StairPathResult> paths = campaign(settings, "runs", complete);
    if (!complete) return 0;
    std::vector<dem::StairPathResult> half;
    if (dem_.quasi_static_check) {
      dem::StairSettings h = settings;
      h.loading.alpha4 *= 0.5;
      half = campaign(h, "runs_half_t0", complete);
    }
    if (!writer) return 0;

    const std::vector<double> dev = deviations(paths);
    std::vector<std::string> cols = schema::stairs_columns();
    for (const char* c : {"ramp_steps", "relax_steps", "seconds"}) cols.push_back(c);
    CsvTable stairs(cols);
    CsvTable path_table = schema::stair_path_table();
    for (const auto& r : paths[0].rows) path_table.add_row(r.values());
    std::vector<double> xs;
    for (std::size_t k = 1; k < paths.size(); ++k) {
      const auto& p = paths[k];
      std::vector<double> v = schema::StairsRow{p.step_Pa, p.step_Pa / prog.from.p_Pa,
                                                static_cast<double>(p.stairs), dev[k - 1]}
                                  .values();
      for (double x : {static_cast<double>(p.cost.ramp_steps), static_cast<double>(p.cost.relax_steps),
                       p.seconds})
        v.push_back(x);
      stairs.add_row(v);
      for (const auto& r : p.rows) path_table.add_row(r.values());
      xs.push_back(p.step_Pa);
      spdlog::info("stairs: step {:.4g} p0 ({} stairs): Delta_eps = {:.4e}", p.step_Pa / prog.from.p_Pa,
                   p.stairs, dev[k - 1]);
    }
    stairs.write(ctx.out / schema::kStairsCsv, prov);
    path_table.write(ctx.out / schema::kStairPathsCsv, prov);

    const auto [intercept, slope] = small_step_line(xs, dev);
    nlohmann::json summary = {{schema::key::program, "stairs"},
                              {schema::key::material, "dem"},
                              {schema::key::delta_eps_intercept, intercept},
                              {schema::key::delta_eps_slope_per_Pa, slope},
                              {"p0_Pa", prog.from.p_Pa},
                              {"q0_Pa", prog.from.q_Pa},
                              {"extent_Pa", prog.extent_Pa},
                              {"strain_measure", "walls"},
                              {"alpha4", settings.loading.alpha4},
                              {"void_ratio", start.void_ratio()},
                              {"particles", start.size()}};
    if (xs.size() >= 3)  // the full least-squares fit with the intercept's interval
      summary["extrapolation_all_steps"] = calibration::extrapolate_to_zero_step(xs, dev).to_json(0.0);
    long steps = 0;
    double seconds = 0;
    for (const auto& p : paths) {
      steps += p.cost.ramp_steps + p.cost.relax_steps;
      seconds += p.seconds;
    }
    summary["dem_steps"] = steps;
    summary["run_cpu_seconds"] = seconds;
    spdlog::info("stairs: Delta_eps extrapolated to step 0: {:.3e}", intercept);

    if (dem_.quasi_static_check && complete) {
      std::vector<std::pair<double, double>> a, b;
      for (std::size_t k = 0; k < paths.size(); ++k)
        for (std::size_t i = 0; i < paths[k].rows.size() && i < half[k].rows.size(); ++i) {
          a.emplace_back(paths[k].rows[i].e, paths[k].rows[i].gamma);
          b.emplace_back(half[k].rows[i].e, half[k].rows[i].gamma);
        }
      const dem::QuasiStaticCheck qs = dem::compare_responses(a, b);
      write_json_result(ctx.out / "quasi_static_check.json", qs.to_json(), prov);
      summary["quasi_static_relative_change"] = qs.relative_change;
      summary["quasi_static_ok"] = qs.passed;
      spdlog::info("stairs: quasi-static check: relative change {:.3g} with t0/2 ({})", qs.relative_change,
                   qs.passed ? "below 5 %" : "NOT below 5 %: raise --alpha4");
    }
    write_json_result(ctx.out / schema::kSummaryJson, summary, prov);
    spdlog::info("stairs: wrote {}", ctx.out.string());
    return 0;
  }

 private:
  app::DemExperimentOptions dem_;
  double p_ = 0.0, q_ = -1.0, extent_ = 0.4;
  std::vector<double> steps_{0.4, 0.2, 0.1, 0.05, 0.02, 0.01};
  int increments_ = 0, reference_increments_ = 20;
};

SOILPROBE_REGISTER_COMMAND(StairsCommand);

}  // namespace

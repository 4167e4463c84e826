// soilprobe run: the paper's whole study as one resumable pipeline (docs/pipeline.md):
//
//   sample -> DEM biaxial tests at several lateral pressures -> DEM probe campaign
//   (envelopes at several (p, q) states) -> DEM stair and yield tests -> calibration
//   -> point driver and FE biaxial tests with the calibrated laws -> report
//
// Every stage is a set of independent runs of the other subcommands, each in its own
// folder of the run folder (common/pipeline.hpp): a rerun skips what is up to date (same
// arguments, inputs and code of the modules the subcommand runs, common/code_fingerprint.hpp),
// a killed run resumes where it stopped. With `--config pipeline.toml`, the table [run]
// configures this command and every other table ([sample], [probe], [fem], ...) reaches
// the subcommand of its name, so one file describes a whole campaign.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "common/cli.hpp"
#include "common/code_fingerprint.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/pipeline.hpp"
#include "constitutive/material_registry.hpp"
#include "common/progress.hpp"

namespace {
namespace fs = std::filesystem;
using soilprobe::pipeline::Job;
using soilprobe::pipeline::Stage;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
std::string kpa_label(double pa) { return num(pa / 1e3) + "kPa"; }

/// The folder name of a law: its name, or umat_<CMNAME> for umat:LIB.so:CMNAME[:NSTATV]
/// (whose name holds a path).
std::string law_folder(const std::string& law) {
  if (law.rfind("umat:", 0) != 0) return law;
  std::vector<std::string> parts;
  std::size_t b = 0;
  for (std::size_t e; (e = law.find(':', b)) != std::string::npos; b = e + 1) parts.push_back(law.substr(b, e - b));
  parts.push_back(law.substr(b));
  std::size_t c = parts.size() - 1;
  if (c > 2 && !parts[c].empty() && parts[c].find_first_not_of("0123456789") == std::string::npos) --c;
  return "umat_" + parts[c];
}

class RunCommand final : public soilprobe::cli::Command {
 public:
  std::string name() const override { return "run"; }
  std::string summary() const override {
    return "the whole study, resumable: sample, DEM tests, calibration, driver, FE, report";
  }
  void add_options(soilprobe::cli::CommandOptions& o) override {
    o.flag("quick", quick_, "a CI-sized run (small sample, few directions, coarse mesh)");
    o.add("n", n_, "number of polygons of the sample", 4, 1000000);
    o.add("seed", seed_, "random seed of the (first) sample");
    o.add("samples", samples_, "number of samples (seeds seed, seed+1, ...), each with every DEM test", 1, 1000);
    o.add("lateral", lateral_, "lateral pressures of the biaxial tests [Pa]");
    o.add("axial-strain", axial_strain_, "final axial strain of the biaxial tests", 1e-6, 0.5);
    o.add("probe-p", probe_p_, "pressures p of the probe states [Pa]");
    o.add("probe-q-ratio", probe_q_ratio_, "stress ratios q/p of the probe states (one per p)");
    o.add("directions", directions_, "probe directions per envelope", 4, 720);
    o.add("amplitude", amplitude_, "probe amplitude relative to p", 1e-9, 0.1);
    o.add("strain-rate", strain_rate_, "axial strain rate of the DEM biaxial tests per t_s", 1e-12, 1e-2);
    o.add("damping", damping_,
          "reading of the paper's damping constants in the DEM experiments: 'rates' (adopted) or 'times' "
          "(docs/design.md, \"The damping constants\")")
        ->check(CLI::IsMember({"rates", "times"}));
    o.add("alpha1", alpha1_, "normal damping time t_n/t_s of the DEM experiments (< 0: from --damping)", -1.0, 1e6);
    o.add("alpha2", alpha2_, "tangential damping time t_t/t_s of the DEM experiments (< 0: from --damping)", -1.0, 1e6);
    o.add("alpha3", alpha3_, "wall damping time t_b/t_s of the DEM experiments (< 0: from --damping)", -1.0, 1e6);
    o.add("dt-ratio", dt_ratio_, "time step dt/t_s of the DEM experiments (< 0: from --damping)", -1.0, 1.0);
    o.add("hold", hold_, "hold of the drift-corrected probes [t_s] (0: relax each probe instead)", 0.0, 1e9);
    o.add("probe-alpha4", probe_alpha4_, "loading time t0/t_s of a probe ramp (the ramp lasts t0/2)", 1e-3, 1e9);
    o.add("stair-steps", stair_steps_, "step sizes of the DEM stair paths, relative to p0 = 640 kPa");
    o.add("yield-q-ratio", yield_q_ratio_, "q/p of the yield point of the yield probing (at p = 160 kPa)", 0.0, 0.99);
    o.add("relax-strain-rate", relax_strain_rate_,
          "relaxation of the DEM experiments: frame strain rate per t_s at which the sample is at rest", 0.0, 1.0);
    o.add("relax-max", relax_max_,
          "relaxation of the DEM experiments: give up after this time [t_s] (a state near a sample's peak creeps for long)",
          1.0, 1e12);
    o.add("laws", laws_, "material laws to calibrate, drive and run in the FE demo");
    o.add("workers", workers_, "runs at the same time (processes)", 1, 256);
    o.flag("no-fem", no_fem_, "skip the FE stage");
    o.flag("status", status_,
           "print what a run would do (each job up to date, to run and why, or waiting) and the "
           "time left, and run nothing");
    o.add("heartbeat", heartbeat_, "seconds between progress lines while jobs run", 0.1, 86400.0);
  }

  int run(const soilprobe::cli::CommandContext& ctx) override {
    if (quick_) apply_quick();
    validate();
    // The jobs run this executable's own file, even if build/bin/soilprobe is rebuilt while
    // the run lasts: their keys hold this build's code fingerprints (Pipeline::run).
    const fs::path exe = "/proc/self/exe";
    soilprobe::pipeline::Pipeline pipe(ctx.out, exe, [](const std::string& module) {
      return soilprobe::code_fingerprint(module);
    });
    pipe.set_heartbeat(heartbeat_);
    // Every job gets the configuration file too (its own table [subcommand] and the top-level
    // keys); its key holds what it reads of the file (cli::config_digest, once per
    // subcommand), not the whole file, so a changed [run] key reruns only the jobs whose
    // command line it changes.
    std::optional<fs::path> config_file;
    if (ctx.config_file) config_file = fs::absolute(*ctx.config_file);
    std::map<std::string, std::string> config_digests;
    std::set<std::string> available;
    for (const auto& c : soilprobe::cli::make_commands()) available.insert(c->name());
    auto have = [&](const std::string& cmd) {
      if (available.count(cmd)) return true;
      spdlog::warn("run: subcommand '{}' is not built in this version: its stage is skipped", cmd);
      return false;
    };
    auto append = [](std::vector<std::string>& a, std::initializer_list<const char*> more) {
      for (const char* x : more) a.emplace_back(x);
    };
    // Cores per job: the jobs of a stage share the machine's `workers` processes, so a stage
    // with fewer jobs than workers gives each job the spare cores (OpenMP threads of the DEM
    // force loop, parallel probe runs) and a full stage gives each job one core.
    auto cores_per_job = [&](std::size_t jobs) {
      if (quick_) return std::string("1");  // 25 polygons: threads cost more than they give
      return std::to_string(std::max<std::size_t>(1, static_cast<std::size_t>(workers_) /
                                                         std::max<std::size_t>(1, jobs)));
    };
    // A job's key holds the fingerprints of the code its subcommand (args[0]) runs.
    // Job costs (Pipeline::Job::cost: the time-left estimate and the longest-first start
    // order) are the seconds the default run's jobs took on the idle 2-core machine
    // (docs/pipeline.md, 16 Dec 2026), the DEM ones scaled by the number of grains (the cost
    // of a DEM step grows about linearly with N).
    const double per_grain = n_ / 400.0;
    auto job = [&](std::string label, std::vector<std::string> args, fs::path out, double cost) {
      std::vector<std::string> code = soilprobe::subcommand_code(args.front());
      std::string config;
      if (config_file) {
        auto it = config_digests.find(args.front());
        if (it == config_digests.end())
          it = config_digests.emplace(args.front(), soilprobe::cli::config_digest(*config_file, args.front())).first;
        config = it->second;
        args.insert(args.begin() + 1, {"--config", config_file->string()});
      }
      return Job{std::move(label), std::move(args), std::move(out), cost, {}, std::move(code), std::move(config)};
    };
    std::vector<std::string> done_stages;
    auto add = [&](Stage s) {
      if (s.jobs.empty()) return;
      done_stages.push_back(s.name);
      pipe.add_stage(std::move(s));
    };
    auto has_stage = [&](const std::string& s) {
      return std::find(done_stages.begin(), done_stages.end(), s) != done_stages.end();
    };
    auto deps = [&](std::initializer_list<const char*> names) {
      std::vector<std::string> d;
      for (const char* n : names)
        if (has_stage(n)) d.push_back(n);
      return d;
    };

    // 1. The samples: one by default; --samples K prepares K packings with the seeds
    // seed, seed+1, ... and runs every DEM experiment on each (folders s<seed>/...), so the
    // calibration pools the responses of K statistically equivalent samples.
    std::vector<unsigned long> seeds;
    for (int k = 0; k < samples_; ++k) seeds.push_back(seed_ + static_cast<unsigned long>(k));
    auto in_sample = [&](unsigned long seed, const std::string& path) {
      return samples_ == 1 ? path : "s" + std::to_string(seed) + "/" + path;
    };
    if (have("sample")) {
      Stage s{"sample", {}, {}};
      for (unsigned long seed : seeds) {
        std::vector<std::string> a{"sample", "--n", std::to_string(n_), "--seed", std::to_string(seed),
                                   "--threads", cores_per_job(seeds.size())};
        if (quick_) a.push_back("--quick");
        s.jobs.push_back(job("sample n=" + std::to_string(n_) + " seed=" + std::to_string(seed), a,
                             in_sample(seed, "sample"), quick_ ? 30.0 : 240.0 * per_grain));
      }
      add(std::move(s));
    }

    // 2. DEM experiments from cloned states of the samples. Each job reads its sample's
    // folder (relative to the run folder, where every job starts). They are independent of
    // each other, so they form ONE stage "dem" whose jobs share the workers (a biaxial test
    // and a probe campaign run side by side), the longest kinds first.
    // --quick: loose relaxation criteria (a 25-polygon packing rattles and never relaxes
    // to the strict defaults), short relaxations and fast ramps, for every DEM experiment.
    auto dem_quick_relaxation = [&]() -> std::vector<std::string> {
      if (!quick_) return {};
      return {"--relax-max", "400", "--relax-kinetic", "0.5", "--relax-unbalanced", "0.05",
              "--relax-wall", "0.05", "--approach-alpha4", "200", "--alpha4", "100"};
    };
    // The control parameters and relaxation of every DEM experiment of the full run
    // (docs/pipeline.md, "DEM settings of the default run"): the reading of the paper's
    // damping constants (--damping, with any explicit alpha or dt on top) and the frame
    // criterion of the relaxation. --quick keeps its own loose relaxation settings.
    // Stairs and yield steps are >= 1e3 times a probe's increment: their relaxations stop at
    // 10x the probes' frame strain rate.
    auto dem_control = [&]() -> std::vector<std::string> {
      // --quick tests the machinery on a loose 25-polygon packing, which under the weakly
      // damped contacts of the rates reading does not come to rest within the quick
      // relaxation limits (kinetic ratio ~1 after 400 t_s): it runs with the sample's own,
      // strongly damped control parameters.
      if (quick_) return {"--damping", "state"};
      std::vector<std::string> a{"--damping", damping_};
      const std::pair<const char*, double> overrides[] = {
          {"--alpha1", alpha1_}, {"--alpha2", alpha2_}, {"--alpha3", alpha3_}, {"--dt-ratio", dt_ratio_}};
      for (const auto& [flag, value] : overrides)
        if (value >= 0) {
          a.emplace_back(flag);
          a.push_back(num(value));
        }
      return a;
    };
    auto dem_common = [&](double strain_rate_factor = 1.0) -> std::vector<std::string> {
      std::vector<std::string> a = dem_control();
      if (quick_) return a;
      for (auto& x : std::vector<std::string>{"--relax-strain-rate", num(relax_strain_rate_ * strain_rate_factor),
                                              "--relax-wall", "1e-5", "--relax-max", num(relax_max_)})
        a.push_back(x);
      return a;
    };
    Stage dem{"dem", {}, {"sample"}};
    const std::size_t dem_jobs = seeds.size() * (probe_p_.size() + lateral_.size()) + 2;
    bool dem_biaxial = false, dem_probe = false, dem_stairs = false, dem_yield = false;
    if (has_stage("sample") && have("probe")) {
      Stage& s = dem;
      dem_probe = true;
      for (unsigned long seed : seeds)
        for (std::size_t k = 0; k < probe_p_.size(); ++k) {
          const double p = probe_p_[k], q = probe_q_ratio_[k] * p;
          std::vector<std::string> a{"probe", "--state", in_sample(seed, "sample"), "--p", num(p), "--q",
                                     num(q), "--directions", std::to_string(directions_), "--amplitude",
                                     num(amplitude_), "--workers",
                                     cores_per_job(dem_jobs)};
          // --quick: the probe amplitude is 0.1 p (apply_quick) because a probe's walls must
          // settle to 2 % of its increment, which the loose quick packing cannot do at 1e-4.
          for (auto& x : dem_quick_relaxation()) a.push_back(x);
          for (auto& x : dem_common()) a.push_back(x);
          if (!quick_)
            for (auto& x : std::vector<std::string>{"--hold", num(hold_), "--alpha4", num(probe_alpha4_)})
              a.push_back(x);
          // (cost: the approach ~260 s, then 6.8 s per probe per 500 t_s of ramp and hold)
          s.jobs.push_back(job("DEM envelope " + in_sample(seed, "") + "p=" + kpa_label(p) +
                                   " q/p=" + num(probe_q_ratio_[k]),
                               a, in_sample(seed, probe_folder(k)),
                               quick_ ? 20.0
                                      : (260.0 + 6.8 * (probe_alpha4_ / 2 + hold_) / 500.0 * (directions_ + 1)) *
                                            per_grain));
        }
    }
    if (has_stage("sample") && have("biaxial")) {
      Stage& s = dem;
      dem_biaxial = true;
      for (unsigned long seed : seeds)
        for (double p : lateral_) {
          std::vector<std::string> a{"biaxial", "--state", in_sample(seed, "sample"), "--lateral", num(p),
                                     "--axial-strain", num(axial_strain_), "--threads",
                                     cores_per_job(dem_jobs)};
          // --quick: a 10x faster axial rate and a faster approach; not quasi-static, but
          // the same machinery and files (the CI size).
          // The approach keeps the engine's default equilibrium thresholds (biaxial loosens
          // them only by looser --relax-* values): the loose quick sample still compacts there
          // (e 0.37 instead of 0.48 with the probes' loose thresholds, and a sane Poisson ratio).
          if (quick_)
            append(a, {"--strain-rate", "1e-4", "--increments", "50", "--relax-max", "4000",
                       "--approach-alpha4", "200", "--alpha4", "100"});
          else
            for (auto& x : std::vector<std::string>{"--strain-rate", num(strain_rate_), "--increments", "250"})
              a.push_back(x);
          // The damping times only: biaxial's approach keeps its own relaxation (above).
          for (auto& x : dem_control()) a.push_back(x);
          s.jobs.push_back(job("DEM biaxial " + in_sample(seed, "") + "lateral=" + kpa_label(p), a,
                               in_sample(seed, "dem/biaxial/" + kpa_label(p)),
                               quick_ ? 20.0 : 130.0 * per_grain * (axial_strain_ / 0.05) * (5e-6 / strain_rate_)));
        }
    }
    // Stairs and yield (on the first sample) use the option names of `soilprobe drive`'s
    // stairs/yield programs.
    if (has_stage("sample") && have("stairs")) {
      std::vector<std::string> a{"stairs", "--state", in_sample(seeds.front(), "sample")};
      // Three step sizes by default and a 4-ramp reference (228 s at N = 400; the series down
      // to 0.01 p0 costs 20 min of CPU, docs/dem-experiments.md): --stair-steps.
      std::string steps;
      for (double x : stair_steps_) steps += (steps.empty() ? "" : ",") + num(x);
      append(a, {"--steps"});
      a.push_back(steps);
      if (!quick_) append(a, {"--reference-increments", "4"});
      for (auto& x : dem_quick_relaxation()) a.push_back(x);
      for (auto& x : dem_common(10.0)) a.push_back(x);
      append(a, {"--workers"});
      a.push_back(cores_per_job(dem_jobs));
      // (cost: ~60 s per path and ~12 s per stair beyond the first, 16 Dec 2026 at N = 400)
      double stair_cost = 0.0;
      for (double x : stair_steps_) stair_cost += 60.0 + 12.0 * std::max(0.0, 0.4 / x - 1.0);
      dem.jobs.push_back(job("DEM stair paths", a, in_sample(seeds.front(), "dem/stairs"),
                             quick_ ? 20.0 : stair_cost * per_grain));
      dem_stairs = true;
    }
    if (has_stage("sample") && have("yield")) {
      std::vector<std::string> a{"yield", "--state", in_sample(seeds.front(), "sample")};
      if (quick_) append(a, {"--directions", "4"});  // 12 ramps each: calibrate needs >= 10 points
      // The yield point at q = yield_q_ratio p (the paper: 0.5, past this model's peak), unloaded
      // by 0.05 p and reloaded by 0.15 p, so that the reload at 90 deg stays below the peak
      // (q/p ~0.40; the default 0.1 / 0.3 from q = 0.3 p went past it and never relaxed), in 4
      // directions of 9 relaxed ramps (10 points per reload curve, what calibrate's yield
      // detection needs; the 24 x 12 default is ~300 relaxations).
      if (!quick_) {
        for (auto& x : std::vector<std::string>{"--p", "160e3", "--q", num(yield_q_ratio_ * 160e3), "--unload", "0.05", "--reload",
                                                "0.15", "--directions", "4", "--increments", "9"})
          a.push_back(x);
      }
      for (auto& x : dem_quick_relaxation()) a.push_back(x);
      for (auto& x : dem_common(10.0)) a.push_back(x);
      append(a, {"--workers"});
      a.push_back(cores_per_job(dem_jobs));
      dem.jobs.push_back(job("DEM yield probing", a, in_sample(seeds.front(), "dem/yield"), quick_ ? 20.0 : 390.0 * per_grain));
      dem_yield = true;
    }
    add(std::move(dem));

    // 3. Calibration of every law to the DEM responses of every sample.
    if (dem_probe && have("calibrate")) {
      auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
        return s;
      };
      std::vector<std::string> envelopes, biaxials;
      for (unsigned long seed : seeds)
        for (std::size_t k = 0; k < probe_p_.size(); ++k)
          envelopes.push_back(in_sample(seed, probe_folder(k) + "/envelope.csv"));
      // (The calibration is alone in its stage: its law fits use every worker.)
      std::vector<std::string> a{"calibrate", "--envelope", join(envelopes), "--laws", join(laws_),
                                 "--threads", std::to_string(workers_)};
      // --quick: a short global search of the law fits.
      if (quick_) append(a, {"--global-evaluations", "30"});
      if (dem_biaxial) {
        for (unsigned long seed : seeds)
          for (double p : lateral_)
            biaxials.push_back(in_sample(seed, "dem/biaxial/" + kpa_label(p) + "/biaxial.csv"));
        a.insert(a.end(), {"--biaxial", join(biaxials)});
      }
      if (dem_stairs) a.insert(a.end(), {"--stairs", in_sample(seeds.front(), "dem/stairs/stairs.csv")});
      if (dem_yield) a.insert(a.end(), {"--yield", in_sample(seeds.front(), "dem/yield/yield.csv")});
      add({"calibrate", {job("calibration", a, "calibration", quick_ ? 20.0 : 25.0 / std::min(workers_, 2))},
           deps({"dem"})});
    }
    const bool calibrated = has_stage("calibrate");
    auto props_args = [&](const std::string& law) -> std::vector<std::string> {
      (void)law;
      if (calibrated) return {"--props", "calibration/params.json"};
      return {};
    };

    // 4. The calibrated laws on the same loading programs: point driver and FE.
    if (have("drive")) {
      Stage s{"drive", {}, deps({"calibrate"})};
      for (const auto& law : laws_)
        for (double p : lateral_) {
          std::vector<std::string> a{"drive", "--material", law};
          for (auto& x : props_args(law)) a.push_back(x);
          for (auto& x : std::vector<std::string>{"biaxial", "--lateral", num(p), "--axial-strain",
                                                  num(axial_strain_)})
            a.push_back(x);
          s.jobs.push_back(job("driver " + law + " lateral=" + kpa_label(p), a,
                               "driver/" + law_folder(law) + "/" + kpa_label(p), 2.0));
        }
      add(std::move(s));
    }
    if (!no_fem_ && have("fem")) {
      Stage s{"fem", {}, deps({"calibrate"})};
      const double p = lateral_.front();
      for (const auto& law : laws_) {
        std::vector<std::string> a{"fem", "--material", law};
        for (auto& x : props_args(law)) a.push_back(x);
        for (auto& x : std::vector<std::string>{"--lateral", num(p), "--axial-strain",
                                                num(axial_strain_)})
          a.push_back(x);
        if (quick_)
          for (auto& x : std::vector<std::string>{"--nx", "4", "--ny", "8", "--steps", "40", "--no-vtu"})
            a.push_back(x);
        // (cost: the 8 x 16 mesh of the default run, 18 Dec 2026: Drucker–Prager 8 s, ep2z
        // and Wu–Bauer 13 s, von Wolffersdorff 35 s, whose start first keeps the stage at
        // its longest job instead of ~48 s)
        const double fe_cost = law == "drucker-prager" ? 8.0 : law == "von-wolffersdorff" ? 35.0 : 13.0;
        s.jobs.push_back(job("FE " + law + " lateral=" + kpa_label(p), a,
                             "fem/" + law_folder(law) + "/" + kpa_label(p), quick_ ? 5.0 : fe_cost));
      }
      add(std::move(s));
    }

    // 5. The report reads everything above.
    if (have("report")) {
      std::vector<std::string> all(done_stages.begin(), done_stages.end());
      add({"report", {job("report", {"report", "--run", "."}, "report", 10.0)}, all});
    }

    if (status_) return print_status(pipe, ctx.out);
    spdlog::info("run: {} stages into {} ({} worker(s))", pipe.stages().size(), ctx.out.string(),
                 workers_);
    const auto reports = pipe.run(workers_);
    int ran = 0, skipped = 0;
    for (const auto& r : reports) {
      spdlog::info("  {:12s} {} run, {} up to date, {:.1f} s", r.name, r.jobs_run, r.jobs_skipped,
                   r.seconds);
      ran += r.jobs_run;
      skipped += r.jobs_skipped;
    }
    spdlog::info("run: done ({} jobs run, {} up to date); report: {}", ran, skipped,
                 (ctx.out / "report" / "index.html").string());
    return 0;
  }

 private:
  // `run --status`: the dry run. Each job as run() would see it now, per stage, with the
  // seconds the finished ones took (what a campaign resumed over several sessions has cost
  // so far) and the time left by run()'s own estimate: the cost guesses of the jobs left,
  // rescaled by the measured seconds per unit of cost of the finished ones.
  int print_status(const soilprobe::pipeline::Pipeline& pipe, const fs::path& out) const {
    using State = soilprobe::pipeline::JobStatus::State;
    const auto all = pipe.status();
    int done = 0, to_run = 0, waiting = 0;
    double done_seconds = 0.0, done_cpu = 0.0, done_cost = 0.0, left_cost = 0.0;
    for (const auto& j : all) {
      if (j.state == State::kUpToDate) {
        ++done;
        done_seconds += j.seconds;
        done_cpu += std::max(0.0, j.cpu_seconds);
        done_cost += j.cost;
      } else {
        left_cost += j.cost;
        ++(j.state == State::kToRun ? to_run : waiting);
      }
    }
    const double rate = done_cost > 0.0 ? done_seconds / done_cost : 1.0;
    std::printf("run folder %s: %zu job(s) in %zu stage(s): %d up to date (%.1f s of job time, "
                "%.1f s of CPU), %d to run, %d waiting for earlier stages\n",
                out.string().c_str(), all.size(), pipe.stages().size(), done, done_seconds, done_cpu,
                to_run, waiting);
    if (pipe.in_use())
      std::printf("in use: a run works in this folder now (or jobs of a killed one still run), so a "
                  "job that 'did not finish' may be running\n");
    std::printf("time left: about %s on %d worker(s) (the jobs' cost guesses%s)\n",
                soilprobe::Progress::format_duration(left_cost * rate / workers_).c_str(), workers_,
                done_cost > 0.0 ? ", rescaled by the seconds of the finished jobs" : "");
    std::size_t k = 0, stage_no = 0;
    for (const auto& stage : pipe.stages()) {
      ++stage_no;
      std::printf("stage %zu/%zu '%s'\n", stage_no, pipe.stages().size(), stage.name.c_str());
      for (std::size_t n = 0; n < stage.jobs.size(); ++n, ++k) {
        const auto& j = all[k];
        if (j.state == State::kUpToDate && j.cpu_seconds >= 0.0)
          std::printf("  up to date  %s (%.1f s, %.1f s CPU, finished %s)\n", j.label.c_str(), j.seconds,
                      j.cpu_seconds, j.date.c_str());
        else if (j.state == State::kUpToDate)
          std::printf("  up to date  %s (%.1f s, finished %s)\n", j.label.c_str(), j.seconds, j.date.c_str());
        else
          std::printf("  %-10s  %s: %s\n", j.state == State::kToRun ? "to run" : "waiting", j.label.c_str(),
                      j.reason.c_str());
      }
    }
    return 0;
  }

  void apply_quick() {
    n_ = std::min(n_, 25);  // what `sample --quick` makes
    if (lateral_.size() > 1) lateral_.resize(1);
    if (probe_p_.size() > 1) {
      probe_p_.resize(1);
      probe_q_ratio_.resize(1);
    }
    directions_ = std::min(directions_, 8);
    samples_ = 1;
    amplitude_ = std::max(amplitude_, 0.1);  // see the probe stage
    axial_strain_ = std::min(axial_strain_, 0.02);
    // Of the default laws, Drucker-Prager and Wu-Bauer: on the quick run's noisy 25-polygon
    // data the ep2z fit through the point driver takes many minutes (failing updates substep
    // up to 1e5 times) and the von Wolffersdorff fit fails (Ceres: residual evaluation
    // failed). Laws given explicitly are kept.
    const std::vector<std::string> defaults{"drucker-prager", "ep2z", "wu-bauer", "von-wolffersdorff"};
    if (laws_ == defaults) laws_ = {"drucker-prager", "wu-bauer"};
  }
  void validate() const {
    auto positive = [](const std::vector<double>& v, const char* name) {
      if (v.empty()) throw soilprobe::InputError(std::string("option --") + name + ": expected at least one value");
      for (double x : v)
        if (!(x > 0) || !std::isfinite(x))
          throw soilprobe::InputError(std::string("option --") + name +
                                      ": expected positive pressures in Pa, got " + num(x));
    };
    positive(lateral_, "lateral");
    positive(probe_p_, "probe-p");
    if (probe_q_ratio_.size() != probe_p_.size())
      throw soilprobe::InputError("option --probe-q-ratio: expected one ratio per --probe-p value (" +
                                  std::to_string(probe_p_.size()) + "), got " +
                                  std::to_string(probe_q_ratio_.size()));
    for (double r : probe_q_ratio_)
      if (!(r >= 0 && r < 1))
        throw soilprobe::InputError("option --probe-q-ratio: expected 0 <= q/p < 1, got " + num(r));
    if (laws_.empty()) throw soilprobe::InputError("option --laws: expected at least one law");
    // Every law by its name now (and under --status), not at the calibration stage after
    // the whole DEM stage.
    for (const std::string& law : laws_) {
      if (law.rfind("umat:", 0) == 0) {
        const std::string rest = law.substr(5);
        const std::size_t colon = rest.find(':');
        const std::string lib = rest.substr(0, colon);
        if (lib.empty() || colon == std::string::npos || colon + 1 == rest.size())
          throw soilprobe::InputError("option --laws: '" + law + "': expected umat:LIB.so:CMNAME[:NSTATV]");
        if (!std::filesystem::exists(lib))
          throw soilprobe::InputError("option --laws: '" + law + "': the library '" + lib + "' does not exist");
        continue;
      }
      const auto& known = soilprobe::constitutive::builtin_materials();
      if (std::none_of(known.begin(), known.end(), [&](const auto& m) { return m.name == law; })) {
        std::string names;
        for (const auto& m : known) names += (names.empty() ? "" : ", ") + m.name;
        throw soilprobe::InputError("option --laws: unknown law '" + law + "' (expected one of " + names +
                                    ", or umat:LIB.so:CMNAME[:NSTATV])");
      }
    }
    if (stair_steps_.empty())
      throw soilprobe::InputError("option --stair-steps: expected at least one step size");
    for (double x : stair_steps_)
      if (!(x > 0 && x <= 0.4))
        throw soilprobe::InputError("option --stair-steps: expected step sizes in (0, 0.4] (relative to p0, "
                                    "the stairs' extent is 0.4 p0), got " + num(x));
  }
  std::string probe_folder(std::size_t k) const {
    return "dem/probe/p" + kpa_label(probe_p_[k]) + "_qp" + num(probe_q_ratio_[k]);
  }

  bool quick_ = false;
  int n_ = 400;
  unsigned long seed_ = 1;
  int samples_ = 1;
  std::vector<double> lateral_{80e3, 160e3, 320e3};
  double axial_strain_ = 0.05;
  double strain_rate_ = 5e-6;
  std::string damping_ = "rates";
  double alpha1_ = -1.0, alpha2_ = -1.0, alpha3_ = -1.0, dt_ratio_ = -1.0;
  // A ramp of 100 t_s and a hold of 400 t_s pass the t0/2 check (2.3 %); a hold of 200 t_s
  // after a 200 t_s ramp does not (8.4 %: the shear response is still growing).
  double hold_ = 400.0, probe_alpha4_ = 200.0;
  double relax_strain_rate_ = 1e-8;
  double relax_max_ = 20000.0;
  double yield_q_ratio_ = 0.2;
  std::vector<double> stair_steps_{0.4, 0.2, 0.1};
  std::vector<double> probe_p_{160e3};
  // q = 0.3 p: the paper's 0.45 is past the peak of this model's samples (q/p ~0.40 at
  // 160 kPa, docs/dem-experiments.md), where no relaxation ends.
  std::vector<double> probe_q_ratio_{0.225};
  int directions_ = 36;
  double amplitude_ = 1e-4;
  std::vector<std::string> laws_{"drucker-prager", "ep2z", "wu-bauer", "von-wolffersdorff"};
  int workers_ = 2;
  bool no_fem_ = false;
  bool status_ = false;
  double heartbeat_ = 30.0;
};

SOILPROBE_REGISTER_COMMAND(RunCommand);

}  // namespace

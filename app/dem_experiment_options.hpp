// Options shared by the DEM experiment subcommands (biaxial, probe, stairs, yield;
// docs/dem-experiments.md): the start state, the loading time, the relaxation criterion, the RVE,
// the parallel campaign. Their names mirror `soilprobe drive PROGRAM` where both exist.
#pragma once

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "app/campaign_mpi.hpp"
#include "common/cli.hpp"
#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/provenance.hpp"
#include "dem/campaign.hpp"
#include "dem/experiment_state.hpp"
#include "dem/state_file.hpp"
#include "dem/stress_probe.hpp"

namespace soilprobe::app {

struct DemExperimentOptions {
  std::string state;            ///< --state FILE|FOLDER
  double alpha4 = 400.0;        ///< t0 / t_s of a probe / step ramp
  double approach_alpha4 = 2000.0;  ///< t0 / t_s of the approach to the start stress
  double kinetic_ratio = 1e-7, unbalanced_ratio = 1e-8, wall_tolerance = 1e-8;
  double max_relax_ts = 3e4;
  double relax_strain_rate = 0.0;  ///< > 0: the frame criterion of dem/loading.hpp
  double rve_diameter = 16.0;   ///< in ell
  double hold = 0.0;            ///< > 0: drift-corrected probes held this long [t_s]
  int workers = 0;              ///< 0: the machine's cores
  long max_runs = -1;
  bool quasi_static_check = false;
  /// The reading of the paper's damping constants the experiment runs with
  /// (dem::DampingReading; docs/design.md, "The damping constants"): "rates" (adopted),
  /// "times", or "state" (the start state's own control parameters).
  std::string damping = "rates";
  /// Control parameters of the experiment on top of --damping (< 0: the reading's, or the
  /// state's under --damping state). The viscous stress of a test under a strain rate is
  /// ~ k_n rate t_s / alpha1 (docs/dem-experiments.md, "Damping").
  double alpha1 = -1.0, alpha2 = -1.0, alpha3 = -1.0, dt_ratio = -1.0;
  /// The time step of the "rates" reading: the step is limited by the contact stiffness there
  /// (docs/dem-experiments.md, "Damping": dt 0.02 t_s gives the same results, 0.04 is unstable).
  static constexpr double kRatesDtRatio = 0.01;
  /// Under "times" the step is this fraction of the largest stable one of the damping.
  static constexpr double kTimesDtFraction = 0.9;

  void add(cli::CommandOptions& o, bool campaign) {
    o.add("state", state, "start state: a DEM state file or a folder written by `soilprobe sample`");
    o.add("damping", damping,
          "reading of the paper's damping constants alpha1..3 = 0.1, 0.5, 0.001: 'rates' (gamma t_s, "
          "adopted: relaxation times 10, 2, 1000 t_s, dt 0.01 t_s), 'times' (t/t_s, overdamped, a tiny "
          "stable step) or 'state' (the start state's own)")
        ->check(CLI::IsMember({"rates", "times", "state"}));
    o.add("alpha1", alpha1, "normal damping time t_n/t_s of the experiment (< 0: from --damping)", -1.0, 1e9);
    o.add("alpha2", alpha2, "tangential damping time t_t/t_s of the experiment (< 0: from --damping)", -1.0, 1e9);
    o.add("alpha3", alpha3, "wall damping time t_b/t_s of the experiment (< 0: from --damping)", -1.0, 1e9);
    o.add("dt-ratio", dt_ratio, "time step dt/t_s of the experiment (< 0: from --damping)", -1.0, 1.0);
    o.add("alpha4", alpha4, "loading time t0/t_s of one stress ramp (the ramp lasts t0/2)", 1e-3, 1e9);
    o.add("approach-alpha4", approach_alpha4,
          "loading time t0/t_s of the ramps that bring the sample to the start stress", 1e-3, 1e9);
    o.add("relax-kinetic", kinetic_ratio, "relaxation: kinetic / elastic contact energy", 1e-300, 1.0);
    o.add("relax-unbalanced", unbalanced_ratio,
          "relaxation: mean unbalanced / mean contact force", 1e-300, 1.0);
    o.add("relax-wall", wall_tolerance, "relaxation: relative wall stress error", 1e-300, 1.0);
    o.add("relax-max", max_relax_ts, "relaxation: give up after this time / t_s", 1.0, 1e12);
    o.add("relax-strain-rate", relax_strain_rate,
          "relaxation: > 0 stops when the frame's strain changes by less than this per t_s (and the "
          "wall stresses hold --relax-wall), instead of the kinetic and unbalanced ratios",
          0.0, 1.0);
    o.add("rve-diameter", rve_diameter, "RVE diameter in units of ell (paper: 16)", 1e-3, 1e6);
    o.add("hold", hold,
          "probes: hold the target stress this long after the ramp [t_s] instead of relaxing to "
          "the criterion, and subtract the strain of an unloaded clone held as long (the creep); "
          "0: relax",
          0.0, 1e9);
    if (campaign) {
      o.add("workers", workers, "parallel runs on this machine (0: every core)", 0, 4096);
      o.add("max-runs", max_runs,
            "compute at most this many new runs and stop (resume later; < 0: all)", -1L, 1000000000L);
      o.flag("quasi-static-check", quasi_static_check,
             "repeat the runs with t0/2 and report the relative change (paper: below 5 %)");
    }
  }

  dem::RelaxationCriterion criterion() const {
    dem::RelaxationCriterion c = dem::experiment_equilibrium();
    c.kinetic_ratio = kinetic_ratio;
    c.unbalanced_ratio = unbalanced_ratio;
    c.wall_stress_tolerance = wall_tolerance;
    c.max_time_ratio = max_relax_ts;
    c.strain_rate = relax_strain_rate;
    return c;
  }
  dem::LoadingSettings approach_settings() const {
    dem::LoadingSettings s;
    s.alpha4 = approach_alpha4;
    s.relaxation = criterion();
    return s;
  }
  dem::ProbeSettings probe_settings(double alpha4_factor = 1.0) const {
    dem::ProbeSettings s;
    s.loading.alpha4 = alpha4 * alpha4_factor;
    s.loading.relaxation = criterion();
    s.rve_diameter_ell = rve_diameter;
    s.hold_ratio = hold;
    return s;
  }
  /// --workers, or the machine's cores shared among the MPI ranks on it.
  int worker_count() const {
    if (workers > 0) return workers;
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    return std::max(1, cores / MpiSession::get().local_ranks());
  }
  /// The campaign options of this process: workers, --max-runs, its MPI share and gather.
  dem::CampaignOptions campaign_options() const {
    dem::CampaignOptions o;
    o.workers = worker_count();
    o.max_new_runs = max_runs;
    o.rank = MpiSession::get().rank();
    o.ranks = MpiSession::get().ranks();
    o.gather = campaign_gather();
    return o;
  }
  /// The start state with the control-parameter overrides applied (validated: a step beyond
  /// the stable one for these damping times is refused with the largest stable value).
  dem::Simulation load_start(const std::filesystem::path& file) const {
    dem::Simulation sim(dem::load_state(file));
    const dem::DemParameters& p = sim.parameters();
    double a1 = p.alpha1, a2 = p.alpha2, a3 = p.alpha3, dt = p.dt_ratio;
    if (damping != "state") {
      const dem::DampingReading reading = dem::parse_damping_reading(damping, "--damping");
      const dem::RelaxationTimes t = dem::paper_relaxation_times(reading);
      a1 = t.alpha1;
      a2 = t.alpha2;
      a3 = t.alpha3;
    }
    if (alpha1 >= 0) a1 = alpha1;
    if (alpha2 >= 0) a2 = alpha2;
    if (alpha3 >= 0) a3 = alpha3;
    if (dt_ratio >= 0) {
      dt = dt_ratio;
    } else if (damping != "state") {
      // The reading's step: a fixed fraction of t_s where the stiffness limits it ("rates"),
      // else a fraction of the damping's stable limit for these polygons.
      dem::DemParameters q = p;
      q.alpha1 = a1;
      q.alpha2 = a2;
      q.alpha3 = a3;
      dt = std::min(kRatesDtRatio, kTimesDtFraction * q.largest_stable_dt_ratio(sim.rotational_damping_factor()));
    }
    if (a1 != p.alpha1 || a2 != p.alpha2 || a3 != p.alpha3 || dt != p.dt_ratio)
      sim.set_control_parameters(a1, a2, a3, dt);
    return sim;
  }
  /// The reading and overrides, for the fingerprints of cached runs.
  nlohmann::json control_json() const {
    return {{"damping", damping}, {"alpha1", alpha1}, {"alpha2", alpha2}, {"alpha3", alpha3}, {"dt_ratio", dt_ratio}};
  }
  std::filesystem::path state_file() const {
    if (state.empty())
      throw InputError("--state: required (a DEM state file or a folder written by `soilprobe sample`)");
    return dem::resolve_state_file(state);
  }
};

/// A start state brought to `target` and relaxed, cached in `dir` under `fingerprint`
/// (a killed run does not redo the approach). Returns the relaxed simulation, always as
/// restored from the state file, so that a first run, a resumed run and every MPI rank
/// clone bit-identical states. Under MPI only rank 0 computes (and caches); the others
/// receive the state file's bytes from it (app/campaign_mpi.hpp). `compute` gets the
/// checkpoint of the approach (`dir/start.partial.*`, the same fingerprint) to hand to
/// dem::bring_to_stress, so that an approach killed during a long relaxation continues
/// where it was saved; it is removed when the start state is stored.
inline dem::Simulation cached_start_state(const std::filesystem::path& dir, const std::string& fingerprint,
                                          const std::function<dem::Simulation(dem::RunCheckpoint&)>& compute) {
  const MpiSession& mpi = MpiSession::get();
  std::string bytes;
  if (mpi.rank() == 0) {
    const dem::Campaign cache(dir, fingerprint);
    const std::filesystem::path file = dir / "start.state";
    create_output_directories(dir);
    std::error_code ec;
    const auto stored = cache.finished("start");
    if (!(stored && std::filesystem::exists(file, ec) &&
          sha256_file(file) == stored->value("sha256", std::string()))) {
      dem::RunCheckpoint checkpoint = cache.checkpoint("start");
      const dem::Simulation sim = compute(checkpoint);
      dem::save_state(sim, file);
      cache.store("start", nlohmann::json{{"sha256", sha256_file(file)}});
    }
    bytes = read_file(file);
  }
  bytes = mpi.broadcast(std::move(bytes));
  return dem::Simulation(dem::deserialize_state(bytes, (dir / "start.state").string()));
}

}  // namespace soilprobe::app

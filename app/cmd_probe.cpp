// soilprobe probe: the strain response envelope of a DEM sample (paper "Incremental
// response"; docs/dem-experiments.md). Brings the sample to (p, q) (isotropic, then constant lateral
// stress), relaxes it strictly, and probes every direction from a clone of that state as a
// resumable parallel campaign.
//
//   soilprobe probe --state sample/ --p 160e3 --q 72e3 --directions 36 --amplitude 1e-4
//       -> envelope.csv (theta_deg, dp_Pa, dq_Pa, de, dgamma, + DEM columns), summary.json
//   ... --quasi-static-check   -> also quasi_static_check.json (t0 vs t0/2)
#include <algorithm>
#include <cmath>

#include "app/dem_experiment_options.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "dem/quasi_static_check.hpp"
#include "dem/stress_probe.hpp"

namespace {

using namespace soilprobe;
namespace fs = std::filesystem;

class ProbeCommand final : public cli::Command {
 public:
  std::string name() const override { return "probe"; }
  std::string summary() const override {
    return "strain response envelope of a DEM sample: stress probes in every direction from "
           "clones of one relaxed state";
  }
  void add_options(cli::CommandOptions& o) override {
    dem_.add(o, true);
    o.add("p", p_, "mean stress p of the probed state [Pa] (0: 160e3)", 0.0, 1e12);
    o.add("q", q_, "deviatoric stress q of the probed state [Pa] (-1: 0.45 p)", -1.0, 1e12);
    o.add("directions", directions_, "number of probe directions (0: 36)", 0, 100000);
    o.add("amplitude", amplitude_, "probe amplitude relative to p", 1e-12, 0.5);
    o.add("strain", strain_, "strain written as de, dgamma: rve (paper) or walls (the frame)");
  }

  int run(const cli::CommandContext& ctx) override {
    if (strain_ != "rve" && strain_ != "walls")
      throw InputError(describe_bad_value("probe", "strain", "rve or walls", strain_));
    const fs::path state_file = dem_.state_file();
    Provenance prov = ctx.provenance();
    prov.add_input(state_file);

    loading::ProbeEnvelope env;
    env.at.p_Pa = p_ > 0 ? p_ : 160e3;
    env.at.q_Pa = q_ >= 0 ? q_ : 0.45 * env.at.p_Pa;
    env.amplitude = amplitude_;
    env.directions = directions_ > 0 ? directions_ : 36;
    env.validate("probe");

    // The relaxed start state at (p, q), cached: a rerun does not redo the approach.
    const dem::LoadingSettings approach = dem_.approach_settings();
    const nlohmann::json start_key = {
        {"state_sha256", prov.inputs.back().sha256}, {"p_Pa", env.at.p_Pa}, {"q_Pa", env.at.q_Pa},
        {"approach_alpha4", approach.alpha4}, {"criterion", dem_.probe_settings().to_json()["relaxation"]},
        {"control", dem_.control_json()}, {"version", version_string()}};
    const std::string start_fp = sha256_hex(start_key.dump());
    dem::Simulation start = app::cached_start_state(ctx.out / "runs", start_fp, [&](dem::RunCheckpoint& checkpoint) {
      dem::Simulation sim = dem_.load_start(state_file);
      sim.set_threads(dem_.worker_count());
      spdlog::info("probe: bringing the sample to (p, q) = ({:.6g}, {:.6g}) Pa", env.at.p_Pa, env.at.q_Pa);
      const dem::LoadingRecord rec = dem::bring_to_stress(sim, env.at, approach, {}, &checkpoint);
      spdlog::info("probe: start state relaxed ({} ramp + {} relaxation steps)", rec.ramp_steps,
                   rec.relax_steps);
      return sim;
    });

    const dem::ProbeSettings settings = dem_.probe_settings();
    auto envelope = [&](const dem::ProbeSettings& s, const std::string& sub) {
      const nlohmann::json key = {{"start", start_fp}, {"settings", s.to_json()},
                                  {"amplitude", env.amplitude}, {"directions", env.directions}};
      const dem::Campaign campaign(ctx.out / sub, sha256_hex(key.dump()));
      Progress progress("probe " + sub, env.directions);
      dem::CampaignOptions o = dem_.campaign_options();
      o.progress = [&](int done, int) { progress.update(done); };
      dem::CampaignReport rep;
      auto r = dem::run_envelope(start, env, s, campaign, o, &rep);
      progress.finish();
      spdlog::info("probe {}: {} runs computed, {} reused, {} gathered from other ranks, {} pending", sub,
                   rep.computed, rep.reused, rep.gathered, rep.pending);
      return std::make_pair(r, rep);
    };
    const auto [responses, report] = envelope(settings, "runs");
    // MPI: rank 0 holds the gathered campaign and writes the output; every rank follows its
    // verdict on whether the campaign is complete (--max-runs), so all take the same path.
    const app::MpiSession& mpi = app::MpiSession::get();
    const bool writer = mpi.rank() == 0;
    const bool complete = mpi.broadcast(report.pending == 0 ? "1" : "0") == "1";
    if (!complete) {
      if (writer)
        spdlog::warn("probe: {} of {} runs pending (--max-runs); rerun to finish", report.pending, report.runs);
      return 0;
    }
    if (!writer && !dem_.quasi_static_check) return 0;
    CsvTable table = envelope_table(responses, strain_ == "walls");
    if (writer) table.write(ctx.out / schema::kEnvelopeCsv, prov);

    nlohmann::json summary = {{schema::key::program, "probe"},
                              {schema::key::material, "dem"},
                              {"p_Pa", env.at.p_Pa},
                              {"q_Pa", env.at.q_Pa},
                              {"amplitude", env.amplitude},
                              {"directions", env.directions},
                              {"strain_measure", strain_},
                              {"alpha4", settings.loading.alpha4},
                              {"void_ratio", start.void_ratio()},
                              {"particles", start.size()}};
    double seconds = 0;
    long steps = 0;
    for (const auto& r : responses) {
      seconds += r.seconds;
      steps += r.cost.ramp_steps + r.cost.relax_steps;
    }
    // The largest dashpots' part of the stress at a probe's end, relative to p: how far from
    // rest the probes were when their strain was read.
    double viscous = 0.0;
    for (const auto& r : responses)
      viscous = std::max({viscous, std::abs(r.p_viscous_Pa), std::abs(r.q_viscous_Pa)});
    summary["viscous_share_max"] = env.at.p_Pa > 0 ? viscous / env.at.p_Pa : 0.0;
    spdlog::info("probe: at their ends the dashpots carry at most {:.2g} of p", viscous / env.at.p_Pa);
    summary["probe_cpu_seconds"] = seconds;
    summary["probe_steps"] = steps;
    summary["hold_ratio"] = settings.hold_ratio;
    if (settings.hold_ratio > 0.0 && !responses.empty()) {
      // The creep the held probes had subtracted (the unloaded reference clone's strain).
      const dem::ProbeResponse& r0 = responses.front();
      summary["drift"] = {{"de_rve", r0.de_drift}, {"dgamma_rve", r0.dgamma_drift},
                          {"de_walls", r0.de_walls_drift}, {"dgamma_walls", r0.dgamma_walls_drift}};
    }

    if (dem_.quasi_static_check) {
      const auto [half, half_report] = envelope(dem_.probe_settings(0.5), "runs_half_t0");
      if (!writer) return 0;
      if (half_report.pending > 0) {
        spdlog::warn("probe: quasi-static check pending (--max-runs); rerun to finish");
      } else {
        const dem::QuasiStaticCheck qs = dem::compare_envelopes(responses, half, strain_ == "walls");
        write_json_result(ctx.out / "quasi_static_check.json", qs.to_json(), prov);
        summary["quasi_static_relative_change"] = qs.relative_change;
        summary["quasi_static_ok"] = qs.passed;
        spdlog::info("probe: quasi-static check: relative change {:.3g} with t0/2 ({})",
                     qs.relative_change, qs.passed ? "below 5 %" : "NOT below 5 %: raise --alpha4");
      }
    }
    write_json_result(ctx.out / schema::kSummaryJson, summary, prov);
    spdlog::info("probe: wrote {}", ctx.out.string());
    return 0;
  }

 private:
  static CsvTable envelope_table(const std::vector<dem::ProbeResponse>& rs, bool walls) {
    std::vector<std::string> cols = schema::envelope_columns();
    for (const char* c : {"de_rve", "dgamma_rve", "de_walls", "dgamma_walls", "dp_measured_Pa",
                          "dq_measured_Pa", "relax_steps", "p_viscous_Pa", "q_viscous_Pa"})
      cols.push_back(c);
    CsvTable t(cols);
    for (const auto& r : rs) {
      schema::EnvelopeRow row{r.theta_deg, r.dp_Pa, r.dq_Pa, walls ? r.de_walls : r.de,
                              walls ? r.dgamma_walls : r.dgamma};
      std::vector<double> v = row.values();
      for (double x : {r.de, r.dgamma, r.de_walls, r.dgamma_walls, r.dp_measured_Pa, r.dq_measured_Pa,
                       static_cast<double>(r.cost.relax_steps), r.p_viscous_Pa, r.q_viscous_Pa})
        v.push_back(x);
      t.add_row(v);
    }
    return t;
  }

  app::DemExperimentOptions dem_;
  double p_ = 0.0, q_ = -1.0, amplitude_ = 1e-4;
  int directions_ = 0;
  std::string strain_ = "rve";
};

SOILPROBE_REGISTER_COMMAND(ProbeCommand);

}  // namespace

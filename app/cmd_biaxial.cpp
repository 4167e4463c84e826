// soilprobe biaxial: biaxial compression of a DEM sample at constant lateral stress
// (paper "Simulation results"; docs/dem-experiments.md, "Biaxial test").
//
//   soilprobe biaxial --state sample/ --lateral 160e3 --axial-strain 0.1
//       -> biaxial.csv (schema columns + kinetic_ratio, contacts, p_viscous_Pa, q_viscous_Pa),
//          summary.json (friction_angle_deg, dilatancy_angle_deg, poisson_initial,
//          peak_q_over_p, viscous_q_share_at_peak, ...)
//   ... --quasi-static-check   -> the test again at twice the strain rate (t0/2), and
//                                 quasi_static_check.json comparing the q/p and e curves
// A killed test resumes from its checkpoints (biaxial.partial.*, and biaxial_approach.partial.*
// of the approach to the isotropic start) when run again with the
// same arguments (dem/run_checkpoint.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "app/dem_experiment_options.hpp"
#include "common/biaxial_summary.hpp"
#include "common/code_fingerprint.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/provenance.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "dem/biaxial_test.hpp"
#include "dem/quasi_static_check.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/state_file.hpp"

namespace {

using namespace soilprobe;
namespace fs = std::filesystem;

// Rows of a biaxial table up to and including its largest q/p.
std::size_t rows_to_peak(const CsvTable& t) {
  const auto r = t.column(schema::col::q_over_p);
  return static_cast<std::size_t>(std::max_element(r.begin(), r.end()) - r.begin()) + 1;
}

// The dashpots' part of the deviator (dem::run_biaxial's q_viscous_Pa) against the test's
// peak q: at the peak row, and the largest up to it. A quasi-static test's stresses are the
// springs'; these say how far from that the test ran.
struct ViscousShare {
  double at_peak = 0.0, max_to_peak = 0.0;
};
ViscousShare viscous_share(const CsvTable& t) {
  const auto q = t.column(schema::col::q), qv = t.column("q_viscous_Pa");
  const std::size_t peak = rows_to_peak(t) - 1;
  ViscousShare v;
  if (!(q[peak] > 0.0)) return v;
  v.at_peak = qv[peak] / q[peak];
  for (std::size_t k = 0; k <= peak; ++k) v.max_to_peak = std::max(v.max_to_peak, std::abs(qv[k]) / q[peak]);
  return v;
}

class BiaxialCommand final : public cli::Command {
 public:
  std::string name() const override { return "biaxial"; }
  std::string summary() const override {
    return "biaxial compression of a DEM sample at constant lateral stress, axially "
           "strain-controlled";
  }
  void add_options(cli::CommandOptions& o) override {
    dem_.add(o, false);
    o.add("lateral", lateral_, "constant lateral stress sigma_l [Pa]", 1e-6, 1e12);
    o.add("axial-strain", axial_strain_, "final axial strain (compression-positive)", 1e-9, 0.9);
    o.add("increments", increments_, "rows of biaxial.csv", 4, 100000000);
    o.add("strain-rate", strain_rate_, "axial strain rate per t_s", 1e-12, 1e-2);
    o.add("threads", threads_, "OpenMP threads of the force loop (0: every core)", 0, 4096);
    o.flag("quasi-static-check", quasi_static_check_,
           "repeat at twice the strain rate (t0/2) and report the relative change of the response");
  }

  int run(const cli::CommandContext& ctx) override {
    const fs::path state_file = dem_.state_file();
    Provenance prov = ctx.provenance();
    prov.add_input(state_file);
    loading::BiaxialCompression prog;
    prog.lateral_Pa = lateral_;
    prog.axial_strain = axial_strain_;
    prog.increments = increments_;
    dem::BiaxialSettings settings;
    settings.approach = dem_.approach_settings();
    // The approach to an isotropic state needs no strict relaxation (no increment is measured
    // from it): the engine's default criterion, loosened by any looser --relax-* value and
    // given up after --relax-max t_s at the latest (a loose quick sample may never meet the
    // default and would otherwise relax for its full 2e4 t_s).
    {
      const dem::RelaxationCriterion user = dem_.criterion();
      dem::RelaxationCriterion c{};
      c.kinetic_ratio = std::max(c.kinetic_ratio, user.kinetic_ratio);
      c.unbalanced_ratio = std::max(c.unbalanced_ratio, user.unbalanced_ratio);
      c.wall_stress_tolerance = std::max(c.wall_stress_tolerance, user.wall_stress_tolerance);
      c.max_time_ratio = std::min(c.max_time_ratio, user.max_time_ratio);
      settings.approach.relaxation = c;
    }
    settings.strain_rate_per_ts = strain_rate_;

    nlohmann::json dem_parameters;
    // Each test keeps a checkpoint in the output folder (<stem>.partial.state/.json, saved
    // every 30 s of the axial loading): a killed job resumes its test where it was saved.
    // Its fingerprint is that of everything the table depends on: the start state as loaded
    // (with any parameter overrides), the test's settings and the DEM code.
    auto checkpoint_for = [&](const dem::Simulation& start, const dem::BiaxialSettings& s,
                              const std::string& stem) {
      const nlohmann::json inputs = {
          {"start_state_sha256", sha256_hex(dem::serialize_state(start.state()))},
          {"code", code_fingerprint("dem")},
          {"lateral_Pa", prog.lateral_Pa},
          {"axial_strain", prog.axial_strain},
          {"increments", prog.increments},
          {"strain_rate_per_ts", s.strain_rate_per_ts},
          {"approach",
           {{"alpha4", s.approach.alpha4},
            {"relaxation", s.approach.relaxation.to_json()},
            {"require_equilibrium", s.approach.require_equilibrium}}}};
      const std::string fingerprint = sha256_hex(inputs.dump());
      // The axial loading's and the approach's (<stem>_approach.partial.*) checkpoints.
      return std::pair{dem::RunCheckpoint(ctx.out / stem, fingerprint),
                       dem::RunCheckpoint(ctx.out / (stem + "_approach"), fingerprint)};
    };
    // The checkpoints are removed when every result is written (summary.json last): a kill
    // before that resumes from them instead of starting over.
    std::vector<dem::RunCheckpoint> checkpoints;
    auto run_once = [&](double rate_factor, const std::string& label, const std::string& stem) {
      dem::Simulation sim = dem_.load_start(state_file);
      dem_parameters = sim.parameters().to_json();
      spdlog::info("biaxial: {}", sim.parameters().dimensionless_summary(lateral_));
      sim.set_threads(threads_ > 0 ? threads_ : dem_.worker_count());
      dem::BiaxialSettings s = settings;
      s.strain_rate_per_ts *= rate_factor;
      auto [checkpoint, approach] = checkpoint_for(sim, s, stem);
      Progress progress(label, 1.0);
      CsvTable t = dem::run_biaxial(sim, prog, s, [&](double f) { progress.update(f); }, &checkpoint, &approach);
      progress.finish();
      checkpoints.push_back(checkpoint);
      checkpoints.push_back(approach);
      return t;
    };
    const CsvTable table = run_once(1.0, "biaxial", "biaxial");
    table.write(ctx.out / schema::kBiaxialCsv, prov);
    const BiaxialSummary s = summarize_biaxial(table, "biaxial");
    nlohmann::json summary = s.to_json();
    summary[schema::key::program] = "biaxial";
    summary[schema::key::material] = "dem";
    summary[schema::key::lateral_Pa] = lateral_;
    summary["strain_rate_per_ts"] = strain_rate_;
    summary["dem_parameters"] = dem_parameters;
    summary["initial_void_ratio"] = table.at(0, table.column_index(schema::col::void_ratio));
    const ViscousShare viscous = viscous_share(table);
    summary["viscous_q_share_at_peak"] = viscous.at_peak;
    summary["viscous_q_share_max_to_peak"] = viscous.max_to_peak;
    spdlog::info("biaxial: friction angle {:.2f} deg, dilatancy angle {:.2f} deg, initial Poisson "
                 "ratio {:.3f}, peak q/p {:.3f}; the dashpots carry {:.2g} of the peak q ({:.2g} at most "
                 "before it)",
                 s.friction_angle_deg, s.dilatancy_angle_deg, s.poisson_initial, s.peak_q_over_p,
                 viscous.at_peak, viscous.max_to_peak);
    if (quasi_static_check_) {
      const CsvTable fast = run_once(2.0, "biaxial (t0/2)", "biaxial_half_t0");
      fast.write(ctx.out / "biaxial_half_t0.csv", prov);
      // Response per row: (e, q/p) at the same axial strain (same row index).
      auto pairs = [](const CsvTable& t) {
        std::vector<std::pair<double, double>> v;
        const auto e = t.column(schema::col::e), r = t.column(schema::col::q_over_p);
        for (std::size_t k = 0; k < e.size(); ++k) v.emplace_back(e[k], r[k]);
        return v;
      };
      // The curves are compared up to the slower test's peak: past it the sample localises
      // and its curve is one realisation of a stick-slip sequence, which no rate repeats.
      const dem::QuasiStaticCheck qs = dem::compare_responses(pairs(table), pairs(fast));
      const std::size_t peak_rows = rows_to_peak(table);
      auto head = [&](std::vector<std::pair<double, double>> v) {
        v.resize(std::min(v.size(), peak_rows));
        return v;
      };
      const dem::QuasiStaticCheck pre = dem::compare_responses(head(pairs(table)), head(pairs(fast)));
      const BiaxialSummary sf = summarize_biaxial(fast, "biaxial (t0/2)");
      const dem::BiaxialRateCheck rc = dem::compare_biaxial_summaries(
          {s.friction_angle_deg, s.dilatancy_angle_deg, s.poisson_initial},
          {sf.friction_angle_deg, sf.dilatancy_angle_deg, sf.poisson_initial}, pre.relative_change);
      nlohmann::json qs_json = qs.to_json();
      qs_json["pre_peak"] = pre.to_json();
      qs_json["summaries"] = rc.to_json();
      write_json_result(ctx.out / "quasi_static_check.json", qs_json, prov);
      summary["quasi_static_relative_change"] = qs.relative_change;
      summary["quasi_static_pre_peak_relative_change"] = pre.relative_change;
      summary["quasi_static_summaries"] = rc.to_json();
      summary["quasi_static_ok"] = rc.passed;
      summary["viscous_q_share_at_peak_half_t0"] = viscous_share(fast).at_peak;
      spdlog::info("biaxial: quasi-static check at twice the rate: friction angle {:+.2f} deg, dilatancy "
                   "angle {:+.2f} deg, Poisson ratio {:+.1f} %, curve to the peak {:.3g} (whole curve {:.3g}): {}",
                   rc.d_friction_deg, rc.d_dilatancy_deg, 100 * rc.poisson_relative, pre.relative_change,
                   qs.relative_change, rc.passed ? "passed" : "NOT passed: lower --strain-rate");
    }
    write_json_result(ctx.out / schema::kSummaryJson, summary, prov);
    for (const dem::RunCheckpoint& c : checkpoints) c.remove();
    return 0;
  }

 private:
  app::DemExperimentOptions dem_;
  double lateral_ = 160e3, axial_strain_ = 0.1, strain_rate_ = 1e-5;
  int increments_ = 500, threads_ = 0;
  bool quasi_static_check_ = false;
};

SOILPROBE_REGISTER_COMMAND(BiaxialCommand);

}  // namespace

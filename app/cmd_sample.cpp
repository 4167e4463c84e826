// soilprobe sample: Voronoi polygons, consolidation under a central field, cyclic
// densification to a target void ratio (paper Sec. "Sample preparation", docs/dem-engine.md).
// Writes sample.json (statistics, void ratio, provenance), sample.state (the whole
// simulation state, dem/state_file.hpp) and sample.vtk (polygons and contact forces).
#include <cmath>

#include "common/cli.hpp"
#include "common/code_fingerprint.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/provenance.hpp"
#include "common/result_files.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/state_file.hpp"
#include "dem/vtk_output.hpp"

namespace {

using namespace soilprobe;

class SampleCommand final : public cli::Command {
 public:
  std::string name() const override { return "sample"; }
  std::string summary() const override {
    return "prepare a dense polygon packing (Voronoi, consolidation, cyclic densification)";
  }
  void add_options(cli::CommandOptions& o) override {
    o.add("n", n_, "number of polygons (a square lattice of n cells)", 4, 1000000);
    o.add("seed", seed_, "random seed of the Voronoi points");
    o.add("void-ratio", void_ratio_, "target void ratio of the densification", 0.01, 0.99);
    o.add("void-ratio-measure", measure_,
          "what the target applies to: interior (the frame without a wall layer of "
          "--interior-margin, the bulk the RVE sees) or frame (W H, the whole frame: the paper's "
          "nu, the default)");
    o.add("interior-margin", interior_margin_, "wall layer left out of the interior void ratio [ell]",
          0.0, 1e6);
    o.add("pressure", pressure_, "confining pressure p_c [Pa]", 1.0, 1e9);
    o.add("cyclic-amplitude", amplitude_, "q_c / p_c of the densification cycles", 0.0, 0.99);
    o.add("cycles", cycles_, "largest number of densification cycles", 0, 100000);
    o.add("cycle-period", cycle_period_, "period of one cycle t0 / t_s", 10.0, 1e7);
    o.add("consolidation-friction", consolidation_friction_,
          "friction coefficient during the consolidation under gravity (-1: the model's mu); "
          "0, the default, gives a denser start for the cycles",
          -1.0, 10.0);
    o.add("cycle-friction", cycle_friction_,
          "friction coefficient during the densification cycles (-1: the model's mu); 0, the "
          "default, densifies fastest; the model's mu is restored for the final relaxation",
          -1.0, 10.0);
    o.add("threads", threads_, "OpenMP threads of the force loop", 1, 256);
    o.flag("quick", quick_, "a small fast configuration for tests (n = 25, 2 cycles)");
  }

  int run(const cli::CommandContext& ctx) override {
    dem::DemParameters params;
    dem::SamplePreparationOptions opt;
    int n = quick_ ? 25 : n_;
    // The lattice: nx x ny = n with nx the largest divisor <= sqrt(n), aspect <= 2.
    int nx = static_cast<int>(std::floor(std::sqrt(static_cast<double>(n))));
    while (nx > 1 && n % nx != 0) --nx;
    const int ny = n / nx;
    if (nx < 2 || ny > 2 * nx)
      throw InputError(describe_bad_value("sample", "--n",
                                          "nx * ny polygons with 2 <= nx <= ny <= 2 nx (e.g. a square)",
                                          std::to_string(n)));
    opt.nx = nx;
    opt.ny = ny;
    opt.seed = seed_;
    opt.target_void_ratio = void_ratio_;
    opt.confining_pressure = pressure_;
    opt.cyclic_amplitude = amplitude_;
    opt.max_cycles = quick_ ? std::min(cycles_, 2) : cycles_;
    opt.cycle_period_ratio = cycle_period_;
    opt.threads = threads_;
    opt.consolidation_friction = consolidation_friction_;
    opt.cycle_friction = cycle_friction_;
    // The quick 5 x 5 sample keeps a 3 x 3 interior.
    if (quick_) interior_margin_ = std::min(interior_margin_, 1.0);
    opt.interior_margin = interior_margin_;
    if (measure_ == "interior")
      opt.target_measure = dem::VoidRatioMeasure::Interior;
    else if (measure_ == "frame")
      opt.target_measure = dem::VoidRatioMeasure::Frame;
    else
      throw InputError(describe_bad_value("sample", "--void-ratio-measure", "interior or frame", measure_));
    if (quick_) {
      opt.relaxation.max_time_ratio = 800;
      opt.final_relaxation_ratio = 20;
    }

    const auto state_path = ctx.out / "sample.state";
    Progress progress("sample", 1.0);
    const double ts = params.t_s();
    // Rough budget for the progress line: consolidation, cycles, final relaxation.
    const double budget = (2 * opt.relaxation.max_time_ratio + opt.max_cycles * opt.cycle_period_ratio +
                           opt.final_relaxation_ratio) * ts;
    auto observer = [&](const std::string&, const dem::Simulation& s) {
      progress.update(std::min(0.99, s.time() / budget));
    };
    // A killed preparation continues from its checkpoint (sample.partial.*, saved every
    // 30 s) when run again with the same options and the same DEM code.
    const nlohmann::json inputs = {{"parameters", params.to_json()},
                                   {"options", opt.to_json()},
                                   {"code", code_fingerprint("dem")}};
    dem::RunCheckpoint checkpoint(ctx.out / "sample", sha256_hex(inputs.dump()));
    dem::PreparedSample ps = dem::prepare_sample(params, opt, observer, &checkpoint);
    progress.finish();
    const dem::Simulation& sim = ps.simulation;

    dem::save_state(sim, state_path);
    dem::write_vtk(sim, ctx.out / "sample.vtk");

    nlohmann::json history = nlohmann::json::array();
    for (const auto& h : ps.history)
      history.push_back({{"cycle", h.cycle}, {"time_s", h.time}, {"void_ratio", h.void_ratio},
                         {"void_ratio_interior", h.void_ratio_interior}});
    nlohmann::json payload = {
        {"particles", sim.size()},
        {"lattice", {{"nx", nx}, {"ny", ny}}},
        {"void_ratio", sim.void_ratio()},
        {"void_ratio_interior", dem::interior_void_ratio(sim, interior_margin_)},
        {"interior_margin_ell", interior_margin_},
        {"void_ratio_after_consolidation", ps.void_ratio_after_consolidation},
        {"void_ratio_interior_after_consolidation", ps.void_ratio_interior_after_consolidation},
        {"target_void_ratio", void_ratio_},
        {"target_measure", measure_},
        {"target_reached", ps.target_reached},
        {"final_relaxation_converged", ps.final_relaxation_converged},
        {"edges_mean", ps.statistics.edges_mean},
        {"edges_4_8_fraction", ps.statistics.edges_4_8_fraction},
        {"area_mean", ps.statistics.area_mean},
        {"area_variance", ps.statistics.area_variance},
        {"units", "areas in ell^2, variance in ell^4"},
        {"width_m", sim.width()},
        {"height_m", sim.height()},
        {"wall_stress_x_Pa", sim.wall_stress(dem::Axis::X)},
        {"wall_stress_y_Pa", sim.wall_stress(dem::Axis::Y)},
        {"contacts", sim.contact_count()},
        {"time_s", sim.time()},
        {"steps", sim.step_count()},
        {"densification", history},
        {"preparation",
         {{"confining_pressure_Pa", opt.confining_pressure},
          {"cyclic_amplitude", opt.cyclic_amplitude},
          {"cycle_period_ratio", opt.cycle_period_ratio},
          {"max_cycles", opt.max_cycles},
          {"consolidation_friction", opt.consolidation_friction < 0 ? params.mu
                                                                    : opt.consolidation_friction},
          {"cycle_friction", opt.cycle_friction < 0 ? params.mu : opt.cycle_friction}}},
        {"parameters", params.to_json()},
        {"state_file", "sample.state"},
        {"vtk_file", "sample.vtk"}};
    Provenance prov = ctx.provenance();
    prov.seed = seed_;
    write_json_result(ctx.out / "sample.json", payload, prov);
    checkpoint.remove();
    spdlog::info("sample: {} polygons, void ratio {:.4f} (interior {:.4f}), written to {}", sim.size(),
                 sim.void_ratio(), payload["void_ratio_interior"].get<double>(), ctx.out.string());
    return 0;
  }

 private:
  int n_ = 400;
  std::uint64_t seed_ = 1;
  double void_ratio_ = 0.22;
  double pressure_ = 16e3;
  double amplitude_ = 0.3;
  int cycles_ = 100;
  double cycle_period_ = 200.0;
  double consolidation_friction_ = 0.0;
  double cycle_friction_ = 0.0;
  std::string measure_ = "frame";
  double interior_margin_ = 2.0;
  int threads_ = 1;
  bool quick_ = false;
};

SOILPROBE_REGISTER_COMMAND(SampleCommand);

}  // namespace

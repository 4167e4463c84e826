// soilprobe drive: the point driver (constitutive/point_driver.hpp) runs one of the DEM's
// loading programs on a material law and writes the same files and columns as the DEM
// subcommand of that name (docs/point-driver.md; common/response_schema.hpp):
//
//   soilprobe drive --material M --props P biaxial --lateral 160e3 --axial-strain 0.1
//       -> biaxial.csv, summary.json
//   soilprobe drive --material M --props P probe --p 160e3 --q 72e3 --directions 36
//       --amplitude 1e-4                         -> envelope.csv, summary.json
//   soilprobe drive --material M --props P stairs --p 640e3 --extent 0.4
//       --steps 0.4,0.2,0.1,0.05,0.02,0.01    -> stairs.csv, stair_paths.csv, summary.json
//   soilprobe drive --material M --props P yield --p 160e3 --q 80e3 --unload 0.1
//       --reload 0.3 --directions 24          -> yield.csv, yield_points.csv, summary.json
//
// Each program starts from an isotropic stress (instead of the DEM's state file) and
// reaches its starting point at constant lateral stress, as the DEM does. All the
// programs' options live on `drive`; those of other programs are ignored. Options whose
// default depends on the program take 0 (or -1 for q) to mean "the program's default".
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/biaxial_summary.hpp"
#include "common/cli.hpp"
#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/loading_program.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/point_driver.hpp"

namespace {

namespace fs = std::filesystem;
using namespace soilprobe;
namespace cst = soilprobe::constitutive;

class DriveCommand final : public cli::Command {
 public:
  std::string name() const override { return "drive"; }
  std::string summary() const override {
    return "run a loading program (biaxial, probe, stairs, yield) on a material law at one "
           "material point";
  }

  void add_options(cli::CommandOptions& o) override {
    o.positional("program", program_, "the loading program: biaxial, probe, stairs or yield",
                 {"biaxial", "probe", "stairs", "yield"});
    o.add("material", material_,
          "elastic | elastic-p | ep2z | drucker-prager | wu-bauer | von-wolffersdorff | "
          "umat:LIB.so:CMNAME[:NSTATV]");
    o.add("props", props_,
          "name=value,... pairs, a params.json written by calibrate, or (umat:) v1,v2,...; "
          "empty: the law's defaults");
    o.add("ntens", ntens_, "4: plane strain (eps_33 = 0), 6: the 3D law held in plane strain",
          4, 6);
    o.add("increments", increments_,
          "increments of the program (0: biaxial 500, probe 10 per probe, stairs 10 per step, "
          "yield 100 per reload)",
          0, 100000000);
    o.add("void-ratio", void_ratio_,
          "initial void ratio for laws without a void-ratio state variable", 0.0, 10.0);
    // biaxial
    o.add("lateral", lateral_, "biaxial: constant lateral stress sigma_l [Pa]", 1e-6, 1e12);
    o.add("axial-strain", axial_strain_, "biaxial: final axial strain (compression-positive)",
          1e-9, 0.9);
    // probe, stairs, yield
    o.add("p", p_,
          "probe/stairs/yield: mean stress p [Pa] of the start state (0: probe 160e3, stairs "
          "640e3, yield 160e3)",
          0.0, 1e12);
    o.add("q", q_,
          "probe/stairs/yield: deviatoric stress q [Pa] (-1: probe 0.45 p, stairs 0, yield "
          "0.5 p)",
          -1.0, 1e12);
    o.add("directions", directions_,
          "probe: number of probe directions; yield: number of reload directions (0: probe "
          "36, yield 24)",
          0, 100000);
    o.add("amplitude", amplitude_, "probe: probe amplitude relative to p", 1e-12, 0.5);
    o.add("extent", extent_, "stairs: total dp = total dq of the path, relative to p", 1e-9,
          10.0);
    o.add("steps", steps_, "stairs: step sizes Delta_sigma, relative to p (0.4,0.2,... or 0.4 0.2 ...)");
    o.add("unload", unload_, "yield: unloading Delta_p = Delta_q, relative to p", 0.0, 0.99);
    o.add("reload", reload_, "yield: reload length |d sigma| in (p, q), relative to p", 1e-9,
          10.0);
    o.flag("list-materials", list_materials_,
           "print every built-in law's CMNAME, PROPS layout (names, units, defaults, ranges) "
           "and NSTATV as Markdown, and exit");
    o.add("yield-ratio", yield_ratio_,
          "yield: compliance ratio marking the yield point on a reload curve", 1.0 + 1e-9, 1e6);
  }

  int run(const cli::CommandContext& ctx) override {
    if (list_materials_) {
      std::fputs(materials_markdown().c_str(), stdout);
      return 0;
    }
    const auto material = cst::make_material(material_, props_);
    Provenance prov = ctx.provenance();
    std::error_code ec;
    if (!props_.empty() && fs::is_regular_file(props_, ec)) prov.add_input(props_);
    if (material_.rfind("umat:", 0) == 0) {
      const std::string rest = material_.substr(5);
      const std::string lib = rest.substr(0, rest.find(':'));
      if (fs::is_regular_file(lib, ec)) prov.add_input(lib);
    }

    cst::ProgramOptions opt;
    opt.driver.ntens = ntens_;
    if (ntens_ != 4 && ntens_ != 6)
      throw InputError(describe_bad_value("drive", "ntens", "4 or 6", std::to_string(ntens_)));
    opt.initial_void_ratio = void_ratio_;
    Progress progress("drive " + program_ + " (" + material->name() + ")", 1.0);
    opt.progress = [&](double done, double total) { progress.update(done / total); };

    nlohmann::json summary = {{schema::key::program, program_},
                              {schema::key::material, material->name()},
                              {"props", material->props()},
                              {"ntens", ntens_}};
    const fs::path out = ctx.out;
    const std::string where = "drive " + program_;

    if (program_ == "biaxial") {
      loading::BiaxialCompression prog;
      prog.lateral_Pa = lateral_;
      prog.axial_strain = axial_strain_;
      if (increments_ > 0) prog.increments = increments_;
      const CsvTable t = cst::drive_biaxial(*material, prog, opt);
      t.write(out / schema::kBiaxialCsv, prov);
      const BiaxialSummary s = summarize_biaxial(t, (out / schema::kBiaxialCsv).string());
      summary.update(s.to_json());
      summary[schema::key::lateral_Pa] = lateral_;
      spdlog::info("{}: friction angle {:.2f} deg, dilatancy angle {:.2f} deg, initial Poisson "
                   "ratio {:.4f}, peak q/p {:.4f}",
                   where, s.friction_angle_deg, s.dilatancy_angle_deg, s.poisson_initial,
                   s.peak_q_over_p);
    } else if (program_ == "probe") {
      loading::ProbeEnvelope prog;
      prog.at.p_Pa = p_ > 0 ? p_ : 160e3;
      prog.at.q_Pa = q_ >= 0 ? q_ : 0.45 * prog.at.p_Pa;
      prog.amplitude = amplitude_;
      prog.directions = directions_ > 0 ? directions_ : 36;
      if (increments_ > 0) prog.increments = increments_;
      const CsvTable t = cst::drive_envelope(*material, prog, opt);
      t.write(out / schema::kEnvelopeCsv, prov);
      summary["p_Pa"] = prog.at.p_Pa;
      summary["q_Pa"] = prog.at.q_Pa;
      summary["amplitude"] = prog.amplitude;
      summary["directions"] = prog.directions;
    } else if (program_ == "stairs") {
      loading::StairPath prog;
      prog.from.p_Pa = p_ > 0 ? p_ : 640e3;
      prog.from.q_Pa = q_ >= 0 ? q_ : 0.0;
      prog.extent_Pa = extent_ * prog.from.p_Pa;
      prog.steps_Pa.clear();
      for (double s : steps_) prog.steps_Pa.push_back(s * prog.from.p_Pa);
      if (increments_ > 0) prog.increments_per_step = increments_;
      const cst::StairsResult r = cst::drive_stairs(*material, prog, opt);
      r.stairs.write(out / schema::kStairsCsv, prov);
      r.paths.write(out / schema::kStairPathsCsv, prov);
      summary[schema::key::delta_eps_intercept] = r.delta_eps_intercept;
      summary[schema::key::delta_eps_slope_per_Pa] = r.delta_eps_slope_per_Pa;
      summary["p0_Pa"] = prog.from.p_Pa;
      spdlog::info("{}: Delta_eps extrapolated to step 0: {:.3e}", where, r.delta_eps_intercept);
    } else {  // yield
      loading::YieldProbing prog;
      prog.yield_point.p_Pa = p_ > 0 ? p_ : 160e3;
      prog.yield_point.q_Pa = q_ >= 0 ? q_ : 0.5 * prog.yield_point.p_Pa;
      prog.unload_Pa = unload_ * prog.yield_point.p_Pa;
      prog.reload_length_Pa = reload_ * prog.yield_point.p_Pa;
      prog.yield_compliance_ratio = yield_ratio_;
      const int n = directions_ > 0 ? directions_ : 24;
      for (int k = 0; k < n; ++k) prog.reload_directions_rad.push_back(2.0 * kPi * k / n);
      if (increments_ > 0) prog.increments = increments_;
      const cst::YieldResult r = cst::drive_yield(*material, prog, opt);
      r.curves.write(out / schema::kYieldCsv, prov);
      r.points.write(out / schema::kYieldPointsCsv, prov);
      const auto found = r.points.column(schema::col::found);
      int nf = 0;
      for (double f : found) nf += f > 0.5;
      summary["yield_points_found"] = nf;
      summary["directions"] = n;
    }
    progress.finish();
    write_json_result(out / schema::kSummaryJson, summary, prov);
    spdlog::info("{}: wrote {}", where, out.string());
    return 0;
  }

 private:
  std::string program_ = "biaxial";
  std::string material_ = "elastic";
  std::string props_;
  int ntens_ = 4;
  int increments_ = 0;
  double void_ratio_ = 0.22;
  double lateral_ = 160e3;
  double axial_strain_ = 0.1;
  double p_ = 0.0;
  double q_ = -1.0;
  int directions_ = 0;
  double amplitude_ = 1e-4;
  double extent_ = 0.4;
  std::vector<double> steps_{0.4, 0.2, 0.1, 0.05, 0.02, 0.01};
  double unload_ = 0.1;
  double reload_ = 0.3;
  double yield_ratio_ = 2.0;
  bool list_materials_ = false;

  /// The PROPS layouts, generated from the laws themselves (docs/umat.md quotes this).
  static std::string materials_markdown() {
    std::string md;
    for (const auto& info : cst::builtin_materials()) {
      const auto law = info.make(cst::parse_props(info, ""));
      const auto states = law->state_names();
      md += "### `" + info.name + "` — CMNAME `" + info.cmname_prefix + "`\n\n" +
            info.description + "\n\nNPROPS = " + std::to_string(info.parameters.size()) +
            ", NSTATV = " + std::to_string(states.size());
      if (!states.empty()) {
        md += " (";
        for (std::size_t i = 0; i < states.size(); ++i) md += (i ? ", " : "") + states[i];
        md += ")";
      }
      md += "\n\n| PROPS | name | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
      for (std::size_t i = 0; i < info.parameters.size(); ++i) {
        const auto& p = info.parameters[i];
        char buf[128];
        std::snprintf(buf, sizeof buf, "%g | [%g, %g]", p.default_value, p.min, p.max);
        md += "| " + std::to_string(i + 1) + " | " + p.name + " | " + p.unit + " | " + buf +
              " | " + p.description + " |\n";
      }
      md += "\n";
    }
    return md;
  }
};

SOILPROBE_REGISTER_COMMAND(DriveCommand);

}  // namespace

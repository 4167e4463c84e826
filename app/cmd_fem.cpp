// soilprobe fem: the deal.II plane-strain biaxial test with any material law
// (docs/fem-demo.md, docs/command-line.md). Compiled always; without deal.II
// (SOILPROBE_WITH_DEALII=OFF) it keeps its options and --help but refuses to run.
//
//   soilprobe fem --material M [--props P] --lateral P --axial-strain E --out DIR
//                 [--nx 16 --ny 32 --degree 2 --steps 100] [--imperfection weak-zone ...]
//   mpirun -n K soilprobe fem ...   (the same curve, distributed mesh)
#include <spdlog/spdlog.h>

#include "common/cli.hpp"
#include "common/error.hpp"

#ifdef SOILPROBE_WITH_DEALII
#include "constitutive/material_registry.hpp"
#include "fem_demo/biaxial_output.hpp"
#include "fem_demo/biaxial_problem.hpp"
#endif

namespace {

class FemCommand final : public soilprobe::cli::Command {
 public:
  std::string name() const override { return "fem"; }
  std::string summary() const override {
    return "deal.II plane-strain biaxial test (FE) with a material law";
  }

  void add_options(soilprobe::cli::CommandOptions& o) override {
    o.add("material", material_,
          "elastic | ep2z | drucker-prager | wu-bauer | von-wolffersdorff | umat:LIB.so:CMNAME");
    o.add("props", props_, "name=value,... pairs or a params.json written by `calibrate`");
    o.add("lateral", lateral_, "lateral (confining) pressure p [Pa], compression-positive", 0.0,
          1e12);
    o.add("axial-strain", axial_strain_, "final axial strain (compression-positive)", 1e-9, 0.9);
    o.add("steps", steps_, "nominal number of load increments", 1, 1000000);
    o.add("nx", nx_, "elements across the width", 1, 4096);
    o.add("ny", ny_, "elements along the height", 1, 4096);
    o.add("degree", degree_, "polynomial degree of the displacement elements (Q1..Q4)", 1, 4);
    o.add("width", width_, "sample width [m]", 1e-9, 1e9);
    o.add("height", height_, "sample height [m]", 1e-9, 1e9);
    o.add("void-ratio", void_ratio_,
          "initial void ratio, for laws without a void-ratio state variable", 1e-6, 100.0);
    o.add("newton-rtol", newton_rtol_, "Newton tolerance: |R| / force scale", 1e-16, 1e-2);
    o.add("newton-max-iterations", newton_max_, "Newton iterations before a cut-back", 1, 200);
    o.add("max-cutbacks", max_cutbacks_, "successive halvings of one increment", 0, 60);
    o.add("limit-point-tangent", limit_point_tangent_,
          "an increment failing after every cut-back ends the test (not an error) where "
          "dq/deps_a fell to this fraction of the initial or ellipticity is lost; 0: an error",
          0.0, 1.0);
    o.flag("no-line-search", no_line_search_, "take full Newton steps");
    o.add("predictor", predictor_,
          "extrapolated (the last increment, scaled; default) | tangent (a tangent solve)");
    o.add("linear-solver", linear_solver_, "Amesos_Klu | Amesos_Mumps (direct) | gmres-amg (iterative, direct fallback)");
    o.add("imperfection", imperfection_, "none | weak-zone | random-field");
    o.add("imperfection-parameter", imperfection_parameter_,
          "name of the law parameter the imperfection scales (e.g. a friction angle)");
    o.add("imperfection-factor", imperfection_factor_, "weak zone: parameter multiplier", 1e-6,
          1e6);
    o.add("imperfection-x", imperfection_x_, "weak zone centre / width", 0.0, 1.0);
    o.add("imperfection-y", imperfection_y_, "weak zone centre / height", 0.0, 1.0);
    o.add("imperfection-radius", imperfection_radius_, "weak zone radius / height", 0.0, 10.0);
    o.add("imperfection-cov", imperfection_cov_, "random field: coefficient of variation", 0.0,
          10.0);
    o.add("imperfection-length", imperfection_length_, "random field: correlation length [m]",
          1e-12, 1e9);
    o.add("seed", seed_, "random field seed");
    o.add("vtu-every", vtu_every_, "VTU fields every N increments (0: the last only)", 0,
          1000000);
    o.flag("no-vtu", no_vtu_, "write no VTU fields");
  }

  int run(const soilprobe::cli::CommandContext& context) override {
#ifndef SOILPROBE_WITH_DEALII
    (void)context;
    throw soilprobe::ComputationError(
        "fem: this soilprobe was built without deal.II (SOILPROBE_WITH_DEALII=OFF); the FE "
        "demo needs deal.II 9.4: reconfigure with -DSOILPROBE_WITH_DEALII=ON");
#else
    namespace fem = soilprobe::fem;
    const int rank = fem::mpi_rank();
    if (rank != 0) spdlog::set_level(spdlog::level::warn);  // one log, from rank 0

    const auto material = soilprobe::constitutive::make_material(material_, props_);

    fem::BiaxialOptions opt;
    opt.width = width_;
    opt.height = height_;
    opt.nx = nx_;
    opt.ny = ny_;
    opt.degree = degree_;
    opt.lateral_pressure = lateral_;
    opt.axial_strain = axial_strain_;
    opt.steps = steps_;
    opt.initial_void_ratio = void_ratio_;
    opt.newton_rtol = newton_rtol_;
    opt.newton_max_iterations = newton_max_;
    opt.max_cutbacks = max_cutbacks_;
    opt.limit_point_tangent = limit_point_tangent_;
    opt.line_search = !no_line_search_;
    opt.predictor = fem::parse_predictor(predictor_, "--predictor");
    fem::check_linear_solver(linear_solver_, "--linear-solver");
    opt.linear_solver = linear_solver_;
    opt.imperfection.kind = fem::parse_imperfection_kind(imperfection_, "--imperfection");
    opt.imperfection.parameter = imperfection_parameter_;
    opt.imperfection.factor = imperfection_factor_;
    opt.imperfection.centre_x = imperfection_x_;
    opt.imperfection.centre_y = imperfection_y_;
    opt.imperfection.radius = imperfection_radius_;
    opt.imperfection.cov = imperfection_cov_;
    opt.imperfection.correlation_length = imperfection_length_;
    opt.imperfection.seed = seed_;
    if (!no_vtu_) opt.vtu_directory = context.out / "vtu";
    opt.vtu_every = vtu_every_;

    soilprobe::Provenance provenance = context.provenance();
    provenance.seed = seed_;
    if (props_.size() > 5 && props_.substr(props_.size() - 5) == ".json")
      provenance.add_input(props_);

    fem::BiaxialProblem problem(*material, opt);
    try {
      problem.run();
    } catch (const soilprobe::ComputationError&) {
      // Keep what converged on disk, then report the failure.
      if (rank == 0)
        fem::write_biaxial_outputs(context.out, problem.result(), material->name(), lateral_,
                                   provenance);
      throw;
    }
    if (rank == 0) {
      fem::write_biaxial_outputs(context.out, problem.result(), material->name(), lateral_,
                                 provenance);
      const fem::RunStatistics s = fem::run_statistics(problem.result());
      spdlog::info("fem: {} increments, {:.2f} Newton iterations and {:.3f} s per increment, "
                   "{} cut-backs; results in {}",
                   s.converged_increments, s.newton_iterations_per_increment,
                   s.seconds_per_increment, s.cutbacks, context.out.string());
    }
    return 0;
#endif
  }

 private:
  std::string material_ = "drucker-prager";
  std::string props_;
  double lateral_ = 160e3;
  double axial_strain_ = 0.10;
  int steps_ = 100;
  int nx_ = 16, ny_ = 32, degree_ = 2;
  double width_ = 0.05, height_ = 0.10;
  double void_ratio_ = 0.22;
  double newton_rtol_ = 1e-10;
  int newton_max_ = 15;
  int max_cutbacks_ = 12;
  double limit_point_tangent_ = 0.01;
  bool no_line_search_ = false;
  std::string predictor_ = "extrapolated";
  std::string linear_solver_ = "Amesos_Klu";
  std::string imperfection_ = "none";
  std::string imperfection_parameter_;
  double imperfection_factor_ = 0.95;
  double imperfection_x_ = 0.5, imperfection_y_ = 0.5, imperfection_radius_ = 0.05;
  double imperfection_cov_ = 0.05, imperfection_length_ = 0.01;
  std::uint64_t seed_ = 1;
  int vtu_every_ = 10;
  bool no_vtu_ = false;
};

SOILPROBE_REGISTER_COMMAND(FemCommand);

}  // namespace

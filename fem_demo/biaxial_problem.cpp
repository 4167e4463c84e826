// The FE biaxial test (biaxial_problem.hpp): mesh, degrees of freedom, quadrature-point
// history, assembly of the Newton system, the load-increment loop with line search and
// cut-back, and the global measures from boundary forces and displacements.
//
// Structure (after deal.II's step-18 and step-42): BiaxialProblem::Impl::run() is the
// algorithm; every other member is one step of it.
#include "fem_demo/biaxial_problem.hpp"

#include <Amesos.h>

#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "constitutive/material_registry.hpp"
#include "fem_demo/field_output.hpp"
#include "fem_demo/localization.hpp"
#include "fem_demo/material_adapter.hpp"
#include "fem_demo/quadrature_point_history.hpp"

namespace soilprobe::fem {

// ---------------------------------------------------------------------------------------
// MPI: the FE demo is the only MPI user of the executable, so it initializes MPI on first
// use rather than in main(). Without mpirun the process is an MPI singleton (one rank).
// ---------------------------------------------------------------------------------------
namespace {

MPI_Comm world() {
  static std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize> session;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    static int argc = 1;
    static char name[] = "soilprobe";
    static char* args[] = {name, nullptr};
    static char** argv = args;
    // One thread per rank: the machine's cores go to MPI ranks, and the assembly is cheap
    // next to the direct solve.
    session = std::make_unique<dealii::Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
  }
  return MPI_COMM_WORLD;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Boundary ids of GridGenerator::subdivided_hyper_rectangle with colorize = true.
constexpr dealii::types::boundary_id kLeft = 0, kRight = 1, kBottom = 2, kTop = 3;

}  // namespace

BiaxialOptions::Predictor parse_predictor(const std::string& text, const std::string& key) {
  if (text == "tangent") return BiaxialOptions::Predictor::tangent;
  if (text == "extrapolated") return BiaxialOptions::Predictor::extrapolated;
  throw InputError(describe_bad_value("fem", key, "tangent | extrapolated", "'" + text + "'"));
}

void check_linear_solver(const std::string& text, const std::string& key) {
  if (text == "gmres-amg") return;
  Amesos factory;
  if (text.rfind("Amesos_", 0) == 0 && factory.Query(text.c_str())) return;
  std::string have = "gmres-amg";
  for (const char* s : {"Amesos_Klu", "Amesos_Lapack", "Amesos_Umfpack", "Amesos_Mumps", "Amesos_Superlu",
                        "Amesos_Superludist", "Amesos_Pardiso", "Amesos_Scalapack", "Amesos_Taucs", "Amesos_Dscpack"})
    if (factory.Query(s)) have += std::string(" | ") + s;
  throw InputError(describe_bad_value("fem", key, have, "'" + text + "'"));
}

int mpi_rank() { return static_cast<int>(dealii::Utilities::MPI::this_mpi_process(world())); }
int mpi_size() { return static_cast<int>(dealii::Utilities::MPI::n_mpi_processes(world())); }

// ---------------------------------------------------------------------------------------
class BiaxialProblem::Impl {
 public:
  Impl(const constitutive::Material& material, BiaxialOptions options);
  void run();
  BiaxialResult result;

  BiaxialProblem::FieldRange range(bool stress) const;

  // Benchmark hooks (BiaxialProblem::prepare_benchmark and friends).
  void prepare_benchmark(double axial_strain);
  double benchmark_assembly();
  double benchmark_newton_iteration();
  unsigned n_quadrature_points() const;
  std::array<double, 2> displacement_at(const dealii::Point<2>& x) const;

 private:
  using Cell = dealii::Triangulation<2>::cell_iterator;

  // What one assembly pass reports (reduced over all ranks).
  struct Assembly {
    bool ok = true;
    double min_pnewdt = std::numeric_limits<double>::infinity();
    std::string message;
    double residual_norm = 0;  ///< |f_ext - f_int| on the free dofs
    double force_scale = 0;    ///< max(|f_ext|, |f_int|) over all dofs
  };

  void check_options() const;
  void initialize();
  void make_grid();
  void setup_system();
  void setup_materials_and_history();
  void make_constraints(double top_displacement_increment);
  Assembly assemble(const dealii::TrilinosWrappers::MPI::Vector& displacement,
                    const dealii::AffineConstraints<double>& constraints);
  void solve_linear(dealii::TrilinosWrappers::MPI::Vector& du,
                    const dealii::AffineConstraints<double>& constraints);
  bool try_increment(double d_axial_strain, bool extrapolate, IncrementLog& log);
  void commit();
  BiaxialState measure(int newton_iterations);
  std::string limit_point() const;
  void write_fields(int index);

  const constitutive::Material& material_;
  BiaxialOptions opt_;
  MPI_Comm comm_;
  unsigned rank_;

  dealii::parallel::distributed::Triangulation<2> triangulation_;
  dealii::FESystem<2> fe_;
  dealii::DoFHandler<2> dof_handler_;
  dealii::QGauss<2> quadrature_;
  dealii::QGauss<1> face_quadrature_;
  dealii::IndexSet owned_dofs_, relevant_dofs_;
  std::vector<dealii::types::global_dof_index> top_y_dofs_;  ///< locally owned

  dealii::AffineConstraints<double> constraints_increment_;    ///< prescribed top step
  dealii::AffineConstraints<double> constraints_homogeneous_;  ///< Newton corrections

  dealii::TrilinosWrappers::SparseMatrix system_matrix_;
  dealii::TrilinosWrappers::MPI::Vector system_rhs_, internal_force_, external_force_;
  dealii::TrilinosWrappers::MPI::Vector solution_;    ///< u of the current iterate (owned)
  dealii::TrilinosWrappers::MPI::Vector committed_;   ///< u at the last converged increment
  dealii::TrilinosWrappers::MPI::Vector ghosted_;     ///< a ghosted copy for cell access
  dealii::TrilinosWrappers::MPI::Vector last_increment_;  ///< u_n - u_{n-1}
  double last_step_ = 0;  ///< its axial strain increment (0: none yet)

  dealii::CellDataStorage<Cell, QuadraturePointHistory> history_;
  std::vector<std::unique_ptr<constitutive::Material>> cell_materials_;  ///< imperfection
  dealii::Vector<float> cell_factor_;
  std::vector<std::string> state_names_;
  int void_ratio_state_ = -1;

  double axial_strain_ = 0;  ///< eps_a of the committed state
  double last_pnewdt_ = 1;   ///< min pnewdt of the last failed increment (1: none asked)
  std::vector<std::pair<double, std::filesystem::path>> snapshots_;
};

BiaxialProblem::Impl::Impl(const constitutive::Material& material, BiaxialOptions options)
    : material_(material),
      opt_(std::move(options)),
      comm_(world()),
      rank_(dealii::Utilities::MPI::this_mpi_process(comm_)),
      triangulation_(comm_),
      fe_(dealii::FE_Q<2>(std::max(1, opt_.degree)), 2),
      quadrature_(std::max(1, opt_.degree) + 1),
      face_quadrature_(std::max(1, opt_.degree) + 1) {
  check_options();
}

void BiaxialProblem::Impl::check_options() const {
  auto bad = [](const std::string& key, const std::string& expected, double got) {
    throw InputError(describe_bad_value("fem", key, expected, std::to_string(got)));
  };
  if (!(opt_.width > 0)) bad("width", "> 0 m", opt_.width);
  if (!(opt_.height > 0)) bad("height", "> 0 m", opt_.height);
  if (opt_.nx < 1) bad("nx", ">= 1", opt_.nx);
  if (opt_.ny < 1) bad("ny", ">= 1", opt_.ny);
  if (opt_.degree < 1 || opt_.degree > 4) bad("degree", "1..4", opt_.degree);
  if (!(opt_.lateral_pressure >= 0)) bad("lateral", ">= 0 Pa", opt_.lateral_pressure);
  if (!(opt_.axial_strain > 0 && opt_.axial_strain < 1))
    bad("axial-strain", "in (0, 1)", opt_.axial_strain);
  if (opt_.steps < 1) bad("steps", ">= 1", opt_.steps);
  if (!(opt_.newton_rtol > 0)) bad("newton-rtol", "> 0", opt_.newton_rtol);
  if (opt_.newton_max_iterations < 1) bad("newton-max-iterations", ">= 1", opt_.newton_max_iterations);
  if (!(opt_.initial_void_ratio > 0)) bad("void-ratio", "> 0", opt_.initial_void_ratio);
}

// ---------------------------------------------------------------------------------------
// The algorithm.
// ---------------------------------------------------------------------------------------
// Mesh, dofs, quadrature-point history, and the step-0 state: sigma = -p I everywhere
// balances the lateral traction with u = 0; the first assembly checks that equilibrium.
void BiaxialProblem::Impl::initialize() {
  make_grid();
  setup_system();
  setup_materials_and_history();

  result.n_cells = triangulation_.n_global_active_cells();
  result.n_dofs = dof_handler_.n_dofs();
  result.mpi_ranks = static_cast<int>(dealii::Utilities::MPI::n_mpi_processes(comm_));
  if (rank_ == 0)
    spdlog::info("fem: {} x {} Q{} cells ({} cells, {} dofs, {} rank(s)), material '{}', "
                 "lateral {} Pa, axial strain {}",
                 opt_.nx, opt_.ny, opt_.degree, result.n_cells, result.n_dofs,
                 result.mpi_ranks, material_.name(), opt_.lateral_pressure, opt_.axial_strain);

  // Step 0: records the initial state.
  {
    make_constraints(0.0);
    const Assembly a = assemble(solution_, constraints_homogeneous_);
    if (!a.ok) throw ComputationError("fem: the material update fails at the initial state: " + a.message);
    if (a.residual_norm > 1e-8 * std::max(a.force_scale, 1e-300))
      throw ComputationError("fem: the initial state is not in equilibrium (|R| = " +
                             std::to_string(a.residual_norm) + ")");
    commit();
    result.states.push_back(measure(0));
  }
}

void BiaxialProblem::Impl::run() {
  const auto t0 = Clock::now();
  initialize();
  if (opt_.vtu_directory.empty() == false) write_fields(0);

  const double nominal = opt_.axial_strain / opt_.steps;
  double step = nominal;
  int easy_in_a_row = 0, converged_increments = 0;
  Progress progress("fem biaxial", opt_.axial_strain);
  while (axial_strain_ < opt_.axial_strain * (1 - 1e-12)) {
    step = std::min(step, opt_.axial_strain - axial_strain_);
    int cutbacks = 0;
    for (;;) {
      IncrementLog log{converged_increments + 1, axial_strain_ + step, step, false, {}, 0, {}};
      const auto ti = Clock::now();
      // A retry after a cut-back uses the tangent predictor: the extrapolation of the
      // last increment is what just failed (e.g. at the onset of plastic flow).
      const bool extrapolate =
          opt_.predictor == BiaxialOptions::Predictor::extrapolated && cutbacks == 0;
      const bool ok = try_increment(step, extrapolate, log);
      log.seconds = seconds_since(ti);
      log.converged = ok;
      result.increments.push_back(log);
      if (ok) break;
      if (++cutbacks > opt_.max_cutbacks) {
        result.stop_reason = "increment to axial strain " + std::to_string(axial_strain_ + step) +
                             " failed after " + std::to_string(opt_.max_cutbacks) +
                             " cut-backs: " + log.cutback_reason;
        result.seconds = seconds_since(t0);
        const std::string limit = limit_point();
        if (!limit.empty()) {
          // The end of this test's curve, not an error: see BiaxialOptions::limit_point_tangent.
          result.ended_at_limit_point = true;
          result.stop_reason = limit + "; " + result.stop_reason;
          if (rank_ == 0) spdlog::warn("fem: the test ends at a limit point: {}", result.stop_reason);
          break;
        }
        if (!opt_.vtu_directory.empty() && rank_ == 0) write_pvd_record(opt_.vtu_directory, snapshots_);
        throw ComputationError("fem: " + result.stop_reason);
      }
      // The law's pnewdt says how much smaller the increment should be (Abaqus
      // semantics); Newton trouble halves it.
      const double factor = std::clamp(last_pnewdt_, 0.1, 0.5);
      if (rank_ == 0)
        spdlog::warn("fem: cut back increment to eps_a = {:.6g} (d = {:.3g}): {}",
                     axial_strain_ + step, step, log.cutback_reason);
      step *= factor;
      easy_in_a_row = 0;
    }
    if (result.ended_at_limit_point) break;
    // Converged: accept, measure, maybe grow the step back towards the nominal size.
    const IncrementLog& done = result.increments.back();
    last_increment_ = solution_;
    last_increment_ -= committed_;
    last_step_ = done.d_axial_strain;
    commit();
    axial_strain_ = done.axial_strain;
    ++converged_increments;
    const int iterations = static_cast<int>(done.iterations.size()) - 1;
    result.states.push_back(measure(iterations));
    if (!opt_.vtu_directory.empty() && opt_.vtu_every > 0 &&
        converged_increments % opt_.vtu_every == 0)
      write_fields(converged_increments);
    easy_in_a_row = (cutbacks == 0 && iterations <= 6) ? easy_in_a_row + 1 : 0;
    if (easy_in_a_row >= 2 && step < nominal) step = std::min(nominal, 1.5 * step);
    progress.update(axial_strain_);
  }
  progress.finish();
  if (!opt_.vtu_directory.empty()) {
    if (opt_.vtu_every <= 0 || converged_increments % opt_.vtu_every != 0)
      write_fields(converged_increments);
    if (rank_ == 0) write_pvd_record(opt_.vtu_directory, snapshots_);
  }
  result.completed = !result.ended_at_limit_point;
  result.seconds = seconds_since(t0);
  if (rank_ == 0)
    spdlog::info("fem: done, {} increments ({} attempts), {:.2f} s: {} assemblies {:.2f} s, "
                 "{} linear solves {:.2f} s",
                 converged_increments, result.increments.size(), result.seconds,
                 result.assemblies, result.assembly_seconds, result.solves, result.solve_seconds);
}

// ---------------------------------------------------------------------------------------
// Mesh and degrees of freedom.
// ---------------------------------------------------------------------------------------
void BiaxialProblem::Impl::make_grid() {
  dealii::GridGenerator::subdivided_hyper_rectangle(
      triangulation_, {static_cast<unsigned>(opt_.nx), static_cast<unsigned>(opt_.ny)},
      dealii::Point<2>(0, 0), dealii::Point<2>(opt_.width, opt_.height), /*colorize=*/true);
}

void BiaxialProblem::Impl::setup_system() {
  using namespace dealii;
  dof_handler_.reinit(triangulation_);
  dof_handler_.distribute_dofs(fe_);
  owned_dofs_ = dof_handler_.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant_dofs_);

  // The y-dofs on the top platen that this rank owns: their internal forces sum to the
  // platen reaction.
  const FEValuesExtractors::Vector displacement(0);
  const ComponentMask y_mask = fe_.component_mask(FEValuesExtractors::Scalar(1));
  const IndexSet top_y = DoFTools::extract_boundary_dofs(dof_handler_, y_mask, {kTop});
  for (const auto i : top_y)
    if (owned_dofs_.is_element(i)) top_y_dofs_.push_back(i);

  make_constraints(0.0);
  DynamicSparsityPattern dsp(relevant_dofs_);
  DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_homogeneous_, false);
  SparsityTools::distribute_sparsity_pattern(dsp, owned_dofs_, comm_, relevant_dofs_);
  system_matrix_.reinit(owned_dofs_, owned_dofs_, dsp, comm_);

  system_rhs_.reinit(owned_dofs_, comm_);
  internal_force_.reinit(owned_dofs_, comm_);
  external_force_.reinit(owned_dofs_, comm_);
  solution_.reinit(owned_dofs_, comm_);
  committed_.reinit(owned_dofs_, comm_);
  last_increment_.reinit(owned_dofs_, comm_);
  ghosted_.reinit(owned_dofs_, relevant_dofs_, comm_);
}

// Bottom: u_y = 0 (the base platen, smooth). One point of the bottom, the vertex nearest to
// the bottom centre, also has u_x = 0: it removes the rigid translation in x and nothing
// else, so a homogeneous state stays exactly homogeneous. Top: u_y prescribed, u_x free.
void BiaxialProblem::Impl::make_constraints(double top_increment) {
  using namespace dealii;
  const ComponentMask y_mask = fe_.component_mask(FEValuesExtractors::Scalar(1));
  const double x_pin = std::round(0.5 * opt_.nx) * opt_.width / opt_.nx;
  const double tol = 1e-9 * opt_.width / opt_.nx;

  for (auto* c : {&constraints_increment_, &constraints_homogeneous_}) {
    const bool inhomogeneous = (c == &constraints_increment_);
    c->clear();
    c->reinit(relevant_dofs_);
    VectorTools::interpolate_boundary_values(dof_handler_, kBottom, Functions::ZeroFunction<2>(2),
                                             *c, y_mask);
    VectorTools::interpolate_boundary_values(
        dof_handler_, kTop, Functions::ConstantFunction<2>(inhomogeneous ? top_increment : 0.0, 2),
        *c, y_mask);
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
      if (cell->is_artificial()) continue;
      for (const unsigned v : cell->vertex_indices()) {
        const Point<2>& x = cell->vertex(v);
        if (std::abs(x[0] - x_pin) < tol && std::abs(x[1]) < tol) {
          const auto dof = cell->vertex_dof_index(v, 0);
          if (!c->is_constrained(dof)) c->add_line(dof);
        }
      }
    }
    c->close();
  }
}

// One material object per cell when an imperfection scales a parameter; otherwise the
// sample's material everywhere. Then the initial state sigma_0 = -p I at every point.
void BiaxialProblem::Impl::setup_materials_and_history() {
  using namespace dealii;
  state_names_ = material_.state_names();
  for (std::size_t k = 0; k < state_names_.size(); ++k)
    if (state_names_[k] == "void_ratio" || state_names_[k] == "e_void" || state_names_[k] == "e")
      void_ratio_state_ = static_cast<int>(k);

  const bool imperfect = opt_.imperfection.kind != Imperfection::Kind::none;
  int parameter = -1;
  std::function<std::unique_ptr<constitutive::Material>(const std::vector<double>&)> make =
      opt_.material_from_props;
  std::vector<constitutive::ParameterSpec> specs;
  if (imperfect) {
    specs = material_.parameter_specs();
    for (std::size_t k = 0; k < specs.size(); ++k)
      if (specs[k].name == opt_.imperfection.parameter) parameter = static_cast<int>(k);
    if (parameter < 0) {
      std::string names;
      for (const auto& s : specs) names += (names.empty() ? "" : ", ") + s.name;
      throw InputError(describe_bad_value("fem", "imperfection-parameter",
                                          "a parameter of '" + material_.name() + "' (" + names + ")",
                                          "'" + opt_.imperfection.parameter + "'"));
    }
    if (!make) make = constitutive::find_material(material_.name()).make;
  }

  cell_factor_.reinit(triangulation_.n_active_cells());
  const std::vector<double> props = material_.props();
  const constitutive::Vector sigma0 = isotropic_stress(opt_.lateral_pressure);
  const unsigned n_q = quadrature_.size();
  for (const auto& cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const constitutive::Material* m = &material_;
    if (imperfect) {
      const Point<2> c = cell->center();
      const double f = opt_.imperfection.factor_at(c[0], c[1], opt_.width, opt_.height);
      cell_factor_[cell->active_cell_index()] = static_cast<float>(f);
      if (f != 1.0) {
        std::vector<double> scaled = props;
        const auto& s = specs[static_cast<std::size_t>(parameter)];
        scaled[static_cast<std::size_t>(parameter)] = std::clamp(props[static_cast<std::size_t>(parameter)] * f, s.min, s.max);
        cell_materials_.push_back(make(scaled));
        m = cell_materials_.back().get();
      }
    } else {
      cell_factor_[cell->active_cell_index()] = 1.0f;
    }
    history_.initialize(cell, n_q);
    for (auto& h : history_.get_data(cell)) {
      h->material = m;
      h->stress = sigma0;
      h->strain = constitutive::Vector::Zero(kNtens);
      m->initialize_state(h->stress, h->statev);
      h->trial_stress = h->stress;
      h->trial_statev = h->statev;
      h->trial_strain = h->strain;
      h->tangent = constitutive::Matrix::Zero(kNtens, kNtens);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Assembly: the Newton system K du = f_ext - f_int(u) at the displacement `u`, with the
// material updated at every quadrature point from its committed state by the strain
// increment eps(u) - eps_n. The element matrix is B^T D B with the law's consistent tangent
// D, so Newton converges quadratically when the law's tangent is consistent.
// ---------------------------------------------------------------------------------------
BiaxialProblem::Impl::Assembly BiaxialProblem::Impl::assemble(
    const dealii::TrilinosWrappers::MPI::Vector& u, const dealii::AffineConstraints<double>& constraints) {
  using namespace dealii;
  const auto t0 = Clock::now();
  ghosted_ = u;
  system_matrix_ = 0;
  system_rhs_ = 0;
  internal_force_ = 0;
  external_force_ = 0;

  FEValues<2> fe_values(fe_, quadrature_, update_gradients | update_JxW_values);
  FEFaceValues<2> fe_face(fe_, face_quadrature_,
                          update_values | update_normal_vectors | update_JxW_values);
  const FEValuesExtractors::Vector disp(0);
  const unsigned dpc = fe_.n_dofs_per_cell(), n_q = quadrature_.size();
  FullMatrix<double> cell_matrix(dpc, dpc);
  dealii::Vector<double> cell_rhs(dpc), cell_fint(dpc), cell_fext(dpc);
  std::vector<types::global_dof_index> dofs(dpc);
  Eigen::VectorXd u_local(dpc);
  Eigen::Matrix<double, 3, Eigen::Dynamic> B(3, dpc);
  Eigen::MatrixXd DB(3, dpc), Ke(dpc, dpc);
  Eigen::VectorXd fe_int(dpc);
  const double dtime = 1.0;

  Assembly a;
  for (const auto& cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned i = 0; i < dpc; ++i) u_local[i] = ghosted_(dofs[i]);
    Ke.setZero();
    fe_int.setZero();
    const auto points = history_.get_data(cell);
    for (unsigned q = 0; q < n_q; ++q) {
      for (unsigned i = 0; i < dpc; ++i)
        B.col(i) = in_plane_strain(fe_values[disp].symmetric_gradient(i, q));
      QuadraturePointHistory& h = *points[q];
      h.trial_strain = plane_strain_voigt(B * u_local);
      const constitutive::Vector dstrain = h.trial_strain - h.strain;
      h.trial_stress = h.stress;
      h.trial_statev = h.statev;
      h.tangent.setZero(kNtens, kNtens);
      const constitutive::UpdateResult r =
          h.material->update(dstrain, dtime, h.trial_stress, h.trial_statev, h.tangent);
      if (!r.ok || !h.trial_stress.allFinite() || !h.tangent.allFinite()) {
        if (a.ok) a.message = r.ok ? "non-finite stress or tangent" : r.message;
        a.ok = false;
        a.min_pnewdt = std::min(a.min_pnewdt, r.ok ? 0.5 : r.pnewdt);
        h.trial_stress = h.stress;  // keep the assembly finite; this iterate is rejected
        h.tangent.setZero(kNtens, kNtens);
        continue;
      }
      if (r.pnewdt < a.min_pnewdt) {
        a.min_pnewdt = r.pnewdt;
        if (r.pnewdt < 1 && !r.message.empty()) a.message = r.message;
      }
      const double jxw = fe_values.JxW(q);
      DB.noalias() = in_plane_tangent(h.tangent) * B;
      Ke.noalias() += jxw * B.transpose() * DB;
      fe_int.noalias() += jxw * B.transpose() * in_plane_stress(h.trial_stress);
    }

    // Lateral pressure: the traction t = -p n on the left and right sides, in the
    // reference configuration (small strain).
    cell_fext = 0;
    for (const unsigned f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      if (id != kLeft && id != kRight) continue;
      fe_face.reinit(cell, f);
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) {
        const Tensor<1, 2> t = -opt_.lateral_pressure * fe_face.normal_vector(q);
        for (unsigned i = 0; i < dpc; ++i) {
          const unsigned comp = fe_.system_to_component_index(i).first;
          cell_fext[i] += fe_face.shape_value(i, q) * t[comp] * fe_face.JxW(q);
        }
      }
    }

    for (unsigned i = 0; i < dpc; ++i) {
      cell_fint[i] = fe_int[i];
      cell_rhs[i] = cell_fext[i] - fe_int[i];
      for (unsigned j = 0; j < dpc; ++j) cell_matrix(i, j) = Ke(i, j);
    }
    constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, system_matrix_, system_rhs_);
    internal_force_.add(dofs, cell_fint);
    external_force_.add(dofs, cell_fext);
  }
  system_matrix_.compress(VectorOperation::add);
  system_rhs_.compress(VectorOperation::add);
  internal_force_.compress(VectorOperation::add);
  external_force_.compress(VectorOperation::add);

  // Reductions: every rank must agree whether this iterate is acceptable.
  const int all_ok = Utilities::MPI::min(a.ok ? 1 : 0, comm_);
  if (!all_ok && a.ok) a.message = "material update failed on another rank";
  a.ok = all_ok != 0;
  a.min_pnewdt = Utilities::MPI::min(a.min_pnewdt, comm_);
  a.residual_norm = system_rhs_.l2_norm();
  a.force_scale = std::max(external_force_.l2_norm(), internal_force_.l2_norm());
  result.assembly_seconds += seconds_since(t0);
  ++result.assemblies;
  return a;
}

void BiaxialProblem::Impl::solve_linear(dealii::TrilinosWrappers::MPI::Vector& du,
                                        const dealii::AffineConstraints<double>& constraints) {
  const auto t0 = Clock::now();
  du.reinit(owned_dofs_, comm_);
  bool solved = false;
  if (opt_.linear_solver == "gmres-amg") {
    // Iterative: GMRES with algebraic multigrid (Trilinos ML), to a tight tolerance so that
    // the Newton iteration keeps its quadratic rate. Falls back to the direct solver when
    // GMRES stalls (an indefinite tangent past the peak).
    const double b = system_rhs_.l2_norm();
    if (b == 0) {
      solved = true;
    } else {
      dealii::TrilinosWrappers::PreconditionAMG amg;
      dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
      data.elliptic = true;
      data.higher_order_elements = opt_.degree > 1;
      data.smoother_sweeps = 2;
      data.aggregation_threshold = 0.02;
      std::vector<std::vector<bool>> modes;
      dealii::DoFTools::extract_constant_modes(dof_handler_, dealii::ComponentMask(), modes);
      data.constant_modes = modes;
      amg.initialize(system_matrix_, data);
      dealii::SolverControl control(500, 1e-11 * b);
      dealii::TrilinosWrappers::SolverGMRES gmres(
          control, dealii::TrilinosWrappers::SolverGMRES::AdditionalData(false, 200));
      try {
        gmres.solve(system_matrix_, du, system_rhs_, amg);
        solved = true;
      } catch (const std::exception& e) {
        // SolverControl::NoConvergence, or AztecOO's "loss of precision" (ExcTrilinosError)
        if (rank_ == 0) spdlog::debug("fem: GMRES failed ({}); direct solve instead", e.what());
        du = 0;
      }
    }
  }
  if (!solved) {
    // A sparse direct solve: the tangent of a non-associated law is unsymmetric and may be
    // indefinite near the peak, where Krylov methods struggle.
    dealii::SolverControl control(1, 0);
    const std::string direct = opt_.linear_solver == "gmres-amg" ? "Amesos_Klu" : opt_.linear_solver;
    dealii::TrilinosWrappers::SolverDirect::AdditionalData data(false, direct);
    dealii::TrilinosWrappers::SolverDirect solver(control, data);
    solver.solve(system_matrix_, du, system_rhs_);
  }
  constraints.distribute(du);
  result.solve_seconds += seconds_since(t0);
  ++result.solves;
}

// ---------------------------------------------------------------------------------------
// One load increment: a predictor that satisfies the prescribed top displacement (the last
// increment scaled, or a tangent solve), then Newton corrections with homogeneous
// constraints and a backtracking line search. Returns false (with the reason in
// log.cutback_reason) when the increment must be redone smaller.
// ---------------------------------------------------------------------------------------
bool BiaxialProblem::Impl::try_increment(double d_axial_strain, bool extrapolate,
                                         IncrementLog& log) {
  using dealii::TrilinosWrappers::MPI::Vector;
  const double top_increment = -d_axial_strain * opt_.height;  // compression: u_y < 0
  make_constraints(top_increment);
  last_pnewdt_ = 1.0;

  Vector du;
  solution_ = committed_;
  if (extrapolate && last_step_ > 0) {
    // Predictor: the last converged increment scaled to this one.
    solution_.add(d_axial_strain / last_step_, last_increment_);
  } else {
    // Predictor: K(u_n) du = f_ext - f_int(u_n) with du_top prescribed.
    const Assembly start = assemble(solution_, constraints_increment_);
    if (!start.ok) {
      log.cutback_reason = "material update failed at the start state: " + start.message;
      return false;
    }
    solve_linear(du, constraints_increment_);
    solution_ += du;
  }

  Assembly a = assemble(solution_, constraints_homogeneous_);
  last_pnewdt_ = a.min_pnewdt;
  log.iterations.push_back({0, a.residual_norm, a.residual_norm / a.force_scale, 1.0});
  if (!a.ok) {
    log.cutback_reason = "material update failed after the predictor: " + a.message;
    return false;
  }
  auto report = [&](const NewtonIteration& it) {
    if (rank_ != 0) return;
    const auto& its = log.iterations;
    std::string rate;
    if (its.size() >= 3) {
      const double r0 = its[its.size() - 3].relative, r1 = its[its.size() - 2].relative, r2 = it.relative;
      if (r0 > 0 && r1 > 0 && r2 > 0 && r0 != r1)
        rate = fmt::format(", order {:.2f}", std::log(r2 / r1) / std::log(r1 / r0));
    }
    spdlog::debug("fem: increment {} eps_a {:.6g}  it {:2d}  |R| {:.3e}  rel {:.3e}  alpha {:.3g}{}",
                  log.increment, log.axial_strain, it.iteration, it.residual_norm, it.relative,
                  it.line_search_alpha, rate);
  };
  report(log.iterations.back());

  for (int it = 1;; ++it) {
    const double relative = a.residual_norm / a.force_scale;
    if (relative <= opt_.newton_rtol) {
      if (a.min_pnewdt < 1.0) {
        log.cutback_reason = "pnewdt " + std::to_string(a.min_pnewdt) + " < 1: " + a.message;
        return false;
      }
      return true;
    }
    if (it > opt_.newton_max_iterations) {
      log.cutback_reason = "Newton did not converge in " + std::to_string(opt_.newton_max_iterations) +
                           " iterations (relative residual " + std::to_string(relative) + ")";
      return false;
    }
    solve_linear(du, constraints_homogeneous_);
    const Vector start = solution_;
    const double r_start = a.residual_norm;
    double alpha = 1.0;
    for (;;) {
      solution_ = start;
      solution_.add(alpha, du);
      a = assemble(solution_, constraints_homogeneous_);
      last_pnewdt_ = std::min(last_pnewdt_, a.min_pnewdt);
      // Armijo-type sufficient decrease of the residual norm; give up shrinking below 1/32.
      const bool decrease = a.ok && a.residual_norm <= (1.0 - 1e-4 * alpha) * r_start;
      if (!opt_.line_search || decrease) break;
      if (alpha < 1.0 / 32) {
        if (a.ok) break;  // accept the short step; Newton's iteration limit decides
        log.cutback_reason = "material update failed in the line search: " + a.message;
        return false;
      }
      alpha *= 0.5;
    }
    if (!a.ok) {
      log.cutback_reason = "material update failed: " + a.message;
      return false;
    }
    log.iterations.push_back({it, a.residual_norm, a.residual_norm / a.force_scale, alpha});
    report(log.iterations.back());
  }
}

// Whether the last converged state is at a limit point of the test (see
// BiaxialOptions::limit_point_tangent): the description of why, or empty. Decided from the
// converged states alone, so every MPI rank decides alike.
std::string BiaxialProblem::Impl::limit_point() const {
  const auto& s = result.states;
  if (!(opt_.limit_point_tangent > 0.0) || s.size() < 3) return {};
  const auto tangent = [&](std::size_t k) {
    return (s[k].q - s[k - 1].q) / (s[k].axial_strain - s[k - 1].axial_strain);
  };
  const double first = tangent(1), last = tangent(s.size() - 1);
  const BiaxialState& end = s.back();
  if (end.min_acoustic_det < 0.0)
    return fmt::format("loss of ellipticity at axial strain {:.6f} (normalised acoustic "
                       "determinant {:.3g}, q = {:.6g} Pa)",
                       end.axial_strain, end.min_acoustic_det, end.q);
  if (first > 0.0 && last <= opt_.limit_point_tangent * first)
    return fmt::format("limit point at axial strain {:.6f} (tangent dq/deps_a {:.3g} of the "
                       "initial, q = {:.6g} Pa)",
                       end.axial_strain, last / first, end.q);
  return {};
}

void BiaxialProblem::Impl::commit() {
  committed_ = solution_;
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& h : history_.get_data(cell)) h->commit();
}

// ---------------------------------------------------------------------------------------
// Global measures of the committed state, from boundary forces and displacements:
//   sigma_yy = (platen reaction) / W, the sum of the internal forces on the top y-dofs;
//   sigma_xx = -p, the applied lateral traction;
//   eps_yy = u_y(top) / H (prescribed); eps_xx = (mean u_x(right) - mean u_x(left)) / W.
// ---------------------------------------------------------------------------------------
BiaxialState BiaxialProblem::Impl::measure(int newton_iterations) {
  using namespace dealii;
  double top_force = 0;
  for (const auto i : top_y_dofs_) top_force += internal_force_(i);
  top_force = Utilities::MPI::sum(top_force, comm_);

  ghosted_ = committed_;
  FEFaceValues<2> fe_face(fe_, face_quadrature_, update_values | update_JxW_values);
  FEValues<2> fe_values(fe_, quadrature_, update_JxW_values);
  const FEValuesExtractors::Scalar ux(0);
  std::vector<double> ux_values(face_quadrature_.size());
  double right = 0, left = 0, szz = 0, void_ratio = 0, volume = 0;
  double max_shear = 0, min_det = std::numeric_limits<double>::infinity();
  for (const auto& cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const unsigned f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      if (id != kLeft && id != kRight) continue;
      fe_face.reinit(cell, f);
      fe_face[ux].get_function_values(ghosted_, ux_values);
      double integral = 0;
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) integral += ux_values[q] * fe_face.JxW(q);
      (id == kRight ? right : left) += integral;
    }
    fe_values.reinit(cell);
    const auto points = history_.get_data(cell);
    for (unsigned q = 0; q < quadrature_.size(); ++q) {
      const QuadraturePointHistory& h = *points[q];
      const double jxw = fe_values.JxW(q);
      volume += jxw;
      szz += h.stress[2] * jxw;
      if (void_ratio_state_ >= 0) void_ratio += h.statev[void_ratio_state_] * jxw;
      const double g = std::hypot(h.strain[0] - h.strain[1], h.strain[3]);
      max_shear = std::max(max_shear, g);
      if (h.tangent.size() == kNtens * kNtens && h.tangent.allFinite() && h.tangent.norm() > 0)
        min_det = std::min(min_det, min_acoustic_determinant(h.tangent).normalized);
    }
  }
  right = Utilities::MPI::sum(right, comm_);
  left = Utilities::MPI::sum(left, comm_);
  szz = Utilities::MPI::sum(szz, comm_);
  void_ratio = Utilities::MPI::sum(void_ratio, comm_);
  volume = Utilities::MPI::sum(volume, comm_);
  max_shear = Utilities::MPI::max(max_shear, comm_);
  min_det = Utilities::MPI::min(min_det, comm_);

  BiaxialState s{};
  s.axial_strain = axial_strain_;
  s.eps_yy = -axial_strain_;
  s.eps_xx = (right - left) / (opt_.height * opt_.width);
  s.sigma_xx = -opt_.lateral_pressure;
  s.sigma_yy = top_force / opt_.width;
  s.sigma_zz = szz / volume;
  Eigen::Matrix2d sigma, eps;
  sigma << s.sigma_xx, 0, 0, s.sigma_yy;
  eps << s.eps_xx, 0, 0, s.eps_yy;
  const PQ pq = biaxial_pq(sigma);
  const EGamma eg = biaxial_egamma(eps);
  s.p = pq.p;
  s.q = pq.q;
  s.e = eg.e;
  s.gamma = eg.gamma;
  s.void_ratio = void_ratio_state_ >= 0
                     ? void_ratio / volume
                     : opt_.initial_void_ratio - (1 + opt_.initial_void_ratio) * eg.e;
  s.max_shear_strain = max_shear;
  s.min_acoustic_det = std::isfinite(min_det) ? min_det : 0.0;
  s.newton_iterations = newton_iterations;
  return s;
}

// ---------------------------------------------------------------------------------------
// VTU fields: cell averages over the quadrature points.
// ---------------------------------------------------------------------------------------
void BiaxialProblem::Impl::write_fields(int index) {
  using namespace dealii;
  const unsigned n = triangulation_.n_active_cells();
  auto field = [n](const std::string& name) { return CellField{name, dealii::Vector<float>(n)}; };
  std::vector<CellField> f;
  for (const char* name : {"sigma_xx_Pa", "sigma_yy_Pa", "sigma_zz_Pa", "sigma_xy_Pa", "eps_xx",
                           "eps_yy", "gamma_xy", "p_Pa", "q_Pa", "gamma_max",
                           "acoustic_det_min_normalized", "imperfection_factor", "subdomain"})
    f.push_back(field(name));
  for (const auto& s : state_names_) f.push_back(field("statev_" + s));

  for (const auto& cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const unsigned c = cell->active_cell_index();
    const auto points = history_.get_data(cell);
    const double w = 1.0 / points.size();
    constitutive::Vector sig = constitutive::Vector::Zero(kNtens), eps = sig;
    Eigen::VectorXd sv = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(state_names_.size()));
    double gmax = 0, det = std::numeric_limits<double>::infinity();
    for (const auto& h : points) {
      sig += w * h->stress;
      eps += w * h->strain;
      if (sv.size() > 0) sv += w * h->statev;
      gmax = std::max(gmax, std::hypot(h->strain[0] - h->strain[1], h->strain[3]));
      if (h->tangent.size() == kNtens * kNtens && h->tangent.norm() > 0)
        det = std::min(det, min_acoustic_determinant(h->tangent).normalized);
    }
    Eigen::Matrix2d s2;
    s2 << sig[0], sig[3], sig[3], sig[1];
    const PQ pq = principal_pq(s2);
    const double values[] = {sig[0], sig[1], sig[2], sig[3], eps[0], eps[1], eps[3], pq.p, pq.q,
                             gmax,   std::isfinite(det) ? det : 0.0, cell_factor_[c],
                             static_cast<double>(rank_)};
    std::size_t k = 0;
    for (const double v : values) f[k++].values[c] = static_cast<float>(v);
    for (Eigen::Index j = 0; j < sv.size(); ++j) f[k++].values[c] = static_cast<float>(sv[j]);
  }
  ghosted_ = committed_;
  const auto path = write_vtu_fields(dof_handler_, ghosted_, f, opt_.vtu_directory, index, comm_);
  snapshots_.emplace_back(axial_strain_, path);
  result.vtu_files.push_back(path);
}

// ---------------------------------------------------------------------------------------
// Inspection.
// ---------------------------------------------------------------------------------------
BiaxialProblem::FieldRange BiaxialProblem::Impl::range(bool stress) const {
  using dealii::Utilities::MPI::max;
  using dealii::Utilities::MPI::min;
  BiaxialProblem::FieldRange r;
  r.min = constitutive::Vector::Constant(kNtens, std::numeric_limits<double>::infinity());
  r.max = constitutive::Vector::Constant(kNtens, -std::numeric_limits<double>::infinity());
  for (const auto& cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto& h : history_.get_data(cell)) {
      const constitutive::Vector& v = stress ? h->stress : h->strain;
      r.min = r.min.cwiseMin(v);
      r.max = r.max.cwiseMax(v);
    }
  }
  for (int k = 0; k < kNtens; ++k) {
    r.min[k] = min(r.min[k], comm_);
    r.max[k] = max(r.max[k], comm_);
  }
  return r;
}

std::array<double, 2> BiaxialProblem::Impl::displacement_at(const dealii::Point<2>& x) const {
  using namespace dealii;
  const double tol = 1e-12 * std::max(opt_.width, opt_.height);
  if (x[0] < -tol || x[0] > opt_.width + tol || x[1] < -tol || x[1] > opt_.height + tol)
    throw InputError(describe_bad_value("fem", "point", "inside the sample [0, W] x [0, H]",
                                        "(" + std::to_string(x[0]) + ", " + std::to_string(x[1]) + ")"));
  // The owner of the first cell that contains x evaluates; a sum over ranks distributes it.
  TrilinosWrappers::MPI::Vector u(owned_dofs_, relevant_dofs_, comm_);
  u = committed_;
  double value[3] = {0, 0, 0};  // u_x, u_y, found
  for (const auto& cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    const Point<2> lo = cell->vertex(0), hi = cell->vertex(3);
    if (x[0] < lo[0] - tol || x[0] > hi[0] + tol || x[1] < lo[1] - tol || x[1] > hi[1] + tol)
      continue;
    // Axis-aligned rectangles: the reference point is an affine map of x.
    const Point<2> xi((x[0] - lo[0]) / (hi[0] - lo[0]), (x[1] - lo[1]) / (hi[1] - lo[1]));
    const Quadrature<2> point(std::vector<Point<2>>{xi}, std::vector<double>{1.0});
    FEValues<2> fe_values(fe_, point, update_values);
    fe_values.reinit(cell);
    std::vector<Vector<double>> v(1, Vector<double>(2));
    fe_values.get_function_values(u, v);
    value[0] = v[0][0];
    value[1] = v[0][1];
    value[2] = 1;
    break;
  }
  // Several ranks may own a cell touching x (a point on a partition boundary): average.
  double sum[3];
  Utilities::MPI::sum(ArrayView<const double>(value, 3), comm_, ArrayView<double>(sum, 3));
  return {sum[0] / sum[2], sum[1] / sum[2]};
}

// ---------------------------------------------------------------------------------------
// Benchmark hooks: the state is the initial one plus one tangent-predictor step to
// `axial_strain` (not iterated to equilibrium), so that the material updates of every
// assembly start from the committed initial state and go as far into plastic flow as a
// real increment of that size; each call repeats the same work.
// ---------------------------------------------------------------------------------------
void BiaxialProblem::Impl::prepare_benchmark(double axial_strain) {
  initialize();
  make_constraints(-axial_strain * opt_.height);
  const Assembly start = assemble(solution_, constraints_increment_);
  if (!start.ok) throw ComputationError("fem benchmark: material update failed: " + start.message);
  dealii::TrilinosWrappers::MPI::Vector du;
  solve_linear(du, constraints_increment_);
  solution_ += du;
}

double BiaxialProblem::Impl::benchmark_assembly() {
  const Assembly a = assemble(solution_, constraints_homogeneous_);
  if (!a.ok) throw ComputationError("fem benchmark: material update failed: " + a.message);
  return a.residual_norm;
}

double BiaxialProblem::Impl::benchmark_newton_iteration() {
  const double r = benchmark_assembly();
  dealii::TrilinosWrappers::MPI::Vector du;
  solve_linear(du, constraints_homogeneous_);
  return r + 0 * du.l2_norm();
}

unsigned BiaxialProblem::Impl::n_quadrature_points() const {
  return triangulation_.n_global_active_cells() * quadrature_.size();
}

// ---------------------------------------------------------------------------------------
void BiaxialProblem::prepare_benchmark(double axial_strain) { impl_->prepare_benchmark(axial_strain); }
double BiaxialProblem::benchmark_assembly() { return impl_->benchmark_assembly(); }
double BiaxialProblem::benchmark_newton_iteration() { return impl_->benchmark_newton_iteration(); }
unsigned BiaxialProblem::n_quadrature_points() const { return impl_->n_quadrature_points(); }

BiaxialProblem::FieldRange BiaxialProblem::stress_range() const { return impl_->range(true); }
BiaxialProblem::FieldRange BiaxialProblem::strain_range() const { return impl_->range(false); }
std::array<double, 2> BiaxialProblem::displacement_at(double x, double y) const {
  return impl_->displacement_at(dealii::Point<2>(x, y));
}

BiaxialProblem::BiaxialProblem(const constitutive::Material& material, BiaxialOptions options)
    : impl_(std::make_unique<Impl>(material, std::move(options))) {}
BiaxialProblem::~BiaxialProblem() = default;
void BiaxialProblem::run() { impl_->run(); }
const BiaxialResult& BiaxialProblem::result() const { return impl_->result; }

}  // namespace soilprobe::fem

// The plane-strain biaxial test as a finite-element boundary-value problem
// (docs/fem-demo.md): the continuum counterpart of the DEM biaxial test, run with any
// material law behind constitutive/material.hpp.
//
//            u_y = -eps_a H (top platen: displacement-controlled, smooth: t_x = 0)
//          +---------------------+
//   t = p  |                     |  t = p      lateral pressure as a follower-free traction
//   ------>|   sigma_0 = -p I    |<------      (small strain: reference configuration)
//          |                     |
//          +----------o----------+
//            u_y = 0, and u_x = 0 at the bottom centre o (removes the rigid x translation)
//
// Small-strain incremental formulation: each load increment prescribes the top
// displacement; the global Newton-Raphson iteration uses the law's consistent tangent,
// a backtracking line search and load-step cut-back driven by the law's pnewdt and by
// Newton non-convergence. The initial stress sigma_0 = -p I at every quadrature point is
// in equilibrium with the lateral traction at step 0.
//
// This header is deliberately free of deal.II (the implementation is a pimpl), so that the
// command line and the tests compile in seconds. Serial by default; under `mpirun -n K`
// the mesh is a parallel::distributed::Triangulation and the same curve comes out.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "constitutive/material.hpp"
#include "fem_demo/imperfection.hpp"

namespace soilprobe::fem {

/// Everything that defines one FE biaxial run. Units: SI (m, Pa).
struct BiaxialOptions {
  double width = 0.05;   ///< sample width W [m] (x, lateral)
  double height = 0.10;  ///< sample height H [m] (y, axial); default W:H = 1:2
  int nx = 16;           ///< elements across the width
  int ny = 32;           ///< elements along the height
  int degree = 2;        ///< polynomial degree of the displacement (Q2 default)

  double lateral_pressure = 1.0e5;  ///< p > 0 [Pa], compression-positive; sigma_0 = -p I
  double axial_strain = 0.10;       ///< final compressive axial strain eps_a = -u_y(top)/H
  int steps = 100;                  ///< nominal number of equal load increments
  /// Void ratio of the sample at the start, for laws without a void-ratio state variable
  /// (it is then updated by the volumetric strain: e_v = e_v0 - (1 + e_v0) e).
  double initial_void_ratio = 0.22;

  // Global Newton-Raphson.
  double newton_rtol = 1e-10;  ///< |R| <= rtol * force scale (see docs/fem-demo.md)
  int newton_max_iterations = 15;
  bool line_search = true;
  /// Predictor of an increment. `extrapolated` (default): the previous converged
  /// increment, scaled to this one. It satisfies the proportional boundary conditions
  /// exactly, costs no linear solve, and on a smooth loading path it is already close to
  /// the converged state (about one Newton correction per increment). `tangent`: a solve
  /// K(u_n) du = f_ext - f_int(u_n) with the prescribed top increment (the classic
  /// predictor; always used for the first increment and after a cut-back, where no
  /// increment of the same history is known). Both give the same converged curve.
  enum class Predictor { tangent, extrapolated };
  Predictor predictor = Predictor::extrapolated;
  int max_cutbacks = 12;  ///< successive halvings of one increment before giving up
  /// An increment that fails after max_cutbacks ends the test at a limit point (instead
  /// of an error) when the last converged tangent dq/deps_a is at most this fraction of
  /// the first increment's, or when the acoustic tensor has lost its positive determinant
  /// somewhere. Near a limit load (a plateau of perfect plasticity, the peak of a
  /// softening law) Newton on a homogeneous mesh loses convergence: the tangent stiffness
  /// is singular or the solution bifurcates into a shear band. 0 disables the stop.
  double limit_point_tangent = 0.01;

  /// "Amesos_Klu" (always there) or another Amesos direct solver Trilinos was built with
  /// (Amesos_Mumps), or "gmres-amg" (GMRES + ML multigrid, direct fallback).
  std::string linear_solver = "Amesos_Klu";

  Imperfection imperfection;  ///< none by default: the sample stays homogeneous
  /// How the imperfection makes a copy of the law with other PROPS. Empty: the built-in
  /// law of the material's name (constitutive/material_registry.hpp).
  std::function<std::unique_ptr<constitutive::Material>(const std::vector<double>& props)>
      material_from_props;

  /// Write VTU fields every this many converged increments (0: only the last); empty
  /// directory: no VTU output.
  std::filesystem::path vtu_directory;
  int vtu_every = 0;
};

/// One Newton iteration of one increment, for the convergence log.
struct NewtonIteration {
  int iteration;         ///< 0 = the predictor (extrapolation or tangent solve)
  double residual_norm;  ///< |R| on the free dofs after this iteration [N/m]
  double relative;       ///< residual_norm / force scale
  double line_search_alpha;
};

/// One attempted load increment (converged or cut back).
struct IncrementLog {
  int increment;          ///< 1-based count of converged increments when it succeeded
  double axial_strain;    ///< target eps_a at the end of the increment
  double d_axial_strain;  ///< its size
  bool converged;
  std::string cutback_reason;  ///< empty when converged
  double seconds;              ///< wall-clock time of the attempt
  std::vector<NewtonIteration> iterations;
};

/// The global response after one converged increment: the biaxial measures from boundary
/// forces and displacements. Tension-positive tensor components plus the compression-
/// positive measures of common/conventions.hpp.
struct BiaxialState {
  double axial_strain;  ///< eps_a = -eps_yy (compression-positive)
  double eps_xx, eps_yy;  ///< global strains: mean side displacements / W, top u_y / H
  double sigma_xx, sigma_yy, sigma_zz;  ///< global stresses [Pa]: -p, top reaction / W,
                                        ///< volume average of sigma_33
  double p, q, e, gamma;  ///< conventions.hpp biaxial_pq / biaxial_egamma
  double void_ratio;  ///< volume average of the law's void ratio state, or e_v0 updated
  double max_shear_strain;       ///< maximum over quadrature points of gamma_max
  double min_acoustic_det;       ///< minimum over quadrature points (localization.hpp)
  int newton_iterations;
};

struct BiaxialResult {
  std::vector<BiaxialState> states;  ///< index 0: the initial state
  std::vector<IncrementLog> increments;
  std::vector<std::filesystem::path> vtu_files;  ///< the .pvtu (or .vtu) files written
  unsigned n_cells = 0;
  unsigned n_dofs = 0;
  int mpi_ranks = 1;
  double seconds = 0;
  double assembly_seconds = 0;  ///< material updates + element integration + global add
  double solve_seconds = 0;     ///< linear solves (factorization included)
  int assemblies = 0, solves = 0;
  bool completed = false;  ///< reached the requested axial strain
  /// Ended early where the homogeneous continuum solution stops being unique: an increment
  /// failed after all cut-backs at a limit point of the load (the last converged tangent
  /// dq/deps_a at most limit_point_tangent of the first) or after the loss of ellipticity
  /// (a negative acoustic determinant). Not an error: the curve up to there is the answer.
  bool ended_at_limit_point = false;
  std::string stop_reason;
};

/// The FE biaxial test. Construct, run(), read result(). Under MPI every rank constructs
/// and runs it; result() is the same on every rank.
class BiaxialProblem {
 public:
  /// `material` serves every quadrature point (Material objects are immutable); with an
  /// imperfection the problem derives scaled copies of it (built-in laws only).
  BiaxialProblem(const constitutive::Material& material, BiaxialOptions options);
  ~BiaxialProblem();
  BiaxialProblem(const BiaxialProblem&) = delete;
  BiaxialProblem& operator=(const BiaxialProblem&) = delete;

  /// Runs the whole loading program. Throws InputError for bad options and
  /// ComputationError if an increment fails after max_cutbacks halvings before a limit
  /// point (result() then holds what converged, with completed = false); at a limit point
  /// or after the loss of ellipticity it returns with ended_at_limit_point = true.
  void run();
  const BiaxialResult& result() const;

  // Inspection of the committed (last converged) state, for tests and post-processing.
  // Collective under MPI: every rank must call them, and all get the same answer.

  /// Component-wise minimum and maximum over all quadrature points of the stress
  /// (tension-positive, NTENS = 4) and of the total strain (engineering shear).
  struct FieldRange {
    constitutive::Vector min, max;
  };
  FieldRange stress_range() const;
  FieldRange strain_range() const;
  /// The displacement (u_x, u_y) [m] at a point of the sample; throws InputError outside.
  std::array<double, 2> displacement_at(double x, double y) const;

  // Benchmark hooks (bench/bench_fem.cpp), instead of run(). prepare_benchmark() sets up
  // the mesh and the initial state and takes one tangent-predictor step to `axial_strain`;
  // then benchmark_assembly() is one assembly pass at that iterate (material update at
  // every quadrature point, element matrices, global matrix and residual; returns |R|),
  // and benchmark_newton_iteration() one assembly plus the linear solve of a Newton
  // correction (not applied, so every call does the same work).
  void prepare_benchmark(double axial_strain);
  double benchmark_assembly();
  double benchmark_newton_iteration();
  unsigned n_quadrature_points() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// "tangent" | "extrapolated" -> Predictor; InputError naming `key` otherwise.
BiaxialOptions::Predictor parse_predictor(const std::string& text, const std::string& key);

/// Checks a --linear-solver value: "gmres-amg" or an Amesos direct solver this Trilinos
/// has (Amesos_Klu, Amesos_Mumps, ...); InputError naming `key` and the ones it has otherwise.
void check_linear_solver(const std::string& text, const std::string& key);

/// MPI: initialized on first use (a single process is an MPI singleton). Rank and size of
/// MPI_COMM_WORLD.
int mpi_rank();
int mpi_size();

}  // namespace soilprobe::fem

// The point driver: runs the loading programs of common/loading_program.hpp on any
// Material (constitutive/material.hpp) at a single material point, and writes the tables
// of common/response_schema.hpp, the same files the DEM writes (docs/design.md).
//
// Mechanics. A material is strain-driven: given a strain increment it returns the stress.
// A loading program prescribes, per Voigt component, either the strain increment
// (strain control) or the stress at the end of a step (stress control). For the
// stress-controlled set S the driver solves
//     r(d eps_S) = sigma_S(d eps_S, d eps_E) - sigma_target_S = 0
// by Newton's method on the material's consistent tangent, J = DDSDDE(S, S), with a
// backtracking line search (Armijo on |r|_inf). When Newton fails to converge, or the law
// fails / asks for a smaller increment (pnewdt < 1), the driver cuts the substep (to
// max(0.1, min(0.5, pnewdt)) of its size) and retries from the start of the substep;
// after an accepted substep it grows the substep again by 1.5 up to the whole step.
// A failure below the smallest substep stops with a ComputationError saying where
// (program, row, substep fraction, the law's message). Nothing returns NaN.
//
// Kinematics. NTENS = 4 (plane strain: eps_33 = 0 imposed by the Voigt layout, sigma_33
// carried) or NTENS = 6 (3D law; the programs then hold eps_33 = gamma_13 = gamma_23 = 0,
// which is the same plane-strain test, so 4 and 6 must agree). In-plane axes as in
// conventions.hpp: lateral = x (11), axial = y (22). Shear gamma_12 is held at zero: the
// programs load along the material axes.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "common/loading_program.hpp"
#include "common/result_files.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

/// How one Voigt component is driven over a step.
enum class Control { strain, stress };

/// The state of the driven material point.
struct PointState {
  Vector stress;       ///< tension-positive Voigt stress
  Vector strain;       ///< total strain since start() (engineering shear)
  StateVector statev;  ///< the law's state variables
  Matrix tangent;      ///< DDSDDE of the last accepted increment (Newton's first guess)
};

/// One step of mixed control: per component k, control[k] says whether value[k] is the
/// strain INCREMENT over the step or the STRESS at its end. Along the step the driver moves
/// both linearly (stress targets interpolate from the step's start stress).
struct MixedStep {
  std::array<Control, kMaxNtens> control{};
  Vector value;
  /// All components strain-controlled with increment `dstrain`.
  static MixedStep strain(const Vector& dstrain);
};

struct DriverOptions {
  int ntens = 4;                          ///< 4 (plane strain) or 6 (3D)
  double stress_tolerance_rel = 1e-10;    ///< Newton: |r|_inf <= abs + rel * |sigma|_inf
  double stress_tolerance_abs_Pa = 1e-7;
  int max_newton_iterations = 25;
  int max_line_search = 8;                ///< halvings of the Newton step
  double min_substep = 1e-9;              ///< smallest substep, as a fraction of the step
  /// Most substeps (accepted + rejected) for one step: a path that creeps towards a limit
  /// it cannot pass (stress control beyond a law's failure surface) stops here.
  int max_substeps = 1000;
  /// Most rejected substeps for one step (each may be an expensive failed law update).
  int max_cutbacks = 40;
  double dtime = 1.0;                     ///< time increment of one step (rate laws)
};

/// What one step took.
struct StepReport {
  int substeps = 0;            ///< accepted substeps
  int cutbacks = 0;            ///< rejected substeps
  int newton_iterations = 0;   ///< total over all substeps
  /// |r|_inf after each material evaluation of the LAST accepted substep's Newton solve
  /// (empty if nothing was stress-controlled): the convergence record tests look at.
  std::vector<double> residuals;
};

class PointDriver {
 public:
  explicit PointDriver(const Material& material, DriverOptions options = {});

  /// A material point at rest at `stress` (size ntens): initialize_state(), zero strain and
  /// the tangent of a zero increment. Throws ComputationError if the law rejects the state.
  PointState start(const Vector& stress) const;
  /// Drives `state` through one step. On failure throws ComputationError whose message
  /// starts with `where`; `state` is then left as it was on entry.
  StepReport step(PointState& state, const MixedStep& step, const std::string& where) const;

  /// A step with the in-plane stresses controlled to (p, q) at its end (sigma_11 lateral,
  /// sigma_22 axial) and every other component's strain held fixed (plane strain).
  MixedStep in_plane_stress_step(double p_Pa, double q_Pa) const;
  /// A step with the axial strain increment d(axial strain) (compression-positive),
  /// sigma_11 (lateral) held at sigma_l (compression-positive), other strains fixed.
  MixedStep biaxial_step(double daxial_strain, double sigma_l_Pa) const;

  const Material& material() const { return material_; }
  const DriverOptions& options() const { return options_; }
  int ntens() const { return options_.ntens; }

 private:
  const Material& material_;
  DriverOptions options_;
};

/// The tension-positive Voigt stress (size ntens) of an in-plane state (p, q) with the
/// out-of-plane stress sigma_33 = -p (the isotropic start of every program).
Vector stress_from_pq(double p_Pa, double q_Pa, int ntens);

/// Options of the programs below.
struct ProgramOptions {
  DriverOptions driver;
  /// Initial void ratio for the void_ratio column when the law has no state named
  /// "void_ratio" or "e" (von Wolffersdorff's); then void_ratio = e0 - (1 + e0) * eps_vol (small strain, eps_vol the
  /// compression-positive volumetric strain).
  double initial_void_ratio = 0.22;
  /// Increments of the approach from the isotropic state to the start of a probe, stair or
  /// yield program.
  int approach_increments = 50;
  /// Called with (done, total) after each row, for progress display.
  std::function<void(double, double)> progress;
};

/// The void ratio of a point: the law's "void_ratio" (or "e") state if it has one, else the
/// small-strain update of `initial_void_ratio`.
double point_void_ratio(const Material& m, const PointState& s, double initial_void_ratio);

/// Biaxial test: isotropic start at p = lateral, then axial strain control to the final
/// axial strain at constant lateral stress. Returns the biaxial.csv table (schema columns),
/// the first row being the isotropic start.
CsvTable drive_biaxial(const Material& m, const loading::BiaxialCompression& program,
                       const ProgramOptions& options = {});

/// Response envelope: from isotropic p = at.p - at.q, stress-controlled at constant lateral
/// stress to `at`, then every probe from a copy of that state. envelope.csv table.
CsvTable drive_envelope(const Material& m, const loading::ProbeEnvelope& program,
                        const ProgramOptions& options = {});

/// The superposition test. From `from` (reached from isotropic p = from.p - from.q at
/// constant lateral stress; strains are measured from `from`), the proportional reference
/// path (dp = dq) and one stair path per step size, each from a copy of the `from` state.
/// Delta_eps = max over the stair path's points of |gamma(e) - gamma0(e)|, gamma0 linearly
/// interpolated in e on the reference path (points outside its e range are skipped).
struct StairsResult {
  CsvTable stairs;  ///< stairs.csv
  CsvTable paths;   ///< stair_paths.csv (step_Pa = 0: the reference)
  /// The least-squares line Delta_eps(step) through the smaller half of the step sizes
  /// (at least two), at step = 0.
  double delta_eps_intercept = 0;
  double delta_eps_slope_per_Pa = 0;
};
StairsResult drive_stairs(const Material& m, const loading::StairPath& program,
                          const ProgramOptions& options = {});

/// Tatsuoka's load-unload-reload procedure. yield.csv (reload curves) and yield_points.csv.
/// A reload the law cannot carry to its full length (ComputationError: e.g. beyond its
/// failure surface) ends where it stopped, with a warning; reached_Pa says how far it got.
struct YieldResult {
  CsvTable curves;
  CsvTable points;
};
YieldResult drive_yield(const Material& m, const loading::YieldProbing& program,
                        const ProgramOptions& options = {});

}  // namespace soilprobe::constitutive

// Global fits of a material law to incremental responses and biaxial curves together, by
// running the point driver (constitutive/point_driver.hpp) inside the cost function
// (docs/calibration.md). The same loading programs the DEM ran are replayed on the
// law with trial parameters; the residuals are the differences of the measured and the
// driven responses:
//   * each envelope: (de, dgamma) of every probe direction;
//   * each biaxial test: q and e at the measured axial strains (the driven curve is
//     interpolated linearly in axial strain).
// Residual groups and weights. Each group (one envelope; the q of one biaxial test; its e)
// is divided by its own data scale (rms of the measured values) so that all groups are
// O(1), then, after a first solve, by its own rms residual (two-stage feasible weighted
// least squares): the groups' noise levels differ (envelope strains are ~1e-7, biaxial
// stresses ~1e5 Pa) and one common variance for all would make the covariance wrong.
//
// Parametrization. A fitted PROPS entry with a spec range [min, max] is mapped to an
// internal coordinate: log(v) when min >= 0 and the range spans more than three decades
// above the start (moduli, cohesions); log(-v) for the mirror case (a negative constant
// like Wu-Bauer's C1); the logit of (v - min)/(max - min) for moderate ranges (angles,
// Poisson's ratio, exponents); a linear coordinate scaled by |start|, bounded in Ceres, for
// sign-indefinite wide ranges (Wu-Bauer's C2..C4). Bounds therefore hold, and the
// covariance is computed in the internal coordinates (never at an active bound, except a
// linear one) and carried to the reported values by the delta method (covariance.hpp). A
// parameter whose true value sits on a bound (e.g. c0 = 0) cannot have a meaningful
// standard error: fix it instead (LawCalibrationOptions::fit).
//
// Solve. NLopt GN_CRS2_LM (controlled random search, bounded, derivative-free) in a box
// around the start (a factor 10 either way for log coordinates, +-2.3 in a logit, +-3
// |start| for linear ones) finds the start; Ceres Levenberg-Marquardt with central-difference
// derivatives refines it. A trial the law or the driver rejects (InputError from the PROPS
// checks, ComputationError from the driver) is an infeasible point: NLopt sees a huge cost,
// Ceres a failed evaluation and shrinks its step.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calibration/envelope.hpp"
#include "calibration/params_file.hpp"
#include "common/loading_program.hpp"
#include "common/result_files.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/point_driver.hpp"

namespace soilprobe::calibration {

/// A measured envelope with the state it was probed at. The probe program (directions,
/// theta0, amplitude) is derived from the measured probes.
struct EnvelopeData {
  loading::StressPoint at;
  Envelope measured;
  std::string source;  ///< file name, for messages and the fit table
};

/// A measured biaxial curve: q and e against the axial strain.
struct BiaxialData {
  double lateral_Pa = 0.0;
  std::vector<double> axial_strain, q_Pa, e;
  std::string source;
  /// From a biaxial.csv table (schema columns); lateral from its first row's sigma_l.
  static BiaxialData from_table(const CsvTable& table, const std::string& source,
                                std::size_t max_points = 40);
};

/// An envelope of `program` with zero strains: the template drive_like() fills in.
EnvelopeData envelope_template(const loading::ProbeEnvelope& program, const std::string& source);
/// A biaxial test at `lateral_Pa` sampled at `points` axial strains up to `axial_strain`.
BiaxialData biaxial_template(double lateral_Pa, double axial_strain, std::size_t points,
                             const std::string& source);

struct LawCalibrationData {
  std::vector<EnvelopeData> envelopes;
  std::vector<BiaxialData> biaxial;
};

struct LawCalibrationOptions {
  /// Names of the PROPS entries to fit; empty: every parameter.
  std::vector<std::string> fit;
  /// The full PROPS array to start from (and the values of the fixed entries); empty: the
  /// law's defaults.
  std::vector<double> start;
  int global_evaluations = 150;  ///< NLopt GN_CRS2_LM evaluations; 0 skips the global stage
  unsigned global_seed = 1;      ///< NLopt's random seed (reproducible starts)
  /// In the global stage a trial that takes longer than max(factor * the start's evaluation
  /// time, min) wall-clock seconds is abandoned as infeasible (trials near a law's limit
  /// surface can need thousands of substeps). Wall-clock based, so on a loaded machine the
  /// global stage may pick a different start; the Ceres stages have no budget.
  double global_budget_factor = 10.0;
  double global_budget_min_s = 0.02;
  int max_iterations = 60;       ///< Ceres iterations per stage
  bool reweight = true;          ///< second Ceres stage with per-group weights
  int probe_increments = 2;      ///< driver increments per probe
  int biaxial_increments = 80;   ///< driver increments of a biaxial test
  int approach_increments = 20;  ///< driver increments to reach a probe state
  double initial_void_ratio = 0.22;
  /// Called with (evaluations so far) during the solve, for progress display.
  std::function<void(int)> progress;
};

/// One residual group of a law fit.
struct ResidualGroup {
  std::string kind;    ///< "envelope", "biaxial_q", "biaxial_e"
  std::string source;
  std::size_t first = 0, count = 0;  ///< residual indices
  double data_scale = 1.0;           ///< rms of the measured values
  double weight = 1.0;               ///< 1 / (rms normalized residual) after the first stage
  double rms_relative = 0.0;         ///< rms residual / data_scale at the optimum
};

struct LawFit {
  CalibratedModel model;
  std::vector<ResidualGroup> groups;
  /// group, x (theta_deg or axial_strain), measured, model: one row per residual.
  CsvTable table{{"group", "x", "measured", "model"}};
  int evaluations = 0;  ///< cost evaluations (each one runs every program once)
  double seconds = 0.0;
  nlohmann::json groups_json() const;
};

/// Fits `info`'s law to `data`. Throws InputError for unknown parameter names, empty data
/// or envelopes whose directions are not equally spaced; ComputationError if the start
/// itself cannot be driven.
LawFit calibrate_law(const constitutive::MaterialInfo& info, const LawCalibrationData& data,
                     const LawCalibrationOptions& options = {});

/// The measured data a law WOULD produce: the programs of `data` driven with `props`
/// (for synthetic tests and for the fit table). Same layout as `data`.
LawCalibrationData drive_like(const constitutive::MaterialInfo& info,
                              const std::vector<double>& props, const LawCalibrationData& data,
                              const LawCalibrationOptions& options = {});

}  // namespace soilprobe::calibration

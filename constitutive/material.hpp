// The material-point interface of soilprobe (docs/material-laws.md): one C++ class per law,
// the same contract as an Abaqus UMAT so that the Abaqus entry point (umat_abi.cpp), the
// point driver, the calibration and the FE demo all call laws the same way.
//
// Conventions (common/conventions.hpp is the single source of truth):
//  * stress and strain are Abaqus Voigt vectors, order 11, 22, 33, 12, 13, 23, of length
//    NTENS = 4 (plane strain: eps_33 increment is zero, sigma_33 is carried) or 6 (3D);
//  * stress is tension-positive with tensor shear; strain uses engineering shear
//    (gamma_12 = 2 eps_12);
//  * the tangent is DDSDDE(i, j) = d(stress_i at end of step) / d(dstrain_j), NTENS x NTENS.
//
// A Material object holds only its parameters (PROPS) and is immutable: the state of a
// material point (stress, state variables) lives with the caller, as in a UMAT. The same
// object can therefore serve every quadrature point and every thread at once.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace soilprobe::constitutive {

constexpr int kMaxNtens = 6;
/// A Voigt vector of length 4 or 6, stored without heap allocation.
using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxNtens, 1>;
/// An NTENS x NTENS matrix (tangent), stored without heap allocation.
using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxNtens,
                             kMaxNtens>;
/// The state variables of one material point (STATEV), laid out as state_names() says.
using StateVector = Eigen::VectorXd;

/// One entry of a law's PROPS array: its meaning, unit, default and valid range.
struct ParameterSpec {
  std::string name;         ///< e.g. "E", "phi_c"; the key of `--props name=value`
  std::string unit;         ///< SI unit, "Pa", "rad", "1" for dimensionless
  std::string description;  ///< one line for docs and --help
  double default_value;
  double min;               ///< inclusive
  double max;               ///< inclusive
};

/// What a material update reports besides the new stress, state and tangent.
struct UpdateResult {
  /// false: the update failed (integration error, state outside the law's domain); stress,
  /// statev and ddsdde are then left as they were on entry and the caller must retry with a
  /// smaller increment (pnewdt < 1) or stop.
  bool ok = true;
  /// Abaqus PNEWDT semantics: the suggested ratio of the next time (strain) increment to this
  /// one. < 1 asks the caller to redo this increment smaller; > 1 allows a larger one.
  double pnewdt = 1.0;
  /// Human-readable reason when ok is false or pnewdt < 1.
  std::string message;
};

class Material {
 public:
  virtual ~Material() = default;

  /// The name used on the command line (`--material ep2z`).
  virtual std::string name() const = 0;
  /// The PROPS layout, in order.
  virtual std::vector<ParameterSpec> parameter_specs() const = 0;
  /// The current PROPS values, in the order of parameter_specs().
  virtual std::vector<double> props() const = 0;
  /// The names of the state variables (STATEV layout); may be empty.
  virtual std::vector<std::string> state_names() const = 0;

  /// Fills statev (resized to state_names().size()) for a material point that starts at
  /// `stress`, e.g. the initial void ratio of a hypoplastic law.
  virtual void initialize_state(const Vector& stress, StateVector& statev) const = 0;

  /// The strain-driven update. On entry `stress` and `statev` are the values at the start
  /// of the increment and `dstrain` the strain increment (size NTENS = 4 or 6, which fixes
  /// the kinematics); on exit (when ok) they hold the end values and `ddsdde` the
  /// consistent (algorithmic) tangent. `dtime` is the time increment: rate-independent laws
  /// ignore it. Never throws for numerical trouble and never returns NaN: it reports
  /// ok = false with pnewdt < 1 instead.
  virtual UpdateResult update(const Vector& dstrain, double dtime, Vector& stress,
                              StateVector& statev, Matrix& ddsdde) const = 0;

  virtual std::unique_ptr<Material> clone() const = 0;
};

}  // namespace soilprobe::constitutive

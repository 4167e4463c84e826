// What a least-squares fit reports: values, standard errors, correlations, the residual
// statistics and an information criterion, for every fit of the calibration module.
//
// The covariance of the estimates comes from ceres::Covariance, which returns (J^T J)^-1
// evaluated at the optimum, i.e. the covariance for residuals of UNIT variance
// (docs/design.md). Our residuals have an unknown common variance s^2, estimated from the
// fit itself, s^2 = RSS / (n - k); the reported covariance is s^2 (J^T J)^-1, and the
// 95 % interval uses the Student-t quantile with n - k degrees of freedom.
//
// Fits are solved in an INTERNAL parametrization chosen for the optimizer and for the
// covariance (log of a positive modulus instead of a bound, normalized units so that the
// Jacobian is well scaled). The user sees REPORTED parameters (physical units). A map
// internal -> reported carries the covariance over by the delta method,
// C_rep = G C_int G^T with G the Jacobian of the map (central differences: the maps are
// smooth, closed-form and cheap, so a numerical G is exact to ~1e-9 relative).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ceres {
class Problem;
}

namespace soilprobe::calibration {

/// One reported parameter of a fit.
struct FittedParameter {
  std::string name;
  std::string unit;
  double value = 0.0;
  double std_error = 0.0;  ///< 1 sigma, scaled by the residual variance
};

/// The result of one least-squares fit.
struct FitSummary {
  std::string model;                        ///< e.g. "elasto-plastic"
  std::vector<FittedParameter> parameters;  ///< reported parameters, in a fixed order
  Eigen::MatrixXd covariance;               ///< of the reported parameters
  Eigen::MatrixXd correlation;              ///< covariance normalized to unit diagonal
  bool covariance_ok = false;               ///< false: J^T J singular at the optimum
  std::string covariance_message;           ///< why, when !covariance_ok

  std::size_t n_residuals = 0;
  int n_parameters = 0;        ///< k, the number of fitted (internal) parameters
  double rss = 0.0;            ///< sum of squared residuals, in the data's units
  double residual_variance = 0.0;  ///< s^2 = rss / (n - k)
  double rms_residual = 0.0;   ///< sqrt(rss / n)
  double aic = 0.0;            ///< n ln(rss/n) + 2 (k + 1)   (the +1: the unknown variance)
  double bic = 0.0;            ///< n ln(rss/n) + (k + 1) ln n

  int degrees_of_freedom() const { return static_cast<int>(n_residuals) - n_parameters; }
  /// The two-sided 95 % Student-t quantile for degrees_of_freedom().
  double t95() const;
  /// The parameter of a name; throws std::out_of_range naming it.
  const FittedParameter& at(const std::string& name) const;
  double value(const std::string& name) const { return at(name).value; }
  /// value -/+ t95 * std_error.
  double ci95_low(const std::string& name) const;
  double ci95_high(const std::string& name) const;

  /// {"model", "parameters": [{name, value, unit, std_error, ci95}], "correlation",
  ///  "rms_residual", "rss", "n_residuals", "n_parameters", "aic", "bic", ...}
  nlohmann::json to_json() const;
};

/// The two-sided quantile t_{1 - alpha/2, dof} of Student's t distribution.
double student_t_quantile(double confidence, int dof);

/// internal parameters -> reported parameters.
using ParameterMap = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

/// Names and units of the reported parameters.
struct ReportedLayout {
  std::vector<std::string> names;
  std::vector<std::string> units;
};

/// Summarizes a solved ceres::Problem whose only varying parameter block is `block`
/// (size k). `residual_scale` converts the problem's residuals back to the data's units
/// (rss and rms_residual are reported in those). The covariance is computed with dense
/// SVD; a rank-deficient J^T J sets covariance_ok = false with the reason, and the
/// standard errors to +infinity (never NaN).
FitSummary summarize_fit(const std::string& model, ceres::Problem& problem, double* block, int k,
                         const ReportedLayout& layout, const ParameterMap& to_reported,
                         double residual_scale = 1.0);

/// Delta method: covariance of f(x) from the covariance of x, with G = df/dx by central
/// differences.
Eigen::MatrixXd propagate_covariance(const ParameterMap& f, const Eigen::VectorXd& x,
                                     const Eigen::MatrixXd& cov_x);

/// Solves `problem` with Levenberg-Marquardt (dense QR: every fit here is small), tight
/// tolerances and no logging. Throws ComputationError naming `model` if Ceres reports no
/// usable solution.
void solve_least_squares(ceres::Problem& problem, int max_iterations, const std::string& model);

/// Akaike weight of model A against model B from their AIC values: exp(-AIC_A/2) /
/// (exp(-AIC_A/2) + exp(-AIC_B/2)), the probability that A is the better of the two.
double akaike_weight(double aic_a, double aic_b);

}  // namespace soilprobe::calibration

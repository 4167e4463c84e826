// Fit summaries: Ceres covariance scaled by the residual variance, delta method, AIC/BIC.
#include "calibration/covariance.hpp"

#include <ceres/ceres.h>
#include <glog/logging.h>
#include <spdlog/spdlog.h>

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "common/error.hpp"

namespace soilprobe::calibration {

double student_t_quantile(double confidence, int dof) {
  if (dof < 1) return std::numeric_limits<double>::infinity();
  boost::math::students_t dist(static_cast<double>(dof));
  return boost::math::quantile(dist, 0.5 + 0.5 * confidence);
}

double FitSummary::t95() const { return student_t_quantile(0.95, degrees_of_freedom()); }

const FittedParameter& FitSummary::at(const std::string& name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw std::out_of_range("fit '" + model + "' has no parameter '" + name + "'");
}

double FitSummary::ci95_low(const std::string& name) const {
  const auto& p = at(name);
  return p.value - t95() * p.std_error;
}
double FitSummary::ci95_high(const std::string& name) const {
  const auto& p = at(name);
  return p.value + t95() * p.std_error;
}

namespace {
// JSON has no infinity: an undetermined standard error is written as null.
nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json FitSummary::to_json() const {
  nlohmann::json j;
  j["model"] = model;
  nlohmann::json params = nlohmann::json::array();
  const double t = t95();
  for (const auto& p : parameters) {
    params.push_back({{"name", p.name},
                      {"value", p.value},
                      {"unit", p.unit},
                      {"std_error", finite_or_null(p.std_error)},
                      {"ci95", {finite_or_null(p.value - t * p.std_error),
                                finite_or_null(p.value + t * p.std_error)}}});
  }
  j["parameters"] = params;
  nlohmann::json corr = nlohmann::json::array();
  for (Eigen::Index i = 0; i < correlation.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < correlation.cols(); ++k) row.push_back(finite_or_null(correlation(i, k)));
    corr.push_back(row);
  }
  j["correlation"] = corr;
  j["covariance_ok"] = covariance_ok;
  if (!covariance_ok) j["covariance_message"] = covariance_message;
  j["n_residuals"] = n_residuals;
  j["n_parameters"] = n_parameters;
  j["rss"] = rss;
  j["residual_variance"] = residual_variance;
  j["rms_residual"] = rms_residual;
  j["aic"] = aic;
  j["bic"] = bic;
  return j;
}

Eigen::MatrixXd propagate_covariance(const ParameterMap& f, const Eigen::VectorXd& x,
                                     const Eigen::MatrixXd& cov_x) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd G(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    G.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return G * cov_x * G.transpose();
}

void solve_least_squares(ceres::Problem& problem, int max_iterations, const std::string& model) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-15;
  o.parameter_tolerance = 1e-13;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw ComputationError("fit '" + model + "': Ceres found no usable solution: " +
                           summary.message);
}

double akaike_weight(double aic_a, double aic_b) {
  // exp(-a/2)/(exp(-a/2)+exp(-b/2)) = 1/(1+exp((a-b)/2)), stable for large differences.
  return 1.0 / (1.0 + std::exp(0.5 * (aic_a - aic_b)));
}

FitSummary summarize_fit(const std::string& model, ceres::Problem& problem, double* block, int k,
                         const ReportedLayout& layout, const ParameterMap& to_reported,
                         double residual_scale) {
  FitSummary s;
  s.model = model;
  s.n_parameters = k;

  double cost = 0.0;
  std::vector<double> residuals;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &residuals, nullptr, nullptr);
  s.n_residuals = residuals.size();
  const double n = static_cast<double>(s.n_residuals);
  s.rss = 2.0 * cost * residual_scale * residual_scale;
  if (!std::isfinite(s.rss))
    throw ComputationError("fit '" + model + "': the residuals at the optimum are not finite");
  const int dof = s.degrees_of_freedom();
  if (dof < 1)
    throw InputError("fit '" + model + "': " + std::to_string(s.n_residuals) +
                     " residuals for " + std::to_string(k) +
                     " parameters; expected more residuals than parameters");
  s.residual_variance = s.rss / dof;
  s.rms_residual = std::sqrt(s.rss / n);
  // A perfect fit (rss = 0) has ln 0: floor it at the double resolution of the data.
  const double rss_floor = std::max(s.rss, 1e-300);
  s.aic = n * std::log(rss_floor / n) + 2.0 * (k + 1);
  s.bic = n * std::log(rss_floor / n) + (k + 1) * std::log(n);

  Eigen::VectorXd x = Eigen::Map<Eigen::VectorXd>(block, k);
  const Eigen::VectorXd reported = to_reported(x);
  if (static_cast<std::size_t>(reported.size()) != layout.names.size() ||
      layout.units.size() != layout.names.size())
    throw std::logic_error("summarize_fit: reported layout does not match the parameter map");

  // Ceres reports a rank-deficient J^T J itself, through glog at ERROR level on stderr
  // ("Error: Covariance matrix is near rank deficient ..."), which in a calibration log
  // reads like a failure. The outcome is ours to report (covariance_message below), so
  // glog is quiet during Compute unless the log level is debug. glog's level is one global
  // flag and fits of several laws run side by side (`calibrate --threads`), so it is quiet
  // while any fit computes a covariance and restored when the last one is done.
  struct QuietGlog {
    struct Shared {
      std::mutex mutex;
      int holders = 0;  // fits computing a covariance now
      int saved = 0;    // glog's level before the first of them
    };
    static Shared& shared() {
      static Shared s;
      return s;
    }
    bool quiet = !spdlog::should_log(spdlog::level::debug);
    QuietGlog() {
      if (!quiet) return;
      Shared& s = shared();
      const std::lock_guard<std::mutex> lock(s.mutex);
      if (s.holders++ == 0) {
        s.saved = FLAGS_minloglevel;
        FLAGS_minloglevel = google::GLOG_FATAL;
      }
    }
    ~QuietGlog() {
      if (!quiet) return;
      Shared& s = shared();
      const std::lock_guard<std::mutex> lock(s.mutex);
      if (--s.holders == 0) FLAGS_minloglevel = s.saved;
    }
  };
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = 0;  // fail (rather than pseudo-invert) on a rank-deficient J^T J
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{block, block}};
  Eigen::MatrixXd cov_int = Eigen::MatrixXd::Constant(k, k, std::numeric_limits<double>::infinity());
  // The unit-variance covariance (J^T J)^-1 of the problem's residuals (normalized units),
  // times the residual variance in the same normalized units.
  const double s2_internal = s.residual_variance / (residual_scale * residual_scale);
  bool computed = false;
  {
    const QuietGlog quiet;
    computed = covariance.Compute(blocks, &problem);
  }
  if (computed) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(k, k);
    covariance.GetCovarianceBlock(block, block, c.data());
    cov_int = c * s2_internal;
    s.covariance_ok = cov_int.allFinite();
    if (!s.covariance_ok) s.covariance_message = "covariance is not finite";
  } else {
    s.covariance_ok = false;
    s.covariance_message =
        "J^T J is rank-deficient at the optimum: some parameters are not determined by the data";
  }

  const Eigen::Index m = reported.size();
  if (s.covariance_ok) {
    s.covariance = propagate_covariance(to_reported, x, cov_int);
  } else {
    s.covariance = Eigen::MatrixXd::Constant(m, m, std::numeric_limits<double>::infinity());
  }
  s.correlation = Eigen::MatrixXd::Identity(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      if (i != j) {
        const double d = std::sqrt(s.covariance(i, i) * s.covariance(j, j));
        s.correlation(i, j) = (s.covariance_ok && d > 0) ? s.covariance(i, j) / d : 0.0;
      }
  for (Eigen::Index i = 0; i < m; ++i) {
    FittedParameter p;
    p.name = layout.names[i];
    p.unit = layout.units[i];
    p.value = reported[i];
    p.std_error = s.covariance_ok ? std::sqrt(std::max(0.0, s.covariance(i, i)))
                                  : std::numeric_limits<double>::infinity();
    s.parameters.push_back(p);
  }
  return s;
}

}  // namespace soilprobe::calibration

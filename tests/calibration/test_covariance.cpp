// summarize_fit on a fit whose data do not determine its parameters: the outcome is in the
// summary (never NaN), and Ceres' own stderr line about it appears only at the debug level.
#include <gtest/gtest.h>

#include <ceres/ceres.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <string>

#include "calibration/covariance.hpp"

using namespace soilprobe::calibration;

namespace {

// y = (a + b) x: only a + b is determined, so J^T J is singular at every point.
struct SumSlope {
  double x, y;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = (p[0] + p[1]) * T(x) - T(y);
    return true;
  }
};

struct RestoreLevel {
  spdlog::level::level_enum level = spdlog::get_level();
  ~RestoreLevel() { spdlog::set_level(level); }
};

}  // namespace

TEST(SummarizeFit, ARankDeficientFitIsReportedAndCeresStaysQuietBelowDebug) {
  const RestoreLevel restore;
  ceres::Problem problem;
  double p[2] = {1.0, 1.0};
  for (int i = 1; i <= 10; ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SumSlope, 1, 2>(
                                 new SumSlope{double(i), 3.0 * i + 0.01 * ((i % 3) - 1)}),
                             nullptr, p);
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary solved;
  ceres::Solve(options, &problem, &solved);
  const ReportedLayout layout{{"a", "b"}, {"1", "1"}};
  const ParameterMap identity = [](const Eigen::VectorXd& v) { return v; };

  spdlog::set_level(spdlog::level::info);
  testing::internal::CaptureStderr();
  const FitSummary fit = summarize_fit("sum", problem, p, 2, layout, identity);
  const std::string quiet = testing::internal::GetCapturedStderr();
  EXPECT_FALSE(fit.covariance_ok);
  EXPECT_NE(fit.covariance_message.find("rank-deficient"), std::string::npos) << fit.covariance_message;
  ASSERT_EQ(fit.parameters.size(), 2u);
  for (const auto& par : fit.parameters) {
    EXPECT_TRUE(std::isinf(par.std_error)) << par.name << " " << par.std_error;
    EXPECT_TRUE(std::isfinite(par.value)) << par.name;
  }
  EXPECT_NEAR(fit.value("a") + fit.value("b"), 3.0, 1e-3);
  EXPECT_EQ(quiet.find("rank deficient"), std::string::npos) << quiet;

  spdlog::set_level(spdlog::level::debug);
  testing::internal::CaptureStderr();
  const FitSummary again = summarize_fit("sum", problem, p, 2, layout, identity);
  const std::string loud = testing::internal::GetCapturedStderr();
  EXPECT_FALSE(again.covariance_ok);
  EXPECT_NE(loud.find("rank deficient"), std::string::npos) << loud;
}

// The global Newton-Raphson iteration converges quadratically near the solution with an
// elasto-plastic law whose tangent is consistent: from the logged residual history of
// every increment, the order log(r_{k+1}/r_k) / log(r_k/r_{k-1}) is about 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "common/error.hpp"
#include "constitutive/material_registry.hpp"
#include "fem_demo/biaxial_problem.hpp"
#include "test_materials.hpp"

namespace {

using soilprobe::fem::BiaxialOptions;
using soilprobe::fem::BiaxialProblem;
using soilprobe::fem::BiaxialResult;
using soilprobe::fem::testing::FailsBeyondStrain;
using soilprobe::fem::testing::J2Plasticity;

// Convergence orders from the residual history: triples of successive relative residuals
// r_{k-1}, r_k, r_{k+1} of full Newton steps (line-search alpha = 1), in the asymptotic
// range (r_{k-1} < 0.05) and clear of round-off (r_{k+1} > 1e-12; the floor of the direct
// solve is ~1e-14 here, where the apparent order drops to ~1).
std::vector<double> observed_orders(const BiaxialResult& r) {
  std::vector<double> orders;
  for (const auto& inc : r.increments) {
    if (!inc.converged) continue;
    const auto& it = inc.iterations;
    for (std::size_t k = 2; k < it.size(); ++k) {
      const double r0 = it[k - 2].relative, r1 = it[k - 1].relative, r2 = it[k].relative;
      const bool full_steps = it[k].line_search_alpha == 1.0 &&
                              it[k - 1].line_search_alpha == 1.0 &&
                              it[k - 2].line_search_alpha == 1.0;
      if (full_steps && r0 < 0.05 && r2 > 1e-12 && r1 < r0)
        orders.push_back(std::log(r2 / r1) / std::log(r1 / r0));
    }
  }
  std::sort(orders.begin(), orders.end());
  return orders;
}

std::string show(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += std::to_string(x) + " ";
  return s;
}

BiaxialOptions plastic_options() {
  BiaxialOptions o;
  o.nx = 4;
  o.ny = 8;
  o.degree = 2;
  o.steps = 20;
  o.axial_strain = 0.02;
  o.lateral_pressure = 100e3;
  o.newton_rtol = 1e-12;
  return o;
}

TEST(Newton, ConvergesQuadraticallyWithJ2PlasticityInAWeakZoneSample) {
  const J2Plasticity law(100e6, 0.3, 150e3, 5e6);
  BiaxialOptions o = plastic_options();
  // A weak disk (lower yield stress) makes the field non-homogeneous, so the Newton
  // iteration couples many different plastic states.
  o.imperfection.kind = soilprobe::fem::Imperfection::Kind::weak_zone;
  o.imperfection.parameter = "sigma_y";
  o.imperfection.factor = 0.8;
  o.imperfection.radius = 0.2;
  o.material_from_props = [](const std::vector<double>& p) {
    return std::make_unique<J2Plasticity>(p[0], p[1], p[2], p[3]);
  };
  BiaxialProblem fe(law, o);
  fe.run();
  ASSERT_TRUE(fe.result().completed);
  const auto sr = fe.stress_range();
  EXPECT_GT(sr.max[1] - sr.min[1], 1e3) << "the weak zone should make the field non-uniform";
  // Points entering or leaving the plastic state between iterations make the first
  // iterations of an increment only superlinear; the bulk of the asymptotic iterations
  // is quadratic.
  const auto orders = observed_orders(fe.result());
  ASSERT_GE(orders.size(), 5u) << "too few plastic Newton iterations to judge the rate";
  EXPECT_GT(orders[orders.size() / 2], 1.65) << "median order; orders: " << show(orders);
  EXPECT_GT(orders.front(), 1.4) << "orders: " << show(orders);
  // And the iteration counts are small: quadratic convergence from an elastic predictor.
  for (const auto& s : fe.result().states) EXPECT_LE(s.newton_iterations, 8);
}

TEST(Newton, ConvergesQuadraticallyWithJ2PlasticityInAHomogeneousSample) {
  // Without an imperfection every point is in the same state: after the elastic-plastic
  // transition no point changes state between iterations, and the order is 2.
  // The tangent predictor: in a homogeneous sample with linear hardening the default
  // (extrapolated) predictor is already the solution after the first plastic increments,
  // and leaves no Newton iterations whose rate could be measured.
  const J2Plasticity law(100e6, 0.3, 150e3, 5e6);
  BiaxialOptions o = plastic_options();
  o.predictor = BiaxialOptions::Predictor::tangent;
  BiaxialProblem fe(law, o);
  fe.run();
  const auto orders = observed_orders(fe.result());
  ASSERT_GE(orders.size(), 5u);
  // Measured 1.58..1.85 (pre-asymptotic: the residual falls from 1e-2 to 1e-12 in two
  // or three iterations); a linearly convergent iteration shows ~1 (next test).
  EXPECT_GT(orders[orders.size() / 2], 1.65) << "median order; orders: " << show(orders);
  EXPECT_GT(orders.front(), 1.45) << "orders: " << show(orders);
}

TEST(Newton, AnInconsistentTangentConvergesOnlyLinearly) {
  // The negative control of the rate assertions: the same law returning its elastic
  // tangent (modified Newton) must show order ~1, and many more iterations.
  const J2Plasticity law(100e6, 0.3, 150e3, 5e6, /*elastic_tangent=*/true);
  BiaxialOptions o = plastic_options();
  o.steps = 10;
  o.newton_max_iterations = 200;
  o.line_search = false;
  BiaxialProblem fe(law, o);
  fe.run();
  const auto orders = observed_orders(fe.result());
  ASSERT_GE(orders.size(), 5u);
  EXPECT_LT(orders[orders.size() / 2], 1.2) << "orders: " << show(orders);
  int most = 0;
  for (const auto& s : fe.result().states) most = std::max(most, s.newton_iterations);
  EXPECT_GT(most, 10);
}

TEST(Newton, ConvergesQuadraticallyWithDruckerPrager) {
  bool registered = false;
  for (const auto& m : soilprobe::constitutive::builtin_materials())
    registered = registered || m.name == "drucker-prager";
  if (!registered) GTEST_SKIP() << "drucker-prager is not registered yet";
  const auto law = soilprobe::constitutive::make_material("drucker-prager", "");
  BiaxialOptions o = plastic_options();
  o.imperfection.kind = soilprobe::fem::Imperfection::Kind::weak_zone;
  o.imperfection.parameter = "phi";
  o.imperfection.factor = 0.9;
  o.imperfection.radius = 0.2;
  BiaxialProblem fe(*law, o);
  fe.run();
  ASSERT_TRUE(fe.result().completed);
  const auto orders = observed_orders(fe.result());
  ASSERT_GE(orders.size(), 3u);
  EXPECT_GT(orders[orders.size() / 2], 1.6) << "median order; orders: " << show(orders);
  // Homogeneous: strictly quadratic.
  BiaxialProblem homogeneous(*law, plastic_options());
  homogeneous.run();
  const auto h = observed_orders(homogeneous.result());
  ASSERT_GE(h.size(), 5u);
  EXPECT_GT(h.front(), 1.85) << "orders: " << show(h);
}

TEST(Newton, WithoutLineSearchTheSameSolution) {
  // The line search must not change the converged answer, only the path to it.
  const J2Plasticity law(100e6, 0.3, 150e3, 5e6);
  BiaxialOptions o = plastic_options();
  o.steps = 10;
  BiaxialProblem a(law, o);
  a.run();
  o.line_search = false;
  BiaxialProblem b(law, o);
  b.run();
  ASSERT_EQ(a.result().states.size(), b.result().states.size());
  for (std::size_t i = 0; i < a.result().states.size(); ++i)
    EXPECT_NEAR(a.result().states[i].q, b.result().states[i].q, 1e-8 * 1e5);
}

}  // namespace

namespace {

TEST(Newton, ExtrapolatedPredictorGivesTheSameCurveWithFewerSolves) {
  using soilprobe::fem::testing::J2Plasticity;
  const J2Plasticity law(100e6, 0.3, 150e3, 5e6);
  BiaxialOptions o = plastic_options();
  o.imperfection.kind = soilprobe::fem::Imperfection::Kind::weak_zone;
  o.imperfection.parameter = "sigma_y";
  o.imperfection.factor = 0.8;
  o.imperfection.radius = 0.2;
  o.material_from_props = [](const std::vector<double>& p) {
    return std::make_unique<J2Plasticity>(p[0], p[1], p[2], p[3]);
  };
  o.predictor = BiaxialOptions::Predictor::tangent;
  BiaxialProblem tangent(law, o);
  tangent.run();
  o.predictor = BiaxialOptions::Predictor::extrapolated;
  BiaxialProblem extrapolated(law, o);
  extrapolated.run();
  const auto& a = tangent.result();
  const auto& b = extrapolated.result();
  ASSERT_TRUE(b.completed);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_NEAR(a.states[i].q, b.states[i].q, 1e-8 * std::abs(a.states[i].q) + 1e-6) << i;
    EXPECT_NEAR(a.states[i].e, b.states[i].e, 1e-8 * std::abs(a.states[i].e) + 1e-14) << i;
  }
  EXPECT_LT(b.solves, a.solves);
}

}  // namespace

namespace {

TEST(Newton, PredictorNamesAreParsedAndABadOneIsAnInputError) {
  using soilprobe::fem::parse_predictor;
  EXPECT_EQ(parse_predictor("tangent", "--predictor"), BiaxialOptions::Predictor::tangent);
  EXPECT_EQ(parse_predictor("extrapolated", "--predictor"), BiaxialOptions::Predictor::extrapolated);
  EXPECT_EQ(BiaxialOptions{}.predictor, BiaxialOptions::Predictor::extrapolated);
  try {
    parse_predictor("previous", "--predictor");
    FAIL() << "no exception";
  } catch (const soilprobe::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--predictor"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tangent | extrapolated"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// The end of a test at a limit point.

BiaxialOptions failing_options() {
  BiaxialOptions o = plastic_options();
  o.max_cutbacks = 3;
  return o;
}

TEST(LimitPoint, AFailureOnThePlateauOfPerfectPlasticityEndsTheTestThere) {
  // J2 without hardening: in plane strain q rises to its limit load and stays there. The
  // law gives up at a path length of 0.012 (axial strain ~0.01 of the 0.02 asked for).
  const FailsBeyondStrain law(std::make_shared<J2Plasticity>(100e6, 0.3, 150e3, 0.0), 0.012);
  BiaxialProblem fe(law, failing_options());
  ASSERT_NO_THROW(fe.run());
  const BiaxialResult& r = fe.result();
  EXPECT_FALSE(r.completed);
  EXPECT_TRUE(r.ended_at_limit_point);
  EXPECT_NE(r.stop_reason.find("limit point"), std::string::npos) << r.stop_reason;
  EXPECT_NE(r.stop_reason.find("cut-backs"), std::string::npos) << r.stop_reason;
  const double end = r.states.back().axial_strain;
  EXPECT_GT(end, 0.005);
  EXPECT_LT(end, 0.015);
  double q_max = 0;
  for (const auto& s : r.states) q_max = std::max(q_max, s.q);
  EXPECT_NEAR(r.states.back().q, q_max, 1e-3 * q_max) << "the test ends on the plateau";
}

TEST(LimitPoint, AFailureWhileTheSampleIsStillStiffIsAnError) {
  // The same failure in the elastic range (a tangent equal to the initial one) is no limit
  // point: the error of before, with what converged kept in result().
  const FailsBeyondStrain law(std::make_shared<J2Plasticity>(100e6, 0.3, 1e9, 0.0), 0.012);
  BiaxialProblem fe(law, failing_options());
  EXPECT_THROW(fe.run(), soilprobe::ComputationError);
  EXPECT_FALSE(fe.result().completed);
  EXPECT_FALSE(fe.result().ended_at_limit_point);
  EXPECT_GT(fe.result().states.size(), 3u);
}

TEST(LimitPoint, AZeroThresholdKeepsTheErrorAtTheLimitPointToo) {
  const FailsBeyondStrain law(std::make_shared<J2Plasticity>(100e6, 0.3, 150e3, 0.0), 0.012);
  BiaxialOptions o = failing_options();
  o.limit_point_tangent = 0.0;
  BiaxialProblem fe(law, o);
  EXPECT_THROW(fe.run(), soilprobe::ComputationError);
  EXPECT_FALSE(fe.result().ended_at_limit_point);
}

}  // namespace

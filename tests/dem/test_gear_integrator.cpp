// The Gear six-value predictor–corrector against exact solutions: polynomials it must
// reproduce exactly, and the measured order of convergence on harmonic oscillators.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <cstdio>
#include <random>
#include <vector>

#include "dem/gear_integrator.hpp"

using namespace soilprobe::dem;

namespace {

// Least-squares slope of log(err) against log(dt).
double loglog_slope(const std::vector<double>& dt, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(dt.size());
  for (std::size_t k = 0; k < dt.size(); ++k) {
    const double x = std::log(dt[k]), y = std::log(err[k]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// x'' = -w^2 x - 2 z w x', started from the exact derivatives of the solution, integrated
// to time T; returns |x(T) - exact| / amplitude.
double oscillator_error(double w, double z, double T, int steps) {
  const double dt = T / steps;
  GearState g(1, dt);
  // Exact derivatives at t = 0 of x = 1, x' = 0 from the ODE itself.
  std::array<double, 6> d{};
  d[0] = 1.0;
  d[1] = 0.0;
  for (int k = 2; k < 6; ++k) d[k] = -w * w * d[k - 2] - 2 * z * w * d[k - 1];
  g.set_derivatives(0, d);
  for (int s = 0; s < steps; ++s) {
    g.predict();
    const double a = -w * w * g.position(0) - 2 * z * w * g.velocity(0);
    g.correct(0, a);
  }
  // Exact solution of the (under-)damped oscillator.
  const double wd = w * std::sqrt(1 - z * z);
  const double exact = std::exp(-z * w * T) * (std::cos(wd * T) + z * w / wd * std::sin(wd * T));
  return std::abs(g.position(0) - exact);
}

}  // namespace

TEST(GearIntegrator, CoefficientsAreAllenTildesleyWithVelocityDependentC0) {
  EXPECT_DOUBLE_EQ(GearCoefficients::c0, 3.0 / 20.0);
  EXPECT_DOUBLE_EQ(GearCoefficients::c1, 251.0 / 360.0);
  EXPECT_DOUBLE_EQ(GearCoefficients::c3, 11.0 / 18.0);
  EXPECT_DOUBLE_EQ(GearCoefficients::c4, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(GearCoefficients::c5, 1.0 / 60.0);
}

TEST(GearIntegrator, IntegratesAQuinticTrajectoryExactly) {
  // x(t) = 1 + 2t - t^2 + 0.5 t^3 + 0.25 t^4 - 0.1 t^5 has x'' = a(t) a cubic: the
  // predictor is its exact Taylor expansion, so Delta = 0 and every step is exact.
  auto x = [](double t) { return 1 + 2 * t - t * t + 0.5 * t * t * t + 0.25 * std::pow(t, 4) - 0.1 * std::pow(t, 5); };
  auto a = [](double t) { return -2 + 3 * t + 3 * t * t - 2 * t * t * t; };
  const double dt = 0.01;
  GearState g(1, dt);
  g.set_derivatives(0, {1, 2, -2, 3, 6, -12});
  for (int s = 1; s <= 200; ++s) {
    g.predict();
    g.correct(0, a(s * dt));
  }
  EXPECT_NEAR(g.position(0), x(2.0), 1e-12 * std::abs(x(2.0)));
}

TEST(GearIntegrator, PredictorOnARangeEqualsPredictorOnAll) {
  GearState a(7, 0.1), b(7, 0.1);
  for (std::size_t i = 0; i < 7; ++i) {
    a.set_derivatives(i, {1.0 * i, 0.5, -0.3 * i, 0.1, 0.01 * i, -0.002});
    b.set_derivatives(i, {1.0 * i, 0.5, -0.3 * i, 0.1, 0.01 * i, -0.002});
  }
  a.predict();
  b.predict(0, 3);
  b.predict(3, 7);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(a.r(k), b.r(k));
}

// The predictor runs in packets of two dofs and the simulation corrects a particle's x and y
// as one pair (gear_integrator.cpp, correct_pair): both must give the bits of the scalar
// formulas, dof by dof, for any values (odd counts, so that a scalar tail is left too).
TEST(GearIntegrator, PacketPredictorAndPairCorrectorGiveTheBitsOfTheScalarFormulas) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr std::size_t n = 9;
  GearState packed(n, 0.013), scalar(n, 0.013);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, GearState::kOrder> d;
    for (double& x : d) x = u(rng) * std::pow(10.0, 3.0 * u(rng));
    packed.set_derivatives(i, d);
    scalar.set_derivatives(i, d);
  }
  // The predictor: the Pascal triangle as written in gear_integrator.cpp, one dof at a time.
  std::array<std::vector<double>, GearState::kOrder> r;
  for (int k = 0; k < GearState::kOrder; ++k) r[static_cast<std::size_t>(k)] = scalar.r(k);
  for (std::size_t i = 0; i < n; ++i) {
    r[0][i] += r[1][i] + r[2][i] + r[3][i] + r[4][i] + r[5][i];
    r[1][i] += 2.0 * r[2][i] + 3.0 * r[3][i] + 4.0 * r[4][i] + 5.0 * r[5][i];
    r[2][i] += 3.0 * r[3][i] + 6.0 * r[4][i] + 10.0 * r[5][i];
    r[3][i] += 4.0 * r[4][i] + 10.0 * r[5][i];
    r[4][i] += 5.0 * r[5][i];
  }
  packed.predict();
  scalar.predict(0, 1);  // a range of one: no packet
  for (std::size_t i = 1; i < n; ++i) scalar.predict(i, i + 1);
  for (int k = 0; k < GearState::kOrder; ++k) {
    EXPECT_EQ(packed.r(k), r[static_cast<std::size_t>(k)]) << "derivative " << k;
    EXPECT_EQ(scalar.r(k), r[static_cast<std::size_t>(k)]) << "derivative " << k;
  }
  // The corrector: pairs (0, 1), (3, 4), (6, 7) against one dof at a time.
  for (std::size_t i = 0; i < n; i += 3) {
    const double a0 = u(rng) * 1e3, a1 = u(rng) * 1e-3, a2 = u(rng);
    packed.correct_pair(i, a0, a1);
    packed.correct(i + 2, a2);
    scalar.correct(i, a0);
    scalar.correct(i + 1, a1);
    scalar.correct(i + 2, a2);
  }
  for (int k = 0; k < GearState::kOrder; ++k) EXPECT_EQ(packed.r(k), scalar.r(k)) << "derivative " << k;
}

TEST(GearIntegrator, RescalingKeepsThePhysicalDerivatives) {
  GearState g(1, 0.1);
  g.set(0, 1.0, 2.0, 3.0);
  g.rescale(0.025);
  EXPECT_DOUBLE_EQ(g.position(0), 1.0);
  EXPECT_NEAR(g.velocity(0), 2.0, 1e-14);
  EXPECT_NEAR(g.acceleration(0), 3.0, 1e-13);
}

TEST(GearIntegrator, ConvergenceOrderOnTheHarmonicOscillator) {
  // Undamped: velocity-independent force integrated with c0 = 3/20.
  const double w = 1.0, T = 4 * 3.14159265358979323846;
  std::vector<double> dts, errs;
  for (int steps : {25, 50, 100, 200}) {
    dts.push_back(T / steps);
    errs.push_back(oscillator_error(w, 0.0, T, steps));
  }
  const double slope = loglog_slope(dts, errs);
  std::printf("[ measured ] Gear undamped oscillator: global error slope %.3f (errors %.3g .. %.3g)\n",
              slope, errs.front(), errs.back());
  // Measured: ~6.9 over 25..200 steps per two periods (the undamped oscillator's error
  // is dominated by a phase error that cancels to higher order); at least fifth order.
  EXPECT_GT(slope, 4.5);
  EXPECT_LT(errs.back(), 1e-7);
}

TEST(GearIntegrator, ConvergenceOrderOnTheDampedOscillator) {
  // Velocity-dependent force (the DEM's case): x'' = -w^2 x - 2 z w x'.
  const double w = 1.0, z = 0.3, T = 2 * 3.14159265358979323846;
  std::vector<double> dts, errs;
  for (int steps : {100, 200, 400, 800}) {
    dts.push_back(T / steps);
    errs.push_back(oscillator_error(w, z, T, steps));
  }
  const double slope = loglog_slope(dts, errs);
  std::printf("[ measured ] Gear damped oscillator (zeta 0.3): global error slope %.3f\n", slope);
  // A fifth-order method: measured 5.0.
  EXPECT_GT(slope, 4.6);
  EXPECT_LT(slope, 5.6);
}

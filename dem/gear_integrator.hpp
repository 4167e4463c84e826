// The Gear six-value (fifth-order) predictor–corrector for second-order equations of
// motion x'' = a(x, x', t) (Allen & Tildesley, "Computer Simulation of Liquids", App. E;
// paper Sec. "Molecular dynamics simulation").
//
// Every degree of freedom carries the scaled derivatives
//
//     r_k = dt^k / k! * d^k x / dt^k,    k = 0..5,
//
// so that the predictor is the Taylor expansion written as a Pascal-triangle update
// (r_k <- sum_{l>=k} C(l,k) r_l, additions only). The forces are then evaluated at the
// predicted positions and velocities (v = r_1 / dt), and the corrector moves every r_k by
// c_k * Delta with Delta = dt^2/2 * a - r_2 (the error of the predicted acceleration):
//
//     c = (c0, 251/360, 1, 11/18, 1/6, 1/60),
//
// c0 = 3/20 because our forces depend on velocities (viscous damping, tangential springs);
// the value 3/16 is optimal only for velocity-independent forces (Allen & Tildesley).
//
// Storage is structure-of-arrays: derivative k of every degree of freedom is contiguous,
// so predict/correct are streaming loops the compiler vectorizes. The caller decides what
// a degree of freedom is (the simulation uses x, y, phi of every particle).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace soilprobe::dem {

/// Corrector coefficients c_0..c_5 of the six-value Gear method for x'' = a(x, x').
struct GearCoefficients {
  static constexpr double c0 = 3.0 / 20.0;
  static constexpr double c1 = 251.0 / 360.0;
  static constexpr double c2 = 1.0;
  static constexpr double c3 = 11.0 / 18.0;
  static constexpr double c4 = 1.0 / 6.0;
  static constexpr double c5 = 1.0 / 60.0;
  /// The coefficient c0 for velocity-independent forces (not used by the DEM).
  static constexpr double c0_conservative = 3.0 / 16.0;
};

/// Six scaled derivatives of `size()` degrees of freedom at step size dt.
class GearState {
 public:
  static constexpr int kOrder = 6;

  GearState() = default;
  GearState(std::size_t n_dof, double dt);

  std::size_t size() const { return r_[0].size(); }
  double dt() const { return dt_; }

  /// Scaled derivative k (0..5) of every degree of freedom.
  std::vector<double>& r(int k) { return r_[static_cast<std::size_t>(k)]; }
  const std::vector<double>& r(int k) const { return r_[static_cast<std::size_t>(k)]; }

  double position(std::size_t i) const { return r_[0][i]; }
  double velocity(std::size_t i) const { return r_[1][i] / dt_; }
  double acceleration(std::size_t i) const { return 2.0 * r_[2][i] / (dt_ * dt_); }

  /// Sets the physical state of one degree of freedom: position, velocity, acceleration;
  /// the higher derivatives are set to zero (the usual start of a Gear run).
  void set(std::size_t i, double x, double v, double a);
  /// Sets all six physical derivatives x, x', x'', x''', x'''', x''''' of one dof.
  void set_derivatives(std::size_t i, const std::array<double, kOrder>& d);

  /// Appends a degree of freedom (at rest) and returns its index.
  std::size_t add_dof(double x);

  /// Changes the step size keeping the physical derivatives: r_k *= (dt_new/dt)^k.
  void rescale(double dt_new);

  /// Predictor over the range [begin, end) of degrees of freedom (Taylor expansion).
  void predict(std::size_t begin, std::size_t end);
  void predict() { predict(0, size()); }

  /// Corrector of one dof from its acceleration evaluated at the predicted state.
  void correct(std::size_t i, double acceleration) {
    const double delta = 0.5 * dt_ * dt_ * acceleration - r_[2][i];
    r_[0][i] += GearCoefficients::c0 * delta;
    r_[1][i] += GearCoefficients::c1 * delta;
    r_[2][i] += GearCoefficients::c2 * delta;
    r_[3][i] += GearCoefficients::c3 * delta;
    r_[4][i] += GearCoefficients::c4 * delta;
    r_[5][i] += GearCoefficients::c5 * delta;
  }

  /// The corrector of the dofs i and i + 1 together (a particle's x and y): bit for bit
  /// correct(i, a0) and correct(i + 1, a1), written pairwise so that the compiler can do the
  /// two as one packet of two lanes (the two dofs are adjacent in every array).
  void correct_pair(std::size_t i, double a0, double a1) {
    const double half_dt2 = 0.5 * dt_ * dt_;
    const double delta0 = half_dt2 * a0 - r_[2][i], delta1 = half_dt2 * a1 - r_[2][i + 1];
    correct_pair_by(r_[0].data() + i, GearCoefficients::c0, delta0, delta1);
    correct_pair_by(r_[1].data() + i, GearCoefficients::c1, delta0, delta1);
    correct_pair_by(r_[2].data() + i, GearCoefficients::c2, delta0, delta1);
    correct_pair_by(r_[3].data() + i, GearCoefficients::c3, delta0, delta1);
    correct_pair_by(r_[4].data() + i, GearCoefficients::c4, delta0, delta1);
    correct_pair_by(r_[5].data() + i, GearCoefficients::c5, delta0, delta1);
  }

  /// Prescribes the motion of one dof (a displacement-controlled wall): position x and
  /// constant velocity v, higher derivatives zero. Used instead of correct().
  void prescribe(std::size_t i, double x, double v);

 private:
  static void correct_pair_by(double* r, double c, double delta0, double delta1) {
    r[0] += c * delta0;
    r[1] += c * delta1;
  }

  double dt_ = 0.0;
  std::array<std::vector<double>, kOrder> r_;
};

}  // namespace soilprobe::dem

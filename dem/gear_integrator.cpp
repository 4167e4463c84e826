#include "dem/gear_integrator.hpp"

#include <cmath>

namespace soilprobe::dem {

GearState::GearState(std::size_t n_dof, double dt) : dt_(dt) {
  for (auto& v : r_) v.assign(n_dof, 0.0);
}

void GearState::set(std::size_t i, double x, double v, double a) {
  r_[0][i] = x;
  r_[1][i] = v * dt_;
  r_[2][i] = 0.5 * a * dt_ * dt_;
  r_[3][i] = r_[4][i] = r_[5][i] = 0.0;
}

void GearState::set_derivatives(std::size_t i, const std::array<double, kOrder>& d) {
  double scale = 1.0;  // dt^k / k!
  for (int k = 0; k < kOrder; ++k) {
    r_[static_cast<std::size_t>(k)][i] = scale * d[static_cast<std::size_t>(k)];
    scale *= dt_ / (k + 1);
  }
}

std::size_t GearState::add_dof(double x) {
  for (auto& v : r_) v.push_back(0.0);
  r_[0].back() = x;
  return size() - 1;
}

void GearState::rescale(double dt_new) {
  const double f = dt_new / dt_;
  double s = 1.0;
  for (int k = 1; k < kOrder; ++k) {
    s *= f;
    for (double& v : r_[static_cast<std::size_t>(k)]) v *= s;
  }
  dt_ = dt_new;
}

namespace {

// The Taylor expansion to fifth order in scaled form: the Pascal triangle
//   r0 += r1 + r2 + r3 + r4 + r5
//   r1 += 2 r2 + 3 r3 + 4 r4 + 5 r5
//   r2 += 3 r3 + 6 r4 + 10 r5
//   r3 += 4 r4 + 10 r5
//   r4 += 5 r5
// written out (rather than as the nested-addition loop) so each line is one pass with a
// fixed evaluation order: results do not depend on how the range is split over threads.
// (A function of its own with the six arrays __restrict: they are distinct vectors, and so
// told the compiler runs the loop in packets of two dofs, each lane with the scalar
// arithmetic, bit for bit. Inside the member function, with the pointers taken from r_, GCC
// kept the loop scalar whatever the qualifiers.)
void predict_range(double* __restrict r0, double* __restrict r1, double* __restrict r2,
                   double* __restrict r3, double* __restrict r4, const double* __restrict r5,
                   std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    r0[i] += r1[i] + r2[i] + r3[i] + r4[i] + r5[i];
    r1[i] += 2.0 * r2[i] + 3.0 * r3[i] + 4.0 * r4[i] + 5.0 * r5[i];
    r2[i] += 3.0 * r3[i] + 6.0 * r4[i] + 10.0 * r5[i];
    r3[i] += 4.0 * r4[i] + 10.0 * r5[i];
    r4[i] += 5.0 * r5[i];
  }
}

}  // namespace

void GearState::predict(std::size_t begin, std::size_t end) {
  predict_range(r_[0].data(), r_[1].data(), r_[2].data(), r_[3].data(), r_[4].data(), r_[5].data(),
                begin, end);
}

void GearState::prescribe(std::size_t i, double x, double v) {
  r_[0][i] = x;
  r_[1][i] = v * dt_;
  r_[2][i] = r_[3][i] = r_[4][i] = r_[5][i] = 0.0;
}

}  // namespace soilprobe::dem

// Adaptive explicit Runge-Kutta substepping with error control, shared by the hypoplastic
// laws (wu-bauer, von-wolffersdorff).
//
// A hypoplastic law is a rate equation dsigma = L(sigma, e) deps + N(sigma, e) |deps|, with
// possibly a void ratio e, de = (1 + e) tr(deps). Over one strain increment Delta eps,
// taken along the straight strain path eps(tau) = eps_n + tau Delta eps, tau in [0, 1], the
// state y = (sigma, e) obeys the autonomous ODE  dy/dtau = F(y; Delta eps),  which is
// integrated here by the embedded Bogacki-Shampine 3(2) pair (the scheme of MATLAB's ode23;
// first-same-as-last, so 3 rate evaluations per accepted substep):
//   k1 = F(y), k2 = F(y + h/2 k1), k3 = F(y + 3h/4 k2),
//   y+ = y + h (2/9 k1 + 1/3 k2 + 4/9 k3),  k4 = F(y+),
//   error = y+ - [y + h (7/24 k1 + 1/4 k2 + 1/3 k3 + 1/8 k4)].
// The relative error norm (stress by its Euclidean norm, the other components each relative
// to 1 + |y_i|) must be <= rtol; the next substep is h * clamp(0.9 err^(-1/3), 0.2, 5), and a
// rejected one shrinks likewise. A rate that cannot be evaluated (a stage outside
// hypoplastic_stress_admissible(), a void ratio <= 0) rejects the substep with h / 4. The
// integration fails, never producing NaN, when a substep falls below min_step or
// max_substeps is exceeded.
//
// Also here, shared by both laws: the stress domain, and the increment limits beyond which
// an update asks for a smaller increment instead of integrating (docs/umat.md, "Increment
// limits").
//
// Written on a scalar type T: run with dual numbers (autodiff.hpp) the integration carries
// the exact derivative of the discrete update with respect to Delta eps through every
// accepted stage, i.e. the consistent tangent. The substep sizes are chosen on the values
// and held fixed in the derivative; they depend on Delta eps only through the error
// estimate, which the tolerance makes small, so the tangent matches finite differences of
// the update to O(rtol).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/text.hpp"
#include "constitutive/autodiff.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

/// The round-off allowance of the hypoplastic stress domain, relative to |tr sigma|.
constexpr double kTensileTolerance = 1e-10;

namespace detail {
/// True when no principal stress of `x` = sigma / |tr sigma| (Mandel) exceeds
/// kTensileTolerance: then A = kTensileTolerance 1 - x has no negative eigenvalue, iff its
/// invariants I1, I2, I3 are all >= 0 (A is symmetric, so the roots of
/// lambda^3 - I1 lambda^2 + I2 lambda - I3 are real, and with I1, I2, I3 >= 0 none is
/// negative); I1 = 3 kTensileTolerance + 1 > 0. About 25 flops and no eigenvalues: cheap
/// enough for every Runge-Kutta stage. x is O(1), so the products cannot underflow (a
/// relaxed wu-bauer stress of 1e-163 Pa squares to zero). A NaN gives false.
inline bool no_tensile_principal(const Vec6& x) {
  const double a0 = kTensileTolerance - x[0], a1 = kTensileTolerance - x[1],
               a2 = kTensileTolerance - x[2];
  const double b12 = -x[3], b13 = -x[4], b23 = -x[5];  // Mandel shear (sqrt2 A_ij)
  const double i2 = a0 * a1 + a1 * a2 + a2 * a0 - 0.5 * (b12 * b12 + b13 * b13 + b23 * b23);
  const double i3 = a0 * a1 * a2 + b12 * b13 * b23 / kSqrt2 -
                    0.5 * (a0 * b23 * b23 + a1 * b13 * b13 + a2 * b12 * b12);
  return i2 >= 0.0 && i3 >= 0.0;
}

/// The careful check behind hypoplastic_stress_admissible(): names a non-finite stress,
/// scales by division (no overflow of 1/|tr| for a subnormal trace) and writes `why`. Out
/// of line and cold, like every message of the rates: the dual-number rates are sensitive to
/// what is inlined into them (message code inlined there made it up to 45 % slower in
/// BM_VonWolffersdorffRate<Dual>).
[[gnu::cold, gnu::noinline]] bool hypoplastic_stress_admissible_slow(const Vec6& sigma,
                                                                      std::string& why);
/// The same on the values of a dual-number stress.
[[gnu::cold, gnu::noinline]] bool hypoplastic_stress_admissible_slow(const Vec6T<Dual>& sigma,
                                                                      std::string& why);
}  // namespace detail

/// The stress domain of the hypoplastic laws (tension-positive Mandel stress): finite,
/// tr(sigma) < 0 and no tensile principal stress (each <= kTensileTolerance |tr sigma|, a
/// round-off allowance so that a state with an exactly zero principal stress, in rotated
/// axes, is not refused). The rate equations are written for a granular skeleton in
/// compression: their limit surfaces are friction cones without cohesion, inside the
/// compressive octant, and a state with one tensile principal stress and tr < 0 is beyond
/// them (the public hypoplastic routines refuse it too). Checked at the start of an update
/// (bad input) and at every Runge-Kutta stage (the substep is cut). False with `why` naming
/// the state otherwise; never prints a NaN. `tr` is sigma[0] + sigma[1] + sigma[2], which
/// the caller's rate needs anyway.
inline bool hypoplastic_stress_admissible(const Vec6& sigma, double tr, std::string& why) {
  // The fast path, taken by every admissible stage: one division, then the invariants.
  if (tr < 0.0) {
    const double scale = -1.0 / tr;
    if (scale < 1e300 && detail::no_tensile_principal(Vec6(scale * sigma))) return true;
  }
  return detail::hypoplastic_stress_admissible_slow(sigma, why);
}

inline bool hypoplastic_stress_admissible(const Vec6& sigma, std::string& why) {
  return hypoplastic_stress_admissible(sigma, sigma[0] + sigma[1] + sigma[2], why);
}

/// The check for a stage in dual numbers. Every dual-number evaluation of a rate is at a
/// state whose values already passed the full check (an accepted stage of the control pass,
/// or the start state checked by update()), so only tr < 0, which keeps the powers of -tr
/// defined, is checked again here: the dual rate is the expensive one (4x the plain one).
inline bool hypoplastic_stress_admissible(const Vec6T<Dual>& sigma, double tr,
                                          std::string& why) {
  if (tr < 0.0) return true;
  return detail::hypoplastic_stress_admissible_slow(sigma, why);  // names it
}

/// The largest strain increment one hypoplastic update takes, |deps| = sqrt(deps : deps)
/// (the |D| of the rate equations). The laws are small-strain rate equations whose stress
/// grows about exponentially with the strain (wu-bauer is homogeneous of degree one in the
/// stress), so the exact solution along one 50 % increment is a stress of 1e66 Pa that
/// means nothing for a soil. A larger increment is refused before integrating.
constexpr double kMaxStrainIncrement = 0.05;
/// The largest growth of the stress norm within one update, |sigma_end| / |sigma_start|:
/// the result bound that catches what the increment bound lets through (an isotropic
/// compression of |deps| = 0.05 multiplies wu-bauer's default stress by 1e8).
constexpr double kMaxStressGrowth = 10.0;

/// The PNEWDT of a failed integration (a substep below RkSettings::min_step, too many
/// substeps): the cut of a rejected stage, a quarter. Not the bad-input rule
/// (kBadInputPnewdt, law_support.hpp), though the value is the same: here a smaller
/// increment can help.
constexpr double kFailedIntegrationPnewdt = 0.25;

/// ok = true unless |deps| (Mandel) exceeds kMaxStrainIncrement; otherwise a failed update
/// of `material` with pnewdt_for_excess(|deps| / kMaxStrainIncrement) (law_support.hpp) and
/// a message giving both sizes.
UpdateResult check_strain_increment(const std::string& material, const Vec6& deps);

/// ok = true unless the stress norm grew by more than kMaxStressGrowth from `start` to
/// `end`; otherwise a failed update with pnewdt_for_excess(ln growth / ln kMaxStressGrowth)
/// (the growth is about exponential in the strain) and a message.
UpdateResult check_stress_growth(const std::string& material, const Vec6& start,
                                 const Vec6& end);

struct RkSettings {
  double rtol = 1e-6;      ///< relative local error per substep
  int max_substeps = 5000;  ///< accepted + rejected
  double min_step = 1e-9;  ///< smallest substep, as a fraction of the increment
};

struct RkStatistics {
  int accepted = 0;
  int rejected = 0;
};

/// Integrates dy/dtau = F(y) over tau in [0, 1]. `rate(y, dy, why)` returns false when F
/// cannot be evaluated at y. Components 0..5 of y are the Mandel stress. On failure y is
/// unchanged and `why` says what happened.
template <int NY, class T, class Rate>
bool integrate_bogacki_shampine(const Rate& rate, Eigen::Matrix<T, NY, 1>& y,
                                const RkSettings& settings, RkStatistics& stats,
                                std::string& why);

namespace detail {
/// " (last rejection: why)" for a failure message, built only on failure so that a rejected
/// substep costs no string: a stage outside the domain (`stage_why`) or a local error above
/// rtol; empty if no substep was rejected.
inline std::string last_rejection(bool error_rejected, const std::string& stage_why,
                                  const RkSettings& settings) {
  if (error_rejected)
    return " (last rejection: the local error estimate stays above rtol = " +
           message_number(settings.rtol) + ")";
  return stage_why.empty() ? std::string() : " (last rejection: " + stage_why + ")";
}

template <int NY, class T>
double rk_error_norm(const Eigen::Matrix<T, NY, 1>& e, const Eigen::Matrix<T, NY, 1>& y0,
                     const Eigen::Matrix<T, NY, 1>& y1) {
  double se = 0.0, s0 = 0.0, s1 = 0.0;
  for (int i = 0; i < 6; ++i) {
    se += value_of(e[i]) * value_of(e[i]);
    s0 += value_of(y0[i]) * value_of(y0[i]);
    s1 += value_of(y1[i]) * value_of(y1[i]);
  }
  double err = std::sqrt(se) / std::max(std::sqrt(std::max(s0, s1)), 1e-300);
  for (int i = 6; i < NY; ++i)
    err = std::max(err, std::abs(value_of(e[i])) / (1.0 + std::abs(value_of(y1[i]))));
  return err;
}

template <int NY>
Eigen::Matrix<double, NY, 1> values(const Eigen::Matrix<Dual, NY, 1>& d) {
  Eigen::Matrix<double, NY, 1> v;
  for (int i = 0; i < NY; ++i) v[i] = d[i].a;
  return v;
}
}  // namespace detail

/// The same integration with the consistent tangent: y carries dual numbers (derivatives
/// with respect to the Mandel strain increment). The step-size control runs on plain
/// values (`law.value(y, dy, why)`, cheap) and only ACCEPTED stages are re-evaluated with
/// dual numbers (`law.dual(y, dy, why)`); the first stage at the (constant) start state
/// comes from `law.initial(y0, k1, why)`, which a law can give in closed form
/// (dF/d deps = L + N (x) deps/|deps|), and the last stage of the last substep is never
/// needed in dual form. A single-substep update thus costs 3 plain and 2 dual evaluations.
/// The values are identical to those of integrate_bogacki_shampine on doubles.
template <int NY, class Law>
bool integrate_bogacki_shampine_with_tangent(const Law& law, const Eigen::Matrix<double, NY, 1>& y0,
                                             Eigen::Matrix<Dual, NY, 1>& y,
                                             const RkSettings& settings, RkStatistics& stats,
                                             std::string& why) {
  using VecD = Eigen::Matrix<double, NY, 1>;
  using VecJ = Eigen::Matrix<Dual, NY, 1>;
  VecJ k1;
  if (!law.initial(y0, k1, why)) return false;
  VecJ state;
  for (int i = 0; i < NY; ++i) state[i] = Dual(y0[i]);
  VecD sv = y0, k1v = detail::values<NY>(k1);
  double tau = 0.0, h = 1.0;
  bool error_rejected = false;  // the last rejection was for the error, not for a stage
  stats = {};
  while (tau < 1.0) {
    if (stats.accepted + stats.rejected >= settings.max_substeps) {
      why = "more than " + std::to_string(settings.max_substeps) + " Runge-Kutta substeps" +
            detail::last_rejection(error_rejected, why, settings);
      return false;
    }
    if (h < settings.min_step) {
      why = "Runge-Kutta substep below " + message_number(settings.min_step) +
            " of the increment" + detail::last_rejection(error_rejected, why, settings);
      return false;
    }
    h = std::min(h, 1.0 - tau);
    const bool last = (tau + h >= 1.0);
    // Control pass on values.
    VecD k2v, k3v, k4v, ynv;
    std::string stage_why;
    bool ok = law.value(VecD(sv + (0.5 * h) * k1v), k2v, stage_why) &&
              law.value(VecD(sv + (0.75 * h) * k2v), k3v, stage_why);
    if (ok) {
      ynv = sv + h * ((2.0 / 9.0) * k1v + (1.0 / 3.0) * k2v + (4.0 / 9.0) * k3v);
      ok = law.value(ynv, k4v, stage_why);
    }
    double e = 0.0;
    if (ok) {
      const VecD err = h * ((2.0 / 9.0 - 7.0 / 24.0) * k1v + (1.0 / 3.0 - 0.25) * k2v +
                            (4.0 / 9.0 - 1.0 / 3.0) * k3v - 0.125 * k4v);
      e = detail::rk_error_norm<NY, double>(err, sv, ynv) / settings.rtol;
      if (!std::isfinite(e)) {
        ok = false;
        stage_why = "non-finite Runge-Kutta error estimate";
      }
    }
    if (!ok) {
      why = stage_why;
      error_rejected = false;
      ++stats.rejected;
      h *= 0.25;
      continue;
    }
    const double factor = e > 0.0 ? 0.9 * std::pow(e, -1.0 / 3.0) : 5.0;
    if (e > 1.0) {
      error_rejected = true;
      ++stats.rejected;
      h *= std::clamp(factor, 0.2, 0.9);
      continue;
    }
    // Accepted: the same stages with derivatives.
    VecJ k2, k3;
    if (!law.dual(VecJ(state + (0.5 * h) * k1), k2, why) ||
        !law.dual(VecJ(state + (0.75 * h) * k2), k3, why))
      return false;  // cannot happen: the values were just evaluated
    state += h * ((2.0 / 9.0) * k1 + (1.0 / 3.0) * k2 + (4.0 / 9.0) * k3);
    ++stats.accepted;
    sv = detail::values<NY>(state);
    if (last) break;
    if (!law.dual(state, k1, why)) return false;  // first same as last
    k1v = detail::values<NY>(k1);
    tau += h;
    h *= std::clamp(factor, 0.2, 5.0);
  }
  y = state;
  return true;
}

template <int NY, class T, class Rate>
bool integrate_bogacki_shampine(const Rate& rate, Eigen::Matrix<T, NY, 1>& y,
                                const RkSettings& settings, RkStatistics& stats,
                                std::string& why) {
  using VecY = Eigen::Matrix<T, NY, 1>;
  VecY k1, k2, k3, k4;
  if (!rate(y, k1, why)) return false;  // the start state itself is outside the domain
  VecY state = y;
  double tau = 0.0, h = 1.0;
  bool error_rejected = false;  // the last rejection was for the error, not for a stage
  stats = {};
  while (tau < 1.0) {
    if (stats.accepted + stats.rejected >= settings.max_substeps) {
      why = "more than " + std::to_string(settings.max_substeps) + " Runge-Kutta substeps" +
            detail::last_rejection(error_rejected, why, settings);
      return false;
    }
    if (h < settings.min_step) {
      why = "Runge-Kutta substep below " + message_number(settings.min_step) +
            " of the increment" + detail::last_rejection(error_rejected, why, settings);
      return false;
    }
    h = std::min(h, 1.0 - tau);
    const bool last = (tau + h >= 1.0);
    VecY y_new, err;
    std::string stage_why;
    bool stages_ok = rate(VecY(state + (0.5 * h) * k1), k2, stage_why) &&
                     rate(VecY(state + (0.75 * h) * k2), k3, stage_why);
    if (stages_ok) {
      y_new = state + h * ((2.0 / 9.0) * k1 + (1.0 / 3.0) * k2 + (4.0 / 9.0) * k3);
      stages_ok = rate(y_new, k4, stage_why);
    }
    if (!stages_ok) {
      why = stage_why;
      error_rejected = false;
      ++stats.rejected;
      h *= 0.25;
      continue;
    }
    err = h * ((2.0 / 9.0 - 7.0 / 24.0) * k1 + (1.0 / 3.0 - 0.25) * k2 +
               (4.0 / 9.0 - 1.0 / 3.0) * k3 - 0.125 * k4);
    const double e = detail::rk_error_norm<NY, T>(err, state, y_new) / settings.rtol;
    if (!std::isfinite(e)) {
      why = "non-finite Runge-Kutta error estimate";
      error_rejected = false;
      ++stats.rejected;
      h *= 0.25;
      continue;
    }
    const double factor = e > 0.0 ? 0.9 * std::pow(e, -1.0 / 3.0) : 5.0;
    if (e <= 1.0) {
      ++stats.accepted;
      state = y_new;
      k1 = k4;  // first same as last
      tau = last ? 1.0 : tau + h;
      h *= std::clamp(factor, 0.2, 5.0);
    } else {
      error_rejected = true;
      ++stats.rejected;
      h *= std::clamp(factor, 0.2, 0.9);
    }
  }
  y = state;
  return true;
}

}  // namespace soilprobe::constitutive

#include "constitutive/von_wolffersdorff.hpp"

#include <cmath>
#include <limits>

#include "common/error.hpp"
#include "common/text.hpp"
#include "constitutive/autodiff.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/tensor_algebra.hpp"

namespace soilprobe::constitutive {

std::vector<ParameterSpec> VonWolffersdorff::specs() {
  // Defaults: a medium sand of the Karlsruhe type (Herle & Gudehus 1999 give phi_c = 30 deg,
  // h_s = 5.8 GPa, n = 0.28, e_d0 = 0.53, e_c0 = 0.84, e_i0 = 1.0, alpha = 0.13, beta = 1.05).
  return {{"phi_c", "rad", "critical-state friction angle (0.5236 = 30 deg)", 0.5236, 0.35, 0.8},
          {"h_s", "Pa", "granular hardness", 5.8e9, 1e5, 1e12},
          {"n", "1", "exponent of the compression law", 0.28, 0.05, 0.99},
          {"e_d0", "1", "minimum void ratio at zero pressure", 0.53, 0.01, 5.0},
          {"e_c0", "1", "critical void ratio at zero pressure", 0.84, 0.01, 5.0},
          {"e_i0", "1", "maximum void ratio at zero pressure", 1.0, 0.01, 5.0},
          {"alpha", "1", "pycnotropy exponent of f_d", 0.13, 0.0, 1.0},
          {"beta", "1", "pycnotropy exponent of f_e", 1.05, 0.0, 5.0},
          {"e0", "1", "initial void ratio (written to STATEV by initialize_state)", 0.65, 0.01,
           5.0}};
}

VonWolffersdorff::VonWolffersdorff(const std::vector<double>& props, RkSettings settings)
    : props_(props), settings_(settings) {
  check_props("von-wolffersdorff", specs(), props);
  phi_c_ = props[0];
  hs_ = props[1];
  n_ = props[2];
  ed0_ = props[3];
  ec0_ = props[4];
  ei0_ = props[5];
  alpha_ = props[6];
  beta_ = props[7];
  e0_ = props[8];
  if (!(ed0_ < ec0_ && ec0_ < ei0_))
    throw InputError(describe_bad_value("material 'von-wolffersdorff'", "PROPS(4..6) e_d0, e_c0, e_i0",
                                        "e_d0 < e_c0 < e_i0",
                                        message_number(ed0_) + ", " + message_number(ec0_) +
                                            ", " + message_number(ei0_)));
  const double s = std::sin(phi_c_);
  a_ = kSqrt3 * (3.0 - s) / (2.0 * kSqrt2 * s);
  const double denom =
      3.0 + a_ * a_ - a_ * kSqrt3 * std::pow((ei0_ - ed0_) / (ec0_ - ed0_), alpha_);
  if (!(denom > 0.0))
    throw InputError("material 'von-wolffersdorff': 3 + a^2 - a sqrt3 ((e_i0-e_d0)/(e_c0-e_d0))^alpha"
                     " = " + message_number(denom) + " <= 0: lower alpha or change the void ratios");
  fb_const_ = hs_ / n_ * std::pow(ei0_ / ec0_, beta_) / denom;
}

void VonWolffersdorff::initialize_state(const Vector&, StateVector& statev) const {
  statev = StateVector::Constant(1, e0_);
}

void VonWolffersdorff::void_ratio_limits(double p, double& ei, double& ec, double& ed) const {
  const double f = std::exp(-std::pow(3.0 * p / hs_, n_));
  ei = ei0_ * f;
  ec = ec0_ * f;
  ed = ed0_ * f;
}

namespace {
/// The message of a void ratio outside (0, inf) at a stage; cold and out of line, so that
/// the dual-number rate stays lean (see hypoplastic_stress_admissible_slow).
[[gnu::cold, gnu::noinline]] bool refuse_void_ratio(double e, std::string& why) {
  why = std::isfinite(e) ? "void ratio e = " + message_number(e) + " <= 0"
                         : std::string("the void ratio is not finite");
  return false;
}
}  // namespace

template <class T>
bool VonWolffersdorff::coefficients(const Eigen::Matrix<T, 7, 1>& y, T& fs, T& f, T& fd,
                                    Vec6T<T>& that, Vec6T<T>& tstar, std::string& why) const {
  using std::exp;
  using std::pow;
  using std::sqrt;
  const Vec6T<T> sigma = y.template head<6>();
  const T e = y[6];
  const T tr = sigma[0] + sigma[1] + sigma[2];
  if (!hypoplastic_stress_admissible(sigma, value_of(tr), why)) return false;
  const double ev = value_of(e);
  if (!(ev > 0.0 && ev <= std::numeric_limits<double>::max())) return refuse_void_ratio(ev, why);
  const T ps = -tr / hs_;
  const T decay = exp(-pow(ps, n_));
  const T ei = ei0_ * decay, ec = ec0_ * decay, ed = ed0_ * decay;

  that = sigma / tr;
  tstar = that;
  for (int i = 0; i < 3; ++i) tstar[i] -= 1.0 / 3.0;
  const T tt = tstar.squaredNorm();
  T tan_psi, cos3t;
  if (value_of(tt) > 1e-24) {
    tan_psi = kSqrt3 * sqrt(tt);
    // tr(A^3) = 3 det(A) for a traceless A (Cayley-Hamilton); det from Mandel components.
    const T& a0 = tstar[0];
    const T& a1 = tstar[1];
    const T& a2 = tstar[2];
    const T& a3 = tstar[3];
    const T& a4 = tstar[4];
    const T& a5 = tstar[5];
    const T det = a0 * a1 * a2 + (a3 * a4 * a5) / kSqrt2 -
                  0.5 * (a0 * a5 * a5 + a1 * a4 * a4 + a2 * a3 * a3);
    const T tr3 = 3.0 * det;
    cos3t = -std::sqrt(6.0) * tr3 / (tt * sqrt(tt));
    if (value_of(cos3t) > 1.0) cos3t = T(1.0);
    if (value_of(cos3t) < -1.0) cos3t = T(-1.0);
  } else {
    // Isotropic state: F = 1 whatever the Lode angle (the derivative there is a cone point).
    tan_psi = T(0.0);
    cos3t = T(0.0);
  }
  const T t2 = tan_psi * tan_psi;
  f = sqrt(t2 / 8.0 + (2.0 - t2) / (2.0 + kSqrt2 * tan_psi * cos3t)) -
              tan_psi / (2.0 * kSqrt2);
  const T fb = fb_const_ * (1.0 + ei) / ei * pow(ps, 1.0 - n_);
  const T fe = pow(ec / e, beta_);
  fd = value_of(e - ed) > 0.0 ? T(pow((e - ed) / (ec - ed), alpha_)) : T(0.0);
  fs = fb * fe / that.squaredNorm();
  return true;
}

template <class T>
bool VonWolffersdorff::rate(const Eigen::Matrix<T, 7, 1>& y, const Vec6T<T>& deps,
                            const T& deps_norm, Eigen::Matrix<T, 7, 1>& dy,
                            std::string& why) const {
  T fs, f, fd;
  Vec6T<T> that, tstar;
  if (!coefficients(y, fs, f, fd, that, tstar, why)) return false;
  dy.template head<6>() = fs * (f * f * deps + (a_ * a_ * that.dot(deps)) * that +
                               (fd * a_ * f * deps_norm) * (that + tstar));
  dy[6] = (1.0 + y[6]) * (deps[0] + deps[1] + deps[2]);
  return true;
}

namespace {
// The ODE of one increment for the integrators: plain values for step control, dual
// numbers for accepted stages, and the first stage in closed form,
//   k1 = L deps + N |deps|,  dk1/d deps = L + N (x) deps/|deps|,  d(de)/d deps = (1 + e) 1,
// with L = f_s (F^2 I + a^2 T^ (x) T^) and N = f_s f_d a F (T^ + T^*).
struct VwOde {
  const VonWolffersdorff& law;
  const Vec6& deps;
  double norm;
  const Vec6T<Dual>& deps_dual;
  const Dual& norm_dual;
  double a;
  bool value(const Eigen::Matrix<double, 7, 1>& y, Eigen::Matrix<double, 7, 1>& dy,
             std::string& why) const {
    return law.rate(y, deps, norm, dy, why);
  }
  bool dual(const Eigen::Matrix<Dual, 7, 1>& y, Eigen::Matrix<Dual, 7, 1>& dy,
            std::string& why) const {
    return law.rate(y, deps_dual, norm_dual, dy, why);
  }
  bool initial(const Eigen::Matrix<double, 7, 1>& y0, Eigen::Matrix<Dual, 7, 1>& k1,
               std::string& why) const {
    double fs, f, fd;
    Vec6 that, tstar;
    if (!law.coefficients(y0, fs, f, fd, that, tstar, why)) return false;
    const Mat6 l = fs * (f * f * Mat6::Identity() + a * a * that * that.transpose());
    const Vec6 n = (fs * fd * a * f) * (that + tstar);
    const Vec6 value = l * deps + n * norm;
    const Mat6 jac = l + n * (deps / norm).transpose();
    for (int i = 0; i < 6; ++i) {
      k1[i].a = value[i];
      k1[i].v = jac.row(i).transpose();
    }
    const double one_e = 1.0 + y0[6];
    k1[6].a = one_e * deps.head<3>().sum();
    k1[6].v = Vec6::Zero();
    k1[6].v.head<3>().setConstant(one_e);
    return true;
  }
};

Eigen::Matrix<Dual, 7, 1> initial_state(const Vec6& sigma, double e) {
  Eigen::Matrix<Dual, 7, 1> y;
  y.head<6>() = constant_duals(sigma);
  y[6] = constant_dual(e);
  return y;
}
}  // namespace

UpdateResult VonWolffersdorff::update(const Vector& dstrain, double, Vector& stress,
                                      StateVector& statev, Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 1);
  if (!check.ok) return check;
  // A start state outside the domain is bad input (kBadInputPnewdt): the host retries from
  // the same STRESS and STATEV, so no smaller increment repairs it.
  if (!(statev[0] > 0.0))
    return update_failure(name(),
                          "STATEV(1) void ratio e = " + message_number(statev[0]) +
                              " <= 0 (initialize_state sets e0)",
                          kBadInputPnewdt);
  const int ntens = int(dstrain.size());
  const Vec6 sigma0 = stress_voigt_to_mandel(stress);
  const Vec6 deps = strain_voigt_to_mandel(dstrain);
  std::string why;
  if (!hypoplastic_stress_admissible(sigma0, why))
    return update_failure(name(), "the stress on entry: " + why, kBadInputPnewdt);
  const Vec6T<Dual> d = seed_increment(deps);

  if (deps.squaredNorm() == 0.0) {
    // No increment: state unchanged; the tangent of the linear part L (no |D| derivative).
    Eigen::Matrix<Dual, 7, 1> dy;
    if (!rate(initial_state(sigma0, statev[0]), d, constant_dual(0.0), dy, why))
      return update_failure(name(), why);
    Vec6 v;
    Mat6 l;
    split_duals(Vec6T<Dual>(dy.head<6>()), v, l);
    mandel_to_ddsdde(l, ntens, ddsdde);
    return {};
  }

  if (UpdateResult size = check_strain_increment(name(), deps); !size.ok) return size;
  const Dual norm = safe_sqrt(Dual(d.dot(d)));
  Eigen::Matrix<double, 7, 1> y0;
  y0 << sigma0, statev[0];
  Eigen::Matrix<Dual, 7, 1> y;
  RkStatistics stats;
  if (!integrate_bogacki_shampine_with_tangent<7>(VwOde{*this, deps, deps.norm(), d, norm, a_},
                                                  y0, y, settings_, stats, why))
    return update_failure(name(), why, kFailedIntegrationPnewdt);
  Vec6 sigma;
  Mat6 tangent;
  split_duals(Vec6T<Dual>(y.head<6>()), sigma, tangent);
  const double e = value_of(y[6]);
  if (!sigma.allFinite() || !tangent.allFinite() || !std::isfinite(e))
    return update_failure(name(), "non-finite stress, void ratio or tangent",
                          kFailedIntegrationPnewdt);
  if (UpdateResult growth = check_stress_growth(name(), sigma0, sigma); !growth.ok) return growth;
  mandel_to_stress_voigt(sigma, ntens, stress);
  mandel_to_ddsdde(tangent, ntens, ddsdde);
  statev[0] = e;
  return {};
}

RkStatistics VonWolffersdorff::substeps(const Vector& dstrain, const Vector& stress,
                                        double e) const {
  const Vec6 deps = strain_voigt_to_mandel(dstrain);
  const Vec6T<Dual> d = seed_increment(deps);
  const Dual norm = safe_sqrt(Dual(d.dot(d)));
  Eigen::Matrix<double, 7, 1> y0;
  y0 << stress_voigt_to_mandel(stress), e;
  Eigen::Matrix<Dual, 7, 1> y;
  RkStatistics stats;
  std::string why;
  integrate_bogacki_shampine_with_tangent<7>(VwOde{*this, deps, deps.norm(), d, norm, a_}, y0, y,
                                             settings_, stats, why);
  return stats;
}

template bool VonWolffersdorff::rate<double>(const Eigen::Matrix<double, 7, 1>&, const Vec6&,
                                             const double&, Eigen::Matrix<double, 7, 1>&,
                                             std::string&) const;
template bool VonWolffersdorff::rate<Dual>(const Eigen::Matrix<Dual, 7, 1>&, const Vec6T<Dual>&,
                                           const Dual&, Eigen::Matrix<Dual, 7, 1>&,
                                           std::string&) const;

}  // namespace soilprobe::constitutive

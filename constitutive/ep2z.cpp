#include "constitutive/ep2z.hpp"

#include <cmath>
#include <type_traits>

#include "common/text.hpp"
#include "constitutive/autodiff.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/tensor_algebra.hpp"

namespace soilprobe::constitutive {

namespace {
/// Largest stress increment of one explicit substep, relative to P (see ep2z.hpp).
constexpr double kMaxRelativeSubstep = 0.01;
constexpr int kMaxSubsteps = 100000;

std::string fmt(double v) { return message_number(v); }
}  // namespace

std::vector<ParameterSpec> Ep2z::specs() {
  return {
      {"E0", "Pa", "Young's modulus at the reference pressure p0", 300e6, 1.0, 1e13},
      {"nu", "1", "Poisson's ratio", 0.07, -0.999, 0.499},
      {"n_e", "1", "pressure exponent of the elastic moduli, E = E0 (p/p0)^n_e", 0.5, 0.0, 1.0},
      {"p0", "Pa", "reference pressure of the elastic and plastic power laws", 1e6, 1e-3, 1e12},
      {"M_y", "1", "yield direction: tan(phi) = 2 eta/(M_y^2 - eta^2)", 0.9, 0.01, 10.0},
      {"M_f", "1", "flow direction (dilatancy): tan(psi) = 2 eta/(M_f^2 - eta^2)", 0.6, 0.01,
       10.0},
      {"h0", "Pa", "plastic modulus at q = 0 (paper: 14.5 MPa)", 14.5e6, 1e-3, 1e13},
      {"q0", "Pa", "plastic-limit constant of h (paper: 0.85 MPa)", 0.85e6, 1e-3, 1e12},
      {"eta_h", "1", "exponent eta of h (paper: 2.7)", 2.7, 0.0, 20.0},
      {"theta_h", "1", "pressure exponent vartheta of h (paper: 0.99)", 0.99, 0.0, 5.0}};
}

Ep2z::Ep2z(const std::vector<double>& props) : props_(props) {
  check_props("ep2z", specs(), props);
  E0_ = props[0];
  nu_ = props[1];
  ne_ = props[2];
  p0_ = props[3];
  My_ = props[4];
  Mf_ = props[5];
  h0_ = props[6];
  q0_ = props[7];
  eta_h_ = props[8];
  theta_h_ = props[9];
}

void Ep2z::initialize_state(const Vector&, StateVector& statev) const {
  statev = StateVector::Zero(1);
}

double Ep2z::plastic_modulus(double p, double q) const {
  const double x = (q / q0_) * std::pow(p0_ / p, theta_h_);
  return x < 1.0 ? h0_ * std::pow(1.0 - x, eta_h_) : 0.0;
}

// The rate form at one stress state: the matrix M with dsigma = M deps for the given
// increment direction (D in the unloading zone, D_ep in the loading zone). Templated so
// that the same code runs in double and in dual numbers.
template <class T>
struct Ep2z::Rate {
  const Ep2z& law;
  int dim;  // 2: in-plane (NTENS = 4), 3: full tensor (NTENS = 6)

  struct Point {
    T P, p, q2, eta2;
    Vec6T<T> s;
    Vec6 i;  // unit isotropic tensor of the subspace
  };

  Point measures(const Vec6T<T>& sigma) const {
    Point pt;
    pt.i = Vec6::Zero();
    for (int k = 0; k < dim; ++k) pt.i[k] = 1.0 / std::sqrt(double(dim));
    pt.P = -sigma.dot(pt.i.template cast<T>());
    pt.s = sigma + pt.P * pt.i.template cast<T>();
    if (dim == 2) pt.s[2] = T(0.0);  // sigma_33 is not part of the in-plane tensor
    pt.p = pt.P / std::sqrt(double(dim));
    pt.q2 = pt.s.squaredNorm() / 2.0;
    pt.eta2 = pt.q2 / (pt.p * pt.p);
    return pt;
  }

  /// cos of the direction angle and sin(angle)/|s|, for tan(angle) = 2 eta/(M^2 - eta^2),
  /// written without |s| so that it is smooth through isotropic states.
  void direction(const Point& pt, double m, T& cos_a, T& sin_over_s) const {
    using std::sqrt;
    const T a = m * m - pt.eta2;
    const T rho = sqrt(a * a + 4.0 * pt.eta2);
    cos_a = a / rho;
    // sin = 2 eta / rho and eta / |s| = 1/(sqrt2 p).
    sin_over_s = 2.0 / (rho * kSqrt2 * pt.p);
  }

  /// False (with `why`) outside the domain. On success `dsig` is the stress rate for the
  /// increment `deps`, `plastic` the plastic multiplier (0 in the elastic zone) and, if
  /// `m` is given (plain doubles only), the rate matrix: D or D_ep. Only vector
  /// operations on T, so that the dual-number substeps stay cheap.
  bool operator()(const Vec6T<T>& sigma, const Vec6T<T>& deps, Vec6T<T>& dsig, T& plastic,
                  std::string& why, Mat6* m = nullptr) const {
    using std::pow;
    const Point pt = measures(sigma);
    if (!(value_of(pt.p) > 0.0)) {
      why = "tensile or zero mean stress p = " + fmt(value_of(pt.p)) + " Pa (need p > 0)";
      return false;
    }
    const T q = safe_sqrt(pt.q2);
    const T x = (q / law.q0_) * pow(law.p0_ / pt.p, law.theta_h_);
    if (!(value_of(x) < 1.0)) {
      why = "at or past the plastic limit (h <= 0): q/p = " + fmt(value_of(q / pt.p)) +
            ", q/q0 (p0/p)^theta_h = " + fmt(value_of(x));
      return false;
    }
    const T h = law.h0_ * pow(1.0 - x, law.eta_h_);
    const T young = law.E0_ * pow(pt.p / law.p0_, law.ne_);
    const T bulk = young / (3.0 * (1.0 - 2.0 * law.nu_));
    const T shear = young / (2.0 * (1.0 + law.nu_));
    // D x = K tr(x) 1 + 2 G dev(x) = 2 G x + (K - 2G/3) tr(x) 1.
    const auto apply_d = [&](const Vec6T<T>& v) {
      Vec6T<T> r = (2.0 * shear) * v;
      const T lam_tr = (bulk - 2.0 * shear / 3.0) * (v[0] + v[1] + v[2]);
      for (int k = 0; k < 3; ++k) r[k] += lam_tr;
      return r;
    };

    T cphi, sphi, cpsi, spsi;
    direction(pt, law.My_, cphi, sphi);
    direction(pt, law.Mf_, cpsi, spsi);
    const Vec6T<T> ii = pt.i.template cast<T>();
    const Vec6T<T> phi_hat = -cphi * ii + sphi * pt.s;
    const Vec6T<T> psi_hat = -cpsi * ii + spsi * pt.s;

    const Vec6T<T> d_phi = apply_d(phi_hat);  // D phi = D^T phi (D symmetric)
    const T loading = d_phi.dot(deps);
    dsig = apply_d(deps);
    plastic = T(0.0);
    if constexpr (std::is_same_v<T, double>) {
      if (m) *m = isotropic_stiffness(bulk, shear);
    }
    if (value_of(loading) > 0.0) {
      const Vec6T<T> d_psi = apply_d(psi_hat);
      const T denom = 2.0 * h + phi_hat.dot(d_psi);
      if (!(value_of(denom) > 0.0)) {
        why = "2h + phi.D.psi <= 0: the strain-driven loading is not unique here";
        return false;
      }
      plastic = loading / denom;
      dsig -= plastic * d_psi;
      if constexpr (std::is_same_v<T, double>) {
        if (m) *m -= d_psi * d_phi.transpose() / denom;
      }
    }
    return true;
  }
};

Ep2z::Directions Ep2z::directions(const Vector& stress) const {
  const Rate<double> rate{*this, stress.size() == 4 ? 2 : 3};
  const auto pt = rate.measures(stress_voigt_to_mandel(stress));
  double cphi, sphi, cpsi, spsi;
  rate.direction(pt, My_, cphi, sphi);
  rate.direction(pt, Mf_, cpsi, spsi);
  const double q = std::sqrt(pt.q2);
  const double s_norm = std::sqrt(2.0 * pt.q2);
  return {pt.p, q, std::atan2(sphi * s_norm, cphi), std::atan2(spsi * s_norm, cpsi),
          pt.p > 0 ? plastic_modulus(pt.p, q) : 0.0};
}

UpdateResult Ep2z::update(const Vector& dstrain, double, Vector& stress, StateVector& statev,
                          Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 1);
  if (!check.ok) return check;
  const int ntens = int(dstrain.size());
  const int dim = ntens == 4 ? 2 : 3;
  const Vec6 sigma0 = stress_voigt_to_mandel(stress);
  const Vec6 deps = strain_voigt_to_mandel(dstrain);
  std::string why;

  // The first substep in plain arithmetic: it fixes the number of substeps and, for a
  // single substep, is the whole update with the tangent M = D or D_ep.
  const Rate<double> rate{*this, dim};
  Mat6 m0;
  Vec6 dsig0;
  double plastic0 = 0.0;
  if (!rate(sigma0, deps, dsig0, plastic0, why, &m0)) return update_failure(name(), why);
  const auto pt0 = rate.measures(sigma0);
  // Substeps: the elastic stress increment |D deps| / N at most 1% of P.
  const double young0 = E0_ * std::pow(pt0.p / p0_, ne_);
  const Mat6 d0 =
      isotropic_stiffness(young0 / (3.0 * (1.0 - 2.0 * nu_)), young0 / (2.0 * (1.0 + nu_)));
  const double ratio = (d0 * deps).norm() / (kMaxRelativeSubstep * pt0.P);
  // The increment bound of ep2z (docs/umat.md, Increment limits): |D deps| < 1000 P, i.e. at
  // most kMaxSubsteps substeps of 1 % of P. Beyond it, a smaller increment is asked for in
  // proportion (ratio is not finite only for a non-finite increment, caught above).
  if (!(ratio < double(kMaxSubsteps)))
    return update_failure(name(),
                          "the increment needs more than " + std::to_string(kMaxSubsteps) +
                              " substeps (elastic stress increment |D deps| = " +
                              fmt((d0 * deps).norm()) + " Pa at P = " + fmt(pt0.P) +
                              " Pa): asking for a smaller increment",
                          pnewdt_for_excess(ratio / double(kMaxSubsteps)));
  const int n = std::max(1, int(std::ceil(ratio)));

  Vec6 sigma;
  Mat6 tangent;
  double eps_p = statev[0];
  if (n == 1) {
    sigma = sigma0 + dsig0;
    tangent = m0;
    eps_p += plastic0;  // |deps^p| = multiplier, psi_hat is a unit tensor
  } else {
    // Forward Euler substeps in dual numbers; the first one's derivative is M(sigma0)/n.
    const Rate<Dual> rate_ad{*this, dim};
    const Vec6T<Dual> d = seed_increment(deps) / double(n);
    Vec6T<Dual> sig;
    for (int i = 0; i < 6; ++i) {
      sig[i].a = sigma0[i] + dsig0[i] / double(n);
      sig[i].v = m0.row(i).transpose() / double(n);
    }
    eps_p += plastic0 / double(n);
    Vec6T<Dual> dsig;
    Dual plastic;
    for (int k = 1; k < n; ++k) {
      if (!rate_ad(sig, d, dsig, plastic, why))
        return update_failure(name(), why + " (substep " + std::to_string(k + 1) + " of " +
                                          std::to_string(n) + ")");
      sig += dsig;
      eps_p += value_of(plastic);
    }
    split_duals(sig, sigma, tangent);
  }
  if (!sigma.allFinite() || !tangent.allFinite())
    return update_failure(name(), "non-finite stress or tangent");
  mandel_to_stress_voigt(sigma, ntens, stress);
  mandel_to_ddsdde(tangent, ntens, ddsdde);
  statev[0] = eps_p;
  return {};
}

}  // namespace soilprobe::constitutive

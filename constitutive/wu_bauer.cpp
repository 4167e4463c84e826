#include "constitutive/wu_bauer.hpp"

#include "constitutive/autodiff.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/tensor_algebra.hpp"

namespace soilprobe::constitutive {

std::vector<ParameterSpec> WuBauer::specs() {
  return {{"C1", "1", "linear stiffness constant (< 0 with tension-positive stress)", -106.5,
           -1e5, -1e-9},
          {"C2", "1", "linear coupling constant", -801.5, -1e5, 1e5},
          {"C3", "1", "nonlinear constant of T^2 |D|", -797.1, -1e5, 1e5},
          {"C4", "1", "nonlinear constant of T*^2 |D|", 1077.7, -1e5, 1e5}};
}

WuBauer::WuBauer(const std::vector<double>& props, RkSettings settings) : settings_(settings) {
  check_props("wu-bauer", specs(), props);
  c1_ = props[0];
  c2_ = props[1];
  c3_ = props[2];
  c4_ = props[3];
}

void WuBauer::initialize_state(const Vector&, StateVector& statev) const { statev.resize(0); }

template <class T>
bool WuBauer::rate(const Vec6T<T>& sigma, const Vec6T<T>& deps, const T& deps_norm,
                   Vec6T<T>& dsigma, std::string& why) const {
  const T tr = sigma[0] + sigma[1] + sigma[2];
  if (!hypoplastic_stress_admissible(sigma, value_of(tr), why)) return false;
  const Mat3T<T> t = mandel_to_tensor(sigma);
  const Vec6T<T> t2 = tensor_to_mandel(Mat3T<T>(t * t));
  // T*^2 = (T - tr/3 1)^2 = T^2 - (2 tr/3) T + (tr^2/9) 1: one matrix product, not two.
  Vec6T<T> tdev2 = t2 - (2.0 * tr / 3.0) * sigma;
  for (int i = 0; i < 3; ++i) tdev2[i] += tr * tr / 9.0;
  const T t_dot_d = sigma.dot(deps);  // tr(T D) in Mandel form
  dsigma = (c1_ * tr) * deps + (c2_ * t_dot_d / tr) * sigma +
           ((deps_norm / tr) * c3_) * t2 + ((deps_norm / tr) * c4_) * tdev2;
  return true;
}

namespace {
// The ODE of one increment for the integrators: plain values for step control, dual
// numbers for accepted stages, and the first stage in closed form,
//   k1 = L deps + N |deps|,  dk1/d deps = L + N (x) deps/|deps|,
// with L = C1 tr(T) I + C2 T (x) T / tr(T) and N = (C3 T^2 + C4 T*^2)/tr(T).
struct WuBauerOde {
  const WuBauer& law;
  const Vec6& deps;
  double norm;
  const Vec6T<Dual>& deps_dual;
  const Dual& norm_dual;
  bool value(const Vec6& y, Vec6& dy, std::string& why) const {
    return law.rate(y, deps, norm, dy, why);
  }
  bool dual(const Vec6T<Dual>& y, Vec6T<Dual>& dy, std::string& why) const {
    return law.rate(y, deps_dual, norm_dual, dy, why);
  }
  bool initial(const Vec6& y0, Vec6T<Dual>& k1, std::string& why) const {
    // L from the rate's linearity: columns L e_j = rate(e_j, |D| = 0); N = rate(0, 1).
    Mat6 l;
    Vec6 col, n;
    for (int j = 0; j < 6; ++j)
      if (!law.rate(y0, Vec6(Vec6::Unit(j)), 0.0, col, why)) return false;
      else l.col(j) = col;
    if (!law.rate(y0, Vec6(Vec6::Zero()), 1.0, n, why)) return false;
    const Vec6 value = l * deps + n * norm;
    const Mat6 jac = l + n * (deps / norm).transpose();
    for (int i = 0; i < 6; ++i) {
      k1[i].a = value[i];
      k1[i].v = jac.row(i).transpose();
    }
    return true;
  }
};
}  // namespace

UpdateResult WuBauer::update(const Vector& dstrain, double, Vector& stress, StateVector& statev,
                             Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 0);
  if (!check.ok) return check;
  const int ntens = int(dstrain.size());
  const Vec6 sigma0 = stress_voigt_to_mandel(stress);
  const Vec6 deps = strain_voigt_to_mandel(dstrain);
  std::string why;
  // A start stress outside the domain is bad input: no smaller increment repairs it.
  if (!hypoplastic_stress_admissible(sigma0, why))
    return update_failure(name(), "the stress on entry: " + why, kBadInputPnewdt);

  if (deps.squaredNorm() == 0.0) {
    // No increment: the stress stays; the tangent of the linear part L(T) is returned
    // (the |D| term has no derivative at D = 0).
    Vec6T<Dual> ds;
    if (!rate(constant_duals(sigma0), seed_increment(deps), constant_dual(0.0), ds, why))
      return update_failure(name(), why);
    Vec6 v;
    Mat6 l;
    split_duals(ds, v, l);
    mandel_to_ddsdde(l, ntens, ddsdde);
    return {};
  }

  if (UpdateResult size = check_strain_increment(name(), deps); !size.ok) return size;
  const Vec6T<Dual> d = seed_increment(deps);
  const Dual norm = safe_sqrt(Dual(d.dot(d)));
  Vec6T<Dual> y;
  RkStatistics stats;
  if (!integrate_bogacki_shampine_with_tangent<6>(WuBauerOde{*this, deps, deps.norm(), d, norm},
                                                  sigma0, y, settings_, stats, why))
    return update_failure(name(), why, kFailedIntegrationPnewdt);
  Vec6 sigma;
  Mat6 tangent;
  split_duals(y, sigma, tangent);
  if (!sigma.allFinite() || !tangent.allFinite())
    return update_failure(name(), "non-finite stress or tangent", kFailedIntegrationPnewdt);
  if (UpdateResult growth = check_stress_growth(name(), sigma0, sigma); !growth.ok) return growth;
  mandel_to_stress_voigt(sigma, ntens, stress);
  mandel_to_ddsdde(tangent, ntens, ddsdde);
  return {};
}

RkStatistics WuBauer::substeps(const Vector& dstrain, const Vector& stress) const {
  const Vec6 deps = strain_voigt_to_mandel(dstrain);
  const Vec6T<Dual> d = seed_increment(deps);
  const Dual norm = safe_sqrt(Dual(d.dot(d)));
  Vec6T<Dual> y;
  RkStatistics stats;
  std::string why;
  integrate_bogacki_shampine_with_tangent<6>(WuBauerOde{*this, deps, deps.norm(), d, norm},
                                             stress_voigt_to_mandel(stress), y, settings_, stats,
                                             why);
  return stats;
}

template bool WuBauer::rate<double>(const Vec6&, const Vec6&, const double&, Vec6&,
                                    std::string&) const;

}  // namespace soilprobe::constitutive

// `von-wolffersdorff` (CMNAME SP_VW): von Wolffersdorff's (1996) hypoplastic law for sand
// with the void ratio e, in the form of Herle & Gudehus (1999) / Niemunis (2003), for
// TENSION-POSITIVE stress T and strain increment D (small strain: the Jaumann rate is the
// material rate):
//
//   dT = f_b f_e / (T^ : T^) [ F^2 D + a^2 T^ (T^ : D) + f_d a F (T^ + T^*) |D| ]
//   de = (1 + e) tr D
//
//   T^ = T / tr T,  T^* = T^ - 1/3,  a = sqrt3 (3 - sin phi_c) / (2 sqrt2 sin phi_c),
//   tan psi = sqrt3 |T^*|,  cos 3theta = -sqrt6 tr(T^*^3) / (T^*:T^*)^(3/2),
//   F = sqrt(tan^2 psi / 8 + (2 - tan^2 psi)/(2 + sqrt2 tan psi cos 3theta)) - tan psi/(2 sqrt2),
//   e_i, e_c, e_d = e_i0, e_c0, e_d0 * exp(-(-tr T / h_s)^n)   (Bauer's compression law),
//   f_b = (h_s/n) (1 + e_i)/e_i (e_i0/e_c0)^beta (-tr T/h_s)^(1-n)
//         / [3 + a^2 - a sqrt3 ((e_i0 - e_d0)/(e_c0 - e_d0))^alpha],
//   f_e = (e_c/e)^beta,   f_d = ((e - e_d)/(e_c - e_d))^alpha   (0 for e <= e_d).
//
// Integration: adaptive Bogacki-Shampine 3(2) substepping of (T, e) (hypoplastic_
// integration.hpp), the tangent the exact derivative of the accepted stages (dual numbers).
// Outside the domain (tr T >= 0, a tensile principal stress, e <= 0 at a stage) the
// substep is cut; if that does not help the update fails with ok = false, pnewdt < 1 and a
// message. Never NaN. A start state outside the domain (STATEV(1) e <= 0 included) is bad
// input (pnewdt 0.25); an increment |D| > 0.05 or a stress growing more than tenfold in one
// update asks for a smaller increment (docs/umat.md, Increment limits).
//
// PROPS: phi_c [rad], h_s [Pa], n [1], e_d0, e_c0, e_i0 [1] (e_d0 < e_c0 < e_i0),
//        alpha [1], beta [1], e0 [1] (the initial void ratio that initialize_state puts in
//        STATEV; a host may overwrite STATEV(1) instead).
// STATEV: e (void ratio).
#pragma once

#include "constitutive/hypoplastic_integration.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

class VonWolffersdorff final : public Material {
 public:
  static std::vector<ParameterSpec> specs();
  explicit VonWolffersdorff(const std::vector<double>& props, RkSettings settings = {});

  std::string name() const override { return "von-wolffersdorff"; }
  std::vector<ParameterSpec> parameter_specs() const override { return specs(); }
  std::vector<double> props() const override { return props_; }
  std::vector<std::string> state_names() const override { return {"e"}; }
  void initialize_state(const Vector& stress, StateVector& statev) const override;
  UpdateResult update(const Vector& dstrain, double dtime, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override;
  std::unique_ptr<Material> clone() const override {
    return std::make_unique<VonWolffersdorff>(*this);
  }

  /// The rate of y = (T Mandel, e) along the increment D (of norm |D|); false outside the
  /// domain. T may be double or Dual.
  template <class T>
  bool rate(const Eigen::Matrix<T, 7, 1>& y, const Vec6T<T>& deps, const T& deps_norm,
            Eigen::Matrix<T, 7, 1>& dy, std::string& why) const;

  /// The state functions of the rate at y = (T Mandel, e): f_s = f_b f_e / (T^:T^), F, f_d,
  /// T^ and T^*; false outside the domain.
  template <class T>
  bool coefficients(const Eigen::Matrix<T, 7, 1>& y, T& fs, T& f, T& fd, Vec6T<T>& that,
                    Vec6T<T>& tstar, std::string& why) const;

  /// The characteristic void ratios e_i, e_c, e_d at a compression-positive mean stress p.
  void void_ratio_limits(double p, double& ei, double& ec, double& ed) const;

  /// Accepted and rejected substeps of one update (for tests and benchmarks).
  RkStatistics substeps(const Vector& dstrain, const Vector& stress, double e) const;

 private:
  std::vector<double> props_;
  double phi_c_, hs_, n_, ed0_, ec0_, ei0_, alpha_, beta_, e0_;
  double a_, fb_const_;
  RkSettings settings_;
};

}  // namespace soilprobe::constitutive

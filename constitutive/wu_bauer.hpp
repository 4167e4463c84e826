// `wu-bauer` (CMNAME SP_WU): the Kolymbas / Wu-Bauer four-constant hypoplastic law
// (Wu & Bauer 1994; Kolymbas 1991), written for TENSION-POSITIVE stress T (soil in
// compression has tr T < 0) and strain increment D:
//
//   dT = C1 tr(T) D + C2 tr(T D) T / tr(T) + (C3 T^2 + C4 T*^2) / tr(T) |D|,
//   T* = T - tr(T)/3 1,  |D| = sqrt(D : D).
//
// The first two terms are the linear part L(T) D, the last one N(T) |D|. With tr T < 0
// the signs of the constants are C1 < 0 (stiffness under compression), C2 < 0, C3 < 0,
// C4 > 0. The law is homogeneous of degree one in T (a barotropy-free sand) and has no
// state variables. The default constants (C1..C4 = -106.5, -801.5, -797.1, 1077.7) are
// the set commonly quoted for a medium-dense sand in the Wu-Bauer literature; the tests
// check that a triaxial compression with them hardens to a peak (docs/material-laws.md
// reports the peak friction angle).
//
// Integration: adaptive Bogacki-Shampine 3(2) substepping (hypoplastic_integration.hpp),
// the tangent the exact derivative of the accepted stages (dual numbers). A stress with
// tr T >= 0 or any tensile principal stress is outside the domain
// (hypoplastic_stress_admissible): on entry it is bad input (ok = false, pnewdt 0.25), at a
// stage it cuts the substep. An increment |D| > 0.05 or a stress growing more than tenfold
// in one update asks for a smaller increment (docs/umat.md, Increment limits).
//
// PROPS: C1, C2, C3, C4 [1].  STATEV: none.
#pragma once

#include "constitutive/hypoplastic_integration.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

class WuBauer final : public Material {
 public:
  static std::vector<ParameterSpec> specs();
  explicit WuBauer(const std::vector<double>& props, RkSettings settings = {});

  std::string name() const override { return "wu-bauer"; }
  std::vector<ParameterSpec> parameter_specs() const override { return specs(); }
  std::vector<double> props() const override { return {c1_, c2_, c3_, c4_}; }
  std::vector<std::string> state_names() const override { return {}; }
  void initialize_state(const Vector& stress, StateVector& statev) const override;
  UpdateResult update(const Vector& dstrain, double dtime, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override;
  std::unique_ptr<Material> clone() const override { return std::make_unique<WuBauer>(*this); }

  /// The rate dT for a Mandel stress and strain increment (T may be double or Dual);
  /// false when tr T >= 0.
  template <class T>
  bool rate(const Vec6T<T>& sigma, const Vec6T<T>& deps, const T& deps_norm, Vec6T<T>& dsigma,
            std::string& why) const;

  /// Statistics of the last integration are not kept (the object is immutable); this
  /// runs one update and reports the number of accepted and rejected substeps.
  RkStatistics substeps(const Vector& dstrain, const Vector& stress) const;

 private:
  double c1_, c2_, c3_, c4_;
  RkSettings settings_;
};

}  // namespace soilprobe::constitutive

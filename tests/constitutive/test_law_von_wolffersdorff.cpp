// von-wolffersdorff: properties that follow from the construction of the law and can be
// checked exactly: the void-ratio evolution, isotropic compression along e_i(p) (the factor
// f_b is built so that a sample at the maximum void ratio stays on Bauer's compression
// curve), the critical state (stationary stress and volume at e = e_c), and its domain.
#include <gtest/gtest.h>

#include "common/error.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/von_wolffersdorff.hpp"
#include "law_testing.hpp"

using namespace soilprobe;
using namespace soilprobe::constitutive;
using namespace soilprobe::constitutive::testing;

namespace {
VonWolffersdorff default_law() {
  return VonWolffersdorff(parse_props(find_material("von-wolffersdorff"), ""));
}
}  // namespace

TEST(VonWolffersdorff, VoidRatioFollowsTheVolumetricStrain) {
  const VonWolffersdorff law = default_law();
  const Point pt = make_point(law, voigt({-80e3, -130e3, -95e3, 12e3, -4e3, 6e3}));
  ASSERT_DOUBLE_EQ(pt.statev[0], 0.65);
  const Vector d = voigt({-1e-3, -2e-3, 5e-4, 1e-3, 0, 0});
  const Point end = step(law, pt, d);
  // de/dtau = (1 + e) tr(deps): 1 + e_end = (1 + e0) exp(tr deps).
  EXPECT_NEAR(end.statev[0], (1 + 0.65) * std::exp(-2.5e-3) - 1.0, 1e-9);
}

TEST(VonWolffersdorff, IsotropicCompressionAtMaximumVoidRatioFollowsBauersLaw) {
  const VonWolffersdorff law = default_law();
  double ei, ec, ed;
  const double p0 = 50e3;
  law.void_ratio_limits(p0, ei, ec, ed);
  Point pt = make_point(law, voigt({-p0, -p0, -p0, 0, 0, 0}));
  pt.statev[0] = ei;
  for (int i = 0; i < 400; ++i) {
    const double d = -2.5e-5;
    pt = step(law, pt, voigt({d, d, d, 0, 0, 0}));
  }
  const double p = -pt.stress.head(3).sum() / 3.0;
  ASSERT_GT(p, 2.0 * p0);  // really compressed
  law.void_ratio_limits(p, ei, ec, ed);
  EXPECT_NEAR(pt.statev[0], ei, 1e-6) << "p = " << p;
  EXPECT_NEAR(pt.stress[0], pt.stress[2], 1e-6 * p);  // stays isotropic
}

TEST(VonWolffersdorff, IsochoricShearApproachesTheCriticalState) {
  // Isochoric (undrained) shearing keeps e fixed, so the pressure must drift to the p at
  // which e = e_c(p), and the stress becomes stationary: the critical state.
  const VonWolffersdorff law = default_law();
  double ei, ec, ed;
  Point pt = make_point(law, voigt({-100e3, -100e3, -100e3, 0, 0, 0}));
  pt.statev[0] = 0.70;
  const Vector shear = voigt({1e-4, -1e-4, 0, 0, 0, 0});
  const double rate0 = (step(law, pt, shear).stress - pt.stress).norm() / pt.stress.norm();
  double gap_early = 0.0;
  for (int i = 0; i < 8000; ++i) {
    pt = step(law, pt, shear);
    if (i == 1000) {
      law.void_ratio_limits(-pt.stress.head(3).sum() / 3.0, ei, ec, ed);
      gap_early = std::abs(pt.statev[0] - ec);
    }
  }
  EXPECT_NEAR(pt.statev[0], 0.70, 1e-9);  // isochoric: e exactly constant
  const double rate = (step(law, pt, shear).stress - pt.stress).norm() / pt.stress.norm();
  law.void_ratio_limits(-pt.stress.head(3).sum() / 3.0, ei, ec, ed);
  const double gap = std::abs(pt.statev[0] - ec);
  std::cout << "isochoric shear: relative stress rate " << rate0 << " -> " << rate << " per step, |e - e_c(p)| "
            << gap_early << " -> " << gap << "\n";
  EXPECT_LT(rate, 0.05 * rate0);
  EXPECT_LT(gap, 0.5 * gap_early);
}

TEST(VonWolffersdorff, NegativeVoidRatioAndBadPropsAreClearErrors) {
  const VonWolffersdorff law = default_law();
  Point pt = make_point(law, voigt({-80e3, -130e3, -95e3, 12e3}));
  pt.statev[0] = -0.1;
  Matrix c;
  const Vector before = pt.stress;
  const UpdateResult r = law.update(voigt({1e-5, 0, 0, 0}), 1.0, pt.stress, pt.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("void ratio e = -0.1 <= 0"), std::string::npos) << r.message;
  // A bad state is bad input: a smaller increment, retried from the same STATEV,
  // cannot repair it, so it gets the bad-input PNEWDT like every other bad input.
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  EXPECT_EQ(pt.stress, before);
  EXPECT_EQ(pt.statev[0], -0.1);
  std::vector<double> props = law.props();
  std::swap(props[3], props[4]);  // e_d0 > e_c0
  EXPECT_THROW(VonWolffersdorff{props}, InputError);
  props = law.props();
  props[1] = -1.0;  // h_s < 0
  try {
    VonWolffersdorff bad(props);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("h_s"), std::string::npos) << e.what();
  }
}

TEST(VonWolffersdorff, DenserSandIsStifferAndStronger) {
  // Pycnotropy: at the same stress a lower void ratio gives a stiffer response.
  const VonWolffersdorff law = default_law();
  Point dense = make_point(law, voigt({-100e3, -100e3, -100e3, 0, 0, 0}));
  Point loose = dense;
  dense.statev[0] = 0.55;
  loose.statev[0] = 0.85;
  const Vector d = voigt({0, 0, -1e-5, 0, 0, 0});
  const double k_dense = -(step(law, dense, d).stress[2] - dense.stress[2]);
  const double k_loose = -(step(law, loose, d).stress[2] - loose.stress[2]);
  EXPECT_GT(k_dense, 1.2 * k_loose);
}

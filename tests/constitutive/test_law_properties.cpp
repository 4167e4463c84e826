// Properties every built-in law must have, checked on each law of the registry with its
// default PROPS: a zero increment changes nothing; time does not matter (rate independence);
// small increments respond positively homogeneously of degree one; the laws are isotropic
// (rotating stress and increment rotates the response); the tangent is the derivative of
// the update (central finite differences, NTENS 4 and 6, loading and unloading); bad
// arguments give ok = false with a message, never NaN.
#include <gtest/gtest.h>

#include "common/text.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/material_registry.hpp"
#include "law_testing.hpp"

using namespace soilprobe;
using namespace soilprobe::constitutive;
using namespace soilprobe::constitutive::testing;

namespace {

class EveryLaw : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Material> law() const {
    const MaterialInfo& info = find_material(GetParam());
    return info.make(parse_props(info, ""));
  }
  // A sand-like anisotropic compressive state around 100 kPa, well inside every law's
  // domain with the default parameters (q/p about 0.3).
  static Vector state6() { return voigt({-80e3, -130e3, -95e3, 12e3, -4e3, 6e3}); }
  static Vector state4() { return voigt({-80e3, -130e3, -95e3, 12e3}); }
  // Axial compression with lateral expansion and some shear: loading for the plastic laws.
  static Vector loading6(double a) { return a * voigt({0.3, -1.0, 0.25, 0.2, -0.1, 0.15}); }
  static Vector loading4(double a) { return a * voigt({0.4, -1.0, 0.0, 0.2}); }
};

std::vector<std::string> law_names() {
  std::vector<std::string> names;
  for (const auto& m : builtin_materials()) names.push_back(m.name);
  return names;
}

TEST_P(EveryLaw, ZeroIncrementLeavesStressAndStateUnchanged) {
  const auto m = law();
  for (const Vector& s : {state6(), state4()}) {
    const Point pt = make_point(*m, s);
    const Point end = step(*m, pt, Vector::Zero(s.size()));
    EXPECT_EQ(end.stress, pt.stress);
    EXPECT_EQ(end.statev, pt.statev);
  }
}

TEST_P(EveryLaw, TimeIncrementDoesNotMatter) {
  const auto m = law();
  const Point pt = make_point(*m, state6());
  const Point a = step(*m, pt, loading6(1e-4), nullptr, 1.0);
  const Point b = step(*m, pt, loading6(1e-4), nullptr, 1e-3);
  EXPECT_EQ(a.stress, b.stress);
  EXPECT_EQ(a.statev, b.statev);
}

TEST_P(EveryLaw, SmallIncrementsArePositivelyHomogeneousOfDegreeOne) {
  const auto m = law();
  const Point pt = make_point(*m, state6());
  for (const Vector& d : {loading6(1e-9), Vector(-loading6(1e-9))}) {
    const Vector ds1 = step(*m, pt, d).stress - pt.stress;
    const Vector ds2 = step(*m, pt, Vector(3.0 * d)).stress - pt.stress;
    // Exact for a rate law; the finite update deviates at second order, O(|deps|).
    EXPECT_LT((ds2 - 3.0 * ds1).norm(), 1e-5 * ds2.norm()) << ds1.transpose() << "\n"
                                                         << ds2.transpose();
  }
}

TEST_P(EveryLaw, RotatingStateAndIncrementRotatesTheResponse) {
  const auto m = law();
  const Eigen::Matrix3d r = some_rotation();
  const Point pt = make_point(*m, state6());
  const Point pt_rot = make_point(*m, rotate_stress(r, state6()));
  for (const Vector& d : {loading6(1e-4), Vector(-loading6(1e-4))}) {
    const Point end = step(*m, pt, d);
    const Point end_rot = step(*m, pt_rot, rotate_strain(r, d));
    EXPECT_LT((end_rot.stress - rotate_stress(r, end.stress)).norm(), 1e-9 * end.stress.norm());
    EXPECT_LT((end_rot.statev - end.statev).norm(), 1e-9 * (1.0 + end.statev.norm()));
  }
}

TEST_P(EveryLaw, TangentIsTheDerivativeOfTheUpdate) {
  const auto m = law();
  for (double a : {1e-4, -1e-4, 1e-3, -5e-4}) {
    SCOPED_TRACE("amplitude " + std::to_string(a));
    expect_consistent_tangent(*m, make_point(*m, state6()), loading6(a), 1e-8, 2e-5);
    expect_consistent_tangent(*m, make_point(*m, state4()), loading4(a), 1e-8, 2e-5);
  }
}

TEST_P(EveryLaw, BadArgumentsGiveAFailedUpdateNotNaN) {
  const auto m = law();
  Point pt = make_point(*m, state6());
  Matrix c;
  Vector nan_strain = loading6(1e-4);
  nan_strain[2] = std::nan("");
  const Vector before = pt.stress;
  // Bad input, whatever the culprit, is one rule: ok = false and pnewdt = kBadInputPnewdt
  // (issue 31: it was 1 for some, which the contract of update() does not allow).
  UpdateResult r = m->update(nan_strain, 1.0, pt.stress, pt.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  EXPECT_EQ(pt.stress, before);
  r = m->update(Vector::Zero(3), 1.0, pt.stress, pt.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  EXPECT_NE(r.message.find("NTENS"), std::string::npos) << r.message;
  r = m->update(Vector::Zero(4), 1.0, pt.stress, pt.statev, c);  // stress has 6
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  StateVector wrong = StateVector::Zero(pt.statev.size() + 1);
  r = m->update(loading6(1e-4), 1.0, pt.stress, wrong, c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  EXPECT_NE(r.message.find("NSTATV"), std::string::npos) << r.message;
  Vector nan_stress = pt.stress;
  nan_stress[1] = std::nan("");
  r = m->update(loading6(1e-4), 1.0, nan_stress, pt.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("nan"), std::string::npos) << r.message;
}

TEST_P(EveryLaw, PlaneStrainIsThe3dLawWithoutOutOfPlaneShear) {
  // NTENS = 4 is the 3D law restricted to zero 13 and 23 components; ep2z is the exception
  // by design (its plane-strain form is the paper's in-plane 2D law, see ep2z.hpp).
  if (GetParam() == "ep2z") GTEST_SKIP() << "ep2z uses the in-plane law for NTENS = 4";
  const auto m = law();
  const Vector s4 = state4(), d4 = loading4(1e-4);
  const Vector s6 = voigt({s4[0], s4[1], s4[2], s4[3], 0, 0});
  const Vector d6 = voigt({d4[0], d4[1], d4[2], d4[3], 0, 0});
  Matrix c4, c6;
  const Point e4 = step(*m, make_point(*m, s4), d4, &c4);
  const Point e6 = step(*m, make_point(*m, s6), d6, &c6);
  EXPECT_LT((e4.stress - e6.stress.head(4)).norm(), 1e-9 * e4.stress.norm());
  EXPECT_LT((c4 - c6.topLeftCorner(4, 4)).norm(), 1e-9 * c6.norm());
  EXPECT_LT(e6.stress.tail(2).norm(), 1e-9 * e4.stress.norm());
}

TEST_P(EveryLaw, CloneBehavesLikeTheOriginal) {
  const auto m = law();
  const auto c = m->clone();
  EXPECT_EQ(c->name(), m->name());
  EXPECT_EQ(c->props(), m->props());
  const Point pt = make_point(*m, state6());
  EXPECT_EQ(step(*m, pt, loading6(1e-4)).stress, step(*c, pt, loading6(1e-4)).stress);
}

// The number format of the messages (common/text.hpp, issue 31): six significant digits,
// where std::to_string gives six fixed decimals, and never "nan".
TEST(MessageNumber, SixSignificantDigitsAndNoNaN) {
  EXPECT_EQ(message_number(1e-9), "1e-09");
  EXPECT_EQ(std::to_string(1e-9), "0.000000");  // what the messages printed before
  EXPECT_EQ(message_number(-2.4e66), "-2.4e+66");
  EXPECT_EQ(message_number(0.52359877), "0.523599");
  EXPECT_EQ(message_number(160e3), "160000");
  EXPECT_EQ(message_number(-0.25), "-0.25");
  EXPECT_EQ(message_number(std::nan("")), "(not finite)");
  EXPECT_EQ(message_number(-std::nan("")), "(not finite)");
  EXPECT_EQ(message_number(HUGE_VAL), "(not finite)");
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryLaw, ::testing::ValuesIn(law_names()),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

}  // namespace

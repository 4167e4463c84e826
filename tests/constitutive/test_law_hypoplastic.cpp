// The hypoplastic laws (wu-bauer, von-wolffersdorff): compression hardens to a peak, the
// stress response envelope is one ellipse (converging to it as the amplitude goes to 0),
// superposition fails, the Runge-Kutta substepping converges, and the domain is guarded.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>

#include "constitutive/law_support.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/von_wolffersdorff.hpp"
#include "constitutive/wu_bauer.hpp"
#include "law_testing.hpp"

using namespace soilprobe;
using namespace soilprobe::constitutive;
using namespace soilprobe::constitutive::testing;

namespace {

class Hypoplastic : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Material> law() const {
    const MaterialInfo& info = find_material(GetParam());
    return info.make(parse_props(info, ""));
  }
};

struct TriaxialCurve {
  std::vector<double> axial_strain, q;  // q = sigma_a - sigma_l (compression positive)
  double peak_friction_deg = 0.0;
  bool peaked = false;
};

// Drained triaxial compression at constant lateral stress, strain-controlled axially
// (eps_33 shortening), from isotropic p0.
TriaxialCurve triaxial(const Material& m, double p0, double max_strain, double dstrain) {
  TriaxialCurve c;
  Point pt = make_point(m, voigt({-p0, -p0, -p0, 0, 0, 0}));
  double eps = 0.0, q_prev = 0.0;
  while (eps < max_strain) {
    Vector d = voigt({0.3 * dstrain, 0.3 * dstrain, -dstrain, 0, 0, 0});
    pt = mixed_step(m, pt, d, {0, 1}, Eigen::Vector2d::Zero());
    eps += dstrain;
    const double sa = -pt.stress[2], sl = -pt.stress[0];
    const double q = sa - sl;
    c.axial_strain.push_back(eps);
    c.q.push_back(q);
    // A peak: q falls (softening of a dense sand), or q stops rising (the limit state that a
    // law without void ratio approaches asymptotically: stiffness below 1e-3 of the initial).
    const std::size_t k = c.q.size();
    if (!c.peaked && k > 2 &&
        (q < q_prev || (q - q_prev) < 1e-3 * (c.q[1] - c.q[0]))) {
      c.peaked = true;
      c.peak_friction_deg = rad_to_deg(std::asin(std::max(q, q_prev) / (2.0 * sl + std::max(q, q_prev))));
      break;
    }
    q_prev = q;
  }
  return c;
}

/// `text` in lower case, to look for "nan" and "inf" whatever the spelling.
std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

/// The largest principal stress of a Voigt stress of 4 or 6 components.
double largest_principal(const Vector& stress) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(
      stress_voigt_to_tensor(stress, int(stress.size())), Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

/// The largest principal stress relative to the largest stress component (the states of a
/// relaxed hypoplastic law go down to 1e-160 Pa, whose squares underflow).
double relative_largest_principal(const Vector& stress) {
  const double m = stress.cwiseAbs().maxCoeff();
  return largest_principal(Vector(stress / m));
}

std::vector<std::string> hypoplastic_names() {
  std::vector<std::string> names;
  for (const auto& m : builtin_materials())
    if (m.name == "wu-bauer" || m.name == "von-wolffersdorff") names.push_back(m.name);
  return names;
}

}  // namespace

TEST_P(Hypoplastic, TriaxialCompressionHardensThenPeaks) {
  const auto m = law();
  const TriaxialCurve c = triaxial(*m, 100e3, 0.5, 5e-4);
  ASSERT_GT(c.q.size(), 10u);
  // Hardening: q grows, with a stiffness that falls.
  EXPECT_GT(c.q[1], c.q[0]);
  EXPECT_GT(c.q[0] - 0.0, c.q[20] - c.q[19]);
  EXPECT_TRUE(c.peaked) << "no peak within 50 % axial strain; last q = " << c.q.back();
  EXPECT_GT(c.peak_friction_deg, 25.0);
  EXPECT_LT(c.peak_friction_deg, 50.0);
  std::cout << GetParam() << ": peak friction angle " << c.peak_friction_deg
            << " deg (triaxial compression from 100 kPa)\n";
}

TEST_P(Hypoplastic, StressEnvelopeIsOneEllipse) {
  const auto m = law();
  const Point pt = make_point(*m, voigt({-0.55 * 160e3, -1.45 * 160e3, -1.0 * 160e3, 0}));
  double previous = 0.0;
  for (double amp : {1e-7, 1e-8, 1e-9}) {
    std::vector<Eigen::Vector2d> env;
    for (int k = 0; k < 36; ++k) {
      const double th = 2 * kPi * (k + 0.5) / 36;
      // Strain probe (de, dgamma) = amp (cos, sin): eps_xx = (gamma - e)/2, eps_yy = -(e + gamma)/2.
      const double de = amp * std::cos(th), dg = amp * std::sin(th);
      const Point end = step(*m, pt, voigt({(dg - de) / 2, -(de + dg) / 2, 0, 0}));
      Eigen::Matrix2d ds;
      ds << end.stress[0] - pt.stress[0], 0, 0, end.stress[1] - pt.stress[1];
      const PQ pq = biaxial_pq(ds);
      env.push_back({pq.p, pq.q});
    }
    const double r = conic_fit_residual(env);
    std::cout << GetParam() << ": amplitude " << amp << " ellipse residual " << r << "\n";
    // The rate law maps the strain circle to an ellipse exactly; the finite update departs
    // at second order, so the residual falls linearly with the amplitude.
    if (previous > 0.0) {
      EXPECT_LT(r, 0.2 * previous + 1e-9);
    }
    previous = r;
  }
  EXPECT_LT(previous, 1e-5);
}

TEST_P(Hypoplastic, StrainEnvelopeOfStressProbesIsNotExactlyAnEllipse) {
  // x = deps solves |L x + N |x|| = A: the radius |x| enters non-linearly, so the strain
  // envelope is not an affine image of the circle. Its conic residual does NOT vanish with
  // the amplitude (unlike the stress envelope's): it measures the law, not the step.
  const auto m = law();
  const Point pt = make_point(*m, voigt({-0.55 * 160e3, -1.45 * 160e3, -1.0 * 160e3, 0}));
  std::vector<double> residuals;
  for (double rel_amp : {1e-5, 1e-6}) {
    std::vector<Eigen::Vector2d> env;
    for (int k = 0; k < 36; ++k)
      env.push_back(probe_response(*m, pt, 2 * kPi * (k + 0.5) / 36, rel_amp * 160e3));
    residuals.push_back(conic_fit_residual(env));
  }
  std::cout << GetParam() << ": strain envelope conic residual " << residuals[0] << ", "
            << residuals[1] << " (amplitudes 1e-5 p, 1e-6 p)\n";
  EXPECT_GT(residuals[1], 0.3 * residuals[0]);  // does not converge to an ellipse
}

TEST_P(Hypoplastic, SuperpositionFails) {
  const auto m = law();
  const Point pt = make_point(*m, voigt({-80e3, -130e3, -95e3, 12e3, -4e3, 6e3}));
  const Vector a = voigt({1e-7, -3e-7, 0, 1e-7, 0, 0}), b = voigt({-2e-7, 1e-7, 1e-7, 0, 0, 1e-7});
  const auto ds = [&](const Vector& d) { return Vector(step(*m, pt, d).stress - pt.stress); };
  // N |deps| makes the response non-additive at first order, not only at second.
  EXPECT_GT((ds(a + b) - ds(a) - ds(b)).norm(), 0.05 * ds(a + b).norm());
}

TEST_P(Hypoplastic, SubsteppingConvergesToTheRateSolution) {
  const auto m = law();
  const Point pt = make_point(*m, voigt({-80e3, -130e3, -95e3, 12e3, -4e3, 6e3}));
  const Vector d = voigt({2e-3, -6e-3, 1e-3, 2e-3, 0, 1e-3});
  const Point one = step(*m, pt, d);
  Point many = pt;
  for (int i = 0; i < 200; ++i) many = step(*m, many, Vector(d / 200.0));
  // Both integrate the same ODE along the same straight strain path to rtol = 1e-6 per
  // substep: they agree to about that relative level of the stress change.
  EXPECT_LT((one.stress - many.stress).norm(), 1e-4 * (one.stress - pt.stress).norm());
  EXPECT_LT((one.statev - many.statev).norm(), 1e-6);
}

TEST_P(Hypoplastic, TensionIsAFailedUpdateWithSmallerStepRequest) {
  const auto m = law();
  Point pt = make_point(*m, voigt({-10e3, -10e3, -10e3, 0, 0, 0}));
  const Vector before = pt.stress;
  const StateVector sv_before = pt.statev;
  Matrix c;
  // A large extension: either the stress stays compressive (a law homogeneous in sigma
  // relaxes exponentially towards zero) or the update fails cleanly; never NaN.
  const UpdateResult r = m->update(voigt({0.05, 0.05, 0.05, 0, 0, 0}), 1.0, pt.stress, pt.statev, c);
  if (r.ok) {
    EXPECT_TRUE(pt.stress.allFinite());
    EXPECT_LT(pt.stress.head(3).sum(), 0.0);
  } else {
    EXPECT_LT(r.pnewdt, 1.0);
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(pt.stress, before);
    EXPECT_EQ(pt.statev, sv_before);
  }
  Matrix c2;
  pt.stress = before;
  pt.statev = sv_before;
  pt.stress = voigt({5e3, 20e3, -10e3, 0, 0, 0});  // tr > 0: tensile
  const UpdateResult r2 = m->update(voigt({1e-5, 0, 0, 0, 0, 0}), 1.0, pt.stress, pt.statev, c2);
  EXPECT_FALSE(r2.ok);
  EXPECT_LT(r2.pnewdt, 1.0);
  EXPECT_NE(r2.message.find("tensile"), std::string::npos) << r2.message;
}

// Issue 31: a circulating strain path (the strain direction turns by 9 degrees per
// increment, with a volumetric extension) drives the stress to near zero, where a
// Runge-Kutta stage overflowed and the failure message read "tr(sigma) = -nan Pa". Every
// update must either succeed with a finite stress inside the domain (no tensile principal
// stress) or fail with a message that names the state, without a NaN or an infinity in it.
TEST_P(Hypoplastic, CirculatingStrainPathNearZeroStressNamesTheStateNotNaN) {
  const auto m = law();
  int failures = 0, updates = 0;
  struct Path {
    double p0, a, vol;  // start pressure, deviatoric amplitude, volumetric extension / a
  };
  for (const Path path : {Path{1e3, 0.01, 0.5}, Path{1.0, 0.01, 0.5}, Path{1e3, 1e-3, 0.2},
                          Path{1.0, 1e-3, 0.2}}) {
    SCOPED_TRACE(::testing::Message() << "p0 " << path.p0 << ", amplitude " << path.a);
    Point pt = make_point(*m, voigt({-path.p0, -path.p0, -path.p0, 0, 0, 0}));
    const int failures_before = failures;
    for (int k = 0; k < 400 && failures - failures_before < 20; ++k) {
      const double th = 2 * kPi * k / 40.0, a = path.a, vol = path.vol * a;
      const Vector d = voigt({a * std::cos(th) + vol, a * std::cos(th + 2 * kPi / 3) + vol,
                              a * std::cos(th + 4 * kPi / 3) + vol, a * std::sin(th), 0, 0});
      const Point before = pt;
      Matrix c;
      const UpdateResult r = m->update(d, 1.0, pt.stress, pt.statev, c);
      ++updates;
      if (r.ok) {
        ASSERT_TRUE(pt.stress.allFinite()) << "increment " << k;
        ASSERT_TRUE(c.allFinite()) << "increment " << k;
        EXPECT_LE(relative_largest_principal(pt.stress), 1e-9) << "increment " << k;
        continue;
      }
      ++failures;
      EXPECT_LT(r.pnewdt, 1.0);
      EXPECT_EQ(pt.stress, before.stress);
      EXPECT_EQ(lower(r.message).find("nan"), std::string::npos) << r.message;
      EXPECT_EQ(lower(r.message).find("inf"), std::string::npos) << r.message;
    }
  }
  std::cout << GetParam() << ": circulating path, " << failures << " of " << updates
            << " updates refused\n";
}

// Issue 31: Wu-Bauer took a 50 % compressive strain increment and returned
// sigma_11 = -2.4e66 Pa with PNEWDT = 1. An increment beyond kMaxStrainIncrement is refused
// before integrating, with PNEWDT < 1 and a message; a host that cuts its increment by the
// PNEWDT it gets reaches an increment the law takes.
TEST_P(Hypoplastic, OversizedStrainIncrementAsksForASmallerOne) {
  const auto m = law();
  const Point pt = make_point(*m, voigt({-1e5, -1e5, -1e5, 0, 0, 0}));
  const Vector d = voigt({-0.5, 0, 0, 0, 0, 0});
  Point end = pt;
  Matrix c;
  UpdateResult r = m->update(d, 1.0, end.stress, end.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_LT(r.pnewdt, 1.0);
  EXPECT_GE(r.pnewdt, 0.1);
  EXPECT_NE(r.message.find("strain increment |deps| = 0.5"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("0.05"), std::string::npos) << r.message;
  EXPECT_EQ(end.stress, pt.stress);
  EXPECT_EQ(end.statev, pt.statev);
  // The host's answer: redo the increment PNEWDT times smaller until it is taken.
  double fraction = 1.0;
  int attempts = 1;
  while (!r.ok && attempts < 10) {
    fraction *= r.pnewdt;
    end = pt;
    r = m->update(Vector(fraction * d), 1.0, end.stress, end.statev, c);
    ++attempts;
  }
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LE(attempts, 6);
  EXPECT_LE(fraction * 0.5, kMaxStrainIncrement);
  EXPECT_TRUE(end.stress.allFinite());
  EXPECT_LE(end.stress.norm(), kMaxStressGrowth * pt.stress.norm());
}

// The result bound: an increment within kMaxStrainIncrement whose stress grows by more
// than kMaxStressGrowth (an isotropic compression: about exp(220 eps_v) for wu-bauer) asks
// for a smaller increment too.
TEST_P(Hypoplastic, StressGrowthBeyondTheBoundAsksForASmallerIncrement) {
  const auto m = law();
  const Point pt = make_point(*m, voigt({-1e5, -1e5, -1e5, 0, 0, 0}));
  const double d = -0.9 * kMaxStrainIncrement / std::sqrt(3.0);  // |deps| = 0.045
  Point end = pt;
  Matrix c;
  const UpdateResult r = m->update(voigt({d, d, d, 0, 0, 0}), 1.0, end.stress, end.statev, c);
  EXPECT_FALSE(r.ok);
  EXPECT_LT(r.pnewdt, 1.0);
  EXPECT_GE(r.pnewdt, 0.1);
  EXPECT_NE(r.message.find("the stress norm grows by a factor"), std::string::npos) << r.message;
  EXPECT_EQ(end.stress, pt.stress);
  EXPECT_EQ(end.statev, pt.statev);
  // A tenth of it is an ordinary increment.
  const Point small = step(*m, pt, voigt({0.1 * d, 0.1 * d, 0.1 * d, 0, 0, 0}));
  EXPECT_LT(small.stress.norm(), kMaxStressGrowth * pt.stress.norm());
}

// Issue 31: only tr(sigma) < 0 was checked, so a state with one tensile principal stress and
// a negative trace was integrated. It is outside the domain of the laws (their limit
// surfaces are friction cones inside the compressive octant; the public routines refuse
// it): bad input, kBadInputPnewdt, the state named, STRESS and STATEV untouched; also when
// the tension hides in shear components. A principal stress of exactly zero is allowed.
TEST_P(Hypoplastic, TensilePrincipalStressIsBadInputEvenWithNegativeTrace) {
  const auto m = law();
  const Eigen::Matrix3d rot = some_rotation();
  for (const Vector& s : {voigt({-1e5, -1e5, 2e4, 0, 0, 0}), voigt({-1e5, -1e5, 2e4, 0}),
                          rotate_stress(rot, voigt({-1e5, -1e5, 2e4, 0, 0, 0})),
                          voigt({-1e5, -1e5, 0, 1.2e5, 0, 0})}) {
    SCOPED_TRACE(::testing::Message() << s.transpose());
    ASSERT_LT(s.head(3).sum(), 0.0);
    ASSERT_GT(largest_principal(s), 0.0);
    Point pt = make_point(*m, s);
    const Point before = pt;
    Matrix c;
    const UpdateResult r =
        m->update(Vector(Vector::Constant(s.size(), -1e-5)), 1.0, pt.stress, pt.statev, c);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.pnewdt, kBadInputPnewdt);
    EXPECT_NE(r.message.find("tensile principal stress"), std::string::npos) << r.message;
    EXPECT_EQ(pt.stress, before.stress);
    EXPECT_EQ(pt.statev, before.statev);
  }
  // A zero principal stress (a free surface) in rotated axes: round-off must not refuse it.
  const Point zero = make_point(*m, rotate_stress(rot, voigt({-1e5, -5e4, 0, 0, 0, 0})));
  const Point end = step(*m, zero, voigt({-1e-5, -1e-5, -1e-5, 0, 0, 0}));
  EXPECT_LE(largest_principal(end.stress), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Laws, Hypoplastic, ::testing::ValuesIn(hypoplastic_names()),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

TEST(WuBauer, IsotropicCompressionStiffnessIsTheClosedForm) {
  // T = -p 1, D = -d 1: dT = [3 C1 p + C2 p - C3 p / sqrt3 - 0] d 1 per unit d (T* = 0).
  const WuBauer law({-106.5, -801.5, -797.1, 1077.7});
  const double p = 100e3, d = 1e-9;
  const Point pt = make_point(law, voigt({-p, -p, -p, 0, 0, 0}));
  const Point end = step(law, pt, voigt({-d, -d, -d, 0, 0, 0}));
  const double expected = (3 * -106.5 * p + -801.5 * p - -797.1 * p * std::sqrt(3.0) / 3.0) * d;
  EXPECT_NEAR(end.stress[0] - pt.stress[0], expected, 1e-6 * std::abs(expected));
}

// Issue 31: "Runge-Kutta substep below 0.000000 of the increment": std::to_string printed
// 1e-9 with six fixed decimals. Numbers in failure messages have six significant digits.
// rtol = 1e-300 makes every substep fail its error test, so the integration ends below
// min_step = 1e-9.
TEST(HypoplasticMessages, NumbersKeepTheirSignificantDigits) {
  const RkSettings impossible{1e-300, 5000, 1e-9};
  const WuBauer wu({-106.5, -801.5, -797.1, 1077.7}, impossible);
  const VonWolffersdorff vw(parse_props(find_material("von-wolffersdorff"), ""), impossible);
  for (const Material* m : {static_cast<const Material*>(&wu), static_cast<const Material*>(&vw)}) {
    SCOPED_TRACE(m->name());
    Point pt = make_point(*m, voigt({-80e3, -130e3, -95e3, 12e3, -4e3, 6e3}));
    Matrix c;
    const UpdateResult r = m->update(voigt({1e-4, -3e-4, 0, 1e-4, 0, 0}), 1.0, pt.stress, pt.statev, c);
    EXPECT_FALSE(r.ok);
    EXPECT_LT(r.pnewdt, 1.0);
    EXPECT_NE(r.message.find("substep below 1e-09 of the increment"), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("rtol = 1e-300"), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find("0.000000"), std::string::npos) << r.message;
  }
  // A state value in a message: the void ratio -1e-7 (std::to_string: "-0.000000").
  Point pt = make_point(vw, voigt({-80e3, -130e3, -95e3, 12e3}));
  pt.statev[0] = -1e-7;
  Matrix c;
  const UpdateResult r = vw.update(voigt({1e-5, 0, 0, 0}), 1.0, pt.stress, pt.statev, c);
  EXPECT_NE(r.message.find("e = -1e-07 <= 0"), std::string::npos) << r.message;
}

// The domain check itself (hypoplastic_integration.hpp), at every scale a relaxing law
// reaches: products of 1e-163 Pa underflow and 1 / 1e-310 overflows, neither may decide.
TEST(HypoplasticDomain, NoTensilePrincipalStressAtAnyScale) {
  std::string why;
  const Eigen::Matrix3d rot = some_rotation();
  const Vector admissible = rotate_stress(rot, voigt({-1.0, -2.0, 0.0, 0, 0, 0}));
  const Vector tensile = rotate_stress(rot, voigt({-1.0, -2.0, 0.01, 0, 0, 0}));
  for (double scale : {1e5, 1.0, 1e-163, 1e-310}) {
    SCOPED_TRACE(scale);
    EXPECT_TRUE(hypoplastic_stress_admissible(stress_voigt_to_mandel(Vector(scale * admissible)), why))
        << why;
    EXPECT_FALSE(hypoplastic_stress_admissible(stress_voigt_to_mandel(Vector(scale * tensile)), why));
    EXPECT_NE(why.find("a tensile principal stress"), std::string::npos) << why;
  }
  Vector nan_stress = admissible;
  nan_stress[4] = std::nan("");
  EXPECT_FALSE(hypoplastic_stress_admissible(stress_voigt_to_mandel(nan_stress), why));
  EXPECT_EQ(why, "the stress is not finite");
  EXPECT_FALSE(hypoplastic_stress_admissible(stress_voigt_to_mandel(voigt({1.0, -0.5, -0.5, 0, 0, 0})), why));
  EXPECT_NE(why.find("tr(sigma) = 0 Pa"), std::string::npos) << why;
}

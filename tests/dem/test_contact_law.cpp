// The contact law on overlaps whose answer is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact_law.hpp"
#include "dem/convex_overlap.hpp"
#include "dem_test_support.hpp"

using namespace soilprobe::dem;
using Eigen::Vector2d;

namespace {

struct Pair {
  PolygonShape a, b;
  Vector2d xa, xb;
  double phia = 0, phib = 0;
  ConvexOverlap overlap() const {
    std::vector<Vector2d> va(static_cast<std::size_t>(a.size())), vb(static_cast<std::size_t>(b.size()));
    place_vertices(a, xa, phia, va.data());
    place_vertices(b, xb, phib, vb.data());
    return convex_overlap(va.data(), a.size(), vb.data(), b.size());
  }
};

ContactBody body(const PolygonShape& s, const Vector2d& x, double rho) {
  ContactBody b;
  b.x = x;
  b.v = Vector2d::Zero();
  b.mass = rho * s.area;
  b.radius = s.equivalent_radius;
  return b;
}

}  // namespace

TEST(ContactLaw, NormalForceIsKnTimesAreaOverLc) {
  DemParameters p;
  const double h = p.ell, delta = 1e-3 * h;
  // Two unit squares side by side overlapping by delta: A = delta h, n = +x.
  Pair pr{test::rectangle(h, h), test::rectangle(h, h), {0, 0}, {h - delta, 0}};
  const ConvexOverlap ov = pr.overlap();
  ASSERT_NEAR(ov.area, delta * h, 1e-12 * h * h);
  ContactLaw law(p);
  double xi = 0;
  const ContactBody bi = body(pr.a, pr.xa, p.rho), bj = body(pr.b, pr.xb, p.rho);
  const ContactForce f = law.evaluate({ov.area, ov.centroid, ov.contact_line}, bi, bj, p.dt(), &xi);
  const double R = std::sqrt(h * h / 3.14159265358979323846);
  const double expected = p.k_n * delta * h / R;  // L_c = 2 R R / (R + R) = R
  EXPECT_NEAR(f.normal_elastic, expected, 1e-9 * expected);
  EXPECT_NEAR(f.force_on_j.x(), expected, 1e-9 * expected);  // pushes j away from i (+x)
  EXPECT_NEAR(f.force_on_j.y(), 0.0, 1e-9 * expected);
  // Applied at the overlap centroid on the x axis: no torque.
  EXPECT_NEAR(f.torque_on_i, 0.0, 1e-9 * expected * h);
  EXPECT_NEAR(f.torque_on_j, 0.0, 1e-9 * expected * h);
  EXPECT_FALSE(f.sliding);
}

TEST(ContactLaw, CharacteristicLengthIsTheHarmonicMeanOfTheRadii) {
  DemParameters p;
  ContactLaw law(p);
  ContactGeometry g{1e-9, {0, 0}, {0, 1e-3}};  // normal +x
  ContactBody bi, bj;
  bi.x = {-1e-3, 0};
  bj.x = {2e-3, 0};
  bi.v = bj.v = Vector2d::Zero();
  bi.mass = bj.mass = 1e-3;
  bi.radius = 1e-3;
  bj.radius = 3e-3;
  double xi = 0;
  const ContactForce f = law.evaluate(g, bi, bj, 1e-7, &xi);
  const double lc = 2 * 1e-3 * 3e-3 / 4e-3;
  EXPECT_NEAR(f.normal_elastic, p.k_n * 1e-9 / lc, 1e-12 * p.k_n * 1e-9 / lc);
}

TEST(ContactLaw, TangentialSpringSticksBelowAndSlidesAtTheCoulombLimit) {
  DemParameters p;
  p.alpha2 = 1e30;  // no tangential damping: isolate the spring
  ContactLaw law(p);
  const ContactGeometry g{1e-9, {0, 0}, {0, 1e-3}};  // n = (C_y, -C_x)/|C| = +x, t = +y
  ContactBody bi, bj;
  bi.x = {-5e-4, 0};
  bj.x = {5e-4, 0};
  bi.v = Vector2d::Zero();
  bi.mass = bj.mass = 2e-3;
  bi.radius = bj.radius = 5e-4;
  const double fn = p.k_n * 1e-9 / 5e-4;
  const double dt = 1e-7;
  // Slow tangential motion: the spring stretches by v dt and pushes back.
  bj.v = {0.0, 1e-3};
  double xi = 2e-10;
  ContactForce f = law.evaluate(g, bi, bj, dt, &xi);
  EXPECT_DOUBLE_EQ(xi, 2e-10 + 1e-3 * dt);
  EXPECT_DOUBLE_EQ(f.tangential_elastic, -p.k_t * xi);
  EXPECT_FALSE(f.sliding);
  EXPECT_LT(std::abs(f.tangential_elastic), p.mu * fn);
  EXPECT_NEAR(f.force_on_j.y(), -p.k_t * xi, 1e-12 * fn);
  // Fast motion: the trial force exceeds mu f_n; the force stays at the limit.
  bj.v = {0.0, 100.0};
  f = law.evaluate(g, bi, bj, dt, &xi);
  EXPECT_TRUE(f.sliding);
  EXPECT_DOUBLE_EQ(std::abs(f.tangential_elastic), p.mu * fn);
  EXPECT_LT(f.tangential_elastic, 0.0);  // opposes j's motion along +t
  EXPECT_NEAR(xi, p.mu * fn / p.k_t, 1e-15);
  // Reversal: the spring unloads elastically from the limit.
  bj.v = {0.0, -1e-3};
  f = law.evaluate(g, bi, bj, dt, &xi);
  EXPECT_FALSE(f.sliding);
  EXPECT_LT(std::abs(f.tangential_elastic), p.mu * fn);
}

TEST(ContactLaw, DampingUsesTheEffectiveMassAndTheRelativeVelocityOfTheContactPoints) {
  DemParameters p;
  p.mu = 1e3;  // keep the spring elastic
  ContactLaw law(p);
  const ContactGeometry g{1e-9, {0, 1e-4}, {0, 1e-3}};  // n = +x, t = +y, point (0, 1e-4)
  ContactBody bi, bj;
  bi.x = {-5e-4, 0};
  bj.x = {5e-4, 0};
  bi.mass = 1e-3;
  bj.mass = 3e-3;
  bi.radius = bj.radius = 5e-4;
  bi.v = {0.2, 0.0};
  bj.v = {-0.1, 0.05};
  bi.omega = 100.0;   // material point of i at (0, 1e-4): w x l = (-w l_y, w l_x)
  bj.omega = -40.0;
  const Vector2d li = g.centroid - bi.x, lj = g.centroid - bj.x;
  const Vector2d vi = bi.v + Vector2d(-bi.omega * li.y(), bi.omega * li.x());
  const Vector2d vj = bj.v + Vector2d(-bj.omega * lj.y(), bj.omega * lj.x());
  const Vector2d v = vj - vi;
  const double m = 1e-3 * 3e-3 / 4e-3;
  const double dt = 1e-8;
  double xi = 0.0;
  const ContactForce f = law.evaluate(g, bi, bj, dt, &xi);
  const double fn = p.k_n * 1e-9 / 5e-4;
  const double ft = -p.k_t * v.y() * dt;
  EXPECT_NEAR(f.force_on_j.x(), fn - m * p.gamma_n() * v.x(), 1e-9 * fn);
  EXPECT_NEAR(f.force_on_j.y(), ft - m * p.gamma_t() * v.y(), 1e-9 * fn);
  // Torques about each centroid from the same force at the same point.
  EXPECT_NEAR(f.torque_on_j, lj.x() * f.force_on_j.y() - lj.y() * f.force_on_j.x(), 1e-18);
  EXPECT_NEAR(f.torque_on_i, -(li.x() * f.force_on_j.y() - li.y() * f.force_on_j.x()), 1e-18);
}

TEST(ContactLaw, AFixedSupportHasInfiniteMass) {
  DemParameters p;
  ContactLaw law(p);
  const ContactGeometry g{1e-9, {0, 0}, {0, 1e-3}};
  ContactBody bi, bj;
  bi.x = {-5e-4, 0};
  bj.x = {5e-4, 0};
  bi.mass = std::numeric_limits<double>::infinity();
  bj.mass = 2e-3;
  bi.radius = bj.radius = 5e-4;
  bi.v = Vector2d::Zero();
  bj.v = {-0.1, 0.0};
  double xi = 0;
  const ContactForce f = law.evaluate(g, bi, bj, 1e-8, &xi);
  const double fn = p.k_n * 1e-9 / 5e-4;
  EXPECT_NEAR(f.force_on_j.x(), fn + 2e-3 * p.gamma_n() * 0.1, 1e-9 * fn);
  EXPECT_TRUE(f.force_on_j.allFinite());
}

TEST(ContactLaw, NoOverlapMeansNoForceAndTheSpringIsForgotten) {
  DemParameters p;
  ContactLaw law(p);
  ContactBody bi, bj;
  bi.x = {0, 0};
  bj.x = {1, 0};
  bi.v = bj.v = Vector2d::Zero();
  bi.mass = bj.mass = 1;
  bi.radius = bj.radius = 1;
  double xi = 0.3;
  const ContactForce f = law.evaluate({0.0, {0, 0}, {0, 0}}, bi, bj, 1e-7, &xi);
  EXPECT_EQ(f.force_on_j, Vector2d::Zero());
  EXPECT_EQ(xi, 0.0);
}

// What the DEM's observers recompute of a contact after its step (Simulation::contacts):
// ContactLaw::elastic_part from the geometry, the spring evaluate() left and its sliding
// flag gives the bits of evaluate()'s normal, elastic forces and flag, sticking or sliding,
// whatever the tangential velocity's sign, with friction and without.
TEST(ContactLaw, TheElasticPartIsRecomputedToTheBitFromTheSpringItLeft) {
  DemParameters p;
  const double h = p.ell;
  int sliding = 0, sticking = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double delta = (1e-4 + 1e-3 * (trial % 17) / 17.0) * h;
    const double phi = 0.37 * trial;
    Pair pr{test::rectangle(h, h), test::rectangle(h, 0.7 * h), {0, 0},
            {(h - delta) * std::cos(phi), (h - delta) * std::sin(phi)}, 0.0, phi};
    const ConvexOverlap ov = pr.overlap();
    ASSERT_GT(ov.area, 0.0);
    ContactLaw law(p);
    if (trial % 5 == 0) law.mu = 0.0;
    ContactBody bi = body(pr.a, pr.xa, p.rho), bj = body(pr.b, pr.xb, p.rho);
    // Tangential speeds from tiny to far beyond the Coulomb limit over one step.
    bj.v = Vector2d(std::sin(1.3 * trial), std::cos(2.1 * trial)) * std::pow(10.0, -6.0 + 5.0 * (trial % 7) / 6.0);
    bj.omega = 0.1 * std::sin(trial);
    double xi = trial % 3 == 0 ? 0.0 : 1e-7 * h * std::sin(0.7 * trial);
    const ContactGeometry g{ov.area, ov.centroid, ov.contact_line};
    const ContactForce f = law.evaluate(g, bi, bj, p.dt(), &xi);
    const ContactForce e = law.elastic_part(g, law.pair_constants(bi, bj), xi, f.sliding);
    ASSERT_EQ(e.normal, f.normal) << trial;
    ASSERT_EQ(e.normal_elastic, f.normal_elastic) << trial;
    ASSERT_EQ(e.tangential_elastic, f.tangential_elastic) << trial;
    ASSERT_EQ(std::signbit(e.tangential_elastic), std::signbit(f.tangential_elastic)) << trial;
    ASSERT_EQ(e.sliding, f.sliding) << trial;
    (f.sliding ? sliding : sticking) += 1;
  }
  EXPECT_GT(sliding, 300);
  EXPECT_GT(sticking, 300);
  // No area: nothing, as evaluate() gives.
  const ContactForce none = ContactLaw(p).elastic_part({0.0, Vector2d::Zero(), Vector2d(1, 0)}, {}, 0.0, false);
  EXPECT_EQ(none.normal_elastic, 0.0);
  EXPECT_EQ(none.normal, Vector2d::Zero());
}

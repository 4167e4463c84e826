// An isolated pair of polygons (no walls, no gravity): Newton's third law at the contact,
// conservation of linear and angular momentum, and the energy drift of an undamped
// collision as the time step shrinks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.hpp"
#include "dem/simulation.hpp"
#include "dem_test_support.hpp"

using namespace soilprobe::dem;
using Eigen::Vector2d;

namespace {

struct Momenta {
  Vector2d linear;
  double angular;  // about the origin
  double kinetic;
};

Momenta momenta(const Simulation& s) {
  Momenta m{Vector2d::Zero(), 0.0, 0.0};
  for (int k = 0; k < s.size(); ++k) {
    const Vector2d v = s.velocity(k), x = s.position(k);
    m.linear += s.mass(k) * v;
    m.angular += s.mass(k) * (x.x() * v.y() - x.y() * v.x()) + s.inertia(k) * s.angular_velocity(k);
    m.kinetic += 0.5 * (s.mass(k) * v.squaredNorm() + s.inertia(k) * std::pow(s.angular_velocity(k), 2));
  }
  return m;
}

// Sets a particle's velocity in the Gear state (through the saved-state interface).
Simulation with_velocities(Simulation sim, const std::vector<Vector2d>& v, const std::vector<double>& w) {
  SimulationState st = sim.state();
  for (std::size_t k = 0; k < v.size(); ++k) {
    st.particles.set(3 * k, st.particles.position(3 * k), v[k].x(), 0);
    st.particles.set(3 * k + 1, st.particles.position(3 * k + 1), v[k].y(), 0);
    st.particles.set(3 * k + 2, st.particles.position(3 * k + 2), w[k], 0);
  }
  return Simulation(st);
}

}  // namespace

namespace {
// Relative change of the angular momentum over an oblique collision at a given dt.
double oblique_collision(double dt_ratio);
}  // namespace

TEST(PairDynamics, AngularMomentumErrorShrinksWithTheTimeStep) {
  // The paper's alpha1 = 0.1 with these shapes allows dt/t_s <= 0.0049 (see
  // Simulation::largest_stable_dt_ratio).
  const double e1 = oblique_collision(0.004), e2 = oblique_collision(0.002);
  std::printf("[ measured ] pair collision |dL|/L: %.3g at dt/t_s = 0.004, %.3g at 0.002\n", e1, e2);
  EXPECT_LT(e2, 0.5 * e1);
}

TEST(PairDynamics, ObliqueCollisionConservesMomentaAndObeysNewtonsThirdLaw) {
  EXPECT_LT(oblique_collision(0.004), 1e-6);
}

namespace {
double oblique_collision(double dt_ratio) {
  DemParameters p;  // paper defaults: damping, friction
  p.dt_ratio = dt_ratio;
  const double l = p.ell;
  std::vector<PolygonShape> shapes = {test::regular_polygon(6, 0.6 * l, 0.1),
                                      test::regular_polygon(5, 0.55 * l, 0.7)};
  Simulation sim0(p, shapes, {{-0.7 * l, 0.0}, {0.7 * l, 0.1 * l}}, {0.0, 0.3},
                  {-10 * l, -10 * l}, {10 * l, 10 * l});
  sim0.disable_walls();
  const double v0 = 0.02 * l / p.t_s();
  Simulation sim = with_velocities(sim0, {{v0, 0.0}, {-v0, -0.1 * v0}}, {0.3 * v0 / l, -0.2 * v0 / l});
  const Momenta before = momenta(sim);
  int contact_steps = 0;
  double max_force = 0;
  const int n_steps = static_cast<int>(std::lround(40.0 / dt_ratio));  // 40 t_s
  for (int s = 0; s < n_steps; ++s) {
    sim.step();
    if (sim.contact_count() > 0) {
      ++contact_steps;
      // Newton's third law, bit for bit: the two net forces are exact negatives.
      EXPECT_EQ(sim.net_force(0).x(), -sim.net_force(1).x());
      EXPECT_EQ(sim.net_force(0).y(), -sim.net_force(1).y());
      max_force = std::max(max_force, sim.contacts().front().force_on_j.norm());
    }
  }
  EXPECT_GT(contact_steps, 10) << "the polygons never collided";
  const Momenta after = momenta(sim);
  const double p_scale = sim.mass(0) * v0;
  std::printf("[ measured ] pair collision: |dP|/P = %.3g, |dL|/L = %.3g, KE after/before = %.3f\n",
              (after.linear - before.linear).norm() / p_scale,
              std::abs(after.angular - before.angular) / (p_scale * l),
              after.kinetic / before.kinetic);
  // Linear momentum: exact up to rounding (the forces cancel bit for bit and the Gear
  // corrector is linear). Angular momentum: torques are evaluated at the predicted
  // configuration, so it is conserved up to the integrator's truncation error.
  EXPECT_LT((after.linear - before.linear).norm(), 1e-12 * p_scale);
  // Damping and friction dissipate: the kinetic energy drops.
  EXPECT_LT(after.kinetic, before.kinetic);
  return std::abs(after.angular - before.angular) / (p_scale * l);
}
}  // namespace

namespace {

// Two equal squares in a head-on, frictionless, undamped collision (a 1D problem in
// which the force k_n A / L_c derives from a potential): relative energy change.
double undamped_collision_energy_error(double dt_ratio, int* steps_in_contact) {
  DemParameters p;
  p.alpha1 = p.alpha2 = p.alpha3 = 1e30;  // no damping
  p.mu = 0.0;
  p.dt_ratio = dt_ratio;
  const double h = p.ell;
  std::vector<PolygonShape> shapes = {test::rectangle(h, h), test::rectangle(h, h)};
  Simulation sim0(p, shapes, {{-0.52 * h, 0.0}, {0.52 * h, 0.0}}, {0.0, 0.0},
                  {-10 * h, -10 * h}, {10 * h, 10 * h});
  sim0.disable_walls();
  // Impact speed for a peak overlap of ~1 % of h.
  const double R = shapes[0].equivalent_radius, m = p.rho * h * h;
  const double k_eff = p.k_n * h / R;
  const double v0 = 0.5 * 0.01 * h * std::sqrt(k_eff / (0.5 * m));
  Simulation sim = with_velocities(sim0, {{v0, 0}, {-v0, 0}}, {0, 0});
  const double e0 = momenta(sim).kinetic;
  // Until well after separation: approach 0.04 h at 2 v0, contact ~pi sqrt(m/2k), fly away.
  const double t_end = 3 * (0.04 * h / (2 * v0)) + 3.2 * std::sqrt(0.5 * m / k_eff) * 2;
  *steps_in_contact = 0;
  while (sim.time() < t_end) {
    sim.step();
    *steps_in_contact += sim.contact_count();
  }
  EXPECT_EQ(sim.contact_count(), 0) << "still in contact at the end";
  return std::abs(momenta(sim).kinetic - e0) / e0;
}

}  // namespace

TEST(PairDynamics, UndampedCollisionEnergyErrorIsSmallAndShrinksWithDt) {
  std::vector<double> errs;
  for (double r : {0.1, 0.05, 0.025}) {
    int in_contact = 0;
    errs.push_back(undamped_collision_energy_error(r, &in_contact));
    std::printf("[ measured ] undamped head-on collision, dt/t_s = %.3f: |dE|/E = %.3g (%d steps in contact)\n",
                r, errs.back(), in_contact);
    EXPECT_GT(in_contact, 5);
  }
  EXPECT_LT(errs[0], 0.05);
  EXPECT_LT(errs[1], errs[0]);
  EXPECT_LT(errs[2], errs[1]);
  EXPECT_LT(errs[2], 1e-3);
}

// The damping of a contact at a corner: the contact point of two squares meeting corner
// first moves with the rotation too, so v_n relaxes at up to (1 + kappa) gamma_n, kappa =
// m r_b^2 / I = 3 for a square. The Simulation refuses a time step beyond the Gear limit
// for that rate, and below it a grazing, tilted, face-on impact at the paper's damping
// (alpha1 = 0.1, alpha2 = 0.5) dissipates: the pair leaves slower than it came (at
// dt/t_s = 0.01, 2.4 times beyond the limit, it left at 5.6 times the impact speed).
TEST(PairDynamics, CornerContactDampingIsStableAtTheLargestAllowedStep) {
  DemParameters p;  // the paper's alpha1 = 0.1, alpha2 = 0.5, mu = 0.25
  p.mu = 0.0;
  const double l = p.ell;
  const std::vector<PolygonShape> shapes = {test::rectangle(0.8 * l, 0.8 * l),
                                            test::rectangle(0.8 * l, 0.8 * l)};
  const std::vector<Vector2d> at = {{-0.4 * l - 1e-4 * l, 0.0}, {0.4 * l + 1e-4 * l, 0.0}};
  const Vector2d lo(-10 * l, -10 * l), hi(10 * l, 10 * l);

  p.dt_ratio = 0.01;
  try {
    Simulation rejected(p, shapes, at, {0.0, 0.01}, lo, hi);
    FAIL() << "dt/t_s = 0.01 with alpha1 = 0.1 and squares must be refused";
  } catch (const soilprobe::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dt_ratio"), std::string::npos) << what;
    EXPECT_NE(what.find("kappa"), std::string::npos) << what;
  }

  p.dt_ratio = 1e-3;
  Simulation probe(p, shapes, at, {0.0, 0.01}, lo, hi);
  EXPECT_NEAR(probe.rotational_damping_factor(), 3.0, 1e-12);  // m (a^2/2) / (m a^2/6)
  const double limit = probe.largest_stable_dt_ratio();
  EXPECT_NEAR(limit, 0.169 * 0.1 / 4.0, 1e-12);

  for (const double fraction : {0.95, 0.5}) {
    p.dt_ratio = fraction * limit;
    Simulation sim0(p, shapes, at, {0.0, 0.01}, lo, hi);
    sim0.disable_walls();
    const double v0 = 1e-3 * l / p.t_s();  // the grazing impact of the bug report
    Simulation sim = with_velocities(sim0, {{v0, 0.0}, {-v0, 0.0}}, {0.0, 0.0});
    const double e_in = momenta(sim).kinetic;
    bool touched = false;
    const double t_end = sim.time() + 40.0 * p.t_s();
    while (sim.time() < t_end) {
      sim.step();
      touched = touched || sim.contact_count() > 0;
      ASSERT_LE(momenta(sim).kinetic, e_in * (1.0 + 1e-9)) << "energy gain at t = " << sim.time();
    }
    EXPECT_TRUE(touched);
    std::printf("[ measured ] corner damping at dt = %.2f x limit: kinetic energy out/in = %.3g\n",
                fraction, momenta(sim).kinetic / e_in);
  }
}

// A square dropped on a fixed support under a body acceleration bounces: its contact forms
// and breaks several times while the pair stays a broad-phase candidate. Whenever it is
// apart, nothing of the contact may linger (the pair loop leaves a slot of a pair that stays
// apart untouched, so the slot must have been cleared when the pair separated): the net force
// is exactly m g, the torque exactly 0, no contact is reported. The run has the bits of the
// same run without topology certificates, through every new contact.
TEST(PairDynamics, ABouncingContactLeavesNothingBehindWhenItOpens) {
  DemParameters p;
  p.alpha1 = p.alpha2 = 1e30;  // undamped contacts: the square keeps bouncing
  const double l = p.ell;
  const std::vector<PolygonShape> shapes = {test::rectangle(0.8 * l, 0.8 * l),
                                            test::rectangle(4.0 * l, 0.8 * l)};
  // The square's lower edge 0.01 l above the support's upper edge.
  Simulation sim(p, shapes, {{0.1 * l, 0.81 * l}, {0.0, 0.0}}, {0.02, 0.0}, {-10 * l, -10 * l},
                 {10 * l, 10 * l});
  sim.disable_walls();
  sim.set_fixed(1, true);
  const Vector2d g(0.0, -0.05 * l / (p.t_s() * p.t_s()));
  sim.set_body_acceleration(g);
  sim = with_velocities(sim, {{0.0, -0.02 * l / p.t_s()}, {0.0, 0.0}}, {0.0, 0.0});
  Simulation reference = sim;
  reference.set_topology_certificates(false);
  int openings = 0, steps_apart = 0;
  bool was_touching = false;
  for (int step = 0; step < 40000 && openings < 3; ++step) {
    sim.step();
    reference.step();
    const bool touching = sim.contact_count() > 0;
    if (was_touching && !touching) ++openings;
    was_touching = touching;
    if (touching) continue;
    ++steps_apart;
    ASSERT_TRUE(sim.contacts().empty());
    ASSERT_EQ(sim.net_force(0).x(), sim.mass(0) * g.x()) << "step " << step;
    ASSERT_EQ(sim.net_force(0).y(), sim.mass(0) * g.y()) << "step " << step;
    ASSERT_EQ(sim.net_force(0).z(), 0.0) << "step " << step;
  }
  EXPECT_GE(openings, 2) << "the square must bounce";
  EXPECT_GT(steps_apart, 100);
  EXPECT_GT(sim.certified_evaluations(), 0);
  // In flight the pair is apart on its certificate, which must lapse before every landing.
  EXPECT_GT(sim.certified_separations(), steps_apart / 2);
  EXPECT_EQ(reference.certified_separations(), 0);
  EXPECT_EQ(sim.position(0), reference.position(0));
  EXPECT_EQ(sim.velocity(0), reference.velocity(0));
  EXPECT_EQ(sim.angle(0), reference.angle(0));
}

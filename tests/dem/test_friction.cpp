// Friction: a block on a fixed support under a tilted uniform gravity sticks when
// tan(theta) < mu and slides when tan(theta) > mu. With the paper's tangential damping the
// sliding block reaches the terminal speed v = g (sin(theta) - mu cos(theta)) / gamma_t,
// which is known exactly (force balance along the support in steady sliding).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/simulation.hpp"
#include "dem_test_support.hpp"

using namespace soilprobe::dem;
using Eigen::Vector2d;

namespace {

struct Slide {
  double velocity;  // tangential speed of the block at the end [m/s]
  double expected;  // terminal speed for sliding [m/s]
};

Slide block_on_incline(double tan_theta) {
  DemParameters p;  // mu = 0.25, alpha2 = 0.5
  const double l = p.ell;
  std::vector<PolygonShape> shapes = {test::rectangle(40 * l, l), test::rectangle(2 * l, 0.5 * l)};
  // The block rests on the support with a small initial overlap.
  const double y_block = 0.5 * l + 0.25 * l - 1e-9;
  Simulation sim(p, shapes, {{0, 0}, {0, y_block}}, {0, 0}, {-50 * l, -50 * l}, {50 * l, 50 * l});
  sim.disable_walls();
  sim.set_fixed(0, true);
  const double theta = std::atan(tan_theta), g = 100.0;
  sim.set_body_acceleration({g * std::sin(theta), -g * std::cos(theta)});
  // The overdamped spring transient decays as exp(-t / 6 t_s); the block's rocking (a slow,
  // lightly damped rotation under the friction torque) takes longer: at 80 t_s the block
  // still moves at 1.3 % of the sliding speed, at 320 t_s at 1e-8 of it.
  sim.advance_to(320 * p.t_s());
  EXPECT_EQ(sim.contact_count(), 1);
  const double expected = g * (std::sin(theta) - p.mu * std::cos(theta)) / p.gamma_t();
  return {sim.velocity(1).x(), expected};
}

}  // namespace

TEST(Friction, ABlockSticksBelowTanThetaEqualsMu) {
  const Slide s = block_on_incline(0.2);
  const Slide ref = block_on_incline(0.3);
  std::printf("[ measured ] incline tan 0.2: v = %.3g m/s (sliding reference %.3g m/s)\n", s.velocity,
              ref.expected);
  // It sticks: no creep. Measured 1.6e-13 m/s against the sliding 9.7e-6 m/s at 320 t_s
  // (and 1e-18 m/s at 640 t_s): the 1.3 % once seen at 80 t_s was the rocking transient.
  EXPECT_LT(std::abs(s.velocity), 1e-6 * ref.expected);
}

TEST(Friction, ABlockSlidesAboveTanThetaEqualsMuAtTheTerminalSpeed) {
  const Slide s = block_on_incline(0.3);
  std::printf("[ measured ] incline tan 0.3: v = %.4g m/s, analytic %.4g m/s\n", s.velocity, s.expected);
  EXPECT_GT(s.velocity, 0.0);
  EXPECT_NEAR(s.velocity, s.expected, 0.03 * s.expected);
}

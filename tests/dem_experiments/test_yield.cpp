// The yield-probing program on a real packing: reload curves go through the stresses the
// program prescribes and respond in the physical sense (isotropic reloading compacts,
// shear reloading shears positively).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/biaxial_summary.hpp"
#include "common/conventions.hpp"
#include "dem/stair_test.hpp"
#include "dem/yield_probe.hpp"
#include "packing_fixture.hpp"

using namespace soilprobe::dem;
using soilprobe::kPi;
namespace fs = std::filesystem;
namespace loading = soilprobe::loading;

namespace {

// Short ramps (t0 = 100 t_s) and a moderate criterion (kinetic 1e-5, unbalanced 1e-4,
// wall 1e-4 of stresses that change by 4 % per step): these tests check the programs'
// mechanics, not the last digit of a strain increment.
LoadingSettings short_loading() {
  LoadingSettings s;
  s.alpha4 = 100;
  s.relaxation = experiment_equilibrium();
  s.relaxation.kinetic_ratio = 1e-5;
  s.relaxation.unbalanced_ratio = 1e-4;
  s.relaxation.wall_stress_tolerance = 1e-4;
  s.relaxation.max_time_ratio = 1e4;
  return s;
}

}  // namespace

TEST(YieldProbe, ReloadCurvesFollowTheirDirection) {
  // Tatsuoka's procedure from the isotropic 160 kPa (q = 0) unloaded by 0.05 p along
  // theta = 225 deg (a sheared start relaxes for minutes; the mechanics tested is the same).
  Simulation unloaded = test::small_isotropic_packing();
  loading::YieldProbing prog;
  prog.yield_point = demanded_stress_point(unloaded);
  prog.unload_Pa = 0.05 * prog.yield_point.p_Pa;
  prog.reload_length_Pa = 0.05 * prog.yield_point.p_Pa;
  ramp_and_relax(unloaded, prog.unloaded_point(), short_loading(), "test unloading");
  YieldSettings settings;
  settings.loading = short_loading();
  settings.increments = 4;
  const loading::StressPoint u = prog.unloaded_point();

  const ReloadResult iso = run_reload(unloaded, prog, 0.0, settings);           // dp > 0
  const ReloadResult shear = run_reload(unloaded, prog, 0.5 * kPi, settings);   // dq > 0
  for (const ReloadResult* c : {&iso, &shear}) {
    std::printf("[ measured ] reload %.0f deg:", c->theta_deg);
    for (const auto& r : c->rows) std::printf(" (%.0f Pa: %.3e, %.3e)", r.reload_Pa, r.de, r.dgamma);
    std::printf("\n");
    ASSERT_TRUE(c->complete) << c->stopped_by;
    ASSERT_EQ(c->rows.size(), 5u);
    EXPECT_NEAR(c->reached_Pa(), prog.reload_length_Pa, 1e-9 * prog.reload_length_Pa);
    for (std::size_t k = 0; k < c->rows.size(); ++k)
      EXPECT_NEAR(c->rows[k].reload_Pa, prog.reload_length_Pa * static_cast<double>(k) / 4, 1e-6);
  }
  EXPECT_NEAR(iso.rows.back().p_Pa, u.p_Pa + prog.reload_length_Pa, 1e-6 * u.p_Pa);
  EXPECT_NEAR(iso.rows.back().q_Pa, u.q_Pa, 1e-6 * u.p_Pa);
  EXPECT_NEAR(shear.rows.back().q_Pa, u.q_Pa + prog.reload_length_Pa, 1e-6 * u.p_Pa);
  // Isotropic reloading compacts monotonically; shear reloading shears positively.
  for (std::size_t k = 1; k < iso.rows.size(); ++k) EXPECT_GT(iso.rows[k].de, iso.rows[k - 1].de);
  for (std::size_t k = 1; k < shear.rows.size(); ++k)
    EXPECT_GT(shear.rows[k].dgamma, shear.rows[k - 1].dgamma);
  // The yield point detection of the point driver runs on the DEM curve (the JSON round
  // trip of the campaign keeps it).
  const ReloadResult back = ReloadResult::from_json(shear.to_json());
  ASSERT_EQ(back.rows.size(), shear.rows.size());
  EXPECT_EQ(back.rows.back().dgamma, shear.rows.back().dgamma);
  const soilprobe::YieldPointEstimate y = back.yield_point(2.0);
  EXPECT_EQ(y.found, shear.yield_point(2.0).found);
}

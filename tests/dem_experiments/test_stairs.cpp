// The stair (superposition) program on a real packing: the paths go through the stresses
// the program prescribes, respond in the physical sense (isotropic compression compacts,
// shear loading shears positively), end at about the same strain whatever the step, and
// run as a resumable campaign. 3 min of CPU with the engine's current time step (label
// dem-slow): steps of 0.05 p are needed, smaller ones are noise on an 8 x 8 packing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "calibration/superposition.hpp"
#include "common/biaxial_summary.hpp"
#include "common/error.hpp"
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

soilprobe::calibration::StrainPath strain_path(const StairPathResult& r) {
  soilprobe::calibration::StrainPath p;
  for (const auto& row : r.rows) {
    p.e.push_back(row.e);
    p.gamma.push_back(row.gamma);
  }
  return p;
}

}  // namespace

TEST(StairTest, PathsFollowTheProgramAndTheCampaignResumes) {
  const Simulation& start = test::small_isotropic_packing();
  loading::StairPath prog;
  prog.from = demanded_stress_point(start);
  std::printf("[ fixture  ] axis modes %d %d, demanded %.6g %.6g, walls %.6g %.6g, t = %.6g\n",
              static_cast<int>(start.axis_control(Axis::X).mode), static_cast<int>(start.axis_control(Axis::Y).mode),
              start.demanded_stress(Axis::X), start.demanded_stress(Axis::Y), start.wall_stress(Axis::X),
              start.wall_stress(Axis::Y), start.time());
  ASSERT_NEAR(prog.from.q_Pa, 0.0, 1.0);
  prog.extent_Pa = 0.1 * prog.from.p_Pa;
  prog.steps_Pa = {prog.extent_Pa, 0.5 * prog.extent_Pa};
  StairSettings settings;
  settings.loading = short_loading();
  settings.reference_increments = 2;

  const fs::path dir = fs::temp_directory_path() / "soilprobe_test_stairs";
  fs::remove_all(dir);
  const Campaign campaign(dir, "test-stairs");
  CampaignOptions o;
  o.workers = 2;
  CampaignReport rep;
  const auto paths = run_stairs(start, prog, settings, campaign, o, &rep);
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(rep.computed, 3);
  const StairPathResult& ref = paths[0];
  ASSERT_EQ(ref.rows.size(), 3u);
  ASSERT_EQ(paths[1].rows.size(), 3u);  // one stair: start, isotropic, shear
  ASSERT_EQ(paths[2].rows.size(), 5u);  // two stairs
  EXPECT_EQ(paths[2].stairs, 2);
  EXPECT_DOUBLE_EQ(paths[2].step_Pa, 0.5 * prog.extent_Pa);
  const double p0 = prog.from.p_Pa, ds = paths[2].step_Pa;
  // The prescribed stresses: isotropic (dp = ds), then pure shear (dq = ds), twice.
  EXPECT_NEAR(paths[2].rows[1].p_Pa, p0 + ds, 1e-6 * p0);
  EXPECT_NEAR(paths[2].rows[1].q_Pa, 0.0, 1e-6 * p0);
  EXPECT_NEAR(paths[2].rows[2].q_Pa, ds, 1e-6 * p0);
  EXPECT_NEAR(paths[2].rows[4].p_Pa, p0 + prog.extent_Pa, 1e-6 * p0);
  EXPECT_NEAR(paths[2].rows[4].q_Pa, prog.extent_Pa, 1e-6 * p0);
  for (const auto& p : paths) {
    std::printf("[ measured ] step %.0f Pa:", p.step_Pa);
    for (const auto& r : p.rows) std::printf(" (%.3e, %.3e)", r.e, r.gamma);
    std::printf("  %ld ramp + %ld relaxation steps\n", p.cost.ramp_steps, p.cost.relax_steps);
  }
  // Physics: an isotropic step compacts; a shear step shears positively (axial compression
  // larger: gamma = eps_xx - eps_yy > 0), and much more than the isotropic step does.
  for (const StairPathResult* p : {&paths[1], &paths[2]}) {
    EXPECT_GT(p->rows[1].e, 0.0);
    const double dg_shear = p->rows[2].gamma - p->rows[1].gamma;
    EXPECT_GT(dg_shear, 0.0);
    EXPECT_GT(dg_shear, 2.0 * std::abs(p->rows[1].gamma));
  }
  for (std::size_t k = 1; k < ref.rows.size(); ++k) EXPECT_GT(ref.rows[k].gamma, ref.rows[k - 1].gamma);
  // The same end stress by every route: the end strains agree to a fraction of the strain
  // travelled (the paper's superposition holds approximately; Delta_eps measures it).
  const double g_end = ref.rows.back().gamma;
  for (const StairPathResult* p : {&paths[1], &paths[2]})
    EXPECT_NEAR(p->rows.back().gamma, g_end, 0.25 * std::abs(g_end));
  const double d1 = soilprobe::calibration::max_strain_deviation(strain_path(paths[1]), strain_path(ref));
  const double d2 = soilprobe::calibration::max_strain_deviation(strain_path(paths[2]), strain_path(ref));
  std::printf("[ measured ] Delta_eps: step %.0f Pa %.3e, step %.0f Pa %.3e\n", paths[1].step_Pa, d1,
              paths[2].step_Pa, d2);
  EXPECT_TRUE(std::isfinite(d1) && d1 >= 0.0);
  EXPECT_TRUE(std::isfinite(d2) && d2 >= 0.0);

  // A rerun reuses every path and returns the same numbers.
  CampaignReport again;
  const auto reused = run_stairs(start, prog, settings, campaign, o, &again);
  EXPECT_EQ(again.reused, 3);
  EXPECT_EQ(again.computed, 0);
  ASSERT_EQ(reused.size(), 3u);
  EXPECT_EQ(reused[2].rows.back().gamma, paths[2].rows.back().gamma);

  // The paths are named by their stairs count, not their place in the list: the steps in
  // another order (or a list extended by a new step) reuse what is there.
  loading::StairPath reordered = prog;
  reordered.steps_Pa = {0.5 * prog.extent_Pa, prog.extent_Pa};
  CampaignReport swapped;
  const auto by_name = run_stairs(start, reordered, settings, campaign, o, &swapped);
  EXPECT_EQ(swapped.reused, 3);
  EXPECT_EQ(swapped.computed, 0);
  ASSERT_EQ(by_name.size(), 3u);
  EXPECT_EQ(by_name[1].stairs, 2);
  EXPECT_EQ(by_name[1].rows.back().gamma, paths[2].rows.back().gamma);
  EXPECT_EQ(by_name[2].rows.back().gamma, paths[1].rows.back().gamma);
  // Two steps that walk the same stairs are one path given twice: refused.
  loading::StairPath twice = prog;
  twice.steps_Pa = {prog.extent_Pa, 0.9 * prog.extent_Pa};
  EXPECT_THROW(run_stairs(start, twice, settings, campaign, o, nullptr), soilprobe::InputError);
}


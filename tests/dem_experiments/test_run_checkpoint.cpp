// Checkpoints of long DEM runs (dem/run_checkpoint.hpp): a stair path, a yield reload, a
// biaxial test, the approach to a stress state and the sample preparation killed after
// their n-th checkpoint (a test throws from the checkpoint's
// after_save hook: the files on disk are those a SIGKILL after that save would leave) and
// run again give the bits of the uninterrupted run; a checkpoint of other inputs, or one
// whose state does not match it, is not resumed; a stored result removes its checkpoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/conventions.hpp"
#include "dem/biaxial_test.hpp"
#include "dem/campaign.hpp"
#include "dem/experiment_state.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/state_file.hpp"
#include "dem/stair_test.hpp"
#include "dem/yield_probe.hpp"
#include "packing_fixture.hpp"
#include "tests/dem/dem_test_support.hpp"

using namespace soilprobe::dem;
using soilprobe::dem::test::same_bytes;
namespace fs = std::filesystem;
namespace loading = soilprobe::loading;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("soilprobe_test_checkpoint_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Quick ramps and a loose criterion: these tests compare bits of two runs of the same
// program, not the physics of its points.
LoadingSettings quick_loading() {
  LoadingSettings s;
  s.alpha4 = 50;
  s.relaxation.kinetic_ratio = 1e-3;
  s.relaxation.unbalanced_ratio = 5e-2;
  s.relaxation.wall_stress_tolerance = 1e-2;
  s.relaxation.max_time_ratio = 500;
  s.require_equilibrium = false;
  return s;
}

struct Killed : std::runtime_error {
  Killed() : std::runtime_error("killed after a checkpoint") {}
};

// A checkpoint that "dies" right after its `n`-th save (every point is saved).
RunCheckpoint dying_checkpoint(const fs::path& stem, int n) {
  RunCheckpoint cp(stem, "inputs-1", 0.0);
  cp.after_save = [n](int saves) {
    if (saves == n) throw Killed();
  };
  return cp;
}

void expect_same_stair_rows(const StairPathResult& a, const StairPathResult& b) {
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    EXPECT_EQ(a.rows[k].p_Pa, b.rows[k].p_Pa) << k;
    EXPECT_EQ(a.rows[k].q_Pa, b.rows[k].q_Pa) << k;
    EXPECT_EQ(a.rows[k].e, b.rows[k].e) << k;          // the same bits, not "close"
    EXPECT_EQ(a.rows[k].gamma, b.rows[k].gamma) << k;
  }
  EXPECT_EQ(a.cost.ramp_steps, b.cost.ramp_steps);
  EXPECT_EQ(a.cost.relax_steps, b.cost.relax_steps);
}

}  // namespace

TEST(RunCheckpoint, AKilledStairPathResumesToTheBitsOfAnUninterruptedOne) {
  const Simulation& start = test::small_isotropic_packing();
  loading::StairPath prog;
  prog.from = demanded_stress_point(start);
  prog.extent_Pa = 0.04 * prog.from.p_Pa;
  prog.steps_Pa = {0.02 * prog.from.p_Pa};
  StairSettings settings;
  settings.loading = quick_loading();
  const double step = prog.steps_Pa[0];

  const StairPathResult whole = run_stair_path(start, prog, step, settings);
  ASSERT_EQ(whole.rows.size(), 5u);  // start + 2 stairs of 2 half steps

  const fs::path dir = fresh_dir("stairs");
  RunCheckpoint dying = dying_checkpoint(dir / "stairs_0002", 2);
  EXPECT_THROW(run_stair_path(start, prog, step, settings, &dying), Killed);
  ASSERT_TRUE(fs::exists(dying.state_file()));
  ASSERT_TRUE(fs::exists(dying.progress_file()));

  RunCheckpoint again(dir / "stairs_0002", "inputs-1", 0.0);
  const StairPathResult resumed = run_stair_path(start, prog, step, settings, &again);
  EXPECT_EQ(again.saves(), 1);  // it saved after point 3 only: points 1 and 2 were not walked again
  expect_same_stair_rows(whole, resumed);

  // A checkpoint of other inputs (another fingerprint) is not resumed: the path starts over
  // and still gives the same bits.
  RunCheckpoint other(dir / "stairs_0002", "inputs-2", 0.0);
  const StairPathResult fresh = run_stair_path(start, prog, step, settings, &other);
  EXPECT_EQ(other.saves(), 3);
  expect_same_stair_rows(whole, fresh);
}

TEST(RunCheckpoint, AStateThatDoesNotMatchItsCheckpointIsNotResumed) {
  const Simulation& start = test::small_isotropic_packing();
  const fs::path dir = fresh_dir("mismatch");
  RunCheckpoint cp(dir / "run", "inputs-1", 0.0);
  EXPECT_FALSE(cp.load());  // nothing saved yet
  cp.save(start, nlohmann::json{{"point", 1}});
  auto loaded = cp.load();
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->progress.at("point"), 1);
  EXPECT_EQ(Simulation(loaded->state).time(), start.time());

  // Killed between the two writes: a newer state beside an older progress file.
  Simulation later = start;
  later.advance(3);
  const std::string old_progress = soilprobe::read_file(cp.progress_file());
  cp.save(later, nlohmann::json{{"point", 2}});
  soilprobe::write_file_atomic(cp.progress_file(), old_progress);
  EXPECT_FALSE(cp.load());
  // A damaged progress file: not resumed either.
  soilprobe::write_file_atomic(cp.progress_file(), "{\"fingerprint\": \"inputs-1\", \"state");
  EXPECT_FALSE(cp.load());
  cp.remove();
  EXPECT_FALSE(fs::exists(cp.state_file()));
  EXPECT_FALSE(fs::exists(cp.progress_file()));
}

TEST(RunCheckpoint, AKilledReloadResumesToTheBitsOfAnUninterruptedOne) {
  const Simulation& unloaded = test::small_isotropic_packing();
  loading::YieldProbing prog;
  prog.yield_point = demanded_stress_point(unloaded);
  prog.unload_Pa = 0.05 * prog.yield_point.p_Pa;
  prog.reload_length_Pa = 0.04 * prog.yield_point.p_Pa;
  YieldSettings settings;
  settings.loading = quick_loading();
  settings.increments = 3;
  const double theta = 0.25 * soilprobe::kPi;

  const ReloadResult whole = run_reload(unloaded, prog, theta, settings);
  ASSERT_EQ(whole.rows.size(), 4u);
  const fs::path dir = fresh_dir("reload");
  RunCheckpoint dying = dying_checkpoint(dir / "reload_000", 1);
  EXPECT_THROW(run_reload(unloaded, prog, theta, settings, &dying), Killed);
  RunCheckpoint again(dir / "reload_000", "inputs-1", 0.0);
  const ReloadResult resumed = run_reload(unloaded, prog, theta, settings, &again);
  EXPECT_EQ(again.saves(), 1);  // after point 2 (point 3 is the last: no save)
  ASSERT_EQ(resumed.rows.size(), whole.rows.size());
  for (std::size_t k = 0; k < whole.rows.size(); ++k) {
    EXPECT_EQ(resumed.rows[k].reload_Pa, whole.rows[k].reload_Pa) << k;
    EXPECT_EQ(resumed.rows[k].de, whole.rows[k].de) << k;
    EXPECT_EQ(resumed.rows[k].dgamma, whole.rows[k].dgamma) << k;
  }
  EXPECT_EQ(resumed.cost.relax_steps, whole.cost.relax_steps);
}

TEST(RunCheckpoint, AKilledBiaxialTestResumesToTheBitsOfAnUninterruptedOne) {
  loading::BiaxialCompression prog;
  prog.lateral_Pa = demanded_stress_point(test::small_isotropic_packing()).p_Pa;
  prog.axial_strain = 2e-3;
  prog.increments = 6;
  BiaxialSettings settings;
  settings.approach = quick_loading();
  settings.strain_rate_per_ts = 1e-4;

  Simulation a = test::small_isotropic_packing();
  const soilprobe::CsvTable whole = run_biaxial(a, prog, settings);
  ASSERT_EQ(whole.rows(), 7u);

  const fs::path dir = fresh_dir("biaxial");
  Simulation b = test::small_isotropic_packing();
  RunCheckpoint dying = dying_checkpoint(dir / "biaxial", 3);
  EXPECT_THROW(run_biaxial(b, prog, settings, {}, &dying), Killed);
  Simulation c = test::small_isotropic_packing();  // the job starts again from its input
  RunCheckpoint again(dir / "biaxial", "inputs-1", 0.0);
  const soilprobe::CsvTable resumed = run_biaxial(c, prog, settings, {}, &again);
  EXPECT_EQ(again.saves(), 2);  // after rows 4 and 5: rows 1-3 were not computed again
  ASSERT_EQ(resumed.rows(), whole.rows());
  ASSERT_EQ(resumed.columns(), whole.columns());
  for (std::size_t r = 0; r < whole.rows(); ++r)
    for (std::size_t k = 0; k < whole.columns().size(); ++k)
      EXPECT_EQ(resumed.at(r, k), whole.at(r, k)) << "row " << r << " column " << whole.columns()[k];
  EXPECT_EQ(c.time(), a.time());
  EXPECT_EQ(c.step_count(), a.step_count());
}

// The approach of a biaxial test to its isotropic start (here: from p0 to 1.2 p0, a ramp and
// a relaxation checked every 2 t_s) keeps a checkpoint of its own: a test killed during the
// approach continues it and ends in the bits of an uninterrupted test.
TEST(RunCheckpoint, ABiaxialTestKilledInItsApproachResumesToTheBitsOfAnUninterruptedOne) {
  loading::BiaxialCompression prog;
  prog.lateral_Pa = 1.2 * demanded_stress_point(test::small_isotropic_packing()).p_Pa;
  prog.axial_strain = 1e-3;
  prog.increments = 4;
  BiaxialSettings settings;
  settings.approach = quick_loading();
  settings.approach.relaxation.kinetic_ratio = 3e-5;
  settings.approach.relaxation.check_interval_ratio = 2.0;
  settings.approach.relaxation.max_time_ratio = 100.0;
  settings.strain_rate_per_ts = 1e-4;

  Simulation a = test::small_isotropic_packing();
  const fs::path dir = fresh_dir("biaxial_approach");
  RunCheckpoint counting(dir / "count_approach", "inputs-1", 0.0);
  const soilprobe::CsvTable whole = run_biaxial(a, prog, settings, {}, nullptr, &counting);
  ASSERT_GE(counting.saves(), 2) << "the approach saved too few checkpoints to be killed in it";

  Simulation b = test::small_isotropic_packing();
  RunCheckpoint main_dying(dir / "biaxial", "inputs-1", 0.0);
  RunCheckpoint approach_dying = dying_checkpoint(dir / "biaxial_approach", 1);
  EXPECT_THROW(run_biaxial(b, prog, settings, {}, &main_dying, &approach_dying), Killed);
  ASSERT_TRUE(fs::exists(approach_dying.state_file()));
  EXPECT_FALSE(fs::exists(main_dying.state_file()));  // killed before the axial loading

  Simulation c = test::small_isotropic_packing();  // the job starts again from its input
  RunCheckpoint main_again(dir / "biaxial", "inputs-1", 0.0);
  RunCheckpoint approach_again(dir / "biaxial_approach", "inputs-1", 0.0);
  const soilprobe::CsvTable resumed = run_biaxial(c, prog, settings, {}, &main_again, &approach_again);
  EXPECT_EQ(approach_again.saves(), counting.saves() - 1);  // the first save was not made again
  ASSERT_EQ(resumed.rows(), whole.rows());
  for (std::size_t r = 0; r < whole.rows(); ++r)
    for (std::size_t k = 0; k < whole.columns().size(); ++k)
      EXPECT_EQ(resumed.at(r, k), whole.at(r, k)) << "row " << r << " column " << whole.columns()[k];
  EXPECT_TRUE(same_bytes(serialize_state(c.state()), serialize_state(a.state())));
}

TEST(RunCheckpoint, ACampaignRemovesARunsCheckpointWhenItStoresTheRun) {
  const fs::path dir = fresh_dir("campaign");
  const Campaign campaign(dir, "fp");
  RunCheckpoint cp = campaign.checkpoint("stairs_0040", 0.0);
  cp.save(test::small_isotropic_packing(), nlohmann::json{{"point", 7}});
  ASSERT_TRUE(campaign.checkpoint("stairs_0040").load());  // the campaign's fingerprint
  EXPECT_FALSE(RunCheckpoint(dir / "stairs_0040", "other").load());
  std::vector<CampaignRun> runs{{"stairs_0040", [] { return nlohmann::json{{"done", true}}; }}};
  CampaignOptions o;
  const auto results = campaign.run(runs, o);
  ASSERT_TRUE(results[0]);
  EXPECT_FALSE(fs::exists(cp.state_file()));
  EXPECT_FALSE(fs::exists(cp.progress_file()));
}

TEST(RunCheckpoint, AnApproachKilledInEitherLegResumesToTheBitsOfAnUninterruptedOne) {
  // Two legs (isotropic to sigma_l = p - q, then at constant sigma_l to q), each a ramp and a
  // relaxation checked every 2 t_s and saved at every check.
  const Simulation& start = test::small_isotropic_packing();
  const loading::StressPoint p0 = demanded_stress_point(start);
  const loading::StressPoint target{p0.p_Pa, 0.1 * p0.p_Pa};
  LoadingSettings settings = quick_loading();
  settings.relaxation.kinetic_ratio = 3e-5;
  settings.relaxation.check_interval_ratio = 2.0;
  settings.relaxation.max_time_ratio = 100.0;

  const fs::path dir = fresh_dir("approach");
  std::vector<int> leg_of_save;
  RunCheckpoint counting(dir / "count", "inputs-1", 0.0);
  counting.after_save = [&](int) {
    const auto j = nlohmann::json::parse(soilprobe::read_file(counting.progress_file()));
    leg_of_save.push_back(j.at("progress").at("leg"));
  };
  Simulation whole = start;
  const LoadingRecord whole_rec = bring_to_stress(whole, target, settings, {}, &counting);
  const std::string whole_bits = serialize_state(whole.state());
  ASSERT_GE(leg_of_save.size(), 2u);
  ASSERT_EQ(leg_of_save.front(), 0);  // saved in the isotropic leg ...
  ASSERT_EQ(leg_of_save.back(), 1);   // ... and in the shear leg
  EXPECT_TRUE(same_bytes(whole_bits, serialize_state([&] {  // a checkpoint changes nothing of the run
                Simulation plain = start;
                bring_to_stress(plain, target, settings);
                return plain.state();
              }())));

  for (const int n : {1, static_cast<int>(leg_of_save.size())}) {
    const fs::path stem = dir / ("killed_" + std::to_string(n));
    Simulation killed = start;
    RunCheckpoint dying = dying_checkpoint(stem, n);
    EXPECT_THROW(bring_to_stress(killed, target, settings, {}, &dying), Killed) << n;
    Simulation again = start;  // the job starts again from its input state
    RunCheckpoint cp(stem, "inputs-1", 0.0);
    const LoadingRecord rec = bring_to_stress(again, target, settings, {}, &cp);
    EXPECT_EQ(cp.saves(), static_cast<int>(leg_of_save.size()) - n) << n;
    EXPECT_TRUE(same_bytes(serialize_state(again.state()), whole_bits)) << "killed after save " << n;
    EXPECT_EQ(rec.ramp_steps, whole_rec.ramp_steps) << n;
    EXPECT_EQ(rec.relax_steps, whole_rec.relax_steps) << n;
  }
}

TEST(RunCheckpoint, ASamplePreparationKilledInAnyStageResumesToTheBitsOfAnUninterruptedOne) {
  // The quick sample of `soilprobe sample --quick` (25 polygons, 2 densification cycles).
  DemParameters params;
  SamplePreparationOptions o;
  o.nx = o.ny = 5;
  o.max_cycles = 2;
  o.interior_margin = 1.0;
  o.relaxation.max_time_ratio = 800;
  o.final_relaxation_ratio = 20;

  const fs::path dir = fresh_dir("sample");
  std::vector<int> stage_of_save;
  RunCheckpoint counting(dir / "count", "inputs-1", 0.0);
  counting.after_save = [&](int) {
    const auto j = nlohmann::json::parse(soilprobe::read_file(counting.progress_file()));
    stage_of_save.push_back(j.at("progress").at("stage"));
  };
  const PreparedSample whole = prepare_sample(params, o, {}, &counting);
  const std::string whole_bits = serialize_state(whole.simulation.state());
  EXPECT_TRUE(same_bytes(serialize_state(prepare_sample(params, o).simulation.state()), whole_bits));
  ASSERT_EQ(whole.history.size(), 2u);

  // Kill it at the first save of every stage that saved (the relaxations under gravity and
  // without, between the cycles, the final relaxation) and at the last save.
  std::vector<int> kill_at;
  int saves_per_stage[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < stage_of_save.size(); ++k) {
    ++saves_per_stage[stage_of_save[k]];
    if (k == 0 || stage_of_save[k] != stage_of_save[k - 1]) kill_at.push_back(static_cast<int>(k) + 1);
  }
  if (kill_at.back() != static_cast<int>(stage_of_save.size()))
    kill_at.push_back(static_cast<int>(stage_of_save.size()));
  std::printf("[ measured ] saves per stage: %d %d %d %d\n", saves_per_stage[0],
              saves_per_stage[1], saves_per_stage[2], saves_per_stage[3]);
  ASSERT_GT(saves_per_stage[0], 0);
  ASSERT_EQ(saves_per_stage[2], 1);  // between the two cycles
  for (const int n : kill_at) {
    const fs::path stem = dir / ("killed_" + std::to_string(n));
    RunCheckpoint dying = dying_checkpoint(stem, n);
    EXPECT_THROW(prepare_sample(params, o, {}, &dying), Killed) << n;
    RunCheckpoint cp(stem, "inputs-1", 0.0);
    const PreparedSample again = prepare_sample(params, o, {}, &cp);
    EXPECT_EQ(cp.saves(), static_cast<int>(stage_of_save.size()) - n) << n;
    EXPECT_TRUE(same_bytes(serialize_state(again.simulation.state()), whole_bits)) << "killed at save " << n;
    EXPECT_EQ(again.void_ratio_after_consolidation, whole.void_ratio_after_consolidation) << n;
    ASSERT_EQ(again.history.size(), whole.history.size()) << n;
    EXPECT_EQ(again.history.back().void_ratio, whole.history.back().void_ratio) << n;
    EXPECT_EQ(again.final_relaxation_converged, whole.final_relaxation_converged) << n;
  }

  // A sample folder with the checkpoint of a preparation that was remaking it: the sample's
  // state file is the one an experiment reads.
  const fs::path folder = dir / "folder";
  save_state(whole.simulation, folder / "sample.state");
  RunCheckpoint leftover(folder / "sample", "inputs-1", 0.0);
  leftover.save(whole.simulation, nlohmann::json::object());
  EXPECT_EQ(resolve_state_file(folder, "--state"), folder / "sample.state");
}

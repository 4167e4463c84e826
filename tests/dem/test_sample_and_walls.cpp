// Walls under constant stress settle where the wall force equals sigma L; the sample
// command writes a plausible sample.json, a loadable state file and a VTK file.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/error.hpp"
#include "common/result_files.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/rve.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/state_file.hpp"

using namespace soilprobe;
using namespace soilprobe::dem;
namespace fs = std::filesystem;

TEST(Walls, ASampleUnderConstantStressSettlesWhereTheWallForceIsSigmaTimesLength) {
  DemParameters p;
  p.alpha1 = 1.0;
  p.dt_ratio = 0.005;
  Simulation sim = compressed_tiling(p, 5, 5, 11, 0.0);
  const double sx = 20e3, sy = 12e3;
  sim.set_axis_control(Axis::X, AxisControl::constant_stress(sx));
  sim.set_axis_control(Axis::Y, AxisControl::constant_stress(sy));
  EquilibriumCriterion c;
  c.kinetic_ratio = 0.05;  // a rattler may keep moving; force balance is the test
  c.unbalanced_ratio = 1e-3;
  c.wall_stress_tolerance = 1e-3;
  c.max_time_ratio = 4000;
  const RelaxationResult r = relax_to_equilibrium(sim, c);
  ASSERT_TRUE(r.converged) << "kinetic ratio " << r.measures.kinetic_ratio() << ", unbalanced "
                           << r.measures.unbalanced_ratio() << ", wall "
                           << r.measures.max_wall_stress_error;
  // Every wall carries sigma times the current length of the side it closes.
  EXPECT_NEAR(sim.wall_reaction(kLeftWall), sx * sim.height(), 2e-3 * sx * sim.height());
  EXPECT_NEAR(sim.wall_reaction(kRightWall), sx * sim.height(), 2e-3 * sx * sim.height());
  EXPECT_NEAR(sim.wall_reaction(kBottomWall), sy * sim.width(), 2e-3 * sy * sim.width());
  EXPECT_NEAR(sim.wall_reaction(kTopWall), sy * sim.width(), 2e-3 * sy * sim.width());
  EXPECT_GT(sim.contact_count(), 25);
}

TEST(LooseAssembly, RowsOfRotatedBoxesOverlapNowhereAndStayInsideTheWalls) {
  DemParameters params;
  params.alpha1 = 1.0;
  params.dt_ratio = 0.005;
  const Simulation sim = loose_assembly(params, 20, 20, 7);
  ASSERT_EQ(sim.size(), 400);
  std::vector<std::vector<Eigen::Vector2d>> v(400);
  for (int k = 0; k < sim.size(); ++k) v[static_cast<std::size_t>(k)] = sim.vertices(k);
  // Every pair, exactly (no broad phase): no overlap, not even touching within rounding.
  int overlapping = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = i + 1; j < v.size(); ++j)
      if (convex_overlap(v[i].data(), static_cast<int>(v[i].size()), v[j].data(),
                         static_cast<int>(v[j].size())).area > 0.0)
        ++overlapping;
  EXPECT_EQ(overlapping, 0);
  EXPECT_EQ(sim.contact_count(), 0);
  for (const auto& poly : v)
    for (const auto& p : poly) {
      EXPECT_GT(p.x(), sim.wall_position(kLeftWall));
      EXPECT_LT(p.x(), sim.wall_position(kRightWall));
      EXPECT_GT(p.y(), sim.wall_position(kBottomWall));
      EXPECT_LT(p.y(), sim.wall_position(kTopWall));
    }
  // Loose but not a dilute gas: the rows of boxes (~1.2), not a grid of circles (~2.5);
  // and roughly square.
  EXPECT_GT(sim.void_ratio(), 0.3);
  EXPECT_LT(sim.void_ratio(), 1.5);
  EXPECT_NEAR(sim.width() / sim.height(), 1.0, 0.25);
}

TEST(InteriorVoidRatio, IsZeroInsideAVoronoiTilingAndNamesAnEmptyWindow) {
  DemParameters params;
  // The tiling covers the plane: the polygons clipped to any window inside it fill it exactly.
  const Simulation tiling = compressed_tiling(params, 12, 12, 3, 0.0);
  EXPECT_NEAR(interior_void_ratio(tiling, 2.0), 0.0, 1e-12);
  EXPECT_NEAR(interior_void_ratio(tiling, 4.5), 0.0, 1e-12);
  // The frame's own void ratio is positive: the cells' jagged hull does not fill the frame.
  EXPECT_GT(tiling.void_ratio(), 0.02);
  // Compressed by 0.2 %: the solid area clipped to the window grows by 2 x 0.2 %, the
  // overlap area, which V_0 takes back.
  // (V_0 is that of the last force evaluation: take one step.)
  Simulation pressed = compressed_tiling(params, 12, 12, 3, 0.002);
  EXPECT_NEAR(interior_void_ratio(pressed, 2.0), -0.004, 5e-4) << "no contacts before a step";
  pressed.step();
  EXPECT_NEAR(interior_void_ratio(pressed, 2.0), 0.0, 5e-4);
  try {
    (void)interior_void_ratio(tiling, 7.0);
    FAIL() << "a margin of 7 ell leaves no window in a 12 x 12 sample";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("margin"), std::string::npos) << e.what();
  }
}

TEST(CompressAffinely, MovesCentroidsAndWallsTowardsTheFrameCentreAndNothingElse) {
  DemParameters params;
  Simulation sim = compressed_tiling(params, 6, 6, 3, 0.0);
  sim.step();  // some motion: the rates must survive the compression unchanged
  const Simulation before = sim;
  const double cx = 0.5 * (sim.wall_position(kLeftWall) + sim.wall_position(kRightWall));
  const double cy = 0.5 * (sim.wall_position(kBottomWall) + sim.wall_position(kTopWall));
  const double e = 0.01;
  sim.compress_affinely(e);
  for (int k = 0; k < sim.size(); ++k) {
    const Eigen::Vector2d x0 = before.position(k), x1 = sim.position(k);
    EXPECT_NEAR(x1.x(), cx + (1 - e) * (x0.x() - cx), 1e-15);
    EXPECT_NEAR(x1.y(), cy + (1 - e) * (x0.y() - cy), 1e-15);
    EXPECT_EQ(sim.angle(k), before.angle(k));
    EXPECT_EQ(sim.velocity(k), before.velocity(k));
    EXPECT_EQ(sim.angular_velocity(k), before.angular_velocity(k));
  }
  EXPECT_NEAR(sim.width(), (1 - e) * before.width(), 1e-15);
  EXPECT_NEAR(sim.height(), (1 - e) * before.height(), 1e-15);
  for (int w = 0; w < 4; ++w) EXPECT_EQ(sim.wall_velocity(w), before.wall_velocity(w));
  for (const double bad : {0.1, -0.2, std::nan("")}) {
    try {
      sim.compress_affinely(bad);
      FAIL() << "strain " << bad << " accepted";
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find("strain"), std::string::npos) << err.what();
    }
  }
}

TEST(CompressAffinely, TheCompressedTilingIsTheTilingCompressed) {
  // compressed_tiling moves the centroids towards the tiling's centre, compress_affinely
  // towards the frame's: the relative positions are the same, so are the overlaps that the
  // next step finds (the broad phase must notice the moved centroids).
  DemParameters params;
  Simulation pressed = compressed_tiling(params, 8, 8, 5, 0.002);
  Simulation tiling = compressed_tiling(params, 8, 8, 5, 0.0);
  tiling.step();
  EXPECT_EQ(tiling.contact_count(), 0);
  tiling.compress_affinely(0.002);
  pressed.step();
  tiling.step();
  ASSERT_GT(pressed.contact_count(), 150);
  EXPECT_EQ(tiling.contact_count(), pressed.contact_count());
  EXPECT_NEAR(tiling.overlap_area(), pressed.overlap_area(), 1e-9 * pressed.overlap_area());
}

namespace {

// The 10 x 10 compacted packing of the default options, made once per binary (seconds).
const CompactedPacking& compacted_10x10() {
  static const CompactedPacking packing = [] {
    CompactionOptions o;
    o.nx = o.ny = 10;
    return compacted_packing(DemParameters{}, o);
  }();
  return packing;
}

}  // namespace

TEST(CompactedPacking, IsDenseAndRelaxedAndItsCompactionDoesNotGrowWithTheSize) {
  DemParameters params;
  CompactionOptions o;
  int increments[2] = {0, 0};
  for (int size = 0; size < 2; ++size) {
    o.nx = o.ny = size == 0 ? 10 : 20;
    const CompactedPacking packing = size == 0 ? compacted_10x10() : compacted_packing(params, o);
    const Simulation& sim = packing.simulation;
    increments[size] = packing.increments;
    SCOPED_TRACE("n = " + std::to_string(sim.size()));
    EXPECT_TRUE(packing.relaxation.converged);
    // Dense (the paper's sample: 0.22) and a frictional contact network above isostaticity
    // (coordination 3), in equilibrium at p_c.
    EXPECT_GT(sim.void_ratio(), 0.15);
    EXPECT_LT(sim.void_ratio(), 0.26);
    const double coordination = 2.0 * sim.contact_count() / sim.size();
    EXPECT_GT(coordination, 3.2);
    EXPECT_LT(coordination, 4.5);
    EXPECT_LT(sim.equilibrium().unbalanced_ratio(), 0.05);
    EXPECT_NEAR(sim.wall_stress(Axis::X), o.confining_pressure, 0.02 * o.confining_pressure);
    EXPECT_NEAR(sim.wall_stress(Axis::Y), o.confining_pressure, 0.02 * o.confining_pressure);
    EXPECT_EQ(sim.parameters().mu, params.mu);
    EXPECT_EQ(sim.dt(), params.dt());
    EXPECT_LT(packing.unturned, sim.size() / 5);
  }
  // Four times the grains, not more increments: the compaction is homogeneous.
  EXPECT_LT(increments[1], 1.3 * increments[0]);
  o.nx = 1;
  try {
    (void)compacted_packing(params, o);
    FAIL() << "nx = 1 accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("nx"), std::string::npos) << err.what();
  }
}

// sample_stress_parts (dem/rve.hpp): the stress split into the springs' and the dashpots'
// parts of the contacts and the walls. The parts add up to the averaged stress; at rest the
// dashpots carry nothing; and under the same motion (an axial compression, whose velocities
// the imposed rate sets) doubling the contacts' damping rates doubles their dashpots' part,
// while the springs' part stays the stress of the contact network.
TEST(StressParts, AddUpToTheAveragedStressVanishAtRestAndScaleWithTheDamping) {
  const double p = CompactionOptions{}.confining_pressure;
  {
    // One step from rest: the dashpots see only the velocities one step of the unbalanced
    // forces gives.
    Simulation at_rest = compacted_10x10().simulation;
    at_rest.stop_motion();
    at_rest.step();
    const StressParts parts = sample_stress_parts(at_rest);
    EXPECT_LT((parts.total() - sample_average_stress(at_rest)).cwiseAbs().maxCoeff(), 1e-9 * p);
    EXPECT_LT(parts.viscous().cwiseAbs().maxCoeff(), 1e-4 * p);
    EXPECT_GT(-0.5 * parts.elastic().trace(), 0.9 * p);
  }
  std::array<StressParts, 2> parts;
  for (int doubled = 0; doubled < 2; ++doubled) {
    Simulation sim = compacted_10x10().simulation;
    const DemParameters& d = sim.parameters();
    // The adopted reading's relaxation times (10 and 2 t_s, dem/parameters.hpp), halved for
    // damping rates doubled.
    const double f = doubled ? 0.5 : 1.0;
    sim.set_control_parameters(f * 10.0, f * 2.0, 1000.0, d.dt_ratio);
    sim.set_axis_control(Axis::X, AxisControl::constant_stress(p));
    sim.set_axis_control(Axis::Y, AxisControl::displacement(2e-4 * sim.height() / d.t_s()));
    sim.advance_to(sim.time() + 5.0 * d.t_s());
    parts[doubled] = sample_stress_parts(sim);
    EXPECT_LT((parts[doubled].total() - sample_average_stress(sim)).cwiseAbs().maxCoeff(), 1e-9 * p);
  }
  // Deviatoric parts (sigma_xx - sigma_yy)/2 (tension-positive: > 0 under axial compression).
  auto q = [](const Eigen::Matrix2d& s) { return 0.5 * (s(0, 0) - s(1, 1)); };
  std::printf("[ measured ] 10 x 10, axial rate 2e-4/t_s: contact dashpots' q %.4g -> %.4g Pa, "
              "walls' %.4g -> %.4g Pa, springs' %.4g -> %.4g Pa (contact damping x1 -> x2)\n",
              q(parts[0].contact_viscous), q(parts[1].contact_viscous), q(parts[0].wall_viscous),
              q(parts[1].wall_viscous), q(parts[0].elastic()), q(parts[1].elastic()));
  EXPECT_GT(q(parts[0].contact_viscous), 1e-3 * p);
  EXPECT_NEAR(q(parts[1].contact_viscous) / q(parts[0].contact_viscous), 2.0, 0.3);
  EXPECT_NEAR(q(parts[1].elastic()) / q(parts[0].elastic()), 1.0, 0.2);
}

// contact_stress (dem/rve.hpp), what the compaction's pause reads: the averaged stress
// without the wall loads, whose trace is the branch-vector sum sum f . (x_j - x_i).
TEST(ContactStress, IsTheAveragedStressWithoutTheWallLoadsAndCarriesMostOfIt) {
  const Simulation& sim = compacted_10x10().simulation;
  const double area = sim.width() * sim.height();
  const Eigen::Matrix2d c = contact_stress(sim);
  Eigen::Matrix2d walls = Eigen::Matrix2d::Zero();
  for (int k = 0; k < sim.size(); ++k) walls += wall_load(sim, k).moment;
  const double p = CompactionOptions{}.confining_pressure;
  EXPECT_LT((c + walls / area - sample_average_stress(sim)).cwiseAbs().maxCoeff(), 1e-9 * p);
  double branch_sum = 0.0;
  for (const ContactRecord& r : sim.contacts())
    branch_sum += r.force_on_j.dot(sim.position(r.j) - sim.position(r.i));
  const double bulk = -0.5 * c.trace();
  EXPECT_NEAR(bulk, 0.5 * branch_sum / area, 1e-9 * p);
  std::printf("[ measured ] 10 x 10 at p_c = %.0f Pa: the contacts carry %.0f Pa\n", p, bulk);
  // In equilibrium at p_c the whole averaged stress is p_c; the layer along the walls takes
  // a part of it (a 10 x 10 packing: a third of its grains touch a wall).
  EXPECT_GT(bulk, 0.5 * p);
  EXPECT_LT(bulk, p);
}

TEST(SampleCommand, QuickRunWritesSampleJsonStateAndVtk) {
  const fs::path out = fs::temp_directory_path() / ("soilprobe_sample_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(SOILPROBE_BIN_DIR) + "/soilprobe sample --quick --seed 3 --out " +
                          out.string() + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string log;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) log += buf.data();
  const int status = ::pclose(pipe);
  ASSERT_EQ(WEXITSTATUS(status), 0) << log;
  const auto j = read_json_file(out / "sample.json");
  EXPECT_EQ(j.at("particles").get<int>(), 25);
  const double nu = j.at("void_ratio").get<double>();
  EXPECT_GT(nu, 0.05) << "denser than a polygon packing can be";
  EXPECT_LT(nu, 1.0) << "not consolidated";
  EXPECT_LE(nu, j.at("void_ratio_after_consolidation").get<double>() + 0.02);
  EXPECT_NEAR(j.at("edges_mean").get<double>(), 6.0, 0.5);
  EXPECT_TRUE(j.contains("provenance"));
  const Simulation s(load_state(out / "sample.state"));
  EXPECT_EQ(s.size(), 25);
  // V_0 (overlaps) is recomputed at the first step after loading; V_t and V_f are exact.
  EXPECT_NEAR(s.void_ratio(), nu, 2e-3);
  // The interior (quick: margin 1 ell) leaves out the looser wall layer.
  EXPECT_EQ(j.at("target_measure").get<std::string>(), "frame");  // the paper's nu, the default
  EXPECT_DOUBLE_EQ(j.at("interior_margin_ell").get<double>(), 1.0);
  EXPECT_NEAR(interior_void_ratio(s, 1.0), j.at("void_ratio_interior").get<double>(), 2e-3);
  EXPECT_TRUE(fs::exists(out / "sample.vtk"));
}

TEST(SampleCommand, AnAwkwardParticleCountIsNamed) {
  const std::string cmd = std::string(SOILPROBE_BIN_DIR) + "/soilprobe sample --n 97 --out /tmp/soilprobe_sample_bad 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string log;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) log += buf.data();
  const int status = ::pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2) << log;
  EXPECT_NE(log.find("--n"), std::string::npos) << log;
}

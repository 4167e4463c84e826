// Determinism: the same seed gives the same run, 1 and 2 threads give bit-identical
// results, and a run continued from a state file is bit-identical to an uninterrupted one.
// Also: state files reject corruption, and bad parameters are named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <string>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/state_file.hpp"
#include "dem/vtk_output.hpp"
#include "dem_test_support.hpp"

using namespace soilprobe;
using namespace soilprobe::dem;
using soilprobe::dem::test::same_bytes;
namespace fs = std::filesystem;

namespace {

// A small assembly falling together under central gravity and wall stress: many contacts
// form and break, springs load and slide.
Simulation falling_assembly(std::uint64_t seed) {
  DemParameters p;
  p.alpha1 = 1.0;
  p.dt_ratio = 0.005;
  Simulation sim = compressed_tiling(p, 6, 6, seed, 0.002);
  sim.set_axis_control(Axis::X, AxisControl::constant_stress(16e3));
  sim.set_axis_control(Axis::Y, AxisControl::cyclic(16e3, 5e3, 50 * p.t_s(), 0.0, 0.0));
  return sim;
}

void expect_identical(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.time(), b.time());
  EXPECT_TRUE(same_bytes(serialize_state(a.state()), serialize_state(b.state())));
  // The first particle whose pose differs, named (not every one of them).
  for (int k = 0; k < a.size(); ++k) {
    if (a.position(k) == b.position(k) && a.angle(k) == b.angle(k)) continue;
    std::ostringstream what;
    what.precision(17);
    what << "particle " << k << " of " << a.size() << " differs first: x (" << a.position(k).x() << ", "
         << a.position(k).y() << ") against (" << b.position(k).x() << ", " << b.position(k).y() << "), phi "
         << a.angle(k) << " against " << b.angle(k);
    ADD_FAILURE() << what.str();
    break;
  }
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("soilprobe_dem_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

constexpr int kSteps = 4000;

}  // namespace

TEST(Determinism, SameSeedSameRunAndContactsFormed) {
  Simulation a = falling_assembly(7), b = falling_assembly(7), c = falling_assembly(8);
  a.advance(kSteps);
  b.advance(kSteps);
  c.advance(100);
  EXPECT_GT(a.contact_count(), 10) << "the test must exercise contacts";
  expect_identical(a, b);
  EXPECT_NE(a.position(0).x(), c.position(0).x());  // a different seed is a different sample
}

TEST(Determinism, OneAndTwoThreadsAreBitIdentical) {
  Simulation a = falling_assembly(3), b = falling_assembly(3);
  a.set_threads(1);
  b.set_threads(2);
  a.advance(kSteps);
  b.advance(kSteps);
  EXPECT_GT(a.contact_count(), 10);
  expect_identical(a, b);
}

// The step runs its pair loop and corrector in bands of particles, each thread on its own
// range of particle numbers, and a particle with a slot that reaches back into an earlier
// thread's range waits for the others (Simulation::step_phases, 3-5). With the particles
// numbered at random, so that most slots reach across the ranges, one, two and three threads
// still give the same bits (a particle corrected while another thread still read it would
// give the reader its corrected velocity and the runs would part within a few steps).
TEST(Determinism, ThreadsAgreeWhateverTheParticleNumbering) {
  const SimulationState ordered = falling_assembly(7).state();
  const std::size_t n = ordered.shapes.size();
  std::vector<std::size_t> from(n);
  std::iota(from.begin(), from.end(), std::size_t{0});
  std::mt19937 rng(3);
  std::shuffle(from.begin(), from.end(), rng);
  SimulationState shuffled = ordered;
  shuffled.springs.clear();  // (their pair keys would have to be renumbered: start without)
  for (std::size_t k = 0; k < n; ++k) {
    shuffled.shapes[k] = ordered.shapes[from[k]];
    shuffled.fixed[k] = ordered.fixed[from[k]];
    for (int o = 0; o < GearState::kOrder; ++o)
      for (std::size_t c = 0; c < 3; ++c)
        shuffled.particles.r(o)[3 * k + c] = ordered.particles.r(o)[3 * from[k] + c];
  }
  Simulation one(shuffled), two(shuffled), three(shuffled);
  one.set_threads(1);
  two.set_threads(2);
  three.set_threads(3);
  one.advance(kSteps / 2);
  two.advance(kSteps / 2);
  three.advance(kSteps / 2);
  EXPECT_GT(one.contact_count(), 10);
  expect_identical(one, two);
  expect_identical(one, three);
}

TEST(Determinism, ContinuationFromAStateFileIsBitIdentical) {
  const fs::path d = temp_dir("continue");
  Simulation whole = falling_assembly(5);
  whole.advance(kSteps);
  Simulation first = falling_assembly(5);
  first.advance(kSteps / 2);
  save_state(first, d / "half.state");
  Simulation second(load_state(d / "half.state"));
  second.advance(kSteps - kSteps / 2);
  EXPECT_GT(whole.contact_count(), 10);
  expect_identical(whole, second);
}

// Certified topologies (TopologyCertificate) shorten the re-check of a contact's topology,
// and certificates that a pair stays apart skip its narrow phase, but neither ever changes a
// result: the falling assembly (fast motion, contacts forming and breaking)
// and a dense packing under a stress ramp (slow motion, where nearly every evaluation uses a
// certificate) give the same bits with and without them, over 10^4 steps.
TEST(Determinism, TopologyCertificatesDoNotChangeTheTrajectory) {
  struct Run {
    const char* name;
    Simulation with, without;
  };
  DemParameters p;
  Simulation dense = compressed_tiling(p, 8, 8, 9, 0.002);
  dense.set_axis_control(Axis::X, AxisControl::constant_stress(16e3));
  dense.set_axis_control(Axis::Y, AxisControl::smooth_ramp(16e3, 24e3, 0.0, 1e4 * p.dt()));
  Run runs[2] = {{"falling assembly", falling_assembly(6), falling_assembly(6)},
                 {"dense packing", dense, dense}};
  for (Run& run : runs) {
    run.without.set_topology_certificates(false);
    std::int64_t evaluations = 0;
    for (int step = 0; step < 10000; ++step) {
      run.with.step();
      run.without.step();
      evaluations += run.with.contact_count();
    }
    SCOPED_TRACE(run.name);
    expect_identical(run.with, run.without);
    EXPECT_EQ(run.without.certified_evaluations(), 0);
    EXPECT_EQ(run.without.certified_separations(), 0);
    EXPECT_GT(run.with.certified_separations(), 0);
    EXPECT_GT(run.with.contact_count(), 10);
    EXPECT_GT(run.with.certified_evaluations(), evaluations / 4)
        << run.with.certified_evaluations() << " of " << evaluations;
  }
}

// The contacts the observers see are recomputed from what the last step left (the placed
// polygons, each contact's topology, spring and sliding flag: Simulation::contact_record),
// not kept by the step. With the contacts undamped (alpha1, alpha2 -> infinity) the force the
// step applied is f_n n + f_t t, so every record's area, normal and elastic forces must give
// back the force the step summed, within rounding, sliding contacts at f_t = mu f_n.
TEST(Observers, ContactRecordsAreThoseOfTheLastStep) {
  DemParameters p;
  p.alpha1 = p.alpha2 = 1e30;
  Simulation sim = compressed_tiling(p, 8, 8, 9, 0.002);
  sim.set_axis_control(Axis::X, AxisControl::constant_stress(16e3));
  sim.set_axis_control(Axis::Y, AxisControl::smooth_ramp(16e3, 40e3, 0.0, 3e3 * p.dt()));
  int sliding = 0, checked = 0;
  for (int round = 0; round < 6; ++round) {
    sim.advance(500);
    double area = 0.0;
    for (const ContactRecord& c : sim.contacts()) {
      const Eigen::Vector2d t(-c.normal.y(), c.normal.x());
      const Eigen::Vector2d f = c.normal_elastic * c.normal + c.tangential_elastic * t;
      ASSERT_NEAR((f - c.force_on_j).norm(), 0.0, 1e-12 * c.force_on_j.norm()) << c.i << " " << c.j;
      ASSERT_GT(c.area, 0.0);
      ASSERT_NEAR(c.normal.norm(), 1.0, 1e-15);
      if (c.sliding) {
        ASSERT_EQ(std::abs(c.tangential_elastic), p.mu * c.normal_elastic);
        ++sliding;
      }
      area += c.area;
      ++checked;
    }
    EXPECT_EQ(area, sim.overlap_area());
  }
  EXPECT_GT(checked, 600);
  EXPECT_GT(sliding, 0);
}

TEST(StateFile, RoundTripIsExactAndCorruptionIsDetected) {
  Simulation s = falling_assembly(2);
  s.advance(2000);
  const std::string bytes = serialize_state(s.state());
  EXPECT_TRUE(same_bytes(serialize_state(deserialize_state(bytes, "mem")), bytes));
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x01;
  try {
    deserialize_state(flipped, "flipped.state");
    FAIL() << "a flipped bit was not detected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flipped.state"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(deserialize_state(bytes.substr(0, bytes.size() - 10), "cut.state"), InputError);
  EXPECT_THROW(deserialize_state("not a state file at all, just some text ..........................",
                                 "text.state"),
               InputError);
  std::string future = bytes;
  future[8] = 99;  // version field
  try {
    deserialize_state(future, "future.state");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
}

// The contacts' overlap topologies are part of the state (the narrow phase evaluates a
// contact from its topology, so a continued run must know them), and files of version 1,
// which have none, still load: the same springs, no topologies, and the run goes on.
TEST(StateFile, TopologiesAreSavedAndVersionOneFilesLoad) {
  Simulation s = falling_assembly(4);
  s.advance(2000);
  const SimulationState state = s.state();
  int with_topology = 0;
  for (const ContactSpring& sp : state.springs) with_topology += sp.topology.known();
  EXPECT_GT(with_topology, 10);
  const SimulationState back = deserialize_state(serialize_state(state), "mem");
  ASSERT_EQ(back.springs.size(), state.springs.size());
  for (std::size_t k = 0; k < state.springs.size(); ++k) {
    EXPECT_EQ(back.springs[k].topology.a_in, state.springs[k].topology.a_in);
    EXPECT_EQ(back.springs[k].topology.b_out, state.springs[k].topology.b_out);
  }
  const std::string v1 = serialize_state(state, 1);
  const SimulationState old = deserialize_state(v1, "old.state");
  ASSERT_EQ(old.springs.size(), state.springs.size());
  for (std::size_t k = 0; k < state.springs.size(); ++k) {
    EXPECT_EQ(old.springs[k].xi, state.springs[k].xi);
    EXPECT_FALSE(old.springs[k].topology.known());
  }
  Simulation continued(old);
  continued.advance(200);
  EXPECT_GT(continued.contact_count(), 10);
  // A topology naming an edge no polygon has is a corrupt file, not a crash.
  SimulationState bad = state;
  bad.springs[0].topology.a_in = 99;
  try {
    deserialize_state(serialize_state(bad), "bad.state");
    FAIL() << "an edge index of 99 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.state"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("edge 99"), std::string::npos) << e.what();
  }
}

TEST(StateFile, AFailedRunLeavesTheLastGoodCheckpoint) {
  const fs::path d = temp_dir("checkpoint");
  Simulation s = falling_assembly(4);
  Checkpointer cp(d / "run.state", 500);
  for (int k = 0; k < 1200; ++k) {
    s.step();
    cp.maybe_save(s);
  }
  EXPECT_EQ(cp.saves(), 3);  // steps 1, 501, 1001
  const std::string good = read_file(d / "run.state");
  // Force an instability: a time step far beyond the stable one.
  SimulationState st = s.state();
  Simulation bad(st);
  bad.set_control_parameters(1e3, 1e3, 1e3, 0.9);
  bad.set_axis_control(Axis::X, AxisControl::constant_stress(1e9));
  EXPECT_THROW(
      {
        for (int k = 0; k < 100000; ++k) {
          bad.step();
          cp.maybe_save(bad);
        }
      },
      ComputationError);
  // The file on disk is a complete, loadable state.
  EXPECT_NO_THROW(load_state(d / "run.state"));
}

// A position that is not finite makes the broad phase throw inside the step's parallel
// region; the step must rethrow it after the region as a ComputationError (exit code 3), on
// one thread and on two, not end the process with SIGABRT.
TEST(StateFile, ANonFiniteMotionInAStepIsAComputationErrorNotACrash) {
  const SimulationState good = falling_assembly(5).state();
  for (int threads : {1, 2}) {
    SimulationState nan_position = good;
    nan_position.particles.r(0)[0] = std::nan("");
    Simulation a(nan_position);
    a.set_threads(threads);
    EXPECT_THROW(a.step(), ComputationError) << threads << " thread(s)";
    SimulationState infinite_velocity = good;
    infinite_velocity.particles.r(1)[3 * 2 + 1] = std::numeric_limits<double>::infinity();
    Simulation b(infinite_velocity);
    b.set_threads(threads);
    try {
      b.step();
      FAIL() << "an infinite velocity went through a step on " << threads << " thread(s)";
    } catch (const ComputationError& e) {
      EXPECT_NE(std::string(e.what()).find("particle 2"), std::string::npos) << e.what();
    }
  }
}

// A state file whose checksum is right but whose values are not (written by a run that had
// already gone wrong, or by another program) is refused at loading, naming file and field.
TEST(StateFile, LoadedValuesAreValidatedAfterTheChecksum) {
  const SimulationState good = falling_assembly(6).state();
  EXPECT_NO_THROW(deserialize_state(serialize_state(good), "good.state"));
  auto refusal = [](const SimulationState& s) -> std::string {
    try {
      deserialize_state(serialize_state(s), "state.bin");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  SimulationState s = good;
  s.particles.r(0)[0] = nan;
  EXPECT_EQ(refusal(s), "state.bin: particle 0 position x is not finite (nan)");
  s = good;
  s.particles.r(1)[3 * 4 + 1] = -inf;
  EXPECT_EQ(refusal(s), "state.bin: particle 4 velocity y is not finite (-inf)");
  s = good;
  s.particles.r(0)[3 * 1 + 2] = inf;
  EXPECT_EQ(refusal(s), "state.bin: particle 1 angle is not finite (inf)");
  s = good;
  s.particles.r(3)[0] = nan;
  EXPECT_NE(refusal(s).find("particle 0 Gear derivative 3 of position x"), std::string::npos) << refusal(s);
  s = good;
  s.walls.r(0)[kTopWall] = nan;
  EXPECT_EQ(refusal(s), "state.bin: top wall position is not finite (nan)");
  s = good;
  s.walls.r(0)[kRightWall] = s.walls.r(0)[kLeftWall] - 1e-3;
  EXPECT_NE(refusal(s).find("state.bin: wall order: the left wall"), std::string::npos) << refusal(s);
  s = good;
  s.wall_mass[kBottomWall] = 0.0;
  EXPECT_NE(refusal(s).find("bottom wall mass"), std::string::npos) << refusal(s);
  s = good;
  s.time = inf;
  EXPECT_EQ(refusal(s), "state.bin: time is not finite (inf)");
  s = good;
  s.particles = GearState(s.particles.size(), 0.0);
  EXPECT_NE(refusal(s).find("particle time step dt"), std::string::npos) << refusal(s);
  s = good;
  s.shapes.clear();
  s.particles = GearState(0, good.particles.dt());
  s.fixed.clear();
  s.springs.clear();
  EXPECT_NE(refusal(s).find("no particles"), std::string::npos) << refusal(s);
  s = good;
  s.parameters.k_n = nan;
  EXPECT_NE(refusal(s).find("k_n"), std::string::npos) << refusal(s);
  EXPECT_NE(refusal(s).find("state.bin"), std::string::npos) << refusal(s);
  // Through the file too (load_state names the path).
  const fs::path d = temp_dir("nan_state");
  s = good;
  s.particles.r(0)[0] = nan;
  save_state(s, d / "state.bin");
  try {
    load_state(d / "state.bin");
    FAIL() << "a NaN position was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((d / "state.bin").string() + ": particle 0 position x"),
              std::string::npos)
        << e.what();
  }
}

TEST(VtkOutput, ListsEveryPolygonAndContact) {
  Simulation s = falling_assembly(1);
  s.advance(kSteps);
  const std::string vtk = vtk_polydata(s);
  EXPECT_EQ(vtk.rfind("# vtk DataFile Version 3.0", 0), 0u);
  EXPECT_NE(vtk.find("POLYGONS " + std::to_string(s.size())), std::string::npos);
  EXPECT_NE(vtk.find("LINES " + std::to_string(s.contact_count() + 4)), std::string::npos);
  EXPECT_NE(vtk.find("SCALARS force_N_per_m double"), std::string::npos);
}

TEST(Parameters, BadValuesAreNamed) {
  auto expect_named = [](DemParameters p, const std::string& key) {
    try {
      p.validate("cfg.toml");
      FAIL() << key << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.toml"), std::string::npos) << e.what();
    }
  };
  DemParameters p;
  EXPECT_NO_THROW(p.validate());
  p.k_n = std::nan("");
  expect_named(p, "k_n");
  p = DemParameters{};
  p.mu = -0.1;
  expect_named(p, "mu");
  p = DemParameters{};
  p.rho = std::numeric_limits<double>::infinity();
  expect_named(p, "rho");
  p = DemParameters{};
  p.alpha1 = 0;
  expect_named(p, "alpha1");
  p = DemParameters{};
  p.dt_ratio = 0.05;  // > 0.16 alpha1: an unstable Gear step
  expect_named(p, "dt_ratio");
  // The paper's defaults and the dimensionless groups.
  p = DemParameters{};
  EXPECT_DOUBLE_EQ(p.k_n, 160e6);
  EXPECT_DOUBLE_EQ(p.k_t, 52.8e6);
  EXPECT_DOUBLE_EQ(p.mu, 0.25);
  EXPECT_DOUBLE_EQ(p.t_s(), std::sqrt(p.rho * p.ell * p.ell / p.k_n));
  EXPECT_NE(p.dimensionless_summary(16e3).find("zeta=k_t/k_n=0.33"), std::string::npos);
  EXPECT_NE(p.dimensionless_summary(16e3).find("sigma/k_n=0.0001"), std::string::npos);
  // JSON round trip.
  const DemParameters q = DemParameters::from_json(p.to_json(), "params.json");
  EXPECT_EQ(q.to_json(), p.to_json());
}

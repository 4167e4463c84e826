// A small relaxed polygon packing for the DEM-experiment tests and benchmarks.
//
// Not the paper's sample preparation (`soilprobe sample`, dem/sample_preparation.hpp): the
// quickest way to a real packing in equilibrium. The Voronoi cells of an n x n lattice are
// shrunk about their centroids (so they no longer tile the plane and can rearrange) and
// given small random orientations, the frame is closed at a constant slow speed until each
// axis carries the target stress, that axis is then held at the stress, and the packing
// is relaxed to equilibrium (dem/relaxation.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dem/relaxation.hpp"
#include "dem/polygon.hpp"
#include "dem/random.hpp"
#include "dem/simulation.hpp"
#include "dem/state_file.hpp"
#include "dem/stress_path_loading.hpp"
#include "dem/voronoi.hpp"

namespace soilprobe::dem::test {

/// The DEM parameters of the test packings: the paper's, except alpha1 = alpha2 = alpha3 = 1
/// (with the paper's alpha1 = 0.1 the engine's damping injects energy into grazing
/// contacts at dt = 0.01 t_s and dense packings blow up; see docs/dem-experiments.md).
inline DemParameters test_parameters() {
  DemParameters p;
  p.alpha1 = p.alpha2 = p.alpha3 = 1.0;
  return p;
}

struct PackingOptions {
  int n = 10;                 ///< n x n polygons
  double shrink = 0.85;       ///< linear shrink of every cell about its centroid
  double rotation = 0.05;     ///< random orientation in [-rotation, rotation] [rad]
  double pressure = 160e3;    ///< isotropic stress of the packing [Pa]
  double closing_speed = 2e-3;  ///< frame closing speed [ell / t_s]
  std::uint64_t seed = 7;
  DemParameters parameters = test_parameters();
};

inline Simulation dense_packing(const PackingOptions& o) {
  const double ell = o.parameters.ell, ts = o.parameters.t_s();
  const auto cells = periodic_voronoi_cells(o.n, o.n, ell, o.seed);
  Random rng(o.seed + 1);
  std::vector<PolygonShape> shapes;
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> angles;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& cell : cells) {
    Eigen::Vector2d c;
    const PolygonShape s0 = make_polygon_shape(cell, &c, "packing cell");
    std::vector<Eigen::Vector2d> v;
    for (const auto& w : s0.vertices) v.push_back(c + o.shrink * w);
    shapes.push_back(make_polygon_shape(v, &c, "packing cell"));
    pos.push_back(c);
    const double a = o.rotation * (2.0 * rng.uniform() - 1.0);
    angles.push_back(a);
    const Eigen::Rotation2Dd rot(a);
    for (const auto& w : shapes.back().vertices) {
      lo = lo.cwiseMin(c + rot * w);
      hi = hi.cwiseMax(c + rot * w);
    }
  }
  Simulation sim(o.parameters, shapes, pos, angles, lo, hi);
  const double speed = o.closing_speed * ell / ts;
  sim.set_axis_control(Axis::X, AxisControl::displacement(speed));
  sim.set_axis_control(Axis::Y, AxisControl::displacement(speed));
  for (int guard = 0; guard < 1000000; ++guard) {
    bool done = true;
    for (Axis a : {Axis::X, Axis::Y}) {
      if (sim.axis_control(a).mode != AxisMode::Displacement) continue;
      if (sim.wall_stress(a) >= o.pressure)
        sim.set_axis_control(a, AxisControl::constant_stress(o.pressure));
      else
        done = false;
    }
    if (done) break;
    sim.advance_to(sim.time() + 2 * ts);
  }
  relax(sim, RelaxationCriterion{});
  return sim;
}

/// A fixture state shared by the test processes: ctest runs every TEST of a binary as its
/// own process (gtest_discover_tests), so a static fixture would be rebuilt per test. The
/// first process builds it and saves it (atomically) under the temp folder, keyed by `name`
/// and the test binary's modification time (a rebuilt binary, e.g. after an engine change,
/// never reads an old state); the others load it. Every process uses the state AS LOADED,
/// so the results do not depend on which process built it.
inline Simulation cached_fixture(const std::string& name, const std::function<Simulation()>& make) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const auto stamp = fs::last_write_time(exe, ec).time_since_epoch().count();
  const fs::path file =
      fs::temp_directory_path() / ("soilprobe_fixture_" + name + "_" + std::to_string(stamp) + ".state");
  if (fs::exists(file, ec)) {
    try {
      return Simulation(load_state(file));
    } catch (const std::exception&) {
      // unreadable (another process's leftover): rebuilt below
    }
  }
  save_state(make(), file);
  return Simulation(load_state(file));
}

/// The relaxation criterion of the fast experiment tests: tighter than the default
/// (engine) one by two to three orders, looser than experiment_equilibrium() (1e-7, 1e-8,
/// 1e-8), which takes minutes per relaxation on a sheared packing. It is enough for the
/// tests' assertions on an 8 x 8 packing (measured in docs/dem-experiments.md).
inline RelaxationCriterion test_equilibrium() {
  RelaxationCriterion c = experiment_equilibrium();
  c.kinetic_ratio = 1e-6;
  c.unbalanced_ratio = 1e-5;
  c.wall_stress_tolerance = 1e-5;
  return c;
}

/// The packings of the fast tests: 8 x 8 polygons, isotropic at 160 kPa (cached).
inline const Simulation& small_isotropic_packing() {
  static const Simulation sim = cached_fixture("iso8", [] {
    PackingOptions o;
    o.n = 8;
    return dense_packing(o);
  });
  return sim;
}

/// The small packing brought to (p, q) = (160, 48) kPa (isotropic to 112 kPa, then at
/// constant lateral stress) and relaxed by test_equilibrium() (cached).
inline const Simulation& small_sheared_packing() {
  static const Simulation sim = cached_fixture("sheared8", [] {
    Simulation s = small_isotropic_packing();
    LoadingSettings ls;
    ls.alpha4 = 400;
    ls.relaxation = test_equilibrium();
    bring_to_stress(s, {160e3, 0.3 * 160e3}, ls);
    return s;
  });
  return sim;
}

}  // namespace soilprobe::dem::test

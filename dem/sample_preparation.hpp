// Preparation of a dense polygon packing (paper Sec. "Sample preparation"; DESIGN.md §3).
//
//  1. Shapes: the periodic Voronoi cells of one random point per cell of an nx x ny square
//     lattice of side ell (dem/voronoi.hpp).
//  2. Loose placement: the cells, in random order and with random orientations, are put
//     side by side in rows by their rotated bounding boxes (no two overlap), and a frame of
//     walls is put around the rows (random orientations keep the cells from falling back
//     into their perfect tiling, void ratio 0).
//  3. Consolidation: central gravity g = -g_c r towards the centre of mass, with g_c chosen
//     so that the gravitational pressure at the centre of a disk of the sample's area is
//     p_g = consolidation_pressure_ratio p_c (g_c = 2 p_g / (rho R^2)), while the walls
//     close in under the stress p_g. The assembly is relaxed, gravity is switched off, the
//     wall stress is ramped smoothly to p_c and the assembly relaxed again.
//  4. Densification: the cyclic load [p_c + q_c sin(2 pi t/t0)] W, [p_c + q_c cos(2 pi t/t0)] H
//     cycle after cycle until the void ratio at the end of a cycle is <= the target (or
//     max_cycles is reached).
//  5. Finish: a smooth ramp back to the isotropic stress p_c and relaxation to equilibrium.
//
// Preparation need not be quasi-static (only the end state matters): the cycles use a
// period t0 = cycle_period_ratio t_s much shorter than the alpha4 of the experiments.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/loading.hpp"
#include "dem/simulation.hpp"
#include "dem/voronoi.hpp"

namespace soilprobe::dem {

struct SamplePreparationOptions {
  int nx = 20, ny = 20;          ///< lattice of the Voronoi generators: nx ny polygons
  std::uint64_t seed = 1;        ///< seed of the generators, orientations and placement
  double confining_pressure = 16e3;   ///< p_c [Pa]
  double cyclic_amplitude = 0.3;      ///< q_c / p_c (the paper: < 0.4)
  double cycle_period_ratio = 200.0;  ///< t0 / t_s of one densification cycle
  double target_void_ratio = 0.22;
  int max_cycles = 20;
  double consolidation_friction = -1;  ///< mu during consolidation (< 0: the model's mu)
  /// mu during the densification cycles (< 0: the model's mu). A lower friction lets the
  /// grains slide past each other under the cycles, the usual DEM way to reach a target
  /// density (the model's mu is restored for the final relaxation, step 5).
  double cycle_friction = -1;
  /// Gravity and wall stress during consolidation as a fraction of p_c: a gentle fall keeps
  /// the impact overlaps small; the stress is then ramped smoothly to p_c.
  double consolidation_pressure_ratio = 0.5;
  /// Control parameters during steps 3 and 4: preparation need not be quasi-static, and a
  /// normal damping alpha1 = 1 allows a 4x larger stable step than the model's 0.1. The
  /// model's own alpha1..alpha3 and dt are restored for the final relaxation (step 5).
  double preparation_alpha1 = 1.0;
  double preparation_dt_ratio = 0.005;
  EquilibriumCriterion relaxation{1e-2, 1e-2, 1e-2, 5.0, 3000.0};  ///< steps 3 and 5
  double final_relaxation_ratio = 100.0;  ///< longest final relaxation / t_s
  int threads = 1;
};

/// One point of the densification history.
struct DensificationRecord {
  int cycle = 0;
  double time = 0.0;        ///< [s]
  double void_ratio = 0.0;
};

struct PreparedSample {
  Simulation simulation;
  PolygonStatistics statistics;
  double void_ratio_after_consolidation = 0.0;
  std::vector<DensificationRecord> history;
  bool target_reached = false;
  bool final_relaxation_converged = false;
};

/// Called with a stage name and the simulation, every few thousand steps.
using PreparationObserver = std::function<void(const std::string& stage, const Simulation&)>;

/// Runs the whole procedure. Throws InputError for bad options (naming the option) and
/// ComputationError if the dynamics become unstable.
PreparedSample prepare_sample(const DemParameters& parameters,
                              const SamplePreparationOptions& options,
                              const PreparationObserver& observer = {});

/// The loose placement of step 2 alone (for tests and benchmarks): a Simulation at rest.
Simulation loose_assembly(const DemParameters& parameters, int nx, int ny, std::uint64_t seed,
                          PolygonStatistics* statistics = nullptr);

/// A dense packing at once: the Voronoi tiling itself with every centroid moved towards
/// the centre by the fraction `compression` (e.g. 0.002), so that every pair of neighbours
/// overlaps slightly, inside walls at the tiling's box shrunk by the same fraction (for
/// benchmarks and tests that need a contact network without a preparation run).
Simulation compressed_tiling(const DemParameters& parameters, int nx, int ny,
                             std::uint64_t seed, double compression);

}  // namespace soilprobe::dem

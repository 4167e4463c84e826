// Preparation of a dense polygon packing (paper Sec. "Sample preparation"; docs/dem-engine.md).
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
//     max_cycles is reached). The target is checked on the interior void ratio by default
//     (interior_void_ratio(): the frame without a layer of 2 ell along the walls, the
//     material the RVE of the experiments sees); the walls' own layer is looser, and adds
//     ~0.03 to the frame's void ratio of a 20 x 20 sample (measured: 0.249 frame, 0.220
//     interior, 0.216 in the central 60 %).
//  5. Finish: a smooth ramp back to the isotropic stress p_c and relaxation to equilibrium.
//
// Preparation need not be quasi-static (only the end state matters): the cycles use a
// period t0 = cycle_period_ratio t_s much shorter than the alpha4 of the experiments.
//
// compacted_packing is the quick way for large packings (benchmarks): homogeneous
// compressions of the spread tiling instead of gravity and cycles, a number of steps that
// does not grow with the size.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/loading.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/simulation.hpp"
#include "dem/voronoi.hpp"

namespace soilprobe::dem {

/// Which void ratio the densification target applies to.
enum class VoidRatioMeasure {
  Interior,  ///< interior_void_ratio(sim, interior_margin): the bulk, without the wall layer
  Frame,     ///< Simulation::void_ratio(): V_t = W H, the whole frame (paper Eq. "void ratio")
};

struct SamplePreparationOptions {
  int nx = 20, ny = 20;          ///< lattice of the Voronoi generators: nx ny polygons
  std::uint64_t seed = 1;        ///< seed of the generators, orientations and placement
  double confining_pressure = 16e3;   ///< p_c [Pa]
  double cyclic_amplitude = 0.3;      ///< q_c / p_c (the paper: < 0.4)
  double cycle_period_ratio = 200.0;  ///< t0 / t_s of one densification cycle
  double target_void_ratio = 0.22;
  VoidRatioMeasure target_measure = VoidRatioMeasure::Frame;  // the paper's nu (V_t = W H)
  double interior_margin = 2.0;  ///< width of the wall layer left out, in ell
  int max_cycles = 100;  ///< a cap: the target normally ends the cycles (~20 for 400 cells)
  /// mu during the consolidation and during the densification cycles (< 0: the model's mu).
  /// Frictionless preparation is the usual DEM way to reach a dense target: the grains slide
  /// past each other into place, and the model's mu is restored for the final relaxation
  /// (step 5), which freezes the packing (measurements in docs/dem-engine.md).
  double consolidation_friction = 0.0;
  double cycle_friction = 0.0;
  /// Gravity and wall stress during consolidation as a fraction of p_c: a gentle fall keeps
  /// the impact overlaps small; the stress is then ramped smoothly to p_c.
  double consolidation_pressure_ratio = 0.5;
  /// Control parameters during steps 3 and 4: preparation need not be quasi-static, and
  /// damping times alpha1 = alpha2 = 1 (the model: 0.1, 0.5) allow a 10x larger stable step:
  /// DemParameters::largest_stable_dt_ratio is 0.169 / (1 + kappa) ~ 0.034 for Voronoi cells
  /// (kappa <= 4), and dt = 0.01 t_s keeps the same margin (~0.3 of it) that the model's
  /// dt = 0.001 t_s keeps in dense packings (docs/dem-engine.md). The model's own
  /// alpha1..alpha3 and dt are restored for the final relaxation (step 5).
  double preparation_alpha1 = 1.0;
  double preparation_alpha2 = 1.0;
  double preparation_dt_ratio = 0.01;
  EquilibriumCriterion relaxation{1e-2, 1e-2, 1e-2, 5.0, 3000.0};  ///< steps 3 and 5
  double final_relaxation_ratio = 100.0;  ///< longest final relaxation / t_s
  int threads = 1;
  /// Every option the sample depends on (not `threads`: the results do not), e.g. for the
  /// fingerprint of a checkpoint.
  nlohmann::json to_json() const;
};

/// One point of the densification history.
struct DensificationRecord {
  int cycle = 0;
  double time = 0.0;        ///< [s]
  double void_ratio = 0.0;           ///< frame (Simulation::void_ratio)
  double void_ratio_interior = 0.0;  ///< interior_void_ratio(sim, interior_margin)
};

struct PreparedSample {
  Simulation simulation;
  PolygonStatistics statistics;
  double void_ratio_after_consolidation = 0.0;
  double void_ratio_interior_after_consolidation = 0.0;
  std::vector<DensificationRecord> history;
  bool target_reached = false;
  bool final_relaxation_converged = false;
};

/// Called with a stage name and the simulation, every few thousand steps.
using PreparationObserver = std::function<void(const std::string& stage, const Simulation&)>;

/// Runs the whole procedure. Throws InputError for bad options (naming the option) and
/// ComputationError if the dynamics become unstable.
///
/// With a checkpoint (dem/run_checkpoint.hpp; its fingerprint must name the parameters and
/// options) the preparation saves its state, stage and records at most every interval of
/// the checkpoint (at the checks of its relaxations and after each densification cycle), and
/// a preparation that finds a checkpoint of its inputs continues from it: the sample is
/// bit-identical to an uninterrupted preparation's.
PreparedSample prepare_sample(const DemParameters& parameters,
                              const SamplePreparationOptions& options,
                              const PreparationObserver& observer = {},
                              RunCheckpoint* checkpoint = nullptr);

/// Options of compacted_packing.
struct CompactionOptions {
  int nx = 20, ny = 20;              ///< lattice of the Voronoi generators: nx ny polygons
  std::uint64_t seed = 1;            ///< seed of the generators and the orientations
  double confining_pressure = 16e3;  ///< p_c [Pa]
  /// Factor by which the tiling is spread apart before the cells are turned (the room they
  /// need: at 1.25 about 7 % of the cells find no free orientation in 16 tries).
  double spread = 1.25;
  double compaction_friction = 0.0;  ///< mu during the compaction (the model's mu after it)
  double largest_increment = 1e-3;   ///< largest homogeneous compression of one increment
  int steps_per_increment = 20;      ///< dynamics after each increment
  double target_void_ratio = 0.22;   ///< of the frame (Simulation::void_ratio) after compaction
  double longest_pause = 2000.0;     ///< longest wait for the pressure to decay to p_c [t_s]
  double stress_ramp = 50.0;         ///< the walls' ramp to p_c after the pause [t_s]
  /// Control parameters of the compaction and first relaxation (as prepare_sample's).
  double preparation_alpha1 = 1.0;
  double preparation_alpha2 = 1.0;
  double preparation_dt_ratio = 0.01;
  /// Relaxation after the ramp: until the frame's strain rate is below 1e-5 per t_s with
  /// the walls within 1 % of p_c, or 300 t_s.
  EquilibriumCriterion relaxation{1e-2, 1e-2, 1e-2, 5.0, 300.0, 1e-5};
  double final_relaxation_ratio = 20.0;  ///< longest final relaxation at the model's dt / t_s
  int threads = 1;
};

/// What compacted_packing made.
struct CompactedPacking {
  Simulation simulation;  ///< at p_c, the model's parameters, stress-controlled walls
  int unturned = 0;       ///< cells that kept the tiling's orientation
  int increments = 0;     ///< homogeneous compressions of the compaction
  double void_ratio_after_compaction = 0.0;
  RelaxationResult relaxation;  ///< of the final relaxation
};

/// A dense relaxed packing of nx ny Voronoi cells in a number of steps that does not grow
/// with its size (6-9 10^4 steps): for benchmarks and large samples, where the paper's
/// procedure (prepare_sample) takes hours, because its consolidation under gravity and its
/// wall cycles must carry the compaction across the whole sample.
///  1. The tiling spread apart by `spread`, every cell turned at random where it has room.
///  2. Homogeneous compressions of the frame (Simulation::compress_affinely) with a few
///     frictionless steps after each, to the target void ratio; a pause between the fixed
///     walls until the impacts' pressure has decayed to p_c in the bulk and at the walls.
///  3. The model's friction, the walls ramped to p_c under stress control, relaxation until
///     the frame stops; the model's control parameters and a final relaxation.
/// At 16 kPa: frame void ratio 0.207 (N = 400) to 0.211 (25 600), coordination 3.65 to 3.12
/// (the paper's procedure: 0.22 and 4.1 at N = 400, after its densification cycles); from
/// N ~ 6 400 on the frame still creeps when the relaxations end (relaxation.converged false;
/// docs/dem-engine.md, "Compacted packings"). InputError for bad options, naming the option.
CompactedPacking compacted_packing(const DemParameters& parameters, const CompactionOptions& options,
                                   const PreparationObserver& observer = {});

/// The void ratio of the paper's definition, nu = V_t / (V_f - V_0) - 1, over the window of
/// the frame shrunk by `margin` ell on every side: V_t the window's area, V_f the polygons'
/// area inside it (each polygon clipped to the window exactly), V_0 the overlap area of the
/// contacts whose overlap centroid lies inside it. Leaves out the looser layer along the
/// walls (a flat wall cannot be tiled by grains). InputError if the window is empty.
double interior_void_ratio(const Simulation& sim, double margin);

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

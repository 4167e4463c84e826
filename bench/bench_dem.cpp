// DEM step cost: BM_DemStep/<N>/<threads> on dense relaxed packings, the benchmark;
// BM_DemStepTiling/<N>/<threads> on the Voronoi tiling compressed by 0.2 % (every neighbour
// pair in contact: coordination ~5.6, more than any relaxed frictional packing, and every
// contact an edge-to-edge sliver: the stress case of the narrow phase).
//
// The relaxed packings come from compacted_packing (dem/sample_preparation.hpp: the Voronoi
// cells turned at random, compacted by homogeneous compressions, relaxed at p = 16 kPa under
// stress-controlled walls with the model's friction; void ratio ~0.21, coordination 3.1-3.7).
// Preparing one takes 6-9 10^4 steps (7 min at N = 25 600 on two threads), so each is
// prepared once and kept as a state file in the cache folder: $SOILPROBE_BENCH_CACHE, or
// bench-cache/ beside the build's bin/. BM_DemStepSample/<threads> steps a sample made by `soilprobe sample` (the
// paper's procedure, coordination ~4 at N = 400), read from the state file or sample folder
// that SOILPROBE_BENCH_SAMPLE names; without it the benchmark is not registered (the paper's
// procedure takes hours at the larger sizes).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include "common/log.hpp"
#include "dem/broad_phase.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/experiment_state.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/state_file.hpp"

using namespace soilprobe::dem;

namespace {

// Where the relaxed packings are kept.
std::filesystem::path cache_folder() {
  if (const char* env = std::getenv("SOILPROBE_BENCH_CACHE"); env != nullptr && *env != '\0')
    return env;
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() /
         "bench-cache";
}

// A dense relaxed packing of n = side^2 polygons (seed 1), from the cache or prepared and
// saved there (the file name carries a version: a changed preparation gets new files).
const Simulation& relaxed_packing(int n) {
  static std::map<int, std::unique_ptr<Simulation>> cache;
  auto& slot = cache[n];
  if (!slot) {
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
    const std::filesystem::path file =
        cache_folder() / ("compacted-v1-" + std::to_string(side) + "x" + std::to_string(side) + "-seed1.state");
    if (std::filesystem::exists(file)) {
      try {
        slot = std::make_unique<Simulation>(load_state(file));
      } catch (const std::exception& e) {
        spdlog::warn("bench: {} unreadable ({}), preparing it again", file.string(), e.what());
      }
    }
    if (!slot) {
      spdlog::info("bench: preparing the relaxed packing of {} polygons (once; kept in {})", n,
                   file.string());
      CompactionOptions o;
      o.nx = o.ny = side;
      o.threads = 2;
      slot = std::make_unique<Simulation>(compacted_packing(DemParameters{}, o).simulation);
      save_state(*slot, file);
    }
  }
  return *slot;
}

const Simulation& compressed_tiling_packing(int n) {
  static std::map<int, std::unique_ptr<Simulation>> cache;
  auto& slot = cache[n];
  if (!slot) {
    const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
    DemParameters p;
    auto sim = std::make_unique<Simulation>(compressed_tiling(p, side, side, 1, 0.002));
    sim->set_axis_control(Axis::X, AxisControl::constant_stress(16e3));
    sim->set_axis_control(Axis::Y, AxisControl::constant_stress(16e3));
    sim->advance(200);  // let the contact network and the broad phase settle
    slot = std::move(sim);
  }
  return *slot;
}

// The timed loop: one DEM step per iteration on `threads` threads, with the counters.
void time_steps(benchmark::State& state, Simulation& sim, int threads) {
  sim.set_threads(threads);
  const std::int64_t certified_before = sim.certified_evaluations();
  const std::int64_t separated_before = sim.certified_separations();
  for (auto _ : state) sim.step();
  // Per step: the contacts whose topology check a certificate shortened.
  state.counters["certified"] =
      static_cast<double>(sim.certified_evaluations() - certified_before) /
      static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  // Per step: the pairs apart whose narrow phase a certificate skipped.
  state.counters["separated"] =
      static_cast<double>(sim.certified_separations() - separated_before) /
      static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.size(), benchmark::Counter::kIsRate);
  state.counters["contacts"] = sim.contact_count();
  // The contacts the narrow phase evaluates from their remembered topology (the fast path).
  int with_topology = 0;
  for (const auto& spring : sim.state().springs) with_topology += spring.topology.known();
  state.counters["with_topology"] = with_topology;
  state.counters["particles"] = sim.size();
  state.counters["threads"] = threads;
}

void BM_DemStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Simulation sim = relaxed_packing(n);
  time_steps(state, sim, threads);
}

void BM_DemStepTiling(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Simulation sim = compressed_tiling_packing(n);
  time_steps(state, sim, threads);
}

// The tiling without topology certificates (every remembered topology checked in full):
// what the certificates save, measured in one binary.
void BM_DemStepTilingNoCertificates(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Simulation sim = compressed_tiling_packing(n);
  sim.set_topology_certificates(false);
  time_steps(state, sim, 1);
}

void BM_DemStepSample(benchmark::State& state, const std::filesystem::path& path) {
  static std::unique_ptr<Simulation> loaded;
  if (!loaded) {
    try {
      loaded = std::make_unique<Simulation>(load_experiment_state(path, "SOILPROBE_BENCH_SAMPLE"));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
  Simulation sim = *loaded;
  const int threads = static_cast<int>(state.range(0));
  sim.set_topology_certificates(state.range(1) != 0);
  time_steps(state, sim, threads);
}

// The narrow phase alone over the broad-phase candidates of the relaxed packing of N
// polygons, in slot order, the geometry frozen (so every contact takes its certified path
// and every pair apart its hint or box after the first calls), per candidate:
//   layout 0: all candidates, each pair on the packing's own polygons;
//   layout 1: the first 1 400 candidates (about those of N = 400) repeated to the same
//             count, each repetition on its own copy of the polygons: the same number of
//             calls and the same memory, but a sequence of outcomes that repeats every
//             1 400 calls.
// Equal times would mean the cost per candidate does not depend on N; layout 1 faster than
// layout 0 at large N means the processor learns a repeating sequence of outcomes (the
// branch predictor) and not that memory is short (docs/dem-engine.md, Performance,
// "Session 18": 30.7 against 35.9 ns at N = 25 600, 29-30 ns at N = 400).
void BM_NarrowPhaseCandidates(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool repeated = state.range(1) != 0;
  const Simulation& sim = relaxed_packing(n);
  struct Placed {
    std::vector<Eigen::Vector2d> vertices;
    PolygonBounds bounds;
  };
  std::vector<Eigen::Vector2d> centre(static_cast<std::size_t>(n));
  std::vector<double> radius(static_cast<std::size_t>(n));
  std::vector<Placed> placed(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const std::size_t uk = static_cast<std::size_t>(k);
    centre[uk] = sim.position(k);
    radius[uk] = sim.shape(k).bounding_radius;
    placed[uk].vertices = sim.vertices(k);
    placed[uk].bounds = polygon_bounds(placed[uk].vertices.data(), static_cast<int>(placed[uk].vertices.size()));
  }
  BroadPhase broad(sim.parameters().verlet_skin_ratio * sim.parameters().ell);
  broad.build(centre, radius);
  const auto& pairs = broad.pairs();
  const std::size_t prefix = std::min<std::size_t>(pairs.size(), 1400);
  const std::size_t copies = repeated ? pairs.size() / prefix : 1;
  std::vector<std::vector<Placed>> polygons(copies, placed);
  struct Candidate {
    const Placed* a = nullptr;
    const Placed* b = nullptr;
    bool apart_by_circles = false;
    int hint = -1;
    ContactTopology topology;
    TopologyCertificate certificate;
  };
  std::vector<Candidate> candidates;
  for (std::size_t c = 0; c < copies; ++c)
    for (std::size_t q = 0; q < (repeated ? prefix : pairs.size()); ++q) {
      const std::size_t i = static_cast<std::size_t>(pairs[q].i), j = static_cast<std::size_t>(pairs[q].j);
      const double reach = radius[i] + radius[j];
      Candidate candidate;
      candidate.a = &polygons[c][i];
      candidate.b = &polygons[c][j];
      candidate.apart_by_circles = (centre[j] - centre[i]).squaredNorm() >= reach * reach;
      candidates.push_back(candidate);
    }
  double sum = 0.0;
  auto evaluate_all = [&] {
    for (Candidate& c : candidates) {
      if (c.apart_by_circles) continue;  // as the step's pair loop does before the narrow phase
      const ConvexOverlap ov = convex_overlap(
          c.a->vertices.data(), static_cast<int>(c.a->vertices.size()), c.a->bounds,
          c.b->vertices.data(), static_cast<int>(c.b->vertices.size()), c.b->bounds, &c.hint,
          &c.topology, &c.certificate);
      sum += ov.area;
    }
  };
  evaluate_all();  // topologies, hints and certificates as a running packing has them
  evaluate_all();
  for (auto _ : state) {
    evaluate_all();
    benchmark::DoNotOptimize(sum);
  }
  state.counters["candidates"] = static_cast<double>(candidates.size());
  state.counters["ns_per_candidate"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(candidates.size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(candidates.size()));
}

// C copies of the relaxed packing of N polygons, each its own Simulation, stepped in turn on
// one thread: the memory a step streams through is that of C N polygons, while the sequence
// of branch outcomes is that of N polygons repeated C times (the copies stay identical). Per
// particle-step, equal to BM_DemStep/N means the larger packing's extra cost is not memory.
void BM_DemStepCopies(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int copies = static_cast<int>(state.range(1));
  std::vector<Simulation> sims(static_cast<std::size_t>(copies), relaxed_packing(n));
  for (Simulation& s : sims) s.set_threads(1);
  for (auto _ : state)
    for (Simulation& s : sims) s.step();
  state.counters["ns_per_particle_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * n * copies,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

const bool sample_benchmark_registered = [] {
  const char* path = std::getenv("SOILPROBE_BENCH_SAMPLE");
  if (path == nullptr || *path == '\0') return false;
  benchmark::RegisterBenchmark("BM_DemStepSample", BM_DemStepSample, std::filesystem::path(path))
      ->Args({1, 1})
      ->Args({2, 1})
      ->Args({1, 0})
      ->ArgNames({"threads", "certificates"})
      ->Unit(benchmark::kMicrosecond)
      ->UseRealTime();
  return true;
}();

}  // namespace

BENCHMARK(BM_DemStep)
    ->ArgsProduct({{400, 1600, 6400, 25600}, {1, 2}})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_DemStepTiling)
    ->ArgsProduct({{400, 1600, 6400, 25600}, {1, 2}})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_NarrowPhaseCandidates)
    ->ArgsProduct({{400, 6400, 25600}, {0, 1}})
    ->ArgNames({"N", "repeated"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DemStepCopies)
    ->Args({400, 1})
    ->Args({400, 64})
    ->Args({1600, 1})
    ->Args({1600, 16})
    ->Args({6400, 1})
    ->Args({6400, 4})
    ->ArgNames({"N", "copies"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_DemStepTilingNoCertificates)
    ->Arg(400)
    ->Arg(6400)
    ->ArgName("N")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

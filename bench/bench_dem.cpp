// DEM step cost on dense packings: BM_DemStep/<N>/<threads>. The packing is the Voronoi
// tiling compressed by 0.2 % inside stress-controlled walls (every neighbour pair in
// contact: coordination ~5.6, more than any relaxed frictional packing), built once per size
// and cached. BM_DemStepSample/<threads> steps a sample made by `soilprobe sample` (the
// paper's procedure; coordination ~4 at N = 400), read from the state file or sample folder
// that SOILPROBE_BENCH_SAMPLE names; without it the benchmark is not registered (a sample
// takes minutes to prepare, too long for a benchmark's setup).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include "dem/sample_preparation.hpp"
#include "dem/experiment_state.hpp"

using namespace soilprobe::dem;

namespace {

const Simulation& dense_packing(int n) {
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
  for (auto _ : state) sim.step();
  // Per step: the contacts whose topology check a certificate shortened.
  state.counters["certified"] =
      static_cast<double>(sim.certified_evaluations() - certified_before) /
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
  Simulation sim = dense_packing(n);
  time_steps(state, sim, threads);
}

// The same without topology certificates (every remembered topology checked in full): what
// the certificates save, measured in one binary.
void BM_DemStepNoCertificates(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Simulation sim = dense_packing(n);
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
BENCHMARK(BM_DemStepNoCertificates)
    ->Arg(400)
    ->Arg(6400)
    ->ArgName("N")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

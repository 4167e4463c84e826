// Benchmarks of the deal.II FE biaxial demo (fem_demo/, docs/fem-demo.md). Built into
// soilprobe-bench only with SOILPROBE_WITH_DEALII (bench/CMakeLists.txt).
//  * BM_FemAssembly/NXxNY        one assembly pass of the Newton system: the material update
//                                at every quadrature point (Drucker-Prager, plastic), the
//                                Q2 element matrices B^T D B and residuals, and the
//                                addition into the Trilinos matrix. Counters: cells/s and
//                                qp_updates/s (material updates per second).
//  * BM_FemNewtonIteration/NXxNY one Newton iteration: that assembly plus the sparse direct
//                                solve (KLU, factorization included) of the correction.
// The state is the initial sigma = -p I plus one tangent step to 0.5 % axial strain (past
// the Drucker-Prager yield point with the default props at 160 kPa, which the FE curve
// reaches between 0.2 and 0.3 %), so every update is a plastic return from the committed
// state. One MPI rank.
#include <benchmark/benchmark.h>

#include <memory>

#include "constitutive/material_registry.hpp"
#include "fem_demo/biaxial_problem.hpp"

namespace {

using soilprobe::fem::BiaxialOptions;
using soilprobe::fem::BiaxialProblem;

std::unique_ptr<BiaxialProblem> make_problem(const soilprobe::constitutive::Material& law,
                                             int nx, int ny) {
  BiaxialOptions o;
  o.nx = nx;
  o.ny = ny;
  o.degree = 2;
  o.lateral_pressure = 160e3;
  auto p = std::make_unique<BiaxialProblem>(law, o);
  p->prepare_benchmark(0.005);
  return p;
}

void set_counters(benchmark::State& state, int nx, int ny, const BiaxialProblem& p) {
  const double cells = static_cast<double>(nx) * ny;
  state.counters["cells/s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["qp_updates/s"] =
      benchmark::Counter(p.n_quadrature_points(), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cells"] = cells;
}

void BM_FemAssembly(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1));
  const auto law = soilprobe::constitutive::make_material("drucker-prager", "");
  auto p = make_problem(*law, nx, ny);
  for (auto _ : state) benchmark::DoNotOptimize(p->benchmark_assembly());
  set_counters(state, nx, ny, *p);
}

void BM_FemNewtonIteration(benchmark::State& state) {
  const int nx = static_cast<int>(state.range(0)), ny = static_cast<int>(state.range(1));
  const auto law = soilprobe::constitutive::make_material("drucker-prager", "");
  auto p = make_problem(*law, nx, ny);
  for (auto _ : state) benchmark::DoNotOptimize(p->benchmark_newton_iteration());
  set_counters(state, nx, ny, *p);
}

BENCHMARK(BM_FemAssembly)->ArgNames({"nx", "ny"})->Args({16, 32})->Args({32, 64})->Args({64, 128})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FemNewtonIteration)->ArgNames({"nx", "ny"})->Args({16, 32})->Args({32, 64})
    ->Unit(benchmark::kMillisecond);

}  // namespace

// DEM geometry hot loops: the narrow phase (one contact evaluation) and the broad-phase
// rebuild. The lead quotes BM_ConvexOverlap's time per contact evaluation.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "dem/broad_phase.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/polygon.hpp"
#include "dem/random.hpp"
#include "dem/voronoi.hpp"

namespace {

using soilprobe::dem::PolygonShape;
using V = Eigen::Vector2d;

// Realistic contacts: neighbouring Voronoi cells (ell = 1) pushed into each other by
// 0.5..3 % of ell and rotated by up to ±0.05 rad, as in a dense relaxed packing.
struct ContactSet {
  std::vector<std::vector<V>> a, b;
};

// Pairs of the cells of a 20 x 20 Voronoi tiling whose centres lie within `max_distance`:
// b moved towards a along the centre line by uniform(push_lo, push_hi), both rotated by up to
// ±0.05 rad; those for which keep(a, b) holds.
template <class Keep>
ContactSet voronoi_pairs(double max_distance, double push_lo, double push_hi, std::uint64_t seed,
                         Keep keep) {
  ContactSet s;
  const auto cells = soilprobe::dem::periodic_voronoi_cells(20, 20, 1.0, 1);
  soilprobe::dem::Random rng(seed);
  std::vector<PolygonShape> shapes;
  std::vector<V> centres(cells.size());
  for (std::size_t k = 0; k < cells.size(); ++k) {
    shapes.push_back(soilprobe::dem::make_polygon_shape(cells[k], &centres[k]));
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t j = i + 1; j < cells.size(); ++j) {
      if ((centres[i] - centres[j]).norm() > max_distance) continue;
      std::vector<V> a(shapes[i].size()), b(shapes[j].size());
      const V d = (centres[j] - centres[i]).normalized() * rng.uniform(push_lo, push_hi);
      soilprobe::dem::place_vertices(shapes[i], centres[i], rng.uniform(-0.05, 0.05), a.data());
      soilprobe::dem::place_vertices(shapes[j], centres[j] - d, rng.uniform(-0.05, 0.05), b.data());
      if (keep(a, b)) {
        s.a.push_back(a);
        s.b.push_back(b);
      }
    }
  }
  return s;
}

bool overlapping(const std::vector<V>& a, const std::vector<V>& b) {
  return soilprobe::dem::convex_overlap(a.data(), static_cast<int>(a.size()), b.data(),
                                        static_cast<int>(b.size()))
             .area > 0.0;
}

const ContactSet& voronoi_contacts() {
  static const ContactSet set = voronoi_pairs(1.5, 0.005, 0.03, 2, overlapping);
  return set;
}

// The bounds of every polygon of a set, as the DEM step precomputes them.
struct SetBounds {
  std::vector<soilprobe::dem::PolygonBounds> a, b;
};
SetBounds bounds_of(const ContactSet& s) {
  SetBounds out;
  for (std::size_t k = 0; k < s.a.size(); ++k) {
    out.a.push_back(soilprobe::dem::polygon_bounds(s.a[k].data(), static_cast<int>(s.a[k].size())));
    out.b.push_back(soilprobe::dem::polygon_bounds(s.b[k].data(), static_cast<int>(s.b[k].size())));
  }
  return out;
}

void BM_ConvexOverlap(benchmark::State& state) {
  const ContactSet& s = voronoi_contacts();
  const std::size_t n = s.a.size();
  std::size_t k = 0;
  for (auto _ : state) {
    const auto o = soilprobe::dem::convex_overlap(s.a[k].data(), static_cast<int>(s.a[k].size()),
                                                  s.b[k].data(), static_cast<int>(s.b[k].size()));
    benchmark::DoNotOptimize(o);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["contacts_in_set"] = static_cast<double>(n);
}
BENCHMARK(BM_ConvexOverlap);

// The same contacts in a random order that never repeats within the predictor's reach: a
// DEM step evaluates its contacts in the same order every step, and a branch predictor
// that remembers long histories learns the whole sequence of ~1000 contacts (N = 400) but
// not of ~5000 (N = 1600). The difference to BM_ConvexOverlap is what that learning is
// worth, the reason BM_DemStep's cost per contact jumps between N = 400 and 1600 and then
// stays flat (docs/dem-engine.md, "Performance").
void BM_ConvexOverlapShuffled(benchmark::State& state) {
  const ContactSet& s = voronoi_contacts();
  const std::size_t n = s.a.size();
  std::vector<std::uint32_t> order(1u << 20);
  soilprobe::dem::Random rng(7);
  for (auto& k : order) k = static_cast<std::uint32_t>(rng.uniform(0.0, static_cast<double>(n))) % n;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = order[i];
    const auto o = soilprobe::dem::convex_overlap(s.a[k].data(), static_cast<int>(s.a[k].size()),
                                                  s.b[k].data(), static_cast<int>(s.b[k].size()));
    benchmark::DoNotOptimize(o);
    if (++i == order.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ConvexOverlapShuffled);

// The DEM's two ways of evaluating the same contacts, with the bounds precomputed as the
// step does (once per polygon): the clip (bounding circle, separating-edge hint), and the
// evaluation from the overlap topology each contact keeps from its last step (what a DEM
// step does for nearly every contact; the first pass finds the topologies). The ratio of the
// two is the narrow phase's gain from the topology.
void overlap_dem_path(benchmark::State& state, bool with_topology) {
  const ContactSet& s = voronoi_contacts();
  const std::size_t n = s.a.size();
  const SetBounds bounds = bounds_of(s);
  const auto& ba = bounds.a;
  const auto& bb = bounds.b;
  std::vector<int> hint(n, -1);
  std::vector<soilprobe::dem::ContactTopology> topology(n);
  std::size_t k = 0;
  for (auto _ : state) {
    const auto o = soilprobe::dem::convex_overlap(
        s.a[k].data(), static_cast<int>(s.a[k].size()), ba[k], s.b[k].data(),
        static_cast<int>(s.b[k].size()), bb[k], &hint[k], with_topology ? &topology[k] : nullptr);
    benchmark::DoNotOptimize(o);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  std::size_t known = 0;
  for (const auto& t : topology) known += t.known();
  state.counters["with_topology"] = static_cast<double>(known);
}
void BM_ConvexOverlapClip(benchmark::State& state) { overlap_dem_path(state, false); }
void BM_ConvexOverlapTopology(benchmark::State& state) { overlap_dem_path(state, true); }
BENCHMARK(BM_ConvexOverlapClip);
BENCHMARK(BM_ConvexOverlapTopology);

// The certified evaluation (certified_overlap) of the same contacts, each with the certificate
// its full check made and no motion since: what a DEM step does for nearly every contact of a
// relaxed packing (docs/dem-geometry.md, "Certified topologies").
void BM_ConvexOverlapCertified(benchmark::State& state) {
  const ContactSet& s = voronoi_contacts();
  const std::size_t n = s.a.size();
  const SetBounds bounds = bounds_of(s);
  std::vector<soilprobe::dem::ContactTopology> topology(n);
  std::vector<soilprobe::dem::TopologyCertificate> certificate(n);
  std::size_t certified = 0;
  for (std::size_t k = 0; k < n; ++k) {
    int hint = -1;
    soilprobe::dem::convex_overlap(s.a[k].data(), static_cast<int>(s.a[k].size()), bounds.a[k],
                                   s.b[k].data(), static_cast<int>(s.b[k].size()), bounds.b[k],
                                   &hint, &topology[k], &certificate[k]);
    certified += topology[k].known() && certificate[k].valid();
  }
  std::size_t k = 0;
  soilprobe::dem::ConvexOverlap o;
  for (auto _ : state) {
    const bool ok = soilprobe::dem::certified_overlap(
        s.a[k].data(), static_cast<int>(s.a[k].size()), bounds.a[k], s.b[k].data(),
        static_cast<int>(s.b[k].size()), bounds.b[k], topology[k], certificate[k], &o);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(o);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["certified"] = static_cast<double>(certified);
  state.counters["contacts"] = static_cast<double>(n);
}
BENCHMARK(BM_ConvexOverlapCertified);

// A miss that survives the bounding-circle test but not the bounding boxes (a typical
// skin candidate).
void BM_ConvexOverlapMiss(benchmark::State& state) {
  const ContactSet& s = voronoi_contacts();
  const std::size_t n = s.a.size();
  std::size_t k = 0;
  std::vector<std::vector<V>> shifted = s.b;
  for (std::size_t i = 0; i < n; ++i) {
    const V d = (soilprobe::dem::polygon_centroid(s.b[i].data(), static_cast<int>(s.b[i].size())) -
                 soilprobe::dem::polygon_centroid(s.a[i].data(), static_cast<int>(s.a[i].size())))
                    .normalized() * 0.1;
    for (auto& v : shifted[i]) v += d;
  }
  for (auto _ : state) {
    const auto o = soilprobe::dem::convex_overlap(s.a[k].data(), static_cast<int>(s.a[k].size()),
                                                  shifted[k].data(), static_cast<int>(shifted[k].size()));
    benchmark::DoNotOptimize(o);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ConvexOverlapMiss);

// Candidates that stay apart: the pairs of the same Voronoi cells whose bounding boxes overlap
// but whose polygons do not (neighbours-of-neighbours, and neighbours pulled apart by up to
// 3 % of ell), evaluated as the DEM step does (bounds precomputed). `hints:1` keeps each pair's
// separating-edge hint from call to call, as the step does; `hints:0` clears it before every
// call, so each pair takes the clip (bounding circle, cuts until empty) and the search for a
// separating line. Counters: the share of pairs whose hint is an edge of a (kSeparatingEdgeOfA
// + k) and of pairs without one.
void BM_ConvexOverlapApart(benchmark::State& state) {
  namespace dem = soilprobe::dem;
  static const ContactSet apart =
      voronoi_pairs(2.2, -0.03, 0.03, 3, [](const std::vector<V>& a, const std::vector<V>& b) {
        const dem::PolygonBounds ba = dem::polygon_bounds(a.data(), static_cast<int>(a.size()));
        const dem::PolygonBounds bb = dem::polygon_bounds(b.data(), static_cast<int>(b.size()));
        const bool boxes_meet =
            ba.lo_x < bb.hi_x && bb.lo_x < ba.hi_x && ba.lo_y < bb.hi_y && bb.lo_y < ba.hi_y;
        return boxes_meet && !overlapping(a, b);
      });
  const bool keep_hints = state.range(0) != 0;
  const std::size_t n = apart.a.size();
  const SetBounds bounds = bounds_of(apart);
  const auto& ba = bounds.a;
  const auto& bb = bounds.b;
  std::vector<int> hint(n, -1);
  std::size_t k = 0;
  for (auto _ : state) {
    if (!keep_hints) hint[k] = -1;
    const auto o = dem::convex_overlap(apart.a[k].data(), static_cast<int>(apart.a[k].size()), ba[k],
                                       apart.b[k].data(), static_cast<int>(apart.b[k].size()), bb[k],
                                       &hint[k]);
    benchmark::DoNotOptimize(o);
    if (++k == n) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  double on_a = 0, none = 0;
  for (const int h : hint) {
    on_a += h >= dem::kSeparatingEdgeOfA;
    none += h < 0;
  }
  state.counters["pairs"] = static_cast<double>(n);
  state.counters["hint_on_a"] = on_a / static_cast<double>(n);
  state.counters["no_hint"] = none / static_cast<double>(n);
}
BENCHMARK(BM_ConvexOverlapApart)->Arg(1)->Arg(0)->ArgName("hints");

void BM_PlaceVertices(benchmark::State& state) {
  const auto cells = soilprobe::dem::periodic_voronoi_cells(4, 4, 1.0, 3);
  V c;
  const PolygonShape shape = soilprobe::dem::make_polygon_shape(cells[5], &c);
  V out[soilprobe::dem::kMaxPolygonVertices];
  double phi = 0.0;
  for (auto _ : state) {
    soilprobe::dem::place_vertices(shape, c, phi, out);
    benchmark::DoNotOptimize(out);
    phi += 1e-3;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlaceVertices);

// Broad-phase rebuild on a dense jittered packing of N grains (bounding radii of Voronoi
// cells, skin 0.2 ell).
void BM_BroadPhaseBuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  int side = 1;
  while (side * side < n) ++side;
  const auto gens = soilprobe::dem::lattice_generators(side, side, 1.0, 4);
  std::vector<double> radii(gens.size());
  soilprobe::dem::Random rng(5);
  for (double& r : radii) r = rng.uniform(0.55, 0.8);
  soilprobe::dem::BroadPhase bp(0.2);
  for (auto _ : state) {
    bp.build(gens, radii);
    benchmark::DoNotOptimize(bp.pairs().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(gens.size()));
  state.counters["pairs"] = static_cast<double>(bp.pairs().size());
  state.counters["time_per_particle"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(gens.size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BroadPhaseBuild)->Arg(400)->Arg(1600)->Arg(6400)->Arg(25600)->Unit(benchmark::kMicrosecond);

// The per-step check of the Verlet list (called every DEM step).
void BM_BroadPhaseNeedsRebuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  int side = 1;
  while (side * side < n) ++side;
  auto gens = soilprobe::dem::lattice_generators(side, side, 1.0, 4);
  const std::vector<double> radii(gens.size(), 0.7);
  soilprobe::dem::BroadPhase bp(0.2);
  bp.build(gens, radii);
  for (auto& x : gens) x += V(0.01, -0.02);  // moved, but less than skin/2
  for (auto _ : state) {
    benchmark::DoNotOptimize(bp.needs_rebuild(gens));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(gens.size()));
}
BENCHMARK(BM_BroadPhaseNeedsRebuild)->Arg(400)->Arg(25600)->Unit(benchmark::kMicrosecond);

void BM_VoronoiCells(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto cells = soilprobe::dem::periodic_voronoi_cells(side, side, 1.0, 6);
    benchmark::DoNotOptimize(cells.data());
  }
  state.SetItemsProcessed(state.iterations() * side * side);
}
BENCHMARK(BM_VoronoiCells)->Arg(20)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace

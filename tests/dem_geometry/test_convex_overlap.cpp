// convex_overlap: area and centroid against exact rational arithmetic, over thousands of
// random pairs and the degenerate configurations the DEM runs into.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <sstream>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/polygon.hpp"
#include "dem/random.hpp"
#include "dem/voronoi.hpp"
#include "exact_overlap.hpp"
#include "geometry_fixtures.hpp"

using namespace soilprobe::dem;
using soilprobe::dem::reference::exact_overlap;
using soilprobe::dem::reference::random_convex_polygon;
using V = Eigen::Vector2d;

namespace {

double area_of(const std::vector<V>& p) { return polygon_signed_area(p.data(), static_cast<int>(p.size())); }

ConvexOverlap overlap(const std::vector<V>& a, const std::vector<V>& b) {
  return convex_overlap(a.data(), static_cast<int>(a.size()), b.data(), static_cast<int>(b.size()));
}

// Compares area and first moment with the exact values, relative to the smaller polygon's
// area (and its size for the moment). Returns the exact result for further checks.
reference::ExactOverlap expect_matches_exact(const std::vector<V>& a, const std::vector<V>& b,
                                           double rel_tol = 1e-12) {
  const ConvexOverlap o = overlap(a, b);
  const reference::ExactOverlap ex = exact_overlap(a, b);
  const double scale = std::min(area_of(a), area_of(b));
  const double size = std::sqrt(scale);
  EXPECT_TRUE(std::isfinite(o.area) && std::isfinite(o.centroid.x()) && std::isfinite(o.centroid.y()));
  EXPECT_TRUE(std::isfinite(o.contact_line.x()) && std::isfinite(o.contact_line.y()));
  EXPECT_NEAR(o.area, ex.area_d(), rel_tol * scale);
  // First moment A * centroid: well conditioned also for slivers.
  const V m = o.area * o.centroid;
  EXPECT_NEAR((m - ex.first_moment_d()).norm(), 0.0, rel_tol * scale * (size + o.centroid.norm()));
  if (o.area > 0.0) {
    EXPECT_GT(o.contact_line.norm(), 0.0);
  } else {
    EXPECT_EQ(o.contact_line.norm(), 0.0);
  }
  return ex;
}

// Two results with the same bits.
bool same(const ConvexOverlap& x, const ConvexOverlap& y) {
  return x.area == y.area && x.centroid == y.centroid && x.contact_line == y.contact_line &&
         x.n_crossings == y.n_crossings && x.fallback == y.fallback;
}

// Both polygons to the last digit, for failure messages.
std::string polygons_text(const std::vector<V>& a, const std::vector<V>& b) {
  std::ostringstream o;
  o.precision(17);
  o << "\na:";
  for (const V& v : a) o << " (" << v.x() << ", " << v.y() << ")";
  o << "\nb:";
  for (const V& v : b) o << " (" << v.x() << ", " << v.y() << ")";
  return o.str();
}
std::string describe_pair(const std::vector<V>& a, const std::vector<V>& b, int trial) {
  return " trial " + std::to_string(trial) + polygons_text(a, b);
}
// Every separating-edge hint of a pair of an na-gon a and an nb-gon b: none (-1), each edge of
// b (k), each edge of a (kSeparatingEdgeOfA + k).
std::vector<int> every_hint(int na, int nb) {
  std::vector<int> hints = {-1};
  for (int k = 0; k < nb; ++k) hints.push_back(k);
  for (int k = 0; k < na; ++k) hints.push_back(kSeparatingEdgeOfA + k);
  return hints;
}
std::vector<V> translated(const std::vector<V>& p, const V& d) {
  std::vector<V> q = p;
  for (auto& v : q) v += d;
  return q;
}

std::vector<V> square(double x0, double y0, double side) {
  return {V(x0, y0), V(x0 + side, y0), V(x0 + side, y0 + side), V(x0, y0 + side)};
}

// The setting of the tests that put a corner of b beyond an edge of a: a random convex
// polygon a near the origin or far from it (offset 0, 1e3 or 1e6 by trial), one of its edges
// p0 -> p0 + e, and that edge's outward unit normal.
struct EdgeOfA {
  double scale = 1.0;  // 1 + the offset: the coordinates' magnitude
  std::vector<V> a;
  int na = 0, k = 0;
  V p0, e, out;
};
EdgeOfA random_edge_of_a(Random& rng, int trial) {
  EdgeOfA c;
  const double offset = trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? 1e3 : 1e6);
  const V shift(offset * rng.uniform(0.5, 1.0), offset * rng.uniform(-1.0, -0.5));
  c.na = 3 + static_cast<int>(rng.below(10));
  c.a = random_convex_polygon(rng, c.na, shift, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
  c.k = static_cast<int>(rng.below(static_cast<unsigned>(c.na)));
  c.p0 = c.a[static_cast<std::size_t>(c.k)];
  c.e = c.a[static_cast<std::size_t>((c.k + 1) % c.na)] - c.p0;
  c.out = V(c.e.y(), -c.e.x()).normalized();
  c.scale = 1.0 + offset;
  return c;
}
// The unit vector at `angle` from `out` (counter-clockwise).
V turned(const V& out, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return V(c * out.x() - s * out.y(), s * out.x() + c * out.y());
}

}  // namespace

TEST(ConvexOverlap, RandomPairsMatchExactRationalArithmetic) {
  Random rng(20260101);
  int overlapping = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int na = 3 + static_cast<int>(rng.below(8)), nb = 3 + static_cast<int>(rng.below(8));
    const V ca(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const auto a = random_convex_polygon(rng, na, ca, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
    const V cb = ca + V(rng.uniform(-1.6, 1.6), rng.uniform(-1.6, 1.6));
    const auto b = random_convex_polygon(rng, nb, cb, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
    const auto ex = expect_matches_exact(a, b);
    if (ex.area > 0) ++overlapping;
    // The crossing count and the contact line agree with the exact ones for generic pairs.
    const ConvexOverlap o = overlap(a, b);
    if (ex.area > 0 && ex.n_crossings >= 2 && !o.fallback) {
      EXPECT_EQ(o.n_crossings, ex.n_crossings);
      EXPECT_NEAR((o.contact_line - ex.contact_line_d()).norm(), 0.0, 1e-12);
    }
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  EXPECT_GT(overlapping, 1200);  // the sample exercises real overlaps, not only misses
}

TEST(ConvexOverlap, VoronoiNeighboursAtDemOverlapsMatchExact) {
  // The realistic case: neighbouring Voronoi cells (they share an edge exactly), pushed
  // into each other by 0..5 % of ell and rotated slightly, as in a dense packing.
  const auto cells = periodic_voronoi_cells(12, 12, 1.0, 7);
  Random rng(11);
  int tested = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t j = i + 1; j < cells.size(); ++j) {
      V ci, cj;
      const PolygonShape si = make_polygon_shape(cells[i], &ci);
      const PolygonShape sj = make_polygon_shape(cells[j], &cj);
      if ((ci - cj).norm() > 1.6) continue;
      for (int rep = 0; rep < 3; ++rep) {
        const V d = (cj - ci).normalized() * rng.uniform(0.0, 0.05);
        std::vector<V> a(si.size()), b(sj.size());
        place_vertices(si, ci, rng.uniform(-0.02, 0.02), a.data());
        place_vertices(sj, cj - d, rng.uniform(-0.02, 0.02), b.data());
        expect_matches_exact(a, b);
        ++tested;
      }
    }
  }
  EXPECT_GT(tested, 500);
}

TEST(ConvexOverlap, DisjointAndFarApartGiveZero) {
  const auto a = square(0, 0, 1);
  const ConvexOverlap far = overlap(a, square(100, 100, 1));
  EXPECT_EQ(far.area, 0.0);
  EXPECT_EQ(far.n_crossings, 0);
  EXPECT_EQ(far.contact_line, V::Zero());
  // Bounding boxes overlap but the polygons do not (diagonal gap).
  const std::vector<V> t1 = {V(0, 0), V(1, 0), V(0, 1)};
  const std::vector<V> t2 = {V(1, 1), V(0.1, 1), V(1, 0.1)};
  const ConvexOverlap gap = overlap(t1, t2);
  EXPECT_EQ(gap.area, 0.0);
  EXPECT_EQ(gap.normal(), V::Zero());
}

TEST(ConvexOverlap, TouchingEdgesAndSharedVerticesHaveNoArea) {
  const auto a = square(0, 0, 1);
  for (const auto& b : {square(1, 0, 1), square(1, 0.3, 1), square(1, 1, 1), square(0, 1, 1),
                        square(-1, -1, 1)}) {
    expect_matches_exact(a, b);
    const ConvexOverlap o = overlap(a, b);
    EXPECT_EQ(o.area, 0.0);
    EXPECT_TRUE(std::isfinite(o.centroid.x()) && std::isfinite(o.centroid.y()));
  }
  // A rotated square touching with a vertex on an edge.
  const std::vector<V> diamond = {V(1.0, 0.5), V(1.5, 0.0), V(2.0, 0.5), V(1.5, 1.0)};
  EXPECT_EQ(overlap(a, diamond).area, 0.0);
  EXPECT_EQ(overlap(diamond, a).area, 0.0);
}

TEST(ConvexOverlap, CollinearEdgesAndContainmentAreExact) {
  const auto a = square(0, 0, 1);
  // Shifted along x: top and bottom edges collinear.
  {
    const auto b = square(0.75, 0, 1);
    expect_matches_exact(a, b);
    const ConvexOverlap o = overlap(a, b);
    EXPECT_DOUBLE_EQ(o.area, 0.25);
    EXPECT_NEAR((o.centroid - V(0.875, 0.5)).norm(), 0.0, 1e-15);
  }
  // One inside the other (both orders), including a shared edge.
  for (const auto& small : {square(0.25, 0.25, 0.5), square(0.0, 0.25, 0.5)}) {
    expect_matches_exact(a, small);
    expect_matches_exact(small, a);
    EXPECT_DOUBLE_EQ(overlap(a, small).area, 0.25);
    EXPECT_DOUBLE_EQ(overlap(small, a).area, 0.25);
  }
}

TEST(ConvexOverlap, IdenticalAndNearlyIdenticalPolygons) {
  Random rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const auto a = random_convex_polygon(rng, 3 + static_cast<int>(rng.below(8)), V(rng.uniform(-5, 5), rng.uniform(-5, 5)), 0.5, 0.4);
    const double area_a = area_of(a);
    {
      const ConvexOverlap o = overlap(a, a);
      EXPECT_NEAR(o.area, area_a, 1e-13 * area_a);
      EXPECT_TRUE(o.fallback);
      EXPECT_NEAR(o.normal().norm(), 1.0, 1e-14);
    }
    // 1e-12 perturbations of every vertex (they stay convex: the polygon is well shaped).
    std::vector<V> b = a;
    for (auto& v : b) v += 1e-12 * V(rng.uniform(-1, 1), rng.uniform(-1, 1));
    expect_matches_exact(a, b);
    expect_matches_exact(b, a);
    const ConvexOverlap o = overlap(a, b);
    EXPECT_NEAR(o.area, area_a, 1e-10 * area_a);
    EXPECT_NEAR(o.normal().norm(), 1.0, 1e-12);
    // A pure 1e-12 translation: the normal follows the translation or the centroid line,
    // never the wrong way.
    const V d = 1e-12 * V(1, 0.5).normalized();
    const ConvexOverlap ot = overlap(a, translated(a, d));
    expect_matches_exact(a, translated(a, d));
    EXPECT_GT(ot.normal().dot(d), -1e-9) << "trial " << trial;
    if (HasFailure()) return;
  }
}

TEST(ConvexOverlap, IntersectionPolygonIsWrittenCounterClockwise) {
  const auto a = square(0, 0, 1);
  // The diamond |x - 1/2| + |y - 1/2| <= 3/4 cuts the four corners (legs 1/4).
  const std::vector<V> b = {V(0.5, -0.25), V(1.25, 0.5), V(0.5, 1.25), V(-0.25, 0.5)};
  V poly[kMaxOverlapVertices];
  int n = 0;
  const ConvexOverlap o = convex_overlap(a.data(), 4, b.data(), 4, poly, &n);
  EXPECT_EQ(n, 8);  // an octagon
  EXPECT_EQ(o.n_crossings, 8);
  EXPECT_NEAR(polygon_signed_area(poly, n), o.area, 1e-15);
  EXPECT_NEAR(o.area, 1.0 - 4 * 0.03125, 1e-15);
  EXPECT_NEAR((o.centroid - V(0.5, 0.5)).norm(), 0.0, 1e-15);
}

TEST(ConvexOverlap, RejectsOversizedPolygons) {
  std::vector<V> big(kMaxPolygonVertices + 1);
  for (int k = 0; k < kMaxPolygonVertices + 1; ++k) {
    big[k] = V(std::cos(2 * M_PI * k / big.size()), std::sin(2 * M_PI * k / big.size()));
  }
  const auto a = square(0, 0, 1);
  EXPECT_THROW(overlap(a, big), soilprobe::InputError);
  EXPECT_THROW(convex_overlap(a.data(), 2, a.data(), 4), soilprobe::InputError);
}

TEST(ConvexOverlap, FarFromTheOriginStaysExact) {
  // A 25,600-grain sample spans ~160 ell: contacts far from the origin must keep the
  // same relative accuracy (the sums are taken relative to a vertex of the overlap).
  Random rng(31);
  for (int trial = 0; trial < 500; ++trial) {
    const V offset(rng.uniform(-300, 300), rng.uniform(-300, 300));
    const auto a = random_convex_polygon(rng, 6, offset, 0.6, 0.5);
    const auto b = random_convex_polygon(rng, 6, offset + V(rng.uniform(-1, 1), rng.uniform(-1, 1)), 0.6, 0.5);
    expect_matches_exact(a, b, 1e-12);
    if (HasFailure()) return;
  }
}

TEST(ConvexOverlap, IntersectionPolygonMatchesTheExactArea) {
  Random rng(41);
  for (int trial = 0; trial < 300; ++trial) {
    const auto a = random_convex_polygon(rng, 3 + static_cast<int>(rng.below(8)), V(0, 0), 1.0, 0.7);
    const auto b = random_convex_polygon(rng, 3 + static_cast<int>(rng.below(8)), V(rng.uniform(-1, 1), rng.uniform(-1, 1)), 1.0, 0.7);
    V poly[kMaxOverlapVertices];
    int n = -1;
    const ConvexOverlap o = convex_overlap(a.data(), static_cast<int>(a.size()), b.data(), static_cast<int>(b.size()), poly, &n);
    if (o.area == 0.0) {
      EXPECT_EQ(n, 0);
      continue;
    }
    ASSERT_GE(n, 3);
    ASSERT_LE(n, static_cast<int>(a.size() + b.size()));
    EXPECT_NEAR(polygon_signed_area(poly, n), exact_overlap(a, b).area_d(), 1e-13);
    // Every vertex of the intersection lies in both (closed) polygons, up to rounding.
    for (int k = 0; k < n; ++k) {
      for (const auto* p : {&a, &b}) {
        const int m = static_cast<int>(p->size());
        for (int e = 0; e < m; ++e) {
          const V u = (*p)[(e + 1) % m] - (*p)[e], w = poly[k] - (*p)[e];
          EXPECT_GE(u.x() * w.y() - u.y() * w.x(), -1e-14);
        }
      }
    }
    if (HasFailure()) return;
  }
}

TEST(ConvexOverlap, DegenerateConfigurationsFuzz) {
  // Shared vertices, vertices on edges, collinear edges and near-coincident boundaries,
  // generated from random polygons and compared with the exact result in both orders.
  Random rng(57);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + static_cast<int>(rng.below(8));
    const auto a = random_convex_polygon(rng, n, V(rng.uniform(-3, 3), rng.uniform(-3, 3)), 1.0, 0.6);
    const int k = static_cast<int>(rng.below(n));
    const V pk = a[k], edge = a[(k + 1) % n] - a[k];
    const V c = polygon_centroid(a.data(), n);
    std::vector<std::vector<V>> partners;
    partners.push_back(translated(a, edge));                       // slid along an edge
    partners.push_back(translated(a, 0.5 * edge));                 // half an edge
    std::vector<V> rotated, scaled_at_vertex, inflated, on_edge;
    for (const V& v : a) rotated.push_back(2.0 * pk - v);          // point reflection at a vertex
    for (const V& v : a) scaled_at_vertex.push_back(pk + 0.5 * (v - pk));
    for (const V& v : a) inflated.push_back(c + (1 + 1e-12) * (v - c));
    // A triangle with one vertex at a's vertex and one at the middle of the next edge.
    on_edge = {pk, pk + 0.5 * edge, pk + V(-edge.y(), edge.x())};
    if (polygon_signed_area(on_edge.data(), 3) < 0) std::swap(on_edge[1], on_edge[2]);
    partners.push_back(rotated);
    partners.push_back(scaled_at_vertex);
    partners.push_back(inflated);
    partners.push_back(on_edge);
    for (const auto& b : partners) {
      expect_matches_exact(a, b);
      expect_matches_exact(b, a);
      const ConvexOverlap o = overlap(a, b);
      if (o.area > 0) {
        EXPECT_NEAR(o.normal().norm(), 1.0, 1e-12);
      }
    }
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
}

// The DEM's hot-loop entry point (precomputed bounds, separating-edge hint) must give the
// same bits as the plain call for every hint, including hints that do not separate, and
// touching configurations where only rounding decides.
TEST(ConvexOverlap, PrecomputedBoundsAndEverySeparatingEdgeHintGiveTheSameBits) {
  Random rng(20261213);
  int separated_by_hint = 0, separated_by_a_hint = 0, misses = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int na = 3 + static_cast<int>(rng.below(8)), nb = 3 + static_cast<int>(rng.below(8));
    const V ca(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const auto a = random_convex_polygon(rng, na, ca, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
    // Every third pair: b is a's neighbour across one of a's edges at a tiny gap or overlap.
    std::vector<V> b;
    if (trial % 3 == 0) {
      const int k = static_cast<int>(rng.below(static_cast<unsigned>(na)));
      const V e = a[(k + 1) % na] - a[k];
      const V out = V(e.y(), -e.x()).normalized();
      b = {a[(k + 1) % na], a[k], a[k] + out * rng.uniform(0.2, 0.6)};
      for (auto& v : b) v += out * rng.uniform(-1e-14, 1e-14);
    } else {
      const V cb = ca + V(rng.uniform(-1.8, 1.8), rng.uniform(-1.8, 1.8));
      b = random_convex_polygon(rng, nb, cb, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
    }
    const int mb = static_cast<int>(b.size());
    const ConvexOverlap plain = overlap(a, b);
    const PolygonBounds ba = polygon_bounds(a.data(), na), bb = polygon_bounds(b.data(), mb);
    int found = -1;
    ASSERT_TRUE(same(plain, convex_overlap(a.data(), na, ba, b.data(), mb, bb, &found))) << trial;
    if (plain.area == 0.0) ++misses;
    if (plain.area > 0.0) {
      EXPECT_EQ(found, -1) << trial;
    }
    for (const int hint : every_hint(na, mb)) {
      int h = hint;
      ASSERT_TRUE(same(plain, convex_overlap(a.data(), na, ba, b.data(), mb, bb, &h)))
          << "trial " << trial << " hint " << hint;
      if (h >= 0 && h == hint) ++(hint < kSeparatingEdgeOfA ? separated_by_hint : separated_by_a_hint);
      if (h >= 0) {  // a reported separating edge does separate: the other polygon lies outside its line
        const bool on_a = h >= kSeparatingEdgeOfA;
        const std::vector<V>& edges = on_a ? a : b;
        const std::vector<V>& other = on_a ? b : a;
        const std::size_t k = static_cast<std::size_t>(on_a ? h - kSeparatingEdgeOfA : h);
        const V q0 = edges[k], q1 = edges[(k + 1) % edges.size()];
        for (const V& v : other) {
          EXPECT_LE((q1 - q0).x() * (v - q0).y() - (q1 - q0).y() * (v - q0).x(), 0.0);
        }
      }
    }
  }
  EXPECT_GT(misses, 300);
  EXPECT_GT(separated_by_hint, 300);  // the fast path is exercised
  EXPECT_GT(separated_by_a_hint, 150);  // (measured: 273)
}

// A pair that only an edge of a separates: a corner of b (a needle or a wedge) points at the
// middle of a's edge k from outside, so a straddles both edge lines of b at that corner. The
// full clip of a by b's edges ends empty only after several cuts; the call finds edge k as the
// separating line (kSeparatingEdgeOfA + k) and the next call, given that hint, returns at once.
// The hint on an edge of a is accepted at a margin of 2^20 ulps, which the argument in
// convex_overlap.cpp (kHintUlpsOnA) shows safe for corners down to ~0.01 degrees; here corners
// from 0.02 to 57 degrees, at gaps from far below to far above that margin and overlaps of
// rounding size, near the origin and 1e3 and 1e6 away: every hint gives the bits of the full
// clip, with the roles of a and b swapped too.
TEST(ConvexOverlap, AHintOnAnEdgeOfAGivesTheBitsOfTheFullClip) {
  Random rng(20261218);
  int hinted_on_a = 0, near_the_margin = 0, sharp_at_the_margin = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const EdgeOfA edge = random_edge_of_a(rng, trial);
    const std::vector<V>& a = edge.a;
    const int na = edge.na;
    const V p0 = edge.p0, e = edge.e, out = edge.out;
    const double scale = edge.scale;
    // The gap: log-uniform from 1e-17 to 1e-3 of the coordinates' scale (the margin is ~2e-10
    // of it); one pair in eight overlaps by a gap of rounding size instead.
    double gap = std::pow(10.0, rng.uniform(-17.0, -3.0)) * scale;
    if (trial % 8 == 0) gap = -rng.uniform(0.0, 1e-13) * scale;
    const V tip = p0 + e * rng.uniform(0.3, 0.7) + out * gap;
    // The corner of b at the tip: opening angle from 3e-4 rad to 1 rad, its axis tilted from
    // the normal by up to a third of the slack to the edge line.
    const double opening = std::pow(10.0, rng.uniform(-3.5, 0.0));
    const double tilt = rng.uniform(-1.0, 1.0) * (0.5 * M_PI - 0.5 * opening) / 3.0;
    const double length = rng.uniform(0.2, 1.0);
    std::vector<V> b = {tip, tip + length * turned(out, tilt + 0.5 * opening),
                        tip + length * turned(out, tilt - 0.5 * opening)};
    if (rng.below(2))  // a quadrilateral: a fourth vertex behind the wedge
      b.insert(b.begin() + 2, tip + 1.5 * length * turned(out, tilt));
    if (area_of(b) < 0.0) std::reverse(b.begin(), b.end());
    const int mb = static_cast<int>(b.size());

    const ConvexOverlap full = convex_overlap_full_clip(a.data(), na, b.data(), mb);
    const PolygonBounds ba = polygon_bounds(a.data(), na), bb = polygon_bounds(b.data(), mb);
    // The hint's margin as a distance: 2^20 ulps of the larger coordinate magnitude (at least).
    const double margin = 0x1p20 * DBL_EPSILON * std::max(ba.magnitude, bb.magnitude);
    near_the_margin += gap > 0.5 * margin && gap < 4.0 * margin;
    int found = -1;
    ASSERT_TRUE(same(full, convex_overlap(a.data(), na, ba, b.data(), mb, bb, &found)))
        << describe_pair(a, b, trial);
    if (found >= kSeparatingEdgeOfA) {
      ++hinted_on_a;
      int again = found;  // the next step's call
      ASSERT_TRUE(same(full, convex_overlap(a.data(), na, ba, b.data(), mb, bb, &again)))
          << describe_pair(a, b, trial);
      EXPECT_EQ(again, found) << trial;
      EXPECT_GT(gap, margin) << trial;  // accepted only outside the margin
      sharp_at_the_margin += opening < 0.02 && gap < 4.0 * margin;
    }
    for (const int h0 : every_hint(na, mb)) {
      int h = h0;
      ASSERT_TRUE(same(full, convex_overlap(a.data(), na, ba, b.data(), mb, bb, &h)))
          << "hint " << h0 << describe_pair(a, b, trial);
    }
    // Swapped: the separating edge is now one of b's.
    const ConvexOverlap full_swapped = convex_overlap_full_clip(b.data(), mb, a.data(), na);
    int h = -1;
    ASSERT_TRUE(same(full_swapped, convex_overlap(b.data(), mb, bb, a.data(), na, ba, &h))) << trial;
    ASSERT_TRUE(same(full_swapped, convex_overlap(b.data(), mb, bb, a.data(), na, ba, &h))) << trial;
  }
  EXPECT_GT(hinted_on_a, 1200);        // the new hint is a common outcome (measured: 1 808)
  EXPECT_GT(near_the_margin, 100);     // its margin is probed (measured: 366)
  EXPECT_GT(sharp_at_the_margin, 30);  // with corners below 1 degree (measured: 104)
}

// The distance of a point from a segment, and of two disjoint convex polygons (the smallest
// vertex-to-edge distance either way).
double segment_distance(const V& p, const V& q0, const V& q1) {
  const V e = q1 - q0;
  const double t = std::clamp((p - q0).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (p - (q0 + t * e)).norm();
}
double polygon_distance(const std::vector<V>& a, const std::vector<V>& b) {
  double d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<V>& p = pass == 0 ? a : b;
    const std::vector<V>& q = pass == 0 ? b : a;
    for (const V& v : p)
      for (std::size_t k = 0; k < q.size(); ++k) d = std::min(d, segment_distance(v, q[k], q[(k + 1) % q.size()]));
  }
  return d;
}

// hint_separation, which the DEM's certificates that a pair stays apart are made of: the
// distance of the other polygon beyond the hinted edge's line (the wedges of the test above,
// whose tip is the nearest vertex: known to the rounding of the construction), never more
// than the distance of the two polygons, the same for a hint on an edge of a and on the same
// edge as one of b (the pair swapped), and wherever it exceeds kHintSeparationUlps ulps of
// the coordinates the narrow phase accepts that hint (or separates the boxes first).
TEST(ConvexOverlap, HintSeparationIsTheGapBeyondTheEdgeAndTheHintHoldsBeyondItsMargin) {
  Random rng(20261219);
  int accepted = 0, within_four_margins = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const EdgeOfA edge = random_edge_of_a(rng, trial);
    const std::vector<V>& a = edge.a;
    const int na = edge.na, k = edge.k;
    const V p0 = edge.p0, e = edge.e, out = edge.out;
    const double scale = edge.scale;
    const double gap = std::pow(10.0, rng.uniform(-16.0, -1.0)) * scale;
    const V tip = p0 + e * rng.uniform(0.3, 0.7) + out * gap;
    const double opening = std::pow(10.0, rng.uniform(-2.0, 0.0));
    const double tilt = rng.uniform(-1.0, 1.0) * (0.5 * M_PI - 0.5 * opening) / 3.0;
    std::vector<V> b = {tip, tip + 0.5 * turned(out, tilt + 0.5 * opening),
                        tip + 0.5 * turned(out, tilt - 0.5 * opening)};
    if (area_of(b) < 0.0) std::reverse(b.begin(), b.end());
    const int mb = static_cast<int>(b.size());
    const int hint = kSeparatingEdgeOfA + k;
    const double separation = hint_separation(a.data(), na, b.data(), mb, hint);
    // The construction's rounding: a few ulps of the coordinates.
    const double rounding = 16.0 * DBL_EPSILON * scale;
    ASSERT_NEAR(separation, gap, rounding) << trial;
    ASSERT_LE(separation, polygon_distance(a, b) + rounding) << trial;
    // The same edge as an edge of b, the pair swapped: the same distance to the bit.
    ASSERT_EQ(hint_separation(b.data(), mb, a.data(), na, k), separation) << trial;

    const PolygonBounds ba = polygon_bounds(a.data(), na), bb = polygon_bounds(b.data(), mb);
    const double margin = kHintSeparationUlps * DBL_EPSILON * std::max(ba.magnitude, bb.magnitude);
    within_four_margins += separation > margin && separation < 4.0 * margin;
    if (separation > margin) {
      const bool boxes_apart = ba.hi_x <= bb.lo_x || bb.hi_x <= ba.lo_x || ba.hi_y <= bb.lo_y ||
                               bb.hi_y <= ba.lo_y;
      int h = hint;
      const ConvexOverlap ov = convex_overlap(a.data(), na, ba, b.data(), mb, bb, &h);
      ASSERT_EQ(ov.area, 0.0) << trial;
      ASSERT_EQ(h, boxes_apart ? -1 : hint) << "the hint was not accepted; trial " << trial;
      int h_swapped = k;
      convex_overlap(b.data(), mb, bb, a.data(), na, ba, &h_swapped);
      ASSERT_EQ(h_swapped, boxes_apart ? -1 : k) << trial;
      accepted += !boxes_apart;
    }
  }
  EXPECT_GT(accepted, 1000);          // the margin is passed with the boxes overlapping
  EXPECT_GT(within_four_margins, 40);  // and probed near it
  // No hint, or one that names no edge: -infinity.
  const std::vector<V> sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(hint_separation(sq.data(), 4, sq.data(), 4, -1), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(hint_separation(sq.data(), 4, sq.data(), 4, 4), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(hint_separation(sq.data(), 4, sq.data(), 4, kSeparatingEdgeOfA + 4),
            -std::numeric_limits<double>::infinity());
}

// The pairs the exactness and equivalence tests run through, by kind (trial % 7): random
// pairs, neighbours across an edge at rounding-size gaps, Voronoi neighbours as in the DEM,
// edge lines through a's farthest vertex (where the circle test is decided by rounding),
// containment and identical polygons, shared vertices, translated copies (collinear
// edges); a third of them near the origin, the others 1e3 or 1e6 away.
struct HardPairs {
  std::vector<std::vector<V>> cells;
  std::vector<PolygonShape> shapes;
  std::vector<V> centres;
  HardPairs() : cells(periodic_voronoi_cells(8, 8, 1.0, 5)), centres(cells.size()) {
    for (std::size_t k = 0; k < cells.size(); ++k) shapes.push_back(make_polygon_shape(cells[k], &centres[k]));
  }
  // Pair number `trial` (its kind is trial % 7) into a and b.
  void make(Random& rng, int trial, std::vector<V>& a, std::vector<V>& b) const {
    const int kind = trial % 7;
    const double offset = trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? 1e3 : 1e6);
    const V shift(offset * rng.uniform(0.5, 1.0), -offset * rng.uniform(0.5, 1.0));
    const int na = 3 + static_cast<int>(rng.below(10));
    a = random_convex_polygon(rng, na, shift, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
    b.clear();
    switch (kind) {
      case 0: {  // random pair
        const int nb = 3 + static_cast<int>(rng.below(10));
        b = random_convex_polygon(rng, nb, shift + V(rng.uniform(-1.8, 1.8), rng.uniform(-1.8, 1.8)),
                                  rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
        break;
      }
      case 1: {  // neighbour across an edge of a, at a gap or overlap of rounding size
        const int k = static_cast<int>(rng.below(static_cast<unsigned>(na)));
        const V e = a[static_cast<std::size_t>((k + 1) % na)] - a[static_cast<std::size_t>(k)];
        const V out = V(e.y(), -e.x()).normalized();
        b = {a[static_cast<std::size_t>((k + 1) % na)], a[static_cast<std::size_t>(k)],
             a[static_cast<std::size_t>(k)] + out * rng.uniform(0.2, 0.6) + e * rng.uniform(0.0, 1.0)};
        const double gap = rng.uniform(-1e-13, 1e-13) * (1.0 + offset);
        for (auto& v : b) v += out * gap;
        break;
      }
      case 2: {  // Voronoi neighbours pushed into each other, as in a dense packing
        const std::size_t i = rng.below(cells.size());
        std::size_t j = rng.below(cells.size());
        for (int tries = 0; tries < 50 && (j == i || (centres[i] - centres[j]).norm() > 1.5); ++tries)
          j = rng.below(cells.size());
        const V d = (centres[j] - centres[i]).normalized() * rng.uniform(0.0, 0.03);
        a.assign(static_cast<std::size_t>(shapes[i].size()), V::Zero());
        b.assign(static_cast<std::size_t>(shapes[j].size()), V::Zero());
        const double rot = trial % 2 ? 0.0 : rng.uniform(-0.05, 0.05);
        place_vertices(shapes[i], centres[i] + shift, rot, a.data());
        place_vertices(shapes[j], centres[j] - d + shift, trial % 2 ? 0.0 : rng.uniform(-0.05, 0.05), b.data());
        break;
      }
      case 3: {  // an edge of b on the tangent to a's bounding circle at its farthest vertex
        const PolygonBounds ba = polygon_bounds(a.data(), na);
        const V c(ba.cx, ba.cy);
        std::size_t far = 0;
        for (std::size_t q = 0; q < a.size(); ++q)
          if ((a[q] - c).squaredNorm() > (a[far] - c).squaredNorm()) far = q;
        const V u = (a[far] - c).normalized();
        const V t(-u.y(), u.x());
        const V p = a[far] + u * rng.uniform(-1e-15, 1e-15) * (1.0 + offset);
        // b lies on the far side of the tangent (counter-clockwise: p - t, p + t, apex).
        b = {p + t * rng.uniform(0.1, 1.0), p - t * rng.uniform(0.1, 1.0), p + u * rng.uniform(0.2, 1.0)};
        if (rng.below(2)) {  // or on a's side, reaching over a
          b = {p - t * 2.0, p + t * 2.0, p - u * rng.uniform(0.5, 3.0)};
        }
        break;
      }
      case 4: {  // a inside b, or b inside a, or identical
        const double s = rng.below(3) == 0 ? 1.0 : rng.uniform(0.2, 3.0);
        const PolygonBounds ba = polygon_bounds(a.data(), na);
        const V c(ba.cx, ba.cy);
        b = a;
        for (auto& v : b) v = c + (v - c) * s;
        break;
      }
      case 5: {  // sharing a vertex of a, pointing away or into a
        const std::size_t q = rng.below(a.size());
        const double ang = rng.uniform(0.0, 2.0 * M_PI);
        const V u(std::cos(ang), std::sin(ang)), t(-u.y(), u.x());
        b = {a[q], a[q] + u * 0.5 - t * rng.uniform(0.05, 0.5), a[q] + u * 0.5 + t * rng.uniform(0.05, 0.5)};
        break;
      }
      default: {  // a translated copy of a (collinear edges, coincident vertices)
        const int k = static_cast<int>(rng.below(static_cast<unsigned>(na)));
        const V e = a[static_cast<std::size_t>((k + 1) % na)] - a[static_cast<std::size_t>(k)];
        const double along = rng.below(2) ? 1.0 : rng.uniform(-1.0, 1.0);  // (one shift for all)
        b = a;
        for (auto& v : b) v += e * along;
        break;
      }
    }
  }
};

// The shortcuts of the fast path (bounding boxes, separating-edge hint, the bounding circle
// that skips the clips by edges of b that cannot cut a) must give exactly the bits of the
// plain Sutherland–Hodgman clip of a by every edge of b (convex_overlap_full_clip): random
// pairs, shared-edge neighbours at rounding-size gaps, Voronoi neighbours as in the DEM,
// edge lines through a's farthest vertex (where the circle test is decided by rounding),
// containment, identical polygons, shared vertices, and all of it far from the origin.
TEST(ConvexOverlap, SkippedClipsGiveTheBitsOfTheFullClip) {
  Random rng(20261214);
  const HardPairs pairs;
  int overlapping = 0, kinds[7] = {0, 0, 0, 0, 0, 0, 0};
  for (int trial = 0; trial < 12000; ++trial) {
    const int kind = trial % 7;
    std::vector<V> a, b;
    pairs.make(rng, trial, a, b);
    const int ma = static_cast<int>(a.size()), mb = static_cast<int>(b.size());
    V full_poly[kMaxOverlapVertices], fast_poly[kMaxOverlapVertices];
    int full_n = -1, fast_n = -1;
    const ConvexOverlap full = convex_overlap_full_clip(a.data(), ma, b.data(), mb, full_poly, &full_n);
    const ConvexOverlap plain = convex_overlap(a.data(), ma, b.data(), mb, fast_poly, &fast_n);
    ASSERT_TRUE(same(full, plain)) << "trial " << trial << " kind " << kind;
    ASSERT_EQ(full_n, fast_n) << "trial " << trial;
    for (int q = 0; q < full_n; ++q) ASSERT_EQ(full_poly[q], fast_poly[q]) << "trial " << trial;
    // The DEM's entry point, with no hint and with the hint it returns (as in the next step).
    const PolygonBounds ba = polygon_bounds(a.data(), ma), bb = polygon_bounds(b.data(), mb);
    int hint = -1;
    ASSERT_TRUE(same(full, convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint))) << trial;
    ASSERT_TRUE(same(full, convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint))) << trial;
    // And with the roles swapped (b clipped by a).
    ASSERT_TRUE(same(convex_overlap_full_clip(b.data(), mb, a.data(), ma),
                     convex_overlap(b.data(), mb, a.data(), ma)))
        << "swapped trial " << trial;
    if (full.area > 0.0) ++overlapping, ++kinds[kind];
  }
  EXPECT_GT(overlapping, 5000);
  for (int k = 0; k < 7; ++k) EXPECT_GT(kinds[k], 100) << "kind " << k;
}

// A failure message: the two results, the topology and both polygons to the last digit.
std::string describe(const std::vector<V>& a, const std::vector<V>& b, const ConvexOverlap& got,
                     const ConvexOverlap& want, const ContactTopology& t) {
  std::ostringstream o;
  o.precision(17);
  o << "\ntopology (" << int(t.a_in) << " " << int(t.b_in) << " " << int(t.a_out) << " "
    << int(t.b_out) << "): area " << got.area << " vs " << want.area << ", crossings "
    << got.n_crossings << " vs " << want.n_crossings << ", fallback " << got.fallback << " vs "
    << want.fallback << ", line " << got.contact_line.transpose() << " vs "
    << want.contact_line.transpose();
  return o.str() + polygons_text(a, b);
}

// The DEM's evaluation from the overlap's topology (convex_overlap with a ContactTopology),
// on the hard pairs above:
//  1. it agrees with the clip to rounding of the coordinates (the same crossings and
//     fallback; area, centroid and contact line within ~1e3 ulps of the coordinates, the
//     centroid scaled by the sliver's width) and gives the clip's bits where it finds no
//     topology;
//  2. the topology it returns gives the same bits again (the next step's path);
//  3. a wrong topology is rejected by the check (a wrong one that passed would make a
//     different polygon): the same bits as without one on random pairs; on the pairs
//     degenerate to the last bit a passed-in topology may pass where the clip found none,
//     and then the results agree to rounding;
//  4. Voronoi contacts moved by small rigid motions keep their topology from step to step
//     (the fast path is the common one) with the bits of a fresh evaluation.
TEST(ConvexOverlap, TopologyPathAgreesWithTheClipWhateverTopologyIsPassedIn) {
  Random rng(20261217);
  const HardPairs pairs;
  int with_topology[7] = {0, 0, 0, 0, 0, 0, 0}, wrong_tried = 0, differing = 0;
  for (int trial = 0; trial < 12000; ++trial) {
    const int kind = trial % 7;
    std::vector<V> a, b;
    pairs.make(rng, trial, a, b);
    for (int swap = 0; swap < 2; ++swap) {
      if (swap) std::swap(a, b);
      const int ma = static_cast<int>(a.size()), mb = static_cast<int>(b.size());
      const PolygonBounds ba = polygon_bounds(a.data(), ma), bb = polygon_bounds(b.data(), mb);
      const ConvexOverlap full = convex_overlap_full_clip(a.data(), ma, b.data(), mb);
      int hint = -1;
      ContactTopology found;
      const ConvexOverlap first = convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, &found);
      const std::string where = "trial " + std::to_string(trial) + " kind " +
                                std::to_string(kind) + (swap ? " swapped" : "");
      // 1.
      const double tol = 1e3 * DBL_EPSILON * std::max(ba.magnitude, bb.magnitude);
      const double size = std::max({ba.hi_x - ba.lo_x, ba.hi_y - ba.lo_y, bb.hi_x - bb.lo_x,
                                    bb.hi_y - bb.lo_y});
      const auto agrees_with_clip = [&](const ConvexOverlap& r) {
        return r.n_crossings == full.n_crossings && r.fallback == full.fallback &&
               std::abs(r.area - full.area) <= tol * size &&
               (r.centroid - full.centroid).norm() * full.area <= tol * size * size &&
               (r.contact_line - full.contact_line).norm() <= 4.0 * tol;
      };
      ASSERT_TRUE(agrees_with_clip(first)) << where << describe(a, b, first, full, found);
      if (!found.known()) {
        ASSERT_TRUE(same(first, full)) << where;
      } else {
        ++with_topology[kind];
      }
      // 2.
      ContactTopology again = found;
      hint = -1;
      ASSERT_TRUE(same(first, convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, &again)))
          << where;
      ASSERT_EQ(again.known(), found.known()) << where;
      // 3. Random topologies and the found one with one edge off by one.
      for (int w = 0; w < 12; ++w) {
        ContactTopology wrong = found;
        if (w < 8 && found.known()) {
          std::int8_t* field[4] = {&wrong.a_in, &wrong.b_in, &wrong.a_out, &wrong.b_out};
          const int n = (w % 4) % 2 == 0 ? ma : mb;
          *field[w % 4] = static_cast<std::int8_t>((*field[w % 4] + (w < 4 ? 1 : n - 1)) % n);
        } else {
          wrong.a_in = static_cast<std::int8_t>(rng.below(static_cast<unsigned>(ma)));
          wrong.a_out = static_cast<std::int8_t>(rng.below(static_cast<unsigned>(ma)));
          wrong.b_in = static_cast<std::int8_t>(rng.below(static_cast<unsigned>(mb)));
          wrong.b_out = static_cast<std::int8_t>(rng.below(static_cast<unsigned>(mb)));
        }
        if (wrong == found) continue;
        ++wrong_tried;
        hint = -1;
        const ContactTopology tried = wrong;
        const ConvexOverlap r = convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, &wrong);
        // Where a vertex of one polygon lies on the other's boundary to the last bit (shared
        // vertices, collinear edges, rounding-size gaps) the clip may find no topology while
        // a passed-in one passes the check: the results then agree to rounding.
        const bool generic = kind == 0;
        if (!same(first, r)) ++differing;
        ASSERT_TRUE(same(first, r) || (!generic && agrees_with_clip(r)))
            << where << " wrong topology " << w << describe(a, b, r, first, tried);
      }
    }
  }
  EXPECT_GT(wrong_tried, 100000);
  EXPECT_LT(differing, wrong_tried / 1000) << "passed-in topologies changing the bits";
  EXPECT_GT(with_topology[0], 600);   // random pairs that cross twice (898 of 3428)
  EXPECT_GT(with_topology[2], 2700);  // nearly every Voronoi contact (2938 of 3428 pairs)
  // 4.
  int steps = 0, kept = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t i = rng.below(pairs.cells.size());
    std::size_t j = rng.below(pairs.cells.size());
    while (j == i || (pairs.centres[i] - pairs.centres[j]).norm() > 1.5) j = rng.below(pairs.cells.size());
    const int ma = pairs.shapes[i].size(), mb = pairs.shapes[j].size();
    std::vector<V> a(static_cast<std::size_t>(ma)), b(static_cast<std::size_t>(mb));
    const V d = (pairs.centres[j] - pairs.centres[i]).normalized();
    double depth = rng.uniform(0.002, 0.02), rot_a = 0.0, rot_b = 0.0;
    ContactTopology carried;
    for (int step = 0; step < 40; ++step) {
      depth += rng.uniform(-1e-4, 1e-4), rot_a += rng.uniform(-1e-3, 1e-3), rot_b += rng.uniform(-1e-3, 1e-3);
      place_vertices(pairs.shapes[i], pairs.centres[i], rot_a, a.data());
      place_vertices(pairs.shapes[j], pairs.centres[j] - d * depth, rot_b, b.data());
      const PolygonBounds ba = polygon_bounds(a.data(), ma), bb = polygon_bounds(b.data(), mb);
      const ContactTopology before = carried;
      int hint = -1;
      const ConvexOverlap r = convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, &carried);
      ContactTopology fresh;
      hint = -1;
      ASSERT_TRUE(same(r, convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, &fresh)))
          << "motion " << trial << " step " << step;
      if (r.area > 0.0) ++steps;
      if (before.known() && carried.known() && before == carried) ++kept;
    }
  }
  EXPECT_GT(kept, 0.8 * steps) << kept << " of " << steps;
}

// Certified topologies (TopologyCertificate): a certificate made where the full check passed
// lets the narrow phase skip most of that check while the pair's relative motion stays within
// it. It must vouch only for what the full check would find: Voronoi contacts (near the
// origin and far from it, where the rounding is larger) moved by random rigid motions of up
// to the allowed motion and beyond, each motion split at random between the translation of b
// relative to a and the two rotations, with a common translation on top; every evaluation
// that uses the certificate gives the bits and the topology of the evaluation without one.
// Motions beyond the certificate, or a magnitude that has doubled, must not use it.
namespace {
// A Voronoi contact of the certificate tests: two neighbouring cells of HardPairs near the
// origin, at 30 or at 10^4 (by trial), b pushed into a by up to 0.03 along their centre line
// and both turned by up to 0.05 rad (most contacts face to face, at small angles).
struct CertificatePair {
  const PolygonShape& sa;
  const PolygonShape& sb;
  int ma, mb;
  double ra, rb, offset, pa, pb;
  V xa, xb;
  std::vector<V> a, b;  // the vertices as the last evaluate() placed them
  static std::size_t partner(const HardPairs& pairs, Random& rng, std::size_t i) {
    std::size_t j = rng.below(pairs.cells.size());
    while (j == i || (pairs.centres[i] - pairs.centres[j]).norm() > 1.5) j = rng.below(pairs.cells.size());
    return j;
  }
  CertificatePair(const HardPairs& pairs, Random& rng, int trial, std::size_t i)
      : CertificatePair(pairs, rng, trial, i, partner(pairs, rng, i)) {}
  CertificatePair(const HardPairs& pairs, Random& rng, int trial, std::size_t i, std::size_t j)
      : sa(pairs.shapes[i]), sb(pairs.shapes[j]), ma(sa.size()), mb(sb.size()),
        ra(polygon_bounds(sa.vertices.data(), ma).r), rb(polygon_bounds(sb.vertices.data(), mb).r),
        offset(trial % 3 == 0 ? 0.0 : (trial % 3 == 1 ? 30.0 : 1e4)), pa(0.0), pb(0.0),
        a(static_cast<std::size_t>(ma)), b(static_cast<std::size_t>(mb)) {
    const V origin(offset, -0.5 * offset);
    const V d0 = (pairs.centres[j] - pairs.centres[i]).normalized();
    xa = origin + pairs.centres[i];
    xb = origin + pairs.centres[j] - d0 * rng.uniform(0.0, 0.03);
    pa = rng.uniform(-0.05, 0.05);
    pb = rng.uniform(-0.05, 0.05);
  }
  ConvexOverlap evaluate(const V& xa_, double pa_, const V& xb_, double pb_, ContactTopology* t,
                         TopologyCertificate* c) {
    place_vertices(sa, xa_, pa_, a.data());
    place_vertices(sb, xb_, pb_, b.data());
    const PolygonBounds ba = rigid_polygon_bounds(a.data(), ma, ra);
    const PolygonBounds bb = rigid_polygon_bounds(b.data(), mb, rb);
    int hint = -1;
    return convex_overlap(a.data(), ma, ba, b.data(), mb, bb, &hint, t, c);
  }
  // The relative motion from the pair's pose as the Simulation measures it (SlotCertificate).
  double motion(const V& xa1, double pa1, const V& xb1, double pb1) const {
    const V dd = (xb1 - xa1) - (xb - xa);
    return std::abs(dd.x()) + std::abs(dd.y()) + std::abs(pa1 - pa) * sa.bounding_radius +
           std::abs(pb1 - pb) * sb.bounding_radius;
  }
  // Evaluates the pair moved to (xa1, pa1, xb1, pb1) with the certificate made at its pose and
  // without, from the same topology; expects the same bits and topology. Returns whether the
  // certificate was used.
  bool used_and_same(const ContactTopology& topology, const TopologyCertificate& certificate,
                     const V& xa1, double pa1, const V& xb1, double pb1, const std::string& where) {
    TopologyCertificate c = certificate;
    c.motion = motion(xa1, pa1, xb1, pb1);
    ContactTopology t1 = topology, t2 = topology;
    const ConvexOverlap with = evaluate(xa1, pa1, xb1, pb1, &t1, &c);
    const ConvexOverlap without = evaluate(xa1, pa1, xb1, pb1, &t2, nullptr);
    EXPECT_TRUE(same(with, without)) << where << describe(a, b, with, without, topology);
    EXPECT_TRUE(t1 == t2) << where;
    if (c.used) {
      EXPECT_TRUE(t2.known()) << where << ": the certificate vouched for a topology the check rejects";
    }
    return c.used;
  }
};
}  // namespace

TEST(ConvexOverlap, ACertificateVouchesOnlyForWhatTheFullCheckFinds) {
  Random rng(20261218);
  const HardPairs pairs;
  int made = 0, used = 0, used_near_bound = 0, refused_beyond = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    CertificatePair pair(pairs, rng, trial, rng.below(pairs.cells.size()));
    ContactTopology topology;
    TopologyCertificate certificate;
    pair.evaluate(pair.xa, pair.pa, pair.xb, pair.pb, &topology, &certificate);
    if (!topology.known()) continue;
    ASSERT_TRUE(certificate.renewed) << trial;
    if (!certificate.valid()) continue;
    ++made;
    for (int m = 0; m < 24; ++m) {
      // The size of the motion relative to the certificate: within, at the bound, beyond.
      const double f = m < 12 ? rng.uniform(0.0, 1.0) : (m < 20 ? 1.0 - 1e-6 : rng.uniform(1.01, 3.0));
      const double total = f * certificate.allowed_motion;
      double w[3] = {rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0)};
      if (m % 4 == 1) w[1] = w[2] = 0.0;  // translation only
      if (m % 4 == 2) w[0] = 0.0;         // rotations only
      const double wsum = w[0] + w[1] + w[2];
      const double angle = rng.uniform(0.0, 2.0 * M_PI);
      // |Δd|_1 = w0 total / wsum along a random direction.
      const V dir(std::cos(angle), std::sin(angle));
      const V rel = dir * (w[0] * total / wsum / (std::abs(dir.x()) + std::abs(dir.y())));
      const double dpa = (rng.below(2) ? 1.0 : -1.0) * w[1] * total / wsum / pair.sa.bounding_radius;
      const double dpb = (rng.below(2) ? 1.0 : -1.0) * w[2] * total / wsum / pair.sb.bounding_radius;
      const V common(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      const std::string where = "trial " + std::to_string(trial) + " motion " + std::to_string(m) +
                                " (" + std::to_string(f) + " of the certificate)";
      const bool u = pair.used_and_same(topology, certificate, pair.xa + common, pair.pa + dpa,
                                        pair.xb + common + rel, pair.pb + dpb, where);
      if (HasFailure()) return;
      if (u) {
        ++used;
        ASSERT_LE(f, 1.0) << where;
        if (f > 0.99) ++used_near_bound;
      }
      if (f > 1.0 && !u) ++refused_beyond;
    }
    // A magnitude that has doubled ends the certificate (the thresholds scale with it).
    TopologyCertificate c = certificate;
    c.motion = 0.0;
    ContactTopology t = topology;
    const V far(3.0 * (pair.offset + 10.0), 0.0);
    pair.evaluate(pair.xa + far, pair.pa, pair.xb + far, pair.pb, &t, &c);
    ASSERT_FALSE(c.used) << trial;
  }
  EXPECT_GT(made, 2000) << "Voronoi contacts with a certificate";
  EXPECT_GT(used, 19 * made) << "evaluations within the certificate (20 per certificate)";
  EXPECT_GT(used_near_bound, 7 * made);
  EXPECT_GT(refused_beyond, 3 * made);
}

// The certificate vouches for every comparison of the full check but the area and contact
// line tests, among them the shape of P (no edge of rounding size), which the crossings
// govern: a crossing of two edges at a small angle slides along them 1/sin(angle) times as
// fast as the edges move. So the random motions above are joined by the worst ones: at the
// bound (1 - 1e-6 of the certificate), b translated along the normal and the tangent of each
// of the four crossing edges, either way, each polygon turned alone either way, and b
// translated so by half the bound with both polygons turned by a quarter each; for the
// contacts of CertificatePair, with a common translation on top.
TEST(ConvexOverlap, ACertificateHoldsAtItsBoundInTheFastestDirections) {
  Random rng(20261221);
  const HardPairs pairs;
  int made = 0, used = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    CertificatePair pair(pairs, rng, trial, rng.below(pairs.cells.size()));
    ContactTopology topology;
    TopologyCertificate certificate;
    pair.evaluate(pair.xa, pair.pa, pair.xb, pair.pb, &topology, &certificate);
    if (!topology.known() || !certificate.valid()) continue;
    ++made;
    const std::vector<V> a0 = pair.a, b0 = pair.b;
    const auto edge = [](const std::vector<V>& p, int k) -> V {
      return p[static_cast<std::size_t>((k + 1) % static_cast<int>(p.size()))] - p[static_cast<std::size_t>(k)];
    };
    std::vector<V> directions;
    for (const V& e : std::array<V, 4>{edge(a0, topology.a_in), edge(a0, topology.a_out), edge(b0, topology.b_in),
                       edge(b0, topology.b_out)}) {
      const V t = e / (std::abs(e.x()) + std::abs(e.y()));  // |t|_1 = 1
      for (const V& d : {t, V(-t.y(), t.x())}) directions.push_back(d), directions.push_back(-d);
    }
    const double bound = certificate.allowed_motion * (1.0 - 1e-6);
    const V common(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    const double turn_a = bound / pair.sa.bounding_radius, turn_b = bound / pair.sb.bounding_radius;
    int m = 0;
    const auto check = [&](const V& rel, double dpa, double dpb) {
      const std::string where = "trial " + std::to_string(trial) + " motion " + std::to_string(m++);
      used += pair.used_and_same(topology, certificate, pair.xa + common, pair.pa + dpa,
                                 pair.xb + common + rel, pair.pb + dpb, where);
    };
    for (const V& d : directions) {
      check(d * bound, 0.0, 0.0);
      for (double sa : {-0.5, 0.5})
        for (double sb : {-0.5, 0.5}) check(d * (0.5 * bound), sa * turn_a * 0.5, sb * turn_b * 0.5);
    }
    for (double s : {-1.0, 1.0}) check(V::Zero(), s * turn_a, 0.0), check(V::Zero(), 0.0, s * turn_b);
    if (HasFailure()) return;
  }
  EXPECT_GT(made, 1500) << "Voronoi contacts with a certificate";
  EXPECT_GT(used, 40 * made) << "of the 44 motions per certificate";
}

// The bounds are computed with x and y in one two-lane packet (convex_overlap.cpp,
// box_and_average); they must be the bits of the plain scalar definition: the box by
// std::min and std::max over the vertices in order, the vertex average as the sum in order
// over n, the magnitude as the largest |coordinate| of the box. Also where only the sign of a
// zero tells the vertices apart (which of +0 and -0 a tie keeps is decided by the order of
// the comparison) and for polygons far from the origin.
TEST(PolygonBounds, ThePackedBoundsAreTheBitsOfTheScalarDefinition) {
  const auto bits = [](double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  Random rng(2024);
  for (int trial = 0; trial < 4000; ++trial) {
    const int n = 3 + trial % (kMaxPolygonVertices - 2);
    const V centre = trial % 3 == 0 ? V(rng.uniform(-1e4, 1e4), rng.uniform(-1e4, 1e4)) : V(0.0, 0.0);
    std::vector<V> p = random_convex_polygon(rng, n, centre, rng.uniform(0.01, 1.0), rng.uniform(0.01, 1.0));
    if (trial % 4 == 1) {  // zeros of both signs among the coordinates
      for (int k = 0; k < n; ++k) {
        if (rng.uniform() < 0.5) p[static_cast<std::size_t>(k)].x() = rng.uniform() < 0.5 ? 0.0 : -0.0;
        if (rng.uniform() < 0.5) p[static_cast<std::size_t>(k)].y() = rng.uniform() < 0.5 ? 0.0 : -0.0;
      }
    }
    double lo_x = p[0].x(), hi_x = p[0].x(), lo_y = p[0].y(), hi_y = p[0].y(), sx = 0.0, sy = 0.0;
    for (const V& v : p) {
      lo_x = std::min(lo_x, v.x()), hi_x = std::max(hi_x, v.x());
      lo_y = std::min(lo_y, v.y()), hi_y = std::max(hi_y, v.y());
      sx += v.x(), sy += v.y();
    }
    const double magnitude = std::max({std::abs(lo_x), std::abs(hi_x), std::abs(lo_y), std::abs(hi_y)});
    for (const PolygonBounds& b : {polygon_bounds(p.data(), n), rigid_polygon_bounds(p.data(), n, 1.0)}) {
      EXPECT_EQ(bits(b.lo_x), bits(lo_x)) << "trial " << trial;
      EXPECT_EQ(bits(b.hi_x), bits(hi_x)) << "trial " << trial;
      EXPECT_EQ(bits(b.lo_y), bits(lo_y)) << "trial " << trial;
      EXPECT_EQ(bits(b.hi_y), bits(hi_y)) << "trial " << trial;
      EXPECT_EQ(bits(b.cx), bits(sx / n)) << "trial " << trial;
      EXPECT_EQ(bits(b.cy), bits(sy / n)) << "trial " << trial;
      EXPECT_EQ(bits(b.magnitude), bits(magnitude)) << "trial " << trial;
    }
  }
}

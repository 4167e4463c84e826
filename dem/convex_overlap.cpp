// Exact intersection of two convex polygons with edge provenance, and the paper's contact
// line from it. See convex_overlap.hpp for the definitions and the fallback contract.
#include "dem/convex_overlap.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "common/error.hpp"

namespace soilprobe::dem {
namespace {

// Clipping a convex m-gon by a half-plane yields at most m + 1 vertices, so na + nb is the
// bound in exact arithmetic. Rounding can make the running polygon very slightly
// non-convex, so the buffers are twice that and every write is guarded.
constexpr int kCapacity = 2 * kMaxOverlapVertices;

// Edge tags: an edge of the running polygon that lies on edge k of a has tag k, one on edge
// k of b has tag kOnB + k (so the area pass can tell a's boundary from b's, and a clipped
// contact of two crossings tells its topology).
constexpr unsigned char kOnB = 32;
static_assert(kOnB >= kMaxPolygonVertices, "edge tags of a and b must not overlap");

// A polygon whose edge k (from vertex k to vertex k+1) remembers the polygon edge it lies on.
struct TaggedPolygon {
  double x[kCapacity];
  double y[kCapacity];
  unsigned char edge[kCapacity];  // the tag of edge k (see kOnB)
  int n = 0;

  void push(double px, double py, unsigned char tag) {
    if (n < kCapacity) {
      x[n] = px;
      y[n] = py;
      edge[n] = tag;
      ++n;
    }
  }
  int size() const { return n; }
  double px(int k) const { return x[k]; }
  double py(int k) const { return y[k]; }
  unsigned char tag(int k) const { return edge[k]; }
};

// Polygon a itself as the input of the first clip (every edge a's): saves copying a into
// a TaggedPolygon for the common contact that is cut by one or two edges of b.
struct PolygonA {
  const Eigen::Vector2d* v;
  int n;
  int size() const { return n; }
  double px(int k) const { return v[k].x(); }
  double py(int k) const { return v[k].y(); }
  unsigned char tag(int k) const { return static_cast<unsigned char>(k); }
};

// Sutherland–Hodgman step: keep the part of `in` left of the directed line q0 -> q0 + e
// (the inside of a counter-clockwise edge of b). Points on the line count as inside, so an
// edge of a lying on an edge of b stays a's. New edges running along the line are b's.
//
// Returns kUnchanged (every vertex inside: `out` is not written, the caller keeps `in`),
// kEmpty (every vertex outside: the polygons are separated by this edge's line) or
// kClipped (`out` holds the clipped polygon). Most edges of b do not cut a shallow
// contact, so the first pass (distances only) saves the copy in the common case.
enum class ClipResult { kUnchanged, kEmpty, kClipped };

// (Inlined by force: the hot loop and the reference both instantiate it, and a call per
// clip costs ~5 % of a DEM step.)
template <class Polygon>
[[gnu::always_inline]] inline ClipResult clip(const Polygon& in, double q0x, double q0y, double ex, double ey,
                unsigned char b_tag, TaggedPolygon& out) {
  const int n = in.size();
  double d[kCapacity];
  int outside = 0;
  for (int k = 0; k < n; ++k) {
    d[k] = ex * (in.py(k) - q0y) - ey * (in.px(k) - q0x);  // signed distance * |e|, >= 0 inside
    outside += d[k] < 0.0;
  }
  if (outside == 0) return ClipResult::kUnchanged;
  if (outside == n) return ClipResult::kEmpty;
  out.n = 0;
  int s = n - 1;
  for (int k = 0; k < n; ++k) {
    const double ds = d[s], dk = d[k];
    if (dk >= 0.0) {
      if (ds < 0.0) {
        // Entering: the edge s -> k crosses the line; the part from the crossing to k is
        // still on the same boundary as the edge s -> k.
        const double t = std::clamp(ds / (ds - dk), 0.0, 1.0);
        out.push(in.px(s) + t * (in.px(k) - in.px(s)), in.py(s) + t * (in.py(k) - in.py(s)),
                 in.tag(s));
      }
      out.push(in.px(k), in.py(k), in.tag(k));
    } else if (ds >= 0.0) {
      // Leaving: from the crossing the boundary of the clipped polygon runs along b's edge
      // until the point where it re-enters.
      const double t = std::clamp(ds / (ds - dk), 0.0, 1.0);
      out.push(in.px(s) + t * (in.px(k) - in.px(s)), in.py(s) + t * (in.py(k) - in.py(s)), b_tag);
    }
    s = k;
  }
  return ClipResult::kClipped;
}

}  // namespace

Eigen::Vector2d ConvexOverlap::normal() const {
  const double len = contact_line.norm();
  if (!(len > 0.0)) return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(contact_line.y() / len, -contact_line.x() / len);
}

namespace {

// The box, vertex average and magnitude: the part of the bounds that moves with the polygon.
//
// x and y together, as one two-lane packet (Eigen's Array2d: SSE2 on x86-64, NEON on ARM).
// Each lane does what the scalar loop did, lo = std::min(lo, x), hi = std::max(hi, x), s += x:
// Eigen's packet min and max order their operands as std::min and std::max do, so the ties
// (+0 against -0) and the sums come out with the same bits; the packed loop takes 10
// instructions per vertex where the scalar one took 17.
PolygonBounds box_and_average(const Eigen::Vector2d* v, int n) {
  Eigen::Array2d lo = v[0].array(), hi = lo, sum = Eigen::Array2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Array2d p = v[k].array();
    lo = lo.min(p);
    hi = hi.max(p);
    sum += p;
  }
  // (Stored as packets into the x, y pairs of the bounds: read lane by lane, GCC kept the
  // running box on the stack and stored it there at every vertex.)
  static_assert(offsetof(PolygonBounds, lo_y) == offsetof(PolygonBounds, lo_x) + sizeof(double) &&
                    offsetof(PolygonBounds, hi_y) == offsetof(PolygonBounds, hi_x) + sizeof(double) &&
                    offsetof(PolygonBounds, cy) == offsetof(PolygonBounds, cx) + sizeof(double),
                "PolygonBounds keeps each x, y pair adjacent");
  PolygonBounds r;
  Eigen::Map<Eigen::Array2d>(&r.lo_x) = lo;
  Eigen::Map<Eigen::Array2d>(&r.hi_x) = hi;
  Eigen::Map<Eigen::Array2d>(&r.cx) = sum / static_cast<double>(n);
  r.magnitude = std::max({std::abs(r.lo_x), std::abs(r.hi_x), std::abs(r.lo_y), std::abs(r.hi_y)});
  return r;
}

}  // namespace

PolygonBounds rigid_polygon_bounds(const Eigen::Vector2d* v, int n, double radius) {
  PolygonBounds r = box_and_average(v, n);
  r.r = radius;
  r.r2 = radius * radius;
  return r;
}

PolygonBounds polygon_bounds(const Eigen::Vector2d* v, int n) {
  PolygonBounds r = box_and_average(v, n);
  for (int k = 0; k < n; ++k) {
    const double dx = v[k].x() - r.cx, dy = v[k].y() - r.cy;
    r.r2 = std::max(r.r2, dx * dx + dy * dy);
  }
  r.r = std::sqrt(r.r2);
  return r;
}

namespace {

void check_vertex_counts(int na, int nb) {
  if (na < 3 || nb < 3 || na > kMaxPolygonVertices || nb > kMaxPolygonVertices) {
    throw InputError("convex_overlap: polygons with " + std::to_string(na) + " and " +
                     std::to_string(nb) + " vertices; each must have 3.." +
                     std::to_string(kMaxPolygonVertices));
  }
}

ConvexOverlap overlap_with_bounds(const Eigen::Vector2d* a, int na, const PolygonBounds& ba,
                                  const Eigen::Vector2d* b, int nb, const PolygonBounds& bb,
                                  Eigen::Vector2d* polygon, int* n_polygon, int* separating_edge,
                                  ContactTopology* topology, TopologyCertificate* certificate);

}  // namespace

ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb) {
  return convex_overlap(a, na, b, nb, nullptr, nullptr);
}

ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge) {
  return overlap_with_bounds(a, na, bounds_a, b, nb, bounds_b, nullptr, nullptr, separating_edge,
                             nullptr, nullptr);
}

ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge, ContactTopology* topology) {
  return overlap_with_bounds(a, na, bounds_a, b, nb, bounds_b, nullptr, nullptr, separating_edge,
                             topology, nullptr);
}

ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge, ContactTopology* topology,
                             TopologyCertificate* certificate) {
  return overlap_with_bounds(a, na, bounds_a, b, nb, bounds_b, nullptr, nullptr, separating_edge,
                             topology, certificate);
}

ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb,
                             Eigen::Vector2d* polygon, int* n_polygon) {
  check_vertex_counts(na, nb);
  return overlap_with_bounds(a, na, polygon_bounds(a, na), b, nb, polygon_bounds(b, nb), polygon,
                             n_polygon, nullptr, nullptr, nullptr);
}

namespace {

// Whether the bounding boxes of a and b are apart (or only touch): then they do not overlap.
[[gnu::always_inline]] inline bool boxes_apart(const PolygonBounds& ba, const PolygonBounds& bb) {
  return ba.hi_x <= bb.lo_x || bb.hi_x <= ba.lo_x || ba.hi_y <= bb.lo_y || bb.hi_y <= ba.lo_y;
}

// Where a contact without area is reported: between the two vertex averages. (A function, so
// that it is computed only where it is reported: as a local, GCC did not sink it into the
// branches, ten instructions on every certified evaluation.)
[[gnu::always_inline]] inline Eigen::Vector2d no_contact_point(const PolygonBounds& ba,
                                                              const PolygonBounds& bb) {
  return Eigen::Vector2d(0.5 * (ba.cx + bb.cx), 0.5 * (ba.cy + bb.cy));
}

// Rounding noise in the coordinates is ~eps * (coordinate magnitude); the overlap is no
// larger than the intersection of the two bounding boxes. An area below a generous multiple
// of noise * size is a touching contact (tangency, shared vertex or edge) and carries no
// area; an edge shorter than the noise has a meaningless tag.
struct Rounding {
  double size, noise;
  [[gnu::always_inline]] Rounding(const PolygonBounds& ba, const PolygonBounds& bb)
      : size(std::max(std::min(ba.hi_x, bb.hi_x) - std::max(ba.lo_x, bb.lo_x),
                      std::min(ba.hi_y, bb.hi_y) - std::max(ba.lo_y, bb.lo_y))),
        noise(8.0 * DBL_EPSILON * std::max(ba.magnitude, size)) {}  // (max |coordinate| of a's box)
  /// Whether twice the area `twice` is that of a real overlap, not of a touching contact.
  bool is_area(double twice) const { return 0.5 * twice > 8.0 * noise * size; }
};

// k + 1, or 0 where that is n: the vertex after k of an n-gon, without a branch. (The wrap is
// taken once per loop over a polygon, at a place that differs from contact to contact, which
// the branch predictor cannot learn over the thousands of contacts of a step.)
[[gnu::always_inline]] inline int next_index(int k, int n) {
  const int k1 = k + 1;
  return k1 & -static_cast<int>(k1 != n);
}

// Twice the area and the first moment of the polygon (x, y) of n vertices, relative to its
// vertex 0 (no cancellation far from the origin); its area centroid is centroid().
//
// The triangle fan from vertex 0: the edges at vertex 0 (k = 0 and k = n - 1) give terms
// u x v with u = 0 or v = 0, a zero of either sign, which leave every sum as it is (the sums
// start at +0 and are never -0: a sum of doubles is -0 only if every term is), so the loop
// runs over k = 1 .. n - 2 only, with the same bits; for the triangles of most contacts of a
// packing that is one term instead of three.
struct AreaMoments {
  double x0, y0, twice = 0.0, mx = 0.0, my = 0.0;
  [[gnu::always_inline]] AreaMoments(const double* x, const double* y, int n) : x0(x[0]), y0(y[0]) {
    for (int k = 1; k + 1 < n; ++k) {
      const int k1 = k + 1;
      const double ux = x[k] - x0, uy = y[k] - y0;
      const double vx = x[k1] - x0, vy = y[k1] - y0;
      const double c = ux * vy - uy * vx;
      twice += c;
      mx += c * (ux + vx);
      my += c * (uy + vy);
    }
  }
  [[gnu::always_inline]] Eigen::Vector2d centroid() const {
    return Eigen::Vector2d(x0 + mx / (3.0 * twice), y0 + my / (3.0 * twice));
  }
};

// The area pass over the intersection polygon p, shared by the fast path and the full clip:
// area, centroid, crossings and contact line, or no contact.
[[gnu::always_inline]] inline ConvexOverlap area_pass(const TaggedPolygon& p, const Eigen::Vector2d* a, int na,
                        const PolygonBounds& ba, const Eigen::Vector2d* b, int nb,
                        const PolygonBounds& bb, Eigen::Vector2d* polygon, int* n_polygon) {
  ConvexOverlap result;
  if (p.n < 3) {
    result.centroid = no_contact_point(ba, bb);
    return result;
  }

  const Rounding rounding(ba, bb);
  const double size = rounding.size, noise = rounding.noise;

  // Area and first moment; the contact line C = Σ of the edges on a's boundary, and the
  // crossings = tag changes between consecutive edges of non-negligible length.
  const AreaMoments moments(p.x, p.y, p.n);
  const double twice = moments.twice;
  double cx = 0.0, cy = 0.0;
  int crossings = 0, first_tag = -1, last_tag = -1;
  const double x0 = moments.x0, y0 = moments.y0;
  for (int k = 0; k < p.n; ++k) {
    const int k1 = k + 1 == p.n ? 0 : k + 1;
    const double ux = p.x[k] - x0, uy = p.y[k] - y0;
    const double vx = p.x[k1] - x0, vy = p.y[k1] - y0;
    const double ex = vx - ux, ey = vy - uy;
    const bool on_a = p.edge[k] < kOnB;
    if (on_a) cx += ex, cy += ey;
    if (std::abs(ex) > noise || std::abs(ey) > noise) {
      const int tag = on_a;
      if (first_tag < 0) first_tag = tag;
      else if (tag != last_tag) ++crossings;
      last_tag = tag;
    }
  }
  if (first_tag >= 0 && first_tag != last_tag) ++crossings;
  if (!rounding.is_area(twice)) {
    result.centroid = no_contact_point(ba, bb);
    return result;
  }
  result.area = 0.5 * twice;
  result.centroid = moments.centroid();
  result.n_crossings = crossings;
  if (polygon && n_polygon) {
    // The polygon without its (numerically) zero-length edges.
    int m = 0;
    for (int k = 0; k < p.n; ++k) {
      const int k1 = k + 1 == p.n ? 0 : k + 1;
      if (std::abs(p.x[k1] - p.x[k]) > noise || std::abs(p.y[k1] - p.y[k]) > noise) {
        polygon[m++] = Eigen::Vector2d(p.x[k1], p.y[k1]);
      }
    }
    *n_polygon = m;
  }

  if (crossings >= 2 && cx * cx + cy * cy > 1e-18 * result.area) {
    result.contact_line = Eigen::Vector2d(cx, cy);
    return result;
  }
  // No usable crossing line: the normal along the centroid line from a to b.
  result.fallback = true;
  Eigen::Vector2d d = polygon_centroid(b, nb) - polygon_centroid(a, na);
  const double tiny = 1e-12 * std::max(size, std::sqrt(result.area));
  if (!(d.norm() > tiny)) d = Eigen::Vector2d(std::sqrt(result.area), 0.0);
  result.contact_line = Eigen::Vector2d(-d.y(), d.x());
  return result;
}

// Signed distance * |edge| of p from the line of edge k of the n-gon v, >= 0 inside: the
// formula of clip(). (Inlined by force: a call per distance cost a fifth of the time.)
[[gnu::always_inline]] inline double line_distance(const Eigen::Vector2d* v, int n,
                                                   const Eigen::Vector2d& p, int k) {
  const Eigen::Vector2d& q0 = v[k];
  const Eigen::Vector2d& q1 = v[next_index(k, n)];
  return (q1.x() - q0.x()) * (p.y() - q0.y()) - (q1.y() - q0.y()) * (p.x() - q0.x());
}

// The smallest line_distance of p from the edge lines of the n-gon v: >= 0 iff p is inside v.
// (The minimum over the edges without branches: the loop vectorises, and the one decision
// per chain vertex below is nearly always "inside".)
[[gnu::always_inline]] inline double inside_distance(const Eigen::Vector2d* v, int n,
                                                     const Eigen::Vector2d& p) {
  double d_min = line_distance(v, n, p, n - 1);
  for (int k = 0; k + 1 < n; ++k) d_min = std::min(d_min, line_distance(v, n, p, k));
  return d_min;
}

// |q - p| in the 1-norm. (A function inlined by force: GCC left the lambda it replaces out
// of line, four calls per contact.)
[[gnu::always_inline]] inline double l1_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  return std::abs(q.x() - p.x()) + std::abs(q.y() - p.y());
}

// What the full check of a topology found (overlap_from_topology), for its certificate: the
// margins by which each comparison passed, and the sizes the bound needs.
struct CheckMargins {
  double slack;    // least |F| of a comparison with 0: the crossing signs, the containment
  double margin;   // least collinearity margin F0 - F1 of the four crossing edges
  double edge_l1;  // largest |e|_1 of the four crossing edges
  // A crossing C1 or C2 of P: a's edge across b's line at distances d0 < 0 <= d1 (or the
  // reverse) of a's edge ends.
  struct Crossing {
    double span;    // |d1 - d0|
    double edge;    // |e|_1 of a's edge
    double line;    // |e|_1 of b's edge (the line of the d's)
    double reach;   // the larger |r|_1 of the two d's (a's vertex less the line's first)
  } crossing[2];
  // P: its n edges' max(|Δx|, |Δy|) (edge k from vertex k to k + 1, cyclically), with C1 at
  // vertex 0 and C2 at vertex c2, the others vertices of a or b.
  const double* edge_length;
  int n, c2;
};

// The certificate of a topology that passed the full check (TopologyCertificate): the
// relative motion up to which every comparison of the full check keeps its outcome, so that
// the trusted evaluation may skip them all.
//
// (1) The orientation comparisons. Each is of a value F = e x r, e = q1 - q0 an edge of one
// polygon and r = p - q0 for a vertex p of the other, with 0 (the crossing signs of both
// polygons' crossing edges and the chain containment; `slack` is the least |F| found, on the
// right side) or with a threshold (the collinearity margins: G = F0 - F1, two values of the
// same edge, against T = 2^8 ulps(M) |e|_1; `margin` is the least G, `edge_l1` the largest
// |e|_1). With a's translation taken out (F is translation invariant), a motion moves a's
// vertices by da and b's by db, da + db <= D; then |Δe| <= 2D, |Δr| <= D and
//     |ΔF| <= |Δe| |r| + |e| |Δr| + |Δe| |Δr| <= D (L + 2 Rr + 2 D),
// where L >= |e| (an edge is no longer than the diameter 2R of its polygon's vertex circle)
// and Rr >= |r| (p and q0 lie within R_a and R_b of the two vertex averages). One computed F
// differs from the exact one by at most 4u |e| |r| (two differences, two products, one
// difference; u the unit roundoff), here eps with every length grown by the largest motion
// allowed (`cap`). So a comparison with 0 keeps its outcome while D S < slack - 2 eps,
// S = L + 2 Rr + 8 cap, and a margin while 2 D S < G (1 - 2u) - 4 eps - T_max, T_max the
// threshold at twice today's magnitude M (the certificate ends when M doubles).
//
// (2) The edge lengths of P: every edge max(|Δx|, |Δy|) longer than 4 noise, so that none is
// ambiguous and both runs have a long edge. (The area and contact line tests are kept in the
// trusted evaluation: a few instructions, and the area of a slight overlap changes fast.) A
// chain vertex of P moves by at most D. A crossing C = a0 + s (a1 - a0), s = -d0 / (d1 - d0),
// d0 < 0 <= d1 (or the reverse) the F values of a's edge ends against b's line, moves faster:
// with the span g = d1 - d0 and the d's changed by at most ΔF each, |Δs| <= ΔF / g' (g' the
// span after), and for these F (b's edge e_b, r from its first vertex to a's vertex)
// ΔF <= D (2 |r| + |e_b| + 4 cap) = D S_d, with |r| and |e_b| of this crossing. So the exact
// crossing moves by at most (3 + |e_a| S_d / g') D relative to a's translation (a's vertex and
// the rotation of its edge add D and 2D). The computed crossing differs from the exact one by
// at most |e_a| (eps / g~ + 3u) + 16u (|e_a| + 2M) at either time (the d's rounding through
// the ratio, the ratio's and the interpolation's own). D <= g / (16 S_d) keeps every span in
// these formulas above 7/8 g - 6 eps. So a vertex of P moves by at most lever D + kappa
// (chain vertices: lever 1, kappa 0), an edge's max(|Δx|, |Δy|) by at most the sum over its
// two ends (plus its own rounding, u of itself at either time), and it must stay above
// 4 noise_max, the noise at twice the magnitude and the largest box overlap.
// The motion the caller measures is that of the exact rigid placement; the placed (rounded)
// vertices differ from it by up to ~16u (|x| + 2R) each, at either time, so that much is taken
// off. Every bound is rounded outwards by factors far above the rounding of its own arithmetic.
void certify(const PolygonBounds& ba, const PolygonBounds& bb, const CheckMargins& m,
             TopologyCertificate* certificate) {
  constexpr double u = 0.5 * DBL_EPSILON;
  const double magnitude = std::max(ba.magnitude, bb.magnitude);
  const double ra = ba.r * (1.0 + 0x1p-30) + 64.0 * u * (2.0 * magnitude + ba.r);
  const double rb = bb.r * (1.0 + 0x1p-30) + 64.0 * u * (2.0 * magnitude + bb.r);
  const double r_min = std::min(ra, rb);
  const double cap = 0x1p-10 * r_min;
  const double length = 2.0 * std::max(ra, rb);
  const double reach = (ra + rb + std::abs(ba.cx - bb.cx) + std::abs(ba.cy - bb.cy)) * (1.0 + 0x1p-30);
  const double sensitivity = length + 2.0 * reach + 8.0 * cap;
  const double eps = 8.0 * u * (length + 4.0 * cap) * (reach + 4.0 * cap);
  // (1)
  const double threshold = 1024.0 * u * magnitude * (m.edge_l1 + 4.0 * cap) * (1.0 + 8.0 * u);
  const double by_sign = (m.slack - 2.0 * eps) / sensitivity;
  const double by_margin = (m.margin * (1.0 - 2.0 * u) - 4.0 * eps - threshold * (1.0 + 2.0 * u)) /
                           (2.0 * sensitivity);
  // (2)
  // Each vertex of P moves by at most lever D + kappa: a chain vertex by D (lever 1, kappa 0),
  // a crossing as (2) says.
  double lever[2], kappa[2];
  double by_span = cap;
  bool crossings_bounded = true;
  for (int c = 0; c < 2; ++c) {
    const CheckMargins::Crossing& x = m.crossing[c];
    const double d_sensitivity = (2.0 * x.reach + x.line + 4.0 * cap) * (1.0 + 0x1p-20);
    by_span = std::min(by_span, x.span / (16.0 * d_sensitivity));
    const double span = (0.875 * x.span - 6.0 * eps) * (1.0 - 0x1p-20);
    const double edge = x.edge + 2.0 * cap;
    lever[c] = (3.0 + edge * d_sensitivity / span) * (1.0 + 0x1p-20);
    kappa[c] = 2.0 * (edge * (eps / span + 3.0 * u) + 16.0 * u * (edge + 2.0 * magnitude)) *
               (1.0 + 0x1p-20);
    crossings_bounded = crossings_bounded && span > 0.0 && std::isfinite(lever[c]) &&
                        std::isfinite(kappa[c]);  // (false also for NaN)
  }
  // Every edge of P stays longer than 4 noise: the noise at twice the magnitude and the
  // largest box overlap (Rounding).
  const double size_max = 2.0 * r_min * (1.0 + 0x1p-20) + 256.0 * u * magnitude;
  const double noise_max = 16.0 * u * std::max(2.0 * magnitude, size_max) * (1.0 + 0x1p-20);
  double by_shape = cap;
  for (int k = 0; k < m.n; ++k) {
    const int k1 = k + 1 == m.n ? 0 : k + 1;
    const double len = m.edge_length[k];
    const int ck = k == 0 ? 0 : (k == m.c2 ? 1 : -1), ck1 = k1 == 0 ? 0 : (k1 == m.c2 ? 1 : -1);
    const double l = (ck < 0 ? 1.0 : lever[ck]) + (ck1 < 0 ? 1.0 : lever[ck1]);
    const double free = len * (1.0 - 4.0 * u) - 4.0 * noise_max * (1.0 + 4.0 * u) -
                        (ck < 0 ? 0.0 : kappa[ck]) - (ck1 < 0 ? 0.0 : kappa[ck1]);
    by_shape = free > 0.0 ? std::min(by_shape, free / l) : -1.0;  // (NaN: none)
    if (!(by_shape > 0.0)) break;
  }
  const double placement = 512.0 * u * (2.0 * magnitude + ra + rb);
  const bool all_positive = by_sign > 0.0 && by_margin > 0.0 && by_span > 0.0 && crossings_bounded &&
                            by_shape > 0.0;  // (false also for NaN)
  certificate->allowed_motion =
      all_positive ? std::min({cap, by_sign, by_margin, by_span, by_shape}) * (1.0 - 0x1p-20) -
                         placement  // < 0: none
                   : -1.0;
  certificate->magnitude = magnitude;
  certificate->renewed = true;
}

// Appends the crossing of a's edge p0 -> p1 with a line, from the line distances d0, d1 of
// its end points (opposite signs), to the polygon (px, py) of n vertices. (A function, not a
// lambda, so that it can be inlined by force: GCC left the lambda out of line, a call per
// crossing and ~5 % of a DEM step.)
[[gnu::always_inline]] inline void add_crossing(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                                                double d0, double d1, double* px, double* py, int& n) {
  const double s = d0 / (d0 - d1);
  px[n] = p0.x() + s * (p1.x() - p0.x());
  py[n++] = p0.y() + s * (p1.y() - p0.y());
}

// The overlap of a contact of two crossings from its topology t (ContactTopology), without
// clipping; false if t does not describe the overlap of a and b (then nothing is known).
//
// Why the checks below prove that the polygon P = (C1, a-chain, C2, b-chain) is the
// intersection a ∩ b. (i) The four sign conditions say that edge a_in of a and edge b_in of
// b cross (each one's end points lie on opposite sides of the other's line), in the
// direction that makes a enter b there, and likewise edges a_out and b_out with a leaving:
// C1 and C2 lie on the boundaries of both polygons. (ii) Every vertex of the a-chain lies
// inside every edge line of b, so inside b; every vertex of the b-chain inside a. So every
// vertex of P lies in a ∩ b, and by convexity so does P, and P's boundary runs along the
// part of a's boundary inside b and the part of b's boundary inside a: the boundary of
// a ∩ b, walked once counter-clockwise. Hence P = a ∩ b, and in exact arithmetic only the
// true topology passes (the boundary of a ∩ b has one decomposition into chains). (iii)
// keeps out what only rounding would decide: crossings of collinear edges, chains of
// rounding size, near-touching contacts (docs/dem-geometry.md).
//
// Cost: the eight crossing distances, (vertices of both chains) x (edges of the other
// polygon) containment distances, two divisions and the area pass of a 3–6-gon; no
// clipping, no buffer writes beyond the polygon itself, branches that repeat from step to
// step (the topology of a contact rarely changes).
//
// kTrusted: a TopologyCertificate vouches for the comparisons of e_*, their collinearity
// margins and the chain containment (they would pass), which are then not made. Otherwise,
// if `certificate` is given and every check passes, a new certificate is written to it.
template <bool kTrusted>
[[gnu::always_inline]] inline bool overlap_from_topology(const Eigen::Vector2d* a, int na,
                                                         const PolygonBounds& ba,
                                                         const Eigen::Vector2d* b, int nb,
                                                         const PolygonBounds& bb,
                                                         const ContactTopology& t,
                                                         ConvexOverlap* out,
                                                         TopologyCertificate* certificate) {
  const int i1 = t.a_in, k1 = t.b_in, i2 = t.a_out, k2 = t.b_out;
  // (A certificate is made only by this check of the same topology and polygons, so the
  // trusted evaluation knows the indices to be valid.)
  if constexpr (!kTrusted) {
    if (i1 < 0 || i1 >= na || i2 < 0 || i2 >= na || k1 < 0 || k1 >= nb || k2 < 0 || k2 >= nb)
      return false;
  }
  const int n_chain_a = i2 - i1 + (i2 < i1 ? na : 0);  // vertices i1 + 1 .. i2 of a
  const int n_chain_b = k1 - k2 + (k1 < k2 ? nb : 0);  // vertices k2 + 1 .. k1 of b
  if constexpr (!kTrusted) {
    if (n_chain_a + n_chain_b == 0) return false;  // two lines cross once: no area
  }
  const auto next_a = [na](int k) { return next_index(k, na); };
  const auto next_b = [nb](int k) { return next_index(k, nb); };
  const int i1n = next_a(i1), i2n = next_a(i2), k1n = next_b(k1), k2n = next_b(k2);
  // (i) a's edge i1 enters b's line k1, b's edge k1 leaves a's line i1; a's edge i2 leaves
  // b's line k2, b's edge k2 enters a's line i2.
  const double d_in0 = line_distance(b, nb, a[i1], k1);
  const double d_in1 = line_distance(b, nb, a[i1n], k1);
  const double d_out0 = line_distance(b, nb, a[i2], k2);
  const double d_out1 = line_distance(b, nb, a[i2n], k2);
  // Every comparison below is made only by the full check; a certificate vouches for all of
  // them (certify), and the trusted evaluation computes only P, its area and centroid and the
  // contact line, with the same operations as the full check after passing.
  // (The values, spans and edge lengths are kept for the certificate.)
  double e_in0 = 0.0, e_in1 = 0.0, e_out0 = 0.0, e_out1 = 0.0;
  double l1_in = 0.0, l1_out = 0.0, l1_b_in = 0.0, l1_b_out = 0.0;
  if constexpr (!kTrusted) {
    if (!(d_in0 < 0.0 && d_in1 >= 0.0 && d_out0 >= 0.0 && d_out1 < 0.0)) return false;
    // Two (nearly) collinear edges have no well-defined crossing: the crossing parameter is a
    // ratio of rounding noise (the distances' noise is a few ulps of the coordinates times the
    // edge length). Left to the clip, which has its own convention for collinear edges. The
    // margin, 2^8 ulps, is passed by every crossing at an angle above ~1e-12 rad.
    const double ulps = 256.0 * DBL_EPSILON * std::max(ba.magnitude, bb.magnitude);
    l1_b_in = l1_distance(b[k1], b[k1n]), l1_b_out = l1_distance(b[k2], b[k2n]);
    if (!(d_in1 - d_in0 > ulps * l1_b_in && d_out0 - d_out1 > ulps * l1_b_out)) return false;
    // The same for b's edges against a's lines.
    e_in0 = line_distance(a, na, b[k1], i1), e_in1 = line_distance(a, na, b[k1n], i1);
    e_out0 = line_distance(a, na, b[k2], i2), e_out1 = line_distance(a, na, b[k2n], i2);
    if (!(e_in0 >= 0.0 && e_in1 < 0.0 && e_out0 < 0.0 && e_out1 >= 0.0)) return false;
    l1_in = l1_distance(a[i1], a[i1n]), l1_out = l1_distance(a[i2], a[i2n]);
    if (!(e_in0 - e_in1 > ulps * l1_in && e_out1 - e_out0 > ulps * l1_out)) return false;
  }
  // (ii) the chains, and P itself: C1, a-chain, C2, b-chain. A crossing is interpolated on
  // a's edge p0 -> p1 from the distances d0, d1 of opposite sign: s in (0, 1], since
  // |d0 - d1| >= |d0| also in floating point.
  double px[kMaxOverlapVertices + 2], py[kMaxOverlapVertices + 2];
  int n = 0;
  double inside_min = std::numeric_limits<double>::infinity();  // the chains' least depth
  add_crossing(a[i1], a[i1n], d_in0, d_in1, px, py, n);
  for (int q = 0, j = i1n; q < n_chain_a; ++q, j = next_a(j)) {
    if constexpr (!kTrusted) {
      const double depth = inside_distance(b, nb, a[j]);
      if (depth < 0.0) return false;
      inside_min = std::min(inside_min, depth);
    }
    px[n] = a[j].x();
    py[n++] = a[j].y();
  }
  add_crossing(a[i2], a[i2n], d_out0, d_out1, px, py, n);
  for (int q = 0, j = k2n; q < n_chain_b; ++q, j = next_b(j)) {
    if constexpr (!kTrusted) {
      const double depth = inside_distance(a, na, b[j]);
      if (depth < 0.0) return false;
      inside_min = std::min(inside_min, depth);
    }
    px[n] = b[j].x();
    py[n++] = b[j].y();
  }
  // Area and first moment relative to C1, as the area pass of the clip.
  const AreaMoments moments(px, py, n);
  const double cx = px[n_chain_a + 1] - px[0], cy = py[n_chain_a + 1] - py[0];  // C = C2 - C1
  const double area = 0.5 * moments.twice;
  // (iii) The clip counts crossings over the edges longer than the noise, so a part of P
  // whose edges are all shorter (a chain of rounding size) is one it sees without crossings,
  // and an edge within a factor 4 of that length could be seen either way: both left to the
  // clip, as are (nearly) touching contacts and those without a usable contact line. (P's
  // edges 0 .. n_chain_a lie on a, the others on b.)
  const Rounding rounding(ba, bb);
  double edge_length[kMaxOverlapVertices + 1];
  if constexpr (!kTrusted) {
    // (Flags combined without branches: which edge is long differs from contact to contact.)
    // (P's vertex 0 repeated after its last, so that edge k ends at k + 1 without a wrap: n
    // is at most na + nb = kMaxOverlapVertices, within the arrays.)
    px[n] = px[0];
    py[n] = py[0];
    bool ambiguous = false, long_on_a = false, long_on_b = false;
    for (int k = 0; k < n; ++k) {
      const double len = std::max(std::abs(px[k + 1] - px[k]), std::abs(py[k + 1] - py[k]));
      edge_length[k] = len;  // (for the certificate)
      ambiguous |= (len > 0.25 * rounding.noise) & (len <= 4.0 * rounding.noise);
      const bool is_long = len > rounding.noise, on_a = k <= n_chain_a;
      long_on_a |= is_long & on_a;
      long_on_b |= is_long & !on_a;
    }
    if (ambiguous | !long_on_a | !long_on_b) return false;
  }
  // (Two comparisons of a few instructions that the trusted evaluation makes too.)
  if (!rounding.is_area(0.25 * moments.twice)) return false;  // (nearly) touching
  if (!(cx * cx + cy * cy > 1e-18 * area)) return false;      // the clip's fallback normal
  out->area = area;
  out->centroid = moments.centroid();
  out->contact_line = Eigen::Vector2d(cx, cy);
  out->n_crossings = 2;
  out->fallback = false;
  if constexpr (!kTrusted) {
    if (certificate) {
      CheckMargins m;
      m.slack = std::min({-d_in0, d_in1, d_out0, -d_out1, e_in0, -e_in1, -e_out0, e_out1, inside_min});
      m.margin = std::min({d_in1 - d_in0, d_out0 - d_out1, e_in0 - e_in1, e_out1 - e_out0});
      m.edge_l1 = std::max({l1_in, l1_out, l1_b_in, l1_b_out});
      m.crossing[0] = {d_in1 - d_in0, l1_in, l1_b_in,
                       std::max(l1_distance(b[k1], a[i1]), l1_distance(b[k1], a[i1n]))};
      m.crossing[1] = {d_out0 - d_out1, l1_out, l1_b_out,
                       std::max(l1_distance(b[k2], a[i2]), l1_distance(b[k2], a[i2n]))};
      m.edge_length = edge_length, m.n = n, m.c2 = n_chain_a + 1;
      certify(ba, bb, m, certificate);
    }
  }
  return true;
}

// The topology of a clipped overlap polygon p with two crossings, read off its edge tags
// (over the edges longer than `noise`, as the area pass counts crossings): one run of a's
// edges a_in .. a_out, one run of b's edges b_out .. b_in. False if p is not of that form.
bool topology_of_clip(const TaggedPolygon& p, double noise, ContactTopology* t) {
  unsigned char tags[kCapacity];
  int m = 0;
  for (int k = 0; k < p.n; ++k) {
    const int k1 = k + 1 == p.n ? 0 : k + 1;
    if (std::abs(p.x[k1] - p.x[k]) > noise || std::abs(p.y[k1] - p.y[k]) > noise)
      tags[m++] = p.edge[k];
  }
  int start = -1;  // the one edge of a that follows an edge of b
  for (int q = 0; q < m; ++q) {
    const bool prev_on_b = tags[q == 0 ? m - 1 : q - 1] >= kOnB;
    if (prev_on_b && tags[q] < kOnB) {
      if (start >= 0) return false;
      start = q;
    }
  }
  if (start < 0) return false;
  int q = 0;
  const auto tag = [&](int r) { return tags[(start + r) % m]; };
  ContactTopology found;
  found.a_in = static_cast<std::int8_t>(tag(0));
  while (q < m && tag(q) < kOnB) found.a_out = static_cast<std::int8_t>(tag(q++));
  found.b_out = static_cast<std::int8_t>(tag(q) - kOnB);
  while (q < m) found.b_in = static_cast<std::int8_t>(tag(q++) - kOnB);
  *t = found;
  return true;
}

// Whether every vertex of p lies outside the line of edge k of the n-gon q by more than
// `ulps` ulps of `magnitude` (the larger coordinate magnitude of the two polygons) times the
// edge's 1-norm length, in line_distance (signed distance * |e|, >= 0 inside).
[[gnu::always_inline]] inline bool outside_edge_line(const Eigen::Vector2d* q, int nq, int k,
                                                     const Eigen::Vector2d* p, int np,
                                                     double ulps, double magnitude) {
  const double margin = ulps * DBL_EPSILON * magnitude * l1_distance(q[k], q[next_index(k, nq)]);
  double d_max = -std::numeric_limits<double>::infinity();
  for (int m = 0; m < np; ++m) d_max = std::max(d_max, line_distance(q, nq, p[m], k));
  return d_max < -margin;
}

// The margins of a separating-edge hint, in ulps of the coordinates (times the edge length).
//
// An edge of b: every vertex of a outside its line by 2^9 ulps. The running polygon of the
// clip lies on a's hull up to a few ulps (its vertices are a's or crossings interpolated on
// the running polygon's edges), so when the clip reaches that edge every vertex is outside
// and the clip ends empty there, if not earlier.
//
// An edge k of a: every vertex of b outside its line by 2^20 ulps. The clip of a by b's
// half-planes then ends empty as well, but later and for a subtler reason. Every vertex of the
// running polygon is a vertex of a or a crossing interpolated between two earlier ones, so it
// lies on a's side of line k up to the rounding of at most 16 interpolations, δ ≲ 10^2 ulps;
// and once b's edge h has clipped, it lies inside h's line up to the same order (the rounding
// of the distances that placed the crossing, and of the interpolations after it). A vertex
// left after every clip would lie within δ of each of b's edge lines, hence within
// δ / sin(θ/2) of b (θ the sharpest corner of b), and on a's side of line k up to δ:
// impossible while b is farther than δ (1 + 1/sin(θ/2)) beyond line k. 2^20 ulps covers
// corners down to ~0.01° (tested on needles, ConvexOverlap.AHintOnAnEdgeOfAGivesTheBitsOfTheFullClip);
// below that margin the pair is left to the clip.
//
// Why the search and the edges of a: until session 16 the hint was only the edge of b at which
// the clip ended empty while the running polygon was still a itself. A pair apart whose
// separating edge of b comes after an edge that cuts a, or that only an edge of a separates (a
// corner of b pointing at a's side, so that a straddles both edge lines of b at that corner),
// got no hint and was clipped until empty at every step: 15-21 % of the narrow phase's calls
// in the relaxed packings (docs/dem-geometry.md, "Separating-edge hints").
constexpr double kHintUlpsOnB = 0x1p9, kHintUlpsOnA = 0x1p20;
static_assert(kHintSeparationUlps * kHintSeparationUlps >= 2.0 * kHintUlpsOnA * kHintUlpsOnA &&
                  kHintUlpsOnA >= kHintUlpsOnB,
              "hint_separation's margin covers both kinds of hint");

// Whether the separating-edge hint `hint` (an edge of b, or kSeparatingEdgeOfA + k for edge k
// of a) separates the pair with its margin; false for a hint that names no edge.
[[gnu::always_inline]] inline bool hint_separates(const Eigen::Vector2d* a, int na,
                                                  const Eigen::Vector2d* b, int nb, int hint,
                                                  double magnitude) {
  const int k = hint - kSeparatingEdgeOfA;
  if (k < 0)
    return hint >= 0 && hint < nb && outside_edge_line(b, nb, hint, a, na, kHintUlpsOnB, magnitude);
  return k < na && outside_edge_line(a, na, k, b, nb, kHintUlpsOnA, magnitude);
}

}  // namespace

double hint_separation(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb,
                       int hint) {
  const int k = hint - kSeparatingEdgeOfA;
  const bool on_a = k >= 0;
  if (hint < 0 || (on_a ? k >= na : hint >= nb)) return -std::numeric_limits<double>::infinity();
  // The edge's polygon q and the other polygon p, as in hint_separates.
  const Eigen::Vector2d* q = on_a ? a : b;
  const Eigen::Vector2d* p = on_a ? b : a;
  const int nq = on_a ? na : nb, np = on_a ? nb : na, e = on_a ? k : hint;
  double d_max = -std::numeric_limits<double>::infinity();
  for (int m = 0; m < np; ++m) d_max = std::max(d_max, line_distance(q, nq, p[m], e));
  return -d_max / (q[next_index(e, nq)] - q[e]).norm();
}

// The gate of the certified evaluation and the evaluation. (The boxes are compared too: the
// full path reports no contact on boxes apart whatever the topology. When the full path calls
// this, it has compared them already; a repeat of four comparisons, kept so that the gate is
// written once.)
bool certified_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& ba,
                       const Eigen::Vector2d* b, int nb, const PolygonBounds& bb,
                       const ContactTopology& topology, const TopologyCertificate& certificate,
                       ConvexOverlap* out) {
  if (!(topology.known() && certificate.valid() &&
        certificate.motion * (1.0 + 0x1p-20) <= certificate.allowed_motion &&
        std::max(ba.magnitude, bb.magnitude) <= 2.0 * certificate.magnitude))
    return false;
  if (boxes_apart(ba, bb)) return false;
  return overlap_from_topology<true>(a, na, ba, b, nb, bb, topology, out, nullptr);
}

namespace {

// A separating edge of a no-contact pair, as a hint that hint_separates accepts, or -1: b's
// edges first (the smaller margin), then a's.
int find_separating_edge(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb,
                         double magnitude) {
  for (int k = 0; k < nb; ++k)
    if (hint_separates(a, na, b, nb, k, magnitude)) return k;
  for (int k = 0; k < na; ++k)
    if (hint_separates(a, na, b, nb, kSeparatingEdgeOfA + k, magnitude)) return kSeparatingEdgeOfA + k;
  return -1;
}

ConvexOverlap overlap_with_bounds(const Eigen::Vector2d* a, int na, const PolygonBounds& ba,
                                  const Eigen::Vector2d* b, int nb, const PolygonBounds& bb,
                                  Eigen::Vector2d* polygon, int* n_polygon, int* separating_edge,
                                  ContactTopology* topology, TopologyCertificate* certificate) {
  if (n_polygon) *n_polygon = 0;
  if (certificate) certificate->renewed = certificate->used = false;
  const int hint = separating_edge ? *separating_edge : -1;
  if (separating_edge) *separating_edge = -1;
  ConvexOverlap result;

  // Bounding boxes: the cheap rejection of most broad-phase candidates (the Verlet skin
  // makes many of them non-overlapping).
  if (boxes_apart(ba, bb)) {
    if (topology) *topology = ContactTopology{};
    if (certificate) certificate->clear();
    result.centroid = no_contact_point(ba, bb);
    return result;
  }
  // The topology of the last call: if it still describes the overlap, nothing to clip. With a
  // certificate that covers the motion since it was made, most of the check is known to pass.
  if (topology && topology->known()) {
    if (certificate && certified_overlap(a, na, ba, b, nb, bb, *topology, *certificate, &result)) {
      certificate->used = true;
      return result;
    }
    // (A trusted evaluation that fails, fails here too: the comparisons it kept are the same.)
    if (overlap_from_topology<false>(a, na, ba, b, nb, bb, *topology, &result, certificate))
      return result;
    *topology = ContactTopology{};
  }
  if (certificate) certificate->clear();
  // The hint: if the other polygon lies outside the hinted edge's line by more than any
  // rounding of the clip below could move a point (kHintUlpsOnB, kHintUlpsOnA), the full
  // algorithm would end empty, so the answer is known.
  if (hint >= 0 && hint_separates(a, na, b, nb, hint, std::max(ba.magnitude, bb.magnitude))) {
    *separating_edge = hint;
    result.centroid = no_contact_point(ba, bb);
    return result;
  }
  TaggedPolygon buf[2];
  TaggedPolygon* cur = &buf[0];
  TaggedPolygon* nxt = &buf[1];
  // Until the first real cut the running polygon is a itself, read in place.
  bool cur_is_a = true;

  // Clip a successively by the half-planes of b's edges, ping-ponging two stack buffers.
  // A circle around a (centre: vertex average, radius: largest vertex distance) decides
  // most edges of b with one distance: an edge line farther than the radius from the
  // centre on the inner side cannot cut a (nor anything clipped from a: the clip would copy
  // the running polygon unchanged); on the outer side it separates the polygons (the clip
  // would end empty). Only the 1–3 edges of b that face a are clipped for real. The radius
  // is widened by 2^10 ulps of the coordinates, far more than the rounding of the distances
  // in clip() and of the running polygon's vertices (which lie on a's hull up to a few
  // ulps), so a skipped clip is one whose every computed distance has the decided sign:
  // the result has the bits of the full clip (convex_overlap_full_clip; tested).
  const double acx = ba.cx, acy = ba.cy;
  const double r_safe = ba.r * (1.0 + 64.0 * DBL_EPSILON) +
                        1024.0 * DBL_EPSILON * std::max(ba.magnitude, bb.magnitude);
  const double ar2 = r_safe * r_safe;
  for (int k = 0; k < nb; ++k) {
    const Eigen::Vector2d& q0 = b[k];
    const Eigen::Vector2d& q1 = b[k + 1 == nb ? 0 : k + 1];
    const double ex = q1.x() - q0.x(), ey = q1.y() - q0.y();
    const double dc = ex * (acy - q0.y()) - ey * (acx - q0.x());
    if (dc * dc >= ar2 * (ex * ex + ey * ey)) {
      if (dc > 0.0) continue;  // the whole circle is inside this edge's half-plane
      cur->n = 0;              // the whole circle is outside: separated
      cur_is_a = false;
      if (separating_edge) *separating_edge = k;
      break;
    }
    const unsigned char b_tag = static_cast<unsigned char>(kOnB + k);
    const ClipResult r = cur_is_a ? clip(PolygonA{a, na}, q0.x(), q0.y(), ex, ey, b_tag, *nxt)
                                  : clip(*cur, q0.x(), q0.y(), ex, ey, b_tag, *nxt);
    if (r == ClipResult::kEmpty) {
      // Edge k separates a itself only if nothing was cut off a before it.
      if (separating_edge && cur_is_a) *separating_edge = k;
      cur->n = 0;
      cur_is_a = false;
      break;
    }
    if (r == ClipResult::kClipped) {
      std::swap(cur, nxt);
      cur_is_a = false;
    }
  }
  if (cur_is_a) {  // a lies inside b: the overlap is a
    for (int k = 0; k < na; ++k)
      cur->x[k] = a[k].x(), cur->y[k] = a[k].y(), cur->edge[k] = static_cast<unsigned char>(k);
    cur->n = na;
  }
  result = area_pass(*cur, a, na, ba, b, nb, bb, polygon, n_polygon);
  // No contact and no edge of b that separated a before any cut: look for a separating edge
  // line for the next call (the pair is likely still apart then). The search costs at most
  // 2 na nb distances, once per pair that comes apart (and at every call of a pair that only
  // touches, which no line separates by the margins: rare).
  if (separating_edge && *separating_edge < 0 && !(result.area > 0.0))
    *separating_edge = find_separating_edge(a, na, b, nb, std::max(ba.magnitude, bb.magnitude));
  // A contact of two crossings is evaluated from its topology, as the next call will (so the
  // result does not depend on whether the topology was known).
  if (topology && result.n_crossings == 2 && !result.fallback) {
    ContactTopology t;
    ConvexOverlap from_topology;
    if (topology_of_clip(*cur, Rounding(ba, bb).noise, &t) &&
        overlap_from_topology<false>(a, na, ba, b, nb, bb, t, &from_topology, certificate)) {
      *topology = t;
      return from_topology;
    }
  }
  return result;
}

}  // namespace

ConvexOverlap convex_overlap_full_clip(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b,
                                       int nb, Eigen::Vector2d* polygon, int* n_polygon) {
  check_vertex_counts(na, nb);
  if (n_polygon) *n_polygon = 0;
  const PolygonBounds ba = polygon_bounds(a, na), bb = polygon_bounds(b, nb);
  TaggedPolygon buf[2];
  TaggedPolygon* cur = &buf[0];
  TaggedPolygon* nxt = &buf[1];
  for (int k = 0; k < na; ++k)
    cur->x[k] = a[k].x(), cur->y[k] = a[k].y(), cur->edge[k] = static_cast<unsigned char>(k);
  cur->n = na;
  bool empty = false;
  for (int k = 0; k < nb && !empty; ++k) {
    const Eigen::Vector2d& q0 = b[k];
    const Eigen::Vector2d& q1 = b[k + 1 == nb ? 0 : k + 1];
    const ClipResult r = clip(*cur, q0.x(), q0.y(), q1.x() - q0.x(), q1.y() - q0.y(),
                              static_cast<unsigned char>(kOnB + k), *nxt);
    if (r == ClipResult::kEmpty) empty = true;
    if (r == ClipResult::kClipped) std::swap(cur, nxt);
  }
  if (empty) cur->n = 0;
  return area_pass(*cur, a, na, ba, b, nb, bb, polygon, n_polygon);
}

}  // namespace soilprobe::dem

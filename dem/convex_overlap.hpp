// The narrow phase of the DEM: the exact intersection of two convex polygons and the
// contact line of the paper (Sec. "Contact forces"; docs/dem-geometry.md).
//
// Mechanics. Two overlapping rigid polygons i (here: a) and j (b) repel each other with
// f_n = k_n A / L_c along the contact normal n, applied at the centroid of the overlap
// polygon. A and the centroid come from the exact intersection polygon. The paper defines
// the normal through the "contact line": the vector C = C1C2 between the two points where
// the boundaries cross (C1C2 + C3C4 (+ C5C6) in the pathological 4- and 6-point cases), and
// n is perpendicular to C.
//
// How the crossing points are ordered (so that C is continuous and its sign is fixed).
// The boundary of the overlap polygon, walked counter-clockwise, alternates between chains
// that belong to the boundary of a (the part of a's boundary inside b) and chains that
// belong to b. Each a-chain starts at a crossing point (C1, C3, C5: where a's boundary
// enters b) and ends at the next one (C2, C4, C6: where it leaves b). We define
//
//     C = sum over a-chains (end - start) = sum of the edge vectors of the overlap polygon
//         that lie on the boundary of a.
//
// For two crossings this is the chord C1C2; for 4 and 6 it is the paper's sum. The
// orientation follows from convexity: a's boundary runs counter-clockwise around a, so the
// a-chain of a simple contact runs "up" when b is to the right of a, and
//     n = (C_y, -C_x) / |C|      (C turned clockwise by 90°)
// points from a into b. Swapping a and b turns C into -C (the overlap boundary is closed),
// so the normals of the two partners are exactly opposite. C changes continuously as the
// contact evolves, also through a 2 -> 4 crossing transition (a new a-chain is born with
// zero length, or one splits into two separated by a b-chain of zero length).
//
// Fallbacks (documented contract):
//  - No overlap (disjoint, or touching with zero area: tangency, shared vertex, touching
//    edges): area = 0, centroid = midpoint of the two vertex averages, C = 0,
//    n_crossings = 0. A contact of zero area carries no force.
//  - No usable crossing line (one polygon inside the other, identical polygons, or a
//    4-crossing contact whose two chords cancel: |C| <= 1e-9 sqrt(A)): the normal is taken
//    along the line from the centroid of a to the centroid of b, C = (-d_y, d_x) with
//    d = centroid(b) - centroid(a), so that n = d/|d| still points from a to b. If the two
//    centroids coincide to 1e-12 of the polygon size (identical polygons), d = (1, 0) times
//    sqrt(A). `fallback` is set in these cases; n_crossings keeps the number of crossings
//    that were found.
//  - Collinear overlapping edges: an edge of a lying exactly on an edge of b counts as a's
//    boundary (it is inside the closed polygon b); shared a/b edge pairs on opposite sides
//    cancel in C. The paper's C itself jumps when a crossing point slides off the end of a
//    collinear edge; that is a property of the definition, not of this code.
// The result is never NaN for finite input; the area is exact up to rounding (relative
// error ~1e-15 of the polygon area, verified against rational arithmetic in the tests).
//
// Cost. In the DEM a contact is evaluated from the topology it had at the last step (see the
// overload with ContactTopology): a check and the area of a 3–6-gon, ~1.7x faster than the
// clip. The clip, for new contacts and changed topologies: Sutherland–Hodgman clipping of
// a against the half-planes of b's edges, with every edge of the running polygon tagged by
// the polygon edge it came from: O(na * nb) with a tiny
// constant, an early exit on separation, fixed-size stack buffers, no allocation. A
// bounding-box test rejects most non-touching candidates, and a circle around a decides
// most of b's edges with one distance and a rounding-safe margin (only the 1–3 edges facing
// a are clipped for real; the skipped clips would have copied the running polygon
// unchanged, so the bits are those of the full clip, convex_overlap_full_clip). The clip and
// the area pass are branch-free: in a DEM step the branch predictor cannot learn the
// inside/outside patterns of thousands of different contacts. For the 4–8-vertex polygons
// of the DEM this is as fast as the O(na + nb) edge-chasing algorithm of O'Rourke and has
// none of its degenerate-case logic (docs/dem-geometry.md). Thread-safe (no shared state).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "dem/polygon.hpp"

namespace soilprobe::dem {

/// Largest vertex count of an intersection polygon of two particles.
inline constexpr int kMaxOverlapVertices = 2 * kMaxPolygonVertices;

/// The overlap of two convex polygons a and b and its contact line.
struct ConvexOverlap {
  /// Area of the intersection polygon [m^2] (0 when they do not overlap).
  double area = 0.0;
  /// Area centroid of the intersection polygon [m] (the point where the contact force acts).
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  /// The contact line C (see the file comment); the unit normal from a into b is
  /// n = (C_y, -C_x) / |C| and the unit tangent t = C / |C|. Zero when area == 0.
  Eigen::Vector2d contact_line = Eigen::Vector2d::Zero();
  /// Number of points where the two boundaries cross (0, 2, 4, 6, ...).
  int n_crossings = 0;
  /// True when C was not built from the crossings but from the centroid line (see above).
  bool fallback = false;

  /// The unit normal from a into b, n = (C_y, -C_x) / |C|; (0, 0) when there is no overlap.
  Eigen::Vector2d normal() const;
};

/// The combinatorial structure of an overlap with two crossings, which a contact keeps from
/// one step to the next: a's boundary enters b where edge `a_in` of a crosses edge `b_in` of b
/// (the crossing C1) and leaves b where edge `a_out` of a crosses edge `b_out` of b (C2); edge
/// k runs from vertex k to vertex k + 1. The overlap polygon is then C1, the vertices
/// a_in + 1 .. a_out of a, C2, the vertices b_out + 1 .. b_in of b. a_in < 0: not known.
struct ContactTopology {
  std::int8_t a_in = -1, b_in = -1, a_out = -1, b_out = -1;
  bool known() const { return a_in >= 0; }
  bool operator==(const ContactTopology& o) const {
    return a_in == o.a_in && b_in == o.b_in && a_out == o.a_out && b_out == o.b_out;
  }
  bool operator!=(const ContactTopology& o) const { return !(*this == o); }
};

/// A proof, made when a contact's topology passed the full check, that it still passes while
/// the two polygons have moved little relative to each other (the result is the same bits with
/// or without it; docs/dem-geometry.md, "Certified topologies").
///
/// The check of a remembered topology (the crossing signs of all four crossing edges, their
/// collinearity margins, the containment of every chain vertex in the other polygon) compares
/// orientation values, each a cross product of differences of vertex coordinates, with a
/// threshold; it also asks that no edge of the overlap polygon be of rounding size. When the
/// check passes, every value has a slack to its threshold, and a rigid motion that moves the
/// vertices by at most d changes a value by at most d times a sensitivity that the polygons'
/// radii bound, plus the rounding of the value at both times; an edge of the overlap polygon
/// changes by at most d times a lever that the crossing angles set. `allowed_motion` is the
/// largest d for which every skipped comparison provably keeps its outcome, rounding of the
/// coordinates (placement) and of the values included. While the caller's bound on the
/// relative motion since the certificate was made stays below it, the narrow phase skips those
/// comparisons and evaluates the overlap from the topology directly; it keeps only the area
/// and contact line tests.
struct TopologyCertificate {
  /// In: a bound on the motion of the two polygons relative to each other since the
  /// certificate was made [m]: with a's translation taken out, the largest distance any vertex
  /// of a has moved plus the largest distance any vertex of b has moved (for rigid bodies,
  /// |Δ(x_b - x_a)| + |Δφ_a| R_a + |Δφ_b| R_b, R the largest vertex distance from the centre
  /// of rotation). Rounding of the caller's arithmetic is covered by the narrow phase.
  double motion = 0.0;
  /// The certificate: the relative motion up to which the skipped comparisons keep their
  /// outcome [m]; negative when there is none.
  double allowed_motion = -1.0;
  /// The largest coordinate magnitude of the two polygons when it was made [m]: the bound
  /// holds while it has not doubled (the collinearity thresholds scale with it).
  double magnitude = 0.0;
  /// Out: this call made a new certificate (the caller resets its reference poses).
  bool renewed = false;
  /// Out: this call skipped the comparisons on the strength of the certificate.
  bool used = false;

  bool valid() const { return allowed_motion >= 0.0; }
  void clear() { allowed_motion = -1.0; }
};

/// What the narrow phase needs of one placed polygon besides its vertices: its bounding
/// box, its vertex average and the squared radius of the circle around that average
/// through the farthest vertex. They depend on one polygon only, so the DEM computes them
/// once per particle and step (when it places the vertices) instead of once per pair:
/// with ~6 contacts per particle in a dense packing that removes about a third of the
/// narrow phase's work.
struct PolygonBounds {
  double lo_x = 0.0, lo_y = 0.0, hi_x = 0.0, hi_y = 0.0;  ///< bounding box [m]
  double cx = 0.0, cy = 0.0;                               ///< vertex average [m]
  double r2 = 0.0;  ///< max squared distance of a vertex from (cx, cy) [m^2]
  double r = 0.0;   ///< sqrt(r2) [m]
  double magnitude = 0.0;  ///< max |coordinate| of the box (the scale of rounding) [m]
};

/// The bounds of a placed polygon (n >= 1 vertices).
PolygonBounds polygon_bounds(const Eigen::Vector2d* v, int n);

/// The same for a polygon placed by a rigid motion whose vertex radius r (the largest vertex
/// distance from the vertex average, polygon_bounds(body vertices).r) is known: distances
/// do not change under a rotation, so the hot loop skips the second pass and its sqrt. The
/// placed radius differs from r by rounding only (a few ulps of the coordinates), far inside
/// the margin the narrow phase adds to r.
PolygonBounds rigid_polygon_bounds(const Eigen::Vector2d* v, int n, double r);

/// The overlap of two counter-clockwise convex polygons a (na vertices) and b (nb vertices)
/// in world coordinates. Preconditions (checked, InputError): 3 <= na, nb <=
/// kMaxPolygonVertices. Convexity and orientation are the caller's contract (shapes from
/// make_polygon_shape placed by place_vertices satisfy it).
ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb);

/// As above with the bounds of a and b precomputed by polygon_bounds, for the DEM's hot loop.
/// Preconditions as above, not checked here (the Simulation validated its shapes).
///
/// `separating_edge` (optional) carries temporal coherence between steps: in a dense
/// packing most broad-phase candidates are neighbours-of-neighbours that stay apart for
/// many steps, separated by the same edge line. On entry *separating_edge is a hint, the
/// edge that separated the pair at the last call: an edge k of b (the value k, 0..nb-1), an
/// edge k of a (kSeparatingEdgeOfA + k), or -1; if the other polygon lies clearly outside
/// that edge's line (every vertex farther than a rounding-safe margin) the call returns at
/// once. On exit it is the edge found to separate the pair, or -1 (always -1 for an overlap).
/// The hint never changes the result: a hint is accepted only where the full algorithm
/// would certainly end empty, so results are bit for bit the same with any hint (and a state
/// restored without hints continues identically).
ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge = nullptr);

/// The separating-edge hint kSeparatingEdgeOfA + k names edge k of a (values below it name
/// the edges of b).
inline constexpr int kSeparatingEdgeOfA = kMaxPolygonVertices;

/// How far the separating-edge hint `hint` (an edge of b, kSeparatingEdgeOfA + k, or -1, as
/// convex_overlap leaves it) keeps a and b apart: the smallest distance of the other
/// polygon's vertices beyond that edge's line [m], negative when a vertex is not beyond it,
/// -infinity for a hint that names no edge. A lower bound of the distance between the two
/// polygons whenever it is positive. convex_overlap accepts the hint (returns at once, with
/// no contact) wherever this exceeds kHintSeparationUlps ulps of the polygons' coordinate
/// magnitude, whichever edge the hint names.
double hint_separation(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb,
                       int hint);
/// The margin of that acceptance in ulps of the coordinates (the largest of the two
/// polygons' edges' margins, times the sqrt(2) between the 1- and 2-norms of an edge).
inline constexpr double kHintSeparationUlps = 0x1.6a09e667f3bcdp20;  // sqrt(2) 2^20

/// The DEM's evaluation of a contact: as above, and a contact of two crossings (nearly every
/// contact of a packing) is evaluated from its topology instead of by clipping.
///
/// On entry *topology is what the last call found for this pair (or unknown). If it is known
/// and still describes the overlap, the call does not clip: it checks the topology against
/// the polygons (the two edge pairs cross, in the right sense and not collinearly; the chain
/// vertices of a lie inside every edge line of b and those of b inside every edge line of a:
/// together a proof that the polygon C1, a-chain, C2, b-chain is the intersection, see
/// docs/dem-geometry.md) and evaluates that polygon directly. Otherwise it clips as above
/// and, if the clip finds two crossings, reads the topology off the clipped polygon's edge
/// tags, checks it the same way and evaluates the overlap from it. On exit *topology is the
/// checked topology, or unknown.
///
/// The result is computed by one function of the topology and the two polygons whichever way
/// the topology was found, so it is the same with the topology of the last call or without
/// one, except where a vertex of one polygon lies on the other's boundary to the last bit
/// (there a passed-in topology can pass the check where the clip found none, and the two
/// results agree to rounding). It differs from the clip's result in the last bits only (the
/// crossings are interpolated on the edges of a instead of the running polygon; tested to
/// ~1e3 ulps of the coordinates). The DEM keeps the topology with the contact's spring and in
/// its state files, so a continued run takes the same path as an uninterrupted one.
ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge, ContactTopology* topology);

/// As above, with a certificate of the topology (TopologyCertificate) kept by the caller for
/// the pair: if it is valid and the relative motion the caller put into certificate->motion is
/// within it, the remembered topology's check is shortened as described there; whenever the
/// full check passes, a new certificate is written (renewed = true). The result is the same
/// bits as the overload without a certificate for every input that keeps to the contract of
/// `motion`. Invalidated (cleared) whenever the topology is lost.
ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                             const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                             int* separating_edge, ContactTopology* topology,
                             TopologyCertificate* certificate);

/// The certified evaluation alone, the common case of a contact in a relaxed packing: if
/// `topology` is known, `certificate` is valid, the relative motion in certificate.motion is
/// within it and the coordinate magnitude has not doubled, writes the overlap as the overload
/// above would (the same bits; it would also set certificate->used) to *out and returns true.
/// Otherwise, and where one of the two tests the certificate does not vouch for (the area and
/// the contact line) fails, returns false and leaves *out as it was: call that overload. For
/// callers whose contacts keep their topology in place (the Simulation): no separating-edge
/// hint, topology or certificate to copy in and out. Precondition: `certificate` is the one
/// that overload last wrote for this `topology` of these two polygons (the certified path
/// trusts the topology's indices, which the check that made the certificate verified).
bool certified_overlap(const Eigen::Vector2d* a, int na, const PolygonBounds& bounds_a,
                       const Eigen::Vector2d* b, int nb, const PolygonBounds& bounds_b,
                       const ContactTopology& topology, const TopologyCertificate& certificate,
                       ConvexOverlap* out);

/// As above, and also writes the intersection polygon (counter-clockwise) to `polygon`
/// (capacity kMaxOverlapVertices) and its vertex count to *n_polygon (0 when empty).
ConvexOverlap convex_overlap(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b, int nb,
                             Eigen::Vector2d* polygon, int* n_polygon);

/// The reference the fast paths are tested against: the plain Sutherland–Hodgman clip of a
/// by every edge of b in order, with the branchy clip and area pass as first written, and
/// none of the shortcuts (bounding boxes, hint, bounding circle, branch-free passes).
/// convex_overlap gives the same bits for every input (the shortcuts only skip clips that
/// would copy the running polygon unchanged or end it empty). Slower; for tests.
ConvexOverlap convex_overlap_full_clip(const Eigen::Vector2d* a, int na, const Eigen::Vector2d* b,
                                       int nb, Eigen::Vector2d* polygon = nullptr,
                                       int* n_polygon = nullptr);

}  // namespace soilprobe::dem

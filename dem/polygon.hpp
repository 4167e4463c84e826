// The rigid convex polygon of the DEM (paper Sec. "Discrete model"): its shape in the body
// frame, the mass properties the integrator needs, and how to place it in the world.
//
// A particle is stored as a PolygonShape (immutable, body frame, centroid at the origin)
// plus a position x (the world centroid) and an orientation phi. The world vertices are
// x + R(phi) v_k; place_vertices() computes them for the narrow phase every step.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace soilprobe::dem {

/// Upper bound on the vertex count of one particle. Voronoi cells of the paper's lattice
/// have 3..12 edges; the bound lets the narrow phase work on fixed-size stack buffers
/// (the intersection of two such polygons has at most 2 * kMaxPolygonVertices vertices).
inline constexpr int kMaxPolygonVertices = 16;

/// 2D cross product a x b (the z component).
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// A rigid convex polygon in its body frame (centroid at the origin).
struct PolygonShape {
  /// Counter-clockwise, strictly convex (no duplicate or collinear vertices), centroid at 0.
  std::vector<Eigen::Vector2d> vertices;
  /// Area [m^2] (per unit thickness: the 2D "volume").
  double area = 0.0;
  /// Polar second moment of area about the centroid, J = ∫ |r|^2 dA [m^4]; the moment of
  /// inertia per unit thickness is I = rho * polar_moment.
  double polar_moment = 0.0;
  /// Radius of the disk of equal area, R = sqrt(area / pi) [m]: the R of
  /// L_c = 2 R_i R_j / (R_i + R_j) in f_n = k_n A / L_c (docs/design.md).
  double equivalent_radius = 0.0;
  /// Largest vertex distance from the centroid [m]: the radius of the bounding circle used
  /// by the broad phase.
  double bounding_radius = 0.0;

  int size() const { return static_cast<int>(vertices.size()); }
};

/// Validates a polygon given in world coordinates and returns its body-frame shape; the
/// world centroid is written to *centroid (if not null).
///
/// Accepted: >= 3 finite vertices, clockwise or counter-clockwise (clockwise input is
/// reversed), forming a simple strictly convex polygon after merging duplicate vertices
/// (closer than 1e-12 of the polygon's extent) and dropping collinear ones (a turn whose
/// |cross product| is below 1e-12 of the squared extent), with at most kMaxPolygonVertices
/// vertices left. Anything else throws soilprobe::InputError whose message starts with
/// `what` and names the defect ("vertex 3 is not finite", "not convex at vertex 5",
/// "self-intersecting (winds 2 times)", "zero area", "17 vertices, at most 16 allowed").
PolygonShape make_polygon_shape(const std::vector<Eigen::Vector2d>& world_vertices,
                                Eigen::Vector2d* centroid,
                                const std::string& what = "polygon");

/// Writes the world vertices out[k] = x + R(phi) shape.vertices[k], k < shape.size().
/// `out` must hold shape.size() vectors. No allocation; cos/sin are evaluated once.
void place_vertices(const PolygonShape& shape, const Eigen::Vector2d& x, double phi,
                    Eigen::Vector2d* out);
/// The same for n body-frame vertices `body` (e.g. kept in one flat array); bit for bit
/// what the shape version gives for the same vertices.
void place_vertices(const Eigen::Vector2d* body, int n, const Eigen::Vector2d& x, double phi,
                    Eigen::Vector2d* out);

/// Signed area of a polygon (positive for counter-clockwise vertices), shoelace formula
/// evaluated relative to the first vertex to avoid cancellation far from the origin.
double polygon_signed_area(const Eigen::Vector2d* v, int n);

/// Area centroid of a polygon with nonzero signed area (either orientation).
/// For a degenerate polygon (|area| below 1e-300) the vertex average is returned.
Eigen::Vector2d polygon_centroid(const Eigen::Vector2d* v, int n);

/// Polar second moment of area of a polygon about the point `about` (either orientation;
/// the result is positive).
double polygon_polar_moment(const Eigen::Vector2d* v, int n, const Eigen::Vector2d& about);

}  // namespace soilprobe::dem

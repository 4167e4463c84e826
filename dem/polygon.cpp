// Validation and mass properties of the DEM's rigid convex polygons.
#include "dem/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/error.hpp"

namespace soilprobe::dem {
namespace {

[[noreturn]] void reject(const std::string& what, const std::string& defect) {
  throw InputError(what + ": " + defect);
}

}  // namespace

double polygon_signed_area(const Eigen::Vector2d* v, int n) {
  if (n < 3) return 0.0;
  // Shoelace relative to v[0]: the fan of triangles (v0, vk, vk+1) has no cancellation of
  // the large |x|*|y| products that the plain formula suffers far from the origin.
  double twice = 0.0;
  for (int k = 1; k + 1 < n; ++k) twice += cross(v[k] - v[0], v[k + 1] - v[0]);
  return 0.5 * twice;
}

Eigen::Vector2d polygon_centroid(const Eigen::Vector2d* v, int n) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) mean += v[k];
  if (n > 0) mean /= n;
  if (n < 3) return mean;
  double twice = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int k = 1; k + 1 < n; ++k) {
    const Eigen::Vector2d p = v[k] - v[0], q = v[k + 1] - v[0];
    const double c = cross(p, q);
    twice += c;
    moment += c * (p + q);
  }
  if (std::abs(twice) < 1e-300) return mean;
  return v[0] + moment / (3.0 * twice);
}

double polygon_polar_moment(const Eigen::Vector2d* v, int n, const Eigen::Vector2d& about) {
  // J = (1/12) Σ cross(p_k, p_k+1) (|p_k|^2 + p_k·p_k+1 + |p_k+1|^2), p relative to `about`.
  double j = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = v[k] - about, q = v[(k + 1) % n] - about;
    j += cross(p, q) * (p.squaredNorm() + p.dot(q) + q.squaredNorm());
  }
  return std::abs(j) / 12.0;
}

PolygonShape make_polygon_shape(const std::vector<Eigen::Vector2d>& world_vertices,
                                Eigen::Vector2d* centroid, const std::string& what) {
  const int n_in = static_cast<int>(world_vertices.size());
  if (n_in < 3) {
    reject(what, std::to_string(n_in) + " vertices given, at least 3 expected");
  }
  for (int k = 0; k < n_in; ++k) {
    if (!std::isfinite(world_vertices[k].x()) || !std::isfinite(world_vertices[k].y())) {
      std::ostringstream s;
      s << "vertex " << k << " is not finite (" << world_vertices[k].x() << ", "
        << world_vertices[k].y() << ")";
      reject(what, s.str());
    }
  }
  // Size of the polygon: the tolerances below are relative to it.
  Eigen::Vector2d lo = world_vertices[0], hi = world_vertices[0];
  for (const auto& p : world_vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0.0)) reject(what, "zero area (all vertices coincide)");
  const double merge_distance = 1e-12 * extent;
  const double collinear_cross = 1e-12 * extent * extent;

  // 1. Merge duplicate vertices (consecutive, including the closing pair).
  std::vector<Eigen::Vector2d> v;
  v.reserve(world_vertices.size());
  for (const auto& p : world_vertices) {
    if (v.empty() || (p - v.back()).norm() > merge_distance) v.push_back(p);
  }
  while (v.size() > 1 && (v.front() - v.back()).norm() <= merge_distance) v.pop_back();
  if (v.size() < 3) {
    reject(what, "fewer than 3 distinct vertices after merging duplicates");
  }

  // 2. Orientation from the signed area; clockwise input is reversed.
  const double signed_area = polygon_signed_area(v.data(), static_cast<int>(v.size()));
  if (!(std::abs(signed_area) > collinear_cross)) reject(what, "zero area (degenerate polygon)");
  if (signed_area < 0.0) std::reverse(v.begin(), v.end());

  // 3. Drop collinear vertices (straight angles), repeatedly, then require strict left
  //    turns everywhere. A reflex (right) turn is non-convexity; a straight back-turn
  //    (a spike, cross = 0 with the edges reversed) is also a defect.
  bool removed = true;
  while (removed && v.size() >= 3) {
    removed = false;
    const int n = static_cast<int>(v.size());
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d& prev = v[(k + n - 1) % n];
      const Eigen::Vector2d& next = v[(k + 1) % n];
      const Eigen::Vector2d e0 = v[k] - prev, e1 = next - v[k];
      if (std::abs(cross(e0, e1)) <= collinear_cross && e0.dot(e1) > 0.0) {
        v.erase(v.begin() + k);
        removed = true;
        break;
      }
    }
  }
  const int n = static_cast<int>(v.size());
  if (n < 3) reject(what, "fewer than 3 vertices after dropping collinear ones");
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e0 = v[k] - v[(k + n - 1) % n], e1 = v[(k + 1) % n] - v[k];
    if (cross(e0, e1) <= collinear_cross) {
      std::ostringstream s;
      s << "not convex at vertex " << k << " (" << v[k].x() << ", " << v[k].y()
        << "): the boundary turns clockwise or back on itself there";
      reject(what, s.str());
    }
  }
  // 4. All left turns is not enough: a pentagram turns left everywhere but winds twice.
  double turning = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e0 = v[k] - v[(k + n - 1) % n], e1 = v[(k + 1) % n] - v[k];
    turning += std::atan2(cross(e0, e1), e0.dot(e1));
  }
  const long winding = std::lround(turning / (2.0 * M_PI));
  if (winding != 1) {
    reject(what, "self-intersecting (the boundary winds " + std::to_string(winding) + " times)");
  }
  if (n > kMaxPolygonVertices) {
    reject(what, std::to_string(n) + " vertices, at most " + std::to_string(kMaxPolygonVertices) +
                     " allowed");
  }

  PolygonShape shape;
  const Eigen::Vector2d c = polygon_centroid(v.data(), n);
  if (centroid) *centroid = c;
  shape.vertices.resize(n);
  for (int k = 0; k < n; ++k) shape.vertices[k] = v[k] - c;
  shape.area = polygon_signed_area(shape.vertices.data(), n);
  shape.polar_moment = polygon_polar_moment(shape.vertices.data(), n, Eigen::Vector2d::Zero());
  shape.equivalent_radius = std::sqrt(shape.area / M_PI);
  for (const auto& p : shape.vertices) {
    shape.bounding_radius = std::max(shape.bounding_radius, p.norm());
  }
  return shape;
}

void place_vertices(const PolygonShape& shape, const Eigen::Vector2d& x, double phi,
                    Eigen::Vector2d* out) {
  place_vertices(shape.vertices.data(), shape.size(), x, phi, out);
}

void place_vertices(const Eigen::Vector2d* v, int n, const Eigen::Vector2d& x, double phi,
                    Eigen::Vector2d* out) {
  const double c = std::cos(phi), s = std::sin(phi);
  for (int k = 0; k < n; ++k) {
    out[k] = Eigen::Vector2d(x.x() + c * v[k].x() - s * v[k].y(), x.y() + s * v[k].x() + c * v[k].y());
  }
}

}  // namespace soilprobe::dem

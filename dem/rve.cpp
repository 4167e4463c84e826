#include "dem/rve.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.hpp"
#include "dem/polygon.hpp"  // cross

namespace soilprobe::dem {

namespace {

// z x v for the in-plane vector v: the linearized rotation J v, J = [[0, -1], [1, 0]].
Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// Andrew's monotone chain, counter-clockwise, collinear points dropped. Hand-written
// (20 lines) rather than Boost.Geometry's convex_hull because every hull vertex must keep
// the grain it belongs to, which Boost's point types do not carry.
std::vector<ContourVertex> convex_hull(std::vector<ContourVertex> pts) {
  std::sort(pts.begin(), pts.end(), [](const ContourVertex& a, const ContourVertex& b) {
    return a.position.x() < b.position.x() ||
           (a.position.x() == b.position.x() && a.position.y() < b.position.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<ContourVertex> hull(2 * pts.size());
  std::size_t k = 0;
  auto turn = [&](std::size_t i, const ContourVertex& c) {
    return cross(hull[i - 1].position - hull[i - 2].position, c.position - hull[i - 2].position);
  };
  for (const ContourVertex& p : pts) {  // lower hull
    while (k >= 2 && turn(k, p) <= 0.0) --k;
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = pts.size() - 1; i-- > 0;) {  // upper hull
    while (k >= lower && turn(k, pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

double polygon_area(const std::vector<Eigen::Vector2d>& v) {
  double a = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k)
    a += cross(v[k] - v[0], v[(k + 1) % v.size()] - v[0]);
  return 0.5 * a;
}

// Outward normal times length of the counter-clockwise edge a -> b.
Eigen::Vector2d outward_normal(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d t = b - a;
  return {t.y(), -t.x()};
}

}  // namespace

Rve::Rve(const Simulation& sim, const Eigen::Vector2d& center, double diameter)
    : center_(center), diameter_(diameter) {
  if (!(diameter > 0.0) || !std::isfinite(diameter))
    throw InputError(describe_bad_value("RVE", "diameter", "a positive length [m]",
                                        std::to_string(diameter)));
  const int n = sim.size();
  member_.assign(static_cast<std::size_t>(n), 0);
  ref_position_.resize(static_cast<std::size_t>(n));
  ref_angle_.resize(static_cast<std::size_t>(n));
  const double r2 = 0.25 * diameter * diameter;
  for (int k = 0; k < n; ++k) {
    ref_position_[static_cast<std::size_t>(k)] = sim.position(k);
    ref_angle_[static_cast<std::size_t>(k)] = sim.angle(k);
    if ((sim.position(k) - center).squaredNorm() <= r2) {
      grains_.push_back(k);
      member_[static_cast<std::size_t>(k)] = 1;
    }
  }
  if (grains_.size() < 3)
    throw InputError("RVE of diameter " + std::to_string(diameter) + " m around (" +
                     std::to_string(center.x()) + ", " + std::to_string(center.y()) +
                     ") holds " + std::to_string(grains_.size()) +
                     " grains; at least 3 are needed (choose a larger diameter)");
  std::vector<ContourVertex> pts;
  for (int k : grains_)
    for (const Eigen::Vector2d& v : sim.vertices(k)) pts.push_back({k, v});
  contour_ = convex_hull(std::move(pts));
  std::vector<Eigen::Vector2d> ring;
  for (const ContourVertex& c : contour_) ring.push_back(c.position);
  area_ = polygon_area(ring);
  for (std::size_t b = 0; b < contour_.size(); ++b) {
    const ContourVertex& p = contour_[b];
    const ContourVertex& q = contour_[(b + 1) % contour_.size()];
    const Eigen::Vector2d xbar = 0.5 * (ref_position_[static_cast<std::size_t>(p.grain)] +
                                        ref_position_[static_cast<std::size_t>(q.grain)]);
    centre_moment_ += xbar * outward_normal(p.position, q.position).transpose();
  }
}

Rve Rve::whole_sample(const Simulation& sim) {
  Eigen::Vector2d lo = sim.position(0), hi = lo;
  for (int k = 1; k < sim.size(); ++k) {
    lo = lo.cwiseMin(sim.position(k));
    hi = hi.cwiseMax(sim.position(k));
  }
  return Rve(sim, 0.5 * (lo + hi), 1.01 * (hi - lo).norm() + 1e-300);
}

RveDeformation Rve::deformation(const Simulation& sim) const {
  const std::size_t n = ref_position_.size();
  if (static_cast<std::size_t>(sim.size()) != n)
    throw InputError("RVE: the simulation has " + std::to_string(sim.size()) +
                     " particles, the RVE was made on " + std::to_string(n));
  std::vector<Eigen::Vector2d> dx(n, Eigen::Vector2d::Zero());
  std::vector<double> dphi(n, 0.0);
  for (int k : grains_) {
    dx[static_cast<std::size_t>(k)] = sim.position(k) - ref_position_[static_cast<std::size_t>(k)];
    dphi[static_cast<std::size_t>(k)] = sim.angle(k) - ref_angle_[static_cast<std::size_t>(k)];
  }
  return deformation(dx, dphi);
}

RveDeformation Rve::deformation(const std::vector<Eigen::Vector2d>& dx,
                                const std::vector<double>& dphi) const {
  if (dx.size() != ref_position_.size() || dphi.size() != ref_position_.size())
    throw InputError("RVE: displacements and rotations must be given for all " +
                     std::to_string(ref_position_.size()) + " grains");
  // Displacement of a contour material point with the grain's linearized rigid motion.
  auto u = [&](const ContourVertex& c) {
    const std::size_t g = static_cast<std::size_t>(c.grain);
    return Eigen::Vector2d(dx[g] + dphi[g] * perp(c.position - ref_position_[g]));
  };
  Eigen::Matrix2d G = Eigen::Matrix2d::Zero();
  for (std::size_t b = 0; b < contour_.size(); ++b) {
    const ContourVertex& p = contour_[b];
    const ContourVertex& q = contour_[(b + 1) % contour_.size()];
    G += 0.5 * (u(p) + u(q)) * outward_normal(p.position, q.position).transpose();
  }
  // Solve G = E A + W V for (E11, E22, E12, w), W = w J (see the header).
  const Eigen::Matrix2d& A = centre_moment_;
  Eigen::Matrix4d M;
  Eigen::Vector4d g(G(0, 0), G(0, 1), G(1, 0), G(1, 1));
  // Row (i, j): sum_k E_ik A_kj + V w J_ij.
  // E = [[e11, e12], [e12, e22]], J = [[0, -1], [1, 0]].
  M << A(0, 0), 0.0, A(1, 0), 0.0,       // (0,0): e11 A00 + e12 A10
      A(0, 1), 0.0, A(1, 1), -area_,     // (0,1): e11 A01 + e12 A11 - V w
      0.0, A(1, 0), A(0, 0), area_,      // (1,0): e12 A00 + e22 A10 + V w
      0.0, A(1, 1), A(0, 1), 0.0;        // (1,1): e12 A01 + e22 A11
  const Eigen::Vector4d s = M.fullPivLu().solve(g);
  RveDeformation d;
  d.F_paper = G / area_;
  d.strain << s(0), s(2), s(2), s(1);
  d.rotation = s(3);
  d.F = d.strain;
  d.F(0, 1) -= s(3);
  d.F(1, 0) += s(3);
  if (!d.F.allFinite())
    throw ComputationError("RVE: the deformation gradient is not finite (degenerate contour)");
  return d;
}

WallLoad wall_load(const Simulation& sim, int k) {
  WallLoad load;
  if (!sim.walls_enabled()) return load;
  const DemParameters& p = sim.parameters();
  const Eigen::Vector2d x = sim.position(k), v = sim.velocity(k);
  const double omega = sim.angular_velocity(k);
  for (const Eigen::Vector2d& y : sim.vertices(k)) {
    const Eigen::Vector2d arm = y - x;
    const Eigen::Vector2d vy = v + omega * perp(arm);
    for (int w = 0; w < 4; ++w) {
      const Eigen::Vector2d f = wall_vertex_force(w, sim.wall_position(w), sim.wall_velocity(w), y,
                                                  vy, sim.mass(k), p.k_n, p.gamma_b());
      if (f.isZero(0.0)) continue;
      // The spring's part of f, -k_n delta n, as wall_vertex_force computes it; the rest is the
      // dashpot's.
      const double delta = wall_penetration(w, sim.wall_position(w), y);
      const Eigen::Vector2d spring = (delta > 0.0) ? Eigen::Vector2d(-p.k_n * delta * wall_outward_normal(w))
                                                   : Eigen::Vector2d::Zero();
      load.force += f;
      load.moment += arm * f.transpose();
      load.viscous_moment += arm * (f - spring).transpose();
    }
  }
  return load;
}

namespace {
// sum over grains (selected by `member`) of l (x) f from the contacts and, with `walls`, the
// walls [N].
Eigen::Matrix2d branch_force_moment(const Simulation& sim,
                                    const std::vector<unsigned char>* member, bool walls = true) {
  auto in = [&](int k) { return member == nullptr || (*member)[static_cast<std::size_t>(k)] != 0; };
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  for (const ContactRecord& c : sim.contacts()) {
    if (in(c.i)) m += (c.point - sim.position(c.i)) * (-c.force_on_j).transpose();
    if (in(c.j)) m += (c.point - sim.position(c.j)) * c.force_on_j.transpose();
  }
  if (walls)
    for (int k = 0; k < sim.size(); ++k)
      if (in(k)) m += wall_load(sim, k).moment;
  return m;
}
}  // namespace

Eigen::Matrix2d Rve::stress(const Simulation& sim) const {
  if (static_cast<std::size_t>(sim.size()) != member_.size())
    throw InputError("RVE: the simulation has " + std::to_string(sim.size()) +
                     " particles, the RVE was made on " + std::to_string(member_.size()));
  // Current area of the contour: its material points moved with their grains.
  std::vector<Eigen::Vector2d> ring;
  for (const ContourVertex& c : contour_) {
    const std::size_t g = static_cast<std::size_t>(c.grain);
    const double dphi = sim.angle(c.grain) - ref_angle_[g];
    const Eigen::Vector2d arm = c.position - ref_position_[g];
    const double cs = std::cos(dphi), sn = std::sin(dphi);
    ring.push_back(sim.position(c.grain) +
                   Eigen::Vector2d(cs * arm.x() - sn * arm.y(), sn * arm.x() + cs * arm.y()));
  }
  return branch_force_moment(sim, &member_) / polygon_area(ring);
}

Eigen::Matrix2d sample_average_stress(const Simulation& sim) {
  return branch_force_moment(sim, nullptr) / (sim.width() * sim.height());
}

Eigen::Matrix2d contact_stress(const Simulation& sim) {
  return branch_force_moment(sim, nullptr, false) / (sim.width() * sim.height());
}

StressParts sample_stress_parts(const Simulation& sim) {
  StressParts parts;
  for (const ContactRecord& c : sim.contacts()) {
    // The springs' force on j, f_n n + f_t t with t = C/|C| = (-n_y, n_x) (dem/contact_law.hpp);
    // the dashpots' is what remains of the total.
    const Eigen::Vector2d t(-c.normal.y(), c.normal.x());
    const Eigen::Vector2d elastic = c.normal_elastic * c.normal + c.tangential_elastic * t;
    const Eigen::Vector2d viscous = c.force_on_j - elastic;
    // l (x) f summed over both grains: (c - x_j) (x) F + (c - x_i) (x) (-F) = (x_i - x_j) (x) F.
    const Eigen::Vector2d branch = sim.position(c.i) - sim.position(c.j);
    parts.contact_elastic += branch * elastic.transpose();
    parts.contact_viscous += branch * viscous.transpose();
  }
  if (sim.walls_enabled())
    for (int k = 0; k < sim.size(); ++k) {
      const WallLoad load = wall_load(sim, k);
      parts.wall_elastic += load.moment - load.viscous_moment;
      parts.wall_viscous += load.viscous_moment;
    }
  const double area = sim.width() * sim.height();
  parts.contact_elastic /= area;
  parts.contact_viscous /= area;
  parts.wall_elastic /= area;
  parts.wall_viscous /= area;
  return parts;
}

Eigen::Matrix2d wall_stress_tensor(const Simulation& sim) {
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
  s(0, 0) = -sim.wall_stress(Axis::X);
  s(1, 1) = -sim.wall_stress(Axis::Y);
  return s;
}

}  // namespace soilprobe::dem

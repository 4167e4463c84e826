// Homogenization over a representative volume element (paper Sec. "Homogenization",
// docs/dem-experiments.md): the averaged stress from contact forces and branch vectors, and the
// incremental deformation gradient, strain and rotation from the RVE's outer contour with
// the grains' rotations.
//
// The RVE around x0 of diameter d is the set of grains whose centres lie within d/2 of x0
// in the configuration where the RVE is made (the start of the increment that is measured).
//
// Outer contour. The paper takes "the edges belonging to the external contour" of the RVE's
// grains. Grains of a packing do not tile: between neighbouring boundary grains there are
// voids and concave notches, so the union of the grains has no single closed outer edge
// chain. We take the CONVEX HULL of the RVE grains' vertices: a closed polygon whose
// vertices are material points, each on one grain. A hull edge between two vertices of the
// same grain is a chord (usually an edge) of that grain and moves rigidly with it; a hull
// edge between two grains bridges the notch between them, and the displacement along it is
// interpolated linearly between its two end points. For an edge on one grain this is the
// paper's formula exactly (its rigid displacement is linear along the edge, so the midpoint
// rule is exact): with u_alpha(y) = dx_alpha + dphi_alpha z x (y - x_alpha),
//
//     G = sum_beta (u(a_beta) + u(b_beta))/2 (x) N_beta,    N_beta = outward normal x length,
//     F_paper = G / V,     V = area enclosed by the contour.
//
// Why F is not G / V. For rigid grains whose centres follow an affine motion
// dx_alpha = H x_alpha and which rotate by the rotation part of H, the contour's material
// points do NOT move affinely (the grains do not stretch), and G / V returns
// W + E A / V instead of H = E + W, where A = sum_beta xbar_beta (x) N_beta with xbar the
// mean centre of a segment's grains. A / V differs from the identity by O(ell / d) (the
// rim of half-grains outside the polygon of the centres), i.e. the literal formula has a
// systematic bias of ~10 % at d = 16 ell. We therefore report as the deformation gradient
// the H of the affine rigid-grain motion that produces the measured G: the linear system
//
//     G = E A + W V        (E symmetric, W skew: four unknowns, four equations),
//
// which is exact for every affine motion (tests/dem_experiments/test_rve.cpp) and equals
// G / V when A = V I. F_paper is reported beside it.
//
// Stress. sigma_ij = (1/V) sum_{alpha in RVE} sum_beta l_i f_j over every contact beta of
// an RVE grain alpha (grains outside the RVE and the walls included), l from the centre of
// alpha to the contact point, f the force on alpha. Wall forces act at the polygon's
// vertices inside a wall (dem/walls.hpp). V is the current area of the contour polygon.
// Tension-positive (conventions.hpp): a compressed packing has negative diagonal.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// One vertex of the outer contour: a material point of one grain.
struct ContourVertex {
  int grain = 0;
  Eigen::Vector2d position;  ///< world position in the reference configuration [m]
};

/// The homogenization result over an interval (reference configuration -> now).
struct RveDeformation {
  Eigen::Matrix2d F = Eigen::Matrix2d::Zero();        ///< displacement gradient du/dx [-]
  Eigen::Matrix2d F_paper = Eigen::Matrix2d::Zero();  ///< the literal G / V [-]
  Eigen::Matrix2d strain = Eigen::Matrix2d::Zero();   ///< sym F, tension-positive [-]
  double rotation = 0.0;                              ///< skew F: (F21 - F12)/2 [rad]
};

class Rve {
 public:
  /// The RVE of the grains whose centres lie within diameter/2 of `center` in the
  /// current configuration of `sim`, which becomes the reference of deformation().
  /// Throws InputError if the diameter is not positive or fewer than 3 grains qualify.
  Rve(const Simulation& sim, const Eigen::Vector2d& center, double diameter);

  /// The RVE that holds every grain (the whole sample).
  static Rve whole_sample(const Simulation& sim);

  const std::vector<int>& grains() const { return grains_; }
  bool contains(int grain) const { return member_[static_cast<std::size_t>(grain)] != 0; }
  const std::vector<ContourVertex>& contour() const { return contour_; }
  /// Area enclosed by the contour in the reference configuration [m^2].
  double area() const { return area_; }
  const Eigen::Vector2d& center() const { return center_; }
  double diameter() const { return diameter_; }

  /// The deformation from the reference configuration to `sim`'s current one (same
  /// particles; InputError otherwise), with the paper's linearized grain rotation.
  RveDeformation deformation(const Simulation& sim) const;
  /// The same from given grain displacements dx[k] [m] and rotations dphi[k] [rad] of every
  /// grain k (only the RVE's grains are read).
  RveDeformation deformation(const std::vector<Eigen::Vector2d>& dx,
                             const std::vector<double>& dphi) const;

  /// Averaged stress (tension-positive) over the RVE in `sim`'s current state, from the
  /// last force evaluation [Pa].
  Eigen::Matrix2d stress(const Simulation& sim) const;

 private:
  Eigen::Vector2d center_;
  double diameter_ = 0.0;
  std::vector<int> grains_;
  std::vector<unsigned char> member_;
  std::vector<ContourVertex> contour_;
  double area_ = 0.0;
  Eigen::Matrix2d centre_moment_ = Eigen::Matrix2d::Zero();  ///< A of the file comment
  std::vector<Eigen::Vector2d> ref_position_;  ///< every grain's reference centre
  std::vector<double> ref_angle_;
};

/// The force each wall exerts on the vertices of particle k inside it, summed as the
/// moment sum_v (y_v - x_k) (x) f_v [N] (branch vector from the centroid), and the total
/// force on k from the walls [N/m]. Evaluated with wall_vertex_force() at the current pose.
struct WallLoad {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  Eigen::Matrix2d moment = Eigen::Matrix2d::Zero();
  /// The part of `moment` from the vertex dashpots -gamma_b m v_b (the rest is the elastic
  /// -k_n delta n) [N].
  Eigen::Matrix2d viscous_moment = Eigen::Matrix2d::Zero();
};
WallLoad wall_load(const Simulation& sim, int k);

/// The stress of the whole sample from the forces on its grains, sum over all grains of
/// l (x) f (contacts and walls) over the area W H inside the frame (tension-positive) [Pa].
/// In equilibrium it equals the wall stress (tests/dem_experiments/test_rve.cpp).
Eigen::Matrix2d sample_average_stress(const Simulation& sim);

/// The part of sample_average_stress the contacts between grains carry (no wall loads): the
/// stress of the bulk, without the layer along the walls [Pa].
Eigen::Matrix2d contact_stress(const Simulation& sim);

/// The sample's stress split by what carries it (tension-positive, each over the area W H
/// inside the frame) [Pa]. The paper's stress is the one its springs carry: at a
/// quasi-static state the viscous parts vanish and `elastic()` equals the wall stress; their
/// size along a test is how far the test is from quasi-static (at the adopted damping they
/// are below 1e-3 of the deviator, docs/dem-experiments.md "Damping").
///  - contact_elastic: the contact springs, f_n n + f_t t (the Coulomb-capped f_t);
///  - contact_viscous: the contacts' dashpots, -m (gamma_n v_n n + gamma_t v_t t);
///  - wall_elastic:    the walls' springs at the vertices inside them, -k_n delta n;
///  - wall_viscous:    the walls' vertex dashpots, -gamma_b m v_b.
/// Their sum is sample_average_stress (to rounding).
struct StressParts {
  Eigen::Matrix2d contact_elastic = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d contact_viscous = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d wall_elastic = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d wall_viscous = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d elastic() const { return contact_elastic + wall_elastic; }
  Eigen::Matrix2d viscous() const { return contact_viscous + wall_viscous; }
  Eigen::Matrix2d total() const { return elastic() + viscous(); }
};
StressParts sample_stress_parts(const Simulation& sim);

/// The stress the walls exert: diag(-sigma_x, -sigma_y) from wall_stress() (tension-positive).
Eigen::Matrix2d wall_stress_tensor(const Simulation& sim);

}  // namespace soilprobe::dem

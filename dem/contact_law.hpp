// The contact law between two polygons (paper Sec. "Contact forces", docs/dem-engine.md).
//
// Given the overlap of polygons i and j (area A, centroid c, contact line C with the
// tangent t = C/|C| and the normal n = (C_y, -C_x)/|C| pointing from i into j), the force
// that i exerts on j, applied at c, is
//
//     F = (f_n - m gamma_n v_n) n + (f_t - m gamma_t v_t) t,
//
//   f_n = k_n A / L_c,       L_c = 2 R_i R_j / (R_i + R_j)    (R: radius of equal area)
//   f_t = -k_t xi,           |f_t| <= mu f_n                   (Cundall–Strack)
//   m   = (1/m_i + 1/m_j)^-1                                   (effective mass)
//
// v = (v_j + w_j x l_j) - (v_i + w_i x l_i) is the velocity of j's material point at c
// relative to i's (l = c - x, the branch vectors), v_n = v.n, v_t = v.t. xi is the elastic
// tangential displacement: the time integral of v_t while the spring is below the Coulomb
// limit; at the limit the spring is held at |xi| = mu f_n / k_t (sliding, the force stays
// at mu f_n). xi is the contact's history: it lives as long as the pair overlaps and is
// owned by the caller (one scalar per contact, measured along the current tangent t,
// which the narrow phase keeps continuous).
//
// The force on i is exactly -F (Newton's third law holds bit for bit: it is the same
// number negated), and the torques are l_i x (-F) and l_j x F, so the pair's angular
// momentum about any point is conserved up to rounding.
//
// The paper's normal damping can make the total normal force attractive while a contact
// opens quickly; we keep the paper's law unchanged (the dissipation it describes).
#pragma once

#include <Eigen/Core>

#include "dem/parameters.hpp"
#include "dem/polygon.hpp"  // cross

namespace soilprobe::dem {

/// The kinematic state of one body at a contact.
struct ContactBody {
  Eigen::Vector2d x;        ///< centroid [m]
  Eigen::Vector2d v;        ///< centroid velocity [m/s]
  double omega = 0.0;       ///< angular velocity [rad/s]
  double mass = 0.0;        ///< mass per unit thickness [kg/m] (+inf: a fixed support)
  double radius = 0.0;      ///< radius of the disk of equal area [m]
};

/// The geometry of one contact: from the narrow phase (ConvexOverlap).
struct ContactGeometry {
  double area = 0.0;                 ///< overlap area A [m^2]
  Eigen::Vector2d centroid;          ///< point of application c [m]
  Eigen::Vector2d contact_line;      ///< C; n = (C_y, -C_x)/|C| points from i into j
};

/// What a contact does to its two bodies.
struct ContactForce {
  Eigen::Vector2d force_on_j = Eigen::Vector2d::Zero();  ///< F [N/m]; i receives -F
  double torque_on_i = 0.0;        ///< (c - x_i) x (-F) [N]
  double torque_on_j = 0.0;        ///< (c - x_j) x F [N]
  double normal_elastic = 0.0;     ///< f_n = k_n A / L_c [N/m]
  double tangential_elastic = 0.0; ///< f_t = -k_t xi [N/m]
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  ///< unit n from i into j
  bool sliding = false;            ///< the Coulomb limit is active
};

/// What a contact law needs of a pair that does not change while the pair exists: the
/// inverse contact length 1/L_c = (1/R_i + 1/R_j)/2 and the effective mass
/// m = (1/m_i + 1/m_j)^-1. The DEM caches them per candidate pair (four divisions less
/// per contact and step); ContactLaw::pair_constants is the one place they are defined.
struct PairConstants {
  double inv_contact_length = 0.0;  ///< 1/L_c [1/m]
  double effective_mass = 0.0;      ///< m [kg/m]
};

/// The material constants of the contact law, from DemParameters.
struct ContactLaw {
  double k_n = 0.0, k_t = 0.0, mu = 0.0, gamma_n = 0.0, gamma_t = 0.0;

  ContactLaw() = default;
  explicit ContactLaw(const DemParameters& p)
      : k_n(p.k_n), k_t(p.k_t), mu(p.mu), gamma_n(p.gamma_n()), gamma_t(p.gamma_t()) {}

  /// Evaluates the force of one contact over a step dt and advances its spring: on entry
  /// *xi is the elastic tangential displacement at the start of the step, on exit at its
  /// end. A zero area (or a zero contact line) gives no force and resets *xi to 0.
  ContactForce evaluate(const ContactGeometry& g, const ContactBody& i, const ContactBody& j,
                        double dt, double* xi) const {
    return evaluate(g, i, j, pair_constants(i, j), dt, xi);
  }
  /// The same with the pair's constants precomputed (bit for bit the same result); reads
  /// only the kinematics (x, v, omega) of the bodies, not their mass and radius.
  ContactForce evaluate(const ContactGeometry& g, const ContactBody& i, const ContactBody& j,
                        const PairConstants& pair, double dt, double* xi) const;
  /// The elastic part of what evaluate() returned (normal, normal_elastic,
  /// tangential_elastic, sliding; no force, no torques), bit for bit, from the same geometry,
  /// the spring xi it left and whether it was sliding: so that the DEM need not keep it for
  /// its observers at every step.
  ContactForce elastic_part(const ContactGeometry& g, const PairConstants& pair, double xi,
                            bool sliding) const;

  /// 1/L_c and m of bodies of radii R and masses m (an infinite mass, a fixed support,
  /// gives m = the other mass).
  static PairConstants pair_constants(double radius_i, double mass_i, double radius_j,
                                      double mass_j) {
    return {0.5 * (1.0 / radius_i + 1.0 / radius_j), 1.0 / (1.0 / mass_i + 1.0 / mass_j)};
  }
  static PairConstants pair_constants(const ContactBody& i, const ContactBody& j) {
    return pair_constants(i.radius, i.mass, j.radius, j.mass);
  }
};

/// omega z x r for a scalar angular velocity.
inline Eigen::Vector2d spin(double omega, const Eigen::Vector2d& r) {
  return {-omega * r.y(), omega * r.x()};
}

}  // namespace soilprobe::dem

// The rectangular frame of four walls that confines a sample (paper Sec. "Molecular
// dynamics simulation" and "Sample preparation", docs/dem-engine.md).
//
// Each wall is an infinite straight line that moves along its normal only: the left and
// right walls at x = x_L, x_R, the bottom and top walls at y = y_B, y_T. A wall has a mass
// and is integrated by the same Gear predictor–corrector as the particles.
//
// Polygons may penetrate a wall; every vertex alpha of a polygon inside a wall feels
//
//     f_b = -k_n delta n - gamma_b m_alpha v_b        (paper Eq. "box")
//
// with delta the penetration depth, n the wall's outward unit normal (pointing away from
// the sample), m_alpha the mass of the polygon and v_b the velocity of the vertex relative
// to the wall (the whole vector, as printed). The wall feels the opposite of the normal
// component; its tangential component acts on the polygon only (the wall cannot move
// sideways).
//
// Each axis is driven either by a stress or by a displacement rate:
//  - stress control: the two walls of the axis are pushed towards the sample by the forces
//    sigma_x(t) H (left/right walls) and sigma_y(t) W (bottom/top walls), W = x_R - x_L and
//    H = y_T - y_B the CURRENT width and height (compressive stress positive);
//  - displacement control: the two walls move towards each other with the prescribed
//    closing speed (dL/dt = -closing_speed), each at half of it (strain control for the
//    biaxial test).
// The stress program of an axis is data (not a callback) so that it is saved in state
// files and a continued run is bit-identical:
//     sigma(t) = sigma_from + (sigma_to - sigma_from) r(t - t_begin)
//              + amplitude sin(2 pi (t - t_begin)/period + phase),
//     r(s) = (1 - cos(pi s / ramp_time))/2 for 0 <= s <= ramp_time, 1 after, 0 before,
// which covers the constant stress, the paper's smooth ramp between stress states
// (ramp_time = t0/2 of r(t) = (1 - cos(2 pi t/t0))/2) and the cyclic densification load
// [p_c + q_c sin(2 pi t/t0)] W, [p_c + q_c cos(2 pi t/t0)] H.
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>

namespace soilprobe::dem {

enum WallSide : int { kLeftWall = 0, kRightWall = 1, kBottomWall = 2, kTopWall = 3 };
enum class Axis : int { X = 0, Y = 1 };
enum class AxisMode : int { Stress = 0, Displacement = 1 };

/// How one axis of the frame is driven (see the file comment).
struct AxisControl {
  AxisMode mode = AxisMode::Stress;
  double sigma_from = 0.0;  ///< compressive stress before the ramp [Pa]
  double sigma_to = 0.0;    ///< compressive stress after the ramp [Pa]
  double t_begin = 0.0;     ///< start of the program [s]
  double ramp_time = 0.0;   ///< duration of the smooth ramp [s] (0: a step at t_begin)
  double amplitude = 0.0;   ///< cyclic stress amplitude [Pa]
  double period = 0.0;      ///< cyclic period [s] (0: no cycling)
  double phase = 0.0;       ///< cyclic phase [rad]
  double closing_speed = 0.0;  ///< displacement control: -dL/dt [m/s]

  /// The compressive stress demanded at time t (stress control) [Pa].
  double stress(double t) const;

  static AxisControl constant_stress(double sigma);
  /// sigma_from -> sigma_to over [t_begin, t_begin + ramp_time] with r = (1 - cos)/2.
  static AxisControl smooth_ramp(double sigma_from, double sigma_to, double t_begin,
                                 double ramp_time);
  /// p + q sin(2 pi (t - t_begin)/period + phase).
  static AxisControl cyclic(double p, double q, double period, double phase, double t_begin);
  static AxisControl displacement(double closing_speed);

  nlohmann::json to_json() const;
};

/// The smooth loading function r(s) of the paper on [0, duration].
double smooth_ramp_fraction(double s, double duration);

/// Outward unit normal of a wall (pointing away from the sample).
inline Eigen::Vector2d wall_outward_normal(int side) {
  switch (side) {
    case kLeftWall: return {-1.0, 0.0};
    case kRightWall: return {1.0, 0.0};
    case kBottomWall: return {0.0, -1.0};
    default: return {0.0, 1.0};
  }
}

/// Penetration depth of point p into a wall at coordinate `wall` (> 0 inside the wall).
inline double wall_penetration(int side, double wall, const Eigen::Vector2d& p) {
  switch (side) {
    case kLeftWall: return wall - p.x();
    case kRightWall: return p.x() - wall;
    case kBottomWall: return wall - p.y();
    default: return p.y() - wall;
  }
}

/// The force on a vertex at p moving with vp, of a polygon of mass m, inside a wall at
/// coordinate `wall` moving with speed `wall_speed` along its axis:
/// -k_n delta n - gamma_b m (vp - v_wall). Zero if the vertex is not inside.
inline Eigen::Vector2d wall_vertex_force(int side, double wall, double wall_speed,
                                         const Eigen::Vector2d& p, const Eigen::Vector2d& vp,
                                         double m, double k_n, double gamma_b) {
  const double delta = wall_penetration(side, wall, p);
  if (!(delta > 0.0)) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d n = wall_outward_normal(side);
  Eigen::Vector2d v_rel = vp;
  if (side <= kRightWall)
    v_rel.x() -= wall_speed;
  else
    v_rel.y() -= wall_speed;
  return -k_n * delta * n - gamma_b * m * v_rel;
}

}  // namespace soilprobe::dem

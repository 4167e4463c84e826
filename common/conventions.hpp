// The one source of truth for soilprobe's conventions (docs/conventions.md).
//
//  * SI units everywhere. The DEM is 2D: forces per unit thickness (N/m), masses per unit
//    thickness (kg/m), stresses and contact stiffnesses in Pa.
//  * Tensors are TENSION-POSITIVE inside the code (continuum mechanics, Abaqus).
//  * Soil-mechanics measures reported to users are COMPRESSION-POSITIVE (the paper):
//      sigma_a = -sigma_yy, sigma_l = -sigma_xx            (biaxial: axial = y, lateral = x)
//      p = (sigma_1 + sigma_2)/2, q = (sigma_1 - sigma_2)/2 (principal, compression-positive)
//      e = -(eps_xx + eps_yy)  (compaction positive),  gamma = eps_xx - eps_yy
//    so that dp*de + dq*dgamma is the in-plane second-order work.
//  * A stress-probe direction theta lives in the (dp, dq) plane: dp = A cos(theta),
//    dq = A sin(theta). Biaxial loading at constant lateral stress is theta = 45 deg.
//  * Voigt order (the UMAT ABI): 11, 22, 33, 12, 13, 23; engineering shear strain
//    (gamma_12 = 2 eps_12), tensor shear stress. NTENS = 4 for plane strain (NDI = 3,
//    NSHR = 1) and 6 for 3D. The paper's 6-vectors are Mandel (sqrt 2) vectors; convert
//    only through the functions below.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace soilprobe {

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double d) { return d * kPi / 180.0; }
inline double rad_to_deg(double r) { return r * 180.0 / kPi; }

// ---------------------------------------------------------------------------------------
// Voigt (Abaqus) <-> tensor <-> Mandel
// ---------------------------------------------------------------------------------------

/// Number of direct and shear components of an Abaqus tensor vector.
struct VoigtLayout {
  int ntens;  ///< 4 (plane strain / axisymmetric) or 6 (3D)
  int ndi() const { return 3; }
  int nshr() const { return ntens - 3; }
};

/// Index pairs (i, j) of Voigt component k in Abaqus order 11, 22, 33, 12, 13, 23.
inline void voigt_index(int k, int& i, int& j) {
  static constexpr int I[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int J[6] = {0, 1, 2, 1, 2, 2};
  i = I[k];
  j = J[k];
}

/// Stress-like Voigt vector (tensor shear) of length ntens -> symmetric 3x3 tensor.
template <class Vec>
Eigen::Matrix3d stress_voigt_to_tensor(const Vec& v, int ntens) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  for (int k = 0; k < ntens; ++k) {
    int i, j;
    voigt_index(k, i, j);
    t(i, j) = v[k];
    t(j, i) = v[k];
  }
  return t;
}

/// Strain-like Voigt vector (engineering shear) of length ntens -> symmetric 3x3 tensor.
template <class Vec>
Eigen::Matrix3d strain_voigt_to_tensor(const Vec& v, int ntens) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  for (int k = 0; k < ntens; ++k) {
    int i, j;
    voigt_index(k, i, j);
    const double val = (k < 3) ? v[k] : 0.5 * v[k];
    t(i, j) = val;
    t(j, i) = val;
  }
  return t;
}

/// Symmetric tensor -> stress-like Voigt vector (tensor shear), first ntens components.
template <class Vec>
void tensor_to_stress_voigt(const Eigen::Matrix3d& t, int ntens, Vec& v) {
  for (int k = 0; k < ntens; ++k) {
    int i, j;
    voigt_index(k, i, j);
    v[k] = t(i, j);
  }
}

/// Symmetric tensor -> strain-like Voigt vector (engineering shear), first ntens components.
template <class Vec>
void tensor_to_strain_voigt(const Eigen::Matrix3d& t, int ntens, Vec& v) {
  for (int k = 0; k < ntens; ++k) {
    int i, j;
    voigt_index(k, i, j);
    v[k] = (k < 3) ? t(i, j) : 2.0 * t(i, j);
  }
}

/// Scale factor from a stress-like Voigt component to its Mandel component.
inline double mandel_stress_factor(int k) { return k < 3 ? 1.0 : std::sqrt(2.0); }
/// Scale factor from a strain-like (engineering) Voigt component to its Mandel component.
inline double mandel_strain_factor(int k) { return k < 3 ? 1.0 : 1.0 / std::sqrt(2.0); }

// ---------------------------------------------------------------------------------------
// Soil-mechanics measures of a plane (2D) state, compression-positive
// ---------------------------------------------------------------------------------------

/// p, q of the paper from a tension-positive in-plane stress tensor (principal values).
struct PQ {
  double p;  ///< (sigma_1 + sigma_2)/2, compression-positive [Pa]
  double q;  ///< (sigma_1 - sigma_2)/2 >= 0, sigma_1 the major compressive stress [Pa]
};

inline PQ principal_pq(const Eigen::Matrix2d& sigma_tension_positive) {
  const Eigen::Matrix2d s = -0.5 * (sigma_tension_positive + sigma_tension_positive.transpose());
  const double mean = 0.5 * (s(0, 0) + s(1, 1));
  const double half_diff = 0.5 * (s(0, 0) - s(1, 1));
  const double radius = std::hypot(half_diff, s(0, 1));
  return {mean, radius};
}

/// p, q of the biaxial geometry (axial = y, lateral = x), signed q = (sigma_a - sigma_l)/2.
inline PQ biaxial_pq(const Eigen::Matrix2d& sigma_tension_positive) {
  const double sa = -sigma_tension_positive(1, 1);
  const double sl = -sigma_tension_positive(0, 0);
  return {0.5 * (sa + sl), 0.5 * (sa - sl)};
}

/// e, gamma conjugate to (p, q) for the biaxial geometry, from a tension-positive strain.
struct EGamma {
  double e;      ///< -(eps_xx + eps_yy), compaction positive
  double gamma;  ///< eps_xx - eps_yy
};

inline EGamma biaxial_egamma(const Eigen::Matrix2d& eps_tension_positive) {
  return {-(eps_tension_positive(0, 0) + eps_tension_positive(1, 1)),
          eps_tension_positive(0, 0) - eps_tension_positive(1, 1)};
}

/// The in-plane stress (tension-positive, lateral x, axial y, no shear) of given (p, q).
inline Eigen::Matrix2d biaxial_stress_from_pq(double p, double q) {
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
  s(0, 0) = -(p - q);  // lateral
  s(1, 1) = -(p + q);  // axial
  return s;
}

/// Direction theta [rad] of a (dp, dq) increment, in [0, 2 pi).
inline double probe_direction(double dp, double dq) {
  double t = std::atan2(dq, dp);
  return t < 0 ? t + 2.0 * kPi : t;
}

}  // namespace soilprobe

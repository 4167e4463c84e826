// The one place where the FE problem meets the material interface (docs/conventions.md): deal.II
// strain tensors become Abaqus Voigt vectors of plane strain (NTENS = 4: 11, 22, 33, 12,
// engineering shear, eps_33 = 0) and the law's stress and tangent come back as the
// in-plane Voigt block (11, 22, 12) that the assembly works with. Index maps and shear
// factors come from common/conventions.hpp only.
//
// The assembly uses Voigt algebra rather than deal.II's SymmetricTensor<4, 2>: with
// in-plane engineering strain B_i (3 x 1 per shape function) the element matrix is
// B_i^T D B_j and the internal force B_i^T sigma, which is the law's DDSDDE restricted to
// the plane without any re-indexing of fourth-order tensors.
#pragma once

#include <deal.II/base/symmetric_tensor.h>

#include <Eigen/Core>

#include "common/conventions.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::fem {

constexpr int kNtens = 4;  ///< plane strain: NDI = 3, NSHR = 1
/// The Abaqus positions of the in-plane components 11, 22, 12 inside NTENS = 4.
constexpr int kInPlane[3] = {0, 1, 3};

/// In-plane engineering Voigt strain (11, 22, 2*12) of a symmetric 2D tensor.
inline Eigen::Vector3d in_plane_strain(const dealii::SymmetricTensor<2, 2>& eps) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  t(0, 0) = eps[0][0];
  t(1, 1) = eps[1][1];
  t(0, 1) = t(1, 0) = eps[0][1];
  constitutive::Vector v(kNtens);
  tensor_to_strain_voigt(t, kNtens, v);
  return {v[kInPlane[0]], v[kInPlane[1]], v[kInPlane[2]]};
}

/// The plane-strain NTENS = 4 strain vector of an in-plane engineering strain (eps_33 = 0).
inline constitutive::Vector plane_strain_voigt(const Eigen::Vector3d& in_plane) {
  constitutive::Vector v = constitutive::Vector::Zero(kNtens);
  for (int a = 0; a < 3; ++a) v[kInPlane[a]] = in_plane[a];
  return v;
}

/// In-plane stress (11, 22, 12) of an NTENS = 4 stress vector.
inline Eigen::Vector3d in_plane_stress(const constitutive::Vector& stress) {
  return {stress[kInPlane[0]], stress[kInPlane[1]], stress[kInPlane[2]]};
}

/// The in-plane block of DDSDDE: d(sigma_11, sigma_22, sigma_12) / d(eps_11, eps_22, gamma_12).
inline Eigen::Matrix3d in_plane_tangent(const constitutive::Matrix& ddsdde) {
  Eigen::Matrix3d d;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) d(a, b) = ddsdde(kInPlane[a], kInPlane[b]);
  return d;
}

/// The initial isotropic stress -p I as an NTENS = 4 Voigt vector (tension-positive).
inline constitutive::Vector isotropic_stress(double p_compression) {
  const Eigen::Matrix3d t = -p_compression * Eigen::Matrix3d::Identity();
  constitutive::Vector v(kNtens);
  tensor_to_stress_voigt(t, kNtens, v);
  return v;
}

}  // namespace soilprobe::fem

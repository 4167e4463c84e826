// The two incremental theories of the paper (Sec. "Incremental theory", docs/calibration.md)
// written at ONE stress state in the plane of the biaxial measures, where a stress
// increment is (dp, dq) and its strain response (de, dgamma) (conventions.hpp: both
// compression-positive, dp*de + dq*dgamma the second-order work).
//
//  * Elasto-plastic with two tensorial zones (paper Eq. elasto-plastic):
//        de_vec = M dsigma + (1/h) <phi_hat . dsigma> psi_hat,
//    M the 2x2 symmetric elastic compliance, phi_hat = (cos phi, sin phi) the yield
//    direction, psi_hat = (cos psi, sin psi) the flow direction, h > 0 the plastic modulus.
//    The angles are direction angles in the (dp, dq) plane measured from the dp axis like
//    the probe direction theta; the paper's Eq. d2W2 writes cos(theta + phi), i.e. its
//    angles are the negatives of ours. The strain envelope is two half-ellipses that meet
//    continuously on the line phi_hat . dsigma = 0.
//  * Hypoplastic, general form (paper Eq. hypoplastic1): dsigma = L de_vec + N |de_vec|,
//    |de_vec| = sqrt(de^2 + dgamma^2) (the Euclidean norm of the (e, gamma) vector; the
//    Mandel norm of the in-plane strain is that divided by sqrt 2, absorbed into N).
//    Its stress response to the unit strain circle is exactly a translated ellipse; the
//    strain response is obtained by inverting the law in closed form (strain()).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "common/error.hpp"

namespace soilprobe::calibration {

struct ElastoPlasticForm {
  Eigen::Matrix2d compliance = Eigen::Matrix2d::Identity();  ///< M [1/Pa], symmetric
  double phi = 0.0;  ///< yield direction angle [rad]
  double psi = 0.0;  ///< flow direction angle [rad]
  double h = 1.0;    ///< plastic modulus [Pa]

  Eigen::Vector2d yield_direction() const { return {std::cos(phi), std::sin(phi)}; }
  Eigen::Vector2d flow_direction() const { return {std::cos(psi), std::sin(psi)}; }
  /// (de, dgamma) of a stress increment (dp, dq).
  Eigen::Vector2d strain(const Eigen::Vector2d& dsigma) const {
    const double load = yield_direction().dot(dsigma);
    Eigen::Vector2d d = compliance * dsigma;
    if (load > 0.0) d += (load / h) * flow_direction();
    return d;
  }
  /// True when dsigma lies in the loading (plastic) tensorial zone.
  bool loading(const Eigen::Vector2d& dsigma) const { return yield_direction().dot(dsigma) > 0.0; }
};

struct HypoplasticForm {
  Eigen::Matrix2d L = Eigen::Matrix2d::Identity();  ///< [Pa]
  Eigen::Vector2d N = Eigen::Vector2d::Zero();      ///< [Pa]

  /// (dp, dq) of a strain increment (de, dgamma): the law itself.
  Eigen::Vector2d stress(const Eigen::Vector2d& deps) const { return L * deps + N * deps.norm(); }

  /// b = L^-1 N; the law is invertible for every stress increment iff |b| < 1 (at |b| = 1
  /// the state lies on the law's limit surface).
  Eigen::Vector2d b() const { return L.partialPivLu().solve(N); }

  /// (de, dgamma) of a stress increment: with a = L^-1 dsigma and b = L^-1 N the law reads
  /// de_vec = a - b s, s = |de_vec|, so s is the positive root of
  ///   (1 - |b|^2) s^2 + 2 (a.b) s - |a|^2 = 0.
  /// Throws ComputationError when |b| >= 1 (no unique response).
  Eigen::Vector2d strain(const Eigen::Vector2d& dsigma) const {
    const auto lu = L.partialPivLu();
    const Eigen::Vector2d a = lu.solve(dsigma);
    const Eigen::Vector2d bb = lu.solve(N);
    const double c = 1.0 - bb.squaredNorm();
    if (!(c > 0.0))
      throw ComputationError("hypoplastic form: |L^-1 N| >= 1, the law has no unique strain response");
    const double ab = a.dot(bb);
    const double s = (-ab + std::sqrt(ab * ab + c * a.squaredNorm())) / c;
    return a - bb * s;
  }
};

}  // namespace soilprobe::calibration

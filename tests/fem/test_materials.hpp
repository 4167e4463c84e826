// Small, exactly known laws for the FE tests, independent of the built-in ones:
//  * IsotropicElastic: Hooke's law (the closed-form biaxial solution is known);
//  * J2Plasticity: von Mises with linear isotropic hardening, radial return and the
//    consistent (algorithmic) tangent of Simo & Hughes, Box 3.2 - with it a global Newton
//    method must converge quadratically.
//  * FailsBeyondStrain: wraps one of them and fails (ok = false) past a strain path length.
// The first two in plane strain, NTENS = 4 (11, 22, 33, 12; engineering shear), computed in Mandel
// form and converted with the factors of common/conventions.hpp.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/conventions.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::fem::testing {

using constitutive::Matrix;
using constitutive::StateVector;
using constitutive::UpdateResult;
using constitutive::Vector;

/// Mandel (4 x 4) -> Voigt DDSDDE: sigma_V = T_s^-1 C_M T_e eps_V.
inline Matrix mandel_to_voigt_tangent(const Eigen::Matrix4d& cm) {
  Matrix d(4, 4);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      d(a, b) = cm(a, b) * mandel_strain_factor(b) / mandel_stress_factor(a);
  return d;
}

inline Eigen::Matrix4d elastic_mandel(double K, double G) {
  const Eigen::Vector4d m(1, 1, 1, 0);
  const Eigen::Matrix4d dev = Eigen::Matrix4d::Identity() - m * m.transpose() / 3.0;
  return K * m * m.transpose() + 2 * G * dev;
}

class IsotropicElastic : public constitutive::Material {
 public:
  IsotropicElastic(double E, double nu) : E_(E), nu_(nu) {}
  std::string name() const override { return "test-elastic"; }
  std::vector<constitutive::ParameterSpec> parameter_specs() const override {
    return {{"E", "Pa", "", E_, 1, 1e13}, {"nu", "1", "", nu_, -0.99, 0.49}};
  }
  std::vector<double> props() const override { return {E_, nu_}; }
  std::vector<std::string> state_names() const override { return {}; }
  void initialize_state(const Vector&, StateVector& s) const override { s.resize(0); }
  UpdateResult update(const Vector& de, double, Vector& stress, StateVector&,
                      Matrix& ddsdde) const override {
    const double K = E_ / (3 * (1 - 2 * nu_)), G = E_ / (2 * (1 + nu_));
    ddsdde = mandel_to_voigt_tangent(elastic_mandel(K, G));
    stress += ddsdde * de;
    return {};
  }
  std::unique_ptr<constitutive::Material> clone() const override {
    return std::make_unique<IsotropicElastic>(*this);
  }

 private:
  double E_, nu_;
};

class J2Plasticity : public constitutive::Material {
 public:
  /// `elastic_tangent`: return the elastic instead of the consistent tangent (a negative
  /// control: Newton then converges only linearly).
  J2Plasticity(double E, double nu, double yield, double hardening, bool elastic_tangent = false)
      : E_(E), nu_(nu), sy_(yield), H_(hardening), elastic_tangent_(elastic_tangent) {}
  std::string name() const override { return "test-j2"; }
  std::vector<constitutive::ParameterSpec> parameter_specs() const override {
    return {{"E", "Pa", "", E_, 1, 1e13},
            {"nu", "1", "", nu_, -0.99, 0.49},
            {"sigma_y", "Pa", "", sy_, 0, 1e13},
            {"H", "Pa", "", H_, 0, 1e13}};
  }
  std::vector<double> props() const override { return {E_, nu_, sy_, H_}; }
  std::vector<std::string> state_names() const override { return {"alpha"}; }
  void initialize_state(const Vector&, StateVector& s) const override { s = StateVector::Zero(1); }
  UpdateResult update(const Vector& de, double, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override {
    const double K = E_ / (3 * (1 - 2 * nu_)), G = E_ / (2 * (1 + nu_));
    const Eigen::Vector4d m(1, 1, 1, 0);
    Eigen::Vector4d sig, eps;
    for (int k = 0; k < 4; ++k) {
      sig[k] = stress[k] * mandel_stress_factor(k);
      eps[k] = de[k] * mandel_strain_factor(k);
    }
    const Eigen::Matrix4d ce = elastic_mandel(K, G);
    const Eigen::Vector4d trial = sig + ce * eps;
    const Eigen::Vector4d s = trial - m * (m.dot(trial) / 3.0);
    const double norm_s = s.norm();
    const double alpha = statev[0];
    const double f = norm_s - std::sqrt(2.0 / 3.0) * (sy_ + H_ * alpha);
    Eigen::Matrix4d c = ce;
    Eigen::Vector4d out = trial;
    if (f > 0) {
      const double dgamma = f / (2 * G + 2.0 / 3.0 * H_);
      const Eigen::Vector4d n = s / norm_s;
      out = trial - 2 * G * dgamma * n;
      statev[0] = alpha + std::sqrt(2.0 / 3.0) * dgamma;
      const double theta = 1 - 2 * G * dgamma / norm_s;
      const double theta_bar = 1 / (1 + H_ / (3 * G)) - (1 - theta);
      const Eigen::Matrix4d dev = Eigen::Matrix4d::Identity() - m * m.transpose() / 3.0;
      if (!elastic_tangent_)
        c = K * m * m.transpose() + 2 * G * theta * dev - 2 * G * theta_bar * n * n.transpose();
    }
    for (int k = 0; k < 4; ++k) stress[k] = out[k] / mandel_stress_factor(k);
    ddsdde = mandel_to_voigt_tangent(c);
    return {};
  }
  std::unique_ptr<constitutive::Material> clone() const override {
    return std::make_unique<J2Plasticity>(*this);
  }

 private:
  double E_, nu_, sy_, H_;
  bool elastic_tangent_;
};

// A law that cannot integrate past a strain path length: an update that would carry the
// accumulated |de| beyond `limit` fails (ok = false), as a law leaving its domain does. The
// FE test then cannot pass that strain, whatever its cut-backs.
class FailsBeyondStrain : public constitutive::Material {
 public:
  FailsBeyondStrain(std::shared_ptr<const constitutive::Material> inner, double limit)
      : inner_(std::move(inner)), limit_(limit) {}
  std::string name() const override { return "test-fails-beyond-strain"; }
  std::vector<constitutive::ParameterSpec> parameter_specs() const override {
    return inner_->parameter_specs();
  }
  std::vector<double> props() const override { return inner_->props(); }
  std::vector<std::string> state_names() const override {
    auto names = inner_->state_names();
    names.push_back("path_length");
    return names;
  }
  void initialize_state(const Vector& stress, StateVector& s) const override {
    StateVector inner;
    inner_->initialize_state(stress, inner);
    s = StateVector::Zero(inner.size() + 1);
    s.head(inner.size()) = inner;
  }
  UpdateResult update(const Vector& de, double dt, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override {
    const Eigen::Index n = statev.size() - 1;
    const double path = statev[n] + de.norm();
    if (path > limit_) return {false, 0.5, "test: beyond the strain path the law can integrate"};
    StateVector inner = statev.head(n);
    const auto r = inner_->update(de, dt, stress, inner, ddsdde);
    statev.head(n) = inner;
    statev[n] = path;
    return r;
  }
  std::unique_ptr<constitutive::Material> clone() const override {
    return std::make_unique<FailsBeyondStrain>(*this);
  }

 private:
  std::shared_ptr<const constitutive::Material> inner_;
  double limit_;
};

}  // namespace soilprobe::fem::testing

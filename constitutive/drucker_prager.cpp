#include "constitutive/drucker_prager.hpp"

#include <cmath>

#include "common/error.hpp"
#include "common/text.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/tensor_algebra.hpp"

namespace soilprobe::constitutive {

std::vector<ParameterSpec> DruckerPrager::specs() {
  return {{"E", "Pa", "Young's modulus", 100e6, 1.0, 1e13},
          {"nu", "1", "Poisson's ratio", 0.3, -0.999, 0.499},
          {"c0", "Pa", "initial cohesion", 1e3, 0.0, 1e12},
          {"H", "Pa", "linear hardening modulus of the cohesion, c = c0 + H epb", 1e6, 0.0, 1e13},
          {"phi", "rad", "friction angle (0.5236 = 30 deg)", 0.5236, 0.0, 1.4},
          {"psi", "rad", "dilatancy angle, <= phi (0.1745 = 10 deg)", 0.1745, 0.0, 1.4}};
}

namespace {
// Plane-strain match of Drucker-Prager to Mohr-Coulomb (de Souza Neto et al., Eq. 8.93).
double eta_of(double angle) {
  const double t = std::tan(angle);
  return 3.0 * t / std::sqrt(9.0 + 12.0 * t * t);
}
double xi_of(double angle) {
  const double t = std::tan(angle);
  return 3.0 / std::sqrt(9.0 + 12.0 * t * t);
}
}  // namespace

DruckerPrager::DruckerPrager(const std::vector<double>& props) {
  check_props("drucker-prager", specs(), props);
  E_ = props[0];
  nu_ = props[1];
  c0_ = props[2];
  H_ = props[3];
  phi_ = props[4];
  psi_ = props[5];
  if (psi_ > phi_)
    throw InputError(describe_bad_value("material 'drucker-prager'", "PROPS(6) psi",
                                        "a dilatancy angle <= the friction angle phi = " +
                                            message_number(phi_) + " rad",
                                        message_number(psi_) + " rad"));
  K_ = E_ / (3.0 * (1.0 - 2.0 * nu_));
  G_ = E_ / (2.0 * (1.0 + nu_));
  eta_ = eta_of(phi_);
  xi_ = xi_of(phi_);
  eta_bar_ = eta_of(psi_);
  if (eta_ <= 0.0 && c0_ <= 0.0 && H_ <= 0.0)
    throw InputError("material 'drucker-prager': phi = 0 needs a cohesion c0 > 0 or H > 0");
}

void DruckerPrager::initialize_state(const Vector&, StateVector& statev) const {
  statev = StateVector::Zero(1);
}

double DruckerPrager::yield_function(const Vector& stress, double epb) const {
  const Vec6 sig = stress_voigt_to_mandel(stress);
  const Vec6 s = deviatoric_projector() * sig;
  const double pt = sig.head<3>().sum() / 3.0;
  return s.norm() / kSqrt2 + eta_ * pt - xi_ * (c0_ + H_ * epb);
}

UpdateResult DruckerPrager::update(const Vector& dstrain, double, Vector& stress,
                                   StateVector& statev, Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 1);
  if (!check.ok) return check;
  const int ntens = int(dstrain.size());
  const double epb_n = statev[0];
  if (epb_n < 0.0) return update_failure(name(), "STATEV(1) epb < 0", 1.0);

  const Vec6 one = mandel_identity();
  const Mat6 pdev = deviatoric_projector();
  const Mat6 d = isotropic_stiffness(K_, G_);
  const Vec6 sig_trial = stress_voigt_to_mandel(stress) + d * strain_voigt_to_mandel(dstrain);
  const Vec6 s_trial = pdev * sig_trial;
  const double pt_trial = sig_trial.dot(one) / 3.0;
  const double norm_s = s_trial.norm();
  const double sqrt_j2 = norm_s / kSqrt2;
  const double cn = c0_ + H_ * epb_n;
  const double phi_trial = sqrt_j2 + eta_ * pt_trial - xi_ * cn;

  // Elastic: the trial state is admissible (relative tolerance on the stress scale).
  const double scale = std::abs(pt_trial) + sqrt_j2 + xi_ * cn;
  if (phi_trial <= 1e-12 * scale) {
    mandel_to_stress_voigt(sig_trial, ntens, stress);
    mandel_to_ddsdde(d, ntens, ddsdde);
    return {};
  }

  Vec6 sig;
  Mat6 c;
  double epb;
  const double a = 1.0 / (G_ + K_ * eta_ * eta_bar_ + xi_ * xi_ * H_);
  const double dgamma = phi_trial * a;
  if (sqrt_j2 - G_ * dgamma >= 0.0 && norm_s > 0.0) {
    // Return to the smooth part of the cone.
    const Vec6 n = s_trial / norm_s;
    const double factor = 1.0 - G_ * dgamma / sqrt_j2;
    const double pt = pt_trial - K_ * eta_bar_ * dgamma;
    sig = factor * s_trial + pt * one;
    epb = epb_n + xi_ * dgamma;
    // d(sigma)/d(deps): derived from s = factor s_trial, p_t = p_t,trial - K etab dgamma,
    // dgamma = A (sqrt2 G n + eta K 1) . deps (see docs/material-laws.md).
    c = 2.0 * G_ * factor * pdev + 2.0 * G_ * (G_ * dgamma / sqrt_j2 - G_ * a) * n * n.transpose() -
        kSqrt2 * G_ * a * K_ * (eta_ * n * one.transpose() + eta_bar_ * one * n.transpose()) +
        K_ * (1.0 - K_ * eta_ * eta_bar_ * a) * one * one.transpose();
  } else {
    // Return to the apex: s = 0 and the mean stress on the hardened apex.
    if (eta_bar_ <= 0.0 || eta_ <= 0.0)
      return update_failure(name(), "the trial stress maps to the apex of a cone with "
                                    "phi = 0 or psi = 0, which has no apex return");
    const double alpha = xi_ / eta_bar_, beta = xi_ / eta_;
    const double depv = (pt_trial - beta * cn) / (K_ + alpha * beta * H_);
    const double pt = pt_trial - K_ * depv;
    sig = pt * one;
    epb = epb_n + alpha * depv;
    const double k_eff = K_ * (alpha * beta * H_) / (K_ + alpha * beta * H_);
    c = k_eff * one * one.transpose();
  }
  if (!sig.allFinite() || !c.allFinite())
    return update_failure(name(), "non-finite return mapping");
  mandel_to_stress_voigt(sig, ntens, stress);
  mandel_to_ddsdde(c, ntens, ddsdde);
  statev[0] = epb;
  return {};
}

}  // namespace soilprobe::constitutive

#include "constitutive/elastic.hpp"

#include <cmath>

#include "common/text.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/tensor_algebra.hpp"

namespace soilprobe::constitutive {

// ---------------------------------------------------------------------------------------
// elastic
// ---------------------------------------------------------------------------------------

std::vector<ParameterSpec> LinearElastic::specs() {
  return {{"E", "Pa", "Young's modulus", 100e6, 1.0, 1e13},
          {"nu", "1", "Poisson's ratio", 0.3, -0.999, 0.499}};
}

LinearElastic::LinearElastic(const std::vector<double>& props) {
  check_props("elastic", specs(), props);
  E_ = props[0];
  nu_ = props[1];
}

void LinearElastic::initialize_state(const Vector&, StateVector& statev) const { statev.resize(0); }

UpdateResult LinearElastic::update(const Vector& dstrain, double, Vector& stress,
                                   StateVector& statev, Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 0);
  if (!check.ok) return check;
  const int ntens = int(dstrain.size());
  const Mat6 d = isotropic_stiffness(E_ / (3.0 * (1.0 - 2.0 * nu_)), E_ / (2.0 * (1.0 + nu_)));
  Vec6 sigma = stress_voigt_to_mandel(stress) + d * strain_voigt_to_mandel(dstrain);
  mandel_to_stress_voigt(sigma, ntens, stress);
  mandel_to_ddsdde(d, ntens, ddsdde);
  return {};
}

// ---------------------------------------------------------------------------------------
// elastic-p
// ---------------------------------------------------------------------------------------

std::vector<ParameterSpec> PressureDependentElastic::specs() {
  return {{"E_ref", "Pa", "Young's modulus at the reference pressure", 100e6, 1.0, 1e13},
          {"p_ref", "Pa", "reference pressure (compression positive)", 100e3, 1e-3, 1e12},
          {"n", "1", "pressure exponent of the moduli, E = E_ref (p/p_ref)^n", 0.5, 0.0, 1.0},
          {"nu", "1", "Poisson's ratio (constant)", 0.3, -0.999, 0.499}};
}

PressureDependentElastic::PressureDependentElastic(const std::vector<double>& props) {
  check_props("elastic-p", specs(), props);
  E_ref_ = props[0];
  p_ref_ = props[1];
  n_ = props[2];
  nu_ = props[3];
}

double PressureDependentElastic::bulk_modulus(double p) const {
  return E_ref_ * std::pow(p / p_ref_, n_) / (3.0 * (1.0 - 2.0 * nu_));
}

void PressureDependentElastic::initialize_state(const Vector&, StateVector& statev) const {
  statev.resize(0);
}

UpdateResult PressureDependentElastic::update(const Vector& dstrain, double, Vector& stress,
                                              StateVector& statev, Matrix& ddsdde) const {
  UpdateResult check = check_update_arguments(name(), dstrain, stress, statev, 0);
  if (!check.ok) return check;
  const int ntens = int(dstrain.size());
  const Vec6 one = mandel_identity();
  const Vec6 sigma0 = stress_voigt_to_mandel(stress);
  const Vec6 deps = strain_voigt_to_mandel(dstrain);

  const double p0 = -sigma0.dot(one) / 3.0;
  if (!(p0 > 0.0))
    return update_failure(name(), "mean pressure p = " + message_number(p0) +
                                      " Pa <= 0: the moduli E = E_ref (p/p_ref)^n need p > 0");
  const double dc = -deps.dot(one);  // compressive volumetric strain increment
  const double k0 = bulk_modulus(p0);
  // p_end - p0, by log1p/expm1 so that tiny increments keep full relative precision.
  const double a = (1.0 - n_) * k0 / p0 * dc;
  double dp;
  if (n_ < 1.0) {
    if (!(1.0 + a > 0.0))
      return update_failure(name(), "the volumetric extension " + message_number(-dc) +
                                        " unloads the pressure to zero within the increment");
    dp = p0 * std::expm1(std::log1p(a) / (1.0 - n_));
  } else {
    dp = p0 * std::expm1(k0 / p0 * dc);
  }
  const double p_end = p0 + dp;
  if (!(p_end > 0.0) || !std::isfinite(p_end))
    return update_failure(name(), "the pressure leaves the domain p > 0 within the increment");
  const double k_end = bulk_modulus(p_end);
  // R = (p_end - p0)/dc = mean bulk modulus over the increment, and dR/d(dc).
  double r, dr;
  if (std::abs(a) < 1e-6) {
    // Series: R = K0 (1 + n K0 dc/(2 p0) + O(dc^2)), dR/d(dc) = n K0^2 / (2 p0) + O(dc).
    r = (dc == 0.0) ? k0 : dp / dc;
    dr = n_ * k0 * k0 / (2.0 * p0);
  } else {
    r = dp / dc;
    dr = (k_end - r) / dc;
  }
  const double g_over_k = 3.0 * (1.0 - 2.0 * nu_) / (2.0 * (1.0 + nu_));
  const Mat6 pdev = deviatoric_projector();
  const Vec6 de = pdev * deps;
  // The increment is added to the start stress (not rebuilt from p and s) so that a zero
  // increment returns the stress bit for bit.
  const Vec6 sigma = sigma0 - dp * one + 2.0 * g_over_k * r * de;
  const Mat6 c = k_end * one * one.transpose() +
                 2.0 * g_over_k * (r * pdev - dr * de * one.transpose());
  if (!sigma.allFinite() || !c.allFinite())
    return update_failure(name(), "non-finite stress or tangent (moduli overflow)");
  mandel_to_stress_voigt(sigma, ntens, stress);
  mandel_to_ddsdde(c, ntens, ddsdde);
  return {};
}

}  // namespace soilprobe::constitutive

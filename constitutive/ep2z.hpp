// `ep2z` (CMNAME SP_EP2Z): the paper's elasto-plastic law with two tensorial zones
// (Alonso-Marroquin & Herrmann, Eq. elasto-plastic; docs/material-laws.md):
//
//   deps = D^-1 dsigma + (1/h) <phi . dsigma> psi
//
// with an isotropic elastic stiffness D, a yield direction phi and a flow direction psi
// (unit tensors, non-associated) that depend on the stress ratio, and the plastic modulus
// h(p, q) of the paper's power law. There is no elastic range: every increment with
// phi . dsigma > 0 is plastic (the "loading" zone), every other one elastic.
//
// Stress measures (compression positive). The law works in the stress subspace of its
// kinematics: the in-plane tensor for plane strain (NTENS = 4, as in the paper's 2D DEM),
// the full tensor for 3D (NTENS = 6). With d = 2 or 3, i = 1_d/sqrt(d) the unit isotropic
// tensor of that subspace (Mandel), P = -sigma . i, s = sigma + P i its deviator,
//   p = P / sqrt(d)         (the mean pressure: (sigma_1 + sigma_2)/2 in plane strain)
//   q = |s| / sqrt(2)       (plane strain: the paper's (sigma_1 - sigma_2)/2; 3D: sqrt(J2))
//   eta = q / p.
// Directions (Mandel unit tensors; in plane strain exactly the paper's unit vectors at
// angles phi, psi in the (p, q) and (e, gamma) planes, measured from the p (e) axis
// towards q (gamma)):
//   phi_hat = cos(phi) (-i) + sin(phi) s/|s|,   tan(phi) = 2 eta / (M_y^2 - eta^2)
//   psi_hat = cos(psi) (-i) + sin(psi) s/|s|,   tan(psi) = 2 eta / (M_f^2 - eta^2)
// i.e. the normal of a Cam-clay ellipse of slope M_y (yield) and the Cam-clay
// stress-dilatancy with M_f (flow: contractant below eta = M_f, dilatant above). Both are
// odd in q and point along p at isotropic states, as symmetry requires.
// Plastic modulus (paper Eq. hardening2), all stresses in Pa:
//   h = h0 [1 - (q/q0) (p0/p)^theta_h]^eta_h,    h <= 0 (the plastic limit) is outside
// the domain of the law: such an update fails with ok = false and a message.
// Elasticity: E = E0 (p/p0)^n_e, constant nu (n_e = 0: linear).
// In Mandel components (P, |s|) = sqrt2 (p, q) and (e, gamma) = sqrt2 (E, G), so the
// paper's 1/h is 1/(2h) in Mandel space: deps^p = <phi_hat : dsigma> psi_hat / (2h).
// Strain-driven form: loading when phi_hat : D deps > 0, then
//   dsigma = D_ep deps,  D_ep = D - (D psi_hat)(phi_hat^T D) / (2h + phi_hat^T D psi_hat).
//
// Integration: explicit (forward Euler) substeps of the rate form, the directions, h and
// D evaluated at the start of each substep. The number of substeps is the smallest N with
// |D deps| / N <= 1% of P, so a small increment is a single step and the update is then
// exactly linear inside each tensorial zone. The tangent is the exact derivative of this
// discrete update (forward-mode AD through the substeps; D_ep itself for N = 1). N is at
// most 100000: a larger increment is refused with pnewdt < 1 in proportion (docs/umat.md,
// Increment limits).
//
// PROPS: E0 [Pa], nu [1], n_e [1], p0 [Pa], M_y [1], M_f [1], h0 [Pa], q0 [Pa],
//        eta_h [1], theta_h [1].
// STATEV: eps_p (accumulated plastic strain, sum of |deps^p|, Mandel norm).
#pragma once

#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

class Ep2z final : public Material {
 public:
  static std::vector<ParameterSpec> specs();
  explicit Ep2z(const std::vector<double>& props);

  std::string name() const override { return "ep2z"; }
  std::vector<ParameterSpec> parameter_specs() const override { return specs(); }
  std::vector<double> props() const override { return props_; }
  std::vector<std::string> state_names() const override { return {"eps_p"}; }
  void initialize_state(const Vector& stress, StateVector& statev) const override;
  UpdateResult update(const Vector& dstrain, double dtime, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override;
  std::unique_ptr<Material> clone() const override { return std::make_unique<Ep2z>(*this); }

  /// The plastic modulus h(p, q) [Pa] of the paper's power law (<= 0 at or past the limit).
  double plastic_modulus(double p, double q) const;

  /// What the law sees at a stress state (Voigt, NTENS 4 or 6): p, q [Pa], the angles
  /// phi, psi [rad] of the yield and flow directions, h [Pa].
  struct Directions {
    double p, q, phi, psi, h;
  };
  Directions directions(const Vector& stress) const;

  template <class T>
  struct Rate;  // the rate form, defined in ep2z.cpp

 private:
  std::vector<double> props_;
  double E0_, nu_, ne_, p0_, My_, Mf_, h0_, q0_, eta_h_, theta_h_;
};

}  // namespace soilprobe::constitutive

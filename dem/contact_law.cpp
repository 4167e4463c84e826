#include "dem/contact_law.hpp"

#include <cmath>

namespace soilprobe::dem {

ContactForce ContactLaw::evaluate(const ContactGeometry& g, const ContactBody& i,
                                  const ContactBody& j, const PairConstants& pair, double dt,
                                  double* xi) const {
  ContactForce out;
  const double c_len = g.contact_line.norm();
  if (!(g.area > 0.0) || !(c_len > 0.0)) {
    *xi = 0.0;
    return out;
  }
  const Eigen::Vector2d t = g.contact_line / c_len;
  const Eigen::Vector2d n(t.y(), -t.x());

  // Relative velocity of the material points at the contact point (j relative to i).
  const Eigen::Vector2d li = g.centroid - i.x;
  const Eigen::Vector2d lj = g.centroid - j.x;
  const Eigen::Vector2d v = (j.v + spin(j.omega, lj)) - (i.v + spin(i.omega, li));
  const double vn = v.dot(n);
  const double vt = v.dot(t);

  // Elastic normal force, f_n = k_n A / L_c with 1/L_c = (1/R_i + 1/R_j)/2.
  const double fn = k_n * g.area * pair.inv_contact_length;

  // Cundall–Strack spring: integrate the tangential velocity, cap at the Coulomb limit.
  double s = *xi + vt * dt;
  double ft = -k_t * s;
  const double limit = mu * fn;
  if (std::abs(ft) > limit) {
    ft = std::copysign(limit, ft);
    s = (k_t > 0.0) ? -ft / k_t : 0.0;
    out.sliding = true;
  }
  *xi = s;

  // Viscous damping with the effective mass.
  const double m = pair.effective_mass;
  const double normal = fn - m * gamma_n * vn;
  const double tangential = ft - m * gamma_t * vt;

  out.force_on_j = normal * n + tangential * t;
  out.torque_on_j = cross(lj, out.force_on_j);
  out.torque_on_i = -cross(li, out.force_on_j);
  out.normal = n;
  out.normal_elastic = fn;
  out.tangential_elastic = ft;
  return out;
}

ContactForce ContactLaw::elastic_part(const ContactGeometry& g, const PairConstants& pair,
                                      double xi, bool sliding) const {
  // The arithmetic of evaluate(): in the sliding case it left xi = -f_t / k_t (k_t > 0, or
  // it could not slide), so f_t has the sign of -xi.
  ContactForce out;
  const double c_len = g.contact_line.norm();
  if (!(g.area > 0.0) || !(c_len > 0.0)) return out;
  const Eigen::Vector2d t = g.contact_line / c_len;
  out.normal = Eigen::Vector2d(t.y(), -t.x());
  out.normal_elastic = k_n * g.area * pair.inv_contact_length;
  out.tangential_elastic = sliding ? std::copysign(mu * out.normal_elastic, -xi) : -k_t * xi;
  out.sliding = sliding;
  return out;
}

}  // namespace soilprobe::dem

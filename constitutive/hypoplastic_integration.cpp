#include "constitutive/hypoplastic_integration.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "constitutive/law_support.hpp"

namespace soilprobe::constitutive {

namespace {
/// The largest principal stress of a Mandel stress (only for messages: the check itself
/// needs no eigenvalues).
double largest_principal_stress(const Vec6& sigma) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(mandel_to_tensor(sigma), Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}
}  // namespace

bool detail::hypoplastic_stress_admissible_slow(const Vec6& sigma, std::string& why) {
  // Finiteness first, so that the messages below never print a NaN: a stage whose stress
  // overflowed is named as such.
  if (!sigma.allFinite()) {
    why = "the stress is not finite";
    return false;
  }
  const double tr = sigma[0] + sigma[1] + sigma[2];
  if (!(tr < 0.0)) {
    why = "tensile or zero mean stress, tr(sigma) = " + message_number(tr) + " Pa (need < 0)";
    return false;
  }
  if (no_tensile_principal(Vec6(sigma / -tr))) return true;  // a subnormal trace
  why = "a tensile principal stress, " + message_number(largest_principal_stress(sigma)) +
        " Pa at tr(sigma) = " + message_number(tr) +
        " Pa (the hypoplastic laws need every principal stress <= 0)";
  return false;
}

bool detail::hypoplastic_stress_admissible_slow(const Vec6T<Dual>& sigma, std::string& why) {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = value_of(sigma[i]);
  return hypoplastic_stress_admissible_slow(v, why);
}

UpdateResult check_strain_increment(const std::string& material, const Vec6& deps) {
  const double size = deps.norm();  // Mandel: sqrt(deps : deps)
  if (size <= kMaxStrainIncrement) return {};
  return update_failure(material,
                        "strain increment |deps| = " + message_number(size) +
                            " is beyond " + message_number(kMaxStrainIncrement) +
                            ", the largest one update of a hypoplastic law takes "
                            "(docs/umat.md, Increment limits): asking for a smaller increment",
                        pnewdt_for_excess(size / kMaxStrainIncrement));
}

UpdateResult check_stress_growth(const std::string& material, const Vec6& start,
                                 const Vec6& end) {
  const double n0 = start.norm(), n1 = end.norm();
  // n0 > 0: the start state passed hypoplastic_stress_admissible (tr < 0).
  if (n1 <= kMaxStressGrowth * n0) return {};
  const double growth = n1 / n0;
  // The stress grows about exponentially with the strain, so the increment that keeps the
  // growth within the bound is the fraction ln(bound) / ln(growth) of this one.
  return update_failure(material,
                        "the stress norm grows by a factor " + message_number(growth) +
                            " (from " + message_number(n0) + " to " + message_number(n1) +
                            " Pa) within the increment, beyond " +
                            message_number(kMaxStressGrowth) +
                            ", the most one update of a hypoplastic law takes (docs/umat.md, "
                            "Increment limits): asking for a smaller increment",
                        pnewdt_for_excess(std::log(growth) / std::log(kMaxStressGrowth)));
}

}  // namespace soilprobe::constitutive

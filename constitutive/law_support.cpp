#include "constitutive/law_support.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "common/text.hpp"

namespace soilprobe::constitutive {

std::vector<double> default_props(const std::vector<ParameterSpec>& specs) {
  std::vector<double> p;
  p.reserve(specs.size());
  for (const auto& s : specs) p.push_back(s.default_value);
  return p;
}

std::string describe_range(const ParameterSpec& spec) {
  return "a value in [" + message_number(spec.min) + ", " + message_number(spec.max) + "] " +
         spec.unit + " (" + spec.description + ")";
}

void check_props(const std::string& material, const std::vector<ParameterSpec>& specs,
                 const std::vector<double>& props) {
  if (props.size() != specs.size()) {
    std::string names;
    for (const auto& s : specs) names += (names.empty() ? "" : ", ") + s.name;
    throw InputError("material '" + material + "': expected NPROPS = " +
                     std::to_string(specs.size()) + " (" + names + "), got " +
                     std::to_string(props.size()));
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& s = specs[i];
    const double v = props[i];
    if (!std::isfinite(v) || v < s.min || v > s.max)
      throw InputError(describe_bad_value("material '" + material + "'",
                                          "PROPS(" + std::to_string(i + 1) + ") " + s.name,
                                          describe_range(s), message_number(v)));
  }
}

UpdateResult update_failure(const std::string& material, const std::string& why, double pnewdt) {
  UpdateResult r;
  r.ok = false;
  r.pnewdt = pnewdt;
  r.message = material + ": " + why;
  return r;
}

double pnewdt_for_excess(double excess) {
  if (!(excess > 1.0)) return 0.5;  // not expected: callers ask only beyond a bound
  return std::clamp(0.9 / excess, 0.1, 0.5);
}

UpdateResult check_update_arguments(const std::string& material, const Vector& dstrain,
                                    const Vector& stress, const StateVector& statev,
                                    Eigen::Index nstatv) {
  const Eigen::Index ntens = dstrain.size();
  // All of these are bad input: kBadInputPnewdt (law_support.hpp), whatever the culprit.
  if (ntens != 4 && ntens != 6)
    return update_failure(material, "NTENS = " + std::to_string(ntens) +
                                        ": expected 4 (plane strain) or 6 (3D) strain components");
  if (stress.size() != ntens)
    return update_failure(material, "stress has " + std::to_string(stress.size()) +
                                        " components but the strain increment has NTENS = " +
                                        std::to_string(ntens));
  if (statev.size() != nstatv)
    return update_failure(material, "NSTATV = " + std::to_string(statev.size()) + ": expected " +
                                        std::to_string(nstatv) + " (see state_names())");
  if (!dstrain.allFinite()) return update_failure(material, "the strain increment is not finite");
  if (!stress.allFinite()) return update_failure(material, "the stress is not finite");
  if (!statev.allFinite()) return update_failure(material, "a state variable is not finite");
  return {};
}

}  // namespace soilprobe::constitutive

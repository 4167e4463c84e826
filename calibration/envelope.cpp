// Envelope data: reading envelope.csv and the checks every local fit relies on.
#include "calibration/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"

namespace soilprobe::calibration {

double Envelope::stress_scale() const {
  double s = 0.0;
  for (const auto& pt : points) s += pt.dsigma.squaredNorm();
  return points.empty() ? 0.0 : std::sqrt(s / points.size());
}

double Envelope::strain_scale() const {
  double s = 0.0;
  for (const auto& pt : points) s += pt.deps.squaredNorm();
  return points.empty() ? 0.0 : std::sqrt(s / points.size());
}

void Envelope::validate(const std::string& where, std::size_t min_directions) const {
  if (points.size() < min_directions)
    throw InputError(where + ": " + std::to_string(points.size()) +
                     " probe directions; expected at least " + std::to_string(min_directions) +
                     " (a local fit has 6 parameters and needs both tensorial zones sampled)");
  std::vector<double> angles;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& pt = points[i];
    if (!pt.dsigma.allFinite() || !pt.deps.allFinite())
      throw InputError(where + ": probe " + std::to_string(i) + " has a non-finite value");
    if (pt.dsigma.norm() == 0.0)
      throw InputError(where + ": probe " + std::to_string(i) +
                       " has a zero stress increment (dp_Pa = dq_Pa = 0)");
    angles.push_back(probe_direction(pt.dsigma[0], pt.dsigma[1]));
  }
  if (strain_scale() == 0.0) throw InputError(where + ": every strain response is zero");
  // Directions must not all lie in one half-plane: the largest gap between consecutive
  // directions on the circle must be below pi.
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2.0 * kPi - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  if (gap >= kPi)
    throw InputError(where + ": the probe directions leave a gap of " +
                     std::to_string(rad_to_deg(gap)) +
                     " deg; expected directions all around the circle (gap < 180 deg)");
}

namespace {
// The probe state from "# provenance: {json}": config.p / config.q, or one level down.
void read_probe_state(const std::filesystem::path& path, Envelope& env) {
  std::ifstream in(path);
  std::string line;
  const std::string tag = "# provenance: ";
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    if (line.rfind(tag, 0) != 0) continue;
    const auto j = nlohmann::json::parse(line.substr(tag.size()), nullptr, false);
    if (j.is_discarded() || !j.contains("config") || !j["config"].is_object()) return;
    auto take = [&env](const nlohmann::json& c) {
      if (c.contains("p") && c["p"].is_number() && c.contains("q") && c["q"].is_number()) {
        env.p_Pa = c["p"].get<double>();
        env.q_Pa = c["q"].get<double>();
        return true;
      }
      return false;
    };
    const auto& c = j["config"];
    if (take(c)) return;
    for (auto it = c.begin(); it != c.end(); ++it)
      if (it->is_object() && take(*it)) return;
    return;
  }
}
}  // namespace

Envelope Envelope::read_csv(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw InputError(path.string() + ": envelope file does not exist");
  const CsvTable t = CsvTable::read(path);
  namespace c = envelope_columns;
  for (const char* name : {c::theta_deg, c::dp, c::dq, c::de, c::dgamma}) {
    const auto& cols = t.columns();
    if (std::find(cols.begin(), cols.end(), name) == cols.end())
      throw InputError(path.string() + ": missing column '" + name +
                       "'; expected the columns theta_deg, dp_Pa, dq_Pa, de, dgamma");
  }
  schema::require_values(t, {c::theta_deg, c::dp, c::dq, c::de, c::dgamma}, path.string());
  const auto th = t.column(c::theta_deg), dp = t.column(c::dp), dq = t.column(c::dq),
             de = t.column(c::de), dg = t.column(c::dgamma);
  Envelope env;
  read_probe_state(path, env);
  for (std::size_t i = 0; i < t.rows(); ++i) {
    EnvelopePoint pt;
    pt.theta_rad = deg_to_rad(th[i]);
    pt.dsigma = {dp[i], dq[i]};
    pt.deps = {de[i], dg[i]};
    env.points.push_back(pt);
  }
  return env;
}

}  // namespace soilprobe::calibration

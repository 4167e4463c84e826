// A strain response envelope at one stress state: N stress probes (dp, dq) of the same
// amplitude in directions theta and their strain responses (de, dgamma) (paper Sec.
// "Incremental response"). This is what `soilprobe probe` and `soilprobe drive ... probe`
// write as envelope.csv (docs/design.md, "Data contracts"), and what the local fits consume.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace soilprobe::calibration {

/// Column names of envelope.csv (docs/design.md, "Data contracts").
namespace envelope_columns {
inline constexpr const char* theta_deg = "theta_deg";
inline constexpr const char* dp = "dp_Pa";
inline constexpr const char* dq = "dq_Pa";
inline constexpr const char* de = "de";
inline constexpr const char* dgamma = "dgamma";
}  // namespace envelope_columns

struct EnvelopePoint {
  double theta_rad = 0.0;
  Eigen::Vector2d dsigma = Eigen::Vector2d::Zero();  ///< (dp, dq) [Pa]
  Eigen::Vector2d deps = Eigen::Vector2d::Zero();    ///< (de, dgamma) [1]
};

struct Envelope {
  std::vector<EnvelopePoint> points;
  /// The stress state of the probes, when known (p, q compression-positive [Pa]).
  std::optional<double> p_Pa, q_Pa;

  std::size_t size() const { return points.size(); }
  /// Root-mean-square |dsigma| and |deps|: the scales the fits normalize by.
  double stress_scale() const;
  double strain_scale() const;

  /// Checks what every fit needs: at least `min_directions` probes, finite values, non-zero
  /// stress increments, directions spread over more than a half-plane (both tensorial zones
  /// are sampled). Throws InputError naming `where` (a file) and the problem.
  void validate(const std::string& where, std::size_t min_directions = 8) const;

  /// Reads envelope.csv (columns theta_deg, dp_Pa, dq_Pa, de, dgamma; other columns are
  /// ignored). Throws InputError naming the file and the missing column. The probe state
  /// (p_Pa, q_Pa) is taken from the file's provenance line when its configuration has
  /// numeric keys "p" and "q" (the options of `probe` and `drive ... probe`), at the top
  /// level or one table down.
  static Envelope read_csv(const std::filesystem::path& path);
};

}  // namespace soilprobe::calibration

// The files every experiment writes, whoever runs it: the DEM subcommands (biaxial, probe,
// stairs, yield), `soilprobe drive` (the point driver on a law) and `soilprobe fem`
// (docs/design.md). Column names and JSON keys live here ONLY: writers build their
// tables with the *_table() functions and fill them through the row structs; readers look
// columns up by these names (CsvTable::column). Nobody retypes a column name.
//
// All quantities are the compression-positive soil-mechanics measures of conventions.hpp,
// units in the names (`_Pa`; strains are dimensionless):
//   sigma_a = -sigma_yy, sigma_l = -sigma_xx, p = (sigma_a + sigma_l)/2,
//   q = (sigma_a - sigma_l)/2, e = -(eps_xx + eps_yy), gamma = eps_xx - eps_yy,
//   axial_strain = -eps_yy, lateral_strain = -eps_xx (so e = axial_strain + lateral_strain).
// Strains of a test are measured from the start of its loading stage (for biaxial: from the
// isotropic state at p = sigma_l), like a laboratory test.
//
// A writer may append extra columns after the schema's (e.g. the DEM's kinetic energy);
// readers must therefore find columns by name, never by position.
#pragma once

#include <string>
#include <vector>

#include "common/result_files.hpp"

namespace soilprobe::schema {

// ---------------------------------------------------------------------------------------
// File names inside --out DIR
// ---------------------------------------------------------------------------------------
inline constexpr const char* kBiaxialCsv = "biaxial.csv";
inline constexpr const char* kSummaryJson = "summary.json";
inline constexpr const char* kEnvelopeCsv = "envelope.csv";
inline constexpr const char* kStairsCsv = "stairs.csv";          ///< Delta_eps per step size
inline constexpr const char* kStairPathsCsv = "stair_paths.csv"; ///< the (e, gamma) paths
inline constexpr const char* kYieldCsv = "yield.csv";            ///< the reload curves
inline constexpr const char* kYieldPointsCsv = "yield_points.csv";

// ---------------------------------------------------------------------------------------
// Column names
// ---------------------------------------------------------------------------------------
namespace col {
inline constexpr const char* axial_strain = "axial_strain";      ///< -eps_yy [1]
inline constexpr const char* lateral_strain = "lateral_strain";  ///< -eps_xx [1]
inline constexpr const char* sigma_a = "sigma_a_Pa";             ///< -sigma_yy [Pa]
inline constexpr const char* sigma_l = "sigma_l_Pa";             ///< -sigma_xx [Pa]
inline constexpr const char* p = "p_Pa";
inline constexpr const char* q = "q_Pa";
inline constexpr const char* q_over_p = "q_over_p";
inline constexpr const char* e = "e";                            ///< volumetric, compaction +
inline constexpr const char* gamma = "gamma";
inline constexpr const char* void_ratio = "void_ratio";
inline constexpr const char* theta_deg = "theta_deg";
inline constexpr const char* dp = "dp_Pa";
inline constexpr const char* dq = "dq_Pa";
inline constexpr const char* de = "de";
inline constexpr const char* dgamma = "dgamma";
inline constexpr const char* step = "step_Pa";                   ///< stair step Delta_sigma
inline constexpr const char* step_over_p0 = "step_over_p0";
inline constexpr const char* stairs = "stairs";                  ///< number of stairs
inline constexpr const char* delta_eps = "delta_eps";            ///< max_e |gamma - gamma0|
inline constexpr const char* reload = "reload_Pa";               ///< stress distance reloaded
inline constexpr const char* found = "found";                    ///< 1 if a yield point was seen
inline constexpr const char* reached = "reached_Pa";  ///< how far a reload got (< its length: the law failed)
}  // namespace col

// ---------------------------------------------------------------------------------------
// summary.json keys
// ---------------------------------------------------------------------------------------
namespace key {
// biaxial
inline constexpr const char* friction_angle_deg = "friction_angle_deg";
inline constexpr const char* dilatancy_angle_deg = "dilatancy_angle_deg";
inline constexpr const char* poisson_initial = "poisson_initial";  ///< -d lateral / d axial
inline constexpr const char* poisson_initial_plane_strain = "poisson_initial_plane_strain";
inline constexpr const char* young_initial_Pa = "young_initial_Pa";  ///< d sigma_a / d axial
inline constexpr const char* peak_q_over_p = "peak_q_over_p";
inline constexpr const char* peak_p_Pa = "peak_p_Pa";
inline constexpr const char* peak_q_Pa = "peak_q_Pa";
inline constexpr const char* axial_strain_at_peak = "axial_strain_at_peak";
inline constexpr const char* lateral_Pa = "lateral_Pa";
// stairs
inline constexpr const char* delta_eps_intercept = "delta_eps_intercept";  ///< fit at step 0
inline constexpr const char* delta_eps_slope_per_Pa = "delta_eps_slope_per_Pa";
// every summary: what ran
inline constexpr const char* program = "program";    ///< "biaxial", "probe", "stairs", "yield"
inline constexpr const char* material = "material";  ///< law name (driver, fem) or "dem"
}  // namespace key

// ---------------------------------------------------------------------------------------
// biaxial.csv: one row per recorded state of a biaxial test
// ---------------------------------------------------------------------------------------
struct BiaxialRow {
  double axial_strain = 0, lateral_strain = 0;
  double sigma_a_Pa = 0, sigma_l_Pa = 0;
  double void_ratio = 0;  ///< NaN is not allowed; a law without a void ratio reports the
                          ///< initial one updated by the volumetric strain
  double p_Pa() const { return 0.5 * (sigma_a_Pa + sigma_l_Pa); }
  double q_Pa() const { return 0.5 * (sigma_a_Pa - sigma_l_Pa); }
  double e() const { return axial_strain + lateral_strain; }
  double gamma() const { return axial_strain - lateral_strain; }
  std::vector<double> values() const;  ///< in the order of biaxial_columns()
};
/// axial_strain, lateral_strain, sigma_a_Pa, sigma_l_Pa, p_Pa, q_Pa, q_over_p, e, gamma,
/// void_ratio.
std::vector<std::string> biaxial_columns();
CsvTable biaxial_table();
/// Reads row r of any table holding at least the biaxial columns (by name).
BiaxialRow biaxial_row(const CsvTable& table, std::size_t r);
/// Throws InputError naming `where` and the first missing column.
void require_columns(const CsvTable& table, const std::vector<std::string>& columns,
                     const std::string& where);
/// Throws InputError "WHERE: row R (of the data rows), column 'C': expected EXPECTED, got V"
/// unless every value of `columns` (which must exist: require_columns) is finite and in
/// [min, max]. The readers of result tables call it on the columns they use, so that a NaN
/// or a strain in percent is named where it is, not met later as a failed fit.
void require_values(const CsvTable& table, const std::vector<std::string>& columns,
                    const std::string& where, double min = -1e300, double max = 1e300,
                    const std::string& expected = "");

// ---------------------------------------------------------------------------------------
// envelope.csv: one row per probe direction (strain response to a stress probe)
// ---------------------------------------------------------------------------------------
struct EnvelopeRow {
  double theta_deg = 0, dp_Pa = 0, dq_Pa = 0, de = 0, dgamma = 0;
  std::vector<double> values() const;
};
/// theta_deg, dp_Pa, dq_Pa, de, dgamma.
std::vector<std::string> envelope_columns();
CsvTable envelope_table();

// ---------------------------------------------------------------------------------------
// stairs.csv (one row per step size) and stair_paths.csv (the paths themselves)
// ---------------------------------------------------------------------------------------
struct StairsRow {
  double step_Pa = 0, step_over_p0 = 0, stairs = 0, delta_eps = 0;
  std::vector<double> values() const;
};
/// step_Pa, step_over_p0, stairs, delta_eps.
std::vector<std::string> stairs_columns();
CsvTable stairs_table();

/// One point of a stair path (step_Pa > 0) or of the proportional reference (step_Pa = 0).
struct StairPathRow {
  double step_Pa = 0, p_Pa = 0, q_Pa = 0, e = 0, gamma = 0;
  std::vector<double> values() const;
};
/// step_Pa, p_Pa, q_Pa, e, gamma.
std::vector<std::string> stair_path_columns();
CsvTable stair_path_table();

// ---------------------------------------------------------------------------------------
// yield.csv (reload curves) and yield_points.csv (one row per reload direction)
// ---------------------------------------------------------------------------------------
/// A point on the reload curve of direction theta; de, dgamma from the unloaded state.
struct YieldRow {
  double theta_deg = 0, reload_Pa = 0, p_Pa = 0, q_Pa = 0, de = 0, dgamma = 0;
  std::vector<double> values() const;
};
/// theta_deg, reload_Pa, p_Pa, q_Pa, de, dgamma.
std::vector<std::string> yield_columns();
CsvTable yield_table();

struct YieldPointRow {
  double theta_deg = 0, reload_Pa = 0, p_Pa = 0, q_Pa = 0, found = 0, reached_Pa = 0;
  std::vector<double> values() const;
};
/// theta_deg, reload_Pa, p_Pa, q_Pa, found, reached_Pa. Without a yield point (found = 0),
/// reload_Pa, p_Pa and q_Pa are 0.
std::vector<std::string> yield_point_columns();
CsvTable yield_point_table();

}  // namespace soilprobe::schema

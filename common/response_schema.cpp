#include "common/response_schema.hpp"

#include <cmath>

#include "common/error.hpp"
#include "common/text.hpp"

namespace soilprobe::schema {

std::vector<double> BiaxialRow::values() const {
  const double p = p_Pa();
  return {axial_strain, lateral_strain, sigma_a_Pa, sigma_l_Pa, p, q_Pa(),
          p != 0 ? q_Pa() / p : 0.0, e(), gamma(), void_ratio};
}

std::vector<std::string> biaxial_columns() {
  return {col::axial_strain, col::lateral_strain, col::sigma_a, col::sigma_l, col::p,
          col::q, col::q_over_p, col::e, col::gamma, col::void_ratio};
}
CsvTable biaxial_table() { return CsvTable(biaxial_columns()); }

void require_columns(const CsvTable& table, const std::vector<std::string>& columns,
                     const std::string& where) {
  for (const auto& c : columns) {
    bool present = false;
    for (const auto& have : table.columns()) present = present || have == c;
    if (!present) throw InputError(where + ": missing column '" + c + "'");
  }
}

void require_values(const CsvTable& table, const std::vector<std::string>& columns,
                    const std::string& where, double min, double max, const std::string& expected) {
  require_columns(table, columns, where);
  std::string want = expected;
  if (want.empty()) {
    want = "a finite number";
    if (min > -1e300 || max < 1e300) want += " in [" + exact_number(min) + ", " + exact_number(max) + "]";
  }
  for (const auto& c : columns) {
    const std::size_t k = table.column_index(c);
    for (std::size_t r = 0; r < table.rows(); ++r) {
      const double v = table.at(r, k);
      if (!std::isfinite(v) || v < min || v > max)
        throw InputError(where + ": row " + std::to_string(r + 1) + ", column '" + c + "': expected " + want +
                         ", got " + exact_number(v));
    }
  }
}

BiaxialRow biaxial_row(const CsvTable& t, std::size_t r) {
  BiaxialRow row;
  row.axial_strain = t.at(r, t.column_index(col::axial_strain));
  row.lateral_strain = t.at(r, t.column_index(col::lateral_strain));
  row.sigma_a_Pa = t.at(r, t.column_index(col::sigma_a));
  row.sigma_l_Pa = t.at(r, t.column_index(col::sigma_l));
  row.void_ratio = t.at(r, t.column_index(col::void_ratio));
  return row;
}

std::vector<double> EnvelopeRow::values() const { return {theta_deg, dp_Pa, dq_Pa, de, dgamma}; }
std::vector<std::string> envelope_columns() {
  return {col::theta_deg, col::dp, col::dq, col::de, col::dgamma};
}
CsvTable envelope_table() { return CsvTable(envelope_columns()); }

std::vector<double> StairsRow::values() const { return {step_Pa, step_over_p0, stairs, delta_eps}; }
std::vector<std::string> stairs_columns() {
  return {col::step, col::step_over_p0, col::stairs, col::delta_eps};
}
CsvTable stairs_table() { return CsvTable(stairs_columns()); }

std::vector<double> StairPathRow::values() const { return {step_Pa, p_Pa, q_Pa, e, gamma}; }
std::vector<std::string> stair_path_columns() {
  return {col::step, col::p, col::q, col::e, col::gamma};
}
CsvTable stair_path_table() { return CsvTable(stair_path_columns()); }

std::vector<double> YieldRow::values() const {
  return {theta_deg, reload_Pa, p_Pa, q_Pa, de, dgamma};
}
std::vector<std::string> yield_columns() {
  return {col::theta_deg, col::reload, col::p, col::q, col::de, col::dgamma};
}
CsvTable yield_table() { return CsvTable(yield_columns()); }

std::vector<double> YieldPointRow::values() const {
  return {theta_deg, reload_Pa, p_Pa, q_Pa, found, reached_Pa};
}
std::vector<std::string> yield_point_columns() {
  return {col::theta_deg, col::reload, col::p, col::q, col::found, col::reached};
}
CsvTable yield_point_table() { return CsvTable(yield_point_columns()); }

}  // namespace soilprobe::schema

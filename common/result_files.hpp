// Result files with provenance, written atomically (docs/design.md, "Data contracts").
//
//  * CSV: leading comment lines "# provenance: {json}" then a header row whose column
//    names carry units (p_Pa, gamma), then rows. Read with pandas.read_csv(comment='#')
//    or numpy.loadtxt(delimiter=',', skiprows=...).
//  * JSON: an object with a "provenance" member beside the payload.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/provenance.hpp"

namespace soilprobe {

/// A numeric table with named columns, built row by row.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return data_.size() / columns_.size(); }
  /// Appends a row; throws std::invalid_argument if its size is not the column count.
  void add_row(const std::vector<double>& row);
  double at(std::size_t row, std::size_t col) const { return data_[row * columns_.size() + col]; }
  /// Index of a column by name; throws std::out_of_range naming it.
  std::size_t column_index(const std::string& name) const;
  std::vector<double> column(const std::string& name) const;

  /// CSV text with full (round-trip) precision; provenance as a leading comment line.
  std::string to_string(const Provenance* provenance = nullptr) const;
  void write(const std::filesystem::path& path, const Provenance& provenance) const;

  /// Reads a CSV written by soilprobe (or any numeric CSV with a header row; lines
  /// starting with '#' are skipped). Throws InputError naming the file and line.
  static CsvTable read(const std::filesystem::path& path);

 private:
  std::vector<std::string> columns_;
  std::vector<double> data_;
};

/// Writes {"provenance": ..., <payload members>} atomically, pretty-printed.
void write_json_result(const std::filesystem::path& path, nlohmann::json payload,
                       const Provenance& provenance);

/// Parses a JSON file; throws InputError naming the file and the parse error.
nlohmann::json read_json_file(const std::filesystem::path& path);

}  // namespace soilprobe

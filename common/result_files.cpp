#include "common/result_files.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/text.hpp"

namespace soilprobe {

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvTable: no columns");
}

void CsvTable::add_row(const std::vector<double>& row) {
  if (row.size() != columns_.size()) {
    throw std::invalid_argument("CsvTable: row of " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  }
  data_.insert(data_.end(), row.begin(), row.end());
}

std::size_t CsvTable::column_index(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  throw std::out_of_range("no column '" + name + "'");
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const std::size_t c = column_index(name);
  std::vector<double> v(rows());
  for (std::size_t r = 0; r < rows(); ++r) v[r] = at(r, c);
  return v;
}

std::string CsvTable::to_string(const Provenance* provenance) const {
  std::string out;
  if (provenance) out += "# provenance: " + provenance->to_json().dump() + "\n";
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) out += ',';
    out += columns_[i];
  }
  out += '\n';
  char buf[32];
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      if (c) out += ',';
      // Shortest representation that round-trips exactly.
      auto res = std::to_chars(buf, buf + sizeof buf, at(r, c));
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
  return out;
}

void CsvTable::write(const std::filesystem::path& path, const Provenance& provenance) const {
  write_file_atomic(path, to_string(&provenance));
}

namespace {

// A line without its line ending: a file written on Windows ends its lines in "\r\n".
std::string without_cr(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineno;
    line = without_cr(line);
    if (line.empty() || line[0] == '#') continue;
    header = split_commas(line);
    break;
  }
  if (header.empty()) throw InputError(path.string() + ": no header row");
  CsvTable t(header);
  std::vector<double> row;
  std::size_t data_row = 0;
  while (std::getline(in, line)) {
    ++lineno;
    line = without_cr(line);
    if (line.empty() || line[0] == '#') continue;
    ++data_row;
    const std::string where = path.string() + ":" + std::to_string(lineno) + ": row " + std::to_string(data_row);
    // (Every field, an empty one too: "1,,2" is a missing value, not two values.)
    const std::vector<std::string> fields = split_commas(line);
    if (fields.size() != header.size()) {
      throw InputError(where + ": expected " + std::to_string(header.size()) + " values, got " +
                       std::to_string(fields.size()));
    }
    row.resize(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      // The whole field, blanks around it allowed (nan and inf are read: soilprobe writes
      // them where a result is undefined).
      if (!parse_whole_number(fields[c], row[c]))
        throw InputError(where + ", column '" + header[c] + "': expected a number, got '" + fields[c] + "'");
    }
    t.add_row(row);
  }
  return t;
}

void write_json_result(const std::filesystem::path& path, nlohmann::json payload,
                       const Provenance& provenance) {
  nlohmann::json j = nlohmann::json::object();
  j["provenance"] = provenance.to_json();
  for (auto& [k, v] : payload.items()) j[k] = v;
  write_file_atomic(path, j.dump(2) + "\n");
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

}  // namespace soilprobe

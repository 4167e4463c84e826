// Small text helpers shared by the readers of user input (command-line lists, CSV fields,
// PROPS lists, messages), so that every reader splits, trims and reads numbers alike.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace soilprobe {

/// `text` without the blanks (spaces, tabs) around it.
inline std::string trim_blanks(std::string_view text) {
  const auto b = text.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  return std::string(text.substr(b, text.find_last_not_of(" \t") - b + 1));
}

/// The fields of `text` between its commas, every one of them: "a,,b" and "a," give an
/// empty field (std::getline would drop a trailing one), "" gives one empty field.
inline std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

/// Reads the whole of `text` (blanks around it allowed) as a number into `v`: false if any
/// of it is not part of the number (strtod alone reads "1e8x" as 1e8), or it is hexadecimal
/// ("0x10"). nan and inf read;
/// a caller that wants a finite value checks it.
inline bool parse_whole_number(std::string_view text, double& v) {
  const std::string t = trim_blanks(text);
  if (t.empty()) return false;
  // (strtod also reads hexadecimal, "0x10" as 16: no soilprobe input is written so.)
  if (t.find_first_of("xX") != std::string::npos) return false;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

/// `v` with six significant digits, for messages about computed values: "1e-09",
/// "-2.4e+66", "0.523599" (std::to_string's six fixed decimals turn 1e-9 into "0.000000").
/// A NaN or an infinity reads "(not finite)": a message never prints "nan", and one about a
/// state that can be non-finite should say so in words before it gets here.
inline std::string message_number(double v) {
  if (!std::isfinite(v)) return "(not finite)";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// `v` with the 17 significant digits that give it back exactly, for messages.
inline std::string exact_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace soilprobe

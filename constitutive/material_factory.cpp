// make_material(): the one place where the command-line spelling of a material
// (`--material M --props P`, docs/command-line.md) becomes a Material object.
//
//   M = elastic | elastic-p | ep2z | drucker-prager | wu-bauer | von-wolffersdorff
//       -> find_material(M).make(parse_props(info, P))          (material_registry.cpp)
//   M = umat:LIB.so:CMNAME[:NSTATV]
//       -> make_external_umat(LIB.so, CMNAME, PROPS, NSTATV)      (external_umat.cpp)
//
// For an external UMAT, P is
//   * a comma-separated list of PROPS values "v1,v2,...", in the UMAT's order;
//   * a params.json written by `calibrate`: the model whose "cmname" equals CMNAME
//     (case-insensitive; or whose key equals CMNAME), its "props" array and, if present,
//     its "nstatv";
//   * "name=value,..." pairs when CMNAME is one of soilprobe's own (SP_ELASTIC, SP_EP2Z...):
//     the built-in law's names and defaults apply;
//   * empty, for soilprobe's own CMNAMEs only: the built-in law's defaults.
// NSTATV (the number of state variables the UMAT needs) is the optional last field of M;
// without it, soilprobe's own CMNAMEs use their law's count and any other UMAT gets the
// params.json "nstatv", else 0.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "common/error.hpp"
#include "common/result_files.hpp"
#include "common/text.hpp"
#include "constitutive/external_umat.hpp"
#include "constitutive/material_registry.hpp"

namespace soilprobe::constitutive {

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// "v1,v2,..." -> doubles; an unparsable or non-finite entry names its position.
std::vector<double> parse_value_list(const std::string& text, const std::string& material) {
  std::vector<double> v;
  std::size_t start = 0;
  int index = 1;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = trim_blanks(text.substr(start, comma == std::string::npos ? std::string::npos
                                                                              : comma - start));
    std::size_t used = 0;
    double x = 0;
    bool good = !item.empty();
    if (good) {
      try {
        x = std::stod(item, &used);
      } catch (const std::exception&) {
        good = false;
      }
    }
    if (!good || used != item.size() || !std::isfinite(x)) {
      throw InputError(describe_bad_value("--props for " + material,
                                          "PROPS(" + std::to_string(index) + ")",
                                          "a finite number in a comma-separated list v1,v2,...",
                                          "'" + item + "'"));
    }
    v.push_back(x);
    ++index;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return v;
}

bool looks_like_file(const std::string& text) {
  if (text.size() >= 5 && text.compare(text.size() - 5, 5, ".json") == 0) return true;
  std::error_code ec;
  return text.find('=') == std::string::npos && text.find(',') == std::string::npos &&
         std::filesystem::is_regular_file(text, ec);
}

constexpr int kMaxNstatv = 100000;

[[noreturn]] void bad_nstatv(const std::string& spelling, const std::string& text) {
  throw InputError(describe_bad_value("--material " + spelling, "NSTATV",
                                      "an integer in [0, " + std::to_string(kMaxNstatv) + "]",
                                      "'" + text + "'"));
}

// The NSTATV field, strictly: decimal digits only, no sign, at most kMaxNstatv (std::stoi
// would throw out_of_range, not an InputError, for "99999999999").
int parse_nstatv(const std::string& spelling, const std::string& text) {
  if (!all_digits(text) || text.size() > 6) bad_nstatv(spelling, text);
  const int n = std::stoi(text);
  if (n > kMaxNstatv) bad_nstatv(spelling, text);
  return n;
}

// A path that names a shared library by its suffix (LIB.so, libm.so.6, LIB.dylib, LIB.dll)
// or is a file.
bool looks_like_library(const std::string& path) {
  auto ends_with = [&](const std::string& suffix) {
    return path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".so") || ends_with(".dylib") || ends_with(".dll")) return true;
  const std::size_t so = path.rfind(".so.");
  if (so != std::string::npos && so > 0 &&
      path.find_first_not_of("0123456789.", so + 4) == std::string::npos && path.back() != '.')
    return true;
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::unique_ptr<Material> make_umat_material(const std::string& spelling,
                                             const std::string& props_text) {
  // umat:LIB.so:CMNAME[:NSTATV]; the library path may itself contain ':' only if
  // CMNAME (and NSTATV) follow it, so split from the right.
  std::string rest = spelling.substr(5);
  int given_nstatv = -1;  // the spelling's NSTATV, if it has one
  std::size_t last = rest.rfind(':');
  if (last == std::string::npos)
    throw InputError(describe_bad_value("--material", "umat", "umat:LIB.so:CMNAME[:NSTATV]",
                                        "'" + spelling + "'"));
  // Which last field is an NSTATV: one that starts with a digit or a sign (a CMNAME starts
  // with a letter), so that ":-1" or ":1e3" is refused as an NSTATV instead of becoming a
  // CMNAME "-1" of a library "LIB.so:SP_DP"; and one that follows LIB.so:CMNAME, where LIB.so
  // is a library and LIB.so:CMNAME not a file, so that ":abc" is refused the same way.
  const std::string tail = rest.substr(last + 1);
  const std::string head = rest.substr(0, last);
  const std::size_t head_colon = head.rfind(':');
  const bool numeric_tail = !tail.empty() && (std::isdigit(static_cast<unsigned char>(tail[0])) ||
                                              tail[0] == '-' || tail[0] == '+');
  const bool after_cmname = head_colon != std::string::npos && head_colon + 1 < head.size() &&
                            looks_like_library(head.substr(0, head_colon)) && !looks_like_library(head);
  if (numeric_tail || after_cmname) {
    given_nstatv = parse_nstatv(spelling, tail);
    rest = head;
    last = head_colon;
    if (last == std::string::npos)
      throw InputError(describe_bad_value("--material", "umat", "umat:LIB.so:CMNAME[:NSTATV]",
                                          "'" + spelling + "'"));
  }
  const std::string library = rest.substr(0, last);
  const std::string cmname = rest.substr(last + 1);
  if (library.empty() || cmname.empty() || cmname.size() > 80)
    throw InputError(describe_bad_value("--material", "umat",
                                        "umat:LIB.so:CMNAME[:NSTATV] with a library path and a "
                                        "CMNAME of 1 to 80 characters",
                                        "'" + spelling + "'"));

  const MaterialInfo* builtin = find_material_by_cmname(cmname);
  std::vector<double> props;
  int nstatv = -1;
  const std::string text = trim_blanks(props_text);
  if (text.empty()) {
    if (!builtin)
      throw InputError("--props: the external UMAT " + cmname + " in " + library +
                       " needs its PROPS: --props v1,v2,... or a params.json");
    props = parse_props(*builtin, "");
  } else if (looks_like_file(text)) {
    const nlohmann::json j = read_json_file(text);
    if (!j.contains("models") || !j["models"].is_object())
      throw InputError(text + ": no \"models\" object (expected a params.json from calibrate)");
    const nlohmann::json* model = nullptr;
    for (const auto& [key, m] : j["models"].items()) {
      const bool match = upper(key) == upper(cmname) ||
                         (m.contains("cmname") && m["cmname"].is_string() &&
                          upper(m["cmname"].get<std::string>()) == upper(cmname));
      if (match) model = &m;
    }
    if (!model)
      throw InputError(text + ": no model with \"cmname\": \"" + cmname + "\" under \"models\"");
    if (!model->contains("props") || !(*model)["props"].is_array())
      throw InputError(text + ": model " + cmname + " has no \"props\" array");
    for (const auto& x : (*model)["props"]) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw InputError(text + ": model " + cmname + ": \"props\" must hold finite numbers");
      props.push_back(x.get<double>());
    }
    if (model->contains("nstatv") && (*model)["nstatv"].is_number_integer())
      nstatv = (*model)["nstatv"].get<int>();
  } else if (text.find('=') != std::string::npos) {
    if (!builtin)
      throw InputError(describe_bad_value("--props for " + spelling, "name=value",
                                          "plain values v1,v2,... (names are known only for "
                                          "soilprobe's own CMNAMEs SP_*)",
                                          "'" + text + "'"));
    props = parse_props(*builtin, text);
  } else {
    props = parse_value_list(text, spelling);
  }

  if (given_nstatv >= 0) {
    nstatv = given_nstatv;
  } else if (nstatv < 0) {
    nstatv = 0;
    if (builtin) {
      try {
        nstatv = static_cast<int>(builtin->make(props)->state_names().size());
      } catch (const InputError&) {
        // Out-of-range PROPS: the UMAT itself will say so at its first call.
      }
    }
  }
  if (nstatv < 0 || nstatv > kMaxNstatv)
    throw InputError(describe_bad_value("--material " + spelling, "NSTATV",
                                        "in [0, " + std::to_string(kMaxNstatv) + "]",
                                        std::to_string(nstatv)));
  return make_external_umat(library, cmname, std::move(props), nstatv);
}

}  // namespace

std::unique_ptr<Material> make_material(const std::string& material,
                                        const std::string& props_text) {
  const std::string m = trim_blanks(material);
  if (m.rfind("umat:", 0) == 0) return make_umat_material(m, props_text);
  const MaterialInfo& info = find_material(m);
  return info.make(parse_props(info, props_text));
}

}  // namespace soilprobe::constitutive

// The table of built-in laws and the `--props` parser (material_registry.hpp).
// make_material() lives in material_factory.cpp.
#include "constitutive/material_registry.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.hpp"
#include "common/text.hpp"
#include "constitutive/drucker_prager.hpp"
#include "constitutive/elastic.hpp"
#include "constitutive/ep2z.hpp"
#include "constitutive/law_support.hpp"
#include "constitutive/von_wolffersdorff.hpp"
#include "constitutive/wu_bauer.hpp"

namespace soilprobe::constitutive {

namespace {

template <class Law>
MaterialInfo entry(std::string name, std::string cmname, std::string description) {
  return {std::move(name), std::move(cmname), std::move(description), Law::specs(),
          [](const std::vector<double>& props) -> std::unique_ptr<Material> {
            return std::make_unique<Law>(props);
          }};
}

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string known_parameters(const MaterialInfo& info) {
  std::string names;
  for (const auto& p : info.parameters) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

std::size_t parameter_index(const MaterialInfo& info, const std::string& name,
                            const std::string& where) {
  for (std::size_t i = 0; i < info.parameters.size(); ++i)
    if (info.parameters[i].name == name) return i;
  throw InputError(describe_bad_value(where, name,
                                      "a parameter of material '" + info.name + "' (" +
                                          known_parameters(info) + ")",
                                      "an unknown name"));
}

void check_value(const MaterialInfo& info, std::size_t i, double v, const std::string& where) {
  const ParameterSpec& s = info.parameters[i];
  if (!std::isfinite(v) || v < s.min || v > s.max) {
    throw InputError(describe_bad_value(where, s.name,
                                        describe_range(s) + " for material '" + info.name + "'",
                                        message_number(v) + " " + s.unit));
  }
}

double parse_number(const std::string& text, const std::string& where, const std::string& key) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || trim(text.substr(used)) != "")
    throw InputError(describe_bad_value(where, key, "a number", "'" + text + "'"));
  return v;
}

std::vector<double> props_from_pairs(const MaterialInfo& info, const std::string& text) {
  const std::string where = "--props";
  std::vector<double> props = default_props(info.parameters);
  std::stringstream ss(text);
  std::string pair;
  while (std::getline(ss, pair, ',')) {
    const std::string item = trim(pair);
    const auto eq = item.find('=');
    if (eq == std::string::npos || trim(item.substr(0, eq)).empty())
      throw InputError(where + ": '" + item + "': expected name=value (names of material '" +
                       info.name + "': " + known_parameters(info) + ")");
    const std::string name = trim(item.substr(0, eq));
    const std::size_t i = parameter_index(info, name, where);
    const double v = parse_number(trim(item.substr(eq + 1)), where, name);
    check_value(info, i, v, where);
    props[i] = v;
  }
  return props;
}

std::vector<double> props_from_params_json(const MaterialInfo& info, const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError("--props '" + path +
                     "': cannot open the file (expected name=value pairs or a params.json)");
  nlohmann::json doc;
  try {
    in >> doc;
  } catch (const std::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("models") || !doc["models"].is_object())
    throw InputError(describe_bad_value(path, "models", "an object of calibrated models",
                                        "no such object"));
  const nlohmann::json& models = doc["models"];
  const nlohmann::json* model = nullptr;
  std::string key = info.name;
  if (models.contains(info.name)) {
    model = &models[info.name];
  } else {
    for (auto it = models.begin(); it != models.end(); ++it)
      if (it->is_object() && it->value("material", std::string()) == info.name) {
        model = &it.value();
        key = it.key();
        break;
      }
  }
  if (!model) {
    std::string have;
    for (auto it = models.begin(); it != models.end(); ++it)
      have += (have.empty() ? "" : ", ") + it.key();
    throw InputError(describe_bad_value(path, "models." + info.name,
                                        "a calibrated model of material '" + info.name + "'",
                                        "only [" + have + "]"));
  }
  const std::string where = path + ": models." + key;
  std::vector<double> props = default_props(info.parameters);
  if (model->contains("parameters") && (*model)["parameters"].is_array()) {
    for (const auto& p : (*model)["parameters"]) {
      if (!p.is_object() || !p.contains("name") || !p["name"].is_string() ||
          !p.contains("value") || !p["value"].is_number())
        throw InputError(describe_bad_value(where, "parameters[]",
                                            "objects with a string 'name' and a number 'value'",
                                            p.dump()));
      const std::string name = p["name"].get<std::string>();
      const std::size_t i = parameter_index(info, name, where + ".parameters");
      const double v = p["value"].get<double>();
      check_value(info, i, v, where + ".parameters");
      props[i] = v;
    }
    return props;
  }
  if (model->contains("props") && (*model)["props"].is_array()) {
    const auto& arr = (*model)["props"];
    if (arr.size() != info.parameters.size())
      throw InputError(describe_bad_value(
          where, "props", std::to_string(info.parameters.size()) + " values (" +
                              known_parameters(info) + ")",
          std::to_string(arr.size()) + " values"));
    for (std::size_t i = 0; i < arr.size(); ++i) {
      if (!arr[i].is_number())
        throw InputError(describe_bad_value(where, "props[" + std::to_string(i) + "]",
                                            "a number", arr[i].dump()));
      check_value(info, i, arr[i].get<double>(), where + ".props");
      props[i] = arr[i].get<double>();
    }
    return props;
  }
  throw InputError(describe_bad_value(where, "parameters", "an array of {name, value} (or props)",
                                      "neither"));
}

}  // namespace

const std::vector<MaterialInfo>& builtin_materials() {
  static const std::vector<MaterialInfo> table = {
      entry<LinearElastic>("elastic", "SP_ELASTIC", "isotropic linear elasticity"),
      entry<PressureDependentElastic>("elastic-p", "SP_ELASTIC_P",
                                      "hypoelasticity with E = E_ref (p/p_ref)^n"),
      entry<DruckerPrager>("drucker-prager", "SP_DP",
                           "non-associated Drucker-Prager plasticity, linear hardening"),
      entry<Ep2z>("ep2z", "SP_EP2Z", "the paper's elasto-plastic law with two tensorial zones"),
      entry<WuBauer>("wu-bauer", "SP_WU", "Kolymbas / Wu-Bauer four-constant hypoplasticity"),
      entry<VonWolffersdorff>("von-wolffersdorff", "SP_VW",
                              "von Wolffersdorff hypoplasticity with void ratio"),
  };
  return table;
}

const MaterialInfo& find_material(const std::string& name) {
  for (const auto& m : builtin_materials())
    if (m.name == name) return m;
  std::string known;
  for (const auto& m : builtin_materials()) known += (known.empty() ? "" : " | ") + m.name;
  throw InputError(describe_bad_value("--material", name, known + " | umat:LIB.so:CMNAME",
                                      "an unknown material"));
}

const MaterialInfo* find_material_by_cmname(const std::string& cmname) {
  const std::string cm = upper(trim(cmname));
  // Longest prefix wins: SP_ELASTIC_P must not be taken for SP_ELASTIC.
  const MaterialInfo* best = nullptr;
  for (const auto& m : builtin_materials())
    if (cm.compare(0, m.cmname_prefix.size(), m.cmname_prefix) == 0 &&
        (!best || m.cmname_prefix.size() > best->cmname_prefix.size()))
      best = &m;
  return best;
}

std::vector<double> parse_props(const MaterialInfo& info, const std::string& props_text) {
  const std::string text = trim(props_text);
  if (text.empty()) return default_props(info.parameters);
  if (text.find('=') != std::string::npos) return props_from_pairs(info, text);
  return props_from_params_json(info, text);
}

}  // namespace soilprobe::constitutive

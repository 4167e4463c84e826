// Materials by name, as the command line spells them everywhere a law is used
// (`drive`, `calibrate`, `fem`; docs/command-line.md):
//   --material elastic | elastic-p | ep2z | drucker-prager | wu-bauer | von-wolffersdorff
//            | umat:LIB.so:CMNAME
//   --props    name=value,name=value,...   or   a params.json written by `calibrate`
// Unspecified parameters take their defaults; unknown names and values outside a
// parameter's range are InputErrors naming the parameter, its unit and range.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

/// A built-in law: its name, the CMNAME prefix the UMAT entry point dispatches on, its
/// PROPS layout and a factory from a full PROPS array.
struct MaterialInfo {
  std::string name;          ///< "ep2z"
  std::string cmname_prefix; ///< "SP_EP2Z"
  std::string description;
  std::vector<ParameterSpec> parameters;
  std::function<std::unique_ptr<Material>(const std::vector<double>& props)> make;
};

/// Every built-in law, in a fixed order.
const std::vector<MaterialInfo>& builtin_materials();
/// The built-in law of a name; throws InputError listing the known names.
const MaterialInfo& find_material(const std::string& name);
/// The built-in law whose CMNAME prefix starts `cmname` (case-insensitive), or nullptr.
const MaterialInfo* find_material_by_cmname(const std::string& cmname);

/// A full PROPS array for `info` from `--props` text: empty (all defaults),
/// "name=value,..." pairs, or the path of a params.json written by `calibrate`.
/// Validates names and ranges; throws InputError naming the culprit.
std::vector<double> parse_props(const MaterialInfo& info, const std::string& props_text);

/// A material from the command-line spelling of `--material` and `--props`. The
/// `umat:LIB.so:CMNAME` form loads an external UMAT (external_umat.hpp), whose PROPS are
/// given as a comma-separated list of values or a params.json.
std::unique_ptr<Material> make_material(const std::string& material, const std::string& props_text);

}  // namespace soilprobe::constitutive

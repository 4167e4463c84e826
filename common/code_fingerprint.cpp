#include "common/code_fingerprint.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace soilprobe {

const std::vector<CodeModule>& code_modules() {
  static const std::vector<CodeModule> modules{
#include "code_fingerprint.inc"
  };
  return modules;
}

std::string code_fingerprint(std::string_view module) {
  const auto& all = code_modules();
  const auto it = std::find_if(all.begin(), all.end(),
                               [&](const CodeModule& m) { return module == m.name; });
  if (it == all.end())
    throw std::invalid_argument("unknown code module '" + std::string(module) + "'");
  return it->fingerprint;
}

std::vector<std::string> subcommand_code(std::string_view name) {
  // The libraries each subcommand's app/cmd_<name>.cpp calls (tests/common/test_pipeline.cpp
  // checks them against its #include lines).
  static const std::map<std::string, std::vector<std::string>, std::less<>> libraries{
      {"sample", {"dem"}},
      {"probe", {"dem"}},
      {"biaxial", {"dem"}},
      {"stairs", {"dem", "calibration"}},
      {"yield", {"dem", "calibration"}},
      {"calibrate", {"constitutive", "calibration"}},
      {"drive", {"constitutive"}},
      {"fem", {"constitutive", "fem_demo"}},
      {"report", {"report"}},
  };
  const auto it = libraries.find(name);
  std::vector<std::string> code;
  if (it == libraries.end()) {
    for (const auto& m : code_modules()) code.emplace_back(m.name);
    return code;
  }
  code = {"common", "app", "app/cmd_" + std::string(name)};
  code.insert(code.end(), it->second.begin(), it->second.end());
  return code;
}

}  // namespace soilprobe

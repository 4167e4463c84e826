// params.json, the calibrated-parameter contract between calibration, the material
// routines and the FE demo (docs/design.md, "Data contracts"; docs/calibration.md):
//
//   { "provenance": {...},
//     "models": { "<name>": { "material", "cmname", "props": [PROPS in UMAT order],
//                             "parameters": [{name, value, unit, std_error, fitted}, ...],
//                             "correlation": [[...]]  (of the fitted parameters, in the
//                                                      order of "correlation_parameters"),
//                             "rms_residual", "aic", ... } },
//     "local_fit": { "elasto_plastic": {...}, "hypoplastic": {...}, "better" },
//     ... further sections: "plastic_modulus", "failure_line", "second_order_work",
//         "superposition", "yield" }
//
// `--props params.json` of `drive` / `fem` reads models[M].parameters by name, so every
// PROPS entry is written there with its unit, fitted or not (a fixed one has
// "fitted": false and a null std_error).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/covariance.hpp"
#include "calibration/envelope_fit.hpp"
#include "common/provenance.hpp"
#include "constitutive/material.hpp"

namespace soilprobe::calibration {

/// One calibrated law, ready for params.json.
struct CalibratedModel {
  std::string material;  ///< registry name, e.g. "drucker-prager"
  std::string cmname;    ///< CMNAME for the UMAT entry point, e.g. "SP_DP"
  std::vector<constitutive::ParameterSpec> specs;  ///< PROPS layout
  std::vector<double> props;                       ///< full PROPS, in specs order
  /// The fit that produced the fitted subset (its parameters are named like specs);
  /// parameters of specs not in the fit are fixed.
  FitSummary fit;
};

class ParamsFile {
 public:
  void set_local_fit(const LocalFitComparison& comparison);
  /// Adds models[key]; throws std::invalid_argument if props and specs disagree in size.
  void add_model(const std::string& key, const CalibratedModel& model);
  /// Adds a top-level section (e.g. "failure_line").
  void add_section(const std::string& key, nlohmann::json value);

  nlohmann::json to_json() const;  ///< without provenance
  void write(const std::filesystem::path& path, const Provenance& provenance) const;

 private:
  nlohmann::json models_ = nlohmann::json::object();
  nlohmann::json sections_ = nlohmann::json::object();
};

/// The models[key] entry of one calibrated law.
nlohmann::json model_to_json(const CalibratedModel& model);

}  // namespace soilprobe::calibration

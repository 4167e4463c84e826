// The fingerprint of the code of each module, so that a job of `soilprobe run` reruns when
// the code its subcommand runs changes, and only then (common/pipeline.hpp,
// docs/pipeline.md). A module's fingerprint is the SHA-256 of the paths and contents of its
// source files, computed at build time by cmake/CodeFingerprint.cmake (which defines the
// modules: common, dem, constitutive, calibration, fem_demo, app, app/cmd_<name> for each
// subcommand, report, and pipeline: common/pipeline.*, the orchestrator, which no job runs
// and which is therefore not part of "common"); docs, tests, benchmarks and configurations
// are in no module. No git
// is involved: a source tarball has the same fingerprints as its checkout.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace soilprobe {

struct CodeModule {
  const char* name;         ///< e.g. "dem", "app/cmd_sample"
  const char* fingerprint;  ///< SHA-256, lowercase hex
  int files;                ///< number of source files hashed
};

/// Every module of the source tree this binary was built from.
const std::vector<CodeModule>& code_modules();

/// The fingerprint of one module. Throws std::invalid_argument for an unknown name.
std::string code_fingerprint(std::string_view module);

/// The modules whose code the subcommand `name` runs: common, app, app/cmd_<name> and the
/// libraries it calls (dem for sample, probe, biaxial; dem and calibration for stairs and
/// yield; constitutive and calibration for calibrate; constitutive for drive; constitutive
/// and fem_demo for fem; the report script for report). An unknown subcommand runs, as far
/// as anyone knows, every module.
std::vector<std::string> subcommand_code(std::string_view name);

}  // namespace soilprobe

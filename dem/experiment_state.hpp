// The start state of a DEM experiment (`--state F` of biaxial, probe, stairs, yield;
// docs/design.md): a state file (dem/state_file.hpp), or a folder written by `soilprobe sample`
// in which the state file is found by its content (the magic "SPDEMST"), so the folder
// layout of `sample` may change without breaking the experiments.
#pragma once

#include <filesystem>
#include <string>

#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// The state file `path` names (itself, or the one state file inside a folder). Throws
/// InputError naming `option` if there is none, or several in the folder.
std::filesystem::path resolve_state_file(const std::filesystem::path& path,
                                         const std::string& option = "--state");

/// Loads the state `path` names (see resolve_state_file()).
SimulationState load_experiment_state(const std::filesystem::path& path,
                                      const std::string& option = "--state");

}  // namespace soilprobe::dem

#include "dem/experiment_state.hpp"

#include <fstream>
#include <vector>

#include "common/error.hpp"
#include "dem/state_file.hpp"

namespace soilprobe::dem {

namespace {
bool has_state_magic(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic, 7) == "SPDEMST" && magic[7] == '\0';
}
}  // namespace

std::filesystem::path resolve_state_file(const std::filesystem::path& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return path;
  if (!std::filesystem::is_directory(path, ec))
    throw InputError(option + " " + path.string() +
                     ": no such file or folder (expected a DEM state file or a folder written by "
                     "`soilprobe sample`)");
  std::vector<std::filesystem::path> found;
  // A checkpoint of an unfinished run (<run>.partial.state, dem/run_checkpoint.hpp) is not a
  // result: a folder whose sample was being remade holds one beside its sample.state.
  auto is_checkpoint = [](const std::filesystem::path& f) {
    const std::string name = f.filename().string();
    const std::string suffix = ".partial.state";
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  for (const auto& e : std::filesystem::directory_iterator(path))
    if (e.is_regular_file() && !is_checkpoint(e.path()) && has_state_magic(e.path()))
      found.push_back(e.path());
  if (found.empty())
    throw InputError(option + " " + path.string() +
                     ": the folder holds no DEM state file (expected one written by `soilprobe sample`)");
  if (found.size() > 1)
    throw InputError(option + " " + path.string() + ": the folder holds " +
                     std::to_string(found.size()) + " state files (" + found[0].filename().string() +
                     ", " + found[1].filename().string() + ", ...); name one of them");
  return found.front();
}

SimulationState load_experiment_state(const std::filesystem::path& path, const std::string& option) {
  return load_state(resolve_state_file(path, option));
}

}  // namespace soilprobe::dem

// Provenance of every result file (docs/design.md): tool version (git describe), the full
// configuration, seed, date, command line and the SHA-256 of each input file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace soilprobe {

/// `git describe --always --dirty` of the source tree the binary was built from.
const char* version_string();

/// SHA-256 of a file's bytes as lowercase hex. Throws InputError if unreadable.
std::string sha256_file(const std::filesystem::path& path);
/// SHA-256 of a byte string as lowercase hex.
std::string sha256_hex(std::string_view bytes);

/// ISO-8601 UTC time of now, e.g. "2026-12-13T03:11:23Z".
std::string utc_timestamp();

struct Provenance {
  std::string tool = "soilprobe";
  std::string version = version_string();
  std::string date = utc_timestamp();
  std::string command_line;
  std::uint64_t seed = 0;
  nlohmann::json config = nlohmann::json::object();
  struct Input {
    std::string path;
    std::string sha256;
  };
  std::vector<Input> inputs;

  /// Records an input file with its checksum.
  void add_input(const std::filesystem::path& path);
  nlohmann::json to_json() const;
};

/// The process-wide command line, set once by main() so every result can record it.
void set_command_line(int argc, char** argv);
const std::string& command_line();

}  // namespace soilprobe

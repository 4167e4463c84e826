// State files of the DEM: the whole SimulationState (parameters, shapes, every Gear
// derivative of particles and walls, wall masses and programs, gravity, fixed flags,
// contact springs, time and step) in one versioned, checksummed binary file.
//
// Layout (all numbers little-endian, doubles as IEEE-754 binary64 bit patterns, so a
// loaded state is bit-identical to the saved one and a continued run is bit-identical
// to an uninterrupted one):
//
//     "SPDEMST\0"            8-byte magic
//     uint32 version         kStateFileVersion
//     uint64 payload_bytes
//     payload                the fields in the order of serialize_state()
//     char[64] sha256        lowercase hex SHA-256 of the payload
//
// Files are written atomically (temporary file + rename): a run killed while saving leaves
// the previous state intact, which is how "the last good state stays on disk" works.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "dem/simulation.hpp"

namespace soilprobe::dem {

/// The version written. 2 (Dec 2026) added the overlap topology of every contact (four
/// int8 after each spring's xi); version 1 files still load, their contacts without one.
inline constexpr std::uint32_t kStateFileVersion = 2;

/// The binary image of a state (header, payload and checksum), in the current version or
/// in an older one (1: without the overlap topologies) for codes that read only that.
std::string serialize_state(const SimulationState& state,
                            std::uint32_t version = kStateFileVersion);
/// Parses a binary image; throws InputError naming `where` and the defect (bad magic,
/// unsupported version, truncated, checksum mismatch, inconsistent sizes).
SimulationState deserialize_state(std::string_view bytes, const std::string& where);

/// Writes a state file atomically.
void save_state(const SimulationState& state, const std::filesystem::path& path);
void save_state(const Simulation& sim, const std::filesystem::path& path);
/// Reads a state file (InputError naming the file on any defect).
SimulationState load_state(const std::filesystem::path& path);

/// Saves the simulation every `interval_steps` steps (and on demand) to one path, always
/// atomically, so the file on disk is the last state that was complete and good.
class Checkpointer {
 public:
  Checkpointer(std::filesystem::path path, std::int64_t interval_steps);
  /// Saves if at least interval_steps steps passed since the last save.
  bool maybe_save(const Simulation& sim);
  void save(const Simulation& sim);
  const std::filesystem::path& path() const { return path_; }
  int saves() const { return saves_; }

 private:
  std::filesystem::path path_;
  std::int64_t interval_;
  std::int64_t last_step_ = -1;
  int saves_ = 0;
};

}  // namespace soilprobe::dem

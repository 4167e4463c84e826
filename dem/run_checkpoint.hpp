// The checkpoint of one long DEM run (the sample preparation, the approach to a start state,
// a stair path, a reload direction of a yield test, a biaxial test): the simulation state
// and the results so far,
// so that a run killed after an hour resumes from its last saved point instead of from its
// start.
//
// Why. The runs of a campaign (dem/campaign.hpp) are stored when they finish, and a killed
// campaign recomputes only the runs that had not finished. At the paper's scale one run can
// be long (the 0.01 p0 stair path walks 80 relaxed points, ~4 M steps; a 10 % biaxial test
// 2 M; the approach to a creeping sheared state up to 6 M), and a campaign run in pieces on a
// machine that is shared or time-limited lost every such run that was under way. Now such a
// run saves itself now and then (a relaxation at its checks, dem/loading.hpp
// RelaxationResume; a path after its points).
//
// What is saved, in two files beside the run's result: `<stem>.partial.state` (the state
// file of dem/state_file.hpp: every Gear derivative, contact spring and wall program, so
// the continued run is bit-identical to an uninterrupted one) and `<stem>.partial.json`
// ({"fingerprint", "state_sha256", "progress"}: the caller's results so far). Both are
// written atomically, the state first; the JSON names the SHA-256 of the state it belongs
// to, so a run killed between the two writes finds a pair that does not match and starts
// over (a window of milliseconds). The fingerprint is that of the run's inputs (the
// campaign's, or the job's): a checkpoint of other settings or another start state is never
// resumed. When the run finishes, its caller stores the result and removes the checkpoint.
//
// Only the results are bit-identical; a resumed run's wall-clock `seconds` is the sum of
// its pieces.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "dem/simulation.hpp"

namespace soilprobe::dem {

class RunCheckpoint {
 public:
  /// No checkpoint: load() finds nothing and the saves do nothing.
  RunCheckpoint() = default;
  /// Files `<stem>.partial.state` and `<stem>.partial.json`; saves at most every
  /// `interval_seconds` of wall-clock time through maybe_save() (0: at every call).
  RunCheckpoint(std::filesystem::path stem, std::string fingerprint, double interval_seconds = 30.0);

  bool active() const { return !stem_.empty(); }

  struct Resumed {
    SimulationState state;
    nlohmann::json progress;
  };
  /// The saved state and progress, or nullopt if there is none, it belongs to another
  /// fingerprint, or the two files do not match (each such case is logged: the run starts
  /// over).
  std::optional<Resumed> load() const;
  /// load(), for a run that works on `sim`: if there is a checkpoint of these inputs,
  /// replaces `sim` by its state (keeping sim's thread count, which results do not depend
  /// on) and returns its progress; else returns nullopt and leaves `sim` alone.
  std::optional<nlohmann::json> resume(Simulation& sim) const;

  /// Saves the state and `progress()` now (and restarts the interval).
  void save(const Simulation& sim, const nlohmann::json& progress);
  /// Saves if `interval_seconds` passed since the last save (or the construction); the
  /// progress is only built when it is saved. Returns whether it saved.
  bool maybe_save(const Simulation& sim, const std::function<nlohmann::json()>& progress);
  /// Removes both files (after the run's result is stored).
  void remove() const;

  std::filesystem::path state_file() const;
  std::filesystem::path progress_file() const;
  int saves() const { return saves_; }

  /// Called after every save with the number of saves so far (a test instrument: a test
  /// throws from it to stand for a run killed after its n-th checkpoint).
  std::function<void(int)> after_save;

 private:
  std::filesystem::path stem_;
  std::string fingerprint_;
  double interval_seconds_ = 30.0;
  std::chrono::steady_clock::time_point last_save_ = std::chrono::steady_clock::now();
  int saves_ = 0;
};

}  // namespace soilprobe::dem

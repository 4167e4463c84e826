// Campaigns of independent runs (the probes of an envelope, the step sizes of a stair test,
// the reload directions of a yield test): each run starts from its own copy of a state, so
// the runs can go in any order, on any number of cores, and a killed campaign resumes.
//
// Resumability. Every run has a key (e.g. "probe_017") and the campaign a fingerprint (a
// SHA-256 over everything that determines the results: the input state's checksum and the
// effective settings). A finished run is written atomically to <dir>/<key>.json as
// {"fingerprint": ..., "result": ...}. When the campaign is run again, a run whose file
// exists with the same fingerprint is not recomputed: its stored result is used. A run
// that was interrupted left no file (atomic write), so it is computed again: from its last
// checkpoint if it keeps one (a long run saves its state now and then through
// checkpoint(key), dem/run_checkpoint.hpp), else from its start. A changed configuration
// changes the fingerprint, so nothing stale is reused or resumed.
//
// Parallelism. `workers` threads take runs from a shared counter; each run is a function
// that must not touch shared mutable state (each DEM run works on its own Simulation copy
// with one OpenMP thread). Results are returned in the order of the runs, whatever order
// they finished in, so the output does not depend on the number of workers. The first
// exception of a run stops the hand-out of new runs and is rethrown after the running
// runs finish (their results are kept on disk).
//
// MPI. With `rank` and `ranks` a campaign computes only the runs k with k % ranks == rank.
// The results are then gathered through `gather` (set by app/campaign_mpi.hpp; this library
// does not link MPI): it is called on every rank with the run keys and this rank's results,
// after the rank's share is done, and fills in (on rank 0) the results the other ranks
// computed; the campaign writes those to its folder like its own, so rank 0's folder holds
// the whole campaign and a rerun (with or without MPI) resumes from it.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dem/run_checkpoint.hpp"

namespace soilprobe::dem {

struct CampaignRun {
  std::string key;                          ///< file name stem, [A-Za-z0-9_.-]+
  std::function<nlohmann::json()> compute;  ///< the run itself
};

struct CampaignOptions {
  int workers = 1;
  int rank = 0, ranks = 1;  ///< this process's share (MPI)
  /// Stop after this many NEWLY computed runs (< 0: no limit). An interrupted campaign,
  /// as a test instrument and for `--max-runs` (work in installments).
  long max_new_runs = -1;
  /// Called after each finished run with (finished, total), from the worker threads
  /// (serialized by the campaign).
  std::function<void(int, int)> progress;
  /// MPI gather (see the file comment); empty: none.
  std::function<void(const std::vector<std::string>& keys,
                     std::vector<std::optional<nlohmann::json>>& results)>
      gather;
};

struct CampaignReport {
  int computed = 0;  ///< runs computed now
  int reused = 0;    ///< runs found finished on disk
  int gathered = 0;  ///< runs received from other ranks (MPI)
  int pending = 0;   ///< runs none of these (max_new_runs reached, or another rank's share)
  int runs = 0;      ///< runs of the campaign (a held envelope's include its reference run)
};

class Campaign {
 public:
  Campaign(std::filesystem::path dir, std::string fingerprint);

  /// Runs the campaign; element k of the result is run k's result, or nullopt if it is
  /// pending (not computed by this call and not on disk).
  std::vector<std::optional<nlohmann::json>> run(const std::vector<CampaignRun>& runs,
                                                 const CampaignOptions& options,
                                                 CampaignReport* report = nullptr) const;

  /// run(), with the finished results decoded by Result::from_json, in run order (pending
  /// runs are left out): what every experiment campaign returns.
  template <class Result>
  std::vector<Result> run_decoded(const std::vector<CampaignRun>& runs,
                                  const CampaignOptions& options,
                                  CampaignReport* report = nullptr) const {
    std::vector<Result> out;
    for (const auto& r : run(runs, options, report))
      if (r) out.push_back(Result::from_json(*r));
    return out;
  }
  /// The key of run k of a numbered family: prefix + k with `digits` zero-padded digits
  /// ("probe_007").
  static std::string numbered_key(const std::string& prefix, std::size_t k, int digits = 3);

  /// The stored result of a run, if it is finished with this campaign's fingerprint.
  std::optional<nlohmann::json> finished(const std::string& key) const;
  /// Stores a finished run's result (atomically), as run() does after computing it, and
  /// removes the run's checkpoint.
  void store(const std::string& key, const nlohmann::json& result) const;
  /// The checkpoint of a long run (dem/run_checkpoint.hpp): `<dir>/<key>.partial.*` with
  /// this campaign's fingerprint, so a killed campaign resumes the run where it was saved.
  RunCheckpoint checkpoint(const std::string& key, double interval_seconds = 30.0) const;

  const std::filesystem::path& dir() const { return dir_; }
  const std::string& fingerprint() const { return fingerprint_; }

 private:
  std::filesystem::path file(const std::string& key) const;
  std::filesystem::path dir_;
  std::string fingerprint_;
};

}  // namespace soilprobe::dem

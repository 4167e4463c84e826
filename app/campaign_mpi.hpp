// MPI for the DEM campaigns (`mpirun -n K soilprobe probe|stairs|yield ...`; docs/dem-experiments.md):
// every rank computes its share of the runs (dem::CampaignOptions::rank/ranks: run k goes
// to rank k % K), the results are gathered on rank 0, which writes the merged output. The
// ranks may be on different machines: nothing is exchanged through the file system.
//
//  * MPI is started only when the process was launched by an MPI launcher (the launcher's
//    environment: OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_RANK); a plain `soilprobe probe`
//    never touches MPI, and a build without MPI (SOILPROBE_WITH_MPI undefined) runs every
//    command as a single rank.
//  * The start state is computed (or taken from the cache) by rank 0 alone and sent to the
//    other ranks as the bytes of its state file (dem/state_file.hpp serialize_state), so
//    every rank clones exactly the same state.
//  * Waiting ranks do not spin: Open MPI's blocking calls busy-poll, which would take a core
//    from the rank that computes (the approach of rank 0 can take minutes). Every transfer
//    here is non-blocking and the waiting side polls with a 20 ms sleep.
//  * The results travel as JSON text ({key: result} of every run the rank has), gathered by
//    dem::CampaignOptions::gather, which rank 0's campaign writes to its folder, so that a
//    rerun resumes from rank 0's folder alone.
//  * A failing rank exits non-zero; the launcher then stops the others (no partial output is
//    written: only rank 0 writes, after the gather).
#pragma once

#include <chrono>
#include <cstdlib>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#ifdef SOILPROBE_WITH_MPI
// The C API only: Open MPI's mpi.h otherwise pulls in the deprecated C++ bindings, which
// need libmpi_cxx at link time.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>
#endif

#include "common/error.hpp"

namespace soilprobe::app {

class MpiSession {
 public:
  /// The process's session: MPI started on first use when launched by an MPI launcher.
  static MpiSession& get() {
    static MpiSession s;
    return s;
  }
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  bool active() const { return ranks_ > 1; }
  /// Ranks on this machine (to share its cores among them).
  int local_ranks() const { return local_ranks_; }

  /// Rank 0's `text` on every rank.
  std::string broadcast(std::string text) const {
#ifdef SOILPROBE_WITH_MPI
    if (!active()) return text;
    if (rank_ == 0) {
      std::vector<MPI_Request> req(static_cast<std::size_t>(ranks_ - 1));
      for (int r = 1; r < ranks_; ++r)
        MPI_Isend(text.data(), static_cast<int>(text.size()), MPI_CHAR, r, kTag, MPI_COMM_WORLD,
                  &req[static_cast<std::size_t>(r - 1)]);
      wait_all(req);
      return text;
    }
    return receive_from(0);
#else
    return text;
#endif
  }

  /// Every rank's `text` on rank 0 (index = rank); other ranks get an empty vector.
  std::vector<std::string> gather(const std::string& text) const {
    std::vector<std::string> all;
#ifdef SOILPROBE_WITH_MPI
    if (active()) {
      if (rank_ != 0) {
        MPI_Request req;
        MPI_Isend(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTag, MPI_COMM_WORLD, &req);
        std::vector<MPI_Request> one{req};
        wait_all(one);
        return all;
      }
      all.resize(static_cast<std::size_t>(ranks_));
      all[0] = text;
      for (int r = 1; r < ranks_; ++r) all[static_cast<std::size_t>(r)] = receive_from(r);
      return all;
    }
#endif
    all.push_back(text);
    return all;
  }

  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  static constexpr int kTag = 4711;
  int rank_ = 0, ranks_ = 1, local_ranks_ = 1;
  bool owner_ = false;

  static bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
      if (std::getenv(v)) return true;
    return false;
  }

  MpiSession() {
#ifdef SOILPROBE_WITH_MPI
    if (!launched_by_mpi()) return;
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = 0;
      // Funneled: only the main thread calls MPI; the campaign's worker threads do not.
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      owner_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &local_ranks_);
    MPI_Comm_free(&local);
#endif
  }
  ~MpiSession() {
#ifdef SOILPROBE_WITH_MPI
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (owner_ && !finalized) MPI_Finalize();
#endif
  }

#ifdef SOILPROBE_WITH_MPI
  static void nap() { std::this_thread::sleep_for(std::chrono::milliseconds(20)); }
  static void wait_all(std::vector<MPI_Request>& req) {
    for (;;) {
      int done = 0;
      MPI_Testall(static_cast<int>(req.size()), req.data(), &done, MPI_STATUSES_IGNORE);
      if (done) return;
      nap();
    }
  }
  static std::string receive_from(int source) {
    MPI_Status st;
    for (;;) {
      int flag = 0;
      MPI_Iprobe(source, kTag, MPI_COMM_WORLD, &flag, &st);
      if (flag) break;
      nap();
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::string text(static_cast<std::size_t>(count), '\0');
    MPI_Recv(text.data(), count, MPI_CHAR, source, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return text;
  }
#endif
};

/// The gather of dem::CampaignOptions: every rank's finished results to rank 0.
inline std::function<void(const std::vector<std::string>&, std::vector<std::optional<nlohmann::json>>&)>
campaign_gather() {
  const MpiSession& mpi = MpiSession::get();
  if (!mpi.active()) return {};
  return [&mpi](const std::vector<std::string>& keys, std::vector<std::optional<nlohmann::json>>& results) {
    nlohmann::json mine = nlohmann::json::object();
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (results[k]) mine[keys[k]] = *results[k];
    const std::vector<std::string> all = mpi.gather(mine.dump());
    for (std::size_t r = 1; r < all.size(); ++r) {
      const nlohmann::json theirs = nlohmann::json::parse(all[r]);
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (!results[k] && theirs.contains(keys[k])) results[k] = theirs[keys[k]];
    }
  };
}

}  // namespace soilprobe::app

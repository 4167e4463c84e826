// Campaigns of independent runs (dem/campaign.hpp): resumption after an interruption
// recomputes only the unfinished runs and gives the same results; a changed fingerprint
// reuses nothing; results come back in run order whatever the number of workers.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "dem/campaign.hpp"

using namespace soilprobe::dem;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("soilprobe_test_campaign_" + name);
  fs::remove_all(d);
  return d;
}

// Runs whose result is a deterministic function of the index, counting evaluations.
std::vector<CampaignRun> counted_runs(int n, std::atomic<int>& calls) {
  std::vector<CampaignRun> runs;
  for (int k = 0; k < n; ++k)
    runs.push_back({"run_" + std::to_string(k), [k, &calls] {
                      ++calls;
                      return nlohmann::json{{"k", k}, {"value", 0.5 * k * k - 3.0}};
                    }});
  return runs;
}

}  // namespace

TEST(Campaign, AnInterruptedCampaignRecomputesOnlyTheRest) {
  const fs::path dir = fresh_dir("resume");
  std::atomic<int> calls{0};
  const auto runs = counted_runs(12, calls);
  const Campaign campaign(dir, "fingerprint-A");

  CampaignOptions first;
  first.workers = 2;
  first.max_new_runs = 5;  // "killed" after 5 runs
  CampaignReport r1;
  const auto partial = campaign.run(runs, first, &r1);
  EXPECT_EQ(r1.computed, 5);
  EXPECT_EQ(r1.pending, 7);
  EXPECT_EQ(calls.load(), 5);

  CampaignOptions rest;
  rest.workers = 2;
  CampaignReport r2;
  const auto resumed = campaign.run(runs, rest, &r2);
  EXPECT_EQ(r2.reused, 5);
  EXPECT_EQ(r2.computed, 7);
  EXPECT_EQ(calls.load(), 12);

  // The same results as an uninterrupted campaign elsewhere.
  std::atomic<int> calls2{0};
  const auto whole = Campaign(fresh_dir("whole"), "fingerprint-A").run(counted_runs(12, calls2), rest);
  ASSERT_EQ(resumed.size(), whole.size());
  for (std::size_t k = 0; k < whole.size(); ++k) {
    ASSERT_TRUE(resumed[k] && whole[k]);
    EXPECT_EQ(*resumed[k], *whole[k]) << "run " << k;
  }
  // A third call computes nothing.
  CampaignReport r3;
  campaign.run(runs, rest, &r3);
  EXPECT_EQ(r3.computed, 0);
  EXPECT_EQ(calls.load(), 12);
}

TEST(Campaign, AChangedFingerprintOrACorruptFileIsRecomputed) {
  const fs::path dir = fresh_dir("fingerprint");
  std::atomic<int> calls{0};
  const auto runs = counted_runs(4, calls);
  Campaign(dir, "A").run(runs, {});
  EXPECT_EQ(calls.load(), 4);
  Campaign(dir, "B").run(runs, {});
  EXPECT_EQ(calls.load(), 8);
  soilprobe::write_file_atomic(dir / "run_2.json", "{ not json");
  CampaignReport r;
  Campaign(dir, "B").run(runs, {}, &r);
  EXPECT_EQ(r.computed, 1);
  EXPECT_EQ(r.reused, 3);
}

TEST(Campaign, RanksTakeDisjointSharesThatCoverEveryRun) {
  const fs::path dir = fresh_dir("ranks");
  std::atomic<int> calls{0};
  const auto runs = counted_runs(7, calls);
  int computed = 0;
  for (int rank = 0; rank < 3; ++rank) {
    CampaignOptions o;
    o.rank = rank;
    o.ranks = 3;
    CampaignReport r;
    Campaign(dir, "A").run(runs, o, &r);
    computed += r.computed;
  }
  EXPECT_EQ(computed, 7);
  EXPECT_EQ(calls.load(), 7);
}

TEST(Campaign, AFailingRunIsReportedAndFinishedRunsStay) {
  const fs::path dir = fresh_dir("failure");
  std::vector<CampaignRun> runs;
  for (int k = 0; k < 3; ++k)
    runs.push_back({"r" + std::to_string(k), [k]() -> nlohmann::json {
                      if (k == 2) throw soilprobe::ComputationError("run 2 blew up");
                      return k;
                    }});
  EXPECT_THROW(Campaign(dir, "A").run(runs, {}), soilprobe::ComputationError);
  EXPECT_TRUE(Campaign(dir, "A").finished("r0"));
  EXPECT_TRUE(Campaign(dir, "A").finished("r1"));
  CampaignRun bad{"bad key/", [] { return nlohmann::json(); }};
  EXPECT_THROW(Campaign(dir, "A").run({bad}, {}), soilprobe::InputError);
}

TEST(Campaign, GatheredResultsAreStoredSoARerunReusesThem) {
  // What app/campaign_mpi.hpp does under MPI, without MPI: rank 0 of 2 computes runs 0, 2,
  // 4; the gather hands it the other rank's 1, 3, 5, which rank 0's folder then holds.
  const fs::path dir = fresh_dir("gather");
  std::atomic<int> calls{0};
  const auto runs = counted_runs(6, calls);
  const Campaign campaign(dir, "fingerprint-G");
  CampaignOptions o;
  o.rank = 0;
  o.ranks = 2;
  o.gather = [](const std::vector<std::string>& keys, std::vector<std::optional<nlohmann::json>>& results) {
    ASSERT_EQ(keys.size(), 6u);
    for (std::size_t k = 1; k < 6; k += 2) {
      EXPECT_FALSE(results[k].has_value());
      results[k] = nlohmann::json{{"k", static_cast<int>(k)}, {"value", 0.5 * k * k - 3.0}};
    }
  };
  CampaignReport rep;
  const auto all = campaign.run(runs, o, &rep);
  EXPECT_EQ(calls.load(), 3);
  EXPECT_EQ(rep.computed, 3);
  EXPECT_EQ(rep.gathered, 3);
  EXPECT_EQ(rep.pending, 0);
  EXPECT_EQ(rep.runs, 6);
  for (int k = 0; k < 6; ++k) {
    ASSERT_TRUE(all[static_cast<std::size_t>(k)].has_value());
    EXPECT_EQ(all[static_cast<std::size_t>(k)]->at("k"), k);
  }
  CampaignReport again;
  campaign.run(runs, CampaignOptions{}, &again);
  EXPECT_EQ(again.reused, 6);
  EXPECT_EQ(again.computed, 0);
  EXPECT_EQ(calls.load(), 3);
}

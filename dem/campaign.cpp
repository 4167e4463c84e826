#include "dem/campaign.hpp"

#include <mutex>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/parallel_tasks.hpp"

namespace soilprobe::dem {

namespace {
bool valid_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}
}  // namespace

Campaign::Campaign(std::filesystem::path dir, std::string fingerprint)
    : dir_(std::move(dir)), fingerprint_(std::move(fingerprint)) {}

std::filesystem::path Campaign::file(const std::string& key) const { return dir_ / (key + ".json"); }

std::optional<nlohmann::json> Campaign::finished(const std::string& key) const {
  const std::filesystem::path f = file(key);
  std::error_code ec;
  if (!std::filesystem::exists(f, ec)) return std::nullopt;
  try {
    nlohmann::json j = nlohmann::json::parse(read_file(f));
    if (j.value("fingerprint", std::string()) != fingerprint_ || !j.contains("result"))
      return std::nullopt;
    return j["result"];
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: computed again (and overwritten atomically)
  }
}

void Campaign::store(const std::string& key, const nlohmann::json& result) const {
  if (!valid_key(key)) throw InputError("campaign: run key '" + key + "' must match [A-Za-z0-9_.-]+");
  const nlohmann::json stored = {{"fingerprint", fingerprint_}, {"key", key}, {"result", result}};
  write_file_atomic(file(key), stored.dump(1));
  checkpoint(key).remove();
}

RunCheckpoint Campaign::checkpoint(const std::string& key, double interval_seconds) const {
  if (!valid_key(key)) throw InputError("campaign: run key '" + key + "' must match [A-Za-z0-9_.-]+");
  return RunCheckpoint(dir_ / key, fingerprint_, interval_seconds);
}

std::vector<std::optional<nlohmann::json>> Campaign::run(const std::vector<CampaignRun>& runs,
                                                         const CampaignOptions& o,
                                                         CampaignReport* report) const {
  if (o.workers < 1) throw InputError(describe_bad_value("campaign", "workers", ">= 1", std::to_string(o.workers)));
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks)
    throw InputError("campaign: rank " + std::to_string(o.rank) + " of " + std::to_string(o.ranks) +
                     " is not a valid share");
  for (const CampaignRun& r : runs)
    if (!valid_key(r.key)) throw InputError("campaign: run key '" + r.key + "' must match [A-Za-z0-9_.-]+");
  create_output_directories(dir_);

  const std::size_t n = runs.size();
  std::vector<std::optional<nlohmann::json>> results(n);
  std::vector<std::size_t> todo;
  CampaignReport rep;
  rep.runs = static_cast<int>(n);
  for (std::size_t k = 0; k < n; ++k) {
    if ((results[k] = finished(runs[k].key))) {
      ++rep.reused;
    } else if (static_cast<int>(k % static_cast<std::size_t>(o.ranks)) == o.rank) {
      todo.push_back(k);
    }
  }
  const std::size_t limit =
      o.max_new_runs < 0 ? todo.size() : std::min(todo.size(), static_cast<std::size_t>(o.max_new_runs));

  std::mutex mutex;  // guards results, progress, rep.computed
  int done = rep.reused;
  run_in_parallel(limit, o.workers, [&](std::size_t t) {
    const std::size_t k = todo[t];
    nlohmann::json result = runs[k].compute();
    store(runs[k].key, result);
    const std::lock_guard<std::mutex> lock(mutex);
    results[k] = std::move(result);
    ++rep.computed;
    ++done;
    if (o.progress) o.progress(done, static_cast<int>(n));
  });
  if (o.gather) {
    std::vector<std::string> keys;
    for (const CampaignRun& r : runs) keys.push_back(r.key);
    std::vector<bool> had(n);
    for (std::size_t k = 0; k < n; ++k) had[k] = results[k].has_value();
    o.gather(keys, results);
    for (std::size_t k = 0; k < n; ++k)
      if (!had[k] && results[k]) {
        store(runs[k].key, *results[k]);
        ++rep.gathered;
      }
  }
  for (const auto& r : results)
    if (!r) ++rep.pending;
  if (report) *report = rep;
  return results;
}

std::string Campaign::numbered_key(const std::string& prefix, std::size_t k, int digits) {
  std::string n = std::to_string(k);
  if (static_cast<int>(n.size()) < digits) n.insert(0, static_cast<std::size_t>(digits) - n.size(), '0');
  return prefix + n;
}

}  // namespace soilprobe::dem

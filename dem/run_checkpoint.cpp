#include "dem/run_checkpoint.hpp"

#include <system_error>

#include "common/atomic_file.hpp"
#include "common/log.hpp"
#include "common/provenance.hpp"
#include "dem/state_file.hpp"

namespace soilprobe::dem {

RunCheckpoint::RunCheckpoint(std::filesystem::path stem, std::string fingerprint,
                             double interval_seconds)
    : stem_(std::move(stem)), fingerprint_(std::move(fingerprint)),
      interval_seconds_(interval_seconds) {}

std::filesystem::path RunCheckpoint::state_file() const {
  return stem_.string() + ".partial.state";
}
std::filesystem::path RunCheckpoint::progress_file() const {
  return stem_.string() + ".partial.json";
}

std::optional<RunCheckpoint::Resumed> RunCheckpoint::load() const {
  if (!active()) return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::exists(progress_file(), ec)) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_file(progress_file()));
    if (j.value("fingerprint", std::string()) != fingerprint_) {
      spdlog::info("{}: a checkpoint of other inputs; the run starts over",
                   progress_file().string());
      return std::nullopt;
    }
    const std::string bytes = read_file(state_file());
    if (sha256_hex(bytes) != j.at("state_sha256").get<std::string>()) {
      spdlog::warn("{}: the state beside it is not the one it was saved with (killed while "
                   "saving); the run starts over",
                   progress_file().string());
      return std::nullopt;
    }
    return Resumed{deserialize_state(bytes, state_file().string()), j.at("progress")};
  } catch (const std::exception& e) {
    spdlog::warn("{}: unreadable checkpoint ({}); the run starts over", progress_file().string(),
                 e.what());
    return std::nullopt;
  }
}

std::optional<nlohmann::json> RunCheckpoint::resume(Simulation& sim) const {
  auto saved = load();
  if (!saved) return std::nullopt;
  const int threads = sim.threads();
  sim = Simulation(std::move(saved->state));
  sim.set_threads(threads);
  return std::move(saved->progress);
}

void RunCheckpoint::save(const Simulation& sim, const nlohmann::json& progress) {
  if (!active()) return;
  const std::string bytes = serialize_state(sim.state());
  write_file_atomic(state_file(), bytes);
  const nlohmann::json j = {
      {"fingerprint", fingerprint_}, {"state_sha256", sha256_hex(bytes)}, {"progress", progress}};
  write_file_atomic(progress_file(), j.dump());
  last_save_ = std::chrono::steady_clock::now();
  ++saves_;
  if (after_save) after_save(saves_);
}

bool RunCheckpoint::maybe_save(const Simulation& sim,
                               const std::function<nlohmann::json()>& progress) {
  if (!active()) return false;
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_save_).count();
  if (since < interval_seconds_) return false;
  save(sim, progress());
  return true;
}

void RunCheckpoint::remove() const {
  if (!active()) return;
  std::error_code ec;
  std::filesystem::remove(progress_file(), ec);  // the JSON first: without it the state is inert
  std::filesystem::remove(state_file(), ec);
}

}  // namespace soilprobe::dem

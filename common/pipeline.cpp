#include "common/pipeline.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/progress.hpp"
#include "common/provenance.hpp"

extern char** environ;

namespace soilprobe::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr const char* kJobRecord = ".job.json";
constexpr const char* kJobLog = ".log.txt";
constexpr const char* kRunLock = ".run.lock";

// The run folder's lock: flock(LOCK_EX) on <root>/.run.lock for the whole of run(), on a
// descriptor the jobs inherit (not close-on-exec), so the lock lasts until the run AND every
// job it started have ended. A second run on the same folder, or one started while the jobs
// of a killed run still write into it, is refused instead of writing the same files.
class RunLock {
 public:
  explicit RunLock(const fs::path& root) {
    create_output_directories(root);
    const fs::path path = root / kRunLock;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ < 0)
      throw OutputError("cannot open the lock file '" + path.string() + "': " + describe_errno(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd_);
      if (e == EWOULDBLOCK)
        throw ComputationError("the run folder '" + root.string() +
                               "' is in use: another `soilprobe run` works in it, or jobs of one that "
                               "was killed are still running (they hold " + path.string() +
                               "); wait for them or stop them, then run again");
      throw ComputationError("cannot lock '" + path.string() + "': " + std::strerror(e));
    }
  }
  ~RunLock() { ::close(fd_); }
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  // Whether a run (or a job of one) holds the lock of `root` now.
  static bool held(const fs::path& root) {
    const int fd = ::open((root / kRunLock).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd);
    return busy;
  }

 private:
  int fd_ = -1;
};

// SIGINT, SIGTERM and SIGHUP during run(): the handler only records the signal; the job loop
// sees it, starts nothing more, stops the running jobs (SIGTERM, then SIGKILL after a grace
// period), waits for them, and the process then dies by the same signal (the convention of
// make and the shells). Without this a `kill` of the pipeline left its jobs running on as
// orphans, writing into the run folder.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void record_stop_signal(int sig) { g_stop_signal = sig; }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = record_stop_signal;
    sa.sa_flags = SA_RESTART;  // the job loop polls the flag; no call needs to be interrupted
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < kCount; ++k) ::sigaction(kSignals[k], &sa, &old_[k]);
  }
  ~StopSignals() {
    for (int k = 0; k < kCount; ++k) ::sigaction(kSignals[k], &old_[k], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr int kCount = 3;
  static constexpr int kSignals[kCount] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[kCount];
};

double cpu_seconds(const struct rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bool is_bookkeeping(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] == '.';
}

// The executable file the jobs of one run() execute, held open for the whole run. A job is
// started through /proc/self/fd/<fd>, i.e. from this very file, not from whatever its path
// names by then: a rebuild during a long run replaces build/bin/soilprobe by a new file (the
// linker writes a new inode), and a job started after it would otherwise run new code under
// the keys, i.e. the code fingerprints, of the old. The descriptor is inherited by the jobs
// (not close-on-exec): a script is run by its interpreter from that same path.
class HeldExecutable {
 public:
  explicit HeldExecutable(const fs::path& exe) : fd_(::open(exe.c_str(), O_RDONLY)) {
    if (fd_ < 0)
      throw ComputationError("cannot open the executable '" + exe.string() + "' the jobs run: " +
                             std::strerror(errno));
  }
  ~HeldExecutable() { ::close(fd_); }
  HeldExecutable(const HeldExecutable&) = delete;
  HeldExecutable& operator=(const HeldExecutable&) = delete;
  fs::path path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

// Starts `exe args... --out out` in the folder `cwd`, stdout and stderr to `log`; `argv0` is
// the name the job sees as argv[0] (the executable's own path).
pid_t spawn_job(const fs::path& exe, const std::string& argv0, const std::vector<std::string>& args,
                const fs::path& cwd, const fs::path& out, const fs::path& log) {
  std::vector<std::string> argv_s{argv0};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  argv_s.push_back("--out");
  argv_s.push_back(out.string());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw ComputationError("cannot start '" + argv0 + "': " + std::strerror(rc));
  return pid;
}

// " | <last non-empty line of the job's log>" (progress displays rewrite their line with
// '\r': the text after the last one), or "" when the log is empty.
std::string last_log_line(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == '\r' || tail.back() == ' '))
    tail.pop_back();
  const std::size_t cut = tail.find_last_of("\r\n");
  std::string line = cut == std::string::npos ? tail : tail.substr(cut + 1);
  if (line.size() > 160) line = line.substr(0, 157) + "...";
  return line.empty() ? "" : " | " + line;
}

// {module: fingerprint} of the code a job runs (a JSON object: sorted, order-independent).
nlohmann::json code_digest(const Job& job, const CodeFingerprint& code) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& m : job.code) j[m] = code(m);
  return j;
}

}  // namespace

std::string directory_digest(const fs::path& dir) {
  if (!fs::exists(dir)) return "";
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    if (is_bookkeeping(it->path())) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) {
    all += fs::relative(f, dir).string();
    all += '\0';
    all += sha256_file(f);
    all += '\n';
  }
  return sha256_hex(all);
}

Pipeline::Pipeline(fs::path root, fs::path executable, CodeFingerprint code)
    : root_(fs::absolute(root)), executable_(fs::absolute(executable)), code_(std::move(code)) {
  if (!code_) throw std::invalid_argument("pipeline: no code fingerprints");
}

void Pipeline::add_stage(Stage stage) {
  for (const auto& d : stage.depends_on) {
    const bool known = std::any_of(stages_.begin(), stages_.end(),
                                   [&](const Stage& s) { return s.name == d; });
    if (!known)
      throw std::invalid_argument("stage '" + stage.name + "' depends on unknown stage '" + d + "'");
  }
  for (const auto& job : stage.jobs) {
    if (job.code.empty())
      throw std::invalid_argument("stage '" + stage.name + "', job '" + job.label +
                                  "': names no code modules");
    try {
      code_digest(job, code_);
    } catch (const std::exception& e) {
      throw std::invalid_argument("stage '" + stage.name + "', job '" + job.label + "': " + e.what());
    }
  }
  stages_.push_back(std::move(stage));
}

std::string Pipeline::stage_inputs_digest(const Stage& stage) const {
  std::string all;
  for (const auto& dep : stage.depends_on) {
    const auto it = std::find_if(stages_.begin(), stages_.end(),
                                 [&](const Stage& s) { return s.name == dep; });
    for (const auto& job : it->jobs) all += dep + ":" + directory_digest(root_ / job.out) + "\n";
  }
  return sha256_hex(all);
}

nlohmann::json Pipeline::key_parts(const Job& job, const std::string& inputs_digest) const {
  nlohmann::json j;
  j["code"] = code_digest(job, code_);
  j["args"] = job.args;
  j["out"] = job.out.string();
  j["inputs"] = inputs_digest;
  for (const auto& f : job.input_files)
    j["files"].push_back({f.string(), fs::exists(f) ? sha256_file(f) : std::string("missing")});
  if (!job.config_digest.empty()) j["config"] = job.config_digest;
  return j;
}

std::string Pipeline::job_key(const Stage& stage, const Job& job) const {
  return sha256_hex(key_parts(job, stage_inputs_digest(stage)).dump());
}

std::string Pipeline::recorded_key(const Job& job) const {
  const fs::path record = root_ / job.out / kJobRecord;
  if (!fs::exists(record)) return "";
  try {
    return nlohmann::json::parse(read_file(record)).value("key", "");
  } catch (const std::exception&) {
    return "";  // an unreadable record means: run again
  }
}

namespace {

// The modules whose fingerprint differs between a job record's "code" and the current one,
// comma-separated ("" if none).
std::string changed_modules(const nlohmann::json& recorded, const nlohmann::json& now) {
  std::string out;
  for (const auto& [module, fingerprint] : now.items())
    if (!recorded.contains(module) || recorded[module] != fingerprint)
      out += (out.empty() ? "" : ", ") + module;
  for (const auto& [module, fingerprint] : recorded.items())
    if (!now.contains(module)) out += (out.empty() ? "" : ", ") + module;
  return out;
}

// After a stop signal: SIGTERM to every running job, up to 10 s for them to end, SIGKILL to
// the rest, then the process dies by `sig` (the lock goes with the last job).
[[noreturn]] void stop_jobs_and_die(int sig, const std::vector<pid_t>& jobs) {
  spdlog::warn("run: stopped by signal {} ({}); stopping {} running job(s), which rerun next time",
               sig, strsignal(sig), jobs.size());
  for (pid_t p : jobs) ::kill(p, SIGTERM);
  std::vector<pid_t> left = jobs;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!left.empty()) {
    int status = 0;
    const pid_t p = ::waitpid(-1, &status, WNOHANG);
    if (p > 0) {
      left.erase(std::remove(left.begin(), left.end(), p), left.end());
      continue;
    }
    if (p < 0) break;  // no children left
    if (std::chrono::steady_clock::now() > deadline) {
      for (pid_t q : left) ::kill(q, SIGKILL);
      for (pid_t q : left) ::waitpid(q, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  spdlog::default_logger()->flush();
  std::signal(sig, SIG_DFL);
  ::raise(sig);
  std::_Exit(128 + sig);
}

}  // namespace

bool Pipeline::in_use() const { return RunLock::held(root_); }

std::vector<JobStatus> Pipeline::status() const {
  std::vector<JobStatus> all;
  // Stages with a job that is not up to date: their outputs may still change, so the keys
  // of the stages depending on them are not known yet.
  std::vector<std::string> unsettled;
  for (const auto& stage : stages_) {
    std::string waits_for;
    for (const auto& dep : stage.depends_on)
      if (std::find(unsettled.begin(), unsettled.end(), dep) != unsettled.end())
        waits_for += (waits_for.empty() ? "stage '" : ", '") + dep + "'";
    bool settled = true;
    const std::string inputs = waits_for.empty() ? stage_inputs_digest(stage) : std::string();
    for (const auto& job : stage.jobs) {
      JobStatus st;
      st.stage = stage.name;
      st.label = job.label;
      st.out = job.out;
      st.cost = job.cost;
      if (!waits_for.empty()) {
        st.state = JobStatus::State::kWaiting;
        st.reason = "after " + waits_for;
        settled = false;
        all.push_back(std::move(st));
        continue;
      }
      const fs::path record = root_ / job.out / kJobRecord;
      st.state = JobStatus::State::kToRun;
      if (!fs::exists(record)) {
        st.reason = fs::exists(root_ / job.out / kJobLog)
                        ? "did not finish when it last ran (it failed or was stopped; its log: " +
                              (job.out / kJobLog).string() + ")"
                        : "never run";
      } else {
        nlohmann::json rec;
        try {
          rec = nlohmann::json::parse(read_file(record));
        } catch (const std::exception&) {
          rec = nullptr;
        }
        const nlohmann::json now = key_parts(job, inputs);
        if (!rec.is_object()) {
          st.reason = "its record " + (job.out / kJobRecord).string() + " is unreadable";
        } else if (rec.value("key", "") == sha256_hex(now.dump())) {
          st.state = JobStatus::State::kUpToDate;
          st.seconds = rec.value("seconds", 0.0);
          st.cpu_seconds = rec.value("cpu_seconds", -1.0);
          st.date = rec.value("date", "");
        } else {
          // What changed, in the order a user would look for it. Records written before
          // --status existed hold only the code and the command line of the key's parts.
          const bool itemized = rec.contains("inputs");
          auto part = [](const nlohmann::json& j, const char* name) { return j.value(name, nlohmann::json()); };
          const std::string modules = changed_modules(rec.value("code", nlohmann::json::object()), now["code"]);
          if (!modules.empty()) st.reason = "code changed: " + modules;
          else if (part(rec, "args") != now["args"]) st.reason = "command line changed";
          else if (itemized && part(rec, "config") != part(now, "config"))
            st.reason = "what it reads of the configuration file changed";
          else if (itemized && part(rec, "files") != part(now, "files"))
            st.reason = "an input file changed";
          else if (itemized && rec["inputs"] != now["inputs"]) {
            std::string deps;
            for (const auto& d : stage.depends_on) deps += (deps.empty() ? "'" : ", '") + d + "'";
            st.reason = "the outputs of stage " + deps + " changed";
          } else {
            st.reason = "its key changed (configuration, input files or the outputs of earlier stages)";
          }
        }
      }
      if (st.state != JobStatus::State::kUpToDate) settled = false;
      all.push_back(std::move(st));
    }
    if (!settled) unsettled.push_back(stage.name);
  }
  return all;
}

std::vector<StageReport> Pipeline::run(int workers) {
  workers = std::max(1, workers);
  const RunLock lock(root_);
  // The temporaries of writes that killed runs and jobs left anywhere in the run folder (a
  // job's own command cleans only its folder and the one below, and only when it reruns).
  if (const std::size_t n = remove_stale_temporaries(root_, 8))
    spdlog::info("run: removed {} temporary file(s) of killed earlier runs", n);
  const StopSignals stop_signals;
  const HeldExecutable held(executable_);
  // argv[0] of the jobs: the executable's path (resolved when it is /proc/self/exe).
  std::error_code link_error;
  const fs::path resolved =
      fs::is_symlink(executable_, link_error) ? fs::read_symlink(executable_, link_error) : executable_;
  const std::string argv0 = (link_error ? executable_ : resolved).string();
  double total_cost = 0.0;
  for (const auto& s : stages_)
    for (const auto& j : s.jobs) total_cost += j.cost;
  double done_cost = 0.0;
  const auto t_start = std::chrono::steady_clock::now();
  auto since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  // Time-left estimate: the costs are guesses in seconds; once jobs have run, the measured
  // seconds per unit of cost rescale them (a slower machine scales every guess alike). A
  // running job counts as done in proportion to its time so far (at most its whole cost),
  // and the work left is shared by the workers.
  double ran_cost = 0.0, ran_seconds = 0.0;
  auto rate = [&] { return ran_cost > 0.0 ? ran_seconds / ran_cost : 1.0; };
  auto eta = [&](double running_credit) {
    const double left = std::max(0.0, total_cost - done_cost - running_credit) * rate();
    return Progress::format_duration(left / workers);
  };

  std::vector<StageReport> reports;
  int stage_no = 0;
  for (const auto& stage : stages_) {
    ++stage_no;
    StageReport rep;
    rep.name = stage.name;
    const auto stage_start = std::chrono::steady_clock::now();
    // The key of every job, from the outputs of the earlier stages as they are now (digested
    // once for the stage: they do not change while it runs).
    struct Todo {
      const Job* job;
      nlohmann::json parts;  // what its key is the SHA-256 of
      std::string key;
    };
    const std::string inputs = stage_inputs_digest(stage);
    std::vector<Todo> todo;
    for (const auto& job : stage.jobs) {
      nlohmann::json parts = key_parts(job, inputs);
      std::string key = sha256_hex(parts.dump());
      if (recorded_key(job) == key) {
        ++rep.jobs_skipped;
        done_cost += job.cost;
      } else {
        todo.push_back({&job, std::move(parts), std::move(key)});
      }
    }
    // Longest first (by the cost guesses; equal costs keep their order): with more jobs than
    // workers this is the classic LPT schedule, and a long job that started last would
    // otherwise run alone on one worker while the others idle.
    std::stable_sort(todo.begin(), todo.end(),
                     [](const Todo& a, const Todo& b) { return a.job->cost > b.job->cost; });
    spdlog::info("stage {}/{} '{}': {} job(s) to run, {} up to date", stage_no, stages_.size(),
                 stage.name, todo.size(), rep.jobs_skipped);

    struct Running {
      const Todo* todo;
      const Job* job;
      std::chrono::steady_clock::time_point start;
    };
    std::map<pid_t, Running> running;
    auto last_beat = std::chrono::steady_clock::now();
    std::string failure;
    int failed_jobs = 0;
    std::size_t next = 0;
    // A failed job does not stop the others of its stage (they are independent, like
    // `make -k`): an hour of envelopes is not lost to one state that would not relax. The run
    // stops after the stage.
    while ((next < todo.size() || !running.empty()) && !g_stop_signal) {
      while (next < todo.size() && static_cast<int>(running.size()) < workers && !g_stop_signal) {
        const Todo& t = todo[next++];
        const Job& job = *t.job;
        const fs::path out = root_ / job.out;
        create_output_directories(out);
        std::error_code ec;
        fs::remove(out / kJobRecord, ec);
        const pid_t pid = spawn_job(held.path(), argv0, job.args, root_, job.out, fs::absolute(out / kJobLog));
        running[pid] = {&t, &job, std::chrono::steady_clock::now()};
        spdlog::info("  start  {}", job.label);
      }
      // Wait for a job to end, printing every heartbeat_s a progress line: the running jobs,
      // their time so far, the last line of each job's own log (its progress display), and
      // the overall estimate. Long single jobs (a 20-minute sample) stay visible this way.
      int status = 0;
      pid_t pid = 0;
      // wait4: also the job's CPU time (user + system, of all its threads and of the
      // processes it waited for), which unlike the wall time does not grow when the machine
      // is shared or the run is stopped for a while (SIGSTOP).
      struct rusage usage {};
      while ((pid = ::wait4(-1, &status, WNOHANG, &usage)) == 0 && !g_stop_signal) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (std::chrono::steady_clock::now() - last_beat < std::chrono::duration<double>(heartbeat_s_))
          continue;
        last_beat = std::chrono::steady_clock::now();
        double credit = 0.0;
        for (const auto& [p, r] : running) {
          (void)p;
          const double secs =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
          credit += std::min(r.job->cost, secs / rate());
        }
        for (const auto& [p, r] : running) {
          (void)p;
          const double secs =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
          spdlog::info("  ...    {} running {} | overall {:.0f}%, elapsed {}, left {}{}", r.job->label,
                       Progress::format_duration(secs),
                       total_cost > 0 ? std::min(100.0, 100.0 * (done_cost + credit) / total_cost) : 100.0,
                       Progress::format_duration(since_start()), eta(credit),
                       last_log_line(root_ / r.job->out / kJobLog));
        }
      }
      if (pid < 0) break;
      if (pid == 0) continue;  // a stop signal: handled after the loop
      auto it = running.find(pid);
      if (it == running.end()) continue;
      const Running r = it->second;
      running.erase(it);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
      const fs::path out = root_ / r.job->out;
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code == 0) {
        // The record: the key, the parts it is made of (so that status() can say which
        // changed; "out" is the folder itself), and what the run cost.
        nlohmann::json record = r.todo->parts;
        record.erase("out");
        record["key"] = r.todo->key;
        record["label"] = r.job->label;
        record["seconds"] = secs;
        record["cpu_seconds"] = cpu_seconds(usage);
        record["date"] = utc_timestamp();
        write_file_atomic(out / kJobRecord, record.dump(2) + "\n");
        ++rep.jobs_run;
        done_cost += r.job->cost;
        ran_cost += r.job->cost;
        ran_seconds += secs;
        spdlog::info("  done   {} ({:.1f} s) | overall {:.0f}%, elapsed {}, left {}", r.job->label,
                     secs, total_cost > 0 ? 100.0 * done_cost / total_cost : 100.0,
                     Progress::format_duration(since_start()), eta(0.0));
      } else {
        // Every failed job is logged; the error names the first and counts the others.
        spdlog::error("  FAILED {}: exit code {}, see {}", r.job->label, code,
                      (out / kJobLog).string());
        if (failure.empty())
          failure = "stage '" + stage.name + "', job '" + r.job->label + "' failed with exit code " +
                    std::to_string(code) + " (log: " + (out / kJobLog).string() + ")";
        ++failed_jobs;
      }
    }
    if (g_stop_signal) {
      std::vector<pid_t> pids;
      for (const auto& [p, r] : running) pids.push_back(p);
      stop_jobs_and_die(static_cast<int>(g_stop_signal), pids);
    }
    rep.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start).count();
    reports.push_back(rep);
    if (!failure.empty()) {
      if (failed_jobs > 1)
        failure += " and " + std::to_string(failed_jobs - 1) + " more job(s) of the stage failed (see the log)";
      throw ComputationError(failure + "; finished jobs are kept and skipped on the next run");
    }
  }
  return reports;
}

}  // namespace soilprobe::pipeline

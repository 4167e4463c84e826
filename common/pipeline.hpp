// A resumable pipeline of stages, each a set of independent jobs, each job one run of a
// `soilprobe` subcommand in its own output folder (the main job `soilprobe run`,
// docs/pipeline.md).
//
// Resumability and skipping work like a build system's:
//  * a job's KEY is the SHA-256 of its command line (output paths relative to the run
//    folder), the fingerprints of the code modules its subcommand runs (Job::code,
//    common/code_fingerprint.hpp: the SHA-256 of each module's source files at build time),
//    what it reads of the configuration file (Job::config_digest), the checksums of its
//    input files and of every file of the stages it depends on. The tool version (git
//    describe) is NOT part of it: a commit that changes only docs or tests reruns nothing,
//    one that changes a module (say the DEM engine) reruns the jobs that run it and, through
//    their new output files, what depends on them;
//  * when a job finishes with exit code 0 its key is written (atomically) to
//    <job out>/.job.json (with the fingerprints it was made with, the parts of the key, and
//    the job's wall and CPU seconds); a rerun skips every job
//    whose recorded key equals its current key, so a stage whose code, inputs and
//    configuration did not change costs nothing, and a killed run resumes at the first
//    unfinished job;
//  * a job that fails does not stop the other jobs of its stage; the pipeline stops after
//    the stage, naming the failed jobs; what finished stays finished (and is skipped next
//    time).
// Jobs of one stage run in parallel on `workers` processes, the longest (Job::cost) first.
// Progress per stage and overall, with an estimate of the time left, goes to the log.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace soilprobe::pipeline {

/// One run of the executable: `executable args... --out OUT`, started in the run folder (so
/// relative paths in `args` and `out` are relative to it).
struct Job {
  std::string label;              ///< e.g. "biaxial lateral=160kPa"
  std::vector<std::string> args;  ///< subcommand and options, without --out
  std::filesystem::path out;      ///< relative to the run folder
  double cost = 1.0;              ///< expected seconds (a guess): time-left estimate, start order
  /// Files outside the run folder whose content the job reads: their checksums are part of
  /// the job's key.
  std::vector<std::filesystem::path> input_files;
  /// The code modules the job's subcommand runs (soilprobe::subcommand_code): their
  /// fingerprints are part of the job's key. At least one.
  std::vector<std::string> code;
  /// What the job reads of the configuration file (cli::config_digest: the top-level keys
  /// and its subcommand's table), part of the key when not empty: an edit elsewhere in the
  /// file does not rerun the job.
  std::string config_digest;
};

struct Stage {
  std::string name;
  std::vector<Job> jobs;
  std::vector<std::string> depends_on;  ///< names of earlier stages whose files are inputs
};

/// What `run` would do with one job now (Pipeline::status): the dry run of `soilprobe run
/// --status`, which computes nothing.
struct JobStatus {
  enum class State {
    kUpToDate,  ///< its recorded key equals its current key: run() skips it
    kToRun,     ///< run() would run it (reason says why)
    kWaiting,   ///< a stage it depends on has jobs to run: its key is known only after them
  };
  State state = State::kToRun;
  std::string stage;
  std::string label;
  std::filesystem::path out;  ///< relative to the run folder
  double cost = 1.0;          ///< Job::cost
  /// kToRun: why ("never run", "code changed: dem", ...); kWaiting: the stages it waits for.
  std::string reason;
  double seconds = 0.0;  ///< kUpToDate: the seconds the job took when it ran (wall time)
  /// kUpToDate: its CPU time (user + system) when it ran; -1 for records without it.
  double cpu_seconds = -1.0;
  std::string date;      ///< kUpToDate: when it finished (UTC, ISO 8601)
};

struct StageReport {
  std::string name;
  int jobs_run = 0;
  int jobs_skipped = 0;
  double seconds = 0.0;
};

/// The fingerprint of a code module of the executable (soilprobe::code_fingerprint for the
/// running soilprobe, which is also what the jobs run); throws for an unknown module.
using CodeFingerprint = std::function<std::string(const std::string& module)>;

class Pipeline {
 public:
  /// `root` is the run folder; `executable` the program every job runs, `code` the
  /// fingerprints of its modules. run() opens the executable when it starts and starts every
  /// job from that open file, so replacing the file during a run (a rebuild) does not change
  /// what the jobs run; `soilprobe run` passes /proc/self/exe, the file it runs itself.
  Pipeline(std::filesystem::path root, std::filesystem::path executable, CodeFingerprint code);

  /// Appends a stage; its dependencies must already be added and every job must name known
  /// code modules (throws std::invalid_argument).
  void add_stage(Stage stage);
  const std::vector<Stage>& stages() const { return stages_; }

  /// The current key of a job (see the file comment).
  std::string job_key(const Stage& stage, const Job& job) const;

  /// What run() would do with every job, in stage order, without running anything.
  std::vector<JobStatus> status() const;
  /// Whether a run works in the folder now: run() or a job it started (also one left over
  /// from a killed run) holds the folder's lock, <root>/.run.lock.
  bool in_use() const;

  /// Runs every stage in order; returns one report per stage. Throws ComputationError
  /// naming the stage, the job, its exit code and its log file when a job fails, and when
  /// the folder is in use (in_use()). On SIGINT, SIGTERM or SIGHUP it starts no more jobs,
  /// stops the running ones (SIGTERM, SIGKILL after 10 s), waits for them and then dies by
  /// the same signal; finished jobs stay finished.
  std::vector<StageReport> run(int workers);

  /// Seconds between the progress lines printed while jobs run (default 30).
  void set_heartbeat(double seconds) { heartbeat_s_ = seconds; }

 private:
  std::string stage_inputs_digest(const Stage& stage) const;
  /// What the key of a job is the SHA-256 of (its JSON dump), given the digest of the
  /// outputs of its stage's dependencies (stage_inputs_digest); recorded in .job.json, so
  /// that status() can say which part changed.
  nlohmann::json key_parts(const Job& job, const std::string& inputs_digest) const;
  /// The key in a job's record; "" when there is none or it is unreadable.
  std::string recorded_key(const Job& job) const;
  std::filesystem::path root_;
  std::filesystem::path executable_;
  CodeFingerprint code_;
  std::vector<Stage> stages_;
  double heartbeat_s_ = 30.0;
};

/// SHA-256 over the names and contents of every regular file below `dir` (sorted by
/// path, bookkeeping files starting with '.' excluded); "" if the folder does not exist.
std::string directory_digest(const std::filesystem::path& dir);

}  // namespace soilprobe::pipeline

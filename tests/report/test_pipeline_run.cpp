// The main job end to end (issue 8): `soilprobe run --quick` is killed once its first stage
// has finished, resumed without recomputing that stage, finishes with the report, and a
// third run skips every job.
//
// The kill is what a user's Ctrl-C or a lost machine does: the whole process group (the
// pipeline and the job it runs) is killed with SIGKILL, so nothing can clean up.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "common/atomic_file.hpp"
#include "helpers.hpp"

namespace fs = std::filesystem;
using soilprobe::test::fresh_dir;
using soilprobe::test::run_shell;
using soilprobe::test::slurp;
using soilprobe::test::soilprobe_exe;

namespace {

/// Starts `soilprobe run --quick --out dir` in a new process group, output to `log`.
pid_t start_run(const fs::path& dir, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string exe = soilprobe_exe();
    const std::string out = dir.string();
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    (void)f;
    ::dup2(1, 2);
    ::execl(exe.c_str(), exe.c_str(), "run", "--quick", "--out", out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  ::setpgid(pid, pid);  // also here: no race with the child's own call
  return pid;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

TEST(PipelineRun, QuickRunIsKilledResumedAndThenUpToDate) {
  const fs::path dir = fresh_dir("pipeline_quick");
  const fs::path run = dir / "run";

  // 1. Start, wait for the first stage to finish, kill everything.
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_run(run, dir / "first.log");
  const fs::path sample_record = run / "sample" / ".job.json";
  while (!fs::exists(sample_record) && seconds_since(t0) < 600) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      FAIL() << "the run ended before its first stage finished:\n" << slurp(dir / "first.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(fs::exists(sample_record)) << "no stage finished in 10 min:\n" << slurp(dir / "first.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the next job start
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(run / "report" / "index.html"));
  const std::string sample_key = slurp(sample_record);

  // 1b. The dry run of the killed run (`--status`): the sample is up to date, the DEM jobs
  // are to run (the one that was killed "did not finish"), the later stages wait; it runs
  // nothing and writes no record.
  const auto dry = run_shell(soilprobe_exe() + " run --quick --status --out '" + run.string() + "' 2>&1");
  ASSERT_EQ(dry.code, 0) << dry.output;
  EXPECT_NE(dry.output.find(": 1 up to date ("), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("up to date  sample n=25 seed=1 ("), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("to run      DEM "), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("waiting     calibration: after stage 'dem'"), std::string::npos) << dry.output;
  EXPECT_EQ(slurp(sample_record), sample_key);
  EXPECT_FALSE(fs::exists(run / "calibration")) << dry.output;

  // 2. Resume: the sample is not recomputed, everything else runs, the report is written.
  const auto t1 = std::chrono::steady_clock::now();
  const auto second = run_shell(soilprobe_exe() + " run --quick --out '" + run.string() + "' 2>&1");
  const double resume_seconds = seconds_since(t1);
  ASSERT_EQ(second.code, 0) << second.output;
  EXPECT_NE(second.output.find("'sample': 0 job(s) to run, 1 up to date"), std::string::npos)
      << second.output;
  EXPECT_EQ(slurp(sample_record), sample_key) << "the finished sample stage was run again";
  for (const char* stage : {"dem", "calibrate", "drive", "report"})
    EXPECT_NE(second.output.find(std::string("'") + stage + "'"), std::string::npos) << stage;
  const fs::path report = run / "report" / "index.html";
  ASSERT_TRUE(fs::exists(report)) << second.output;
  const std::string html = slurp(report);
  EXPECT_NE(html.find("data-section-errors='0'"), std::string::npos);
  EXPECT_NE(html.find("<img "), std::string::npos);
  EXPECT_EQ(html.find("Not in this run: calibration/params.json"), std::string::npos);
  // No temporary file of a killed write is left anywhere in the run folder.
  for (auto it = fs::recursive_directory_iterator(run); it != fs::recursive_directory_iterator(); ++it)
    EXPECT_FALSE(soilprobe::is_temporary_name(it->path().filename().string())) << it->path();
  // Progress per stage and overall, with a time-left estimate.
  EXPECT_NE(second.output.find("overall"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("left"), std::string::npos) << second.output;
  std::printf("quick run: killed after the first stage at %.1f s; the resumed run took %.1f s\n",
              seconds_since(t0) - resume_seconds, resume_seconds);

  // 3. Rerun: every job is up to date, nothing changes.
  const auto report_before = fs::last_write_time(report);
  const auto third = run_shell(soilprobe_exe() + " run --quick --out '" + run.string() + "' 2>&1");
  ASSERT_EQ(third.code, 0) << third.output;
  EXPECT_NE(third.output.find("(0 jobs run,"), std::string::npos) << third.output;
  EXPECT_EQ(fs::last_write_time(report), report_before);
  const auto done = run_shell(soilprobe_exe() + " run --quick --status --out '" + run.string() + "' 2>&1");
  ASSERT_EQ(done.code, 0) << done.output;
  EXPECT_NE(done.output.find(" 0 to run, 0 waiting for earlier stages"), std::string::npos) << done.output;
  EXPECT_NE(done.output.find("time left: about 00:00"), std::string::npos) << done.output;
}

// Bad options of the pipeline stop it before any job starts, naming the option.
// The relaxation limit of the DEM experiments is a run option (and [run] key): out of its
// range it is refused, naming the option, before any job starts.
TEST(PipelineRun, ABadRelaxationLimitIsRefusedBeforeAnyJob) {
  const fs::path dir = fresh_dir("pipeline_bad_relax_max");
  const auto r = run_shell(soilprobe_exe() + " run --relax-max 0 --out " + (dir / "run").string() + " 2>&1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("relax-max"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "sample")) << "no job may have started";
}

TEST(PipelineRun, ABadStairStepIsRefusedBeforeAnyJob) {
  const fs::path dir = fresh_dir("pipeline_bad_steps");
  const auto r = run_shell(soilprobe_exe() + " run --stair-steps 0.2,0.8 --out " + (dir / "run").string() +
                           " 2>&1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--stair-steps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.8"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "sample")) << "no job may have started";
}

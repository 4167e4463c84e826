// The resumable pipeline: jobs run once, skip when nothing changed, rerun when their
// configuration, inputs or code change, and a failed run resumes without redoing finished
// jobs. The code fingerprints are injected here; their build-time computation is tested by
// tests/common/test_code_fingerprint.cmake (ctest -R Pipeline.CodeFingerprint).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <thread>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/atomic_file.hpp"
#include "common/code_fingerprint.hpp"
#include "common/error.hpp"
#include "common/pipeline.hpp"

using namespace soilprobe;
using namespace soilprobe::pipeline;
namespace fs = std::filesystem;

namespace {

// A stand-in for the soilprobe executable: `fake NAME VALUE --out DIR` appends NAME to
// calls.txt (so the test counts runs), writes DIR/result.txt = VALUE, and fails if the
// file FAIL_<NAME> exists in the run folder; if REPLACE_<NAME> exists, it is renamed over
// the stand-in itself (what a rebuild does to build/bin/soilprobe).
struct Fixture {
  fs::path root;
  fs::path exe;
  Fixture() {
    root = fs::temp_directory_path() / ("soilprobe_pipeline_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    fs::create_directories(root);
    exe = root / "fake.sh";
    write_file_atomic(exe, "#!/bin/sh\nroot='" + root.string() +
                               "'\necho \"$1\" >> \"$root/calls.txt\"\n"
                               "[ -e \"$root/FAIL_$1\" ] && exit 7\n"
                               "[ -e \"$root/REPLACE_$1\" ] && mv \"$root/REPLACE_$1\" \"$root/fake.sh\"\n"
                               "mkdir -p \"$4\" && printf '%s' \"$2\" > \"$4/result.txt\"\n");
    fs::permissions(exe, fs::perms::owner_all);
  }
  int calls(const std::string& name) const {
    std::ifstream in(root / "calls.txt");
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line == name;
    return n;
  }
  // The code fingerprints the pipelines made by make() see: edit them to "change the code".
  std::map<std::string, std::string> code{{"common", "c1"},      {"dem", "d1"},
                                          {"calibration", "k1"}, {"constitutive", "m1"},
                                          {"fem_demo", "f1"},    {"app", "a1"}};
  CodeFingerprint fingerprints() const {
    return [table = code](const std::string& m) {
      const auto it = table.find(m);
      if (it == table.end()) throw std::invalid_argument("unknown code module '" + m + "'");
      return it->second;
    };
  }
  // Stage a runs common+dem; b1 and b3 common+calibration, b2 common+constitutive.
  Pipeline make(const std::string& value_a = "1") const {
    Pipeline p(root, exe, fingerprints());
    p.add_stage({"a", {{"a", {"a", value_a}, "a", 1.0, {root / "cfg.toml"}, {"common", "dem"}, ""}}, {}});
    p.add_stage({"b",
                 {{"b1", {"b1", "x"}, "b/1", 1.0, {}, {"common", "calibration"}, ""},
                  {"b2", {"b2", "y"}, "b/2", 1.0, {}, {"common", "constitutive"}, ""},
                  {"b3", {"b3", "z"}, "b/3", 1.0, {}, {"calibration", "common"}, ""}},
                 {"a"}});
    return p;
  }
};

}  // namespace

TEST(Pipeline, RunsEveryJobOnceThenSkipsEverything) {
  Fixture f;
  auto reports = f.make().run(2);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[1].jobs_run, 3);
  EXPECT_EQ(read_file(f.root / "b/2/result.txt"), "y");
  reports = f.make().run(2);
  EXPECT_EQ(reports[0].jobs_skipped, 1);
  EXPECT_EQ(reports[1].jobs_skipped, 3);
  EXPECT_EQ(f.calls("a"), 1);
  EXPECT_EQ(f.calls("b2"), 1);
}

TEST(Pipeline, AChangedConfigurationRerunsTheStageAndEverythingDownstream) {
  Fixture f;
  f.make("1").run(1);
  f.make("2").run(1);  // a's arguments changed -> a reruns; its output changed -> b reruns
  EXPECT_EQ(f.calls("a"), 2);
  EXPECT_EQ(f.calls("b1"), 2);
  f.make("2").run(1);
  EXPECT_EQ(f.calls("a"), 2);
  EXPECT_EQ(f.calls("b1"), 2);
}

TEST(Pipeline, AChangedInputFileRerunsTheJob) {
  Fixture f;
  write_file_atomic(f.root / "cfg.toml", "n = 1\n");
  f.make().run(1);
  f.make().run(1);
  EXPECT_EQ(f.calls("a"), 1);
  write_file_atomic(f.root / "cfg.toml", "n = 2\n");  // same arguments, new configuration
  f.make().run(1);
  EXPECT_EQ(f.calls("a"), 2);
}

TEST(Pipeline, AJobRerunsWhenWhatItReadsOfTheConfigurationChanges) {
  Fixture f;
  auto make = [&](const std::string& digest_b1) {
    Pipeline p(f.root, f.exe, f.fingerprints());
    p.add_stage({"b",
                 {{"b1", {"b1", "x"}, "b/1", 1.0, {}, {"common"}, digest_b1},
                  {"b2", {"b2", "y"}, "b/2", 1.0, {}, {"common"}, "same"}},
                 {}});
    return p;
  };
  make("one").run(1);
  make("one").run(1);
  EXPECT_EQ(f.calls("b1"), 1);
  make("two").run(1);  // b1's part of the configuration changed, b2's did not
  EXPECT_EQ(f.calls("b1"), 2);
  EXPECT_EQ(f.calls("b2"), 1);
}

TEST(Pipeline, AnUnchangedOutputDoesNotRerunDownstream) {
  Fixture f;
  f.make("1").run(1);
  fs::remove(f.root / "a" / ".job.json");  // a reruns, but writes the same file
  f.make("1").run(1);
  EXPECT_EQ(f.calls("a"), 2);
  EXPECT_EQ(f.calls("b1"), 1);
}

TEST(Pipeline, EveryFailedJobOfAStageIsCounted) {
  Fixture f;
  write_file_atomic(f.root / "FAIL_b1", "");
  write_file_atomic(f.root / "FAIL_b3", "");
  try {
    f.make().run(3);  // b1, b2, b3 run side by side; two of them fail
    FAIL() << "expected the failing jobs to stop the run";
  } catch (const ComputationError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("'b1'") != std::string::npos || m.find("'b3'") != std::string::npos) << m;
    EXPECT_NE(m.find("and 1 more job(s) of the stage failed"), std::string::npos) << m;
  }
  EXPECT_EQ(f.calls("b2"), 1);  // finished, and kept
}

TEST(Pipeline, AFailedJobStopsTheRunAfterItsStageAndTheRerunResumes) {
  Fixture f;
  write_file_atomic(f.root / "FAIL_b2", "");
  // A third stage after b: it must not start when b failed.
  auto make = [&] {
    Pipeline p = f.make();
    p.add_stage({"c", {{"c", {"c", "w"}, "c", 1.0, {}, {"common"}, ""}}, {"b"}});
    return p;
  };
  try {
    make().run(1);
    FAIL() << "expected the failing job to stop the run";
  } catch (const ComputationError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'b2'"), std::string::npos) << m;
    EXPECT_NE(m.find("exit code 7"), std::string::npos) << m;
  }
  EXPECT_EQ(f.calls("b1"), 1);
  EXPECT_EQ(f.calls("b3"), 1);  // the stage's other jobs ran (one worker, b3 after b2)
  EXPECT_EQ(f.calls("c"), 0);   // the next stage did not start
  fs::remove(f.root / "FAIL_b2");
  auto reports = make().run(1);
  EXPECT_EQ(reports[1].jobs_skipped, 2);  // b1, b3
  EXPECT_EQ(reports[1].jobs_run, 1);      // b2
  EXPECT_EQ(f.calls("a"), 1);
  EXPECT_EQ(f.calls("b1"), 1);
  EXPECT_EQ(f.calls("b3"), 1);
  EXPECT_EQ(f.calls("c"), 1);
}

// `run --status`: what a run would do with each job and why, computing nothing.
TEST(Pipeline, StatusSaysWhatARunWouldDoAndWhyAndRunsNothing) {
  using State = JobStatus::State;
  Fixture f;
  auto states = [](const std::vector<JobStatus>& st) {
    std::vector<State> s;
    for (const auto& j : st) s.push_back(j.state);
    return s;
  };
  // Nothing ran: a is to run, every job of b waits for it.
  auto st = f.make().status();
  ASSERT_EQ(st.size(), 4u);
  EXPECT_EQ(states(st), (std::vector<State>{State::kToRun, State::kWaiting, State::kWaiting, State::kWaiting}));
  EXPECT_EQ(st[0].reason, "never run");
  EXPECT_EQ(st[0].stage, "a");
  EXPECT_EQ(st[2].label, "b2");
  EXPECT_EQ(st[2].out, fs::path("b/2"));
  EXPECT_EQ(st[3].reason, "after stage 'a'");
  EXPECT_FALSE(fs::exists(f.root / "calls.txt"));

  // After a run everything is up to date, with the seconds and date of its record.
  f.make().run(2);
  st = f.make().status();
  EXPECT_EQ(states(st), std::vector<State>(4, State::kUpToDate));
  for (const auto& j : st) {
    const auto rec = nlohmann::json::parse(read_file(f.root / j.out / ".job.json"));
    EXPECT_EQ(j.seconds, rec.at("seconds").get<double>()) << j.label;
    EXPECT_EQ(j.date, rec.at("date").get<std::string>()) << j.label;
    EXPECT_FALSE(j.date.empty());
  }

  // A code change reruns the jobs that run the module, and status names it.
  f.code["calibration"] = "k2";
  st = f.make().status();
  EXPECT_EQ(states(st), (std::vector<State>{State::kUpToDate, State::kToRun, State::kUpToDate, State::kToRun}));
  EXPECT_EQ(st[1].reason, "code changed: calibration");
  f.code["calibration"] = "k1";

  // A changed command line of a: a reruns, and b waits for its outputs.
  st = f.make("2").status();
  EXPECT_EQ(states(st), (std::vector<State>{State::kToRun, State::kWaiting, State::kWaiting, State::kWaiting}));
  EXPECT_EQ(st[0].reason, "command line changed");

  // A changed input file of a (its key holds the file's checksum).
  write_file_atomic(f.root / "cfg.toml", "x = 1\n");
  st = f.make().status();
  EXPECT_EQ(st[0].reason, "an input file changed");
  fs::remove(f.root / "cfg.toml");

  // New outputs of stage a (edited by hand here): a stays up to date, b is to run.
  write_file_atomic(f.root / "a" / "result.txt", "edited");
  st = f.make().status();
  EXPECT_EQ(states(st), (std::vector<State>{State::kUpToDate, State::kToRun, State::kToRun, State::kToRun}));
  EXPECT_EQ(st[1].reason, "the outputs of stage 'a' changed");

  // A job that failed has a log and no record.
  write_file_atomic(f.root / "FAIL_b2", "");
  EXPECT_THROW(f.make().run(1), ComputationError);
  st = f.make().status();
  EXPECT_EQ(states(st), (std::vector<State>{State::kUpToDate, State::kUpToDate, State::kToRun, State::kUpToDate}));
  EXPECT_NE(st[2].reason.find("did not finish when it last ran"), std::string::npos) << st[2].reason;
  EXPECT_NE(st[2].reason.find("b/2/.log.txt"), std::string::npos) << st[2].reason;

  // An unreadable record.
  write_file_atomic(f.root / "b" / "1" / ".job.json", "{not json");
  st = f.make().status();
  EXPECT_EQ(st[1].state, State::kToRun);
  EXPECT_NE(st[1].reason.find("unreadable"), std::string::npos) << st[1].reason;

  // status() ran nothing: the only runs are those of the two run() calls (a once; stage b
  // twice, the second time because of the edited output of a, when b2 failed).
  EXPECT_EQ(f.calls("a"), 1);
  EXPECT_EQ(f.calls("b1"), 2);
  EXPECT_EQ(f.calls("b2"), 2);
}

// A rebuild during a long run replaces the executable's file; the jobs started after it
// still run the file the run started with (their keys hold its code fingerprints).
TEST(Pipeline, AnExecutableReplacedDuringTheRunDoesNotChangeWhatItsJobsRun) {
  Fixture f;
  write_file_atomic(f.root / "REPLACE_a", "#!/bin/sh\necho replaced >> '" + (f.root / "calls.txt").string() +
                                              "'\nexit 9\n");
  fs::permissions(f.root / "REPLACE_a", fs::perms::owner_all);
  const auto reports = f.make().run(2);  // job a replaces the file; stage b runs after it
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[1].jobs_run, 3);
  EXPECT_FALSE(fs::exists(f.root / "REPLACE_a"));
  EXPECT_EQ(f.calls("replaced"), 0);
  EXPECT_EQ(f.calls("b2"), 1);
  EXPECT_EQ(read_file(f.root / "b/2/result.txt"), "y");
  // The next run starts from the new file.
  fs::remove(f.root / "b/1/.job.json");
  EXPECT_THROW(f.make().run(1), ComputationError);
  EXPECT_EQ(f.calls("replaced"), 1);
}

namespace {

// A pipeline of one stage with one job, "slow", whose stand-in writes its pid to pid_slow
// and then sleeps for 60 s while the file SLOW exists in the run folder.
struct SlowJob {
  Fixture f;
  fs::path script = f.root / "slow.sh";
  SlowJob() {
    write_file_atomic(script, "#!/bin/sh\nroot='" + f.root.string() +
                                  "'\necho $$ > \"$root/pid_$1.new\" && mv \"$root/pid_$1.new\" \"$root/pid_$1\"\n"
                                  "[ -e \"$root/SLOW\" ] && exec sleep 60\n"
                                  "mkdir -p \"$4\" && printf done > \"$4/result.txt\"\n");
    fs::permissions(script, fs::perms::owner_all);
    write_file_atomic(f.root / "SLOW", "");
  }
  Pipeline make() const {
    Pipeline p(f.root, script, f.fingerprints());
    p.add_stage({"s", {{"slow", {"slow", "1"}, "s", 1.0, {}, {"common"}, ""}}, {}});
    return p;
  }
  // Runs the pipeline in a child process; returns its pid once the job has started.
  pid_t start() const {
    const pid_t child = ::fork();
    if (child == 0) {
      try {
        make().run(1);
      } catch (...) {
        std::_Exit(3);
      }
      std::_Exit(0);
    }
    for (int k = 0; k < 200 && !fs::exists(f.root / "pid_slow"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return child;
  }
  pid_t job_pid() const { return std::stoi(read_file(f.root / "pid_slow")); }
};

bool alive(pid_t pid) { return ::kill(pid, 0) == 0; }

}  // namespace

// `kill <pipeline>` (SIGTERM) stops its running jobs too and the pipeline dies by the
// signal; before, the jobs ran on as orphans, writing into the run folder.
TEST(Pipeline, AStopSignalStopsTheRunningJobsAndTheRunDiesByIt) {
  SlowJob s;
  const pid_t child = s.start();
  ASSERT_TRUE(fs::exists(s.f.root / "pid_slow")) << "the job did not start";
  const pid_t job = s.job_pid();
  EXPECT_TRUE(alive(job));
  ASSERT_EQ(::kill(child, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(alive(job)) << "the job outlived the pipeline";
  EXPECT_FALSE(fs::exists(s.f.root / "s" / ".job.json"));
  EXPECT_FALSE(s.make().in_use());
}

// While any job of a run is alive (also one orphaned by a SIGKILL of the pipeline), a second
// run on the same folder is refused, and status() says the folder is in use.
TEST(Pipeline, ASecondRunIsRefusedWhileAnyJobOfTheFirstRuns) {
  // This test process adopts the orphan (a subreaper), so that it can reap it below
  // whatever the container's init does with orphans.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  struct NoSubreaper {
    ~NoSubreaper() { ::prctl(PR_SET_CHILD_SUBREAPER, 0); }
  } restore;
  SlowJob s;
  const pid_t child = s.start();
  ASSERT_TRUE(fs::exists(s.f.root / "pid_slow")) << "the job did not start";
  const pid_t job = s.job_pid();
  EXPECT_TRUE(s.make().in_use());
  try {
    s.make().run(1);
    FAIL() << "a second run on a folder in use";
  } catch (const ComputationError& e) {
    EXPECT_NE(std::string(e.what()).find("is in use"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".run.lock"), std::string::npos) << e.what();
  }
  // SIGKILL cannot be handled: the job is orphaned and keeps the folder locked.
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(alive(job));
  EXPECT_TRUE(s.make().in_use());
  EXPECT_THROW(s.make().run(1), ComputationError);
  // Once the orphan has ended, the folder is free and the job runs again.
  ::kill(job, SIGKILL);
  ASSERT_EQ(::waitpid(job, &status, 0), job);
  ASSERT_FALSE(alive(job));
  EXPECT_FALSE(s.make().in_use());
  fs::remove(s.f.root / "SLOW");
  const auto reports = s.make().run(1);
  EXPECT_EQ(reports[0].jobs_run, 1);
  EXPECT_EQ(read_file(s.f.root / "s" / "result.txt"), "done");
}

// A job's record holds its wall time and its CPU time (wait4), which a stopped or shared
// machine does not inflate: a job that sleeps has wall time and almost no CPU time.
TEST(Pipeline, AJobRecordHoldsItsWallAndCpuSeconds) {
  Fixture f;
  const fs::path script = f.root / "work.sh";
  write_file_atomic(script,
                    "#!/bin/sh\n"
                    "if [ \"$1\" = busy ]; then i=0; while [ $i -lt 1000000 ]; do i=$((i+1)); done; fi\n"
                    "if [ \"$1\" = idle ]; then sleep 0.6; fi\n"
                    "mkdir -p \"$4\" && printf '%s' \"$1\" > \"$4/result.txt\"\n");
  fs::permissions(script, fs::perms::owner_all);
  Pipeline p(f.root, script, f.fingerprints());
  p.add_stage({"s",
               {{"busy", {"busy", "1"}, "busy", 1.0, {}, {"common"}, ""},
                {"idle", {"idle", "1"}, "idle", 1.0, {}, {"common"}, ""}},
               {}});
  p.run(2);
  const auto busy = nlohmann::json::parse(read_file(f.root / "busy" / ".job.json"));
  const auto idle = nlohmann::json::parse(read_file(f.root / "idle" / ".job.json"));
  EXPECT_GT(busy.at("cpu_seconds").get<double>(), 0.1);
  EXPECT_LE(busy.at("cpu_seconds").get<double>(), busy.at("seconds").get<double>() + 0.05);
  EXPECT_GE(idle.at("seconds").get<double>(), 0.6);
  EXPECT_LT(idle.at("cpu_seconds").get<double>(), 0.1);
  const auto st = p.status();
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].cpu_seconds, busy.at("cpu_seconds").get<double>());
  EXPECT_EQ(st[1].cpu_seconds, idle.at("cpu_seconds").get<double>());
}

TEST(Pipeline, TheLongestJobsOfAStageStartFirst) {
  Fixture f;
  Pipeline p(f.root, f.exe, f.fingerprints());
  p.add_stage({"s",
               {{"short", {"short", "1"}, "s/1", 1.0, {}, {"common"}, ""},
                {"long", {"long", "2"}, "s/2", 50.0, {}, {"common"}, ""},
                {"middle", {"middle", "3"}, "s/3", 5.0, {}, {"common"}, ""},
                {"short2", {"short2", "4"}, "s/4", 1.0, {}, {"common"}, ""}},
               {}});
  p.run(1);
  std::ifstream in(f.root / "calls.txt");
  std::vector<std::string> order;
  for (std::string line; std::getline(in, line);) order.push_back(line);
  EXPECT_EQ(order, (std::vector<std::string>{"long", "middle", "short", "short2"}));
}

TEST(Pipeline, UnknownDependencyIsRejected) {
  Fixture f;
  Pipeline p(f.root, f.exe, f.fingerprints());
  EXPECT_THROW(p.add_stage({"x", {}, {"nope"}}), std::invalid_argument);
}

TEST(Pipeline, AJobMustNameKnownCodeModules) {
  Fixture f;
  Pipeline p(f.root, f.exe, f.fingerprints());
  EXPECT_THROW(p.add_stage({"x", {{"x", {"x"}, "x", 1.0, {}, {}, ""}}, {}}), std::invalid_argument);
  try {
    p.add_stage({"x", {{"x", {"x"}, "x", 1.0, {}, {"common", "nope"}, ""}}, {}});
    FAIL() << "expected an unknown code module to be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(p.stages().empty());
}

TEST(Pipeline, TheKeyChangesWithTheCodeOfItsModulesOnly) {
  Fixture f;
  const Pipeline p = f.make();
  const Stage& a = p.stages()[0];
  const std::string key = p.job_key(a, a.jobs[0]);
  auto key_with = [&](const std::string& module, const std::string& fingerprint) {
    Fixture g = f;
    g.code[module] = fingerprint;
    const Pipeline q = g.make();
    return q.job_key(q.stages()[0], q.stages()[0].jobs[0]);
  };
  EXPECT_EQ(key_with("dem", "d1"), key);  // same fingerprint, same key
  EXPECT_NE(key_with("dem", "d2"), key);
  EXPECT_NE(key_with("common", "c2"), key);
  EXPECT_EQ(key_with("constitutive", "m2"), key);
  EXPECT_EQ(key_with("calibration", "k2"), key);
  EXPECT_EQ(key_with("fem_demo", "f2"), key);
  EXPECT_EQ(key_with("app", "a2"), key);
  // The order in which a job names its modules does not matter.
  const Stage& b = p.stages()[1];
  Job b3_as_b1 = b.jobs[2];
  b3_as_b1.args = b.jobs[0].args;
  b3_as_b1.out = b.jobs[0].out;
  EXPECT_EQ(p.job_key(b, b3_as_b1), p.job_key(b, b.jobs[0]));
}

TEST(Pipeline, ACodeChangeRerunsTheJobsThatRunItAndNothingElse) {
  Fixture f;
  f.make().run(1);
  f.code["fem_demo"] = "f2";  // no job runs fem_demo (think: a commit to docs/ or tests/)
  f.code["app"] = "a2";
  auto reports = f.make().run(1);
  EXPECT_EQ(reports[0].jobs_run + reports[1].jobs_run, 0);
  f.code["constitutive"] = "m2";  // b2's code only
  reports = f.make().run(1);
  EXPECT_EQ(reports[0].jobs_run, 0);
  EXPECT_EQ(reports[1].jobs_run, 1);
  EXPECT_EQ(f.calls("b2"), 2);
  EXPECT_EQ(f.calls("b1"), 1);
  f.code["dem"] = "d2";  // a reruns; it writes the same result, so b stays up to date
  reports = f.make().run(1);
  EXPECT_EQ(f.calls("a"), 2);
  EXPECT_EQ(reports[1].jobs_run, 0);
  f.code["common"] = "c2";  // every job runs common
  reports = f.make().run(1);
  EXPECT_EQ(reports[0].jobs_run, 1);
  EXPECT_EQ(reports[1].jobs_run, 3);
  // The job record says which code it was made with.
  const auto record = nlohmann::json::parse(read_file(f.root / "b/2/.job.json"));
  EXPECT_EQ(record.at("code"), (nlohmann::json{{"common", "c2"}, {"constitutive", "m2"}}));
}

// The table compiled into this build by cmake/CodeFingerprint.cmake.
TEST(Pipeline, CodeFingerprintsOfThisBuild) {
  std::set<std::string> names;
  for (const auto& m : code_modules()) {
    EXPECT_TRUE(std::regex_match(m.fingerprint, std::regex("[0-9a-f]{64}"))) << m.name;
    EXPECT_GT(m.files, 0) << m.name;
    EXPECT_EQ(code_fingerprint(m.name), m.fingerprint);
    names.insert(m.name);
  }
  for (const char* m : {"common", "pipeline", "dem", "constitutive", "calibration", "fem_demo",
                        "app", "report", "app/cmd_sample", "app/cmd_run"})
    EXPECT_EQ(names.count(m), 1u) << m;
  EXPECT_NE(code_fingerprint("dem"), code_fingerprint("common"));
  EXPECT_NE(code_fingerprint("pipeline"), code_fingerprint("common"));
  // The orchestrator's two files are the pipeline module, and only it.
  const auto pipeline = std::find_if(code_modules().begin(), code_modules().end(),
                                     [](const CodeModule& m) { return m.name == std::string("pipeline"); });
  EXPECT_EQ(pipeline->files, 2);
  EXPECT_THROW(code_fingerprint("docs"), std::invalid_argument);
  EXPECT_THROW(code_fingerprint("tests"), std::invalid_argument);
}

// subcommand_code lists, for every subcommand `soilprobe run` starts, at least the modules
// whose files its app/cmd_<name>.cpp reaches through #include lines (a header's .cpp
// counting as reached), so a new #include of another module cannot go unnoticed.
TEST(Pipeline, SubcommandCodeCoversItsIncludes) {
  const fs::path src = SOILPROBE_SOURCE_DIR;
  const std::regex include_line(R"re(^\s*#\s*include\s*"([a-z_]+)/([^"]+)")re");
  auto reached_modules = [&](const std::string& start) {
    std::set<std::string> seen{start}, modules;
    std::vector<std::string> todo{start};
    while (!todo.empty()) {
      const std::string file = todo.back();
      todo.pop_back();
      std::ifstream in(src / file);
      std::string line;
      std::smatch m;
      while (std::getline(in, line)) {
        if (!std::regex_search(line, m, include_line)) continue;
        const std::string header = m[1].str() + "/" + m[2].str();
        // common/pipeline.* is a module of its own (cmake/CodeFingerprint.cmake).
        modules.insert(header.rfind("common/pipeline.", 0) == 0 ? "pipeline" : m[1].str());
        std::vector<std::string> next{header};
        const fs::path impl = fs::path(header).replace_extension(".cpp");
        if (impl != fs::path(header)) next.push_back(impl.string());
        for (const auto& n : next)
          if (fs::exists(src / n) && seen.insert(n).second) todo.push_back(n);
      }
    }
    return modules;
  };
  for (const char* cmd : {"sample", "probe", "biaxial", "stairs", "yield", "calibrate", "drive",
                          "fem", "report"}) {
    const std::string file = std::string("app/cmd_") + cmd + ".cpp";
    ASSERT_TRUE(fs::exists(src / file)) << file;
    const auto code = subcommand_code(cmd);
    auto listed = [&](const std::string& m) {
      return std::find(code.begin(), code.end(), m) != code.end();
    };
    EXPECT_TRUE(listed("common") && listed("app") && listed("app/cmd_" + std::string(cmd))) << cmd;
    for (const auto& m : reached_modules(file)) EXPECT_TRUE(listed(m)) << cmd << " reaches " << m;
    // No job runs the orchestrator: editing it must not rerun the jobs of a study.
    EXPECT_FALSE(listed("pipeline")) << cmd;
    for (const auto& m : code) EXPECT_NO_THROW(code_fingerprint(m)) << cmd << ": " << m;
  }
  EXPECT_EQ(subcommand_code("report").back(), "report");  // make_report.py
  // What is not in the table runs, as far as anyone knows, everything.
  EXPECT_EQ(subcommand_code("no-such-command").size(), code_modules().size());
}

TEST(Pipeline, DirectoryDigestSeesContentNotBookkeeping) {
  Fixture f;
  write_file_atomic(f.root / "d/x.txt", "1");
  const std::string d1 = directory_digest(f.root / "d");
  write_file_atomic(f.root / "d/.job.json", "{}");
  EXPECT_EQ(directory_digest(f.root / "d"), d1);
  write_file_atomic(f.root / "d/x.txt", "2");
  EXPECT_NE(directory_digest(f.root / "d"), d1);
  EXPECT_EQ(directory_digest(f.root / "missing"), "");
}

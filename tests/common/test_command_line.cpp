// The executable's contract (docs/command-line.md): --version, --help per subcommand, and
// non-zero exits with a message naming the culprit for bad command lines and configs.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/atomic_file.hpp"

namespace {

struct Result {
  int code;
  std::string output;  // stdout and stderr together
};

// The output and exit code of a shell command line.
Result run_command(const std::string& cmd) {
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

Result run(const std::string& args) {
  return run_command(std::string(SOILPROBE_BIN_DIR) + "/soilprobe " + args + " 2>&1");
}

// As run(), the command given to /bin/sh as it is (stderr included).
Result run_in_shell(const std::string& script) { return run_command("sh -c \"" + script + "\" 2>&1"); }

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("soilprobe_cli_" + name);
  soilprobe::write_file_atomic(p, text);
  return p.string();
}

}  // namespace

TEST(CommandLine, VersionComesFromGitDescribe) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.output.rfind("soilprobe ", 0), 0u) << r.output;
  EXPECT_GT(r.output.size(), std::string("soilprobe \n").size());
}

TEST(CommandLine, EverySubcommandHasHelp) {
  const Result top = run("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.output.find("sample"), std::string::npos) << top.output;
  const Result r = run("sample --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("--config"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
}

// A malformed command line is bad input: exit code 2, not CLI11's own (109 for an extra
// argument, 105 for a bad value, 106 for a missing one).
TEST(CommandLine, AnUnknownOptionIsNamed) {
  const Result r = run("sample --no-such-option");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--no-such-option"), std::string::npos) << r.output;
}

TEST(CommandLine, NoSubcommandIsAnError) {
  const Result r = run("");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("subcommand"), std::string::npos) << r.output;
}

TEST(CommandLine, ABadValueNamesTheOption) {
  const Result r = run("sample --n many");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--n"), std::string::npos) << r.output;
}

TEST(CommandLine, AMissingConfigFileIsNamed) {
  const Result r = run("sample --config /nonexistent/cfg.toml");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/cfg.toml"), std::string::npos) << r.output;
}

TEST(CommandLine, ABadConfigKeyExitsWithCodeTwoAndNamesFileAndKey) {
  const std::string cfg = temp_file("badkey.toml", "[sample]\nnumber_of_grains = 5\n");
  const Result r = run("sample --config " + cfg + " --out /tmp/soilprobe_cli_out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(cfg + ":2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("number_of_grains"), std::string::npos) << r.output;
}

TEST(CommandLine, AConfigValueOutOfRangeExitsWithCodeTwo) {
  const std::string cfg = temp_file("range.toml", "n = -5\n");
  const Result r = run("sample --config " + cfg + " --out /tmp/soilprobe_cli_out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'n'"), std::string::npos) << r.output;
}

// `--seed=-1` and `--seed 18446744073709551616` were both the seed 2^64 - 1 (strtoull wraps
// and saturates): refused, named, and no sample is made.
TEST(CommandLine, ANegativeOrTooLargeSeedIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "soilprobe_cli_seed";
  std::filesystem::remove_all(dir);
  for (const std::string seed : {"--seed=-1", "--seed 18446744073709551616", "--seed 1e3"}) {
    const Result r = run("sample --n 9 " + seed + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << seed << ": " << r.output;
    EXPECT_NE(r.output.find("--seed"), std::string::npos) << seed << ": " << r.output;
    EXPECT_NE(r.output.find("non-negative integer"), std::string::npos) << seed << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir)) << seed << " made a sample";
  }
}

// A NaN in a configuration file is refused like a value out of range (exit code 2).
TEST(CommandLine, ANanInAConfigFileExitsWithCodeTwo) {
  const std::string cfg = temp_file("nan.toml", "[sample]\nvoid_ratio = nan\n");
  const Result r = run("sample --config " + cfg + " --out /tmp/soilprobe_cli_out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'void-ratio'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("finite"), std::string::npos) << r.output;
}

TEST(CommandLine, ABadLogLevelIsNamed) {
  const Result r = run("--log-level loud sample --out /tmp/soilprobe_cli_out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("loud"), std::string::npos) << r.output;
}

// `run --status` is a dry run: it lists the plan and creates no job folder.
TEST(CommandLine, RunStatusListsThePlanAndRunsNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "soilprobe_cli_run_status";
  std::filesystem::remove_all(dir);
  const Result r = run("run --quick --status --out " + dir.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("0 up to date"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stage 1/"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("to run      sample n=25 seed=1: never run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("waiting     calibration: after stage 'dem'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("time left: about"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "sample")) << "a dry run made a job folder";
}

// Output failures (docs/command-line.md): exit code 4, the message names the path and the
// system's reason, and nothing is computed first.
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("soilprobe_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// A point-driver run of a few milliseconds that writes biaxial.csv and summary.json.
const std::string kDrive = "drive biaxial --material elastic --props E=1e8,nu=0.25 --increments 50 ";

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

}  // namespace

TEST(CommandLine, AFileAsOutExitsWithCodeFourAndNamesIt) {
  const auto d = fresh_dir("out_file");
  const std::string file = (d / "results").string();
  soilprobe::write_file_atomic(file, "not a folder\n");
  const Result r = run(kDrive + "--out " + file);
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(contains(r.output, "'" + file + "' is a file, not a folder")) << r.output;
  EXPECT_EQ(soilprobe::read_file(file), "not a folder\n");
}

TEST(CommandLine, AParentOfOutThatIsAFileIsNamed) {
  const auto d = fresh_dir("parent_file");
  const std::string file = (d / "results").string();
  soilprobe::write_file_atomic(file, "x");
  const Result r = run(kDrive + "--out " + file + "/biaxial/160kPa");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(contains(r.output, "cannot create the output folder '" + file + "/biaxial/160kPa'")) << r.output;
  EXPECT_TRUE(contains(r.output, "'" + file + "' is a file, not a folder")) << r.output;
}

TEST(CommandLine, DevNullAsOutIsNamed) {
  const Result r = run(kDrive + "--out /dev/null");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(contains(r.output, "'/dev/null' is a device or special file, not a folder")) << r.output;
}

TEST(CommandLine, AnEmptyOutIsBadInput) {
  const Result r = run(kDrive + "--out ''");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--out")) << r.output;
}

// A folder without write permission (mode 0500). root writes into it anyway: as root the
// command runs as the user nobody (setpriv) on a folder nobody owns, or the test is skipped.
TEST(CommandLine, AnUnwritableFolderExitsWithCodeFourAndNamesTheReason) {
  const auto d = fresh_dir("readonly");
  const auto ro = d / "ro";
  std::filesystem::create_directories(ro);
  std::string prefix;
  if (::geteuid() == 0) {
    const std::string as_nobody = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
    if (std::system((as_nobody + std::string(SOILPROBE_BIN_DIR) + "/soilprobe --version > /dev/null 2>&1").c_str()) != 0)
      GTEST_SKIP() << "running as root, where mode 0500 does not stop a write, and the user nobody "
                      "cannot run the executable through setpriv";
    if (::chown(ro.c_str(), 65534, 65534) != 0) GTEST_SKIP() << "running as root; cannot chown " << ro;
    prefix = as_nobody;
  }
  std::filesystem::permissions(ro, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  for (const std::string& out : {ro.string(), (ro / "sub").string()}) {
    const std::string cmd = prefix + std::string(SOILPROBE_BIN_DIR) + "/soilprobe " + kDrive + "--out " + out + " 2>&1";
    const Result r = [&] {
      FILE* pipe = ::popen(cmd.c_str(), "r");
      std::string o;
      std::array<char, 4096> buf{};
      while (std::fgets(buf.data(), buf.size(), pipe)) o += buf.data();
      const int status = ::pclose(pipe);
      return Result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, o};
    }();
    EXPECT_EQ(r.code, 4) << out << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "'" + out + "'")) << r.output;
    EXPECT_TRUE(contains(r.output, "Permission denied")) << r.output;
  }
  EXPECT_TRUE(std::filesystem::is_empty(ro));
  std::filesystem::permissions(ro, std::filesystem::perms::owner_all);
}

// A write that fails half-way (here: the file-size limit, EFBIG; a full disk, ENOSPC, goes
// the same way): exit code 4, the file and the reason named, the old file kept, no temporary
// left behind.
TEST(CommandLine, AFailedWriteKeepsTheOldFileAndNamesThePathAndTheReason) {
  const auto d = fresh_dir("efbig");
  ASSERT_EQ(run(kDrive + "--out " + d.string()).code, 0);
  const std::string before = soilprobe::read_file(d / "biaxial.csv");
  ASSERT_GT(before.size(), 4096u);
  // (SIGXFSZ ignored: the write then fails with EFBIG instead of killing the process.)
  const Result r = run_in_shell("trap '' XFSZ; ulimit -f 4; " + std::string(SOILPROBE_BIN_DIR) + "/soilprobe " +
                                kDrive + "--lateral 2e5 --out " + d.string());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_TRUE(contains(r.output, "cannot write '" + (d / "biaxial.csv").string() + "'")) << r.output;
  EXPECT_TRUE(contains(r.output, std::strerror(EFBIG))) << r.output;
  EXPECT_EQ(soilprobe::read_file(d / "biaxial.csv"), before);
  for (const auto& e : std::filesystem::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

// The temporaries a killed write left in --out are removed by the next command in it if
// their process has ended; a live process's are kept.
TEST(CommandLine, TheNextCommandRemovesTheStaleTemporariesOfKilledWrites) {
  const auto d = fresh_dir("stale_tmp");
  const pid_t dead = [] {
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(0);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return pid;
  }();
  const auto stale = d / (".biaxial.csv.tmp." + std::to_string(dead) + ".0");
  const auto stale_below = d / "runs" / (".start.state.tmp." + std::to_string(dead) + ".4");
  const auto live = d / (".summary.json.tmp." + std::to_string(::getpid()) + ".0");
  for (const auto& f : {stale, stale_below, live}) soilprobe::write_file_atomic(f, "half");
  const Result r = run(kDrive + "--out " + d.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_FALSE(std::filesystem::exists(stale_below));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(contains(r.output, "removed 2 temporary file(s)")) << r.output;
}

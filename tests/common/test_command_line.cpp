// The executable's contract (docs/command-line.md): --version, --help per subcommand, and
// non-zero exits with a message naming the culprit for bad command lines and configs.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/atomic_file.hpp"

namespace {

struct Result {
  int code;
  std::string output;  // stdout and stderr together
};

Result run(const std::string& args) {
  const std::string cmd = std::string(SOILPROBE_BIN_DIR) + "/soilprobe " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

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

TEST(CommandLine, AnUnknownOptionIsNamed) {
  const Result r = run("sample --no-such-option");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--no-such-option"), std::string::npos) << r.output;
}

TEST(CommandLine, NoSubcommandIsAnError) {
  const Result r = run("");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("subcommand"), std::string::npos) << r.output;
}

TEST(CommandLine, ABadValueNamesTheOption) {
  const Result r = run("sample --n many");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--n"), std::string::npos) << r.output;
}

TEST(CommandLine, AMissingConfigFileIsNamed) {
  const Result r = run("sample --config /nonexistent/cfg.toml");
  EXPECT_NE(r.code, 0);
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
    EXPECT_NE(r.code, 0) << seed << ": " << r.output;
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
  EXPECT_NE(r.code, 0);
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

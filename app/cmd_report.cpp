// soilprobe report: the self-contained comparison report (report/index.html) of a run
// folder. The figures are drawn by app/report/make_report.py with Debian's matplotlib;
// this command finds the script and the interpreter, starts it without a shell (an argument
// vector through posix_spawnp: no user string is ever parsed by a shell) and passes on its
// exit code.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/provenance.hpp"

namespace {
namespace fs = std::filesystem;

extern "C" char** environ;

// For the log line only: the argument as a shell would need it (nothing is run by a shell).
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs argv[0] (looked up in PATH if it has no slash) with the arguments `argv`, this
// process's environment, stdin, stdout and stderr; waits for it. Returns its exit code, or
// 128 + the signal that ended it. Throws InputError if it cannot be started (--python).
int spawn_and_wait(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ);
  if (rc != 0)
    throw soilprobe::InputError("option --python: cannot start '" + args[0] + "': " + std::strerror(rc) +
                                      " (option --python, or SOILPROBE_PYTHON; Debian: /usr/bin/python3)");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw soilprobe::ComputationError("waiting for '" + args[0] + "': " + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

/// The report script: next to the executable (build/share/soilprobe/), or in the sources.
fs::path report_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/soilprobe/make_report.py";
    if (fs::exists(installed)) return installed;
  }
  const fs::path source = fs::path(SOILPROBE_SOURCE_DIR) / "app/report/make_report.py";
  if (fs::exists(source)) return source;
  throw soilprobe::InputError("cannot find make_report.py next to the executable (" +
                              exe.string() + ") or in " + SOILPROBE_SOURCE_DIR);
}

class ReportCommand final : public soilprobe::cli::Command {
 public:
  std::string name() const override { return "report"; }
  std::string summary() const override {
    return "write the self-contained HTML comparison report of a run folder";
  }
  void add_options(soilprobe::cli::CommandOptions& o) override {
    o.add("run", run_, "run folder written by `soilprobe run`");
    o.add("python", python_, "Python interpreter with matplotlib (Debian: /usr/bin/python3)");
  }
  int run(const soilprobe::cli::CommandContext& ctx) override {
    if (!fs::is_directory(run_))
      throw soilprobe::InputError("option --run: expected a run folder, '" + run_ +
                                  "' is not a directory");
    if (const char* env = std::getenv("SOILPROBE_PYTHON")) python_ = env;
    const std::vector<std::string> args = {python_,      report_script().string(), "--run",
                                           run_,         "--out",                  ctx.out.string(),
                                           "--version", soilprobe::version_string()};
    std::string shown;
    for (const auto& a : args) shown += (shown.empty() ? "" : " ") + shell_quote(a);
    spdlog::info("report: {}", shown);
    // The script's exit code is the command's: 2 a run folder it cannot read, 4 a report it
    // cannot write (docs/command-line.md), 1 a failure of its own (e.g. no matplotlib).
    const int code = spawn_and_wait(args);
    if (code != 0) {
      spdlog::error("report: the report script failed with exit code {} (its message is above){}", code,
                    code == 1 ? "; is matplotlib installed for " + python_ + "? (Debian: python3-matplotlib)" : "");
      return code;
    }
    spdlog::info("report written to {}", (ctx.out / "index.html").string());
    return 0;
  }

 private:
  std::string run_ = "out/run";
  std::string python_ = "/usr/bin/python3";
};

SOILPROBE_REGISTER_COMMAND(ReportCommand);

}  // namespace

// The subcommand framework of the `soilprobe` executable (docs/command-line.md).
//
// Each subcommand is a Command. It declares its options once through CommandOptions,
// which binds them both to the command line (CLI11) and to the keys of a TOML
// configuration file (toml++): `--config FILE.toml` may set any option by its long name,
// either at the top level of the file or inside a table named after the subcommand.
// Explicit command-line values win over the file; the file wins over built-in defaults.
// A bad option, an unknown key, a value of the wrong type or out of range is an
// InputError whose message names the file, the key, the expected type and range.
//
// Commands register themselves with SOILPROBE_REGISTER_COMMAND in the executable's own
// sources (app/cmd_*.cpp), so adding a subcommand touches one new file.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/provenance.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace soilprobe::cli {

/// The options of one subcommand, bound to CLI11 and to the configuration file.
class CommandOptions {
 public:
  CommandOptions(CLI::App& app, std::string command);
  ~CommandOptions();
  CommandOptions(const CommandOptions&) = delete;
  CommandOptions& operator=(const CommandOptions&) = delete;

  /// --name VALUE, bound to `target` (whose current value is the default).
  /// Supported T: int, long, unsigned long, double, std::string, std::vector<double>,
  /// std::vector<std::string>. Numbers are read whole and strictly, on the command line and
  /// in the file: an integer in decimal within its type (no wrapping of "-1" or of values
  /// beyond it), a double finite (no nan, no inf). A std::vector takes several values, each
  /// of them comma-separated items (`--steps 0.4,0.2` or `--steps 0.4 0.2`); an empty item
  /// is an error.
  template <class T>
  CLI::Option* add(const std::string& name, T& target, const std::string& help);
  /// As add(), with an inclusive range that both the command line and the file must obey.
  template <class T>
  CLI::Option* add(const std::string& name, T& target, const std::string& help, T min, T max);
  /// A boolean flag --name (config: name = true|false).
  CLI::Option* flag(const std::string& name, bool& target, const std::string& help);
  /// A positional argument NAME (e.g. `drive PROGRAM`), optional with `target`'s value as
  /// default, restricted to `choices` when not empty; config key: name.
  CLI::Option* positional(const std::string& name, std::string& target, const std::string& help,
                          const std::vector<std::string>& choices = {});

  /// Applies the file's values to every option not given on the command line.
  /// `known_commands` are the table names that belong to other subcommands (ignored).
  void apply_config(const toml::table& table, const std::string& file,
                    const std::vector<std::string>& known_commands);
  /// Parses and applies a TOML file; throws InputError on syntax errors (file:line:col).
  void apply_config_file(const std::filesystem::path& file,
                         const std::vector<std::string>& known_commands);
  /// The effective value of every option, for provenance.
  nlohmann::json to_json() const;
  const std::string& command() const { return command_; }

 private:
  struct Binding;
  template <class T>
  Binding& bind(const std::string& name, T& target, CLI::Option* opt, std::optional<T> min,
                std::optional<T> max);
  CLI::App& app_;
  std::string command_;
  std::vector<std::unique_ptr<Binding>> bindings_;
};

/// What subcommand `command` reads of the configuration file `file`: its top-level keys and
/// its own table [command], as the SHA-256 of their canonical JSON form (key order, layout,
/// comments and the tables of other subcommands do not enter). The pipeline keys a job by it
/// instead of the whole file, so editing [run] or [probe] reruns only the jobs whose
/// configuration changed. Throws InputError on syntax errors (file:line:col).
std::string config_digest(const std::filesystem::path& file, const std::string& command);

/// What a running command gets from the framework.
struct CommandContext {
  std::filesystem::path out;                 ///< --out DIR (created before run())
  std::optional<std::filesystem::path> config_file;
  nlohmann::json config;                     ///< effective options, for provenance
  /// A Provenance pre-filled with version, date, command line and configuration.
  Provenance provenance() const;
};

class Command {
 public:
  virtual ~Command() = default;
  virtual std::string name() const = 0;
  virtual std::string summary() const = 0;
  /// Declares the options; the bound members hold the built-in defaults.
  virtual void add_options(CommandOptions& options) = 0;
  /// Runs with the options filled in. Returns the process exit code.
  virtual int run(const CommandContext& context) = 0;
};

using CommandFactory = std::function<std::unique_ptr<Command>()>;
bool register_command(CommandFactory factory);
/// One instance of every registered command, sorted by name.
std::vector<std::unique_ptr<Command>> make_commands();

/// The whole command line: parses argv, applies --config, sets up logging, runs the
/// chosen subcommand and maps errors to exit codes (common/error.hpp exit_code: 0 ok, 2 bad
/// input, a malformed command line too; 3 computation failed; 4 the results cannot be
/// written; 1 anything else). The output folder is created and tried for writing before
/// the subcommand runs.
int run_main(int argc, char** argv);

}  // namespace soilprobe::cli

#define SOILPROBE_CONCAT_INNER(a, b) a##b
#define SOILPROBE_CONCAT(a, b) SOILPROBE_CONCAT_INNER(a, b)
#define SOILPROBE_REGISTER_COMMAND(Type)                                             \
  static const bool SOILPROBE_CONCAT(soilprobe_registered_, __LINE__) =              \
      ::soilprobe::cli::register_command([] {                                        \
        return std::unique_ptr<::soilprobe::cli::Command>(new Type());               \
      })

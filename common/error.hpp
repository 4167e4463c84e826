// Errors that reach the user. Every message says where (file, key, option), what was
// found and what was expected; the command line turns them into a non-zero exit code.
#pragma once

#include <stdexcept>
#include <string>

namespace soilprobe {

/// A failure caused by the user's input (a file, a key, an option, a value out of range).
/// Exit code 2 at the command line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure of a computation that cannot go on (unstable time step, failed integration):
/// the last good state stays on disk. Exit code 3 at the command line.
class ComputationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure to write the results: the output folder or a file in it cannot be made or
/// written (a path that is a file, a folder without write permission, a read-only or full
/// disk, an I/O error). The message names the path and the system's reason (strerror).
/// Exit code 4 at the command line.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The exit codes of the command line (docs/command-line.md).
namespace exit_code {
inline constexpr int ok = 0;
inline constexpr int other = 1;
inline constexpr int bad_input = 2;
inline constexpr int computation = 3;
inline constexpr int output = 4;
}  // namespace exit_code

/// "FILE: key 'KEY': expected EXPECTED, got GOT" in one place so that all messages read alike.
std::string describe_bad_value(const std::string& where, const std::string& key,
                               const std::string& expected, const std::string& got);

}  // namespace soilprobe

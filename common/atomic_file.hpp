// Atomic result files (docs/design.md): a result is written to a temporary file in the same
// directory, flushed to disk, then renamed over the target. A killed run never leaves a
// half-written result behind, and an existing result is never lost to a failed rewrite.
#pragma once

#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>

namespace soilprobe {

/// Writes `content` to `path` atomically; creates parent directories. Throws OutputError
/// naming the path and the system's reason (describe_errno) on failure; the target is then
/// untouched and the temporary file removed.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// The system's text for errno value `e` (strerror), with the name of the few that a user
/// must act on: "No space left on device (ENOSPC: the disk or the quota is full)".
std::string describe_errno(int e);

/// Creates the folder `dir` and its parents (if missing). Throws OutputError naming `dir`
/// and what is in the way: a part of the path that is a file ("'/a/f' is a file, not a
/// folder"), or the system's reason (no permission, read-only file system, no space).
void create_output_directories(const std::filesystem::path& dir);

/// create_output_directories(dir), then a check that a file can be created in it (a probe
/// file, removed at once), so that a command fails before its computation rather than after
/// it. Throws OutputError naming `dir` and the system's reason.
void ensure_writable_folder(const std::filesystem::path& dir);

/// A stream whose content replaces `path` only when commit() is called (through
/// write_file_atomic: the text is held in memory until then). If the object is destroyed
/// without commit() (an exception, a crash), the target is untouched and no file is left.
class AtomicOfstream {
 public:
  /// Creates the parent folders; throws OutputError naming the path if it cannot.
  explicit AtomicOfstream(std::filesystem::path path, bool binary = false);
  AtomicOfstream(const AtomicOfstream&) = delete;
  AtomicOfstream& operator=(const AtomicOfstream&) = delete;

  std::ostream& stream() { return out_; }
  template <class T>
  AtomicOfstream& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  /// Writes the text to a temporary file, fsyncs it and renames it onto the target path.
  /// Throws OutputError naming the path and the system's reason (the temporary file is
  /// removed, the target untouched).
  void commit();

 private:
  std::filesystem::path path_;
  std::ostringstream out_;
  bool committed_ = false;
};

/// Removes the temporary files `.NAME.tmp.PID.N` that writes killed half-way left in `dir`
/// and its subfolders down to `depth` levels (0: `dir` only), if the process PID no longer
/// exists (kill(PID, 0) fails with ESRCH); a live process's are never touched, nor is any
/// other file. Symbolic links are not followed; folders that cannot be read are passed over.
/// Returns the number of files removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir, int depth = 1);

/// Whether `name` is the name of such a temporary file; its PID into `pid` if so.
bool is_temporary_name(const std::string& name, long* pid = nullptr);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace soilprobe

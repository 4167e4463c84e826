// Atomic result files (docs/design.md): a result is written to a temporary file in the same
// directory, flushed to disk, then renamed over the target. A killed run never leaves a
// half-written result behind, and an existing result is never lost to a failed rewrite.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace soilprobe {

/// Writes `content` to `path` atomically; creates parent directories. Throws
/// std::runtime_error naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// A stream whose content replaces `path` only when commit() is called. If the object
/// is destroyed without commit() (an exception, a crash), the target is untouched and
/// the temporary file is removed.
class AtomicOfstream {
 public:
  explicit AtomicOfstream(std::filesystem::path path, bool binary = false);
  ~AtomicOfstream();
  AtomicOfstream(const AtomicOfstream&) = delete;
  AtomicOfstream& operator=(const AtomicOfstream&) = delete;

  std::ofstream& stream() { return out_; }
  template <class T>
  AtomicOfstream& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  /// Flushes, fsyncs and renames onto the target path.
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace soilprobe

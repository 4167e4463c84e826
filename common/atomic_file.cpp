#include "common/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/error.hpp"

namespace soilprobe {
namespace fs = std::filesystem;

namespace {

fs::path temporary_name(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  std::ostringstream name;
  name << '.' << target.filename().string() << ".tmp." << ::getpid() << '.' << counter++;
  return target.parent_path() / name.str();
}

void fsync_path(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void ensure_parent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (!parent.empty()) create_output_directories(parent);
}

// The kill test's instrument (tests/robustness/test_kill.cpp): SOILPROBE_TEST_KILL_BEFORE_RENAME=N
// makes the process SIGKILL itself just before its N-th rename of a temporary file onto its
// target (the temporary written and synced: the state a kill between the two leaves).
void maybe_die_before_rename() {
  static std::atomic<long> left{[] {
    const char* v = std::getenv("SOILPROBE_TEST_KILL_BEFORE_RENAME");
    return v ? std::atol(v) : 0L;
  }()};
  if (left.load() > 0 && --left == 0) ::raise(SIGKILL);
}

[[noreturn]] void throw_write_error(const fs::path& path, const std::string& what, int e) {
  throw OutputError("cannot write '" + path.string() + "'" + what + ": " + describe_errno(e));
}

}  // namespace

std::string describe_errno(int e) {
  std::string text = std::strerror(e);
  switch (e) {
    case ENOSPC: text += " (ENOSPC: the disk or the quota is full)"; break;
    case EDQUOT: text += " (EDQUOT: the disk quota is exhausted)"; break;
    case EROFS: text += " (EROFS: the file system is mounted read-only)"; break;
    case EACCES: text += " (EACCES: no permission to write there)"; break;
    default: break;
  }
  return text;
}

void create_output_directories(const fs::path& dir) {
  if (dir.empty()) throw OutputError("cannot create an output folder with an empty name");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!ec && fs::is_directory(dir, ec)) return;
  const int e = ec ? ec.value() : ENOTDIR;
  // What is in the way: the nearest part of the path that exists and is not a folder.
  for (fs::path p = dir; !p.empty(); p = p.parent_path()) {
    std::error_code sec;
    const fs::file_status st = fs::status(p, sec);
    if (fs::exists(st)) {
      if (!fs::is_directory(st))
        throw OutputError("cannot create the output folder '" + dir.string() + "': '" + p.string() +
                          "' is " + (fs::is_regular_file(st) ? "a file" : "a device or special file") +
                          ", not a folder (" + std::strerror(ENOTDIR) + ")");
      break;
    }
    if (p == p.parent_path()) break;
  }
  throw OutputError("cannot create the output folder '" + dir.string() + "': " + describe_errno(e));
}

void ensure_writable_folder(const fs::path& dir) {
  create_output_directories(dir);
  // (Named as a temporary file: if a kill leaves it, the next command removes it.)
  const fs::path probe = temporary_name(dir / "soilprobe-write-test");
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int e = errno;
    throw OutputError("cannot write into the output folder '" + dir.string() + "': " + describe_errno(e));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  ensure_parent(path);
  const fs::path tmp = temporary_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw_write_error(path, " (its temporary file '" + tmp.filename().string() + "')", errno);
  auto fail = [&](const std::string& what, int e, bool open) {
    if (open) ::close(fd);
    ::unlink(tmp.c_str());
    throw_write_error(path, what, e);
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("", errno, true);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // (A file system that cannot sync says EINVAL: nothing is lost by going on.)
  if (::fsync(fd) != 0 && errno != EINVAL) fail("", errno, true);
  if (::close(fd) != 0) fail("", errno, false);
  maybe_die_before_rename();
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    fail(" (renaming its temporary file '" + tmp.filename().string() + "' onto it)", errno, false);
  fsync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path());
}

AtomicOfstream::AtomicOfstream(fs::path path, bool /*binary: the bytes are written as they are*/)
    : path_(std::move(path)) {
  ensure_parent(path_);
  out_.precision(17);
}

void AtomicOfstream::commit() {
  if (committed_) return;
  write_file_atomic(path_, out_.str());
  committed_ = true;
}

bool is_temporary_name(const std::string& name, long* pid) {
  // ".NAME.tmp.PID.N" (temporary_name): a dot, a non-empty NAME, ".tmp.", digits, '.', digits.
  if (name.size() < 2 || name[0] != '.') return false;
  const std::size_t tag = name.rfind(".tmp.");
  if (tag == std::string::npos || tag < 2) return false;
  const std::string rest = name.substr(tag + 5);
  const std::size_t dot = rest.find('.');
  if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size()) return false;
  auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 18 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) return false;
  if (pid) *pid = std::stol(rest.substr(0, dot));
  return true;
}

std::size_t remove_stale_temporaries(const fs::path& dir, int depth) {
  std::size_t removed = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code tec;
    const bool is_dir = it->is_directory(tec) && !it->is_symlink(tec);
    if (is_dir) {
      if (it.depth() >= depth) it.disable_recursion_pending();
      continue;
    }
    if (it->is_symlink(tec) || !it->is_regular_file(tec)) continue;
    long pid = 0;
    if (!is_temporary_name(it->path().filename().string(), &pid)) continue;
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    // A live process (or one of another user: EPERM) keeps its file.
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rec;
    if (fs::remove(it->path(), rec)) ++removed;
  }
  return removed;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string describe_bad_value(const std::string& where, const std::string& key,
                               const std::string& expected, const std::string& got) {
  std::string msg = where.empty() ? std::string() : where + ": ";
  msg += "key '" + key + "': expected " + expected;
  if (!got.empty()) msg += ", got " + got;
  return msg;
}

}  // namespace soilprobe

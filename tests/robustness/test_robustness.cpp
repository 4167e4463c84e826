// The robustness corpus (issue 33; label robustness): malformed inputs of every kind given
// to the real executable, one fault at a time against otherwise valid inputs. Every case is
// one line of corpus.txt:
//
//   id | arguments | fixture | exit code | substring of the message
//
// and asserts: the exit code (docs/command-line.md), that the message (stdout and stderr)
// contains the substring, that no file in the output folder (pre-filled with results of an
// earlier run) or of the fixture changed (their SHA-256 before and after), and that no NaN
// or infinity was written there. See corpus.txt for the placeholders and fixture kinds.
//
// The valid inputs the faults are made from (a quick DEM sample, point-driver tables of
// every program, a params.json) are made once per build by the executable itself, in the
// build folder (a lock serialises the test processes ctest starts side by side).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/provenance.hpp"
#include "dem/state_file.hpp"
#include "dem/walls.hpp"

namespace fs = std::filesystem;
using soilprobe::read_file;
using soilprobe::write_file_atomic;

namespace {

struct Case {
  std::string id, args, fixture, message;
  int code = -1;
  int line = 0;
};

// (gtest prints a parameter it cannot print as its bytes.)
void PrintTo(const Case& c, std::ostream* os) { *os << c.id << " (corpus.txt:" << c.line << ")"; }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<Case> load_corpus() {
  const fs::path file = fs::path(SOILPROBE_SOURCE_DIR) / "tests/robustness/corpus.txt";
  std::ifstream in(file);
  std::vector<Case> cases;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    std::vector<std::string> f;
    std::size_t start = 0;
    for (;;) {
      const std::size_t bar = line.find(" | ", start);
      f.push_back(trim(line.substr(start, bar == std::string::npos ? std::string::npos : bar - start)));
      if (bar == std::string::npos) break;
      start = bar + 3;
    }
    Case c;
    c.line = lineno;
    if (f.size() != 5) {
      c.id = "malformed_line_" + std::to_string(lineno);
      c.code = -2;
    } else {
      c.id = f[0];
      c.args = f[1];
      c.fixture = f[2];
      c.code = std::stoi(f[3]);
      c.message = f[4];
    }
    cases.push_back(c);
  }
  return cases;
}

struct Output {
  int code = -1;
  std::string text;
};

Output run_shell(const std::string& cmd) {
  Output o;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return o;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) o.text += buf.data();
  const int status = ::pclose(pipe);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

const std::string kExe = std::string(SOILPROBE_BIN_DIR) + "/soilprobe";
const fs::path kBase = fs::path(SOILPROBE_ROBUSTNESS_FIXTURES);

// The valid inputs, made once per build of the executable (its size and mtime mark them).
void make_base_inputs() {
  fs::create_directories(kBase);
  const int fd = ::open((kBase / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ::flock(fd, LOCK_EX);
  struct stat st {};
  ::stat(kExe.c_str(), &st);
  const std::string stamp = std::to_string(st.st_size) + " " + std::to_string(st.st_mtime);
  const fs::path marker = kBase / ".complete";
  if (!fs::exists(marker) || read_file(marker) != stamp) {
    fs::remove(marker);
    const std::string drive = kExe + " drive --material elastic --props E=1e8,nu=0.25 ";
    const std::vector<std::string> cmds = {
        kExe + " sample --quick --out " + (kBase / "sample").string(),
        drive + "biaxial --increments 20 --out " + (kBase / "biaxial").string(),
        drive + "probe --directions 8 --out " + (kBase / "probe").string(),
        drive + "stairs --out " + (kBase / "stairs").string(),
        kExe + " drive yield --material drucker-prager --out " + (kBase / "yield").string(),
    };
    for (const auto& c : cmds) {
      const Output o = run_shell(c + " 2>&1");
      ASSERT_EQ(o.code, 0) << c << "\n" << o.text;
    }
    write_file_atomic(kBase / "params.json",
                      R"({"models": {"elastic": {"material": "elastic", "props": [1e8, 0.25]}}})" "\n");
    write_file_atomic(marker, stamp);
  }
  ::close(fd);
}

// C escapes of a fixture's text: \n \r \t \\ \xHH, and \| for a bar.
std::string unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\' || i + 1 == s.size()) {
      out += s[i];
      continue;
    }
    const char c = s[++i];
    if (c == 'n') out += '\n';
    else if (c == 'r') out += '\r';
    else if (c == 't') out += '\t';
    else if (c == 'x' && i + 2 < s.size() + 1) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else out += c;
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

// The base table `name` (envelope, biaxial, stairs, yield) as lines.
std::vector<std::string> base_lines(const std::string& name) {
  const std::map<std::string, fs::path> files = {{"envelope", kBase / "probe/envelope.csv"},
                                                 {"biaxial", kBase / "biaxial/biaxial.csv"},
                                                 {"stairs", kBase / "stairs/stairs.csv"},
                                                 {"yield", kBase / "yield/yield.csv"}};
  std::istringstream in(read_file(files.at(name)));
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  return lines;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = s.find(sep, start);
    f.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) return f;
    start = c + 1;
  }
}

// csv:BASE:EDIT, an edit of a base table (line 0 is its provenance comment, 1 its header):
//   cell=ROW,COLUMN,TEXT   the field of data row ROW (1-based) in COLUMN replaced by TEXT
//   drop=COLUMN            the column removed from the header and every row
//   rename=COLUMN,NEW      the header's COLUMN renamed
//   extra=ROW              a field appended to data row ROW
//   short=ROW              the last field of data row ROW removed
//   header-only            no data rows
//   no-header              only the provenance comment
//   crlf-garbage           CRLF line ends and a last line of garbage
std::string edit_csv(const std::string& base, const std::string& edit) {
  std::vector<std::string> lines = base_lines(base);
  std::size_t header = 0;
  while (header < lines.size() && (lines[header].empty() || lines[header][0] == '#')) ++header;
  std::vector<std::string> head = split(lines[header], ',');
  auto col = [&](const std::string& name) {
    for (std::size_t k = 0; k < head.size(); ++k)
      if (head[k] == name) return k;
    throw std::runtime_error("no column " + name + " in the base " + base);
  };
  const std::string kind = edit.substr(0, edit.find('='));
  const std::string arg = edit.find('=') == std::string::npos ? "" : edit.substr(edit.find('=') + 1);
  const std::vector<std::string> a = split(arg, ',');
  auto join = [](const std::vector<std::string>& f) {
    std::string s;
    for (std::size_t k = 0; k < f.size(); ++k) s += (k ? "," : "") + f[k];
    return s;
  };
  if (kind == "cell") {
    const std::size_t row = header + std::stoul(a[0]);
    std::vector<std::string> f = split(lines.at(row), ',');
    f.at(col(a[1])) = unescape(a[2]);
    lines[row] = join(f);
  } else if (kind == "drop") {
    const std::size_t c = col(a[0]);
    for (std::size_t r = header; r < lines.size(); ++r) {
      std::vector<std::string> f = split(lines[r], ',');
      f.erase(f.begin() + static_cast<long>(c));
      lines[r] = join(f);
    }
  } else if (kind == "rename") {
    head[col(a[0])] = a[1];
    lines[header] = join(head);
  } else if (kind == "extra") {
    lines.at(header + std::stoul(a[0])) += ",1";
  } else if (kind == "short") {
    std::string& l = lines.at(header + std::stoul(a[0]));
    l = l.substr(0, l.rfind(','));
  } else if (kind == "header-only") {
    lines.resize(header + 1);
  } else if (kind == "no-header") {
    lines.resize(header);
  } else if (kind == "crlf-garbage") {
    for (auto& l : lines) l += '\r';
    lines.push_back("garbage in the last line\r");
  } else {
    throw std::runtime_error("unknown csv edit " + edit);
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// state:FAULT, the base sample state with one fault and a valid checksum.
std::string faulty_state(const std::string& fault) {
  using namespace soilprobe::dem;
  SimulationState s = load_state(kBase / "sample/sample.state");
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  if (fault == "nan-position") s.particles.r(0)[0] = nan;
  else if (fault == "inf-velocity") s.particles.r(1)[3 * 2 + 1] = inf;
  else if (fault == "nan-angle") s.particles.r(0)[3 * 1 + 2] = nan;
  else if (fault == "nan-wall") s.walls.r(0)[kTopWall] = nan;
  else if (fault == "inverted-walls") s.walls.r(0)[kRightWall] = s.walls.r(0)[kLeftWall] - 1e-3;
  else if (fault == "zero-wall-mass") s.wall_mass[kBottomWall] = 0.0;
  else if (fault == "inf-time") s.time = inf;
  else if (fault == "zero-dt") s.particles = GearState(s.particles.size(), 0.0);
  else if (fault == "nan-kn") s.parameters.k_n = nan;
  else if (fault == "negative-mu") s.parameters.mu = -0.5;
  else if (fault == "no-particles") {
    s.shapes.clear();
    s.particles = GearState(0, s.particles.dt());
    s.fixed.clear();
    s.springs.clear();
  } else throw std::runtime_error("unknown state fault " + fault);
  return serialize_state(s);
}

// bytes:EDIT of the base state file: truncate=N, flip=OFFSET (one byte inverted), version=V
// (the uint32 after the magic), magic (a wrong magic).
std::string edit_state_bytes(const std::string& edit) {
  std::string b = read_file(kBase / "sample/sample.state");
  const std::string kind = edit.substr(0, edit.find('='));
  const std::string arg = edit.find('=') == std::string::npos ? "" : edit.substr(edit.find('=') + 1);
  if (kind == "truncate") b.resize(std::stoul(arg));
  else if (kind == "flip") b.at(std::stoul(arg)) = static_cast<char>(~b.at(std::stoul(arg)));
  else if (kind == "flip-end") b.at(b.size() - 1 - std::stoul(arg)) ^= 0x01;
  else if (kind == "version") {
    const unsigned v = static_cast<unsigned>(std::stoul(arg));
    for (int k = 0; k < 4; ++k) b.at(8 + k) = static_cast<char>((v >> (8 * k)) & 0xff);
  } else if (kind == "magic") b.replace(0, 8, std::string("SPDEMXX\0", 8));
  else if (kind == "append") b += "trailing bytes";
  else throw std::runtime_error("unknown byte edit " + edit);
  return b;
}

// Makes the fixture `NAME=KIND:SPEC` in `dir`; returns its path ("" for "-").
fs::path make_fixture(const std::string& spec, const fs::path& dir) {
  if (spec == "-") return {};
  const std::string name = spec.substr(0, spec.find('='));
  const std::string rest = spec.substr(spec.find('=') + 1);
  const std::string kind = rest.substr(0, rest.find(':'));
  const std::string arg = rest.find(':') == std::string::npos ? "" : rest.substr(rest.find(':') + 1);
  const fs::path p = dir / name;
  if (kind == "text") write_file_atomic(p, unescape(arg));
  else if (kind == "csv") write_file_atomic(p, edit_csv(arg.substr(0, arg.find(':')), arg.substr(arg.find(':') + 1)));
  else if (kind == "state") write_file_atomic(p, faulty_state(arg));
  else if (kind == "bytes") write_file_atomic(p, edit_state_bytes(arg));
  else if (kind == "random") {
    std::string b(std::stoul(arg), '\0');
    unsigned x = 12345;
    for (auto& c : b) c = static_cast<char>((x = x * 1103515245u + 12345u) >> 16);
    write_file_atomic(p, b);
  } else if (kind == "dir") fs::create_directories(p);
  else if (kind == "fifo") ::mkfifo(p.c_str(), 0644);
  else throw std::runtime_error("unknown fixture kind " + kind);
  return p;
}

// Every regular file under `dir` (or `dir` itself) by its path relative to it, with its SHA-256.
std::map<std::string, std::string> digest(const fs::path& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  if (fs::is_regular_file(dir, ec)) {
    files["."] = soilprobe::sha256_file(dir);
    return files;
  }
  if (!fs::is_directory(dir, ec)) return files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it)
    if (it->is_regular_file()) files[fs::relative(it->path(), dir).string()] = soilprobe::sha256_file(it->path());
    else if (it->is_directory()) files[fs::relative(it->path(), dir).string() + "/"] = "dir";
  return files;
}

// The results of an earlier run, which a failed command must leave as they are.
void fill_output_folder(const fs::path& out) {
  write_file_atomic(out / "summary.json", "{\"earlier\": \"run\", \"friction_angle_deg\": 30.5}\n");
  write_file_atomic(out / "biaxial.csv", "axial_strain,q_Pa\n0,0\n0.001,1000\n");
  write_file_atomic(out / "envelope.csv", "theta_deg,dp_Pa\n0,16\n");
  write_file_atomic(out / "params.json", "{\"models\": {}}\n");
  write_file_atomic(out / "runs" / "probe_000.json", "{\"fingerprint\": \"x\", \"result\": {}}\n");
  write_file_atomic(out / "runs" / "start.json", "{\"fingerprint\": \"x\", \"result\": {}}\n");
}

// A NaN or an infinity as a number in a file ("nan", "-inf", "NaN", "Infinity", JSON's
// null is not looked for: the files are unchanged anyway).
bool has_non_finite(const fs::path& dir) {
  static const std::regex bad(R"((^|[^A-Za-z_])(nan|NaN|NAN|-?inf|-?Inf|INF|Infinity)([^A-Za-z_]|$))");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it)
    if (it->is_regular_file() && std::regex_search(read_file(it->path()), bad)) return true;
  return false;
}

class Corpus : public ::testing::TestWithParam<Case> {};

TEST_P(Corpus, IsRefusedCleanly) {
  const Case& c = GetParam();
  ASSERT_NE(c.code, -2) << "corpus.txt:" << c.line << ": expected 5 fields separated by ' | '";
  make_base_inputs();
  if (HasFatalFailure()) return;
  const fs::path work = fs::temp_directory_path() / ("soilprobe_robustness_" + c.id + "_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path out = work / "out";
  fill_output_folder(out);
  const fs::path fixture = make_fixture(c.fixture, work);

  const std::map<std::string, std::string> vars = {
      {"{F}", fixture.string()},
      {"{OUT}", out.string()},
      {"{W}", work.string()},
      {"{STATE}", (kBase / "sample/sample.state").string()},
      {"{SAMPLE}", (kBase / "sample").string()},
      {"{ENV}", (kBase / "probe/envelope.csv").string()},
      {"{BIAX}", (kBase / "biaxial/biaxial.csv").string()},
      {"{STAIRS}", (kBase / "stairs/stairs.csv").string()},
      {"{YIELD}", (kBase / "yield/yield.csv").string()},
      {"{PARAMS}", (kBase / "params.json").string()},
      {"{LIB}", std::string(SOILPROBE_LIB_DIR) + "/libsoilprobe_umat.so"}};
  std::string args = c.args, message = c.message;
  for (const auto& [k, v] : vars) {
    args = replace_all(args, k, v);
    message = replace_all(message, k, v);
  }
  if (args.find("--out") == std::string::npos && args.find("--help") == std::string::npos)
    args += " --out " + out.string();

  const auto out_before = digest(out);
  const auto fixture_before = fixture.empty() ? decltype(digest(out)){} : digest(fixture);
  // (stdin from /dev/null: nothing waits for a terminal; a time limit: nothing hangs.)
  const Output r = run_shell("cd " + work.string() + " && timeout 60 " + kExe + " " + args + " < /dev/null 2>&1");
  SCOPED_TRACE("corpus.txt:" + std::to_string(c.line) + ": soilprobe " + args);
  EXPECT_EQ(r.code, c.code) << r.text;
  EXPECT_NE(r.text.find(message), std::string::npos) << "the message does not contain '" << message << "':\n" << r.text;
  EXPECT_EQ(digest(out), out_before) << "a file of the output folder changed";
  if (!fixture.empty() && fs::is_regular_file(fixture)) {
    EXPECT_EQ(digest(fixture), fixture_before) << "the fixture changed";
  }
  EXPECT_FALSE(has_non_finite(out)) << "a NaN or an infinity was written into " << out;
  if (!HasFailure()) fs::remove_all(work);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.id;
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Robustness, Corpus, ::testing::ValuesIn(load_corpus()), case_name);

// Every file under `dir` with its content, the provenance taken out (its date and command
// line differ from run to run): a CSV's "# provenance:" line, a JSON object's "provenance".
std::map<std::string, std::string> results_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (!it->is_regular_file()) continue;
    std::string text = read_file(it->path());
    const std::string name = fs::relative(it->path(), dir).string();
    if (text.rfind("# provenance:", 0) == 0) text = text.substr(text.find('\n') + 1);
    if (it->path().extension() == ".json") {
      nlohmann::json j = nlohmann::json::parse(text);
      if (j.is_object()) j.erase("provenance");
      text = j.dump();
    }
    files[name] = text;
  }
  return files;
}

std::vector<std::string> temporaries_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it)
    if (soilprobe::is_temporary_name(it->path().filename().string())) found.push_back(it->path().string());
  return found;
}

// A command killed (SIGKILL) at each of its renames of a written temporary file onto its
// result (SOILPROBE_TEST_KILL_BEFORE_RENAME, common/atomic_file.cpp), then run again in the
// same folder: the temporary the kill left is removed, and the results are those of an
// uninterrupted run (the same bits but for the provenance's date and command line).
void expect_kill_points_resume(const std::string& args, const std::string& name) {
  const fs::path work = fs::temp_directory_path() / ("soilprobe_kill_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(work);
  const fs::path reference = work / "reference";
  Output r = run_shell(kExe + " " + args + " --out " + reference.string() + " 2>&1");
  ASSERT_EQ(r.code, 0) << r.text;
  const auto expected = results_of(reference);
  ASSERT_FALSE(expected.empty());
  int killed = 0;
  for (int n = 1; n <= 12; ++n) {
    const fs::path out = work / ("killed_" + std::to_string(n));
    r = run_shell("SOILPROBE_TEST_KILL_BEFORE_RENAME=" + std::to_string(n) + " " + kExe + " " + args + " --out " +
                  out.string() + " > /dev/null 2>&1; echo $?");
    if (r.text.find("137") == std::string::npos) {  // (128 + SIGKILL) no n-th rename: done
      EXPECT_EQ(r.text, "0\n") << "at kill point " << n;
      break;
    }
    ++killed;
    EXPECT_FALSE(temporaries_in(out).empty()) << "a kill before a rename left no temporary (point " << n << ")";
    r = run_shell(kExe + " " + args + " --out " + out.string() + " 2>&1");
    ASSERT_EQ(r.code, 0) << "resumed after kill point " << n << ": " << r.text;
    EXPECT_TRUE(temporaries_in(out).empty()) << "leftovers after kill point " << n << ": " << temporaries_in(out).front();
    const auto got = results_of(out);
    EXPECT_EQ(got.size(), expected.size()) << "kill point " << n;
    for (const auto& [file, text] : expected) {
      ASSERT_TRUE(got.count(file)) << file << " missing after kill point " << n;
      EXPECT_TRUE(got.at(file) == text) << file << " differs from the uninterrupted run's after kill point " << n;
    }
  }
  EXPECT_GE(killed, 2) << "the command has fewer renames than expected";
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(KillTest, ASampleKilledAtEachRenameResumesToTheSameResultsAndLeavesNothing) {
  expect_kill_points_resume("sample --quick", "sample");
}

TEST(KillTest, ADriveKilledAtEachRenameResumesToTheSameResultsAndLeavesNothing) {
  expect_kill_points_resume("drive biaxial --material drucker-prager --increments 40", "drive");
}

// The corpus is what the issue asks for: at least 100 cases, names unique.
TEST(CorpusFile, HasAtLeastAHundredUniqueCases) {
  const auto cases = load_corpus();
  EXPECT_GE(cases.size(), 100u);
  std::map<std::string, int> seen;
  for (const auto& c : cases) EXPECT_EQ(seen[case_name({c, 0})]++, 0) << "duplicate id " << c.id;
}

}  // namespace

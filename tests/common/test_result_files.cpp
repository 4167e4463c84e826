#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "common/text.hpp"

using namespace soilprobe;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("soilprobe_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(AtomicFile, WritesAndReplaces) {
  const fs::path d = temp_dir("atomic");
  write_file_atomic(d / "sub" / "a.txt", "first");
  EXPECT_EQ(read_file(d / "sub" / "a.txt"), "first");
  write_file_atomic(d / "sub" / "a.txt", "second");
  EXPECT_EQ(read_file(d / "sub" / "a.txt"), "second");
  // No temporary files are left behind.
  int n = 0;
  for (auto& e : fs::directory_iterator(d / "sub")) n += e.is_regular_file();
  EXPECT_EQ(n, 1);
}

TEST(AtomicFile, AnAbandonedWriteLeavesTheOldContent) {
  const fs::path d = temp_dir("abandon");
  write_file_atomic(d / "r.json", "good");
  {
    AtomicOfstream out(d / "r.json");
    out << "half-writ";
    // destroyed without commit(): as if the run had been killed mid-write
  }
  EXPECT_EQ(read_file(d / "r.json"), "good");
  int n = 0;
  for (auto& e : fs::directory_iterator(d)) n += e.is_regular_file();
  EXPECT_EQ(n, 1);
}

// A write that cannot be made is an OutputError (exit code 4) naming the path and the reason.
TEST(AtomicFile, AWriteUnderAFileIsAnOutputErrorNamingIt) {
  const fs::path d = temp_dir("under_file");
  write_file_atomic(d / "f", "x");
  for (const fs::path& target : {d / "f" / "a.txt", d / "f" / "sub" / "a.txt"}) {
    try {
      write_file_atomic(target, "y");
      FAIL() << "no error for " << target;
    } catch (const OutputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + (d / "f").string() + "' is a file, not a folder"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(create_output_directories(d / "f"), OutputError);
  EXPECT_THROW(create_output_directories(""), OutputError);
  EXPECT_THROW(ensure_writable_folder("/dev/null"), OutputError);
  EXPECT_EQ(read_file(d / "f"), "x");
}

TEST(AtomicFile, AFullDiskIsNamed) {
  const std::string text = describe_errno(ENOSPC);
  EXPECT_NE(text.find(std::strerror(ENOSPC)), std::string::npos) << text;
  EXPECT_NE(text.find("ENOSPC"), std::string::npos) << text;
  EXPECT_NE(describe_errno(EACCES).find(std::strerror(EACCES)), std::string::npos);
}

namespace {
// The PID of a process that has ended (a child, waited for).
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}
}  // namespace

TEST(AtomicFile, TemporaryNamesAreRecognised) {
  long pid = 0;
  EXPECT_TRUE(is_temporary_name(".biaxial.csv.tmp.1234.0", &pid));
  EXPECT_EQ(pid, 1234);
  EXPECT_TRUE(is_temporary_name(".a.tmp.b.tmp.7.12", &pid));
  EXPECT_EQ(pid, 7);
  for (const char* name : {"biaxial.csv.tmp.1234.0", ".tmp.1.2", ".a.tmp.1.", ".a.tmp..2", ".a.tmp.x.2",
                           ".a.tmp.1.2x", ".a.csv", ".run.lock", ".a.tmp.12"})
    EXPECT_FALSE(is_temporary_name(name)) << name;
}

// A kill during a write leaves `.NAME.tmp.PID.N`: the next command removes those of dead
// processes, in the folder and the one below, never a live process's or any other file.
TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemoved) {
  const fs::path d = temp_dir("stale");
  const std::string dead = std::to_string(dead_pid());
  const std::string live = std::to_string(::getppid());  // (this test's parent lives on)
  const std::string mine = std::to_string(::getpid());
  for (const fs::path& f : {d / (".summary.json.tmp." + dead + ".0"), d / "runs" / (".probe_001.json.tmp." + dead + ".3"),
                            d / (".biaxial.csv.tmp." + live + ".0"), d / (".biaxial.csv.tmp." + mine + ".1"),
                            d / "runs" / "deep" / (".x.tmp." + dead + ".0"), d / (".keep.tmp." + dead),
                            d / "summary.json", d / ".job.json"})
    write_file_atomic(f, "x");
  EXPECT_EQ(remove_stale_temporaries(d, 1), 2u);
  EXPECT_FALSE(fs::exists(d / (".summary.json.tmp." + dead + ".0")));
  EXPECT_FALSE(fs::exists(d / "runs" / (".probe_001.json.tmp." + dead + ".3")));
  EXPECT_TRUE(fs::exists(d / (".biaxial.csv.tmp." + live + ".0")));
  EXPECT_TRUE(fs::exists(d / (".biaxial.csv.tmp." + mine + ".1")));
  EXPECT_TRUE(fs::exists(d / "runs" / "deep" / (".x.tmp." + dead + ".0")));  // below the depth
  EXPECT_TRUE(fs::exists(d / (".keep.tmp." + dead)));
  EXPECT_TRUE(fs::exists(d / "summary.json"));
  EXPECT_TRUE(fs::exists(d / ".job.json"));
  EXPECT_EQ(remove_stale_temporaries(d, 2), 1u);
  EXPECT_EQ(remove_stale_temporaries(d / "missing", 2), 0u);
}

TEST(AtomicFile, ReadingAMissingFileNamesIt) {
  try {
    read_file("/nonexistent/soilprobe.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/soilprobe.json"), std::string::npos);
  }
}

TEST(Provenance, Sha256MatchesTheStandardTestVector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Provenance, RecordsVersionDateAndInputs) {
  const fs::path d = temp_dir("prov");
  write_file_atomic(d / "in.txt", "abc");
  Provenance p;
  p.seed = 42;
  p.add_input(d / "in.txt");
  const auto j = p.to_json();
  EXPECT_EQ(j["seed"], 42);
  EXPECT_EQ(j["inputs"][0]["sha256"], sha256_hex("abc"));
  EXPECT_FALSE(j["version"].get<std::string>().empty());
  EXPECT_EQ(j["date"].get<std::string>().size(), 20u);  // YYYY-MM-DDTHH:MM:SSZ
}

TEST(CsvTable, RoundTripsExactlyWithProvenance) {
  const fs::path d = temp_dir("csv");
  CsvTable t({"p_Pa", "q_Pa", "gamma"});
  t.add_row({160e3, 72e3, 1.0 / 3.0});
  t.add_row({-0.0, 1e-300, 0.1 + 0.2});
  EXPECT_THROW(t.add_row({1.0}), std::invalid_argument);
  Provenance p;
  t.write(d / "t.csv", p);
  const std::string text = read_file(d / "t.csv");
  EXPECT_EQ(text.rfind("# provenance: {", 0), 0u);
  const CsvTable r = CsvTable::read(d / "t.csv");
  ASSERT_EQ(r.rows(), 2u);
  EXPECT_EQ(r.columns(), t.columns());
  EXPECT_EQ(r.at(0, 2), 1.0 / 3.0);
  EXPECT_EQ(r.at(1, 2), 0.1 + 0.2);
  EXPECT_EQ(r.column("q_Pa")[1], 1e-300);
}

TEST(CsvTable, ABadCellNamesFileLineAndColumn) {
  const fs::path d = temp_dir("csvbad");
  write_file_atomic(d / "bad.csv", "a,b\n1,2\n3,x\n");
  try {
    CsvTable::read(d / "bad.csv");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.csv:3"), std::string::npos) << m;
    EXPECT_NE(m.find("'b'"), std::string::npos) << m;
  }
}

// A field is a number as a whole or not at all: strtod alone reads the prefix of
// "0.000166xyz"; an empty field (",,", a trailing comma) is not a number either.
TEST(CsvTable, TrailingGarbageAndEmptyFieldsAreRefused) {
  const fs::path d = temp_dir("csvstrict");
  auto error_of = [&](const std::string& text) -> std::string {
    write_file_atomic(d / "t.csv", text);
    try {
      CsvTable::read(d / "t.csv");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  const std::string garbage = error_of("# provenance: {}\ntheta_deg,de\n0,1e-4\n10,0.000166xyz\n");
  EXPECT_NE(garbage.find("t.csv:4: row 2, column 'de'"), std::string::npos) << garbage;
  EXPECT_NE(garbage.find("'0.000166xyz'"), std::string::npos) << garbage;
  EXPECT_NE(error_of("a,b\n1,\n").find("row 1, column 'b'"), std::string::npos);
  EXPECT_NE(error_of("a,b\n1,2,\n").find("expected 2 values, got 3"), std::string::npos);
  EXPECT_NE(error_of("a,b\n1e5e,2\n").find("column 'a'"), std::string::npos);
  // What soilprobe writes for an undefined result, and blanks around a number, still read.
  write_file_atomic(d / "ok.csv", "a,b\nnan, 2 \n-inf,3\n");
  const CsvTable ok = CsvTable::read(d / "ok.csv");
  ASSERT_EQ(ok.rows(), 2u);
  EXPECT_TRUE(std::isnan(ok.at(0, 0)));
  EXPECT_EQ(ok.at(0, 1), 2.0);
  EXPECT_EQ(ok.at(1, 0), -std::numeric_limits<double>::infinity());
}

// A file saved on Windows ends its lines in CRLF: the last column keeps its name and the
// last field of each row reads.
TEST(CsvTable, CrlfLineEndingsRead) {
  const fs::path d = temp_dir("csvcrlf");
  write_file_atomic(d / "w.csv", "# provenance: {}\r\ntheta_deg,de\r\n0,1.5\r\n\r\n10,2.5\r\n");
  const CsvTable t = CsvTable::read(d / "w.csv");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.columns().back(), "de");
  EXPECT_EQ(t.column("de"), (std::vector<double>{1.5, 2.5}));
}

TEST(JsonResult, CarriesProvenanceBesideThePayload) {
  const fs::path d = temp_dir("json");
  Provenance p;
  p.seed = 7;
  write_json_result(d / "s.json", {{"void_ratio", 0.22}}, p);
  const auto j = read_json_file(d / "s.json");
  EXPECT_DOUBLE_EQ(j["void_ratio"], 0.22);
  EXPECT_EQ(j["provenance"]["seed"], 7);
  write_file_atomic(d / "broken.json", "{\"a\": ");
  EXPECT_THROW(read_json_file(d / "broken.json"), InputError);
}

// Hexadecimal is no number of a soilprobe input (strtod reads "0x10" as 16).
TEST(CsvTable, AHexadecimalFieldIsRefused) {
  double v = 0;
  EXPECT_FALSE(parse_whole_number("0x10", v));
  EXPECT_FALSE(parse_whole_number(" 0X1p3 ", v));
  EXPECT_TRUE(parse_whole_number("1e3", v));
  EXPECT_EQ(v, 1000.0);
}

// The readers of result tables name a NaN or a value out of range by file, row and column.
TEST(CsvTable, RequiredValuesAreNamedByRowAndColumn) {
  CsvTable t({"a", "b"});
  t.add_row({0.0, 1.0});
  t.add_row({std::nan(""), 2.0});
  EXPECT_NO_THROW(schema::require_values(t, {"b"}, "t.csv", 0.0, 2.0));
  try {
    schema::require_values(t, {"a"}, "t.csv");
    FAIL() << "a NaN was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "t.csv: row 2, column 'a': expected a finite number, got nan");
  }
  EXPECT_THROW(schema::require_values(t, {"b"}, "t.csv", 0.0, 1.5), InputError);
  EXPECT_THROW(schema::require_values(t, {"c"}, "t.csv"), InputError);
}

// The configuration layer: options bound once, set from TOML, with errors that name the
// file, the key, the expected type and range.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <toml++/toml.h>

#include "common/atomic_file.hpp"
#include "common/cli.hpp"
#include "common/error.hpp"

using namespace soilprobe;
using soilprobe::cli::CommandOptions;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  CLI::App app{"test"};
  CLI::App* sub = app.add_subcommand("sample", "");
  CommandOptions opts{*sub, "sample"};
  int n = 400;
  double ratio = 0.22;
  unsigned long seed = 1;
  std::string name = "default";
  bool quick = false;
  std::vector<double> list{1.0};
  std::vector<std::string> names{"a"};
  Fixture() {
    opts.add("names", names, "names");
    opts.add("n", n, "particles", 4, 100000);
    opts.add("void-ratio", ratio, "target", 0.0, 1.0);
    opts.add("seed", seed, "seed");
    opts.add("name", name, "a name");
    opts.flag("quick", quick, "quick");
    opts.add("list", list, "numbers");
  }
  void parse(std::vector<std::string> args) {
    std::vector<const char*> argv{"soilprobe"};
    for (auto& a : args) argv.push_back(a.c_str());
    app.parse(static_cast<int>(argv.size()), const_cast<char**>(argv.data()));
  }
  void apply(const std::string& text) {
    opts.apply_config(toml::parse(text), "cfg.toml", {"sample", "biaxial"});
  }
};

std::string error_of(Fixture& f, const std::string& text) {
  try {
    f.apply(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, TopLevelKeysAndTheCommandTableSetOptions) {
  Fixture f;
  f.parse({"sample"});
  f.apply("n = 1600\nseed = 9\nquick = true\nlist = [1, 2.5]\n[sample]\nvoid_ratio = 0.3\nname = 'x'\n"
          "[biaxial]\nlateral = 1.0\n");
  EXPECT_EQ(f.n, 1600);
  EXPECT_EQ(f.seed, 9u);
  EXPECT_TRUE(f.quick);
  EXPECT_DOUBLE_EQ(f.ratio, 0.3);
  EXPECT_EQ(f.name, "x");
  EXPECT_EQ(f.list, (std::vector<double>{1.0, 2.5}));
  f.apply("names = ['ep2z', 'wu-bauer']\n");
  EXPECT_EQ(f.names, (std::vector<std::string>{"ep2z", "wu-bauer"}));
  EXPECT_NE(error_of(f, "names = [1]\n").find("an array of strings"), std::string::npos);
  const auto j = f.opts.to_json();
  EXPECT_EQ(j["n"], 1600);
  EXPECT_EQ(j["void_ratio"], 0.3);
}

TEST(Config, TheCommandLineWinsOverTheFile) {
  Fixture f;
  f.parse({"sample", "--n", "800"});
  f.apply("n = 1600\nvoid-ratio = 0.25\n");
  EXPECT_EQ(f.n, 800);
  EXPECT_DOUBLE_EQ(f.ratio, 0.25);
}

TEST(Config, AnUnknownKeyIsNamedWithTheKnownOnes) {
  Fixture f;
  f.parse({"sample"});
  const std::string m = error_of(f, "\n\nparticles = 3\n");
  EXPECT_NE(m.find("cfg.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key 'particles'"), std::string::npos) << m;
  EXPECT_NE(m.find("void_ratio"), std::string::npos) << m;
}

TEST(Config, AWrongTypeNamesTheExpectedType) {
  Fixture f;
  f.parse({"sample"});
  const std::string m = error_of(f, "n = 'many'\n");
  EXPECT_NE(m.find("key 'n'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected an integer in [4, 100000]"), std::string::npos) << m;
  EXPECT_NE(m.find("string \"many\""), std::string::npos) << m;
  EXPECT_NE(error_of(f, "n = 2.5\n").find("float 2.5"), std::string::npos);
  EXPECT_NE(error_of(f, "seed = -1\n").find("non-negative"), std::string::npos);
  EXPECT_NE(error_of(f, "list = [1, 'a']\n").find("array"), std::string::npos);
}

TEST(Config, AValueOutOfRangeNamesTheRange) {
  Fixture f;
  f.parse({"sample"});
  const std::string m = error_of(f, "[sample]\nvoid_ratio = 1.5\n");
  EXPECT_NE(m.find("cfg.toml:2"), std::string::npos) << m;
  EXPECT_NE(m.find("in [0, 1]"), std::string::npos) << m;
  EXPECT_DOUBLE_EQ(f.ratio, 0.22);  // unchanged
}

TEST(Config, AnUnknownTableIsAnError) {
  Fixture f;
  f.parse({"sample"});
  const std::string m = error_of(f, "[smaple]\nn = 3\n");
  EXPECT_NE(m.find("unknown table [smaple]"), std::string::npos) << m;
}

TEST(Config, ASyntaxErrorNamesFileLineAndColumn) {
  const auto dir = std::filesystem::temp_directory_path() / "soilprobe_cfg_syntax";
  write_file_atomic(dir / "bad.toml", "n = 3\nseed = = 4\n");
  Fixture f;
  f.parse({"sample"});
  try {
    f.opts.apply_config_file(dir / "bad.toml", {});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.toml:2:"), std::string::npos) << m;
    EXPECT_NE(m.find("syntax"), std::string::npos) << m;
  }
}

TEST(Config, TheCommandLineRangeIsCheckedToo) {
  Fixture f;
  EXPECT_THROW(f.parse({"sample", "--n", "2"}), CLI::ValidationError);
  Fixture g;
  EXPECT_THROW(g.parse({"sample", "--n", "abc"}), CLI::ParseError);
}

// NaN compares false with both ends of a range, so a range check alone lets it through;
// and no option means infinity. Refused on the command line and in the file, named.
TEST(Config, NanAndInfinityAreRefusedOnTheCommandLineAndInTheFile) {
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "1e999"}) {
    Fixture f;
    try {
      f.parse({"sample", std::string("--void-ratio=") + bad});
      FAIL() << "--void-ratio " << bad << " was accepted: " << f.ratio;
    } catch (const CLI::ValidationError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("--void-ratio"), std::string::npos) << m;
      EXPECT_NE(m.find("expected a finite number in [0, 1]"), std::string::npos) << m;
    }
    Fixture g;
    EXPECT_THROW(g.parse({"sample", std::string("--list=1,") + bad}), CLI::ValidationError) << bad;
  }
  Fixture f;
  f.parse({"sample", "--void-ratio", "0.5", "--list", "1,2.5", "3"});
  EXPECT_DOUBLE_EQ(f.ratio, 0.5);
  EXPECT_EQ(f.list, (std::vector<double>{1.0, 2.5, 3.0}));
  Fixture g;
  g.parse({"sample"});
  for (const char* text : {"void_ratio = nan\n", "void_ratio = inf\n", "void_ratio = -inf\n"}) {
    const std::string m = error_of(g, text);
    EXPECT_NE(m.find("key 'void-ratio'"), std::string::npos) << text << m;
    EXPECT_NE(m.find("expected a finite number in [0, 1]"), std::string::npos) << m;
  }
  EXPECT_NE(error_of(g, "list = [1.0, nan]\n").find("an array of finite numbers"), std::string::npos);
  EXPECT_DOUBLE_EQ(g.ratio, 0.22);  // unchanged
}

// strtoull reads "-1" as 2^64 - 1 and saturates 2^64 to it: both would be the seed
// 18446744073709551615 without a word.
TEST(Config, IntegersAreReadWholeAndWithinTheirType) {
  auto refusal = [](const std::vector<std::string>& args) -> std::string {
    Fixture f;
    try {
      f.parse(args);
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    return "(accepted: seed " + std::to_string(f.seed) + ", n " + std::to_string(f.n) + ")";
  };
  std::string m = refusal({"sample", "--seed=-1"});
  EXPECT_NE(m.find("--seed"), std::string::npos) << m;
  EXPECT_NE(m.find("non-negative integer"), std::string::npos) << m;
  m = refusal({"sample", "--seed", "18446744073709551616"});
  EXPECT_NE(m.find("--seed"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  EXPECT_NE(refusal({"sample", "--seed", "1.5"}).find("--seed"), std::string::npos);
  EXPECT_NE(refusal({"sample", "--seed", "12abc"}).find("--seed"), std::string::npos);
  EXPECT_NE(refusal({"sample", "--n", "99999999999999999999"}).find("--n"), std::string::npos);
  EXPECT_NE(refusal({"sample", "--n", "-5"}).find("--n"), std::string::npos);
  Fixture f;
  f.parse({"sample", "--seed", "18446744073709551615", "--n", "010"});
  EXPECT_EQ(f.seed, 18446744073709551615ul);
  EXPECT_EQ(f.n, 10);  // decimal, not octal 8
}

// CLI11 drops the empty items of a delimited list without a word: "1,,2" is a typo.
TEST(Config, EmptyListItemsAreRefused) {
  for (const char* bad : {"1,,2", "1,", ",1", ","}) {
    Fixture f;
    try {
      f.parse({"sample", "--list", bad});
      FAIL() << "--list " << bad << " was accepted";
    } catch (const CLI::ValidationError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("--list"), std::string::npos) << m;
      EXPECT_NE(m.find("empty item"), std::string::npos) << m;
    }
  }
  Fixture f;
  EXPECT_THROW(f.parse({"sample", "--names", "a,,b"}), CLI::ValidationError);
  // Also where a command asks CLI11 to split at commas (`->delimiter(',')`, as `run` does).
  Fixture g;
  std::vector<double> more;
  g.opts.add("more", more, "a list with CLI11's delimiter")->delimiter(',');
  EXPECT_THROW(g.parse({"sample", "--more", "0.4,,0.1"}), CLI::ValidationError);
  Fixture h;
  std::vector<double> ok;
  h.opts.add("more", ok, "a list with CLI11's delimiter")->delimiter(',');
  h.parse({"sample", "--more", "0.4,0.1", "--names", "a,b"});
  EXPECT_EQ(ok, (std::vector<double>{0.4, 0.1}));
  EXPECT_EQ(h.names, (std::vector<std::string>{"a", "b"}));
}

// What a subcommand reads of a file: its digest sees the top-level keys and the command's
// own table, in any order and layout, and nothing else.
TEST(ConfigDigest, SeesTheTopLevelKeysAndTheCommandTableOnly) {
  const fs::path dir = fs::temp_directory_path() / ("soilprobe_config_digest_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto digest = [&](const std::string& text, const std::string& command) {
    write_file_atomic(dir / "c.toml", text);
    return cli::config_digest(dir / "c.toml", command);
  };
  const std::string base = "seed = 3\n[run]\nn = 400\nprobe-q-ratio = [0.3]\n[sample]\nvoid-ratio = 0.22\n";
  const std::string d = digest(base, "sample");
  EXPECT_EQ(d.size(), 64u);
  // Another command's table, comments, layout, key order and _ for -: the same.
  EXPECT_EQ(digest("# a comment\nseed=3\n[run]\nn = 1600\n[sample]\nvoid_ratio = 0.22\n", "sample"), d);
  EXPECT_EQ(digest("seed = 3\n[sample]\nvoid-ratio = 0.22\n[probe]\nhold = 300\n", "sample"), d);
  // Its own table or a top-level key changed: different.
  EXPECT_NE(digest("seed = 3\n[run]\nn = 400\n[sample]\nvoid-ratio = 0.2\n", "sample"), d);
  EXPECT_NE(digest("seed = 4\n[run]\nn = 400\n[sample]\nvoid-ratio = 0.22\n", "sample"), d);
  // A command without a table of its own sees the top-level keys only.
  EXPECT_EQ(digest(base, "probe"), digest("seed = 3\n", "probe"));
  EXPECT_NE(digest(base, "probe"), digest(base, "sample"));
  // A syntax error names the file and the line.
  write_file_atomic(dir / "c.toml", "seed = 3\n[run\n");
  try {
    cli::config_digest(dir / "c.toml", "sample");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.toml:2"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// `soilprobe drive` (the built executable): every program writes the schema's files and
// columns with provenance; bad input exits with code 2 and names the option.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/atomic_file.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"

using namespace soilprobe;
namespace fs = std::filesystem;

namespace {

const std::string kExe = std::string(SOILPROBE_BIN_DIR) + "/soilprobe";
const std::string kLib = std::string(SOILPROBE_LIB_DIR) + "/libsoilprobe_umat.so";

fs::path out_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() /
               ("soilprobe_drive_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

/// Runs the executable; returns the exit code, stderr in `err`.
int run(const std::string& args, std::string* err = nullptr) {
  const fs::path e = fs::temp_directory_path() / ("soilprobe_drive_err_" + std::to_string(::getpid()));
  const std::string cmd = kExe + " " + args + " > /dev/null 2> " + e.string();
  const int status = std::system(cmd.c_str());
  if (err) *err = read_file(e);
  fs::remove(e);
  return WEXITSTATUS(status);
}

void expect_columns(const fs::path& csv, const std::vector<std::string>& columns) {
  ASSERT_TRUE(fs::exists(csv)) << csv;
  const std::string text = read_file(csv);
  EXPECT_EQ(text.rfind("# provenance: {", 0), 0u) << "no provenance line in " << csv;
  const CsvTable t = CsvTable::read(csv);
  EXPECT_EQ(t.columns(), columns) << csv;
  EXPECT_GT(t.rows(), 0u) << csv;
  for (std::size_t r = 0; r < t.rows(); ++r)
    for (std::size_t c = 0; c < columns.size(); ++c)
      ASSERT_TRUE(std::isfinite(t.at(r, c))) << csv << " row " << r << " " << columns[c];
}

nlohmann::json summary(const fs::path& dir) {
  const nlohmann::json j = read_json_file(dir / schema::kSummaryJson);
  EXPECT_TRUE(j.contains("provenance"));
  return j;
}

}  // namespace

TEST(DriveCommand, BiaxialWritesTheSchemaAndASummary) {
  const fs::path d = out_dir("biaxial");
  ASSERT_EQ(run("drive --material elastic --props E=1e8,nu=0.25 --out " + d.string() +
                " biaxial --lateral 1e5 --axial-strain 0.01 --increments 50"),
            0);
  expect_columns(d / schema::kBiaxialCsv, schema::biaxial_columns());
  EXPECT_EQ(CsvTable::read(d / schema::kBiaxialCsv).rows(), 51u);
  const auto j = summary(d);
  for (const char* k : {schema::key::friction_angle_deg, schema::key::dilatancy_angle_deg,
                        schema::key::poisson_initial, schema::key::peak_q_over_p})
    EXPECT_TRUE(j.contains(k)) << k;
  // plane-strain elasticity: the 2D Poisson ratio is nu / (1 - nu)
  EXPECT_NEAR(j[schema::key::poisson_initial].get<double>(), 0.25 / 0.75, 1e-9);
  EXPECT_EQ(j[schema::key::material], "elastic");
  EXPECT_EQ(j["provenance"]["config"]["program"], "biaxial");
  fs::remove_all(d);
}

TEST(DriveCommand, ProbeStairsAndYieldWriteTheirFiles) {
  const fs::path d = out_dir("programs");
  ASSERT_EQ(run("drive --material drucker-prager --out " + (d / "probe").string() +
                " probe --p 1.6e5 --q 5e4 --directions 8 --amplitude 1e-3"),
            0);
  expect_columns(d / "probe" / schema::kEnvelopeCsv, schema::envelope_columns());
  EXPECT_EQ(CsvTable::read(d / "probe" / schema::kEnvelopeCsv).rows(), 8u);

  ASSERT_EQ(run("drive --material elastic --out " + (d / "stairs").string() +
                " stairs --p 2e5 --extent 0.2 --steps 0.1,0.05 --increments 2"),
            0);
  expect_columns(d / "stairs" / schema::kStairsCsv, schema::stairs_columns());
  expect_columns(d / "stairs" / schema::kStairPathsCsv, schema::stair_path_columns());
  EXPECT_TRUE(summary(d / "stairs").contains(schema::key::delta_eps_intercept));

  ASSERT_EQ(run("drive --material drucker-prager --out " + (d / "yield").string() +
                " yield --directions 6 --increments 20"),
            0);
  expect_columns(d / "yield" / schema::kYieldCsv, schema::yield_columns());
  expect_columns(d / "yield" / schema::kYieldPointsCsv, schema::yield_point_columns());
  EXPECT_EQ(CsvTable::read(d / "yield" / schema::kYieldPointsCsv).rows(), 6u);
  fs::remove_all(d);
}

TEST(DriveCommand, RunsAnExternalUmatAndTakesTheProgramFromAConfigFile) {
  const fs::path d = out_dir("umat");
  fs::create_directories(d);
  std::ofstream(d / "drive.toml") << "[drive]\nprogram = \"probe\"\ndirections = 4\n";
  ASSERT_EQ(run("drive --material umat:" + kLib + ":SP_ELASTIC --props 1e8,0.3 --config " +
                (d / "drive.toml").string() + " --out " + d.string()),
            0);
  expect_columns(d / schema::kEnvelopeCsv, schema::envelope_columns());
  EXPECT_EQ(CsvTable::read(d / schema::kEnvelopeCsv).rows(), 4u);
  // The library is an input of the result: its checksum is in the provenance.
  const auto j = summary(d);
  bool has_lib = false;
  for (const auto& in : j["provenance"]["inputs"]) has_lib = has_lib || in["path"] == kLib;
  EXPECT_TRUE(has_lib) << j["provenance"].dump();
  fs::remove_all(d);
}

TEST(DriveCommand, BadInputExitsWithCode2AndNamesTheCulprit) {
  std::string err;
  EXPECT_EQ(run("drive --material granite --out /tmp/x biaxial", &err), 2);
  EXPECT_NE(err.find("granite"), std::string::npos) << err;
  EXPECT_EQ(run("drive --material elastic --props E=1e8,nu=0.7 --out /tmp/x biaxial", &err), 2);
  EXPECT_NE(err.find("nu"), std::string::npos) << err;
  EXPECT_NE(run("drive --out /tmp/x spiral", &err), 0);
  EXPECT_NE(err.find("spiral"), std::string::npos) << err;
  const fs::path d = out_dir("badcfg");
  fs::create_directories(d);
  std::ofstream(d / "c.toml") << "program = \"spiral\"\n";
  EXPECT_EQ(run("drive --config " + (d / "c.toml").string() + " --out " + d.string(), &err), 2);
  EXPECT_NE(err.find("program"), std::string::npos) << err;
  fs::remove_all(d);
}

// NaN passes every range check (it compares false): `--void-ratio nan` ran and wrote nan
// into biaxial.csv with exit code 0. Refused now, named, before anything is written.
TEST(DriveCommand, NanAndInfinityAreRefusedByName) {
  for (const std::string bad : {"--void-ratio nan", "--lateral inf", "--axial-strain 1e999", "--p nan",
                                "--q nan", "--steps 0.4,nan"}) {
    const fs::path d = out_dir("nan");
    std::string err;
    const std::string program = bad.find("steps") != std::string::npos ? " stairs"
                                : bad.find("--p") == 0 || bad.find("--q") == 0 ? " probe" : " biaxial";
    EXPECT_NE(run("drive --material elastic " + bad + " --out " + d.string() + program, &err), 0) << bad;
    EXPECT_NE(err.find(bad.substr(0, bad.find(' '))), std::string::npos) << bad << ": " << err;
    EXPECT_NE(err.find("finite"), std::string::npos) << bad << ": " << err;
    EXPECT_FALSE(fs::exists(d / schema::kSummaryJson)) << bad;
    fs::remove_all(d);
  }
}

// umat:LIB.so:CMNAME:NSTATV with a bad NSTATV was read as the CMNAME "-1" (or "abc") of a
// library "LIB.so:SP_ELASTIC": refused as an NSTATV, by name, with exit code 2.
TEST(DriveCommand, ABadNstatvIsNamed) {
  for (const std::string nstatv : {"-1", "abc", "99999999999"}) {
    std::string err;
    EXPECT_EQ(run("drive --material umat:" + kLib + ":SP_ELASTIC:" + nstatv + " --props 1e8,0.3 --out /tmp/x biaxial",
                  &err),
              2)
        << nstatv << ": " << err;
    EXPECT_NE(err.find("NSTATV"), std::string::npos) << nstatv << ": " << err;
    EXPECT_NE(err.find("'" + nstatv + "'"), std::string::npos) << nstatv << ": " << err;
  }
}


// `soilprobe calibrate` end to end: envelopes and biaxial curves made by the point driver,
// params.json with the contract's keys, a calibrated law that the registry reads back, and
// bad input reported as named errors. Also the local verdict on envelopes of real laws.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>

#include "calibration/envelope_fit.hpp"
#include "common/atomic_file.hpp"
#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/point_driver.hpp"

namespace fs = std::filesystem;
using namespace soilprobe;

namespace {

struct Result {
  int code;
  std::string output;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(SOILPROBE_BIN_DIR) + "/soilprobe " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("soilprobe_calibrate_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// An envelope of `material` at (p, q) written like `drive ... probe` writes it, with the
// state in the provenance configuration.
fs::path write_envelope(const fs::path& dir, const std::string& material, double p, double q,
                        int directions = 36) {
  const auto m = constitutive::make_material(material, "");
  loading::ProbeEnvelope prog;
  prog.at = {p, q};
  prog.directions = directions;
  prog.theta0_rad = 0.01;
  const CsvTable t = constitutive::drive_envelope(*m, prog);
  Provenance prov;
  prov.config = {{"p", p}, {"q", q}, {"material", material}};
  const fs::path f = dir / (material + "_envelope.csv");
  t.write(f, prov);
  return f;
}

// Data of the default Drucker–Prager law: a 12-direction envelope at (160, 100) kPa and a
// biaxial test at 160 kPa to 2 % (dir/biaxial.csv). Returns the envelope's path.
fs::path write_drucker_prager_data(const fs::path& dir) {
  const fs::path env = write_envelope(dir, "drucker-prager", 160e3, 100e3, 12);
  const auto m = constitutive::make_material("drucker-prager", "");
  loading::BiaxialCompression b;
  b.lateral_Pa = 160e3;
  b.axial_strain = 0.02;
  b.increments = 40;
  constitutive::drive_biaxial(*m, b).write(dir / "biaxial.csv", Provenance{});
  return env;
}

calibration::Envelope envelope_of(const std::string& material, double p, double q) {
  const auto m = constitutive::make_material(material, "");
  loading::ProbeEnvelope prog;
  prog.at = {p, q};
  prog.theta0_rad = 0.01;
  const CsvTable t = constitutive::drive_envelope(*m, prog);
  calibration::Envelope env;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    calibration::EnvelopePoint pt;
    pt.theta_rad = t.at(r, t.column_index(schema::col::theta_deg)) * 3.14159265358979323846 / 180.0;
    pt.dsigma = {t.at(r, t.column_index(schema::col::dp)), t.at(r, t.column_index(schema::col::dq))};
    pt.deps = {t.at(r, t.column_index(schema::col::de)), t.at(r, t.column_index(schema::col::dgamma))};
    env.points.push_back(pt);
  }
  return env;
}

}  // namespace

TEST(LocalVerdict, Ep2zEnvelopesAreElastoPlastic) {
  for (double q : {32e3, 64e3, 96e3}) {
    const auto c = calibration::compare_local_fits(envelope_of("ep2z", 160e3, q));
    EXPECT_EQ(c.better, "elasto-plastic") << "q = " << q << " dAIC " << c.delta_aic;
    EXPECT_GT(c.delta_aic, 10.0);
  }
}

TEST(LocalVerdict, WuBauerEnvelopesAreHypoplastic) {
  for (double q : {0.0, 32e3, 64e3}) {
    const auto c = calibration::compare_local_fits(envelope_of("wu-bauer", 160e3, q));
    EXPECT_EQ(c.better, "hypoplastic") << "q = " << q << " dAIC " << c.delta_aic;
    EXPECT_LT(c.delta_aic, -10.0);
  }
}

TEST(CalibrateCommand, WritesParamsJsonWithTheLocalFit) {
  const fs::path dir = temp_dir("local");
  const fs::path env = write_envelope(dir, "ep2z", 160e3, 64e3);
  const Result r = run("calibrate --envelope " + env.string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_json_file(dir / "out" / "params.json");
  ASSERT_TRUE(j.contains("provenance"));
  ASSERT_TRUE(j.contains("models"));
  ASSERT_TRUE(j.contains("local_fit"));
  const auto& lf = j["local_fit"];
  for (const char* k : {"elasto_plastic", "hypoplastic", "better"}) EXPECT_TRUE(lf.contains(k)) << k;
  EXPECT_EQ(lf["better"], "elasto-plastic");
  for (const auto& p : lf["elasto_plastic"]["parameters"]) {
    EXPECT_TRUE(p.contains("std_error"));
    EXPECT_TRUE(p.contains("unit"));
  }
  EXPECT_TRUE(lf["elasto_plastic"].contains("aic"));
  EXPECT_TRUE(lf["elasto_plastic"].contains("rms_residual"));
  // The state came from the envelope's provenance: the second-order work section exists.
  EXPECT_TRUE(j.contains("second_order_work"));
  const CsvTable t = CsvTable::read(dir / "out" / "local_fit.csv");
  EXPECT_EQ(t.rows(), 36u);
  EXPECT_NO_THROW(t.column_index("de_hypoplastic"));
}

TEST(CalibrateCommand, ACalibratedLawDropsIntoTheRegistry) {
  const fs::path dir = temp_dir("law");
  const fs::path env = write_drucker_prager_data(dir);
  const Result r = run("calibrate --envelope " + env.string() + " --biaxial " +
                       (dir / "biaxial.csv").string() +
                       " --laws drucker-prager --fit E,nu,H,phi,psi --start E=80e6,nu=0.2,H=2e6,phi=0.5,psi=0.15"
                       " --probe-increments 10 --biaxial-increments 40 --approach-increments 50 --out " +
                       (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path params = dir / "out" / "params.json";
  const auto j = read_json_file(params);
  ASSERT_TRUE(j["models"].contains("drucker-prager"));
  const auto& model = j["models"]["drucker-prager"];
  EXPECT_EQ(model["cmname"], "SP_DP");
  EXPECT_EQ(model["props"].size(), 6u);
  // The registry reads it back: the calibrated law is the one that made the data (the
  // same driver increments as the data's programs, so the fit is exact).
  const auto& info = constitutive::find_material("drucker-prager");
  const auto props = constitutive::parse_props(info, params.string());
  for (std::size_t i = 0; i < props.size(); ++i)
    EXPECT_NEAR(props[i] / info.parameters[i].default_value, 1.0, 1e-5) << info.parameters[i].name;
  EXPECT_TRUE(fs::exists(dir / "out" / "law_drucker-prager_fit.csv"));
}

// Law fits run side by side on --threads threads: the same params.json models and fit
// tables as one after the other. (Without the global stage, whose trials have a wall-clock
// budget, so that a loaded test machine cannot change a start.)
TEST(CalibrateCommand, LawsFittedOnTwoThreadsGiveTheResultsOfOne) {
  const fs::path dir = temp_dir("threads");
  const fs::path env = write_drucker_prager_data(dir);
  // (Two laws that fit this data in about a second; ep2z takes minutes on it without the
  // global stage.)
  const std::string laws = "drucker-prager,wu-bauer";
  for (const char* threads : {"1", "2"}) {
    const Result r = run("calibrate --envelope " + env.string() + " --biaxial " + (dir / "biaxial.csv").string() +
                         " --laws " + laws + " --global-evaluations 0 --probe-increments 4 --biaxial-increments 40"
                         " --approach-increments 20 --threads " + threads + " --out " +
                         (dir / (std::string("out") + threads)).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto one = read_json_file(dir / "out1" / "params.json");
  const auto two = read_json_file(dir / "out2" / "params.json");
  ASSERT_EQ(one["models"].size(), 2u);
  EXPECT_EQ(one["models"], two["models"]);
  EXPECT_EQ(one["law_fit_groups"], two["law_fit_groups"]);
  for (const char* law : {"drucker-prager", "wu-bauer"}) {
    const std::string file = std::string("law_") + law + "_fit.csv";
    const CsvTable a = CsvTable::read(dir / "out1" / file), c = CsvTable::read(dir / "out2" / file);
    ASSERT_EQ(a.rows(), c.rows()) << file;
    ASSERT_GT(a.rows(), 0u) << file;
    for (std::size_t r = 0; r < a.rows(); ++r)
      for (std::size_t col = 0; col < a.columns().size(); ++col)
        ASSERT_EQ(a.at(r, col), c.at(r, col)) << file << " row " << r << " column " << col;
  }
}

// A law that cannot be fitted (von Wolffersdorff's default PROPS cannot be driven through
// this Drucker–Prager data) ends the command with its name and a non-zero exit, but the law
// fitted beside it keeps its table; params.json is not written.
TEST(CalibrateCommand, AFailedLawIsNamedAndTheOthersAreKept) {
  const fs::path dir = temp_dir("failed_law");
  const fs::path env = write_drucker_prager_data(dir);
  const Result r = run("calibrate --envelope " + env.string() + " --biaxial " + (dir / "biaxial.csv").string() +
                       " --laws von-wolffersdorff,drucker-prager --global-evaluations 0 --probe-increments 4"
                       " --biaxial-increments 40 --threads 2 --out " + (dir / "out").string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("von-wolffersdorff"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "law_drucker-prager_fit.csv")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
}

TEST(CalibrateCommand, AMissingFileIsNamed) {
  const fs::path dir = temp_dir("missing");
  const Result r = run("calibrate --envelope /no/such/envelope.csv --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/no/such/envelope.csv"), std::string::npos) << r.output;
}

TEST(CalibrateCommand, AMissingColumnIsNamed) {
  const fs::path dir = temp_dir("column");
  CsvTable t({"theta_deg", "dp_Pa", "dq_Pa", "de"});
  for (int k = 0; k < 12; ++k) t.add_row({30.0 * k, 1.0, 0.0, 1e-8});
  t.write(dir / "bad.csv", Provenance{});
  const Result r = run("calibrate --envelope " + (dir / "bad.csv").string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("dgamma"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.csv"), std::string::npos) << r.output;
}

TEST(CalibrateCommand, TooFewDirectionsIsNamed) {
  const fs::path dir = temp_dir("few");
  const fs::path env = write_envelope(dir, "ep2z", 160e3, 64e3, 6);
  const Result r = run("calibrate --envelope " + env.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("at least 8"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
}

TEST(CalibrateCommand, NothingToFitIsAnError) {
  const fs::path dir = temp_dir("nothing");
  const Result r = run("calibrate --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--envelope"), std::string::npos) << r.output;
}

// `--tolerance nan` passed its range check [0, 1] (NaN compares false) and params.json got
// "tolerance": null with exit code 0.
TEST(CalibrateCommand, ANanToleranceIsRefusedByName) {
  const fs::path dir = temp_dir("nan_tolerance");
  CsvTable t({schema::col::step, schema::col::delta_eps});
  for (double s : {0.4, 0.2, 0.1, 0.05}) t.add_row({s * 640e3, 1e-4 * s});
  t.write(dir / "stairs.csv", Provenance{});
  const std::string args = "calibrate --stairs " + (dir / "stairs.csv").string() + " --out " + (dir / "out").string();
  ASSERT_EQ(run(args).code, 0);
  fs::remove_all(dir / "out");
  const Result r = run(args + " --tolerance nan");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("--tolerance"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("finite"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
}

// An empty item in a list of files was skipped: fewer files fitted than the user named.
TEST(CalibrateCommand, AnEmptyListItemIsNamed) {
  const fs::path dir = temp_dir("empty_item");
  const fs::path env = write_envelope(dir, "ep2z", 160e3, 64e3, 12);
  for (const std::string& list : {env.string() + ",," + env.string(), env.string() + ","}) {
    const Result r = run("calibrate --envelope " + list + " --out " + (dir / "out").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--envelope"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("empty item"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
  }
}

// A CSV number with trailing garbage was read as its numeric prefix.
TEST(CalibrateCommand, ACsvNumberWithTrailingGarbageIsNamed) {
  const fs::path dir = temp_dir("garbage");
  const fs::path env = write_envelope(dir, "ep2z", 160e3, 64e3, 12);
  std::string text = read_file(env);
  text.insert(text.size() - 1, "xyz");  // the last field of the last row
  write_file_atomic(dir / "bad.csv", text);
  const Result r = run("calibrate --envelope " + (dir / "bad.csv").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.csv:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("xyz'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("column 'dgamma'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
}

// A user UMAT's spelling and --umat-props are checked before the fit: inside it a material
// that cannot be made is only an infeasible trial, and the fit failed without saying why.
TEST(CalibrateCommand, ABadUmatSpellingIsNamedBeforeTheFit) {
  const fs::path dir = temp_dir("bad_umat");
  const fs::path env = write_envelope(dir, "ep2z", 160e3, 64e3, 12);
  const std::string lib = std::string(SOILPROBE_LIB_DIR) + "/libsoilprobe_umat.so";
  const std::string base = "calibrate --envelope " + env.string() + " --out " + (dir / "out").string();
  Result r = run(base + " --laws umat:" + lib + ":SP_ELASTIC:abc --umat-props E=1e8:1e6:1e10,nu=0.3:0:0.45");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("NSTATV"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'abc'"), std::string::npos) << r.output;
  r = run(base + " --laws umat:" + lib + ":SP_ELASTIC --umat-props E=1e8x:1e6:1e10,nu=0.3:0:0.45");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("E=1e8x:1e6:1e10"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "params.json"));
}


// `soilprobe fem` end to end (docs/fem-demo.md): the files it writes, with the schema's
// columns, and the same curve from a serial run and a 2-rank MPI run.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "common/response_schema.hpp"
#include "common/result_files.hpp"
#include "constitutive/material_registry.hpp"

namespace {

namespace fs = std::filesystem;
namespace col = soilprobe::schema::col;

struct Shell {
  int code;
  std::string output;
};

Shell sh(const std::string& cmd) {
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const std::string kExe = std::string(SOILPROBE_BIN_DIR) + "/soilprobe";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("soilprobe_fem_" + name);
  fs::remove_all(d);
  return d;
}

// An elasto-plastic law (Newton iterates), on a mesh that MPI splits into two partitions.
const std::string kArgs =
    " fem --material drucker-prager --lateral 100e3 --axial-strain 0.02 --steps 8 --nx 6 --ny 12";

TEST(FemCommand, WritesTheBiaxialSchemaSummaryConvergenceAndVtu) {
  const fs::path out = fresh_dir("files");
  const Shell r = sh(kExe + kArgs + " --vtu-every 4 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto t = soilprobe::CsvTable::read(out / soilprobe::schema::kBiaxialCsv);
  soilprobe::schema::require_columns(t, soilprobe::schema::biaxial_columns(), "biaxial.csv");
  EXPECT_EQ(t.rows(), 9u);
  EXPECT_NEAR(t.column(col::sigma_l).back(), 100e3, 1e-6);
  EXPECT_GT(t.column(col::q).back(), 0);
  EXPECT_TRUE(fs::exists(out / soilprobe::schema::kSummaryJson));
  const auto summary = soilprobe::read_json_file(out / soilprobe::schema::kSummaryJson);
  EXPECT_TRUE(summary.at("fem").at("completed").get<bool>());
  EXPECT_FALSE(summary.at("fem").at("ended_at_limit_point").get<bool>());
  const auto conv = soilprobe::read_json_file(out / "convergence.json");
  EXPECT_EQ(conv.at("increments").size(), 8u);
  EXPECT_TRUE(fs::exists(out / "vtu" / "fields_0000.vtu"));
  EXPECT_TRUE(fs::exists(out / "vtu" / "fields_0008.vtu"));
  EXPECT_TRUE(fs::exists(out / "vtu" / "fields.pvd"));
  // The VTU carries the stress, strain, state variables and the localization indicator.
  std::ifstream vtu(out / "vtu" / "fields_0008.vtu");
  const std::string xml((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  for (const char* field : {"displacement", "sigma_yy_Pa", "gamma_max", "acoustic_det_min_normalized",
                            "imperfection_factor", "statev_"})
    EXPECT_NE(xml.find(field), std::string::npos) << field;
}

// The same curve, row by row, in two runs' biaxial.csv.
void expect_same_curve(const fs::path& a, const fs::path& b, double rtol) {
  const auto ta = soilprobe::CsvTable::read(a / soilprobe::schema::kBiaxialCsv);
  const auto tb = soilprobe::CsvTable::read(b / soilprobe::schema::kBiaxialCsv);
  ASSERT_EQ(ta.rows(), tb.rows());
  for (const char* c : {col::p, col::q, col::e, col::gamma})
    for (std::size_t i = 0; i < ta.rows(); ++i) {
      const double x = ta.column(c)[i], y = tb.column(c)[i];
      EXPECT_NEAR(x, y, rtol * (std::abs(x) + 1e-6)) << c << " row " << i;
    }
}

TEST(FemCommand, ACalibratedParamsJsonAndAUmatLibraryGiveTheBuiltInLawsCurve) {
  // A params.json as `calibrate` writes it, with one parameter off its default (the first
  // angle-like one, scaled), against the same value given as name=value; and the
  // same law through the UMAT ABI of libsoilprobe_umat.so (`umat:LIB.so:CMNAME`).
  const auto law = soilprobe::constitutive::make_material("drucker-prager", "");
  std::vector<double> props = law->props();
  const auto specs = law->parameter_specs();
  ASSERT_EQ(specs.size(), props.size());
  const std::size_t k = specs.size() > 2 ? 2 : 0;  // past E and nu: a strength parameter
  props[k] = std::clamp(props[k] * 0.9, specs[k].min, specs[k].max);
  const fs::path dir = fresh_dir("params");
  fs::create_directories(dir);
  std::string list;
  for (double v : props) list += (list.empty() ? "" : ",") + fmt_double(v);
  {
    std::ofstream f(dir / "params.json");
    f << R"({"models": {"dp": {"material": "drucker-prager", "cmname": "SP_DP", "props": [)"
      << list << "]}}}";
  }
  const fs::path a = dir / "json", b = dir / "pairs", c = dir / "umat";
  const Shell ra = sh(kExe + kArgs + " --no-vtu --props " + (dir / "params.json").string() +
                      " --out " + a.string());
  ASSERT_EQ(ra.code, 0) << ra.output;
  const Shell rb = sh(kExe + kArgs + " --no-vtu --props " + specs[k].name + "=" + fmt_double(props[k]) +
                      " --out " + b.string());
  ASSERT_EQ(rb.code, 0) << rb.output;
  expect_same_curve(a, b, 1e-12);
  const std::string lib = std::string(SOILPROBE_BIN_DIR) + "/../lib/libsoilprobe_umat.so";
  const Shell rc = sh(kExe + " fem --material umat:" + lib + ":SP_DP --props " + list +
                      kArgs.substr(kArgs.find(" --lateral")) + " --no-vtu --out " + c.string());
  ASSERT_EQ(rc.code, 0) << rc.output;
  expect_same_curve(a, c, 1e-9);
  // And the changed parameter changes the curve (the comparison above could fail).
  const fs::path d = dir / "default";
  ASSERT_EQ(sh(kExe + kArgs + " --no-vtu --out " + d.string()).code, 0);
  const auto td = soilprobe::CsvTable::read(d / soilprobe::schema::kBiaxialCsv);
  const auto tb = soilprobe::CsvTable::read(b / soilprobe::schema::kBiaxialCsv);
  EXPECT_GT(std::abs(td.column(col::q).back() - tb.column(col::q).back()),
            1e-3 * std::abs(td.column(col::q).back()));
}

TEST(FemCommand, AnUnknownMaterialIsNamed) {
  const Shell r = sh(kExe + " fem --material no-such-law --out " + fresh_dir("bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no-such-law"), std::string::npos) << r.output;
}

TEST(FemCommand, SerialAndTwoRankMpiRunsAgree) {
  if (sh("command -v mpirun").code != 0) GTEST_SKIP() << "mpirun not found";
  const fs::path serial = fresh_dir("serial"), mpi = fresh_dir("mpi");
  const Shell a = sh(kExe + kArgs + " --no-vtu --out " + serial.string());
  ASSERT_EQ(a.code, 0) << a.output;
  // A test process that already used MPI (a singleton) carries OMPI_/PMIX_ variables that
  // would make mpirun think it runs inside a job: start it with a clean MPI environment.
  const std::string clean_env =
      "for v in $(env | sed -n 's/^\\(OMPI_[^=]*\\|PMIX_[^=]*\\)=.*/\\1/p'); do unset $v; done; ";
  const Shell b = sh(clean_env + "mpirun --allow-run-as-root --oversubscribe -n 2 " + kExe + kArgs +
                   " --vtu-every 8 --out " + mpi.string());
  ASSERT_EQ(b.code, 0) << b.output;
  const auto ta = soilprobe::CsvTable::read(serial / soilprobe::schema::kBiaxialCsv);
  const auto tb = soilprobe::CsvTable::read(mpi / soilprobe::schema::kBiaxialCsv);
  ASSERT_EQ(ta.rows(), tb.rows());
  for (const char* c : {col::p, col::q, col::e, col::gamma, col::sigma_a})
    for (std::size_t i = 0; i < ta.rows(); ++i) {
      const double x = ta.column(c)[i], y = tb.column(c)[i];
      EXPECT_NEAR(x, y, 1e-9 * (std::abs(x) + 1e-6)) << c << " row " << i;
    }
  const auto summary = soilprobe::read_json_file(mpi / soilprobe::schema::kSummaryJson);
  EXPECT_EQ(summary.at("fem").at("mpi_ranks"), 2);
  EXPECT_TRUE(fs::exists(mpi / "vtu" / "fields_0008.pvtu"));
  EXPECT_TRUE(fs::exists(mpi / "vtu" / "fields_0008.0001.vtu"));
}

}  // namespace

// `mpirun -n 2 soilprobe probe ...` (app/campaign_mpi.hpp): each rank computes its share of
// the envelope, rank 0 gathers and writes it, and the envelope equals the single-process
// one bit for bit; rank 0's folder holds every run, so a plain rerun reuses them all.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/result_files.hpp"
#include "dem/state_file.hpp"
#include "packing_fixture.hpp"

namespace fs = std::filesystem;
using soilprobe::CsvTable;

namespace {

int run(const std::string& cmd, const fs::path& log) {
  return std::system((cmd + " > " + log.string() + " 2>&1").c_str());
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(MpiCampaign, TwoRanksGiveTheSingleProcessEnvelope) {
#ifndef SOILPROBE_MPIEXEC
  GTEST_SKIP() << "no mpirun found at configure time";
#else
  const fs::path dir = fs::temp_directory_path() / "soilprobe_test_mpi";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path state = dir / "iso.state";
  soilprobe::dem::save_state(soilprobe::dem::test::small_isotropic_packing(), state);
  // Open MPI refuses to start as root without these (CI containers run as root).
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string exe = std::string(SOILPROBE_BIN_DIR) + "/soilprobe";
  // The start state is already at (p, q) and relaxed by the engine's default criterion, which
  // the runs keep (the approach is one check): this test is about the ranks, not the
  // mechanics. Probes of 5 % p, their wall tolerance 0.02 x 0.05 = 1e-3.
  const std::string args = " probe --state " + state.string() +
                           " --p 160e3 --q 0 --directions 4 --amplitude 0.05 --strain walls"
                           " --alpha4 100 --relax-kinetic 1e-4 --relax-unbalanced 1e-2 --relax-wall 1e-2"
                           " --workers 1 --out ";
  const int mpi = run(std::string(SOILPROBE_MPIEXEC) + " -n 2 --oversubscribe " + exe + args +
                          (dir / "mpi").string(),
                      dir / "mpi.log");
  ASSERT_EQ(mpi, 0) << slurp(dir / "mpi.log");
  const std::string log = slurp(dir / "mpi.log");
  EXPECT_NE(log.find("2 gathered from other ranks"), std::string::npos) << log;
  ASSERT_EQ(run(exe + args + (dir / "serial").string(), dir / "serial.log"), 0) << slurp(dir / "serial.log");

  const CsvTable a = CsvTable::read(dir / "mpi" / "envelope.csv");
  const CsvTable b = CsvTable::read(dir / "serial" / "envelope.csv");
  ASSERT_EQ(a.rows(), 4u);
  ASSERT_EQ(b.rows(), 4u);
  for (const char* c : {"theta_deg", "de", "dgamma", "de_rve", "dgamma_rve"})
    for (std::size_t r = 0; r < 4; ++r) EXPECT_EQ(a.column(c)[r], b.column(c)[r]) << c << " row " << r;
  // Rank 0's folder has all four runs: a rerun without MPI computes nothing.
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(fs::exists(dir / "mpi" / "runs" / ("probe_00" + std::to_string(k) + ".json")));
  ASSERT_EQ(run(exe + args + (dir / "mpi").string(), dir / "rerun.log"), 0);
  EXPECT_NE(slurp(dir / "rerun.log").find("0 runs computed, 4 reused"), std::string::npos)
      << slurp(dir / "rerun.log");
#endif
}

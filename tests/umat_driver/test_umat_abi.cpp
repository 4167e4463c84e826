// The Abaqus entry point umat_ of libsoilprobe_umat.so: a real Fortran caller gets the C++
// interface's stress, state and tangent bit for bit; bad input gives PNEWDT < 1, a message
// naming element, point and law, the stress untouched and no NaN.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "constitutive/material_registry.hpp"

using namespace soilprobe::constitutive;

namespace {

const std::string kLib = std::string(SOILPROBE_LIB_DIR) + "/libsoilprobe_umat.so";
const std::string kCaller = std::string(SOILPROBE_BIN_DIR) + "/umat_fortran_caller";

using UmatFn = void (*)(double*, double*, double*, double*, double*, double*, double*, double*,
                        double*, double*, const double*, const double*, const double*,
                        const double*, const double*, const double*, const double*,
                        const double*, const char*, const int*, const int*, const int*,
                        const int*, const double*, const int*, const double*, const double*,
                        double*, const double*, const double*, const double*, const int*,
                        const int*, const int*, const int*, const int*, const int*,
                        std::size_t);

UmatFn load_umat(const char* symbol = "umat_") {
  static void* handle = dlopen(kLib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) return nullptr;
  return reinterpret_cast<UmatFn>(dlsym(handle, symbol));
}

/// One call of umat_ from C++ with a blank-padded CMNAME, as a Fortran host makes it.
struct Call {
  std::string cmname = "SP_ELASTIC";
  int ntens = 4, ndi = 3, nshr = 1, noel = 11, npt = 2;
  std::vector<double> props{1e8, 0.3};
  std::vector<double> stress{-1e5, -1e5, -1e5, 0, 0, 0};
  std::vector<double> statev = std::vector<double>(8, 0.0);
  std::vector<double> dstran{-1e-4, -2e-4, 0, 1e-4, 0, 0};
  std::vector<double> ddsdde = std::vector<double>(36, -7.0);  // sentinel
  double pnewdt = 1.0;
  std::size_t cmname_length = 80;  ///< the hidden Fortran argument
  bool nul_padded = false;         ///< OOFEM's strncpy'd buffer instead of blanks
  int nstatv() const { return static_cast<int>(statev.size()); }

  void run(UmatFn f) {
    char name[80];
    std::fill(name, name + 80, nul_padded ? '\0' : ' ');
    std::copy(cmname.begin(), cmname.end(), name);
    double sse = 0, spd = 0, scd = 0, rpl = 0, drpldt = 0, dtime = 1, temp = 0, dtemp = 0;
    double ddsddt[6] = {}, drplde[6] = {}, stran[6] = {}, time[2] = {}, predef[1] = {},
           dpred[1] = {}, coords[3] = {}, celent = 1;
    double drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, f0[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1},
           f1[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    int nst = nstatv(), np = static_cast<int>(props.size()), layer = 1, kspt = 1, kinc = 1;
    int jstep[4] = {1, 0, 0, 0};
    f(stress.data(), statev.data(), ddsdde.data(), &sse, &spd, &scd, &rpl, ddsddt, drplde,
      &drpldt, stran, dstran.data(), time, &dtime, &temp, &dtemp, predef, dpred, name, &ndi,
      &nshr, &ntens, &nst, props.data(), &np, coords, drot, &pnewdt, &celent, f0, f1, &noel, &npt,
      &layer, &kspt, jstep, &kinc, cmname_length);
  }
};

struct FortranResult {
  std::vector<double> stress, statev, ddsdde;
  double pnewdt = 0;
};

std::string join(const std::vector<double>& v, std::size_t n) {
  std::ostringstream s;
  s.precision(17);
  for (std::size_t i = 0; i < n; ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

FortranResult run_fortran(const std::string& cmname, int ntens, const std::vector<double>& props,
                          const std::vector<double>& stress, const std::vector<double>& statev,
                          const std::vector<double>& dstran) {
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/umat_in_" + std::to_string(::getpid()) + ".txt";
  const std::string out = dir + "/umat_out_" + std::to_string(::getpid()) + ".txt";
  {
    std::ofstream f(in);
    f << cmname << "\n"
      << ntens << " " << statev.size() << " " << props.size() << " 3 " << ntens - 3 << "\n"
      << join(props, props.size()) << "\n"
      << join(stress, static_cast<std::size_t>(ntens)) << "\n"
      << (statev.empty() ? std::string("0") : join(statev, statev.size())) << "\n"
      << join(dstran, static_cast<std::size_t>(ntens)) << "\n";
  }
  const std::string cmd = kCaller + " < " + in + " > " + out + " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(out);
  FortranResult r;
  std::string line;
  std::vector<double>* target = nullptr;
  while (std::getline(f, line)) {
    if (line == "STRESS") target = &r.stress;
    else if (line == "STATEV") target = &r.statev;
    else if (line == "DDSDDE") target = &r.ddsdde;
    else if (line == "PNEWDT") target = nullptr;
    else if (target) target->push_back(std::strtod(line.c_str(), nullptr));
    else r.pnewdt = std::strtod(line.c_str(), nullptr);
  }
  return r;
}

}  // namespace

TEST(UmatAbi, ExportsOnlyTheEntryPoints) {
  void* h = dlopen(kLib.c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(h, nullptr) << dlerror();
  EXPECT_NE(dlsym(h, "umat_"), nullptr);
  EXPECT_NE(dlsym(h, "umat"), nullptr);
  EXPECT_NE(dlsym(h, "soilprobe_umat_"), nullptr);
  for (const char* per_law : {"sp_elastic_", "sp_elastic_p_", "sp_ep2z_", "sp_dp_", "sp_wu_", "sp_vw_"})
    EXPECT_NE(dlsym(h, per_law), nullptr) << per_law;
  // No C++ symbol leaks into the host's namespace.
  EXPECT_EQ(dlsym(h, "_ZN9soilprobe12constitutive17builtin_materialsEv"), nullptr);
  dlclose(h);
}

class FortranCaller : public ::testing::TestWithParam<int> {};

TEST_P(FortranCaller, MatchesTheCxxInterfaceForEveryLaw) {
  const int ntens = GetParam();
  const std::vector<double> dstran{-2e-4, -5e-4, 0.0, 1e-4, 3e-5, -2e-5};
  int compared = 0;
  for (const MaterialInfo& info : builtin_materials()) {
    SCOPED_TRACE(info.name);
    const std::vector<double> props = parse_props(info, "");
    const auto law = info.make(props);
    Vector s(ntens), de(ntens);
    for (int k = 0; k < ntens; ++k) {
      s[k] = k < 3 ? -1e5 : 0.0;
      de[k] = dstran[static_cast<std::size_t>(k)];
    }
    s[1] = -1.4e5;  // a deviatoric state
    std::vector<double> stress(s.data(), s.data() + ntens);
    StateVector sv;
    law->initialize_state(s, sv);
    const std::vector<double> statev0(static_cast<std::size_t>(sv.size()), 0.0);
    Matrix D = Matrix::Zero(ntens, ntens);
    const UpdateResult r = law->update(de, 1.0, s, sv, D);

    const FortranResult f = run_fortran(info.cmname_prefix, ntens, props, stress, statev0, dstran);
    ASSERT_EQ(f.stress.size(), static_cast<std::size_t>(ntens));
    ASSERT_EQ(f.ddsdde.size(), static_cast<std::size_t>(ntens * ntens));
    if (!r.ok) {
      EXPECT_LT(f.pnewdt, 1.0);
      for (int k = 0; k < ntens; ++k) EXPECT_EQ(f.stress[k], stress[k]);
      continue;
    }
    for (int k = 0; k < ntens; ++k) EXPECT_EQ(f.stress[k], s[k]) << "STRESS(" << k + 1 << ")";
    ASSERT_EQ(f.statev.size(), static_cast<std::size_t>(sv.size()));
    for (Eigen::Index i = 0; i < sv.size(); ++i) EXPECT_EQ(f.statev[i], sv[i]) << "STATEV " << i;
    for (int j = 0; j < ntens; ++j)
      for (int i = 0; i < ntens; ++i)
        EXPECT_EQ(f.ddsdde[i + ntens * j], D(i, j)) << "DDSDDE(" << i + 1 << "," << j + 1 << ")";
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

INSTANTIATE_TEST_SUITE_P(PlaneStrainAnd3D, FortranCaller, ::testing::Values(4, 6));

TEST(UmatAbi, CmnameIsBlankPaddedCaseInsensitiveAndLongestPrefix) {
  UmatFn f = load_umat();
  ASSERT_NE(f, nullptr);
  Call a;
  a.cmname = "sp_elastic";
  a.run(f);
  EXPECT_EQ(a.pnewdt, 1.0);
  // E = 1e8, nu = 0.3, plane strain: d sigma_11 = lambda tr + 2G d eps_11
  const double lambda = 1e8 * 0.3 / (1.3 * 0.4), G = 1e8 / 2.6;
  EXPECT_NEAR(a.stress[0], -1e5 + lambda * -3e-4 + 2 * G * -1e-4, 1e-6);
  EXPECT_NEAR(a.stress[3], G * 1e-4, 1e-9);
  EXPECT_NEAR(a.ddsdde[0], lambda + 2 * G, 1e-6);
  // C hosts without the hidden length (garbage on the stack) and with NUL padding.
  for (std::size_t garbage : {std::size_t{0}, std::size_t{3}, std::size_t{1} << 40}) {
    Call c;
    c.cmname_length = garbage;
    c.nul_padded = garbage == 3;
    c.run(f);
    EXPECT_EQ(c.pnewdt, 1.0) << garbage;
    EXPECT_EQ(c.stress, a.stress) << garbage;
  }
  // SP_ELASTIC_P wants 4 PROPS: with SP_ELASTIC's 2 it must refuse, not take SP_ELASTIC.
  Call b;
  b.cmname = "SP_ELASTIC_P";
  testing::internal::CaptureStderr();
  b.run(f);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_LT(b.pnewdt, 1.0);
  EXPECT_NE(err.find("NPROPS"), std::string::npos) << err;
}

TEST(UmatAbi, PerLawEntryPointsIgnoreCmname) {
  Call a;
  a.run(load_umat());
  Call b;
  b.cmname = "";  // Code_Aster-style host: whatever CMNAME
  b.run(load_umat("sp_elastic_"));
  EXPECT_EQ(b.pnewdt, 1.0);
  EXPECT_EQ(b.stress, a.stress);
  EXPECT_EQ(b.ddsdde, a.ddsdde);
  // sp_dp_ with elastic PROPS: Drucker-Prager's NPROPS, not CMNAME's law, decides.
  Call c;
  testing::internal::CaptureStderr();
  c.run(load_umat("sp_dp_"));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_LT(c.pnewdt, 1.0);
  EXPECT_NE(err.find("drucker-prager expects 6"), std::string::npos) << err;
}

TEST(UmatAbi, BadInputRequestsASmallerStepAndLeavesEverythingUntouched) {
  UmatFn f = load_umat();
  ASSERT_NE(f, nullptr);
  struct Case {
    const char* what;
    std::function<void(Call&)> spoil;
    const char* expect;
  };
  const std::vector<Case> cases{
      {"NTENS 5", [](Call& c) { c.ntens = 5; c.nshr = 2; }, "NTENS = 5"},
      {"NTENS 3 plane stress", [](Call& c) { c.ntens = 3; c.ndi = 2; }, "NTENS = 3"},
      {"NPROPS", [](Call& c) { c.props = {1e8}; }, "NPROPS = 1"},
      {"nu out of range", [](Call& c) { c.props = {1e8, 0.7}; }, "nu"},
      {"negative E", [](Call& c) { c.props = {-1e8, 0.3}; }, "E"},
      {"NaN PROPS", [](Call& c) { c.props = {std::nan(""), 0.3}; }, "PROPS"},
      {"unknown CMNAME", [](Call& c) { c.cmname = "MY_LAW"; }, "CMNAME prefix"},
      {"NaN DSTRAN", [](Call& c) { c.dstran[1] = std::nan(""); }, "non-finite"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    Call c;
    k.spoil(c);
    const auto stress0 = c.stress;
    const auto statev0 = c.statev;
    testing::internal::CaptureStderr();
    c.run(f);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_LT(c.pnewdt, 1.0);
    EXPECT_EQ(c.stress, stress0);
    EXPECT_EQ(c.statev, statev0);
    for (double x : c.ddsdde) EXPECT_EQ(x, -7.0);  // not even partly written
    EXPECT_NE(err.find("element 11"), std::string::npos) << err;
    EXPECT_NE(err.find("point 2"), std::string::npos) << err;
    EXPECT_NE(err.find(k.expect), std::string::npos) << err;
  }
}

TEST(UmatAbi, TooFewStateVariablesAreRefused) {
  UmatFn f = load_umat();
  ASSERT_NE(f, nullptr);
  for (const MaterialInfo& info : builtin_materials()) {
    const auto law = info.make(parse_props(info, ""));
    const std::size_t n = law->state_names().size();
    if (n == 0) continue;
    SCOPED_TRACE(info.name);
    Call c;
    c.cmname = info.cmname_prefix;
    c.props = parse_props(info, "");
    c.statev.assign(n - 1, 0.0);
    testing::internal::CaptureStderr();
    c.run(f);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_LT(c.pnewdt, 1.0);
    EXPECT_NE(err.find("NSTATV"), std::string::npos) << err;
  }
}

// Issue 31: a bad state (a void ratio <= 0 in STATEV, a tensile principal stress in STRESS)
// asked PNEWDT = 0.5 while every other bad input got 0.25. A retried increment starts from
// the same STRESS and STATEV, so no increment size repairs it: bad input is one rule,
// PNEWDT = 0.25 (docs/umat.md), with one line on stderr and nothing written.
TEST(UmatAbi, BadInputStateGetsTheBadInputPnewdt) {
  UmatFn f = load_umat();
  ASSERT_NE(f, nullptr);
  const std::vector<double> vw = parse_props(find_material("von-wolffersdorff"), "");
  const std::vector<double> wu = parse_props(find_material("wu-bauer"), "");
  struct Case {
    const char* what;
    std::function<void(Call&)> spoil;
    const char* expect;
  };
  const std::vector<Case> cases{
      {"negative void ratio",
       [&](Call& c) { c.cmname = "SP_VW"; c.props = vw; c.statev[0] = -0.1; },
       "void ratio e = -0.1 <= 0"},
      {"von Wolffersdorff, one tensile principal stress",
       [&](Call& c) { c.cmname = "SP_VW"; c.props = vw; c.stress[2] = 2e4; },
       "tensile principal stress"},
      {"Wu-Bauer, one tensile principal stress",
       [&](Call& c) { c.cmname = "SP_WU"; c.props = wu; c.stress[2] = 2e4; },
       "tensile principal stress"},
      {"Wu-Bauer, tensile mean stress",
       [&](Call& c) { c.cmname = "SP_WU"; c.props = wu; c.stress = {1e5, 1e5, 1e5, 0, 0, 0}; },
       "tr(sigma) = 300000 Pa"},
      {"NaN STATEV", [&](Call& c) { c.cmname = "SP_VW"; c.props = vw; c.statev[0] = std::nan(""); },
       "non-finite"},
      {"NTENS 5", [](Call& c) { c.ntens = 5; c.nshr = 2; }, "NTENS = 5"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    Call c;
    c.pnewdt = 1e36;  // Abaqus passes a large value
    k.spoil(c);
    const auto stress0 = c.stress;
    const auto statev0 = c.statev;
    testing::internal::CaptureStderr();
    c.run(f);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(c.pnewdt, 0.25);
    EXPECT_EQ(c.stress, stress0);
    // Bit for bit, so that an untouched NaN compares equal.
    ASSERT_EQ(c.statev.size(), statev0.size());
    EXPECT_EQ(std::memcmp(c.statev.data(), statev0.data(), statev0.size() * sizeof(double)), 0);
    for (double x : c.ddsdde) EXPECT_EQ(x, -7.0);
    EXPECT_NE(err.find(k.expect), std::string::npos) << err;
    EXPECT_EQ(err.find("nan"), std::string::npos) << err;
  }
}

// Issue 31: SP_WU took a 50 % compressive strain increment and returned sigma_11 = -2.4e66 Pa
// with PNEWDT untouched. An increment beyond the documented bound asks for a smaller one
// (PNEWDT < 1, stderr names the bound) and writes nothing; so does a result beyond the
// stress-growth bound. Von Wolffersdorff alike.
TEST(UmatAbi, OversizedHypoplasticIncrementAsksForASmallerOne) {
  UmatFn f = load_umat();
  ASSERT_NE(f, nullptr);
  for (const char* law : {"wu-bauer", "von-wolffersdorff"}) {
    const MaterialInfo& info = find_material(law);
    SCOPED_TRACE(law);
    for (double d : {-0.5, -0.025}) {  // beyond the size bound; within it but growing > 10x
      Call c;
      c.cmname = info.cmname_prefix;
      c.props = parse_props(info, "");
      c.ntens = 6;
      c.nshr = 3;
      c.stress = {-1e5, -1e5, -1e5, 0, 0, 0};
      c.dstran = {d, d, d, 0, 0, 0};
      if (d == -0.5) c.dstran = {d, 0, 0, 0, 0, 0};
      c.pnewdt = 1e36;
      const auto stress0 = c.stress;
      testing::internal::CaptureStderr();
      c.run(f);
      const std::string err = testing::internal::GetCapturedStderr();
      EXPECT_LT(c.pnewdt, 1.0) << d;
      EXPECT_GE(c.pnewdt, 0.1) << d;
      EXPECT_EQ(c.stress, stress0) << d;
      EXPECT_NE(err.find("asking for a smaller increment"), std::string::npos) << err;
      EXPECT_NE(err.find(d == -0.5 ? "strain increment |deps| = 0.5" : "grows by a factor"),
                std::string::npos)
          << err;
    }
  }
}

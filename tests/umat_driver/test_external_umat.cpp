// The reverse of the ABI: a Material wrapping an external UMAT library (dlopen). Loading
// libsoilprobe_umat.so itself as the "external" library must reproduce every built-in law
// bit for bit, through the point driver; make_material() errors name the culprit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "constitutive/external_umat.hpp"
#include "constitutive/material_registry.hpp"
#include "constitutive/point_driver.hpp"

using namespace soilprobe;
using namespace soilprobe::constitutive;

namespace {
const std::string kLib = std::string(SOILPROBE_LIB_DIR) + "/libsoilprobe_umat.so";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}
}  // namespace

class ExternalUmatBitForBit : public ::testing::TestWithParam<int> {};

TEST_P(ExternalUmatBitForBit, ReproducesEveryBuiltinLawThroughTheDriver) {
  const int ntens = GetParam();
  int compared = 0;
  for (const MaterialInfo& info : builtin_materials()) {
    SCOPED_TRACE(info.name);
    const auto builtin = make_material(info.name, "");
    const auto external = make_material("umat:" + kLib + ":" + info.cmname_prefix, "");
    EXPECT_EQ(external->props(), builtin->props());
    loading::BiaxialCompression prog;
    prog.lateral_Pa = 1e5;
    prog.axial_strain = 0.02;
    prog.increments = 40;
    ProgramOptions opt;
    opt.driver.ntens = ntens;
    std::string builtin_error, external_error;
    CsvTable a({"none"}), b({"none"});
    try {
      a = drive_biaxial(*builtin, prog, opt);
    } catch (const ComputationError& e) {
      builtin_error = e.what();
    }
    try {
      b = drive_biaxial(*external, prog, opt);
    } catch (const ComputationError& e) {
      external_error = e.what();
    }
    ASSERT_EQ(builtin_error.empty(), external_error.empty()) << builtin_error << " | "
                                                             << external_error;
    if (!builtin_error.empty()) continue;
    ASSERT_EQ(a.rows(), b.rows());
    ASSERT_EQ(a.columns(), b.columns());
    for (std::size_t r = 0; r < a.rows(); ++r)
      for (std::size_t c = 0; c < a.columns().size(); ++c) {
        if (a.columns()[c] == "void_ratio" && !builtin->state_names().empty()) continue;
        ASSERT_EQ(a.at(r, c), b.at(r, c)) << "row " << r << " column " << a.columns()[c];
      }
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

INSTANTIATE_TEST_SUITE_P(PlaneStrainAnd3D, ExternalUmatBitForBit, ::testing::Values(4, 6));

TEST(ExternalUmat, SingleUpdateEqualsTheBuiltinIncludingStateAndTangent) {
  for (const MaterialInfo& info : builtin_materials()) {
    SCOPED_TRACE(info.name);
    const auto builtin = make_material(info.name, "");
    const auto external = make_external_umat(kLib, info.cmname_prefix, builtin->props(),
                                             static_cast<int>(builtin->state_names().size()));
    const int nb = static_cast<int>(builtin->state_names().size());
    EXPECT_EQ(static_cast<int>(external->state_names().size()), nb + 11);
    Vector s(6), de(6);
    s << -1e5, -1.3e5, -1e5, 2e3, 0, 0;
    de << -1e-4, -3e-4, 0, 2e-5, 1e-5, 0;
    Vector s1 = s, s2 = s;
    StateVector v1, v2;
    builtin->initialize_state(s, v1);
    external->initialize_state(s, v2);
    Matrix D1(6, 6), D2(6, 6);
    const auto r1 = builtin->update(de, 1.0, s1, v1, D1);
    const auto r2 = external->update(de, 1.0, s2, v2, D2);
    ASSERT_EQ(r1.ok, r2.ok) << r1.message << " | " << r2.message;
    if (!r1.ok) continue;
    EXPECT_EQ(s1, s2);
    EXPECT_EQ(D1, D2);
    for (int i = 0; i < nb; ++i) EXPECT_EQ(v1[i], v2[i]);
    // The wrapper carries STRAN and TIME for the UMAT.
    for (int k = 0; k < 6; ++k) EXPECT_EQ(v2[nb + k], de[k]);
    EXPECT_EQ(v2[nb + 6], 1.0);
  }
}

TEST(ExternalUmat, AFailedUmatCallIsOkFalseWithStressUntouched) {
  const auto m = make_external_umat(kLib, "SP_ELASTIC", {1e8, 0.7}, 0);  // nu out of range
  Vector s = Vector::Constant(4, -1e5), de = Vector::Constant(4, -1e-4);
  const Vector s0 = s;
  StateVector v;
  m->initialize_state(s, v);
  Matrix D(4, 4);
  ::testing::internal::CaptureStderr();
  const auto r = m->update(de, 1.0, s, v, D);
  ::testing::internal::GetCapturedStderr();
  EXPECT_FALSE(r.ok);
  EXPECT_LT(r.pnewdt, 1.0);
  EXPECT_EQ(s, s0);
  EXPECT_NE(r.message.find("PNEWDT"), std::string::npos) << r.message;
}

TEST(MakeMaterial, ErrorsNameTheCulprit) {
  EXPECT_NE(message_of([] { make_material("granite", ""); }).find("granite"), std::string::npos);
  EXPECT_NE(message_of([] { make_material("elastic", "E=1e8,nuu=0.3"); }).find("nuu"),
            std::string::npos);
  EXPECT_NE(message_of([] { make_material("umat:/no/such/lib.so:SP_ELASTIC", ""); })
                .find("/no/such/lib.so"),
            std::string::npos);
  EXPECT_NE(message_of([] { make_material("umat:" + kLib + ":SP_ELASTIC", "1e8,abc"); })
                .find("PROPS(2)"),
            std::string::npos);
  EXPECT_NE(message_of([] { make_material("umat:" + kLib + ":MY_LAW", ""); }).find("MY_LAW"),
            std::string::npos);
  EXPECT_NE(message_of([] { make_material("umat:" + kLib, ""); }).find("umat:LIB.so:CMNAME"),
            std::string::npos);
  EXPECT_NE(message_of([] { make_material("umat:" + kLib + ":MY_LAW", "a=1"); }).find("SP_"),
            std::string::npos);
  // A library without a UMAT: the C library itself.
  EXPECT_NE(message_of([] { make_material("umat:libm.so.6:MY_LAW", "1"); }).find("no UMAT"),
            std::string::npos);
}

// The optional NSTATV, the last field, is read strictly: a bad one is refused as an NSTATV
// instead of making the CMNAME "-1" of a library "LIB.so:SP_DP" (or an std::out_of_range).
TEST(MakeMaterial, ABadNstatvIsNamed) {
  for (const std::string nstatv : {"-1", "+3", "1e3", "abc", "99999999999", "100001"}) {
    for (const std::string& lib : {std::string("LIB.so"), kLib}) {
      const std::string m = message_of([&] { make_material("umat:" + lib + ":SP_DP:" + nstatv, "1,2"); });
      EXPECT_NE(m.find("NSTATV"), std::string::npos) << lib << " " << nstatv << ": " << m;
      EXPECT_NE(m.find("'" + nstatv + "'"), std::string::npos) << lib << " " << nstatv << ": " << m;
    }
  }
  EXPECT_NE(message_of([] { make_material("umat:LIB.so:7", ""); }).find("umat:LIB.so:CMNAME"), std::string::npos);
  // A good one, and a library path with a ':' in it (not a library before the ':').
  EXPECT_EQ(make_material("umat:" + kLib + ":SP_ELASTIC:0", "2e8,0.25")->state_names().size(), 11u);
  EXPECT_NE(message_of([] { make_material("umat:/no/such:dir/lib.so:SP_ELASTIC", "1,2"); })
                .find("/no/such:dir/lib.so"),
            std::string::npos);
}

TEST(MakeMaterial, UmatSpellingsOfProps) {
  // Values, name=value for soilprobe's own CMNAMEs, NSTATV suffix, params.json.
  const auto a = make_material("umat:" + kLib + ":SP_ELASTIC", "2e8,0.25");
  EXPECT_EQ(a->props(), (std::vector<double>{2e8, 0.25}));
  const auto b = make_material("umat:" + kLib + ":sp_elastic", "E=2e8,nu=0.25");
  EXPECT_EQ(b->props(), a->props());
  const auto c = make_material("umat:" + kLib + ":SP_ELASTIC:3", "2e8,0.25");
  EXPECT_EQ(c->state_names().size(), 3u + 11u);
  const std::filesystem::path f = std::filesystem::temp_directory_path() /
                                  ("soilprobe_params_" + std::to_string(::getpid()) + ".json");
  std::ofstream(f) << R"({"models": {"my": {"material": "elastic", "cmname": "SP_ELASTIC",
                         "props": [3e8, 0.2], "nstatv": 2}}})";
  const auto d = make_material("umat:" + kLib + ":SP_ELASTIC", f.string());
  EXPECT_EQ(d->props(), (std::vector<double>{3e8, 0.2}));
  EXPECT_EQ(d->state_names().size(), 2u + 11u);
  std::filesystem::remove(f);
  // A built-in by name.
  EXPECT_EQ(make_material("elastic", "E=5e7")->props()[0], 5e7);
}

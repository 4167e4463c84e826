// A Material calling an Abaqus UMAT from a shared library (the reverse of umat_abi.cpp).
//
// The Material interface is incremental (stress, statev, dstrain in; stress, statev,
// tangent out), but a UMAT also reads the total strain STRAN, the time, and accumulates the
// energies SSE, SPD, SCD. The wrapper keeps those in the state vector after the UMAT's own
// STATEV, so that a material point's whole history lives with the caller as the interface
// demands:
//   statev = [ STATEV(1..NSTATV) | STRAN(1..6) | TIME(2) (total time) | SSE | SPD | SCD ]
// (11 entries after NSTATV; STRAN in Abaqus order with engineering shear, NTENS used).
// initialize_state() starts everything at zero, as Abaqus does without SDVINI; soilprobe's
// own libsoilprobe_umat.so initializes an all-zero STATEV from the law (umat_abi.cpp).
//
// The call itself: CMNAME blank-padded to 80 characters with the hidden length argument of
// the Fortran convention, one element/point (NOEL = NPT = 1), COORDS = 0, DROT = identity,
// DFGRD0/1 = I + strain (small strain), CELENT = 1, KSTEP = 1, KINC = increment counter 1.
// A UMAT that sets PNEWDT < 1 or returns non-finite values leaves stress and state
// unchanged and reports ok = false with its PNEWDT.
#include "constitutive/external_umat.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/text.hpp"

namespace soilprobe::constitutive {

namespace {

using UmatFn = void (*)(double* stress, double* statev, double* ddsdde, double* sse, double* spd,
                        double* scd, double* rpl, double* ddsddt, double* drplde, double* drpldt,
                        const double* stran, const double* dstran, const double* time,
                        const double* dtime, const double* temp, const double* dtemp,
                        const double* predef, const double* dpred, const char* cmname,
                        const int* ndi, const int* nshr, const int* ntens, const int* nstatv,
                        const double* props, const int* nprops, const double* coords,
                        const double* drot, double* pnewdt, const double* celent,
                        const double* dfgrd0, const double* dfgrd1, const int* noel,
                        const int* npt, const int* layer, const int* kspt, const int* jstep,
                        const int* kinc, std::size_t cmname_length);

constexpr int kExtra = 11;  // STRAN(6), TIME(2), SSE, SPD, SCD

/// The loaded library, shared by the clones of a material; dlclose when the last goes.
struct Library {
  void* handle = nullptr;
  UmatFn umat = nullptr;
  std::string path;
  ~Library() {
    if (handle) dlclose(handle);
  }
};

class ExternalUmat final : public Material {
 public:
  ExternalUmat(std::shared_ptr<Library> lib, std::string cmname, std::vector<double> props,
               int nstatv)
      : lib_(std::move(lib)), cmname_(std::move(cmname)), props_(std::move(props)),
        nstatv_(nstatv) {
    cmname_padded_.fill(' ');
    std::memcpy(cmname_padded_.data(), cmname_.data(), std::min<std::size_t>(80, cmname_.size()));
  }

  std::string name() const override { return "umat:" + lib_->path + ":" + cmname_; }
  std::vector<ParameterSpec> parameter_specs() const override {
    std::vector<ParameterSpec> s;
    for (std::size_t i = 0; i < props_.size(); ++i)
      s.push_back({"PROPS(" + std::to_string(i + 1) + ")", "", "PROPS of the external UMAT " + cmname_,
                   props_[i], -HUGE_VAL, HUGE_VAL});
    return s;
  }
  std::vector<double> props() const override { return props_; }
  std::vector<std::string> state_names() const override {
    std::vector<std::string> n;
    for (int i = 0; i < nstatv_; ++i) n.push_back("STATEV(" + std::to_string(i + 1) + ")");
    for (int i = 0; i < 6; ++i) n.push_back("STRAN(" + std::to_string(i + 1) + ")");
    for (const char* x : {"TIME(1)", "TIME(2)", "SSE", "SPD", "SCD"}) n.emplace_back(x);
    return n;
  }
  void initialize_state(const Vector&, StateVector& statev) const override {
    statev = StateVector::Zero(nstatv_ + kExtra);
  }

  UpdateResult update(const Vector& dstrain, double dtime, Vector& stress, StateVector& statev,
                      Matrix& ddsdde) const override {
    const int ntens = static_cast<int>(dstrain.size());
    if ((ntens != 4 && ntens != 6) || stress.size() != ntens)
      return {false, 0.25, name() + ": NTENS must be 4 or 6 and equal for stress and dstrain"};
    if (statev.size() != nstatv_ + kExtra)
      return {false, 0.25, name() + ": state vector of " + std::to_string(statev.size()) +
                               " entries, expected NSTATV + 11 = " +
                               std::to_string(nstatv_ + kExtra)};
    if (!dstrain.allFinite() || !stress.allFinite() || !statev.allFinite() || !std::isfinite(dtime))
      return {false, 0.25, name() + ": non-finite input"};

    std::array<double, 6> s{}, stran{}, dstran{};
    for (int k = 0; k < ntens; ++k) {
      s[k] = stress[k];
      stran[k] = statev[nstatv_ + k];
      dstran[k] = dstrain[k];
    }
    // STATEV for the call: on the stack for up to 64 variables (no allocation per update),
    // one spare entry so that it is a valid address even when NSTATV = 0.
    std::array<double, 65> sv_small{};
    std::vector<double> sv_large;
    double* sv = sv_small.data();
    if (nstatv_ >= static_cast<int>(sv_small.size())) {
      sv_large.assign(static_cast<std::size_t>(nstatv_) + 1, 0.0);
      sv = sv_large.data();
    }
    std::copy(statev.data(), statev.data() + nstatv_, sv);
    std::array<double, 36> D{};
    double sse = statev[nstatv_ + 8], spd = statev[nstatv_ + 9], scd = statev[nstatv_ + 10];
    double rpl = 0, drpldt = 0;
    std::array<double, 6> ddsddt{}, drplde{};
    const double time[2] = {statev[nstatv_ + 6], statev[nstatv_ + 7]};
    const double temp = 0, dtemp = 0, predef = 0, dpred = 0;
    const int ndi = 3, nshr = ntens - 3, nprops = static_cast<int>(props_.size());
    const double coords[3] = {0, 0, 0};
    const double drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double pnewdt = 1.0;
    const double celent = 1.0;
    // Small-strain deformation gradients (column-major 3x3), for UMATs that look at them.
    double f0[9], f1[9];
    const Eigen::Matrix3d e0 = strain_voigt_to_tensor(stran, ntens);
    Eigen::Matrix3d e1 = e0;
    {
      std::array<double, 6> total{};
      for (int k = 0; k < ntens; ++k) total[k] = stran[k] + dstran[k];
      e1 = strain_voigt_to_tensor(total, ntens);
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        f0[i + 3 * j] = (i == j) + e0(i, j);
        f1[i + 3 * j] = (i == j) + e1(i, j);
      }
    const int noel = 1, npt = 1, layer = 1, kspt = 1;
    const int jstep[4] = {1, 0, 0, 0};
    const int kinc = 1;
    const int nstatv_arg = nstatv_;
    lib_->umat(s.data(), sv, D.data(), &sse, &spd, &scd, &rpl, ddsddt.data(),
               drplde.data(), &drpldt, stran.data(), dstran.data(), time, &dtime, &temp, &dtemp,
               &predef, &dpred, cmname_padded_.data(), &ndi, &nshr, &ntens, &nstatv_arg,
               props_.data(), &nprops, coords, drot, &pnewdt, &celent, f0, f1, &noel, &npt,
               &layer, &kspt, jstep, &kinc, cmname_padded_.size());

    bool finite = std::isfinite(sse) && std::isfinite(spd) && std::isfinite(scd);
    for (int k = 0; k < ntens; ++k) finite = finite && std::isfinite(s[k]);
    for (int k = 0; k < ntens * ntens; ++k) finite = finite && std::isfinite(D[k]);
    for (int i = 0; i < nstatv_; ++i) finite = finite && std::isfinite(sv[i]);
    if (!std::isfinite(pnewdt)) pnewdt = 0.25;
    if (pnewdt < 1.0 || !finite) {
      return {false, std::min(pnewdt, 0.5),
              name() + (finite ? ": the UMAT asked for a smaller increment (PNEWDT = " +
                                     message_number(pnewdt) + ")"
                               : ": the UMAT returned non-finite values")};
    }
    for (int k = 0; k < ntens; ++k) stress[k] = s[k];
    for (int i = 0; i < nstatv_; ++i) statev[i] = sv[i];
    for (int k = 0; k < ntens; ++k) statev[nstatv_ + k] = stran[k] + dstran[k];
    statev[nstatv_ + 6] += dtime;
    statev[nstatv_ + 7] += dtime;
    statev[nstatv_ + 8] = sse;
    statev[nstatv_ + 9] = spd;
    statev[nstatv_ + 10] = scd;
    ddsdde.resize(ntens, ntens);
    for (int j = 0; j < ntens; ++j)
      for (int i = 0; i < ntens; ++i) ddsdde(i, j) = D[static_cast<std::size_t>(i + ntens * j)];
    return {true, pnewdt, ""};
  }

  std::unique_ptr<Material> clone() const override { return std::make_unique<ExternalUmat>(*this); }

 private:
  std::shared_ptr<Library> lib_;
  std::string cmname_;
  std::array<char, 80> cmname_padded_{};
  std::vector<double> props_;
  int nstatv_;
};

}  // namespace

std::unique_ptr<Material> make_external_umat(const std::string& library, const std::string& cmname,
                                             std::vector<double> props, int nstatv) {
  if (cmname.empty() || cmname.size() > 80)
    throw InputError(describe_bad_value("--material umat:" + library + ":CMNAME", "CMNAME",
                                        "1 to 80 characters", "'" + cmname + "'"));
  if (nstatv < 0)
    throw InputError(describe_bad_value("--material umat:" + library, "NSTATV", ">= 0",
                                        std::to_string(nstatv)));
  for (std::size_t i = 0; i < props.size(); ++i)
    if (!std::isfinite(props[i]))
      throw InputError(describe_bad_value("--props for umat:" + library + ":" + cmname,
                                          "PROPS(" + std::to_string(i + 1) + ")",
                                          "a finite number", message_number(props[i])));
  auto lib = std::make_shared<Library>();
  lib->path = library;
  dlerror();
  // RTLD_LOCAL: the UMAT's own symbols (and a second copy of soilprobe's, when the library
  // is libsoilprobe_umat.so) stay out of the global namespace.
  lib->handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib->handle) {
    const char* err = dlerror();
    throw InputError("--material umat:" + library + ":" + cmname + ": cannot load the library: " +
                     (err ? err : "unknown dlopen error"));
  }
  // gfortran and most Fortran compilers append one underscore; C UMATs may not.
  for (const char* sym : {"umat_", "umat", "UMAT", "UMAT_"}) {
    dlerror();
    void* f = dlsym(lib->handle, sym);
    if (f && !dlerror()) {
      lib->umat = reinterpret_cast<UmatFn>(f);
      break;
    }
  }
  if (!lib->umat)
    throw InputError("--material umat:" + library + ":" + cmname +
                     ": the library exports no UMAT entry point (looked for umat_, umat, UMAT, "
                     "UMAT_)");
  return std::make_unique<ExternalUmat>(std::move(lib), cmname, std::move(props), nstatv);
}

}  // namespace soilprobe::constitutive

// The Abaqus UMAT entry point of soilprobe's laws: build/lib/libsoilprobe_umat.so.
//
//   SUBROUTINE UMAT(STRESS,STATEV,DDSDDE,SSE,SPD,SCD,RPL,DDSDDT,DRPLDE,DRPLDT,
//  1 STRAN,DSTRAN,TIME,DTIME,TEMP,DTEMP,PREDEF,DPRED,CMNAME,NDI,NSHR,NTENS,
//  2 NSTATV,PROPS,NPROPS,COORDS,DROT,PNEWDT,CELENT,DFGRD0,DFGRD1,NOEL,NPT,
//  3 LAYER,KSPT,JSTEP,KINC)
//   CHARACTER*80 CMNAME
//
// Fortran calling convention (gfortran and Intel on Linux): the symbol is `umat_`, every
// argument is passed by reference, arrays are column-major (DDSDDE(NTENS,NTENS): entry
// (i, j) at ddsdde[i + NTENS*j]), and the length of the CHARACTER argument CMNAME is
// appended as a hidden trailing argument (size_t since gfortran 8). A C caller passes
// the same pointers and the length explicitly.
//
// The law is chosen by the prefix of CMNAME (blank-padded, case-insensitive; the longest
// matching prefix wins, so SP_ELASTIC_P is not SP_ELASTIC): SP_ELASTIC, SP_ELASTIC_P,
// SP_EP2Z, SP_DP, SP_WU, SP_VW (material_registry.cpp). PROPS is the law's PROPS array in
// the order of its parameter_specs() (docs/umat.md). Everything is already in the
// Material interface's conventions (Abaqus Voigt order 11,22,33,12,13,23, engineering shear
// strain, tension-positive), so the adapter only copies.
//
// Robustness: a bad NTENS/NDI/NSHR, NPROPS, a PROPS value out of its range, too small an
// NSTATV, non-finite input or a failed update sets PNEWDT < 1 (the host then retries a
// smaller increment or stops) and prints one line on stderr naming element, point, law and
// reason; STRESS, STATEV and DDSDDE are then left untouched. No exception crosses the
// boundary, nothing returns NaN. The values are one rule (docs/umat.md, PNEWDT): bad input,
// including a state outside the law's domain that the law reports, 0.25 (kBadInputPnewdt);
// an increment beyond a law's bound or a failed integration, the law's request.
//
// State variables: a STATEV that is all zeros on entry is taken as "not yet initialized"
// and filled by the law's initialize_state() at the current stress (e.g. the void ratio
// of SP_VW from its PROPS) — Abaqus users need no SDVINI. NSTATV must be at least the law's
// count; extra entries are left alone.
//
// CMNAME length: the hidden length is used when it is in [1, 80]; if no law matches and it
// is not 80, the name is read again as Abaqus' CHARACTER*80 up to the first NUL (C hosts
// such as MOOSE and OOFEM pass an 80-character buffer without the hidden argument).
//
// Speed: the law object is built from CMNAME + PROPS once and cached per thread (a small
// most-recently-used list), so a call costs a comparison of PROPS plus the update.
// SSE, SPD, SCD, RPL and the thermal outputs are not computed (left as passed).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "constitutive/law_support.hpp"
#include "constitutive/material_registry.hpp"

using soilprobe::constitutive::Material;
using soilprobe::constitutive::MaterialInfo;
using soilprobe::constitutive::Matrix;
using soilprobe::constitutive::StateVector;
using soilprobe::constitutive::UpdateResult;
using soilprobe::constitutive::Vector;

namespace {

// The bad-input PNEWDT of the laws themselves (a bad state is reported by the law), so that
// every kind of bad input gets the same value.
using soilprobe::constitutive::kBadInputPnewdt;

struct CachedLaw {
  std::string cmname;  ///< the CMNAME as the host spelled it (trimmed), the cache key
  const MaterialInfo* info = nullptr;
  std::vector<double> props;
  std::unique_ptr<Material> law;
  std::size_t nstate = 0;
};

/// Per-thread cache of laws by (CMNAME as spelled, PROPS), most recently used first, so
/// that a call with the same material as the last one costs one string and one PROPS
/// comparison: no registry lookup, no allocation.
std::vector<CachedLaw>& law_cache() {
  thread_local std::vector<CachedLaw> cache;
  return cache;
}

const CachedLaw* find_cached(std::string_view cmname, const double* props, int nprops) {
  auto& cache = law_cache();
  for (std::size_t i = 0; i < cache.size(); ++i) {
    CachedLaw& c = cache[i];
    if (static_cast<int>(c.props.size()) == nprops && c.cmname == cmname &&
        std::equal(c.props.begin(), c.props.end(), props)) {
      if (i != 0) std::rotate(cache.begin(), cache.begin() + static_cast<std::ptrdiff_t>(i),
                              cache.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return &cache.front();
    }
  }
  return nullptr;
}

/// Builds and caches the law of (info, props). Throws what info.make throws (bad PROPS).
const CachedLaw& insert_cached(std::string_view cmname, const MaterialInfo& info,
                               const double* props, int nprops) {
  CachedLaw c;
  c.cmname = std::string(cmname);
  c.info = &info;
  c.props.assign(props, props + nprops);
  c.law = info.make(c.props);
  c.nstate = c.law->state_names().size();
  auto& cache = law_cache();
  constexpr std::size_t kCapacity = 16;
  if (cache.size() >= kCapacity) cache.pop_back();
  cache.insert(cache.begin(), std::move(c));
  return cache.front();
}

/// CMNAME without trailing blanks, up to `length` characters or the first NUL.
std::string_view cmname_view(const char* cmname, std::size_t length) {
  if (!cmname) return {};
  std::size_t n = 0;
  while (n < length && cmname[n] != '\0') ++n;
  while (n > 0 && (cmname[n - 1] == ' ' || cmname[n - 1] == '\t')) --n;
  return {cmname, n};
}

void report(int noel, int npt, std::string_view cmname, const std::string& why) {
  std::fprintf(stderr, "soilprobe umat_: element %d, point %d, CMNAME '%.*s': %s\n", noel, npt,
               static_cast<int>(cmname.size()), cmname.data(), why.c_str());
}

void request_smaller_step(double* pnewdt, double value) {
  if (pnewdt && !(*pnewdt <= value)) *pnewdt = value;  // also replaces a NaN
}

/// The entry point's work. `forced`: the CMNAME prefix of a per-law entry point
/// (sp_ep2z_ ...), which then ignores the host's CMNAME; nullptr for umat_.
void run_umat(const char* forced, double* stress, double* statev, double* ddsdde,
              const double* dstran, const double* dtime, const char* cmname, const int* ndi,
              const int* nshr, const int* ntens, const int* nstatv, const double* props,
              const int* nprops, double* pnewdt, const int* noel, const int* npt,
              std::size_t cmname_length) {
  const int el = noel ? *noel : 0, pt = npt ? *npt : 0;
  std::string_view name =
      forced ? std::string_view(forced)
             : cmname_view(cmname, cmname_length >= 1 && cmname_length <= 80 ? cmname_length : 80);
  try {
    if (!stress || !statev || !ddsdde || !dstran || !dtime || !ndi || !nshr || !ntens ||
        !nstatv || !nprops || !pnewdt || (*nprops > 0 && !props) || *nprops < 0) {
      report(el, pt, name, "a required argument is a null pointer (or NPROPS < 0)");
      request_smaller_step(pnewdt, kBadInputPnewdt);
      return;
    }
    const CachedLaw* law = find_cached(name, props, *nprops);
    if (!law && !forced && cmname_length != 80) {
      // C hosts (MOOSE's AbaqusUMATStress, OOFEM) pass an 80-character buffer but no
      // hidden length, so cmname_length is whatever the stack holds: try the Abaqus 80.
      const std::string_view full = cmname_view(cmname, 80);
      if (full != name && (law = find_cached(full, props, *nprops))) name = full;
    }
    if (!law) {
      // The slow path, once per (CMNAME, PROPS) and thread: the registry, PROPS checks.
      const MaterialInfo* info =
          soilprobe::constitutive::find_material_by_cmname(std::string(name));
      if (!info && !forced && cmname_length != 80) {
        // As above: the hidden length may be garbage.
        const std::string_view full = cmname_view(cmname, 80);
        info = soilprobe::constitutive::find_material_by_cmname(std::string(full));
        if (info) name = full;
      }
      if (!info) {
        report(el, pt, name,
               "no soilprobe law has this CMNAME prefix (SP_ELASTIC, SP_ELASTIC_P, SP_EP2Z, "
               "SP_DP, SP_WU, SP_VW)");
        request_smaller_step(pnewdt, kBadInputPnewdt);
        return;
      }
      if (*nprops != static_cast<int>(info->parameters.size())) {
        report(el, pt, name,
               "NPROPS = " + std::to_string(*nprops) + ", " + info->name + " expects " +
                   std::to_string(info->parameters.size()) + " (see docs/umat.md)");
        request_smaller_step(pnewdt, kBadInputPnewdt);
        return;
      }
      try {
        law = find_cached(name, props, *nprops);
        if (!law) law = &insert_cached(name, *info, props, *nprops);
      } catch (const std::exception& e) {
        report(el, pt, name, std::string("bad PROPS: ") + e.what());
        request_smaller_step(pnewdt, kBadInputPnewdt);
        return;
      }
    }
    const int n = *ntens;
    if ((n != 4 && n != 6) || *ndi != 3 || *nshr != n - 3) {
      report(el, pt, name,
             "NTENS = " + std::to_string(n) + ", NDI = " + std::to_string(*ndi) + ", NSHR = " +
                 std::to_string(*nshr) + ": " + law->info->name +
                 " supports plane strain/axisymmetry (NTENS 4, NDI 3, NSHR 1) and 3D "
                 "(NTENS 6, NDI 3, NSHR 3)");
      request_smaller_step(pnewdt, kBadInputPnewdt);
      return;
    }
    if (*nstatv < static_cast<int>(law->nstate)) {
      report(el, pt, name,
             "NSTATV = " + std::to_string(*nstatv) + ", " + law->info->name + " needs " +
                 std::to_string(law->nstate));
      request_smaller_step(pnewdt, kBadInputPnewdt);
      return;
    }

    Vector s(n), de(n);
    for (int k = 0; k < n; ++k) {
      s[k] = stress[k];
      de[k] = dstran[k];
    }
    const auto ns = static_cast<Eigen::Index>(law->nstate);
    thread_local StateVector sv;  // reused: no allocation per call
    sv.resize(ns);
    bool zero = true;
    for (Eigen::Index i = 0; i < ns; ++i) {
      sv[i] = statev[i];
      zero = zero && sv[i] == 0.0;
    }
    if (!s.allFinite() || !de.allFinite() || !sv.allFinite() || !std::isfinite(*dtime)) {
      report(el, pt, name, "non-finite STRESS, DSTRAN, STATEV or DTIME on entry");
      request_smaller_step(pnewdt, kBadInputPnewdt);
      return;
    }
    if (ns > 0 && zero) {
      law->law->initialize_state(s, sv);
      if (sv.size() != ns || !sv.allFinite()) {
        report(el, pt, name, "the law could not initialize its state variables");
        request_smaller_step(pnewdt, kBadInputPnewdt);
        return;
      }
    }
    Matrix D = Matrix::Zero(n, n);
    const UpdateResult r = law->law->update(de, *dtime, s, sv, D);
    if (!r.ok || !s.allFinite() || !D.allFinite() || !sv.allFinite()) {
      report(el, pt, name,
             r.message.empty() ? std::string("the update failed or returned non-finite values")
                               : r.message);
      // The law's request (kBadInputPnewdt for a bad state, its own estimate for an
      // increment beyond its bound); 0.5 only if it failed without asking, which the
      // Material contract does not allow.
      request_smaller_step(pnewdt, std::min(r.pnewdt < 1.0 ? r.pnewdt : 0.5, 0.5));
      return;
    }
    for (int k = 0; k < n; ++k) stress[k] = s[k];
    for (Eigen::Index i = 0; i < ns; ++i) statev[i] = sv[i];
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) ddsdde[i + n * j] = D(i, j);
    // The law's pnewdt = 1 means "no opinion": leave the host's value (Abaqus passes a
    // large one and takes the minimum over all points); pass on any other suggestion.
    if (std::isfinite(r.pnewdt) && r.pnewdt != 1.0 && !(*pnewdt <= r.pnewdt)) *pnewdt = r.pnewdt;
  } catch (const std::exception& e) {
    report(el, pt, name, std::string("internal error: ") + e.what());
    request_smaller_step(pnewdt, kBadInputPnewdt);
  } catch (...) {
    report(el, pt, name, "internal error");
    request_smaller_step(pnewdt, kBadInputPnewdt);
  }
}

}  // namespace

extern "C" {

#define SOILPROBE_UMAT_ENTRY(symbol, forced)                                                  \
  void symbol(double* stress, double* statev, double* ddsdde, double* /*sse*/,                 \
              double* /*spd*/, double* /*scd*/, double* /*rpl*/, double* /*ddsddt*/,           \
              double* /*drplde*/, double* /*drpldt*/, const double* /*stran*/,                 \
              const double* dstran, const double* /*time*/, const double* dtime,               \
              const double* /*temp*/, const double* /*dtemp*/, const double* /*predef*/,       \
              const double* /*dpred*/, const char* cmname, const int* ndi, const int* nshr,    \
              const int* ntens, const int* nstatv, const double* props, const int* nprops,     \
              const double* /*coords*/, const double* /*drot*/, double* pnewdt,                \
              const double* /*celent*/, const double* /*dfgrd0*/, const double* /*dfgrd1*/,    \
              const int* noel, const int* npt, const int* /*layer*/, const int* /*kspt*/,      \
              const int* /*jstep*/, const int* /*kinc*/, std::size_t cmname_length) {          \
    run_umat(forced, stress, statev, ddsdde, dstran, dtime, cmname, ndi, nshr, ntens, nstatv,  \
             props, nprops, pnewdt, noel, npt, cmname_length);                                 \
  }

/// The Abaqus entry point: the law by the prefix of CMNAME.
SOILPROBE_UMAT_ENTRY(umat_, nullptr)

// One entry point per law, for hosts that choose the routine by name but cannot choose
// CMNAME (Code_Aster: NOM_ROUTINE='sp_ep2z'); they ignore CMNAME.
SOILPROBE_UMAT_ENTRY(sp_elastic_, "SP_ELASTIC")
SOILPROBE_UMAT_ENTRY(sp_elastic_p_, "SP_ELASTIC_P")
SOILPROBE_UMAT_ENTRY(sp_ep2z_, "SP_EP2Z")
SOILPROBE_UMAT_ENTRY(sp_dp_, "SP_DP")
SOILPROBE_UMAT_ENTRY(sp_wu_, "SP_WU")
SOILPROBE_UMAT_ENTRY(sp_vw_, "SP_VW")

#undef SOILPROBE_UMAT_ENTRY

/// The same entry point under soilprobe's own name, for a host's UMAT that dispatches some
/// CMNAMEs to soilprobe (Abaqus links one UMAT per job: `CALL SOILPROBE_UMAT(...)` from it).
void soilprobe_umat_(double* stress, double* statev, double* ddsdde, double* sse, double* spd,
                     double* scd, double* rpl, double* ddsddt, double* drplde, double* drpldt,
                     const double* stran, const double* dstran, const double* time,
                     const double* dtime, const double* temp, const double* dtemp,
                     const double* predef, const double* dpred, const char* cmname,
                     const int* ndi, const int* nshr, const int* ntens, const int* nstatv,
                     const double* props, const int* nprops, const double* coords,
                     const double* drot, double* pnewdt, const double* celent,
                     const double* dfgrd0, const double* dfgrd1, const int* noel, const int* npt,
                     const int* layer, const int* kspt, const int* jstep, const int* kinc,
                     std::size_t cmname_length) {
  umat_(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, stran, dstran, time,
        dtime, temp, dtemp, predef, dpred, cmname, ndi, nshr, ntens, nstatv, props, nprops, coords,
        drot, pnewdt, celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, jstep, kinc, cmname_length);
}

/// The same entry point without the trailing underscore, for hosts that look up `umat`.
void umat(double* stress, double* statev, double* ddsdde, double* sse, double* spd, double* scd,
          double* rpl, double* ddsddt, double* drplde, double* drpldt, const double* stran,
          const double* dstran, const double* time, const double* dtime, const double* temp,
          const double* dtemp, const double* predef, const double* dpred, const char* cmname,
          const int* ndi, const int* nshr, const int* ntens, const int* nstatv,
          const double* props, const int* nprops, const double* coords, const double* drot,
          double* pnewdt, const double* celent, const double* dfgrd0, const double* dfgrd1,
          const int* noel, const int* npt, const int* layer, const int* kspt, const int* jstep,
          const int* kinc, std::size_t cmname_length) {
  umat_(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, stran, dstran, time,
        dtime, temp, dtemp, predef, dpred, cmname, ndi, nshr, ntens, nstatv, props, nprops, coords,
        drot, pnewdt, celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, jstep, kinc, cmname_length);
}

}  // extern "C"

// What every built-in law does the same way: checking its PROPS against its
// ParameterSpecs, checking the arguments of update(), and reporting a failed update.
#pragma once

#include <string>
#include <vector>

#include "constitutive/material.hpp"

namespace soilprobe::constitutive {

/// The default PROPS of a layout.
std::vector<double> default_props(const std::vector<ParameterSpec>& specs);

/// Throws InputError unless `props` has one finite value per spec, each within its range.
/// The message names the material, the parameter (position and name), its unit and range.
void check_props(const std::string& material, const std::vector<ParameterSpec>& specs,
                 const std::vector<double>& props);

/// "phi_c = 0.5 rad (in [0.35, 0.8])" style text of one parameter's valid range.
std::string describe_range(const ParameterSpec& spec);

/// The PNEWDT of every update refused for its input (docs/umat.md "PNEWDT"): wrong NTENS or
/// NSTATV, a non-finite stress, state or increment, a start state outside the law's domain
/// (a void ratio <= 0, a tensile stress). A smaller increment cannot repair any of these, since
/// the host retries from the same start state; 0.25 is still < 1, the only way to refuse an
/// increment in the Abaqus ABI, and it is the value the entry point uses for bad PROPS,
/// NTENS or CMNAME, so that every kind of bad input answers alike. A host that keeps
/// retrying stops at its smallest increment, with the message on every attempt.
constexpr double kBadInputPnewdt = 0.25;

/// A failed update: ok = false, pnewdt < 1, and the message prefixed by the law's name.
/// The default pnewdt is the bad-input value; an integration that a smaller increment can
/// repair passes its own request.
UpdateResult update_failure(const std::string& material, const std::string& why,
                            double pnewdt = kBadInputPnewdt);

/// The PNEWDT of an update refused because its increment is `excess` (> 1) times beyond a
/// law's documented bound (docs/umat.md, Increment limits): Abaqus' ratio of the suggested
/// increment to this one, 0.9 / excess with a 10 % margin, kept within [0.1, 0.5] (at least
/// a halving, at most a tenfold cut per attempt, since the excess is an estimate).
double pnewdt_for_excess(double excess);

/// The checks at the top of every update(): NTENS is 4 or 6 and the same for dstrain and
/// stress, statev has `nstatv` entries, everything is finite. ok = true when all pass;
/// otherwise ok = false with pnewdt = kBadInputPnewdt.
UpdateResult check_update_arguments(const std::string& material, const Vector& dstrain,
                                    const Vector& stress, const StateVector& statev,
                                    Eigen::Index nstatv);

}  // namespace soilprobe::constitutive

#include "dem/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/error.hpp"
#include "common/text.hpp"

namespace soilprobe::dem {

DampingReading parse_damping_reading(const std::string& text, const std::string& where) {
  if (text == "rates") return DampingReading::rates;
  if (text == "times") return DampingReading::times;
  throw InputError(describe_bad_value(where, "damping",
                                      "'rates' (the paper's alpha read as gamma t_s, adopted) or 'times' "
                                      "(read as t/t_s)",
                                      "'" + text + "'"));
}

const char* to_string(DampingReading reading) {
  return reading == DampingReading::rates ? "rates" : "times";
}

RelaxationTimes paper_relaxation_times(DampingReading reading) {
  // The numbers the paper prints (its "alpha2 = 0.1" is alpha1): alpha1 = 0.1, alpha2 = 0.5,
  // alpha3 = 0.001.
  constexpr double a1 = 0.1, a2 = 0.5, a3 = 0.001;
  if (reading == DampingReading::times) return {a1, a2, a3};
  return {1.0 / a1, 1.0 / a2, 1.0 / a3};
}

double DemParameters::t_s() const { return std::sqrt(rho * ell * ell / k_n); }
double DemParameters::dt() const { return dt_ratio * t_s(); }

double DemParameters::largest_stable_dt_ratio(double kappa) const {
  const double rate = (1.0 + kappa) * std::max({1.0 / alpha1, 1.0 / alpha2, 2.0 / alpha3});
  return kMaxStableDampingStep / rate;
}
double DemParameters::gamma_n() const { return 1.0 / (alpha1 * t_s()); }
double DemParameters::gamma_t() const { return 1.0 / (alpha2 * t_s()); }
double DemParameters::gamma_b() const { return 1.0 / (alpha3 * t_s()); }
double DemParameters::t0() const { return alpha4 * t_s(); }

namespace {

// One admissible interval per parameter; `open_low` excludes the lower bound.
void check(const std::string& where, const char* key, double v, double lo, double hi,
           bool open_low, const char* expected) {
  const bool ok = std::isfinite(v) && (open_low ? v > lo : v >= lo) && v <= hi;
  if (!ok) throw InputError(describe_bad_value(where, key, expected, exact_number(v)));
}

constexpr double kInf = 1e300;

}  // namespace

void DemParameters::validate(const std::string& where) const {
  check(where, "k_n", k_n, 0, kInf, true, "a finite normal stiffness > 0 [Pa]");
  check(where, "k_t", k_t, 0, kInf, false, "a finite tangential stiffness >= 0 [Pa]");
  check(where, "mu", mu, 0, 100, false, "a friction coefficient in [0, 100]");
  check(where, "rho", rho, 0, kInf, true, "a finite density > 0 [kg/m^3]");
  check(where, "ell", ell, 0, kInf, true, "a finite cell size > 0 [m]");
  check(where, "alpha1", alpha1, 0, kInf, true, "t_n/t_s > 0 (finite)");
  check(where, "alpha2", alpha2, 0, kInf, true, "t_t/t_s > 0 (finite)");
  check(where, "alpha3", alpha3, 0, kInf, true, "t_b/t_s > 0 (finite)");
  check(where, "alpha4", alpha4, 0, kInf, true, "t0/t_s > 0 (finite)");
  check(where, "dt_ratio", dt_ratio, 0, 1.0, true, "dt/t_s in (0, 1]");
  check(where, "wall_mass_ratio", wall_mass_ratio, 0, kInf, true, "a finite ratio > 0");
  check(where, "verlet_skin_ratio", verlet_skin_ratio, 0, 10, true, "skin/ell in (0, 10]");
  check(where, "max_overlap_fraction", max_overlap_fraction, 0, 1, true,
        "a fraction in (0, 1]");
  // The time step must resolve the fastest viscous relaxation; with kappa = 0 this is
  // unstable even for point masses (the Simulation checks its polygons' kappa).
  const double limit = largest_stable_dt_ratio(0.0);
  if (dt_ratio > limit) {
    std::ostringstream got;
    got << "dt_ratio = " << dt_ratio << " with alpha1 = " << alpha1 << ", alpha2 = " << alpha2
        << ", alpha3 = " << alpha3 << " (largest stable: " << limit << ")";
    throw InputError(describe_bad_value(
        where, "dt_ratio", "dt/t_s <= 0.169 / max(1/alpha1, 1/alpha2, 2/alpha3) (a stable Gear step)",
        got.str()));
  }
}

std::string DemParameters::dimensionless_summary(double sigma) const {
  std::ostringstream s;
  s << "alpha1=t_n/t_s=" << alpha1 << " alpha2=t_t/t_s=" << alpha2
    << " alpha3=t_b/t_s=" << alpha3 << " alpha4=t0/t_s=" << alpha4 << " zeta=k_t/k_n="
    << zeta() << " mu=" << mu << " sigma/k_n=" << sigma / k_n << " dt/t_s=" << dt_ratio
    << " (t_s=" << t_s() << " s)";
  return s.str();
}

nlohmann::json DemParameters::to_json() const {
  return {{"k_n_Pa", k_n},
          {"k_t_Pa", k_t},
          {"mu", mu},
          {"rho_kg_per_m3", rho},
          {"ell_m", ell},
          {"alpha1", alpha1},
          {"alpha2", alpha2},
          {"alpha3", alpha3},
          {"alpha4", alpha4},
          {"dt_ratio", dt_ratio},
          {"wall_mass_ratio", wall_mass_ratio},
          {"verlet_skin_ratio", verlet_skin_ratio},
          {"max_overlap_fraction", max_overlap_fraction},
          {"t_s_s", t_s()},
          {"dt_s", dt()}};
}

DemParameters DemParameters::from_json(const nlohmann::json& j, const std::string& where) {
  DemParameters p;
  if (!j.is_object())
    throw InputError(describe_bad_value(where, "parameters", "a JSON object", j.dump()));
  auto read = [&](const char* key, double& target) {
    if (!j.contains(key)) return;
    if (!j.at(key).is_number())
      throw InputError(describe_bad_value(where, key, "a number", j.at(key).dump()));
    target = j.at(key).get<double>();
  };
  read("k_n_Pa", p.k_n);
  read("k_t_Pa", p.k_t);
  read("mu", p.mu);
  read("rho_kg_per_m3", p.rho);
  read("ell_m", p.ell);
  read("alpha1", p.alpha1);
  read("alpha2", p.alpha2);
  read("alpha3", p.alpha3);
  read("alpha4", p.alpha4);
  read("dt_ratio", p.dt_ratio);
  read("wall_mass_ratio", p.wall_mass_ratio);
  read("verlet_skin_ratio", p.verlet_skin_ratio);
  read("max_overlap_fraction", p.max_overlap_fraction);
  p.validate(where);
  return p;
}

}  // namespace soilprobe::dem

// Parameters of the DEM model (paper Sec. "Molecular dynamics simulation", docs/dem-engine.md).
//
// The model is scale invariant: apart from the time step, the response depends only on
// the control parameters alpha1..alpha4, the stiffness ratio zeta = k_t/k_n, the friction
// coefficient mu and the stress ratio sigma/k_n (Buckingham Pi). We therefore store the
// dimensional material constants (k_n, k_t, mu, rho, ell) and express every time as a
// multiple of the characteristic time of a normal contact,
//
//     t_s = sqrt(rho ell^2 / k_n)            [s]
//
// (the paper prints sqrt(k_n / rho ell^2), which is a frequency). The relaxation times are
// t_n = 1/gamma_n = alpha1 t_s, t_t = 1/gamma_t = alpha2 t_s, t_b = 1/gamma_b = alpha3 t_s,
// the loading time t0 = alpha4 t_s, and the time step dt = dt_ratio t_s.
//
// 2D units (docs/conventions.md): forces per unit thickness [N/m], masses per unit thickness
// [kg/m] (m = rho A), stresses and stiffnesses [Pa].
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace soilprobe::dem {

/// How the paper's printed control parameters alpha1 = 0.1, alpha2 = 0.5, alpha3 = 0.001 are
/// read (docs/design.md, "The damping constants"). This struct always stores relaxation
/// times t/t_s; a reading turns the paper's three numbers into them.
///  - rates (adopted): alpha = gamma t_s, a damping rate per t_s: t_n/t_s = 10, t_t/t_s = 2,
///    t_b/t_s = 1000. Weakly damped contacts (damping ratio 0.05), walls without viscous drag;
///    the viscous stress of a test is ~100x smaller than under `times`, and the step is
///    limited by the contact stiffness, not by the damping.
///  - times (literal): alpha = t/t_s: t_n/t_s = 0.1, t_t/t_s = 0.5, t_b/t_s = 0.001.
///    Overdamped contacts; the wall damper needs dt < 1e-4 t_s for a stable explicit step.
enum class DampingReading { rates, times };

/// "rates" or "times" -> the reading; throws InputError naming `where` otherwise.
DampingReading parse_damping_reading(const std::string& text, const std::string& where);
const char* to_string(DampingReading reading);

/// The paper's alpha1..alpha3 under `reading`, as relaxation times t/t_s.
struct RelaxationTimes {
  double alpha1, alpha2, alpha3;
};
RelaxationTimes paper_relaxation_times(DampingReading reading);

struct DemParameters {
  // --- material parameters (paper, fitted to Hostun sand) --------------------------------
  double k_n = 160e6;   ///< normal contact stiffness [Pa]
  double k_t = 52.8e6;  ///< tangential contact stiffness [Pa]
  double mu = 0.25;     ///< Coulomb friction coefficient between polygons [-]
  // --- scale (free by scale invariance; documented defaults) ----------------------------
  double rho = 2650.0;  ///< density of the polygons [kg/m^3] (quartz)
  double ell = 1e-3;    ///< side of the Voronoi lattice cell = mean polygon size [m]
  // --- control parameters ---------------------------------------------------------------
  double alpha1 = 0.1;   ///< t_n / t_s, normal viscous relaxation time [-]
  double alpha2 = 0.5;   ///< t_t / t_s, tangential viscous relaxation time [-]
  double alpha3 = 2.0;   ///< t_b / t_s, wall (vertex) viscous relaxation time [-]
                         ///< (the paper's 0.001 is unstable for any affordable explicit
                         ///< step; see docs/dem-engine.md)
  double alpha4 = 10000.0;  ///< t0 / t_s, loading time of a stress ramp or cycle [-]
  // --- numerics -------------------------------------------------------------------------
  double dt_ratio = 0.001;  ///< time step dt / t_s (with alpha1 = 0.1, 0.0025 is unstable
                            ///< in a dense packing: docs/dem-engine.md)
  double wall_mass_ratio = 1.0;  ///< wall mass / (rho ell L0): one row of grains [-]
  double verlet_skin_ratio = 0.1;  ///< Verlet skin of the broad phase / ell [-]
  /// Largest overlap area of a contact, as a fraction of the smaller polygon's area, that
  /// is still physical; beyond it the run stops with ComputationError (an unstable step).
  double max_overlap_fraction = 0.1;

  // --- derived quantities ---------------------------------------------------------------
  double t_s() const;         ///< sqrt(rho ell^2 / k_n) [s]
  double dt() const;          ///< dt_ratio t_s [s]
  double gamma_n() const;     ///< 1 / (alpha1 t_s) [1/s]
  double gamma_t() const;     ///< 1 / (alpha2 t_s) [1/s]
  double gamma_b() const;     ///< 1 / (alpha3 t_s) [1/s]
  double t0() const;          ///< alpha4 t_s [s]
  double zeta() const { return k_t / k_n; }

  /// Throws InputError naming the parameter (and `where`, e.g. the config file) if any
  /// value is NaN, infinite or outside its admissible range, or if dt_ratio exceeds
  /// largest_stable_dt_ratio(0) (unstable whatever the shapes).
  void validate(const std::string& where = "DEM parameters") const;

  /// Largest gamma dt for which the six-value Gear step of x'' = -gamma x' - w^2 x is
  /// stable (measured, w dt <= 0.1; docs/dem-engine.md "Time step and damping").
  static constexpr double kMaxStableDampingStep = 0.169;
  /// The largest dt/t_s for which the viscous damping of one contact is stable, for polygons
  /// with kappa = max m r_b^2 / I (r_b: bounding radius). A contact damps the relative
  /// velocity v_n of its two material points with the force m gamma v_n (m the effective
  /// mass); the inverse mass of the contact point along n is
  ///     1/m_i + 1/m_j + (l_i x n)^2 / I_i + (l_j x n)^2 / I_j  <=  (1 + kappa) / m
  /// (|l x n| <= r_b, m/m_i + m/m_j = 1), so v_n relaxes at up to (1 + kappa) gamma: 4 gamma
  /// for squares. A wall's vertex damper acts on one polygon, up to two vertices at once.
  ///     dt/t_s <= 0.169 / ((1 + kappa) max(1/alpha1, 1/alpha2, 2/alpha3)).
  /// kappa = 0 (point masses) is the shape-independent bound validate() checks; the
  /// Simulation checks its shapes' kappa.
  double largest_stable_dt_ratio(double kappa) const;

  /// The dimensionless groups (alpha1..alpha4, zeta, mu, sigma/k_n, dt/t_s) as one line.
  std::string dimensionless_summary(double sigma) const;

  nlohmann::json to_json() const;
  /// Reads the members present in `j` (missing members keep their defaults) and validates.
  static DemParameters from_json(const nlohmann::json& j, const std::string& where);
};

}  // namespace soilprobe::dem

// The loading programs of soilprobe, described once (docs/design.md) so that the DEM
// (dem/, subcommands biaxial, probe, stairs, yield) and the point driver
// (constitutive/point_driver.hpp, `soilprobe drive`) run the same experiments and write
// files of the same schema (common/response_schema.hpp).
//
// These are plain descriptions, not algorithms: they say WHAT is imposed, in the user's
// compression-positive soil-mechanics measures (conventions.hpp):
//   p = (sigma_a + sigma_l)/2, q = (sigma_a - sigma_l)/2, a = axial (y), l = lateral (x);
//   a probe direction theta in the (dp, dq) plane: dp = A cos(theta), dq = A sin(theta).
// HOW it is imposed is the executor's business: the DEM ramps wall stresses with the smooth
// modulation r(t) over a loading time t0 and relaxes to equilibrium; the point driver
// integrates the law in `increments` strain/stress increments. Fields only one side uses
// say so.
//
// Every struct has validate(): it throws InputError naming the field (prefixed by `where`,
// e.g. the subcommand or config table) and the expected range.
#pragma once

#include <string>
#include <vector>

namespace soilprobe::loading {

/// An in-plane stress state in compression-positive (p, q) [Pa]; q is signed:
/// q > 0 means the axial stress is the larger compression (sigma_a > sigma_l).
struct StressPoint {
  double p_Pa = 0.0;
  double q_Pa = 0.0;
  /// sigma_a = p + q, sigma_l = p - q, compression-positive [Pa].
  double sigma_a_Pa() const { return p_Pa + q_Pa; }
  double sigma_l_Pa() const { return p_Pa - q_Pa; }
  static StressPoint from_axial_lateral(double sigma_a_Pa, double sigma_l_Pa) {
    return {0.5 * (sigma_a_Pa + sigma_l_Pa), 0.5 * (sigma_a_Pa - sigma_l_Pa)};
  }
};

/// The paper's smooth modulation between two stress states, r(t) = (1 - cos(2 pi t/t0))/2
/// for t in [0, t0/2]: r(0) = 0, r(t0/2) = 1, with zero rate at both ends (no shock).
/// The stress at time t is  s(t) = s_start + r(t) (s_end - s_start).
double smooth_ramp(double t, double t0);

/// Isotropic compression from p_start to p_end (q = 0 throughout).
struct IsotropicCompression {
  double p_start_Pa = 0.0;   ///< the DEM starts from its sample's state; the driver from here
  double p_end_Pa = 160e3;
  int increments = 50;       ///< point driver only
  void validate(const std::string& where) const;
};

/// A proportional (straight) stress path from `from` to `to` in the (p, q) plane, its
/// stresses modulated by smooth_ramp() in the DEM. A biaxial load at constant lateral stress
/// is the proportional path of direction theta = 45 deg.
struct ProportionalPath {
  StressPoint from;
  StressPoint to;
  int increments = 100;      ///< point driver only
  void validate(const std::string& where) const;
};

/// Biaxial compression at constant lateral stress, axially strain-controlled (paper
/// "Simulation results"). The sample is first brought isotropically to p = lateral, then
/// compressed axially until the axial strain (compression-positive, measured from the start
/// of the axial loading) reaches `axial_strain`.
struct BiaxialCompression {
  double lateral_Pa = 160e3;   ///< sigma_l, compression-positive, held constant
  double axial_strain = 0.10;  ///< final -eps_yy, > 0
  int increments = 500;        ///< point driver only; rows of biaxial.csv
  void validate(const std::string& where) const;
};

/// One stress probe: from the state at `at`, a stress increment of length
/// amplitude * at.p_Pa in direction theta: dp = A p cos(theta), dq = A p sin(theta).
struct StressProbe {
  StressPoint at;
  double amplitude = 1e-4;   ///< relative to p (`--amplitude`, docs/command-line.md)
  double theta_rad = 0.0;
  int increments = 10;       ///< point driver only
  double dp_Pa() const;
  double dq_Pa() const;
  void validate(const std::string& where) const;
};

/// A response envelope: `directions` probes of the same amplitude from one (cloned) state,
/// theta_k = theta0 + 2 pi k / directions, k = 0..directions-1. The state `at` is reached
/// as in a biaxial test: isotropically to p = sigma_l = at.p - at.q, then at constant
/// lateral stress (theta = 45 deg) up to `at`; every probe starts from a clone of it.
struct ProbeEnvelope {
  StressPoint at{160e3, 0.0};
  double amplitude = 1e-4;   ///< relative to p
  int directions = 36;
  double theta0_rad = 0.0;
  int increments = 10;       ///< point driver only, per probe
  /// The probe directions theta_k [rad].
  std::vector<double> thetas() const;
  StressProbe probe(int k) const;
  void validate(const std::string& where) const;
};

/// The superposition test (paper "Superposition principle"): from `from`, a stair-like path
/// of alternating steps, first isotropic (dp = step, dq = 0) then pure shear (dp = 0,
/// dq = step), repeated until the total dp and dq both reach `extent_Pa`; it zig-zags about
/// the proportional path of direction 45 deg (constant lateral stress), which is the
/// reference gamma0(e). Delta_eps = max_e |gamma(e) - gamma0(e)| is reported per step size,
/// for each of `steps_Pa` (paper: from 0.4 p0 down to 0.001 p0, p0 = 640 kPa).
struct StairPath {
  StressPoint from{640e3, 0.0};
  double extent_Pa = 0.4 * 640e3;  ///< total dp = total dq of the path
  std::vector<double> steps_Pa{0.4 * 640e3, 0.2 * 640e3, 0.1 * 640e3, 0.05 * 640e3,
                               0.02 * 640e3, 0.01 * 640e3};
  int increments_per_step = 10;    ///< point driver only
  int reference_increments = 400;  ///< point driver only: the proportional reference path
  /// The number of stairs (isotropic + shear pairs) for one step size: extent/step rounded;
  /// the step actually taken (and reported) is then extent / stairs.
  int stairs(double step_Pa) const;
  void validate(const std::string& where) const;
};

/// Tatsuoka's yield-surface procedure (paper "Yield function"): isotropic at
/// p = yield_point.p - yield_point.q, load at constant lateral stress (theta = 45 deg) to
/// `yield_point`, unload along theta = 225 deg to (p - unload, q - unload), then from that
/// state (cloned) reload in each direction of `reload_directions_rad` by a stress distance
/// `reload_length_Pa`. The yield point of a direction is where the reload response softens:
/// the secant compliance |d eps| / |d sigma| of a row exceeds `yield_compliance_ratio`
/// times the initial compliance of that direction.
struct YieldProbing {
  StressPoint yield_point{160e3, 0.5 * 160e3};  ///< paper: p0 = 160 kPa, q0 = 0.5 p0
  double unload_Pa = 0.1 * 160e3;
  double reload_length_Pa = 0.3 * 160e3;
  std::vector<double> reload_directions_rad;  ///< empty: 0, 15, ..., 345 deg
  double yield_compliance_ratio = 2.0;
  int increments = 100;           ///< point driver only, per reload leg
  std::vector<double> directions() const;
  /// The state from which every reload starts.
  StressPoint unloaded_point() const {
    return {yield_point.p_Pa - unload_Pa, yield_point.q_Pa - unload_Pa};
  }
  void validate(const std::string& where) const;
};

}  // namespace soilprobe::loading

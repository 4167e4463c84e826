// The particle system of the DEM and its time step (paper Sec. "Molecular dynamics
// simulation", docs/dem-engine.md).
//
// A Simulation owns N rigid convex polygons (shape, position, orientation and the six
// Gear derivatives of x, y, phi), the frame of four walls (their Gear derivatives, masses
// and the stress or displacement program of each axis), the contact springs, an optional
// central gravity field g = -g_c (x - x_cm) and the time. One step():
//
//   1. predicts every degree of freedom (Gear, Taylor expansion);
//   2. refreshes the broad phase if a particle moved more than skin/2 since its last build
//      (the contact springs are carried over to the new candidate list by key (i, j));
//   3. places the vertices of every polygon at its predicted pose;
//   4. evaluates every candidate pair IN PARALLEL into its own slot of a contact array
//      (bounding-circle test, exact overlap, contact law, spring update);
//   5. for every particle IN PARALLEL sums its contact forces in the fixed order of the
//      sorted candidate list, adds the wall forces on its vertices and gravity, and
//      corrects its Gear derivatives;
//   6. sums the wall reactions in particle order and advances the walls.
// Every sum has an order fixed by the data, never by thread scheduling, so results are
// bit-identical on any number of threads, and a run continued from a saved state
// (SimulationState) is bit-identical to an uninterrupted one.
//
// Instability is detected, not hidden: a non-finite value, a particle moving more than
// `max_step_displacement` ell in one step (an energy blow-up) or an overlap larger than
// max_overlap_fraction of the smaller polygon stops the step with ComputationError
// naming the particle or contact and the cause.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "dem/broad_phase.hpp"
#include "dem/contact_law.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/gear_integrator.hpp"
#include "dem/parameters.hpp"
#include "dem/polygon.hpp"
#include "dem/walls.hpp"

namespace soilprobe::dem {

/// What a contact carries from one step to the next, as the saved state holds it: the pair
/// (i < j), its elastic tangential displacement xi [m] (the Cundall–Strack spring) and the
/// topology of its overlap at the last step (which the narrow phase evaluates it from, see
/// convex_overlap; saved so that a continued run takes the same path as an uninterrupted one).
struct ContactSpring {
  int i = 0, j = 0;
  double xi = 0.0;
  ContactTopology topology;
};

/// Everything a Simulation is made of: what a state file stores. Loading it back into a
/// Simulation gives a run that continues bit for bit.
struct SimulationState {
  DemParameters parameters;
  std::vector<PolygonShape> shapes;
  /// Gear derivatives of the particles: dof 3k, 3k+1, 3k+2 = x, y, phi of particle k.
  GearState particles;
  /// Gear derivatives of the walls: dof = WallSide (x_L, x_R, y_B, y_T).
  GearState walls;
  std::array<double, 4> wall_mass{};      ///< [kg/m]
  std::array<AxisControl, 2> axis{};      ///< Axis::X (left/right walls), Axis::Y
  double gravity = 0.0;                   ///< g_c of g = -g_c (x - x_cm) [1/s^2]
  Eigen::Vector2d body_acceleration = Eigen::Vector2d::Zero();  ///< uniform field [m/s^2]
  std::vector<unsigned char> fixed;       ///< 1: particle held in place (a support)
  bool walls_enabled = true;              ///< false: no frame (an isolated system)
  double time = 0.0;                      ///< [s]
  std::int64_t step = 0;
  std::vector<ContactSpring> springs;     ///< sorted by (i, j)
};

/// A contact as seen from outside (results of the last force evaluation).
struct ContactRecord {
  int i = 0, j = 0;
  Eigen::Vector2d point;       ///< point of application (overlap centroid) [m]
  Eigen::Vector2d normal;      ///< unit normal from i into j
  Eigen::Vector2d force_on_j;  ///< total contact force on j [N/m] (i receives -force)
  double area = 0.0;           ///< overlap area [m^2]
  double normal_elastic = 0.0; ///< k_n A / L_c [N/m]
  double tangential_elastic = 0.0;
  bool sliding = false;
};

/// Measures of how close the assembly is to static equilibrium.
struct EquilibriumMeasures {
  double kinetic_energy = 0.0;       ///< relative to the mean velocity, + rotational [J/m]
  double mean_contact_force = 0.0;   ///< mean |F| over active contacts [N/m]
  double mean_unbalanced_force = 0.0;  ///< mean |sum of forces| over particles [N/m]
  double max_wall_stress_error = 0.0;  ///< max over stress-controlled axes of
                                       ///< |reaction - demanded| / demanded
  /// Scale of the elastic energy stored in the contacts, sum over contacts of
  /// |F|^2 / (2 k_n) [J/m] (a contact of stiffness ~k_n carrying F stores ~F^2/2k_n).
  double elastic_energy_scale = 0.0;
  int contacts = 0;

  /// kinetic_energy / elastic_energy_scale (infinity without contacts).
  double kinetic_ratio() const;
  /// mean_unbalanced_force / mean_contact_force (infinity without contacts).
  double unbalanced_ratio() const;
};

class Simulation {
 public:
  /// A system of polygons of the given shapes at centroids `positions` and orientations
  /// `angles`, at rest, inside the frame [box_lo, box_hi] (stress control at zero stress
  /// on both axes until told otherwise). Validates the parameters (InputError).
  Simulation(const DemParameters& parameters, std::vector<PolygonShape> shapes,
             const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& angles,
             const Eigen::Vector2d& box_lo, const Eigen::Vector2d& box_hi);
  /// Restores a saved state (InputError if it is inconsistent).
  explicit Simulation(SimulationState state);

  /// The complete state, for a state file.
  SimulationState state() const;

  // --- driving ----------------------------------------------------------------------------
  /// One Gear step of dt. Throws ComputationError on an unstable step.
  void step();
  /// Steps until time >= t_end (at least one step if t_end > time()).
  void advance_to(double t_end);
  void advance(std::int64_t n_steps);

  void set_axis_control(Axis axis, const AxisControl& control);
  const AxisControl& axis_control(Axis axis) const { return axis_[static_cast<int>(axis)]; }
  /// Central gravity g = -g_c (x - x_cm) towards the centre of mass, g_c [1/s^2] (0: off).
  void set_gravity(double g_c);
  double gravity() const { return gravity_; }
  /// A uniform body acceleration on every free particle [m/s^2] (not in the paper: a test
  /// instrument, e.g. a block on a tilted support). Zero by default.
  void set_body_acceleration(const Eigen::Vector2d& g);
  /// Holds particle k in place (infinite mass, zero velocity): a rigid support. A fixed
  /// particle keeps its pose; contact forces on it are still computed and reported.
  void set_fixed(int k, bool fixed);
  bool is_fixed(int k) const { return fixed_[static_cast<std::size_t>(k)] != 0; }
  /// Removes the frame entirely (an isolated system: no walls act).
  void disable_walls();
  bool walls_enabled() const { return walls_enabled_; }
  /// Number of OpenMP threads of the force loop (1: serial). Results do not depend on it.
  void set_threads(int n);
  int threads() const { return threads_; }
  /// Whether contacts keep certificates of their overlap topology (TopologyCertificate), which
  /// shorten its re-check while the pair moves little. On by default; results are the same
  /// bits either way (the switch is for the tests that show it, and for measuring).
  void set_topology_certificates(bool on);
  bool topology_certificates() const { return use_certificates_; }
  /// Number of contact evaluations since construction whose topology check a certificate
  /// shortened (not part of the state).
  std::int64_t certified_evaluations() const { return certified_evaluations_; }
  /// Number of narrow-phase calls since construction skipped because a pair apart had a
  /// certificate that it stays apart (SlotCertificate; not part of the state).
  std::int64_t certified_separations() const { return certified_separations_; }
  /// Replaces the friction coefficient (e.g. frictionless consolidation); validated.
  void set_friction(double mu);
  /// Changes the control parameters alpha1..alpha3 and the time step (validated); the
  /// Gear derivatives are rescaled to the new step, so the motion continues smoothly.
  void set_control_parameters(double alpha1, double alpha2, double alpha3, double dt_ratio);
  /// Sets every particle and wall velocity (and higher derivative) to zero.
  void stop_motion();
  /// Moves every centroid (supports too) and the four walls towards the centre of the
  /// frame by the fraction `strain` of their distance from it, x <- c + (1 - strain)(x - c):
  /// a homogeneous compression in one jump, shapes, orientations and rates unchanged. What
  /// compacts a large packing without the walls pushing the grains across the whole sample
  /// (compacted_packing, dem/sample_preparation.hpp). |strain| < 0.1 (InputError otherwise).
  void compress_affinely(double strain);

  // --- observing --------------------------------------------------------------------------
  const DemParameters& parameters() const { return params_; }
  int size() const { return static_cast<int>(shapes_.size()); }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  double dt() const { return particles_.dt(); }

  const PolygonShape& shape(int k) const { return shapes_[static_cast<std::size_t>(k)]; }
  Eigen::Vector2d position(int k) const;
  double angle(int k) const { return particles_.position(3 * static_cast<std::size_t>(k) + 2); }
  Eigen::Vector2d velocity(int k) const;
  double angular_velocity(int k) const;
  double mass(int k) const { return mass_[static_cast<std::size_t>(k)]; }
  double inertia(int k) const { return inertia_[static_cast<std::size_t>(k)]; }
  /// World vertices of particle k at its current pose.
  std::vector<Eigen::Vector2d> vertices(int k) const;

  /// Wall coordinate (x_L, x_R, y_B, y_T) and its speed.
  double wall_position(int side) const { return walls_.position(static_cast<std::size_t>(side)); }
  double wall_velocity(int side) const { return walls_.velocity(static_cast<std::size_t>(side)); }
  double width() const { return wall_position(kRightWall) - wall_position(kLeftWall); }
  double height() const { return wall_position(kTopWall) - wall_position(kBottomWall); }
  /// Force the particles exert on a wall along its outward normal (> 0 when pushed out),
  /// from the last force evaluation [N/m].
  double wall_reaction(int side) const { return wall_reaction_total_[static_cast<std::size_t>(side)]; }
  /// Compressive stress the particles exert on the walls of an axis: the mean reaction
  /// of its two walls over the current wall length [Pa].
  double wall_stress(Axis axis) const;
  /// The stress demanded by the program of a stress-controlled axis at the current time.
  double demanded_stress(Axis axis) const;

  /// Active contacts of the last force evaluation, sorted by (i, j).
  std::vector<ContactRecord> contacts() const;
  int contact_count() const;
  /// Void ratio nu = V_t / (V_f - V_0) - 1 (paper Eq. "void ratio"): V_t = W H, V_f the
  /// sum of polygon areas, V_0 the sum of overlap areas of the last force evaluation.
  double void_ratio() const;
  double solid_area() const;    ///< V_f [m^2]
  double overlap_area() const;  ///< V_0 [m^2]
  EquilibriumMeasures equilibrium() const;
  long broad_phase_builds() const { return broad_.builds(); }
  /// Net force (x, y) and torque on particle k in the last force evaluation.
  const Eigen::Vector3d& net_force(int k) const { return net_force_[static_cast<std::size_t>(k)]; }

  /// Largest displacement of a particle in one step, in units of ell, beyond which the
  /// step is declared unstable (an energy blow-up).
  static constexpr double max_step_displacement = 0.005;

  /// kappa = max over the shapes of m r_b^2 / I (r_b: bounding radius): how much faster than
  /// gamma a contact at a vertex relaxes its relative velocity.
  double rotational_damping_factor() const { return kappa_; }
  /// parameters().largest_stable_dt_ratio(kappa) for these shapes; the Simulation refuses a
  /// larger dt_ratio (InputError) at construction and in set_control_parameters.
  double largest_stable_dt_ratio() const { return params_.largest_stable_dt_ratio(kappa_); }

 private:
  // One candidate pair of the broad phase, split by who reads what (the slot arrays are the
  // largest of the step, ~3.5 pairs per particle, and the gather of phase 5 reads them in
  // adjacency order). Each slot is written by exactly one thread per step.
  // The part the pair evaluation reads and writes: the spring (the contact's history), the
  // pair's constants and what the narrow phase remembers of the pair (40 B).
  struct Slot {
    int i = 0, j = 0;
    double xi = 0.0;           // elastic tangential displacement (the contact's history)
    PairConstants pair;        // 1/L_c and the effective mass, set when the slot is made
    std::int16_t separating_edge = -1;  // narrow-phase hint: the edge (of j or of i) that last separated them
    // Overlapping in the last evaluation (what the observers report as a contact). A new
    // slot starts active so that its first evaluation clears it; once inactive, the slot holds
    // the values of a pair apart (xi = +0, its SlotForce zero, its certificate cleared), and a
    // pair that stays apart costs the pair loop a read of this slot and no write to any of
    // the four arrays (half the candidates of a dense packing; at large N the step's arrays
    // live in L3 and beyond, where every written line is a read and a write-back).
    bool active = true;
    // At the Coulomb limit in the last evaluation. With xi, the topology and the placed
    // polygons (world_vertices_, bounds_: those of the last step until the next one) it is
    // all the observers need to recompute the last evaluation's record to the bit
    // (contact_record): the step keeps no record of its own, 64 B less written per contact
    // and step.
    bool sliding = false;
    ContactTopology topology;  // of the overlap at the last step (carried like xi)
  };
  static_assert(sizeof(Slot) == 40, "the slot the pair loop streams through stays 40 B");
  // What the gather reads (32 B): exactly zero when the pair is not in contact, so that the
  // gather adds it unconditionally (a sum that starts at +0 is never -0, and adding +0 leaves
  // it unchanged: the same bits as skipping).
  struct SlotForce {
    Eigen::Vector2d force_on_j = Eigen::Vector2d::Zero();
    // The torques on i ([0]) and on j ([1]): an array, so that the gather picks one by an
    // index rather than a branch.
    double torque[2] = {0.0, 0.0};
  };
  // A slot's certificate and the relative pose of the pair when it was made (the reference
  // the motion is measured from). Not part of the state: without one the narrow phase
  // decides in full, with the same result.
  //
  // A contact's (an active slot's) is the narrow phase's certificate of its topology. A pair
  // apart's (an inactive slot's) is a gap that keeps it apart: at the reference poses the two
  // polygons were separated by more than apart_gap [m] (<= 0: no certificate), rounding
  // margins taken off, by one of the tests the step makes before or in the narrow phase
  // (bounding circles, bounding boxes, the separating-edge hint). None of those separations
  // shrinks by more than
  //   M = |Δ(x_j - x_i)|_1 + (|Δφ_i| + |Δφ_j|) apart_lever,  apart_lever = |x_j - x_i|_1 + R_i + R_j
  // (the reference values; R the vertex radii: the rotation of either polygon moves the
  // other's vertices, as seen from it, by at most its angle times their distance from its
  // centre), so while M is below the gap the narrow phase would say "apart" again, with the
  // same bits as skipping it (the hint it would update does not enter any result).
  //
  // One cache line: of the topology certificate only what it keeps between calls (its
  // per-call fields, the motion in and the flags out, are on the stack of the pair loop).
  struct alignas(64) SlotCertificate {
    double allowed_motion = -1.0, magnitude = 0.0;  // TopologyCertificate's, of a contact
    double dx = 0.0, dy = 0.0;                      // x_j - x_i
    double phi_i = 0.0, phi_j = 0.0;                // orientations
    double apart_gap = -1.0, apart_lever = 0.0;     // of a pair apart
    void clear_topology() { allowed_motion = -1.0; }
  };
  static_assert(sizeof(SlotCertificate) == 64, "a slot's certificate is one cache line");

  // What the threads of one step report (the step throws after its parallel region).
  struct StepFlags {
    std::atomic<bool> too_deep{false};    // an overlap beyond max_overlap_fraction
    std::atomic<bool> bad_motion{false};  // a non-finite force or a too fast particle
    // What a serial part of the step (an `omp single`) threw: an exception must not leave
    // the parallel region (it would end the process with SIGABRT), so it is kept here, the
    // team leaves the step together and step() rethrows it after the region.
    std::exception_ptr error;
  };

  void init_derived();
  void rebuild_contacts();
  void update_pair_constants();  // of every slot, from the masses, radii and fixed flags
  void step_phases(StepFlags& flags);  // the body of the parallel region of step()
  void make_apart_certificate(std::ptrdiff_t s);  // of slot s, a pair apart (SlotCertificate)
  // The last evaluation of slot s (active), as the observers report it (Slot::sliding).
  ContactRecord contact_record(std::size_t s) const;
  void advance_walls(const std::array<double, 4>& wall_pos);
  [[noreturn]] void report_deep_overlap() const;
  [[noreturn]] void report_instability(double vmax) const;

  DemParameters params_;
  ContactLaw law_;
  ContactLaw evaluated_law_;  // the law of the last step (what contact_record recomputes with)
  std::vector<PolygonShape> shapes_;
  std::vector<double> mass_, inertia_, radius_, bound_, area_;
  double kappa_ = 0.0;  // max m r_b^2 / I over the shapes
  void check_damping_stability(const std::string& where) const;
  std::vector<int> vertex_offset_;  // CSR into body_vertices_ and world_vertices_
  std::vector<Eigen::Vector2d> body_vertices_;   // the shapes' vertices, one flat array
  std::vector<Eigen::Vector2d> world_vertices_;
  GearState particles_;
  GearState walls_;
  std::array<double, 4> wall_mass_{};
  std::array<AxisControl, 2> axis_{};
  double gravity_ = 0.0;
  Eigen::Vector2d body_acceleration_ = Eigen::Vector2d::Zero();
  std::vector<unsigned char> fixed_;
  bool walls_enabled_ = true;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  int threads_ = 1;

  BroadPhase broad_;
  std::vector<Eigen::Vector2d> positions_;  // predicted centroids (broad phase input)
  std::vector<PolygonBounds> bounds_;       // of the placed polygons (narrow phase input)
  std::vector<double> vertex_radius_;       // largest vertex distance from the vertex average
  Eigen::Vector2d x_cm_ = Eigen::Vector2d::Zero();  // centre of mass at the predicted state
  std::vector<Slot> slots_;                 // one per candidate pair, sorted (i, j)
  std::vector<SlotForce> slot_force_;       // parallel to slots_
  std::vector<SlotCertificate> slot_certificate_;  // parallel to slots_
  bool use_certificates_ = true;
  std::int64_t certified_evaluations_ = 0;
  std::int64_t certified_separations_ = 0;
  // CSR: the slots of particle k in increasing slot order, adjacency_[offset[k] ..
  // split(k)) those where k is j, then [split(k) .. offset[k+1]) those where k is i (the
  // slots are sorted by i, so every (i < k, k) slot comes before every (k, j) slot, and the
  // last slot_start_[k + 1] - slot_start_[k] of k's slots are those where k is i).
  std::vector<int> adjacency_offset_;
  std::vector<int> adjacency_;
  std::vector<int> slot_start_;      // n + 1: the first slot whose i is >= k
  int adjacency_split(std::size_t k) const {
    return adjacency_offset_[k + 1] - (slot_start_[k + 1] - slot_start_[k]);
  }
  std::vector<int> lowest_partner_;  // the smallest i of k's slots (k if it is i in all)
  std::vector<int> placement_reach_;  // prefix max of (k + 1, the largest j of k's slots + 1)
  std::vector<std::array<double, 4>> particle_wall_reaction_;  // meaningful where near_wall_
  std::vector<unsigned char> near_wall_;  // the bounding circle reached a wall at the last step
  std::array<double, 4> wall_reaction_total_{};
  std::vector<Eigen::Vector3d> net_force_;  // fx, fy, torque of the last evaluation
  std::vector<ContactSpring> pending_springs_;  // from a loaded state, until first build
};

}  // namespace soilprobe::dem

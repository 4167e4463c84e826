#include "dem/simulation.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "common/error.hpp"
#include "dem/convex_overlap.hpp"

namespace soilprobe::dem {

namespace {

constexpr double kInfiniteMass = std::numeric_limits<double>::infinity();
// Slots per block of the pair loop (step phase 4): the overlaps of a block are computed
// before their contact forces (see there); 32 overlaps are 1.8 kB of stack.
constexpr std::ptrdiff_t kSlotBlock = 32;
// Particles per band of the step's phases 3-5 (see there): a band's polygons, slots, forces
// and integrator state (~1 kB per particle) stay in the second-level cache from the
// placement through the pair loop to the corrector.
constexpr std::ptrdiff_t kParticleBand = 128;

// The team of the parallel region of step() (one thread in a serial run or without OpenMP).
int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
int team_member() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// The rounding margin of a certificate that a pair is apart [m]: 2^22 ulps of the larger
// coordinate magnitude of the two polygons (|x|_inf + R), more than the narrow phase's hint
// margin (kHintSeparationUlps) plus the rounding of the placed vertices, of the separations
// and of the motion.
double apart_margin(const Eigen::Vector2d& x_i, const Eigen::Vector2d& x_j, double r_i, double r_j) {
  return 0x1p22 * DBL_EPSILON *
         std::max(std::max(std::abs(x_i.x()), std::abs(x_i.y())) + r_i,
                  std::max(std::abs(x_j.x()), std::abs(x_j.y())) + r_j);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

Simulation::Simulation(const DemParameters& parameters, std::vector<PolygonShape> shapes,
                       const std::vector<Eigen::Vector2d>& positions,
                       const std::vector<double>& angles, const Eigen::Vector2d& box_lo,
                       const Eigen::Vector2d& box_hi)
    : params_(parameters), shapes_(std::move(shapes)), broad_(parameters.verlet_skin_ratio * parameters.ell) {
  params_.validate();
  const std::size_t n = shapes_.size();
  if (positions.size() != n || angles.size() != n)
    throw InputError("Simulation: " + std::to_string(n) + " shapes but " +
                     std::to_string(positions.size()) + " positions and " +
                     std::to_string(angles.size()) + " angles");
  if (!(box_hi.x() > box_lo.x()) || !(box_hi.y() > box_lo.y()) || !box_lo.allFinite() ||
      !box_hi.allFinite())
    throw InputError("Simulation: the wall frame must have box_hi > box_lo (finite), got (" +
                     num(box_lo.x()) + ", " + num(box_lo.y()) + ") .. (" + num(box_hi.x()) +
                     ", " + num(box_hi.y()) + ")");
  const double dt = params_.dt();
  particles_ = GearState(3 * n, dt);
  for (std::size_t k = 0; k < n; ++k) {
    if (!positions[k].allFinite() || !std::isfinite(angles[k]))
      throw InputError("Simulation: particle " + std::to_string(k) +
                       " has a non-finite position or angle");
    particles_.set(3 * k, positions[k].x(), 0, 0);
    particles_.set(3 * k + 1, positions[k].y(), 0, 0);
    particles_.set(3 * k + 2, angles[k], 0, 0);
  }
  fixed_.assign(n, 0);
  walls_ = GearState(4, dt);
  walls_.set(kLeftWall, box_lo.x(), 0, 0);
  walls_.set(kRightWall, box_hi.x(), 0, 0);
  walls_.set(kBottomWall, box_lo.y(), 0, 0);
  walls_.set(kTopWall, box_hi.y(), 0, 0);
  // A wall weighs as much as one row of grains along it (times wall_mass_ratio).
  const double row = params_.wall_mass_ratio * params_.rho * params_.ell;
  wall_mass_[kLeftWall] = wall_mass_[kRightWall] = row * (box_hi.y() - box_lo.y());
  wall_mass_[kBottomWall] = wall_mass_[kTopWall] = row * (box_hi.x() - box_lo.x());
  init_derived();
}

Simulation::Simulation(SimulationState s)
    : params_(s.parameters),
      shapes_(std::move(s.shapes)),
      particles_(std::move(s.particles)),
      walls_(std::move(s.walls)),
      wall_mass_(s.wall_mass),
      axis_(s.axis),
      gravity_(s.gravity),
      body_acceleration_(s.body_acceleration),
      fixed_(std::move(s.fixed)),
      walls_enabled_(s.walls_enabled),
      time_(s.time),
      step_(s.step),
      broad_(s.parameters.verlet_skin_ratio * s.parameters.ell),
      pending_springs_(std::move(s.springs)) {
  params_.validate("state");
  const std::size_t n = shapes_.size();
  if (particles_.size() != 3 * n || walls_.size() != 4)
    throw InputError("state: " + std::to_string(n) + " shapes but " +
                     std::to_string(particles_.size()) + " particle and " +
                     std::to_string(walls_.size()) + " wall degrees of freedom");
  if (fixed_.size() != n)
    throw InputError("state: " + std::to_string(fixed_.size()) + " fixed flags for " +
                     std::to_string(n) + " particles");
  for (const auto& sp : pending_springs_)
    if (sp.i < 0 || sp.j <= sp.i || sp.j >= static_cast<int>(n))
      throw InputError("state: contact spring (" + std::to_string(sp.i) + ", " +
                       std::to_string(sp.j) + ") does not name two particles i < j");
  init_derived();
}

void Simulation::init_derived() {
  law_ = ContactLaw(params_);
  const std::size_t n = shapes_.size();
  mass_.resize(n);
  inertia_.resize(n);
  radius_.resize(n);
  bound_.resize(n);
  area_.resize(n);
  vertex_offset_.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const PolygonShape& s = shapes_[k];
    if (s.size() < 3 || s.size() > kMaxPolygonVertices || !(s.area > 0) ||
        !(s.polar_moment > 0) || !(s.equivalent_radius > 0) || !(s.bounding_radius > 0))
      throw InputError("Simulation: shape of particle " + std::to_string(k) +
                       " is degenerate (build it with make_polygon_shape)");
    mass_[k] = params_.rho * s.area;
    inertia_[k] = params_.rho * s.polar_moment;
    radius_[k] = s.equivalent_radius;
    bound_[k] = s.bounding_radius;
    area_[k] = s.area;
    vertex_offset_[k + 1] = vertex_offset_[k] + s.size();
  }
  kappa_ = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    kappa_ = std::max(kappa_, mass_[k] * bound_[k] * bound_[k] / inertia_[k]);
  check_damping_stability("Simulation");
  world_vertices_.resize(static_cast<std::size_t>(vertex_offset_[n]));
  body_vertices_.resize(static_cast<std::size_t>(vertex_offset_[n]));
  for (std::size_t k = 0; k < n; ++k)
    std::copy(shapes_[k].vertices.begin(), shapes_[k].vertices.end(),
              body_vertices_.begin() + vertex_offset_[k]);
  positions_.resize(n);
  bounds_.resize(n);
  vertex_radius_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    vertex_radius_[k] = polygon_bounds(&body_vertices_[static_cast<std::size_t>(vertex_offset_[k])],
                                       vertex_offset_[k + 1] - vertex_offset_[k])
                            .r;
  particle_wall_reaction_.assign(n, {0, 0, 0, 0});
  near_wall_.assign(n, 0);
  net_force_.assign(n, Eigen::Vector3d::Zero());
}

SimulationState Simulation::state() const {
  SimulationState s;
  s.parameters = params_;
  s.shapes = shapes_;
  s.particles = particles_;
  s.walls = walls_;
  s.wall_mass = wall_mass_;
  s.axis = axis_;
  s.gravity = gravity_;
  s.body_acceleration = body_acceleration_;
  s.fixed = fixed_;
  s.walls_enabled = walls_enabled_;
  s.time = time_;
  s.step = step_;
  if (!pending_springs_.empty()) {
    s.springs = pending_springs_;
  } else {
    for (const Slot& sl : slots_)
      if (sl.xi != 0.0 || sl.topology.known()) s.springs.push_back({sl.i, sl.j, sl.xi, sl.topology});
  }
  return s;
}

// ------------------------------------------------------------------------------------------
// Control
// ------------------------------------------------------------------------------------------

void Simulation::set_axis_control(Axis axis, const AxisControl& c) {
  const double vals[] = {c.sigma_from, c.sigma_to, c.t_begin, c.ramp_time,
                         c.amplitude,  c.period,   c.phase,   c.closing_speed};
  for (double v : vals)
    if (!std::isfinite(v)) throw InputError("axis control: every value must be finite");
  if (c.ramp_time < 0 || c.period < 0)
    throw InputError("axis control: ramp_time and period must be >= 0");
  axis_[static_cast<int>(axis)] = c;
}

void Simulation::set_gravity(double g_c) {
  if (!std::isfinite(g_c) || g_c < 0)
    throw InputError(describe_bad_value("central gravity", "g_c", "a finite value >= 0 [1/s^2]",
                                        num(g_c)));
  gravity_ = g_c;
}

void Simulation::set_body_acceleration(const Eigen::Vector2d& g) {
  if (!g.allFinite())
    throw InputError(describe_bad_value("body acceleration", "g", "finite components [m/s^2]",
                                        num(g.x()) + ", " + num(g.y())));
  body_acceleration_ = g;
}

void Simulation::set_fixed(int k, bool fixed) {
  if (k < 0 || k >= size())
    throw InputError(describe_bad_value("set_fixed", "k", "a particle index in [0, " +
                                        std::to_string(size()) + ")", std::to_string(k)));
  fixed_[static_cast<std::size_t>(k)] = fixed ? 1 : 0;
  update_pair_constants();
  if (fixed) {
    for (int d = 0; d < 3; ++d)
      for (int o = 1; o < GearState::kOrder; ++o)
        particles_.r(o)[3 * static_cast<std::size_t>(k) + static_cast<std::size_t>(d)] = 0.0;
  }
}

void Simulation::disable_walls() { walls_enabled_ = false; }

void Simulation::check_damping_stability(const std::string& where) const {
  const double limit = largest_stable_dt_ratio();
  if (params_.dt_ratio <= limit) return;
  std::ostringstream got;
  got << "dt_ratio = " << params_.dt_ratio << " with alpha1 = " << params_.alpha1
      << ", alpha2 = " << params_.alpha2 << ", alpha3 = " << params_.alpha3
      << " and kappa = max m r_b^2/I = " << num(kappa_)
      << " of these polygons: a corner contact would relax its velocity at up to (1 + kappa)/alpha "
         "per t_s, beyond the stable Gear step gamma dt <= "
      << DemParameters::kMaxStableDampingStep << "; use dt_ratio <= " << num(limit)
      << " or larger alphas";
  throw InputError(describe_bad_value(where, "dt_ratio",
                                      "dt/t_s <= 0.169 / ((1 + kappa) max(1/alpha1, 1/alpha2, 2/alpha3))",
                                      got.str()));
}

void Simulation::set_threads(int n) {
  if (n < 1) throw InputError(describe_bad_value("simulation", "threads", ">= 1", std::to_string(n)));
  threads_ = n;
}

void Simulation::set_topology_certificates(bool on) {
  use_certificates_ = on;
  for (SlotCertificate& c : slot_certificate_) c = SlotCertificate{};
}

void Simulation::set_friction(double mu) {
  DemParameters p = params_;
  p.mu = mu;
  p.validate("set_friction");
  params_ = p;
  law_ = ContactLaw(params_);
}

void Simulation::set_control_parameters(double alpha1, double alpha2, double alpha3,
                                        double dt_ratio) {
  DemParameters p = params_;
  p.alpha1 = alpha1;
  p.alpha2 = alpha2;
  p.alpha3 = alpha3;
  p.dt_ratio = dt_ratio;
  p.validate("set_control_parameters");
  const DemParameters previous = params_;
  params_ = p;
  try {
    check_damping_stability("set_control_parameters");
  } catch (...) {
    params_ = previous;
    throw;
  }
  law_ = ContactLaw(params_);
  particles_.rescale(params_.dt());
  walls_.rescale(params_.dt());
}

void Simulation::stop_motion() {
  for (int k = 1; k < GearState::kOrder; ++k) {
    std::fill(particles_.r(k).begin(), particles_.r(k).end(), 0.0);
    std::fill(walls_.r(k).begin(), walls_.r(k).end(), 0.0);
  }
}

void Simulation::compress_affinely(double strain) {
  if (!(std::abs(strain) < 0.1))
    throw InputError(describe_bad_value("compress_affinely", "strain", "a fraction in (-0.1, 0.1)",
                                        num(strain)));
  const double cx = 0.5 * (walls_.position(kLeftWall) + walls_.position(kRightWall));
  const double cy = 0.5 * (walls_.position(kBottomWall) + walls_.position(kTopWall));
  const double keep = 1.0 - strain;
  std::vector<double>& x = particles_.r(0);
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    x[3 * k] = cx + keep * (x[3 * k] - cx);
    x[3 * k + 1] = cy + keep * (x[3 * k + 1] - cy);
  }
  std::vector<double>& w = walls_.r(0);
  for (const int side : {kLeftWall, kRightWall})
    w[static_cast<std::size_t>(side)] = cx + keep * (w[static_cast<std::size_t>(side)] - cx);
  for (const int side : {kBottomWall, kTopWall})
    w[static_cast<std::size_t>(side)] = cy + keep * (w[static_cast<std::size_t>(side)] - cy);
  // The broad phase notices the moved centroids at the next step (its skin test) and the
  // contacts' topology hints and certificates are checked against the new poses there.
}

// ------------------------------------------------------------------------------------------
// Observers
// ------------------------------------------------------------------------------------------

Eigen::Vector2d Simulation::position(int k) const {
  const std::size_t b = 3 * static_cast<std::size_t>(k);
  return {particles_.position(b), particles_.position(b + 1)};
}

Eigen::Vector2d Simulation::velocity(int k) const {
  const std::size_t b = 3 * static_cast<std::size_t>(k);
  return {particles_.velocity(b), particles_.velocity(b + 1)};
}

double Simulation::angular_velocity(int k) const {
  return particles_.velocity(3 * static_cast<std::size_t>(k) + 2);
}

std::vector<Eigen::Vector2d> Simulation::vertices(int k) const {
  std::vector<Eigen::Vector2d> v(static_cast<std::size_t>(shape(k).size()));
  place_vertices(shape(k), position(k), angle(k), v.data());
  return v;
}

double Simulation::wall_stress(Axis axis) const {
  if (axis == Axis::X)
    return 0.5 * (wall_reaction(kLeftWall) + wall_reaction(kRightWall)) / height();
  return 0.5 * (wall_reaction(kBottomWall) + wall_reaction(kTopWall)) / width();
}

double Simulation::demanded_stress(Axis axis) const {
  return axis_[static_cast<int>(axis)].stress(time_);
}

ContactRecord Simulation::contact_record(std::size_t s) const {
  // The narrow phase on the polygons as the last step placed them, from the topology it
  // found: the same function of the same values as in the step (with or without the hint and
  // the certificate it had there, which never change a result), so the same bits.
  const Slot& sl = slots_[s];
  const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
  ContactTopology topology = sl.topology;
  const ConvexOverlap ov = convex_overlap(
      &world_vertices_[static_cast<std::size_t>(vertex_offset_[i])], vertex_offset_[i + 1] - vertex_offset_[i],
      bounds_[i], &world_vertices_[static_cast<std::size_t>(vertex_offset_[j])],
      vertex_offset_[j + 1] - vertex_offset_[j], bounds_[j], nullptr, &topology);
  const ContactForce elastic =
      evaluated_law_.elastic_part({ov.area, ov.centroid, ov.contact_line}, sl.pair, sl.xi, sl.sliding);
  ContactRecord r;
  r.i = sl.i;
  r.j = sl.j;
  r.point = ov.centroid;
  r.normal = elastic.normal;
  r.force_on_j = slot_force_[s].force_on_j;
  r.area = ov.area;
  r.normal_elastic = elastic.normal_elastic;
  r.tangential_elastic = elastic.tangential_elastic;
  r.sliding = elastic.sliding;
  return r;
}

std::vector<ContactRecord> Simulation::contacts() const {
  std::vector<ContactRecord> out;
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (slots_[k].active) out.push_back(contact_record(k));
  return out;
}

int Simulation::contact_count() const {
  int c = 0;
  for (const Slot& s : slots_) c += s.active;
  return c;
}

double Simulation::solid_area() const {
  double a = 0;
  for (const auto& s : shapes_) a += s.area;
  return a;
}

double Simulation::overlap_area() const {
  double a = 0;
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (slots_[k].active) a += contact_record(k).area;
  return a;
}

double Simulation::void_ratio() const {
  return width() * height() / (solid_area() - overlap_area()) - 1.0;
}

double EquilibriumMeasures::kinetic_ratio() const {
  return elastic_energy_scale > 0 ? kinetic_energy / elastic_energy_scale
                                  : std::numeric_limits<double>::infinity();
}

double EquilibriumMeasures::unbalanced_ratio() const {
  return mean_contact_force > 0 ? mean_unbalanced_force / mean_contact_force
                                : std::numeric_limits<double>::infinity();
}

EquilibriumMeasures Simulation::equilibrium() const {
  EquilibriumMeasures m;
  int free_particles = 0;
  // Kinetic energy relative to the mean (mass-weighted) velocity: the frame of walls is free
  // to drift as a whole under stress control, and a uniform drift is not a lack of
  // equilibrium.
  Eigen::Vector2d mean_v = Eigen::Vector2d::Zero();
  double m_tot = 0;
  for (int k = 0; k < size(); ++k) {
    mean_v += mass(k) * velocity(k);
    m_tot += mass(k);
  }
  if (m_tot > 0) mean_v /= m_tot;
  for (int k = 0; k < size(); ++k) {
    const Eigen::Vector2d v = velocity(k) - mean_v;
    const double w = angular_velocity(k);
    m.kinetic_energy += 0.5 * (mass(k) * v.squaredNorm() + inertia(k) * w * w);
    if (fixed_[static_cast<std::size_t>(k)]) continue;
    m.mean_unbalanced_force += net_force_[static_cast<std::size_t>(k)].head<2>().norm();
    ++free_particles;
  }
  if (free_particles > 0) m.mean_unbalanced_force /= free_particles;
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (!slots_[k].active) continue;
    const double f2 = slot_force_[k].force_on_j.squaredNorm();
    m.mean_contact_force += std::sqrt(f2);
    m.elastic_energy_scale += f2 / (2.0 * params_.k_n);
    ++m.contacts;
  }
  if (m.contacts > 0) m.mean_contact_force /= m.contacts;
  if (walls_enabled_) {
    for (int a = 0; a < 2; ++a) {
      if (axis_[a].mode != AxisMode::Stress) continue;
      const double want = axis_[a].stress(time_);
      const double got = wall_stress(static_cast<Axis>(a));
      if (want > 0)
        m.max_wall_stress_error = std::max(m.max_wall_stress_error, std::abs(got - want) / want);
    }
  }
  return m;
}

// ------------------------------------------------------------------------------------------
// The time step
// ------------------------------------------------------------------------------------------

void Simulation::advance(std::int64_t n_steps) {
  for (std::int64_t s = 0; s < n_steps; ++s) step();
}

void Simulation::advance_to(double t_end) {
  // Integer step count from the current time so that the end time does not depend on the
  // accumulated rounding of time_.
  while (time_ < t_end) step();
}

void Simulation::step() {
  // One OpenMP parallel region per step: the team is started once and the phases are
  // separated by the implicit barriers of the work-sharing loops. The serial parts (walls,
  // broad phase, sums with a fixed order) run on one thread between them. Exceptions cannot
  // leave a parallel region (not even one of a single thread: the process would abort), so
  // the workers only raise flags and the serial parts keep what they threw; the step throws
  // after the region, naming the first culprit in a deterministic order.
  const int nthreads = threads_;
  StepFlags flags;
  evaluated_law_ = law_;
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
  step_phases(flags);
  if (flags.error) std::rethrow_exception(flags.error);
  if (flags.too_deep.load()) report_deep_overlap();
  if (flags.bad_motion.load()) report_instability(max_step_displacement * params_.ell / dt());
  ++step_;
  time_ += particles_.dt();
}

void Simulation::update_pair_constants() {
  for (Slot& sl : slots_) {
    const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
    sl.pair = ContactLaw::pair_constants(radius_[i], fixed_[i] ? kInfiniteMass : mass_[i],
                                         radius_[j], fixed_[j] ? kInfiniteMass : mass_[j]);
  }
}

void Simulation::rebuild_contacts() {
  broad_.build(positions_, bound_);
  const auto& pairs = broad_.pairs();
  std::vector<Slot> next(pairs.size());
  std::vector<SlotCertificate> next_certificate(pairs.size());
  // Carry the springs (and the overlap topologies) over by key: both lists are sorted by
  // (i, j), so one merge pass.
  std::size_t o = 0;
  auto key_less = [](int ai, int aj, int bi, int bj) { return ai < bi || (ai == bi && aj < bj); };
  if (!pending_springs_.empty()) {
    // First build after loading a state: the springs come from the file.
    std::size_t p = 0;
    for (std::size_t s = 0; s < pairs.size(); ++s) {
      next[s].i = pairs[s].i;
      next[s].j = pairs[s].j;
      while (p < pending_springs_.size() &&
             key_less(pending_springs_[p].i, pending_springs_[p].j, pairs[s].i, pairs[s].j))
        ++p;
      if (p < pending_springs_.size() && pending_springs_[p].i == pairs[s].i &&
          pending_springs_[p].j == pairs[s].j)
        next[s].xi = pending_springs_[p].xi, next[s].topology = pending_springs_[p].topology;
    }
    pending_springs_.clear();
  } else {
    for (std::size_t s = 0; s < pairs.size(); ++s) {
      next[s].i = pairs[s].i;
      next[s].j = pairs[s].j;
      while (o < slots_.size() && key_less(slots_[o].i, slots_[o].j, pairs[s].i, pairs[s].j)) ++o;
      if (o < slots_.size() && slots_[o].i == pairs[s].i && slots_[o].j == pairs[s].j) {
        next[s].xi = slots_[o].xi, next[s].topology = slots_[o].topology;
        next_certificate[s] = slot_certificate_[o];
      }
    }
  }
  slots_.swap(next);
  slot_certificate_.swap(next_certificate);
  slot_force_.assign(slots_.size(), SlotForce{});
  update_pair_constants();

  // Adjacency (CSR): the slots of every particle in increasing slot order, so that each
  // particle sums its contact forces in one fixed order: first the slots where it is j
  // (their i is smaller), then those where it is i. And slot_start_: the slots are sorted by
  // i, so the slots where k is i are [slot_start_[k], slot_start_[k + 1]), the last ones of
  // k's adjacency (which gives the split).
  const std::size_t n = shapes_.size();
  adjacency_offset_.assign(n + 1, 0);
  slot_start_.assign(n + 1, 0);
  for (const Slot& s : slots_) {
    ++adjacency_offset_[static_cast<std::size_t>(s.i) + 1];
    ++adjacency_offset_[static_cast<std::size_t>(s.j) + 1];
    ++slot_start_[static_cast<std::size_t>(s.i) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) {
    adjacency_offset_[k + 1] += adjacency_offset_[k];
    slot_start_[k + 1] += slot_start_[k];
  }
  adjacency_.resize(2 * slots_.size());
  std::vector<int> fill(adjacency_offset_.begin(), adjacency_offset_.end() - 1);
  for (std::size_t s = 0; s < slots_.size(); ++s) {
    const std::size_t i = static_cast<std::size_t>(slots_[s].i);
    const std::size_t j = static_cast<std::size_t>(slots_[s].j);
    adjacency_[static_cast<std::size_t>(fill[i]++)] = static_cast<int>(s);
    adjacency_[static_cast<std::size_t>(fill[j]++)] = static_cast<int>(s);
  }
  // What the bands of the step need besides (step_phases, 3-5): each particle's lowest
  // partner (the i of its first slot, itself if it is i in all), and the polygons the slots
  // of particles 0 .. k read, 0 .. placement_reach_[k] - 1 (the last slot of i has its
  // largest j).
  lowest_partner_.resize(n);
  placement_reach_.resize(n);
  int reach = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const int first = adjacency_offset_[k];
    lowest_partner_[k] = first < adjacency_split(k)
                             ? slots_[static_cast<std::size_t>(adjacency_[static_cast<std::size_t>(first)])].i
                             : static_cast<int>(k);
    reach = std::max(reach, static_cast<int>(k) + 1);
    if (slot_start_[k + 1] > slot_start_[k])
      reach = std::max(reach, slots_[static_cast<std::size_t>(slot_start_[k + 1] - 1)].j + 1);
    placement_reach_[k] = reach;
  }
}

// Runs inside the parallel region of step() on every thread of the team (or on the one
// thread of a serial run): every `omp for` splits its loop statically, every `omp single`
// is done by one thread while the others wait at its closing barrier.
void Simulation::step_phases(StepFlags& flags) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(shapes_.size());
  const double dt = particles_.dt();
  const double inv_dt = 1.0 / dt;

  // 1. Predictor (a streaming loop over all degrees of freedom, in chunks of particles).
  const std::ptrdiff_t ndof = static_cast<std::ptrdiff_t>(particles_.size());
  const std::ptrdiff_t chunk = 3 * 256;
#pragma omp for schedule(static)
  for (std::ptrdiff_t b = 0; b < ndof; b += chunk)
    particles_.predict(static_cast<std::size_t>(b),
                       static_cast<std::size_t>(std::min(ndof, b + chunk)));

  // 2. Walls, predicted centroids, the broad phase if a particle left its skin, and the
  // centre of mass of the central gravity field (serial: fixed summation order).
  // (The broad phase throws on a non-finite position: kept in flags.error, see StepFlags.)
#pragma omp single
  try {
    walls_.predict();
    for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      positions_[k] = {particles_.position(3 * k), particles_.position(3 * k + 1)};
    }
    if (broad_.needs_rebuild(positions_)) rebuild_contacts();
    x_cm_ = Eigen::Vector2d::Zero();
    if (gravity_ > 0) {
      double m_tot = 0;
      for (std::ptrdiff_t kk = 0; kk < n; ++kk) {
        const std::size_t k = static_cast<std::size_t>(kk);
        x_cm_ += mass_[k] * positions_[k];
        m_tot += mass_[k];
      }
      x_cm_ /= m_tot;
    }
  } catch (...) {
    flags.error = std::current_exception();
  }
  // (After the barrier of the single every thread sees the same error: the team leaves the
  // step together, before anything reads the slots a failed rebuild left half made.)
  if (flags.error) return;
  const auto& r0 = particles_.r(0);
  const auto& r1 = particles_.r(1);

  // 3. Vertices at the predicted poses, and what the narrow phase needs of each polygon: in
  // bands with phases 4-5 (below), a band's slots after every polygon they touch is placed.
  // Here only the head of this thread's range, the polygons that the previous thread's slots
  // reach (placement_reach_), so that after the barrier no thread reads a polygon another
  // is still placing.
  const int team = team_size(), me = team_member();
  const std::ptrdiff_t p_begin = n * me / team, p_end = n * (me + 1) / team;
  auto place = [&](std::ptrdiff_t a, std::ptrdiff_t b) __attribute__((always_inline)) {
    for (std::ptrdiff_t kk = a; kk < b; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      const std::size_t o = static_cast<std::size_t>(vertex_offset_[k]);
      const int nv = vertex_offset_[k + 1] - vertex_offset_[k];
      Eigen::Vector2d* v = &world_vertices_[o];
      place_vertices(&body_vertices_[o], nv, positions_[k], r0[3 * k + 2], v);
      bounds_[k] = rigid_polygon_bounds(v, nv, vertex_radius_[k]);
    }
  };
  std::ptrdiff_t placed = p_begin;
  if (p_begin > 0 && p_begin < p_end) {
    placed = std::min<std::ptrdiff_t>(p_end, placement_reach_[static_cast<std::size_t>(p_begin - 1)]);
    place(p_begin, placed);
  }
#pragma omp barrier

  // 4. Every candidate pair into its own slot, in blocks of slots: first the overlap of every
  // pair of the block, then the contact law of those that touch. (Why two passes: each
  // evaluation ends in a chain of divisions and a square root that the next step of the same
  // contact waits for; the overlaps of different pairs are independent, so with the passes
  // apart the processor overlaps one pair's chain with the next pair's work.)
  const double max_frac = params_.max_overlap_fraction;
  const bool certificates = use_certificates_;
  std::int64_t certified = 0, separated = 0;
  // The overlaps of a block's slots, made once per thread and step, not per block (the
  // default constructor zeroes them): a slot's entry is written before it is read, its area
  // for every slot, the rest for those that touch.
  ConvexOverlap overlap[kSlotBlock];
  const std::ptrdiff_t last_slot = static_cast<std::ptrdiff_t>(slots_.size()) - 1;
  // The slots [s_begin, s_end) (at most kSlotBlock of them).
  auto evaluate_block = [&](std::ptrdiff_t s_begin, std::ptrdiff_t s_end) __attribute__((always_inline)) {
    // The block's slots split by what they were at the last step, pairs apart and contacts
    // (each list in slot order), and, after the narrow phase, those that touch and those
    // that have just opened. Which of the two a slot is alternates from slot to slot in no
    // order that a branch predictor can learn in a large packing, so it is decided once per
    // slot without a branch (each slot is appended to both lists of a pair and counted only
    // in the one it belongs to), and every later loop walks one list: the pairs apart mostly
    // pass their certificate, the contacts mostly take the certified topology path. The
    // evaluations of a block's slots are independent, so the order does not change a bit.
    int was_apart[kSlotBlock], was_contact[kSlotBlock], touching[kSlotBlock], opened[kSlotBlock];
    int n_was_apart = 0, n_was_contact = 0, n_touching = 0, n_opened = 0;
    for (std::ptrdiff_t s = s_begin; s < s_end; ++s) {
      const int local = static_cast<int>(s - s_begin);
      // The next block's slot and certificate lines, fetched while this block is evaluated:
      // in a large packing they come from memory, and the first read of a certificate by the
      // loops below was the step's costliest stall (a tenth of the step at N = 25 600).
      const std::size_t ahead = static_cast<std::size_t>(std::min(s + kSlotBlock, last_slot));
      __builtin_prefetch(&slot_certificate_[ahead]);
      __builtin_prefetch(&slots_[ahead]);
      const bool active = slots_[static_cast<std::size_t>(s)].active;
      was_apart[n_was_apart] = local;
      n_was_apart += !active;
      was_contact[n_was_contact] = local;
      n_was_contact += active;
    }
    // The narrow phase of slot s (sc: its topology certificate, or null), with what it
    // changes of the slot written back only where it changed, so that a pair that stays
    // apart leaves the slot's cache line clean. Returns whether the pair touches.
    auto evaluate = [&](std::ptrdiff_t s, SlotCertificate* sc) {
      Slot& sl = slots_[static_cast<std::size_t>(s)];
      ConvexOverlap& ov = overlap[s - s_begin];
      const int local = static_cast<int>(s - s_begin);
      const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
      const Eigen::Vector2d d = positions_[j] - positions_[i];
      const double reach = bound_[i] + bound_[j];
      if (d.squaredNorm() >= reach * reach) {
        // (As convex_overlap would say: no contact, no topology; the second pass clears the
        // rest.)
        if (sl.topology.known()) sl.topology = ContactTopology{};
        ov.area = 0.0;
      } else {
        const double phi_i = r0[3 * i + 2], phi_j = r0[3 * j + 2];
        // The motion of the pair relative to each other since its certificate was made: the
        // change of the centre line plus each polygon's rotation times its vertex radius.
        // (The narrow phase's certificate is assembled on the stack: what it changes of the
        // slot's line is written back only where it changed.)
        TopologyCertificate cert;
        if (sc) {
          cert.allowed_motion = sc->allowed_motion;
          cert.magnitude = sc->magnitude;
          if (cert.valid())
            cert.motion = std::abs(d.x() - sc->dx) + std::abs(d.y() - sc->dy) +
                          std::abs(phi_i - sc->phi_i) * bound_[i] +
                          std::abs(phi_j - sc->phi_j) * bound_[j];
        }
        const Eigen::Vector2d* va = &world_vertices_[static_cast<std::size_t>(vertex_offset_[i])];
        const Eigen::Vector2d* vb = &world_vertices_[static_cast<std::size_t>(vertex_offset_[j])];
        const int na = vertex_offset_[i + 1] - vertex_offset_[i];
        const int nb = vertex_offset_[j + 1] - vertex_offset_[j];
        // The common case first, the certified evaluation, which changes nothing of the slot
        // (convex_overlap would leave it as it is too: a contact has no separating-edge hint).
        if (sc && sl.separating_edge < 0 &&
            certified_overlap(va, na, bounds_[i], vb, nb, bounds_[j], sl.topology, cert, &ov)) {
          ++certified;
        } else {
          int hint = sl.separating_edge;
          ContactTopology topology = sl.topology;
          ov = convex_overlap(va, na, bounds_[i], vb, nb, bounds_[j], &hint, &topology,
                              sc ? &cert : nullptr);
          if (hint != sl.separating_edge) sl.separating_edge = static_cast<std::int16_t>(hint);
          if (topology != sl.topology) sl.topology = topology;
          if (sc) {
            if (cert.allowed_motion != sc->allowed_motion) sc->allowed_motion = cert.allowed_motion;
            if (cert.magnitude != sc->magnitude) sc->magnitude = cert.magnitude;
            if (cert.renewed) sc->dx = d.x(), sc->dy = d.y(), sc->phi_i = phi_i, sc->phi_j = phi_j;
            certified += cert.used;
          }
        }
      }
      const bool touches = ov.area > 0.0;
      touching[n_touching] = local;
      n_touching += touches;
      opened[n_opened] = local;
      n_opened += !touches && sl.active;
      return touches;
    };
    // Last step's pairs apart: if the pair has moved less, relative to each other, than the
    // gap of its certificate, the narrow phase would say "apart" again (SlotCertificate) and
    // is skipped; otherwise it is called, and a pair still apart gets a new certificate.
    // (An inactive slot has no topology certificate: one is made only by a contact's full
    // topology check, from the next step on; the result is the same bits with or without.)
    for (int q = 0; q < n_was_apart; ++q) {
      const std::ptrdiff_t s = s_begin + was_apart[q];
      SlotCertificate& sc = slot_certificate_[static_cast<std::size_t>(s)];
      const Slot& sl = slots_[static_cast<std::size_t>(s)];
      const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
      const Eigen::Vector2d d = positions_[j] - positions_[i];
      const double motion =
          std::abs(d.x() - sc.dx) + std::abs(d.y() - sc.dy) +
          (std::abs(r0[3 * i + 2] - sc.phi_i) + std::abs(r0[3 * j + 2] - sc.phi_j)) * sc.apart_lever;
      // (False for a slot without certificate, apart_gap <= 0, and for a NaN anywhere.)
      if (motion * (1.0 + 0x1p-20) +
              apart_margin(positions_[i], positions_[j], bound_[i], bound_[j]) <
          sc.apart_gap) {
        overlap[s - s_begin].area = 0.0;
        ++separated;
        continue;
      }
      if (!evaluate(s, nullptr) && certificates) make_apart_certificate(s);
    }
    for (int q = 0; q < n_was_contact; ++q) {
      const std::ptrdiff_t s = s_begin + was_contact[q];
      evaluate(s, certificates ? &slot_certificate_[static_cast<std::size_t>(s)] : nullptr);
    }
    // The pairs that have just opened (or slots that are new): cleared, once.
    for (int q = 0; q < n_opened; ++q) {
      const std::size_t s = static_cast<std::size_t>(s_begin + opened[q]);
      Slot& sl = slots_[s];
      sl.xi = 0.0;
      slot_force_[s] = SlotForce{};
      slot_certificate_[s].clear_topology();
      slot_certificate_[s].apart_gap = -1.0;
      sl.active = false;
    }
    for (int q = 0; q < n_touching; ++q) {
      const std::ptrdiff_t s = s_begin + touching[q];
      Slot& sl = slots_[static_cast<std::size_t>(s)];
      SlotForce& sf = slot_force_[static_cast<std::size_t>(s)];
      const ConvexOverlap& ov = overlap[s - s_begin];
      sl.active = true;
      const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
      ContactGeometry g{ov.area, ov.centroid, ov.contact_line};
      // Kinematics only: the masses and radii are in the slot's PairConstants (set when the
      // slot was made, and by set_fixed).
      const ContactBody bi{positions_[i], {r1[3 * i] * inv_dt, r1[3 * i + 1] * inv_dt},
                           r1[3 * i + 2] * inv_dt};
      const ContactBody bj{positions_[j], {r1[3 * j] * inv_dt, r1[3 * j + 1] * inv_dt},
                           r1[3 * j + 2] * inv_dt};
      const ContactForce f = law_.evaluate(g, bi, bj, sl.pair, dt, &sl.xi);
      sf.force_on_j = f.force_on_j;
      sf.torque[0] = f.torque_on_i;
      sf.torque[1] = f.torque_on_j;
      sl.sliding = f.sliding;
      if (ov.area > max_frac * std::min(area_[i], area_[j]))
        flags.too_deep.store(true, std::memory_order_relaxed);
    }
  };

  // 5. Per particle: gather contact forces in slot order, walls, gravity; correct.
  const double k_n = params_.k_n;
  const double gamma_b = params_.gamma_b();
  const bool walls_on = walls_enabled_;
  std::array<double, 4> wall_pos{}, wall_vel{};
  for (int w = 0; w < 4; ++w) {
    wall_pos[static_cast<std::size_t>(w)] = walls_.position(static_cast<std::size_t>(w));
    wall_vel[static_cast<std::size_t>(w)] = walls_.velocity(static_cast<std::size_t>(w));
  }
  // A particle moving more than max_step_displacement ell per step: an energy blow-up.
  const double vmax = max_step_displacement * params_.ell / dt;
  const Eigen::Vector2d x_cm = x_cm_;
  auto correct_particle = [&](std::size_t k) __attribute__((always_inline)) {
    Eigen::Vector2d f = Eigen::Vector2d::Zero();
    double torque = 0.0;
    // In slot order: the slots where k is j, then those where k is i. An inactive slot's
    // force is +0 (see SlotForce). One loop with k's role as a sign and an index, not two
    // loops: the number of k's slots in either role changes from particle to particle, and
    // each loop's exit is a branch the predictor misses in a large packing. (f + (-1) F is
    // f - F to the bit: the sign flip is exact.)
    const int split = adjacency_split(k);
    for (int a = adjacency_offset_[k]; a < adjacency_offset_[k + 1]; ++a) {
      const SlotForce& sf = slot_force_[static_cast<std::size_t>(adjacency_[static_cast<std::size_t>(a)])];
      const int as_i = a >= split;  // 1 where k is i, 0 where k is j
      f += (1.0 - 2.0 * as_i) * sf.force_on_j;
      torque += sf.torque[1 - as_i];
    }
    const Eigen::Vector2d x = positions_[k];
    const Eigen::Vector2d v(r1[3 * k] * inv_dt, r1[3 * k + 1] * inv_dt);
    const double omega = r1[3 * k + 2] * inv_dt;
    // Only a particle whose bounding circle reaches a wall has its reactions written (and
    // summed by advance_walls): the step leaves the other particles' entries as they are.
    near_wall_[k] = 0;
    if (walls_on) {
      // Cheap reject: the bounding circle does not reach any wall.
      const double rb = bound_[k];
      if (x.x() - rb < wall_pos[kLeftWall] || x.x() + rb > wall_pos[kRightWall] ||
          x.y() - rb < wall_pos[kBottomWall] || x.y() + rb > wall_pos[kTopWall]) {
        near_wall_[k] = 1;
        auto& reaction = particle_wall_reaction_[k];
        reaction = {0, 0, 0, 0};
        const Eigen::Vector2d* vert = &world_vertices_[static_cast<std::size_t>(vertex_offset_[k])];
        for (int q = 0, nv = vertex_offset_[k + 1] - vertex_offset_[k]; q < nv; ++q) {
          const Eigen::Vector2d arm = vert[q] - x;
          const Eigen::Vector2d vq = v + spin(omega, arm);
          for (int w = 0; w < 4; ++w) {
            const std::size_t uw = static_cast<std::size_t>(w);
            if (!(wall_penetration(w, wall_pos[uw], vert[q]) > 0.0)) continue;
            const Eigen::Vector2d fb =
                wall_vertex_force(w, wall_pos[uw], wall_vel[uw], vert[q], vq, mass_[k], k_n, gamma_b);
            f += fb;
            torque += cross(arm, fb);
            // The wall feels the opposite of the normal component; reported along its
            // outward normal (> 0 when the particles push it out).
            reaction[uw] -= fb.dot(wall_outward_normal(w));
          }
        }
      }
    }
    if (gravity_ > 0) f -= mass_[k] * gravity_ * (x - x_cm);
    f += mass_[k] * body_acceleration_;
    net_force_[k] = {f.x(), f.y(), torque};
    if (fixed_[k]) {
      // A support: predicted pose = current pose (all rates are zero); nothing to correct.
      return;
    }
    particles_.correct_pair(3 * k, f.x() / mass_[k], f.y() / mass_[k]);
    particles_.correct(3 * k + 2, torque / inertia_[k]);
    const double vx = particles_.velocity(3 * k), vy = particles_.velocity(3 * k + 1);
    if (!(f.allFinite() && std::isfinite(torque)) || !(vx * vx + vy * vy <= vmax * vmax))
      flags.bad_motion.store(true, std::memory_order_relaxed);
  };

  // 4-5 in bands. Each thread takes a contiguous range of particles and walks it one band of
  // kParticleBand particles after another: first the slots whose i is in the band (4), then
  // the band's particles (5). Why: at large N the step's arrays outgrow the last-level cache,
  // and as two sweeps, one over all slots and then one over all particles, every force and
  // velocity the corrector reads would have left the cache since the pair loop wrote or read
  // it; a band's are still there. Why it gives the bits of the two sweeps: a slot (i, j) has
  // i < j, so the slots of a band read only particles of the band and of later ones, none of
  // them corrected yet; and the slots a particle k sums are (i, k), i < k, evaluated in k's
  // band or an earlier one, and (k, j), in k's band. Across threads: a particle with a slot
  // whose i is in an earlier thread's range (the first rows of the range, lowest_partner_)
  // waits for the barrier, so no thread corrects a particle that another still reads.
  std::ptrdiff_t last_deferred = p_begin - 1;
  bool stop_correcting = false;
  for (std::ptrdiff_t b0 = p_begin; b0 < p_end; b0 += kParticleBand) {
    const std::ptrdiff_t b1 = std::min(p_end, b0 + kParticleBand);
    const std::ptrdiff_t reach =
        std::min<std::ptrdiff_t>(p_end, placement_reach_[static_cast<std::size_t>(b1 - 1)]);
    if (reach > placed) place(placed, reach), placed = reach;
    const std::ptrdiff_t s1 = slot_start_[static_cast<std::size_t>(b1)];
    for (std::ptrdiff_t s = slot_start_[static_cast<std::size_t>(b0)]; s < s1; s += kSlotBlock)
      evaluate_block(s, std::min(s1, s + kSlotBlock));
    // A too-deep overlap ends the step: the rest of the slots are evaluated (the report
    // names the first in slot order), nothing more is corrected.
    stop_correcting = stop_correcting || flags.too_deep.load(std::memory_order_relaxed);
    if (stop_correcting) continue;
    for (std::ptrdiff_t kk = b0; kk < b1; ++kk) {
      const std::size_t k = static_cast<std::size_t>(kk);
      if (lowest_partner_[k] < p_begin)
        last_deferred = kk;
      else
        correct_particle(k);
    }
  }
  if (certified > 0) {
#pragma omp atomic
    certified_evaluations_ += certified;
  }
  if (separated > 0) {
#pragma omp atomic
    certified_separations_ += separated;
  }
#pragma omp barrier
  // (Every thread sees the same flag: a too-deep overlap ends the step here.)
  if (flags.too_deep.load()) return;
  for (std::ptrdiff_t kk = p_begin; kk <= last_deferred; ++kk) {
    const std::size_t k = static_cast<std::size_t>(kk);
    if (lowest_partner_[k] < p_begin) correct_particle(k);
  }
#pragma omp barrier

  // 6. Walls: reactions summed in particle order, then the stress or displacement program.
#pragma omp single
  try {
    advance_walls(wall_pos);
  } catch (...) {
    flags.error = std::current_exception();
  }
}

void Simulation::make_apart_certificate(std::ptrdiff_t s) {
  const Slot& sl = slots_[static_cast<std::size_t>(s)];
  SlotCertificate& sc = slot_certificate_[static_cast<std::size_t>(s)];
  const std::size_t i = static_cast<std::size_t>(sl.i), j = static_cast<std::size_t>(sl.j);
  const Eigen::Vector2d d = positions_[j] - positions_[i];
  const PolygonBounds& bi = bounds_[i];
  const PolygonBounds& bj = bounds_[j];
  // The separations of the three tests (each negative where its test does not separate).
  const double by_circles = d.norm() - (bound_[i] + bound_[j]);
  const double by_boxes =
      std::max(std::max(bj.lo_x - bi.hi_x, bi.lo_x - bj.hi_x), std::max(bj.lo_y - bi.hi_y, bi.lo_y - bj.hi_y));
  const double by_hint = hint_separation(
      &world_vertices_[static_cast<std::size_t>(vertex_offset_[i])], vertex_offset_[i + 1] - vertex_offset_[i],
      &world_vertices_[static_cast<std::size_t>(vertex_offset_[j])], vertex_offset_[j + 1] - vertex_offset_[j],
      sl.separating_edge);
  const double gap = std::max(std::max(by_circles, by_boxes), by_hint) -
                     apart_margin(positions_[i], positions_[j], bound_[i], bound_[j]);
  if (!(gap > 0.0)) {
    sc.apart_gap = -1.0;
    return;
  }
  sc.apart_gap = gap;
  sc.apart_lever = std::abs(d.x()) + std::abs(d.y()) + bound_[i] + bound_[j];
  sc.dx = d.x(), sc.dy = d.y();
  sc.phi_i = particles_.r(0)[3 * i + 2], sc.phi_j = particles_.r(0)[3 * j + 2];
}

void Simulation::advance_walls(const std::array<double, 4>& wall_pos) {
  const std::size_t n = shapes_.size();
  const double dt = particles_.dt();
  wall_reaction_total_ = {0, 0, 0, 0};
  // In particle order, over the particles near a wall: the others' reactions are +0, and
  // adding +0 to a sum that starts at +0 leaves its bits as they are.
  for (std::size_t k = 0; k < n; ++k)
    if (near_wall_[k])
      for (std::size_t w = 0; w < 4; ++w) wall_reaction_total_[w] += particle_wall_reaction_[k][w];
  if (!walls_enabled_) return;
  const double t_new = time_ + dt;
  const double width_now = wall_pos[kRightWall] - wall_pos[kLeftWall];
  const double height_now = wall_pos[kTopWall] - wall_pos[kBottomWall];
  for (int a = 0; a < 2; ++a) {
    const AxisControl& c = axis_[a];
    const int lo = a == 0 ? kLeftWall : kBottomWall;
    const int hi = a == 0 ? kRightWall : kTopWall;
    if (c.mode == AxisMode::Displacement) {
      // Each wall moves towards the other at half the closing speed; the predictor already
      // advanced it by its (constant) velocity.
      walls_.prescribe(static_cast<std::size_t>(lo), wall_pos[static_cast<std::size_t>(lo)],
                       0.5 * c.closing_speed);
      walls_.prescribe(static_cast<std::size_t>(hi), wall_pos[static_cast<std::size_t>(hi)],
                       -0.5 * c.closing_speed);
      continue;
    }
    const double length = a == 0 ? height_now : width_now;
    const double push = c.stress(t_new) * length;  // towards the sample
    // Outward reaction R pushes the wall out; the load pushes it in. Along +x / +y:
    const double f_lo = push - wall_reaction_total_[static_cast<std::size_t>(lo)];
    const double f_hi = wall_reaction_total_[static_cast<std::size_t>(hi)] - push;
    walls_.correct(static_cast<std::size_t>(lo), f_lo / wall_mass_[static_cast<std::size_t>(lo)]);
    walls_.correct(static_cast<std::size_t>(hi), f_hi / wall_mass_[static_cast<std::size_t>(hi)]);
  }
}

void Simulation::report_deep_overlap() const {
  const double max_frac = params_.max_overlap_fraction;
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    const Slot& sl = slots_[k];
    if (!sl.active) continue;
    const ContactRecord rec = contact_record(k);
    if (rec.area > max_frac * std::min(area_[static_cast<std::size_t>(sl.i)], area_[static_cast<std::size_t>(sl.j)]))
      throw ComputationError(
          "unstable time step: the overlap of polygons " + std::to_string(sl.i) + " and " +
          std::to_string(sl.j) + " is " +
          num(rec.area / std::min(shapes_[static_cast<std::size_t>(sl.i)].area,
                                  shapes_[static_cast<std::size_t>(sl.j)].area)) +
          " of the smaller polygon's area (limit max_overlap_fraction = " + num(max_frac) +
          ") at t = " + num(time_) + " s, step " + std::to_string(step_) +
          "; reduce dt_ratio or the loading rate");
  }
  throw ComputationError("unstable time step: an overlap beyond max_overlap_fraction");
}

void Simulation::report_instability(double vmax) const {
  // Called only after the parallel loop flagged a problem: find the first culprit in
  // particle order so that the message is deterministic.
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    const Eigen::Vector3d& f = net_force_[k];
    if (!f.allFinite())
      throw ComputationError("unstable time step: the force on particle " + std::to_string(k) +
                             " is not finite at t = " + num(time_) + " s, step " +
                             std::to_string(step_));
  }
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    const double vx = particles_.velocity(3 * k), vy = particles_.velocity(3 * k + 1);
    if (!(vx * vx + vy * vy <= vmax * vmax)) {
      std::ostringstream msg;
      msg << "unstable time step (energy blow-up): particle " << k << " moves "
          << std::hypot(vx, vy) * particles_.dt() / params_.ell << " ell in one step (limit "
          << max_step_displacement << ") at t = " << time_ << " s, step " << step_
          << "; reduce dt_ratio or the loading rate";
      throw ComputationError(msg.str());
    }
  }
  throw ComputationError("unstable time step: a non-finite torque at t = " + num(time_) + " s");
}

}  // namespace soilprobe::dem

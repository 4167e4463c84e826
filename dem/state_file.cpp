#include "dem/state_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/text.hpp"
#include "common/provenance.hpp"

namespace soilprobe::dem {
namespace {

static_assert(sizeof(double) == 8 && std::numeric_limits<double>::is_iec559,
              "state files store IEEE-754 binary64");

constexpr char kMagic[8] = {'S', 'P', 'D', 'E', 'M', 'S', 'T', '\0'};

bool little_endian() {
  const std::uint32_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Appends trivially copyable values as little-endian bytes.
class Writer {
 public:
  template <class T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (!little_endian()) std::reverse(b, b + sizeof(T));
    out.append(b, sizeof(T));
  }
  void put_vector(const std::vector<double>& v) {
    put<std::uint64_t>(v.size());
    for (double x : v) put(x);
  }
  std::string out;
};

class Reader {
 public:
  Reader(std::string_view b, const std::string& where) : bytes_(b), where_(where) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > bytes_.size())
      throw InputError(where_ + ": state file is truncated (payload ends at byte " +
                       std::to_string(bytes_.size()) + ")");
    char b[sizeof(T)];
    std::memcpy(b, bytes_.data() + pos_, sizeof(T));
    if (!little_endian()) std::reverse(b, b + sizeof(T));
    pos_ += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::uint64_t get_count(std::uint64_t max, const char* what) {
    const auto n = get<std::uint64_t>();
    if (n > max)
      throw InputError(where_ + ": state file is corrupt (" + what + " count " +
                       std::to_string(n) + " exceeds " + std::to_string(max) + ")");
    return n;
  }
  std::vector<double> get_vector(std::uint64_t expected, const char* what) {
    const auto n = get_count(bytes_.size() / 8 + 1, what);
    if (n != expected)
      throw InputError(where_ + ": state file is inconsistent (" + what + " has " +
                       std::to_string(n) + " values, expected " + std::to_string(expected) + ")");
    std::vector<double> v(n);
    for (auto& x : v) x = get<double>();
    return v;
  }
  bool done() const { return pos_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::string where_;
  std::size_t pos_ = 0;
};

void put_parameters(Writer& w, const DemParameters& p) {
  for (double v : {p.k_n, p.k_t, p.mu, p.rho, p.ell, p.alpha1, p.alpha2, p.alpha3, p.alpha4,
                   p.dt_ratio, p.wall_mass_ratio, p.verlet_skin_ratio, p.max_overlap_fraction})
    w.put(v);
}

DemParameters get_parameters(Reader& r) {
  DemParameters p;
  for (double* v : {&p.k_n, &p.k_t, &p.mu, &p.rho, &p.ell, &p.alpha1, &p.alpha2, &p.alpha3,
                    &p.alpha4, &p.dt_ratio, &p.wall_mass_ratio, &p.verlet_skin_ratio,
                    &p.max_overlap_fraction})
    *v = r.get<double>();
  return p;
}

void put_gear(Writer& w, const GearState& g) {
  w.put<std::uint64_t>(g.size());
  w.put(g.dt());
  for (int k = 0; k < GearState::kOrder; ++k) w.put_vector(g.r(k));
}

GearState get_gear(Reader& r, std::uint64_t max_dof, const char* what) {
  const auto n = r.get_count(max_dof, what);
  const double dt = r.get<double>();
  GearState g(n, dt);
  for (int k = 0; k < GearState::kOrder; ++k) g.r(k) = r.get_vector(n, what);
  return g;
}

void put_axis(Writer& w, const AxisControl& c) {
  w.put<std::int32_t>(static_cast<std::int32_t>(c.mode));
  for (double v : {c.sigma_from, c.sigma_to, c.t_begin, c.ramp_time, c.amplitude, c.period,
                   c.phase, c.closing_speed})
    w.put(v);
}

AxisControl get_axis(Reader& r, const std::string& where) {
  AxisControl c;
  const auto mode = r.get<std::int32_t>();
  if (mode != 0 && mode != 1)
    throw InputError(where + ": state file is corrupt (axis mode " + std::to_string(mode) + ")");
  c.mode = static_cast<AxisMode>(mode);
  for (double* v : {&c.sigma_from, &c.sigma_to, &c.t_begin, &c.ramp_time, &c.amplitude,
                    &c.period, &c.phase, &c.closing_speed})
    *v = r.get<double>();
  return c;
}

// A loaded value that must be finite; the message names the file and the field.
void require_finite(double v, const std::string& where, const std::string& field) {
  if (!std::isfinite(v))
    throw InputError(where + ": " + field + " is not finite (" + exact_number(v) + ")");
}

// The name of Gear derivative `order` of a degree of freedom called `position` (whose rate
// is `velocity`): what a message calls the value that is wrong.
std::string derivative_name(int order, const std::string& position, const std::string& velocity) {
  if (order == 0) return position;
  if (order == 1) return velocity;
  return "Gear derivative " + std::to_string(order) + " of " + position;
}

// What the checksum cannot tell: a file written by a run that had already gone wrong (or
// by another program) holds a valid checksum over NaN positions, a frame turned inside out
// or a wall without mass. A Simulation made of it would fail at its first step deep inside
// the broad phase, or run on with NaN; refused here instead, naming the file and the field.
void validate_loaded_state(const SimulationState& s, const std::string& where) {
  s.parameters.validate(where);
  const std::size_t n = s.shapes.size();
  if (n == 0) throw InputError(where + ": the state holds no particles (n = 0)");
  for (std::size_t k = 0; k < n; ++k) {
    const PolygonShape& sh = s.shapes[k];
    for (std::size_t v = 0; v < sh.vertices.size(); ++v)
      if (!sh.vertices[v].allFinite())
        throw InputError(where + ": shape of particle " + std::to_string(k) + " vertex " +
                         std::to_string(v) + " is not finite (" + exact_number(sh.vertices[v].x()) + ", " +
                         exact_number(sh.vertices[v].y()) + ")");
  }
  for (const GearState* g : {&s.particles, &s.walls}) {
    const char* what = g == &s.particles ? "particle" : "wall";
    if (!(std::isfinite(g->dt()) && g->dt() > 0.0))
      throw InputError(describe_bad_value(where, std::string(what) + " time step dt",
                                          "a finite value > 0 [s]", exact_number(g->dt())));
  }
  static const char* const kParticleDof[3][2] = {
      {"position x", "velocity x"}, {"position y", "velocity y"}, {"angle", "angular velocity"}};
  for (int order = 0; order < GearState::kOrder; ++order) {
    const std::vector<double>& r = s.particles.r(order);
    for (std::size_t i = 0; i < r.size(); ++i)
      require_finite(r[i], where,
                     "particle " + std::to_string(i / 3) + " " +
                         derivative_name(order, kParticleDof[i % 3][0], kParticleDof[i % 3][1]));
  }
  static const char* const kWallName[4] = {"left", "right", "bottom", "top"};
  for (int order = 0; order < GearState::kOrder; ++order)
    for (std::size_t w = 0; w < 4; ++w)
      require_finite(s.walls.r(order)[w], where,
                     std::string(kWallName[w]) + " wall " + derivative_name(order, "position", "velocity"));
  for (std::size_t w = 0; w < 4; ++w)
    if (!(std::isfinite(s.wall_mass[w]) && s.wall_mass[w] > 0.0))
      throw InputError(describe_bad_value(where, std::string(kWallName[w]) + " wall mass",
                                          "a finite value > 0 [kg/m]", exact_number(s.wall_mass[w])));
  // (Without walls, as in an isolated system, their positions are never read.)
  if (s.walls_enabled) {
    for (const auto& [lo, hi] : {std::pair{kLeftWall, kRightWall}, std::pair{kBottomWall, kTopWall}}) {
      const double x_lo = s.walls.position(static_cast<std::size_t>(lo));
      const double x_hi = s.walls.position(static_cast<std::size_t>(hi));
      if (!(x_lo < x_hi))
        throw InputError(where + ": wall order: the " + kWallName[lo] + " wall at " + exact_number(x_lo) + ", the " +
                         kWallName[hi] + " wall at " + exact_number(x_hi) + " (expected " + kWallName[lo] + " < " +
                         kWallName[hi] + ")");
    }
  }
  for (std::size_t a = 0; a < 2; ++a) {
    const AxisControl& c = s.axis[a];
    const std::string axis = a == 0 ? "x axis control " : "y axis control ";
    const std::pair<const char*, double> fields[] = {
        {"sigma_from", c.sigma_from}, {"sigma_to", c.sigma_to}, {"t_begin", c.t_begin},
        {"ramp_time", c.ramp_time},   {"amplitude", c.amplitude}, {"period", c.period},
        {"phase", c.phase},           {"closing_speed", c.closing_speed}};
    for (const auto& [name, v] : fields) require_finite(v, where, axis + name);
    if (c.ramp_time < 0 || c.period < 0)
      throw InputError(where + ": " + axis + "ramp_time and period must be >= 0 (got " +
                       exact_number(c.ramp_time) + ", " + exact_number(c.period) + ")");
  }
  if (!(std::isfinite(s.gravity) && s.gravity >= 0.0))
    throw InputError(describe_bad_value(where, "central gravity g_c", "a finite value >= 0 [1/s^2]",
                                        exact_number(s.gravity)));
  require_finite(s.body_acceleration.x(), where, "body acceleration x");
  require_finite(s.body_acceleration.y(), where, "body acceleration y");
  if (s.fixed.size() != n)
    throw InputError(where + ": state file is inconsistent (" + std::to_string(s.fixed.size()) +
                     " fixed flags for " + std::to_string(n) + " particles)");
  require_finite(s.time, where, "time");
  if (s.step < 0) throw InputError(where + ": step count " + std::to_string(s.step) + " is negative");
  for (const ContactSpring& sp : s.springs) {
    if (sp.i < 0 || sp.j <= sp.i || sp.j >= static_cast<int>(n))
      throw InputError(where + ": contact spring (" + std::to_string(sp.i) + ", " + std::to_string(sp.j) +
                       ") does not name two particles i < j of " + std::to_string(n));
    require_finite(sp.xi, where,
                   "contact spring (" + std::to_string(sp.i) + ", " + std::to_string(sp.j) + ") xi");
  }
}

}  // namespace

std::string serialize_state(const SimulationState& s, std::uint32_t version) {
  if (version < 1 || version > kStateFileVersion)
    throw InputError("serialize_state: version " + std::to_string(version) + " (expected 1.." +
                     std::to_string(kStateFileVersion) + ")");
  Writer w;
  put_parameters(w, s.parameters);
  w.put<std::uint64_t>(s.shapes.size());
  for (const PolygonShape& sh : s.shapes) {
    w.put<std::uint32_t>(static_cast<std::uint32_t>(sh.vertices.size()));
    for (const auto& v : sh.vertices) {
      w.put(v.x());
      w.put(v.y());
    }
    w.put(sh.area);
    w.put(sh.polar_moment);
    w.put(sh.equivalent_radius);
    w.put(sh.bounding_radius);
  }
  put_gear(w, s.particles);
  put_gear(w, s.walls);
  for (double m : s.wall_mass) w.put(m);
  for (const auto& a : s.axis) put_axis(w, a);
  w.put(s.gravity);
  w.put(s.body_acceleration.x());
  w.put(s.body_acceleration.y());
  w.put<std::uint8_t>(s.walls_enabled ? 1 : 0);
  w.put<std::uint64_t>(s.fixed.size());
  for (unsigned char f : s.fixed) w.put<std::uint8_t>(f);
  w.put(s.time);
  w.put<std::int64_t>(s.step);
  w.put<std::uint64_t>(s.springs.size());
  for (const auto& sp : s.springs) {
    w.put<std::int32_t>(sp.i);
    w.put<std::int32_t>(sp.j);
    w.put(sp.xi);
    if (version >= 2) {
      w.put(sp.topology.a_in);
      w.put(sp.topology.b_in);
      w.put(sp.topology.a_out);
      w.put(sp.topology.b_out);
    }
  }

  Writer file;
  file.out.append(kMagic, sizeof kMagic);
  file.put<std::uint32_t>(version);
  file.put<std::uint64_t>(w.out.size());
  file.out += w.out;
  file.out += sha256_hex(w.out);
  return file.out;
}

SimulationState deserialize_state(std::string_view bytes, const std::string& where) {
  const std::size_t header = sizeof kMagic + 4 + 8;
  if (bytes.size() < header + 64 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(where + ": not a soilprobe DEM state file (bad magic or too short)");
  Reader head(bytes.substr(sizeof kMagic, 12), where);
  const auto version = head.get<std::uint32_t>();
  if (version < 1 || version > kStateFileVersion)
    throw InputError(where + ": state file version " + std::to_string(version) +
                     " is not supported (expected 1.." + std::to_string(kStateFileVersion) + ")");
  const auto payload_bytes = head.get<std::uint64_t>();
  if (payload_bytes != bytes.size() - header - 64)
    throw InputError(where + ": state file is truncated or padded (header says " +
                     std::to_string(payload_bytes) + " payload bytes, file holds " +
                     std::to_string(bytes.size() - header - 64) + ")");
  const std::string_view payload = bytes.substr(header, payload_bytes);
  const std::string_view stored = bytes.substr(header + payload_bytes, 64);
  if (sha256_hex(payload) != stored)
    throw InputError(where + ": state file checksum mismatch (the file is corrupt)");

  Reader r(payload, where);
  SimulationState s;
  s.parameters = get_parameters(r);
  const auto n = r.get_count(payload_bytes / 8, "shape");
  s.shapes.resize(n);
  for (auto& sh : s.shapes) {
    const auto nv = r.get<std::uint32_t>();
    if (nv < 3 || nv > static_cast<std::uint32_t>(kMaxPolygonVertices))
      throw InputError(where + ": state file is corrupt (a polygon with " + std::to_string(nv) +
                       " vertices)");
    sh.vertices.resize(nv);
    for (auto& v : sh.vertices) {
      v.x() = r.get<double>();
      v.y() = r.get<double>();
    }
    sh.area = r.get<double>();
    sh.polar_moment = r.get<double>();
    sh.equivalent_radius = r.get<double>();
    sh.bounding_radius = r.get<double>();
  }
  s.particles = get_gear(r, 3 * n, "particle Gear derivatives");
  if (s.particles.size() != 3 * n)
    throw InputError(where + ": state file is inconsistent (" + std::to_string(s.particles.size()) +
                     " particle degrees of freedom for " + std::to_string(n) + " shapes)");
  s.walls = get_gear(r, 4, "wall Gear derivatives");
  for (double& m : s.wall_mass) m = r.get<double>();
  for (auto& a : s.axis) a = get_axis(r, where);
  s.gravity = r.get<double>();
  s.body_acceleration.x() = r.get<double>();
  s.body_acceleration.y() = r.get<double>();
  s.walls_enabled = r.get<std::uint8_t>() != 0;
  const auto nf = r.get_count(n, "fixed flag");
  s.fixed.resize(nf);
  for (auto& f : s.fixed) f = r.get<std::uint8_t>();
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  const auto ns = r.get_count(payload_bytes / 16, "contact spring");
  s.springs.resize(ns);
  for (auto& sp : s.springs) {
    sp.i = r.get<std::int32_t>();
    sp.j = r.get<std::int32_t>();
    sp.xi = r.get<double>();
    if (version >= 2) {  // (version 1 has no topologies: the contacts start without one)
      ContactTopology& t = sp.topology;
      t.a_in = r.get<std::int8_t>(), t.b_in = r.get<std::int8_t>();
      t.a_out = r.get<std::int8_t>(), t.b_out = r.get<std::int8_t>();
      for (const std::int8_t e : {t.a_in, t.b_in, t.a_out, t.b_out})
        if (e < -1 || e >= kMaxPolygonVertices)
          throw InputError(where + ": state file is corrupt (contact (" + std::to_string(sp.i) +
                           ", " + std::to_string(sp.j) + ") names polygon edge " +
                           std::to_string(e) + ")");
    }
  }
  if (!r.done()) throw InputError(where + ": state file has trailing bytes in its payload");
  validate_loaded_state(s, where);
  return s;
}

void save_state(const SimulationState& state, const std::filesystem::path& path) {
  write_file_atomic(path, serialize_state(state));
}

void save_state(const Simulation& sim, const std::filesystem::path& path) {
  save_state(sim.state(), path);
}

SimulationState load_state(const std::filesystem::path& path) {
  return deserialize_state(read_file(path), path.string());
}

Checkpointer::Checkpointer(std::filesystem::path path, std::int64_t interval_steps)
    : path_(std::move(path)), interval_(interval_steps) {
  if (interval_steps < 1)
    throw InputError(describe_bad_value("checkpoint", "interval_steps", ">= 1",
                                        std::to_string(interval_steps)));
}

bool Checkpointer::maybe_save(const Simulation& sim) {
  if (last_step_ >= 0 && sim.step_count() - last_step_ < interval_) return false;
  save(sim);
  return true;
}

void Checkpointer::save(const Simulation& sim) {
  save_state(sim, path_);
  last_step_ = sim.step_count();
  ++saves_;
}

}  // namespace soilprobe::dem

#include "dem/sample_preparation.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <limits>
#include <numeric>

#include <Eigen/Geometry>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "dem/convex_overlap.hpp"
#include "dem/random.hpp"
#include "dem/rve.hpp"

namespace soilprobe::dem {

namespace {

void check_option(bool ok, const char* key, const std::string& expected, double got) {
  if (!ok)
    throw InputError(describe_bad_value("sample preparation", key, expected, std::to_string(got)));
}

// The preparation's observer as a relaxation's or a ramp's, with the stage's name.
StepObserver staged(const PreparationObserver& observer, const char* stage) {
  if (!observer) return {};
  return [&observer, stage](const Simulation& s) { observer(stage, s); };
}

// The criterion of a final relaxation at the model's dt: `criterion`, at most `longest` t_s,
// checked at least four times.
EquilibriumCriterion final_relaxation_criterion(const EquilibriumCriterion& criterion,
                                                double longest) {
  EquilibriumCriterion c = criterion;
  c.max_time_ratio = longest;
  c.check_interval_ratio = std::min(c.check_interval_ratio, 0.25 * longest);
  return c;
}

}  // namespace

Simulation loose_assembly(const DemParameters& parameters, int nx, int ny, std::uint64_t seed,
                          PolygonStatistics* statistics) {
  const double ell = parameters.ell;
  const auto cells = periodic_voronoi_cells(nx, ny, ell, seed);
  if (statistics) *statistics = polygon_statistics(cells, ell);
  const std::size_t n = cells.size();
  std::vector<PolygonShape> shapes;
  shapes.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector2d c;
    shapes.push_back(make_polygon_shape(cells[k], &c, "Voronoi cell " + std::to_string(k)));
  }
  // Deal the cells in random order and random orientation into rows ("shelves"): each
  // polygon's rotated bounding box is put to the right of the previous one with a gap of
  // 1 % of ell, a row closes when it is about as wide as the square root of the boxes'
  // total area (times 1.2), and the next row starts above the highest box of the row. Boxes do not overlap,
  // so neither do the polygons; the start is a loose packing (void ratio ~ 1.2) instead
  // of a grid of bounding circles (~ 2.5), which the gravity consolidation would have to
  // close first. Random orientations keep the cells from falling back into their tiling.
  Random rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::size_t k = n; k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
  std::vector<double> phi(n);
  std::vector<Eigen::AlignedBox2d> boxes(n);
  double box_area = 0.0;
  for (std::size_t site = 0; site < n; ++site) {
    phi[site] = rng.uniform(0.0, 2.0 * kPi);
    const Eigen::Rotation2Dd rot(phi[site]);
    for (const auto& v : shapes[order[site]].vertices) boxes[site].extend(rot * v);
    box_area += boxes[site].sizes().prod();
  }
  const double gap = 0.01 * ell;
  // The rows come out ~1.4 times taller than the boxes' mean height (the tallest box of a
  // row sets it): widen them by 1.2 for a roughly square start.
  const double row_width = 1.2 * std::sqrt(box_area);
  std::vector<PolygonShape> placed_shapes(n);
  std::vector<Eigen::Vector2d> x(n);
  double cursor_x = gap, row_bottom = gap, row_top = gap, width = 0.0;
  for (std::size_t site = 0; site < n; ++site) {
    const Eigen::AlignedBox2d& b = boxes[site];
    if (cursor_x > gap && cursor_x + b.sizes().x() > row_width) {  // next row
      width = std::max(width, cursor_x);
      cursor_x = gap;
      row_bottom = row_top + gap;
    }
    placed_shapes[site] = shapes[order[site]];
    // The body frame's origin is the centroid: shift it so that the box starts at the cursor.
    x[site] = {cursor_x - b.min().x(), row_bottom - b.min().y()};
    cursor_x += b.sizes().x() + gap;
    row_top = std::max(row_top, row_bottom + b.sizes().y());
  }
  width = std::max(width, cursor_x);
  const Eigen::Vector2d lo(0.0, 0.0), hi(width, row_top + gap);
  return Simulation(parameters, std::move(placed_shapes), x, phi, lo, hi);
}

CompactedPacking compacted_packing(const DemParameters& parameters, const CompactionOptions& o,
                                   const PreparationObserver& observer) {
  parameters.validate();
  check_option(o.nx >= 2 && o.nx <= 2000, "nx", "2..2000", o.nx);
  check_option(o.ny >= 2 && o.ny <= 2000, "ny", "2..2000", o.ny);
  check_option(std::isfinite(o.confining_pressure) && o.confining_pressure > 0,
               "confining_pressure", "a finite stress > 0 [Pa]", o.confining_pressure);
  check_option(std::isfinite(o.spread) && o.spread >= 1.0 && o.spread <= 2.0, "spread",
               "a factor in [1, 2]", o.spread);
  check_option(std::isfinite(o.compaction_friction) && o.compaction_friction >= 0,
               "compaction_friction", "a friction coefficient >= 0", o.compaction_friction);
  check_option(std::isfinite(o.largest_increment) && o.largest_increment > 0 &&
                   o.largest_increment <= 0.01,
               "largest_increment", "a strain in (0, 0.01]", o.largest_increment);
  check_option(o.steps_per_increment >= 1, "steps_per_increment", ">= 1", o.steps_per_increment);
  check_option(std::isfinite(o.target_void_ratio) && o.target_void_ratio > 0 &&
                   o.target_void_ratio < 1,
               "target_void_ratio", "a void ratio in (0, 1)", o.target_void_ratio);
  check_option(std::isfinite(o.longest_pause) && o.longest_pause >= 0, "longest_pause",
               "a duration >= 0 [t_s]", o.longest_pause);
  check_option(std::isfinite(o.stress_ramp) && o.stress_ramp > 0, "stress_ramp",
               "a duration > 0 [t_s]", o.stress_ramp);
  check_option(std::isfinite(o.final_relaxation_ratio) && o.final_relaxation_ratio > 0,
               "final_relaxation_ratio", "a duration > 0 [t_s]", o.final_relaxation_ratio);
  check_option(o.threads >= 1, "threads", ">= 1", o.threads);
  const double ell = parameters.ell;
  const double pc = o.confining_pressure;
  const double ts = parameters.t_s();
  DemParameters prep = parameters;
  prep.alpha1 = std::max(parameters.alpha1, o.preparation_alpha1);
  prep.alpha2 = std::max(parameters.alpha2, o.preparation_alpha2);
  prep.dt_ratio = o.preparation_dt_ratio;
  prep.validate("compacted packing (preparation_alpha1, preparation_alpha2, preparation_dt_ratio)");

  // 1. The Voronoi tiling spread apart from its centre by the factor `spread`; in random
  // order every cell turned by a random angle at which it overlaps none of its neighbours
  // as they are placed now (up to 16 tries; a cell that finds none keeps the tiling's
  // orientation). The spread tiling has no overlap (spreading moves every cell away from
  // each neighbour across their shared edge) and every accepted turn keeps it so.
  const auto cells = periodic_voronoi_cells(o.nx, o.ny, ell, o.seed);
  const std::size_t n = cells.size();
  std::vector<PolygonShape> shapes;
  std::vector<Eigen::Vector2d> x(n);
  shapes.reserve(n);
  const Eigen::Vector2d centre(0.5 * o.nx * ell, 0.5 * o.ny * ell);
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector2d c;
    shapes.push_back(make_polygon_shape(cells[k], &c, "Voronoi cell " + std::to_string(k)));
    x[k] = centre + o.spread * (c - centre);
  }
  std::vector<double> phi(n, 0.0);
  auto placed = [&](std::size_t k, double angle) {
    const Eigen::Rotation2Dd rot(angle);
    std::vector<Eigen::Vector2d> v;
    v.reserve(shapes[k].vertices.size());
    for (const auto& q : shapes[k].vertices) v.push_back(x[k] + rot * q);
    return v;
  };
  // Every cell as placed now (updated when it turns).
  std::vector<std::vector<Eigen::Vector2d>> world(n);
  for (std::size_t k = 0; k < n; ++k) world[k] = placed(k, 0.0);
  Random rng(o.seed ^ 0xc2b2ae3d27d4eb4fULL);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (std::size_t k = n; k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
  int unturned = 0;
  for (const std::size_t k : order) {
    // Cell k belongs to lattice cell (k % nx, k / nx); its neighbours lie within two cells.
    const int kx = static_cast<int>(k) % o.nx, ky = static_cast<int>(k) / o.nx;
    bool turned = false;
    for (int attempt = 0; attempt < 16 && !turned; ++attempt) {
      const double angle = rng.uniform(0.0, 2.0 * kPi);
      const auto vk = placed(k, angle);
      bool free = true;
      for (int my = std::max(0, ky - 2); free && my <= std::min(o.ny - 1, ky + 2); ++my)
        for (int mx = std::max(0, kx - 2); free && mx <= std::min(o.nx - 1, kx + 2); ++mx) {
          const std::size_t m = static_cast<std::size_t>(my * o.nx + mx);
          const double reach = shapes[k].bounding_radius + shapes[m].bounding_radius;
          if (m == k || (x[m] - x[k]).squaredNorm() >= reach * reach) continue;
          const auto& vm = world[m];
          free = !(convex_overlap(vk.data(), static_cast<int>(vk.size()), vm.data(),
                                  static_cast<int>(vm.size()))
                       .area > 0.0);
        }
      if (free) phi[k] = angle, world[k] = vk, turned = true;
    }
    unturned += !turned;
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& cell : world)
    for (const auto& v : cell) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(0.01 * ell);
  CompactedPacking out{Simulation(prep, std::move(shapes), x, phi, lo - margin, hi + margin),
                       unturned, 0, 0.0, {}};
  Simulation& sim = out.simulation;
  sim.set_threads(o.threads);
  sim.set_axis_control(Axis::X, AxisControl::displacement(0.0));
  sim.set_axis_control(Axis::Y, AxisControl::displacement(0.0));
  spdlog::info("compacted packing: {} cells spread by {} ({} not turned), void ratio {:.3f}", n,
               o.spread, out.unturned, sim.void_ratio());

  // 2. Compaction between walls that move only with the frame (displacement control at
  // zero speed): homogeneous compressions
  // (Simulation::compress_affinely) of at most largest_increment, each followed by
  // steps_per_increment steps of dynamics, frictionless by default (the grains slide into
  // place), until the frame's void ratio is the target. An increment moves neighbours
  // towards each other by the increment times their distance (~ell) wherever they are, so
  // nothing has to carry the compaction from the walls inwards: the number of steps does
  // not grow with the size of the packing. The compaction is fast, and leaves the packing
  // jammed by its impacts at many times p_c.
  sim.set_friction(o.compaction_friction);
  for (double nu = sim.void_ratio(); nu > o.target_void_ratio; nu = sim.void_ratio()) {
    // Half the strain that would bring W H to the target, the overlaps as they are.
    const double to_target = 0.5 * (nu - o.target_void_ratio) / (1.0 + nu);
    sim.compress_affinely(std::min(o.largest_increment, to_target + 1e-9));
    sim.advance(o.steps_per_increment);
    ++out.increments;
    if (observer && out.increments % 20 == 0) observer("compaction", sim);
  }
  out.void_ratio_after_compaction = sim.void_ratio();
  spdlog::info("compacted packing: {} increments, void ratio {:.4f}, {} contacts", out.increments,
               out.void_ratio_after_compaction, sim.contact_count());
  // The impacts leave the packing jammed at many times p_c (the walls read 40 kPa at
  // N = 6 400). Frictionless, a packing at this void ratio is only just too dense to rest
  // (under p_c it creeps on towards ~0.17), so between the fixed walls its pressure decays
  // as the grains slide apart. Wait until it has come down to p_c (checked every 5 t_s),
  // in the bulk (the contact pressure) and at the walls: the layer along a flat wall is
  // jammed harder and relaxes last. Released earlier, while the walls still read more than
  // p_c, the whole packing springs apart when the walls go to p_c (tried: released at once,
  // a frame void ratio of 0.30 after relaxation; walls that demand the bulk's pressure
  // while it decays: 0.23-0.25 at N = 100-400). The price: the bulk relaxes first and ends
  // below p_c (10 kPa at N = 6 400, 7 kPa at 25 600), and the walls must compress it again
  // from the outside, which at large sizes takes longer than the relaxation allows.
  const auto check_steps = static_cast<std::int64_t>(std::ceil(5.0 / prep.dt_ratio));
  const double t_pause = sim.time();
  // The bulk's mean compressive stress, from the contacts between grains alone (the wall
  // loads would mix the layer along the walls into it; the walls are judged by their own
  // stresses).
  auto contact_pressure = [&] { return -0.5 * contact_stress(sim).trace(); };
  auto highest_pressure = [&] {
    return std::max({contact_pressure(), sim.wall_stress(Axis::X), sim.wall_stress(Axis::Y)});
  };
  while (highest_pressure() > pc && sim.time() - t_pause < o.longest_pause * ts) {
    sim.advance(check_steps);
    if (observer) observer("pause", sim);
  }
  spdlog::info("compacted packing: contact pressure {:.0f} Pa, walls {:.0f} and {:.0f} Pa after {:.0f} t_s",
               contact_pressure(), sim.wall_stress(Axis::X), sim.wall_stress(Axis::Y),
               (sim.time() - t_pause) / ts);

  // 3. The model's friction, the walls under stress control ramped from what they feel to
  // p_c, and relaxation until the frame has stopped (the criterion's strain rate: rattlers
  // keep the kinetic ratio high long after the contact network has settled); then the
  // model's own control parameters and a short final relaxation by the same criterion.
  sim.set_friction(parameters.mu);
  smooth_stress_ramp(sim, pc, pc, o.stress_ramp * ts, staged(observer, "stress ramp"));
  RelaxationResult r = relax_to_equilibrium(sim, o.relaxation, staged(observer, "relaxation"));
  spdlog::info("compacted packing: relaxed in {:.0f} t_s (converged: {}), void ratio {:.4f}",
               r.duration / ts, r.converged, sim.void_ratio());
  sim.set_control_parameters(parameters.alpha1, parameters.alpha2, parameters.alpha3,
                             parameters.dt_ratio);
  const EquilibriumCriterion final_criterion =
      final_relaxation_criterion(o.relaxation, o.final_relaxation_ratio);
  out.relaxation = relax_to_equilibrium(sim, final_criterion, staged(observer, "final relaxation"));
  spdlog::info("compacted packing: final relaxation {:.0f} t_s (converged: {}), void ratio {:.4f}, "
               "{} contacts",
               out.relaxation.duration / ts, out.relaxation.converged, sim.void_ratio(),
               sim.contact_count());
  return out;
}

double interior_void_ratio(const Simulation& sim, double margin) {
  const double m = margin * sim.parameters().ell;
  const double x0 = sim.wall_position(kLeftWall) + m, x1 = sim.wall_position(kRightWall) - m;
  const double y0 = sim.wall_position(kBottomWall) + m, y1 = sim.wall_position(kTopWall) - m;
  if (!(std::isfinite(margin) && margin >= 0 && x1 > x0 && y1 > y0))
    throw InputError(describe_bad_value("interior void ratio", "margin",
                                        "a width >= 0 [ell] that leaves a window inside the frame",
                                        std::to_string(margin)));
  const Eigen::Vector2d window[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  double solid = 0.0;
  for (int k = 0; k < sim.size(); ++k) {
    const auto v = sim.vertices(k);
    solid += convex_overlap(v.data(), static_cast<int>(v.size()), window, 4).area;
  }
  double overlap = 0.0;
  for (const auto& c : sim.contacts())
    if (c.point.x() > x0 && c.point.x() < x1 && c.point.y() > y0 && c.point.y() < y1)
      overlap += c.area;
  if (!(solid - overlap > 0))
    throw ComputationError("interior void ratio: no solid inside the window of margin " +
                           std::to_string(margin) + " ell");
  return (x1 - x0) * (y1 - y0) / (solid - overlap) - 1.0;
}

Simulation compressed_tiling(const DemParameters& parameters, int nx, int ny,
                             std::uint64_t seed, double compression) {
  if (!(compression >= 0 && compression < 0.1))
    throw InputError(describe_bad_value("compressed_tiling", "compression", "a fraction in [0, 0.1)",
                                        std::to_string(compression)));
  const double ell = parameters.ell;
  const auto cells = periodic_voronoi_cells(nx, ny, ell, seed);
  const Eigen::Vector2d centre(0.5 * nx * ell, 0.5 * ny * ell);
  std::vector<PolygonShape> shapes;
  std::vector<Eigen::Vector2d> x;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    Eigen::Vector2d c;
    shapes.push_back(make_polygon_shape(cells[k], &c, "Voronoi cell " + std::to_string(k)));
    x.push_back(centre + (1.0 - compression) * (c - centre));
  }
  // The unwrapped cells reach up to ~ell beyond the periodic box: put the walls at the
  // hull of the cells (compressed), so that the outer polygons touch them.
  Eigen::Vector2d lo = x[0], hi = x[0];
  for (std::size_t k = 0; k < cells.size(); ++k)
    for (const auto& v : cells[k]) {
      const Eigen::Vector2d p = v - (cells[k][0] - cells[k][0]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  lo = centre + (1.0 - compression) * (lo - centre);
  hi = centre + (1.0 - compression) * (hi - centre);
  return Simulation(parameters, std::move(shapes), x, std::vector<double>(x.size(), 0.0), lo, hi);
}

nlohmann::json SamplePreparationOptions::to_json() const {
  const EquilibriumCriterion& c = relaxation;
  return {{"nx", nx},
          {"ny", ny},
          {"seed", seed},
          {"confining_pressure_Pa", confining_pressure},
          {"cyclic_amplitude", cyclic_amplitude},
          {"cycle_period_ratio", cycle_period_ratio},
          {"target_void_ratio", target_void_ratio},
          {"target_measure", target_measure == VoidRatioMeasure::Interior ? "interior" : "frame"},
          {"interior_margin", interior_margin},
          {"max_cycles", max_cycles},
          {"consolidation_friction", consolidation_friction},
          {"cycle_friction", cycle_friction},
          {"consolidation_pressure_ratio", consolidation_pressure_ratio},
          {"preparation_alpha1", preparation_alpha1},
          {"preparation_alpha2", preparation_alpha2},
          {"preparation_dt_ratio", preparation_dt_ratio},
          {"relaxation",
           {c.kinetic_ratio, c.unbalanced_ratio, c.wall_stress_tolerance, c.check_interval_ratio,
            c.max_time_ratio, c.strain_rate}},
          {"final_relaxation_ratio", final_relaxation_ratio}};
}

PreparedSample prepare_sample(const DemParameters& parameters,
                              const SamplePreparationOptions& o,
                              const PreparationObserver& observer, RunCheckpoint* checkpoint) {
  parameters.validate();
  check_option(o.nx >= 2 && o.nx <= 2000, "nx", "2..2000", o.nx);
  check_option(o.ny >= 2 && o.ny <= 2000, "ny", "2..2000", o.ny);
  check_option(std::isfinite(o.confining_pressure) && o.confining_pressure > 0,
               "confining_pressure", "a finite stress > 0 [Pa]", o.confining_pressure);
  check_option(std::isfinite(o.cyclic_amplitude) && o.cyclic_amplitude >= 0 &&
                   o.cyclic_amplitude < 1,
               "cyclic_amplitude", "q_c/p_c in [0, 1) (the paper: < 0.4)", o.cyclic_amplitude);
  check_option(std::isfinite(o.cycle_period_ratio) && o.cycle_period_ratio >= 10,
               "cycle_period_ratio", "t0/t_s >= 10", o.cycle_period_ratio);
  check_option(std::isfinite(o.target_void_ratio) && o.target_void_ratio > 0 &&
                   o.target_void_ratio < 1,
               "target_void_ratio", "a void ratio in (0, 1)", o.target_void_ratio);
  check_option(o.max_cycles >= 0, "max_cycles", ">= 0", o.max_cycles);
  check_option(std::isfinite(o.consolidation_friction), "consolidation_friction",
               "a friction coefficient >= 0 (or < 0 for the model's mu)", o.consolidation_friction);
  check_option(std::isfinite(o.interior_margin) && o.interior_margin >= 0 &&
                   std::min(o.nx, o.ny) >= 2.0 * o.interior_margin + 2.0,
               "interior_margin", "a width >= 0 [ell] that leaves >= 2 ell of an nx x ny sample",
               o.interior_margin);
  check_option(std::isfinite(o.cycle_friction), "cycle_friction",
               "a friction coefficient >= 0 (or < 0 for the model's mu)", o.cycle_friction);
  check_option(std::isfinite(o.consolidation_pressure_ratio) && o.consolidation_pressure_ratio > 0 &&
                   o.consolidation_pressure_ratio <= 1,
               "consolidation_pressure_ratio", "a fraction of p_c in (0, 1]",
               o.consolidation_pressure_ratio);

  PolygonStatistics stats;
  DemParameters prep = parameters;
  prep.alpha1 = std::max(parameters.alpha1, o.preparation_alpha1);
  prep.alpha2 = std::max(parameters.alpha2, o.preparation_alpha2);
  prep.dt_ratio = o.preparation_dt_ratio;
  prep.validate("sample preparation (preparation_alpha1, preparation_alpha2, preparation_dt_ratio)");
  Simulation sim = loose_assembly(prep, o.nx, o.ny, o.seed, &stats);
  sim.set_threads(o.threads);
  const double ts = parameters.t_s();
  const double pc = o.confining_pressure;

  spdlog::info("sample: {} polygons, {}", sim.size(), parameters.dimensionless_summary(pc));

  // The checkpoint, if there is one: the stage the preparation was in, what it had
  // recorded, and the clock of the relaxation it was saved in (or the cycles done).
  // Stages: 0 consolidation under gravity, 1 relaxation without gravity, 2 densification
  // cycles, 3 final relaxation.
  PreparedSample out{sim, stats, 0.0, 0.0, {}, false, false};
  int resume_stage = -1;  // -1: from the start
  RelaxationClock resume_clock;
  int cycles_done = 0;
  double t_begin = 0.0;
  if (checkpoint) {
    if (const auto saved = checkpoint->resume(sim)) {
      const nlohmann::json& j = *saved;
      resume_stage = j.at("stage");
      if (resume_stage < 0 || resume_stage > 3)
        throw ComputationError(checkpoint->progress_file().string() +
                               ": not a checkpoint of a sample preparation; delete it");
      if (j.contains("clock")) resume_clock = RelaxationClock::from_json(j["clock"]);
      out.void_ratio_after_consolidation = j.at("void_ratio_after_consolidation");
      out.void_ratio_interior_after_consolidation = j.at("void_ratio_interior_after_consolidation");
      for (const auto& h : j.at("history"))
        out.history.push_back({h.at(0), h.at(1), h.at(2), h.at(3)});
      out.target_reached = j.at("target_reached");
      cycles_done = j.at("cycles_done");
      t_begin = j.at("t_begin");
      static const char* const kStages[] = {"consolidation under gravity",
                                            "relaxation without gravity", "densification cycles",
                                            "final relaxation"};
      spdlog::info("sample: resuming in the {} after {} steps ({} cycles done; checkpoint {})",
                   kStages[resume_stage], sim.step_count(), cycles_done,
                   checkpoint->progress_file().filename().string());
    }
  }
  auto progress = [&](int stage, const RelaxationClock* clock) {
    nlohmann::json history = nlohmann::json::array();
    for (const auto& h : out.history)
      history.push_back({h.cycle, h.time, h.void_ratio, h.void_ratio_interior});
    nlohmann::json j = {{"stage", stage},
                        {"void_ratio_after_consolidation", out.void_ratio_after_consolidation},
                        {"void_ratio_interior_after_consolidation",
                         out.void_ratio_interior_after_consolidation},
                        {"history", history},
                        {"target_reached", out.target_reached},
                        {"cycles_done", cycles_done},
                        {"t_begin", t_begin}};
    if (clock) j["clock"] = clock->to_json();
    return j;
  };
  // The relaxation of `stage`, saved at its checks and continued from the checkpoint's clock
  // if the preparation was stopped in it.
  auto relax_stage = [&](int stage, const EquilibriumCriterion& criterion, const char* name) {
    RelaxationResume resume;
    if (resume_stage == stage) resume.from = &resume_clock;
    if (checkpoint)
      resume.at_check = [&, stage](const Simulation& state, const RelaxationClock& clock) {
        checkpoint->maybe_save(state, [&] { return progress(stage, &clock); });
      };
    return relax_to_equilibrium(sim, criterion, staged(observer, name), resume);
  };

  // 3. Consolidation under central gravity and the walls at p_c.
  const double mu = parameters.mu;
  RelaxationResult r;
  if (resume_stage <= 0) {
    if (resume_stage < 0) {
      if (o.consolidation_friction >= 0) sim.set_friction(o.consolidation_friction);
      const double radius = std::sqrt(sim.solid_area() / kPi);
      const double pg = o.consolidation_pressure_ratio * pc;
      sim.set_gravity(2.0 * pg / (parameters.rho * radius * radius));
      sim.set_axis_control(Axis::X, AxisControl::smooth_ramp(0.0, pg, sim.time(), 100 * ts));
      sim.set_axis_control(Axis::Y, AxisControl::smooth_ramp(0.0, pg, sim.time(), 100 * ts));
    }
    r = relax_stage(0, o.relaxation, "consolidation");
    spdlog::info("sample: consolidated under gravity in {:.0f} t_s (converged: {}), void ratio {:.4f}",
                 r.duration / ts, r.converged, sim.void_ratio());
  }
  if (resume_stage <= 1) {
    if (resume_stage < 1) {
      sim.set_gravity(0.0);
      if (o.consolidation_friction >= 0) sim.set_friction(mu);
      smooth_stress_ramp(sim, pc, pc, 200 * ts, staged(observer, "consolidation"));
    }
    r = relax_stage(1, o.relaxation, "consolidation");
    out.void_ratio_after_consolidation = sim.void_ratio();
    out.void_ratio_interior_after_consolidation = interior_void_ratio(sim, o.interior_margin);
    spdlog::info("sample: relaxed without gravity in {:.0f} t_s (converged: {}), void ratio {:.4f}",
                 r.duration / ts, r.converged, out.void_ratio_after_consolidation);
  }

  // 4. Cyclic densification (saved after every cycle).
  const double t0 = o.cycle_period_ratio * ts;
  const bool interior = o.target_measure == VoidRatioMeasure::Interior;
  const char* measure_name = interior ? "interior void ratio" : "void ratio";
  auto target_measure = [&](const Simulation& state) {
    return interior ? interior_void_ratio(state, o.interior_margin) : state.void_ratio();
  };
  if (resume_stage <= 2) {
    bool cycle = resume_stage == 2;  // a checkpoint of stage 2 is one taken between cycles
    if (resume_stage < 2) {
      if (target_measure(sim) <= o.target_void_ratio) {
        out.target_reached = true;
        spdlog::warn("sample: the consolidated {} {:.4f} is already below the target {:.4f}",
                     measure_name, target_measure(sim), o.target_void_ratio);
      } else if (o.max_cycles > 0) {
        if (o.cycle_friction >= 0) sim.set_friction(o.cycle_friction);
        start_cyclic_loading(sim, pc, o.cyclic_amplitude * pc, t0);
        t_begin = sim.time();
        cycle = true;
      }
    }
    if (cycle) {
      for (int c = cycles_done + 1; c <= o.max_cycles; ++c) {
        advance_observed(sim, t_begin + c * t0, staged(observer, "densification"));
        out.history.push_back({c, sim.time(), sim.void_ratio(), interior_void_ratio(sim, o.interior_margin)});
        spdlog::debug("sample: cycle {} void ratio {:.4f}, interior {:.4f}", c, sim.void_ratio(),
                      out.history.back().void_ratio_interior);
        cycles_done = c;
        if (target_measure(sim) <= o.target_void_ratio) {
          out.target_reached = true;
          break;
        }
        if (checkpoint && c < o.max_cycles)
          checkpoint->maybe_save(sim, [&] { return progress(2, nullptr); });
      }
      spdlog::info("sample: {} densification cycles, void ratio {:.4f}, interior {:.4f} (target {:.4f} "
                   "for the {})",
                   out.history.size(), sim.void_ratio(), interior_void_ratio(sim, o.interior_margin),
                   o.target_void_ratio, measure_name);
    }
  }

  // 5. Back to the isotropic stress p_c with the model's own friction and control
  // parameters; relax.
  if (resume_stage < 3) {
    sim.set_friction(mu);
    smooth_stress_ramp(sim, pc, pc, t0, staged(observer, "final relaxation"));
    sim.set_control_parameters(parameters.alpha1, parameters.alpha2, parameters.alpha3,
                               parameters.dt_ratio);
  }
  const EquilibriumCriterion final_criterion =
      final_relaxation_criterion(o.relaxation, o.final_relaxation_ratio);
  r = relax_stage(3, final_criterion, "final relaxation");
  out.final_relaxation_converged = r.converged;
  spdlog::info("sample: final relaxation {:.0f} t_s (converged: {}), void ratio {:.4f}, interior {:.4f}",
               r.duration / ts, r.converged, sim.void_ratio(), interior_void_ratio(sim, o.interior_margin));
  out.simulation = std::move(sim);
  return out;
}

}  // namespace soilprobe::dem

#include "constitutive/point_driver.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "common/biaxial_summary.hpp"
#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/response_schema.hpp"
#include "common/text.hpp"

namespace soilprobe::constitutive {

namespace {

std::string fmt(double v) { return message_number(v); }

bool all_finite(const Vector& v) { return v.allFinite(); }

/// Indices of the components under stress / strain control.
void split(const MixedStep& step, int ntens, std::vector<int>& S, std::vector<int>& E) {
  S.clear();
  E.clear();
  for (int k = 0; k < ntens; ++k) (step.control[k] == Control::stress ? S : E).push_back(k);
}

}  // namespace

MixedStep MixedStep::strain(const Vector& dstrain) {
  MixedStep s;
  s.control.fill(Control::strain);
  s.value = dstrain;
  return s;
}

PointDriver::PointDriver(const Material& material, DriverOptions options)
    : material_(material), options_(options) {
  if (options_.ntens != 4 && options_.ntens != 6)
    throw InputError(describe_bad_value("point driver", "ntens", "4 (plane strain) or 6 (3D)",
                                        std::to_string(options_.ntens)));
}

Vector stress_from_pq(double p_Pa, double q_Pa, int ntens) {
  Vector s = Vector::Zero(ntens);
  s[0] = -(p_Pa - q_Pa);  // lateral, x
  s[1] = -(p_Pa + q_Pa);  // axial, y
  s[2] = -p_Pa;           // out of plane: the isotropic start
  return s;
}

PointState PointDriver::start(const Vector& stress) const {
  const int n = options_.ntens;
  if (stress.size() != n)
    throw InputError("point driver: initial stress has " + std::to_string(stress.size()) +
                     " components, expected NTENS = " + std::to_string(n));
  PointState s;
  s.stress = stress;
  s.strain = Vector::Zero(n);
  material_.initialize_state(s.stress, s.statev);
  // The tangent at rest, from a zero increment (which leaves the state unchanged).
  Vector stress_copy = s.stress;
  StateVector statev_copy = s.statev;
  s.tangent = Matrix::Zero(n, n);
  const UpdateResult r =
      material_.update(Vector::Zero(n), 0.0, stress_copy, statev_copy, s.tangent);
  if (!r.ok || !s.tangent.allFinite())
    throw ComputationError("point driver: " + material_.name() +
                           " rejects the initial state: " + r.message);
  return s;
}

MixedStep PointDriver::in_plane_stress_step(double p_Pa, double q_Pa) const {
  MixedStep s;
  s.control.fill(Control::strain);
  s.value = Vector::Zero(options_.ntens);
  s.control[0] = s.control[1] = Control::stress;
  s.value[0] = -(p_Pa - q_Pa);
  s.value[1] = -(p_Pa + q_Pa);
  return s;
}

MixedStep PointDriver::biaxial_step(double daxial_strain, double sigma_l_Pa) const {
  MixedStep s;
  s.control.fill(Control::strain);
  s.value = Vector::Zero(options_.ntens);
  s.control[0] = Control::stress;
  s.value[0] = -sigma_l_Pa;
  s.value[1] = -daxial_strain;  // axial strain is compression-positive, eps_22 tension-positive
  return s;
}

StepReport PointDriver::step(PointState& state, const MixedStep& step,
                             const std::string& where) const {
  const int n = options_.ntens;
  if (step.value.size() != n || state.stress.size() != n)
    throw InputError(where + ": step of " + std::to_string(step.value.size()) +
                     " components on a point of NTENS = " + std::to_string(n));
  if (!all_finite(step.value)) throw InputError(where + ": the step's targets are not finite");

  std::vector<int> S, E;
  split(step, n, S, E);
  const int ns = static_cast<int>(S.size());
  const Vector stress0 = state.stress;  // interpolation base of the stress targets

  PointState cur = state;  // committed only when the whole step succeeded
  StepReport report;
  double done = 0.0;       // fraction of the step done
  double h = 1.0;          // current substep size
  int successes_since_cut = 0;
  std::string last_message;

  while (done < 1.0) {
    h = std::min(h, 1.0 - done);
    if (1.0 - done - h < 1e-12) h = 1.0 - done;  // do not leave a sliver
    const double b = done + h;
    if (report.substeps + report.cutbacks >= options_.max_substeps ||
        report.cutbacks >= options_.max_cutbacks) {
      throw ComputationError(where + ": " + material_.name() + " gave up after " +
                             std::to_string(report.substeps) + " substeps and " +
                             std::to_string(report.cutbacks) + " cutbacks and reached only " + fmt(done) +
                             " of the step (a stress target the law cannot reach, e.g. beyond "
                             "its failure surface?): " + last_message);
    }
    if (h < options_.min_substep) {
      throw ComputationError(where + ": " + material_.name() +
                             " did not converge down to a substep of " + fmt(h) +
                             " of the step (at fraction " + fmt(done) + "): " + last_message);
    }
    // Targets of this substep.
    Vector target(ns > 0 ? ns : 0);
    for (int i = 0; i < ns; ++i) target[i] = stress0[S[i]] + b * (step.value[S[i]] - stress0[S[i]]);
    Vector deps = Vector::Zero(n);
    for (int k : E) deps[k] = h * step.value[k];
    const double dtime = h * options_.dtime;

    // First guess of the stress-controlled strains from the last tangent:
    // D_SS x = (target - sigma_S) - D_SE deps_E.
    if (ns > 0) {
      Matrix Dss(ns, ns);
      Vector rhs(ns);
      for (int i = 0; i < ns; ++i) {
        rhs[i] = target[i] - cur.stress[S[i]];
        for (int k : E) rhs[i] -= cur.tangent(S[i], k) * deps[k];
        for (int j = 0; j < ns; ++j) Dss(i, j) = cur.tangent(S[i], S[j]);
      }
      Eigen::FullPivLU<Matrix> lu(Dss);
      if (lu.isInvertible()) {
        const Vector x = lu.solve(rhs);
        if (x.allFinite())
          for (int i = 0; i < ns; ++i) deps[S[i]] = x[i];
      }
    }

    // Evaluates the law at `d`; fills trial and the residual norm.
    PointState trial;
    UpdateResult upd;
    Vector residual(ns);
    auto evaluate = [&](const Vector& d, PointState& t, UpdateResult& u, Vector& r) -> bool {
      t = cur;
      u = material_.update(d, dtime, t.stress, t.statev, t.tangent);
      ++report.newton_iterations;
      if (!u.ok || u.pnewdt < 1.0 || !t.stress.allFinite() || !t.tangent.allFinite()) {
        last_message = u.message.empty() ? std::string("the law asked for a smaller step")
                                         : u.message;
        if (!u.ok && u.pnewdt >= 1.0) u.pnewdt = 0.5;
        if (u.ok && !(t.stress.allFinite() && t.tangent.allFinite())) {
          last_message = "the law returned a non-finite stress or tangent";
          u.pnewdt = 0.5;
        }
        return false;
      }
      for (int i = 0; i < ns; ++i) r[i] = t.stress[S[i]] - target[i];
      return true;
    };
    auto rnorm = [&](const Vector& r) { return ns > 0 ? r.cwiseAbs().maxCoeff() : 0.0; };
    auto tolerance = [&](const PointState& t) {
      double scale = t.stress.cwiseAbs().maxCoeff();
      if (ns > 0) scale = std::max(scale, target.cwiseAbs().maxCoeff());
      return options_.stress_tolerance_abs_Pa + options_.stress_tolerance_rel * scale;
    };

    std::vector<double> residuals;
    bool converged = false;
    double cut_to = 0.5;
    if (evaluate(deps, trial, upd, residual)) {
      double norm = rnorm(residual);
      residuals.push_back(norm);
      for (int it = 0;; ++it) {
        if (norm <= tolerance(trial)) {
          converged = true;
          break;
        }
        if (it >= options_.max_newton_iterations) {
          last_message = "Newton did not converge in " +
                         std::to_string(options_.max_newton_iterations) +
                         " iterations (|r| = " + fmt(norm) + " Pa)";
          break;
        }
        Matrix J(ns, ns);
        for (int i = 0; i < ns; ++i)
          for (int j = 0; j < ns; ++j) J(i, j) = trial.tangent(S[i], S[j]);
        Eigen::FullPivLU<Matrix> lu(J);
        if (!lu.isInvertible()) {
          last_message = "the tangent of the stress-controlled components is singular";
          break;
        }
        const Vector dx = -lu.solve(residual);
        // Backtracking line search on |r|_inf (Armijo-like sufficient decrease).
        double lambda = 1.0;
        bool accepted = false;
        PointState t2;
        UpdateResult u2;
        Vector r2(ns);
        for (int ls = 0; ls <= options_.max_line_search; ++ls, lambda *= 0.5) {
          Vector d2 = deps;
          for (int i = 0; i < ns; ++i) d2[S[i]] += lambda * dx[i];
          if (evaluate(d2, t2, u2, r2) && rnorm(r2) < (1.0 - 1e-4 * lambda) * norm) {
            deps = d2;
            accepted = true;
            break;
          }
        }
        if (!accepted) {
          if (last_message.empty()) last_message = "the line search found no decrease";
          last_message = "line search failed: " + last_message;
          break;
        }
        trial = t2;
        upd = u2;
        residual = r2;
        norm = rnorm(residual);
        residuals.push_back(norm);
      }
    } else {
      cut_to = std::clamp(upd.pnewdt, 0.1, 0.5);
    }

    if (!converged) {
      ++report.cutbacks;
      h *= cut_to;
      successes_since_cut = 0;
      continue;
    }
    // Accept the substep.
    trial.strain = cur.strain + deps;
    cur = trial;
    done = b;
    ++report.substeps;
    report.residuals = std::move(residuals);
    if (++successes_since_cut >= 2) h = std::min(1.0, h * 1.5);
  }
  state = cur;
  return report;
}

// ---------------------------------------------------------------------------------------
// Programs
// ---------------------------------------------------------------------------------------

double point_void_ratio(const Material& m, const PointState& s, double e0) {
  const auto names = m.state_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if ((names[i] == "void_ratio" || names[i] == "e") &&
        static_cast<Eigen::Index>(i) < s.statev.size())
      return s.statev[static_cast<Eigen::Index>(i)];
  const double eps_vol = -(s.strain[0] + s.strain[1] + s.strain[2]);
  return e0 - (1.0 + e0) * eps_vol;
}

namespace {

struct InPlane {
  double p, q, e, gamma, axial, lateral, sigma_a, sigma_l;
};

InPlane in_plane(const PointState& s) {
  InPlane r;
  r.sigma_l = -s.stress[0];
  r.sigma_a = -s.stress[1];
  r.p = 0.5 * (r.sigma_a + r.sigma_l);
  r.q = 0.5 * (r.sigma_a - r.sigma_l);
  // "+ 0.0" turns -0 into +0, so that a zero strain is written as 0, not -0.
  r.lateral = -s.strain[0] + 0.0;
  r.axial = -s.strain[1] + 0.0;
  r.e = r.axial + r.lateral;
  r.gamma = r.axial - r.lateral;
  return r;
}

/// From the isotropic state at p = p_l (= sigma_l), at constant lateral stress up to
/// (p, q) in `increments` stress-controlled steps. q = 0 leaves the isotropic state.
PointState approach(const PointDriver& d, const loading::StressPoint& to, int increments,
                    const std::string& where) {
  const double sl = to.p_Pa - to.q_Pa;
  PointState s = d.start(stress_from_pq(sl, 0.0, d.ntens()));
  if (to.q_Pa != 0.0) {
    for (int i = 1; i <= increments; ++i) {
      const double q = to.q_Pa * i / increments;
      d.step(s, d.in_plane_stress_step(sl + q, q), where + ", approach " + std::to_string(i));
    }
  }
  return s;
}

/// Drives a straight in-plane stress path from the current state to (p, q) in `n` steps,
/// calling `row` after each.
template <class Row>
void stress_path(const PointDriver& d, PointState& s, double p1, double q1, int n,
                 const std::string& where, Row row) {
  const InPlane a = in_plane(s);
  for (int i = 1; i <= n; ++i) {
    const double f = static_cast<double>(i) / n;
    d.step(s, d.in_plane_stress_step(a.p + f * (p1 - a.p), a.q + f * (q1 - a.q)),
           where + " step " + std::to_string(i) + "/" + std::to_string(n));
    row(s);
  }
}

}  // namespace

CsvTable drive_biaxial(const Material& m, const loading::BiaxialCompression& prog,
                       const ProgramOptions& opt) {
  prog.validate("drive biaxial");
  const PointDriver d(m, opt.driver);
  CsvTable table = schema::biaxial_table();
  PointState s = d.start(stress_from_pq(prog.lateral_Pa, 0.0, d.ntens()));
  auto add = [&](const PointState& st) {
    const InPlane r = in_plane(st);
    schema::BiaxialRow row;
    row.axial_strain = r.axial;
    row.lateral_strain = r.lateral;
    row.sigma_a_Pa = r.sigma_a;
    row.sigma_l_Pa = r.sigma_l;
    row.void_ratio = point_void_ratio(m, st, opt.initial_void_ratio);
    table.add_row(row.values());
  };
  add(s);
  const double da = prog.axial_strain / prog.increments;
  for (int i = 1; i <= prog.increments; ++i) {
    d.step(s, d.biaxial_step(da, prog.lateral_Pa),
           "drive biaxial (" + m.name() + "), row " + std::to_string(i) + " at axial strain " +
               fmt(i * da));
    add(s);
    if (opt.progress) opt.progress(i, prog.increments);
  }
  return table;
}

CsvTable drive_envelope(const Material& m, const loading::ProbeEnvelope& prog,
                        const ProgramOptions& opt) {
  prog.validate("drive probe");
  const PointDriver d(m, opt.driver);
  const std::string where = "drive probe (" + m.name() + ")";
  const PointState base = approach(d, prog.at, opt.approach_increments, where);
  const InPlane b = in_plane(base);
  CsvTable table = schema::envelope_table();
  for (int k = 0; k < prog.directions; ++k) {
    const loading::StressProbe probe = prog.probe(k);
    PointState s = base;  // every probe from the same state: a copy, as the DEM clones
    const double dp = probe.dp_Pa(), dq = probe.dq_Pa();
    stress_path(d, s, b.p + dp, b.q + dq, probe.increments,
                where + ", theta " + fmt(rad_to_deg(probe.theta_rad)) + " deg", [](auto&) {});
    const InPlane r = in_plane(s);
    table.add_row(schema::EnvelopeRow{rad_to_deg(probe.theta_rad), r.p - b.p, r.q - b.q,
                                      r.e - b.e, r.gamma - b.gamma}
                      .values());
    if (opt.progress) opt.progress(k + 1, prog.directions);
  }
  return table;
}

StairsResult drive_stairs(const Material& m, const loading::StairPath& prog,
                          const ProgramOptions& opt) {
  prog.validate("drive stairs");
  const PointDriver d(m, opt.driver);
  const std::string where = "drive stairs (" + m.name() + ")";
  const PointState base = approach(d, prog.from, opt.approach_increments, where);
  const InPlane b = in_plane(base);
  StairsResult res{schema::stairs_table(), schema::stair_path_table(), 0, 0};

  // Proportional reference gamma0(e).
  std::vector<double> e0{0.0}, g0{0.0};
  {
    PointState s = base;
    res.paths.add_row(schema::StairPathRow{0, b.p, b.q, 0, 0}.values());
    stress_path(d, s, b.p + prog.extent_Pa, b.q + prog.extent_Pa, prog.reference_increments,
                where + ", proportional reference", [&](const PointState& st) {
                  const InPlane r = in_plane(st);
                  e0.push_back(r.e - b.e);
                  g0.push_back(r.gamma - b.gamma);
                  res.paths.add_row(
                      schema::StairPathRow{0, r.p, r.q, r.e - b.e, r.gamma - b.gamma}.values());
                });
  }
  // gamma0 at e by linear interpolation along the reference; the reference e must be
  // monotonic for gamma0(e) to be a function.
  const bool increasing = e0.back() > e0.front();
  for (std::size_t i = 1; i < e0.size(); ++i)
    if ((e0[i] - e0[i - 1]) * (increasing ? 1 : -1) <= 0)
      throw ComputationError(where + ": the volumetric strain e of the proportional path is not "
                             "monotonic (row " + std::to_string(i) +
                             "), so gamma0(e) is not a function; Delta_eps is undefined");
  auto gamma0 = [&](double e, bool& inside) {
    const double lo = std::min(e0.front(), e0.back()), hi = std::max(e0.front(), e0.back());
    inside = e >= lo && e <= hi;
    if (!inside) return 0.0;
    std::size_t j = 1;
    while (j + 1 < e0.size() && (increasing ? e0[j] < e : e0[j] > e)) ++j;
    const double t = (e - e0[j - 1]) / (e0[j] - e0[j - 1]);
    return g0[j - 1] + t * (g0[j] - g0[j - 1]);
  };

  std::vector<double> xs, ys;
  int done = 0;
  for (const double requested : prog.steps_Pa) {
    const int stairs = prog.stairs(requested);
    // The step actually taken divides the extent exactly (the requested one rounded so);
    // it is what the tables report.
    const double ds = prog.extent_Pa / stairs;
    PointState s = base;
    double delta = 0.0;
    res.paths.add_row(schema::StairPathRow{ds, b.p, b.q, 0, 0}.values());
    auto row = [&](const PointState& st) {
      const InPlane r = in_plane(st);
      bool inside = false;
      const double g = gamma0(r.e - b.e, inside);
      if (inside) delta = std::max(delta, std::abs(r.gamma - b.gamma - g));
      res.paths.add_row(
          schema::StairPathRow{ds, r.p, r.q, r.e - b.e, r.gamma - b.gamma}.values());
    };
    for (int k = 1; k <= stairs; ++k) {
      const std::string w = where + ", step " + fmt(ds) + " Pa, stair " + std::to_string(k);
      // isotropic part dp = ds, then pure shear dq = ds
      stress_path(d, s, b.p + k * ds, b.q + (k - 1) * ds, prog.increments_per_step,
                  w + " (isotropic)", row);
      stress_path(d, s, b.p + k * ds, b.q + k * ds, prog.increments_per_step, w + " (shear)",
                  row);
    }
    res.stairs.add_row(
        schema::StairsRow{ds, ds / prog.from.p_Pa, static_cast<double>(stairs), delta}.values());
    xs.push_back(ds);
    ys.push_back(delta);
    if (opt.progress) opt.progress(++done, static_cast<double>(prog.steps_Pa.size()));
  }
  // Least-squares line through (step, Delta_eps) of the smaller half of the step sizes
  // (at least two): its value at step 0 is the paper's extrapolation (3e-7 for the DEM).
  // Only the small steps: Delta_eps is linear in the step only asymptotically, and the large
  // steps would dominate a fit over all of them.
  std::vector<std::size_t> order(xs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return xs[a] < xs[c]; });
  const std::size_t nfit = std::min(order.size(), std::max<std::size_t>(2, (order.size() + 1) / 2));
  if (nfit >= 2) {
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < nfit; ++k) {
      mx += xs[order[k]];
      my += ys[order[k]];
    }
    mx /= static_cast<double>(nfit);
    my /= static_cast<double>(nfit);
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < nfit; ++k) {
      sxy += (xs[order[k]] - mx) * (ys[order[k]] - my);
      sxx += (xs[order[k]] - mx) * (xs[order[k]] - mx);
    }
    res.delta_eps_slope_per_Pa = sxx > 0 ? sxy / sxx : 0.0;
    res.delta_eps_intercept = my - res.delta_eps_slope_per_Pa * mx;
  } else {
    res.delta_eps_intercept = ys.front();
  }
  return res;
}

YieldResult drive_yield(const Material& m, const loading::YieldProbing& prog,
                        const ProgramOptions& opt) {
  prog.validate("drive yield");
  const PointDriver d(m, opt.driver);
  const std::string where = "drive yield (" + m.name() + ")";
  PointState s = approach(d, prog.yield_point, opt.approach_increments, where);
  const loading::StressPoint u = prog.unloaded_point();
  stress_path(d, s, u.p_Pa, u.q_Pa, opt.approach_increments, where + ", unloading",
              [](auto&) {});
  const PointState base = s;
  const InPlane b = in_plane(base);
  YieldResult res{schema::yield_table(), schema::yield_point_table()};
  const auto dirs = prog.directions();
  int done = 0;
  for (double th : dirs) {
    PointState t = base;
    const double tdeg = rad_to_deg(th);
    std::vector<schema::YieldRow> curve{schema::YieldRow{tdeg, 0, b.p, b.q, 0, 0}};
    const double p1 = b.p + prog.reload_length_Pa * std::cos(th);
    const double q1 = b.q + prog.reload_length_Pa * std::sin(th);
    try {
      stress_path(d, t, p1, q1, prog.increments, where + ", reload theta " + fmt(tdeg) + " deg",
                  [&](const PointState& st) {
                    const InPlane r = in_plane(st);
                    curve.push_back(schema::YieldRow{tdeg, std::hypot(r.p - b.p, r.q - b.q),
                                                     r.p, r.q, r.e - b.e, r.gamma - b.gamma});
                  });
    } catch (const ComputationError& e) {
      // A reload beyond what the law can carry (its failure surface) ends the curve there:
      // that is a result of the probing, not a failure of the program.
      spdlog::warn("{}", e.what());
    }
    for (const auto& row : curve) res.curves.add_row(row.values());
    const YieldPointEstimate y = detect_yield_point(curve, prog.yield_compliance_ratio);
    res.points.add_row(
        schema::YieldPointRow{tdeg, y.reload_Pa, y.p_Pa, y.q_Pa, y.found ? 1.0 : 0.0,
                              curve.back().reload_Pa}
            .values());
    if (opt.progress) opt.progress(++done, static_cast<double>(dirs.size()));
  }
  return res;
}

}  // namespace soilprobe::constitutive

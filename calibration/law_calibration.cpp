// Law calibration through the point driver: NLopt CRS2 start, Ceres refinement with
// numeric derivatives, two-stage group weighting, covariance in internal coordinates.
#include "calibration/law_calibration.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/response_schema.hpp"

namespace soilprobe::calibration {

namespace {

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / v.size());
}

// Linear interpolation of y(x) at xq; x ascending. Clamped at the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), xq);
  const std::size_t j = static_cast<std::size_t>(it - x.begin());
  const double t = (xq - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + t * (y[j] - y[j - 1]);
}

// The probe program that reproduces a measured envelope's directions and amplitude.
loading::ProbeEnvelope program_of(const EnvelopeData& d, const LawCalibrationOptions& o) {
  const auto& pts = d.measured.points;
  if (pts.size() < 3)
    throw InputError(d.source + ": " + std::to_string(pts.size()) +
                     " probe directions; expected at least 3 for a law fit");
  if (!(d.at.p_Pa > 0.0))
    throw InputError(d.source + ": the probe state needs p > 0, got p = " + std::to_string(d.at.p_Pa) + " Pa");
  loading::ProbeEnvelope prog;
  prog.at = d.at;
  prog.directions = static_cast<int>(pts.size());
  prog.theta0_rad = pts.front().theta_rad;
  std::vector<double> amp;
  for (const auto& pt : pts) amp.push_back(pt.dsigma.norm());
  std::nth_element(amp.begin(), amp.begin() + amp.size() / 2, amp.end());
  prog.amplitude = amp[amp.size() / 2] / d.at.p_Pa;
  prog.increments = o.probe_increments;
  const auto th = prog.thetas();
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (std::abs(std::remainder(th[k] - pts[k].theta_rad, 2.0 * kPi)) > 1e-3)
      throw InputError(d.source + ": probe " + std::to_string(k) + " at theta = " +
                       std::to_string(rad_to_deg(pts[k].theta_rad)) +
                       " deg; expected equally spaced directions theta0 + 360 k / N deg in file order");
  return prog;
}

// An internal coordinate of one fitted PROPS entry (see the header): log for positive
// wide-range parameters, log(-v) for negative wide-range ones, the logit for bounded ones
// of a moderate range, and a scaled linear coordinate (bounds enforced by Ceres) for
// sign-indefinite wide ranges, where neither transformation fits.
struct Coord {
  enum Kind { log, neglog, logit, linear };
  std::size_t index;  // into PROPS
  Kind kind;
  double lo, hi;
  double scale = 1.0;  // linear only
  double to_internal(double v) const {
    switch (kind) {
      case log: return std::log(v);
      case neglog: return std::log(-v);
      case logit: return std::log((v - lo) / (hi - v));
      default: return v / scale;
    }
  }
  double from_internal(double u) const {
    switch (kind) {
      case log: return std::exp(u);
      case neglog: return -std::exp(u);
      case logit: return lo + (hi - lo) / (1.0 + std::exp(-u));
      default: return u * scale;
    }
  }
  /// The global-search interval of the internal coordinate around the start u0: a factor
  /// 10 either way for log coordinates, +-2.3 in the logit, +-3 |start| for linear ones.
  void box(double u0, double& a, double& b) const {
    const double w = kind == linear ? 3.0 : std::log(10.0);
    a = u0 - w;
    b = u0 + w;
    if (kind == log) {
      if (lo > 0.0) a = std::max(a, std::log(lo));
      b = std::min(b, std::log(hi));
    } else if (kind == neglog) {
      if (hi < 0.0) a = std::max(a, std::log(-hi));
      b = std::min(b, std::log(-lo));
    } else if (kind == linear) {
      a = std::max(a, lo / scale);
      b = std::min(b, hi / scale);
    }
  }
};

// A material that refuses every update once a wall-clock deadline has passed: ok = false
// makes the driver cut its substeps until it gives up with a ComputationError, which the
// evaluation reports as an infeasible trial. Everything else is forwarded.
class BudgetedMaterial final : public constitutive::Material {
 public:
  BudgetedMaterial(const constitutive::Material& m, std::chrono::steady_clock::time_point start,
                   double budget_s)
      : m_(m), deadline_(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                     std::chrono::duration<double>(budget_s))) {}
  std::string name() const override { return m_.name(); }
  std::vector<constitutive::ParameterSpec> parameter_specs() const override { return m_.parameter_specs(); }
  std::vector<double> props() const override { return m_.props(); }
  std::vector<std::string> state_names() const override { return m_.state_names(); }
  void initialize_state(const constitutive::Vector& stress, constitutive::StateVector& statev) const override {
    m_.initialize_state(stress, statev);
  }
  constitutive::UpdateResult update(const constitutive::Vector& dstrain, double dtime,
                                    constitutive::Vector& stress, constitutive::StateVector& statev,
                                    constitutive::Matrix& ddsdde) const override {
    if (std::chrono::steady_clock::now() > deadline_) return {false, 0.1, "evaluation over its time budget"};
    return m_.update(dstrain, dtime, stress, statev, ddsdde);
  }
  std::unique_ptr<constitutive::Material> clone() const override {
    return std::make_unique<BudgetedMaterial>(*this);
  }

 private:
  const constitutive::Material& m_;
  std::chrono::steady_clock::time_point deadline_;
};

class LawProblem {
 public:
  LawProblem(const constitutive::MaterialInfo& info, const LawCalibrationData& data,
             const LawCalibrationOptions& o)
      : info_(info), data_(data), o_(o) {
    if (data.envelopes.empty() && data.biaxial.empty())
      throw InputError("calibrate " + info.name + ": no data (expected envelopes and/or biaxial curves)");
    start_ = o.start.empty() ? std::vector<double>() : o.start;
    if (start_.empty())
      for (const auto& s : info.parameters) start_.push_back(s.default_value);
    if (start_.size() != info.parameters.size())
      throw InputError("calibrate " + info.name + ": start has " + std::to_string(start_.size()) +
                       " PROPS; expected " + std::to_string(info.parameters.size()));
    std::vector<std::string> names = o.fit;
    if (names.empty())
      for (const auto& s : info.parameters) names.push_back(s.name);
    for (const auto& n : names) {
      std::size_t i = 0;
      while (i < info.parameters.size() && info.parameters[i].name != n) ++i;
      if (i == info.parameters.size()) {
        std::string known;
        for (const auto& s : info.parameters) known += (known.empty() ? "" : ", ") + s.name;
        throw InputError(describe_bad_value("calibrate " + info.name, n,
                                            "a parameter of the law (" + known + ")", "an unknown name"));
      }
      const auto& s = info.parameters[i];
      Coord c{i, Coord::logit, s.min, s.max};
      double v = start_[i];
      const double wide = 1e3 * std::max(std::abs(v), 1e-300);
      if (s.min >= 0.0 && s.max > wide) {
        c.kind = Coord::log;
      } else if (s.max <= 0.0 && -s.min > wide) {
        c.kind = Coord::neglog;
      } else if (s.max - s.min > wide) {
        c.kind = Coord::linear;
        c.scale = std::abs(v) > 0.0 ? std::abs(v) : 1.0;
      }
      if ((c.kind == Coord::log && !(v > 0.0)) || (c.kind == Coord::neglog && !(v < 0.0)))
        throw InputError(describe_bad_value("calibrate " + info.name, n,
                                            std::string("a start value of the sign of its range ") +
                                                "(fitted in log space)", std::to_string(v)));
      if (c.kind == Coord::logit) {
        const double eps = 1e-4 * (s.max - s.min);
        v = std::clamp(v, s.min + eps, s.max - eps);
        start_[i] = v;
      }
      coords_.push_back(c);
    }
    for (const auto& e : data.envelopes) programs_.push_back(program_of(e, o));
    build_groups();
  }

  int k() const { return static_cast<int>(coords_.size()); }
  std::size_t n() const { return measured_.size(); }
  const std::vector<ResidualGroup>& groups() const { return groups_; }
  std::vector<ResidualGroup>& groups() { return groups_; }
  const std::vector<double>& measured() const { return measured_; }
  const std::vector<double>& xs() const { return xs_; }
  const std::vector<int>& group_of() const { return group_of_; }
  int evaluations() const { return evaluations_.load(); }

  std::vector<double> internal_start() const {
    std::vector<double> u;
    for (const auto& c : coords_) u.push_back(c.to_internal(start_[c.index]));
    return u;
  }
  std::vector<double> props_of(const double* u) const {
    std::vector<double> p = start_;
    for (std::size_t j = 0; j < coords_.size(); ++j) p[coords_[j].index] = coords_[j].from_internal(u[j]);
    return p;
  }
  void global_box(std::vector<double>& lo, std::vector<double>& hi) const {
    const auto u0 = internal_start();
    for (std::size_t j = 0; j < coords_.size(); ++j) {
      double a, b;
      coords_[j].box(u0[j], a, b);
      lo.push_back(std::min(a, u0[j]));
      hi.push_back(std::max(b, u0[j]));
    }
  }
  /// Ceres bounds of the linear coordinates (the others are unbounded by construction).
  void set_bounds(ceres::Problem& problem, double* u) const {
    for (std::size_t j = 0; j < coords_.size(); ++j)
      if (coords_[j].kind == Coord::linear) {
        problem.SetParameterLowerBound(u, static_cast<int>(j), coords_[j].lo / coords_[j].scale);
        problem.SetParameterUpperBound(u, static_cast<int>(j), coords_[j].hi / coords_[j].scale);
      }
  }

  /// The driven values aligned with measured(); false if the law or driver rejects props.
  bool model_values(const std::vector<double>& props, std::vector<double>& out) const {
    ++evaluations_;
    if (o_.progress) o_.progress(evaluations_.load());
    out.clear();
    try {
      const auto mat = info_.make(props);
      constitutive::ProgramOptions po;
      po.initial_void_ratio = o_.initial_void_ratio;
      po.approach_increments = o_.approach_increments;
      std::unique_ptr<constitutive::Material> budgeted;
      const constitutive::Material* law = mat.get();
      if (budget_s_ > 0.0) {
        // A trial far outside the sensible range (a hypoplastic law near its limit, ep2z
        // near h = 0) can need thousands of substeps per increment; the global search gives
        // up on it as on an infeasible point once the evaluation exceeds its budget.
        budgeted = std::make_unique<BudgetedMaterial>(*mat, std::chrono::steady_clock::now(), budget_s_);
        law = budgeted.get();
      }
      for (const auto& prog : programs_) {
        const CsvTable t = constitutive::drive_envelope(*law, prog, po);
        const auto de = t.column(schema::col::de), dg = t.column(schema::col::dgamma);
        for (std::size_t i = 0; i < de.size(); ++i) {
          out.push_back(de[i]);
          out.push_back(dg[i]);
        }
      }
      for (const auto& b : data_.biaxial) {
        loading::BiaxialCompression prog;
        prog.lateral_Pa = b.lateral_Pa;
        prog.axial_strain = *std::max_element(b.axial_strain.begin(), b.axial_strain.end());
        prog.increments = o_.biaxial_increments;
        const CsvTable t = constitutive::drive_biaxial(*law, prog, po);
        const auto ax = t.column(schema::col::axial_strain), q = t.column(schema::col::q),
                   e = t.column(schema::col::e);
        for (double a : b.axial_strain) out.push_back(interpolate(ax, q, a));
        for (double a : b.axial_strain) out.push_back(interpolate(ax, e, a));
      }
    } catch (const std::exception&) {
      return false;  // InputError (PROPS) or ComputationError (driver): infeasible trial
    }
    for (double v : out)
      if (!std::isfinite(v)) return false;
    return out.size() == measured_.size();
  }

  bool residuals(const double* u, double* r) const {
    std::vector<double> m;
    if (!model_values(props_of(u), m)) return false;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const auto& g = groups_[group_of_[i]];
      r[i] = (m[i] - measured_[i]) / (g.data_scale / g.weight);
    }
    return true;
  }
  double cost(const double* u) const {
    std::vector<double> r(n());
    if (!residuals(u, r.data())) return 1e30;
    double s = 0.0;
    for (double x : r) s += x * x;
    return s;
  }

 private:
  void add_group(const std::string& kind, const std::string& source, const std::vector<double>& values,
                 const std::vector<double>& x) {
    ResidualGroup g;
    g.kind = kind;
    g.source = source;
    g.first = measured_.size();
    g.count = values.size();
    g.data_scale = std::max(rms(values), 1e-300);
    const int gi = static_cast<int>(groups_.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      measured_.push_back(values[i]);
      xs_.push_back(x[i]);
      group_of_.push_back(gi);
    }
    groups_.push_back(g);
  }
  void build_groups() {
    for (const auto& e : data_.envelopes) {
      std::vector<double> v, x;
      for (const auto& pt : e.measured.points) {
        v.push_back(pt.deps[0]);
        v.push_back(pt.deps[1]);
        x.push_back(rad_to_deg(pt.theta_rad));
        x.push_back(rad_to_deg(pt.theta_rad));
      }
      add_group("envelope", e.source, v, x);
    }
    for (const auto& b : data_.biaxial) {
      if (b.axial_strain.empty() || b.axial_strain.size() != b.q_Pa.size() ||
          b.axial_strain.size() != b.e.size())
        throw InputError(b.source + ": biaxial curve needs equal numbers of axial_strain, q, e values");
      if (!(b.lateral_Pa > 0.0))
        throw InputError(b.source + ": biaxial curve needs a lateral stress > 0");
      add_group("biaxial_q", b.source, b.q_Pa, b.axial_strain);
      add_group("biaxial_e", b.source, b.e, b.axial_strain);
    }
  }

  const constitutive::MaterialInfo& info_;
  const LawCalibrationData& data_;
  const LawCalibrationOptions& o_;
  std::vector<double> start_;
  std::vector<Coord> coords_;
  std::vector<loading::ProbeEnvelope> programs_;
  std::vector<ResidualGroup> groups_;
  std::vector<double> measured_, xs_;
  std::vector<int> group_of_;
  mutable std::atomic<int> evaluations_{0};

 public:
  /// Wall-clock budget of one evaluation [s] (0: none); used in the global stage only.
  void set_budget(double seconds) const { budget_s_ = seconds; }

 private:
  mutable double budget_s_ = 0.0;
};

struct LawCost {
  const LawProblem* problem;
  bool operator()(double const* const* params, double* residuals) const {
    return problem->residuals(params[0], residuals);
  }
};

double nlopt_cost(const std::vector<double>& x, std::vector<double>&, void* data) {
  return static_cast<const LawProblem*>(data)->cost(x.data());
}

void ceres_solve(const LawProblem& lp, std::vector<double>& u, int max_iterations,
                 const std::string& model, ceres::Problem& problem) {
  auto* cf = new ceres::DynamicNumericDiffCostFunction<LawCost, ceres::CENTRAL>(new LawCost{&lp});
  cf->AddParameterBlock(lp.k());
  cf->SetNumResiduals(static_cast<int>(lp.n()));
  problem.AddResidualBlock(cf, nullptr, u.data());
  lp.set_bounds(problem, u.data());
  solve_least_squares(problem, max_iterations, model);
}

}  // namespace

EnvelopeData envelope_template(const loading::ProbeEnvelope& program, const std::string& source) {
  EnvelopeData d;
  d.at = program.at;
  d.source = source;
  for (int k = 0; k < program.directions; ++k) {
    const auto pr = program.probe(k);
    EnvelopePoint pt;
    pt.theta_rad = pr.theta_rad;
    pt.dsigma = {pr.dp_Pa(), pr.dq_Pa()};
    d.measured.points.push_back(pt);
  }
  d.measured.p_Pa = program.at.p_Pa;
  d.measured.q_Pa = program.at.q_Pa;
  return d;
}

BiaxialData biaxial_template(double lateral_Pa, double axial_strain, std::size_t points,
                             const std::string& source) {
  BiaxialData b;
  b.lateral_Pa = lateral_Pa;
  b.source = source;
  for (std::size_t i = 1; i <= points; ++i) {
    b.axial_strain.push_back(axial_strain * static_cast<double>(i) / points);
    b.q_Pa.push_back(0.0);
    b.e.push_back(0.0);
  }
  return b;
}

BiaxialData BiaxialData::from_table(const CsvTable& t, const std::string& source,
                                    std::size_t max_points) {
  schema::require_columns(t, {schema::col::axial_strain, schema::col::sigma_l, schema::col::q,
                              schema::col::e},
                          source);
  // Strains are plain numbers (0.01, not 1 %): a compression-positive axial strain in [0, 1).
  schema::require_values(t, {schema::col::axial_strain}, source, -1e-9, 0.999,
                         "a compression-positive axial strain in [0, 1) (a plain number, not percent)");
  schema::require_values(t, {schema::col::sigma_l, schema::col::q, schema::col::e}, source);
  if (t.rows() < 3) throw InputError(source + ": a biaxial curve needs at least 3 rows");
  BiaxialData b;
  b.source = source;
  const auto ax = t.column(schema::col::axial_strain), sl = t.column(schema::col::sigma_l),
             q = t.column(schema::col::q), e = t.column(schema::col::e);
  b.lateral_Pa = sl.front();
  // Up to max_points rows, equally spaced in row index, skipping the isotropic start.
  const std::size_t n = t.rows() - 1;
  const std::size_t m = std::min(n, max_points);
  for (std::size_t k = 1; k <= m; ++k) {
    const std::size_t r = (k * n) / m;
    b.axial_strain.push_back(ax[r]);
    b.q_Pa.push_back(q[r]);
    b.e.push_back(e[r]);
  }
  return b;
}

LawCalibrationData drive_like(const constitutive::MaterialInfo& info, const std::vector<double>& props,
                              const LawCalibrationData& data, const LawCalibrationOptions& options) {
  LawCalibrationOptions o = options;
  o.start = props;
  o.fit = {info.parameters.front().name};
  o.progress = nullptr;
  // A problem with positive placeholder scales: only model_values() is used.
  const LawProblem lp(info, data, o);
  std::vector<double> m;
  if (!lp.model_values(props, m))
    throw ComputationError("drive_like: the law '" + info.name + "' cannot run the programs with these PROPS");
  LawCalibrationData out = data;
  std::size_t i = 0;
  for (auto& e : out.envelopes)
    for (auto& pt : e.measured.points) {
      pt.deps = {m[i], m[i + 1]};
      i += 2;
    }
  for (auto& b : out.biaxial) {
    for (auto& q : b.q_Pa) q = m[i++];
    for (auto& e : b.e) e = m[i++];
  }
  return out;
}

nlohmann::json LawFit::groups_json() const {
  nlohmann::json j = nlohmann::json::array();
  for (std::size_t g = 0; g < groups.size(); ++g)
    j.push_back({{"group", g},
                 {"kind", groups[g].kind},
                 {"source", groups[g].source},
                 {"residuals", groups[g].count},
                 {"data_scale", groups[g].data_scale},
                 {"weight", groups[g].weight},
                 {"rms_relative", groups[g].rms_relative}});
  return j;
}

LawFit calibrate_law(const constitutive::MaterialInfo& info, const LawCalibrationData& data,
                     const LawCalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LawProblem lp(info, data, options);
  std::vector<double> u = lp.internal_start();
  const auto e0 = std::chrono::steady_clock::now();
  const double start_cost = lp.cost(u.data());
  const double start_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();

  // Global stage: NLopt controlled random search in a box around the start.
  if (options.global_evaluations > 0) {
    std::vector<double> lo, hi;
    lp.global_box(lo, hi);
    nlopt::srand(options.global_seed);
    nlopt::opt opt(nlopt::GN_CRS2_LM, static_cast<unsigned>(lp.k()));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(nlopt_cost, &lp);
    opt.set_maxeval(options.global_evaluations);
    std::vector<double> x = u;
    double fx = start_cost;
    lp.set_budget(std::max(options.global_budget_factor * start_seconds, options.global_budget_min_s));
    try {
      opt.optimize(x, fx);
    } catch (const nlopt::roundoff_limited&) {
    } catch (const nlopt::forced_stop&) {
    }
    lp.set_budget(0.0);
    if (fx < start_cost && lp.cost(x.data()) < start_cost) u = x;
  }
  if (!(lp.cost(u.data()) < 1e30))
    throw ComputationError("calibrate " + info.name +
                           ": the start PROPS cannot be driven through the programs; give other start values");

  // Stage 1: unit group weights. Stage 2: weights from the groups' rms residuals.
  auto solve = [&](ceres::Problem& problem) { ceres_solve(lp, u, options.max_iterations, info.name, problem); };
  auto problem = std::make_unique<ceres::Problem>();
  solve(*problem);
  // Group statistics at the current optimum. With set_weights, each group's weight becomes
  // 1 / sigma_g, sigma_g^2 = RSS_g / (n_g - sum of the group's leverages h_ii) the unbiased
  // group variance (h_ii the diagonal of J (J^T J)^-1 J^T at the optimum): a group that
  // pins a parameter on its own would otherwise look less noisy than it is.
  auto update_groups = [&](bool set_weights, ceres::Problem* stage) {
    std::vector<double> m;
    lp.model_values(lp.props_of(u.data()), m);
    std::vector<double> leverage(lp.n(), 0.0);
    if (set_weights && stage) {
      ceres::CRSMatrix crs;
      double cost = 0.0;
      stage->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
      for (int r = 0; r < crs.num_rows; ++r)
        for (int q = crs.rows[r]; q < crs.rows[r + 1]; ++q) J(r, crs.cols[q]) = crs.values[q];
      const Eigen::MatrixXd JtJ = J.transpose() * J;
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtJ);
      if (ldlt.info() == Eigen::Success && static_cast<std::size_t>(J.rows()) == lp.n()) {
        const Eigen::MatrixXd X = ldlt.solve(J.transpose());  // k x n
        for (std::size_t i = 0; i < lp.n(); ++i)
          leverage[i] = std::clamp(J.row(static_cast<Eigen::Index>(i)).dot(X.col(static_cast<Eigen::Index>(i))), 0.0, 1.0);
      }
    }
    for (auto& g : lp.groups()) {
      double s = 0.0, lev = 0.0;
      for (std::size_t i = g.first; i < g.first + g.count; ++i) {
        s += std::pow((m[i] - lp.measured()[i]) / g.data_scale, 2);
        lev += leverage[i];
      }
      g.rms_relative = std::sqrt(s / g.count);
      if (set_weights) {
        const double dof = std::max(1.0, static_cast<double>(g.count) - lev);
        g.weight = 1.0 / std::max(std::sqrt(s / dof), 1e-12);
      }
    }
    return m;
  };
  if (options.reweight && lp.groups().size() > 1) {
    update_groups(true, problem.get());
    problem = std::make_unique<ceres::Problem>();
    solve(*problem);
  }
  const std::vector<double> model_values = update_groups(false, nullptr);

  LawFit fit;
  fit.model.material = info.name;
  fit.model.cmname = info.cmname_prefix;
  fit.model.specs = info.parameters;
  fit.model.props = lp.props_of(u.data());
  ReportedLayout layout;
  std::vector<std::size_t> idx;
  // Reported: the fitted PROPS values, in the order of the internal coordinates (the order
  // of options.fit, or of the specs when it is empty).
  std::vector<std::string> fitted = options.fit;
  if (fitted.empty())
    for (const auto& s : info.parameters) fitted.push_back(s.name);
  for (const auto& name : fitted)
    for (std::size_t i = 0; i < info.parameters.size(); ++i)
      if (info.parameters[i].name == name) {
        idx.push_back(i);
        layout.names.push_back(name);
        layout.units.push_back(info.parameters[i].unit);
      }
  const ParameterMap to_reported = [&lp, idx](const Eigen::VectorXd& v) {
    const auto p = lp.props_of(v.data());
    Eigen::VectorXd r(static_cast<Eigen::Index>(idx.size()));
    for (std::size_t j = 0; j < idx.size(); ++j) r[static_cast<Eigen::Index>(j)] = p[idx[j]];
    return r;
  };
  fit.model.fit = summarize_fit(info.name, *problem, u.data(), lp.k(), layout, to_reported);
  fit.groups = lp.groups();
  for (std::size_t i = 0; i < lp.n(); ++i)
    fit.table.add_row({static_cast<double>(lp.group_of()[i]), lp.xs()[i], lp.measured()[i], model_values[i]});
  fit.evaluations = lp.evaluations();
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fit;
}

}  // namespace soilprobe::calibration

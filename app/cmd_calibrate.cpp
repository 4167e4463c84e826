// soilprobe calibrate: fits the two incremental theories and the material laws to
// DEM (or point-driver) results, with standard errors, and writes params.json
// (docs/calibration.md; file contracts in docs/design.md, "Data contracts").
//
//   soilprobe calibrate --envelope envelope.csv --out DIR
//       local fits (elasto-plastic vs hypoplastic) of each envelope, second-order work;
//   --envelope a.csv,b.csv,...     several states: also h(p, q) (>= 5 states with p, q known)
//   --biaxial b1.csv,b2.csv,...    failure line from the peaks (>= 3 lateral pressures)
//   --laws drucker-prager,...      global law fits to the envelopes and biaxial curves
//                                  (side by side on --threads threads)
//   --stairs stairs.csv            superposition: Delta eps extrapolated to zero step
//   --yield yield.csv              sharp-yield detection per reload direction
// Everything lands in DIR/params.json; the fit tables beside it as CSV.
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "calibration/envelope_fit.hpp"
#include "calibration/law_calibration.hpp"
#include "calibration/params_file.hpp"
#include "calibration/power_law_fits.hpp"
#include "calibration/second_order_work.hpp"
#include "calibration/superposition.hpp"
#include "calibration/yield_detection.hpp"
#include "common/cli.hpp"
#include "common/conventions.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/parallel_tasks.hpp"
#include "common/progress.hpp"
#include "common/response_schema.hpp"
#include "common/text.hpp"
#include "constitutive/material_registry.hpp"

namespace {

namespace fs = std::filesystem;
using namespace soilprobe;
using namespace soilprobe::calibration;

// The items of the comma-separated list `text` of --option, trimmed; none if `text` is
// blank. An empty item (`a.csv,,b.csv`, a trailing comma) is refused: it is a typo, and
// skipping it would fit fewer files than the user named.
std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  if (trim_blanks(text).empty()) return out;
  for (const std::string& field : split_commas(text)) {
    out.push_back(trim_blanks(field));
    if (out.back().empty())
      throw InputError("--" + option + " '" + text + "': an empty item in the comma-separated list "
                       "(expected ITEM,ITEM,...)");
  }
  return out;
}

CsvTable read_existing(const std::string& path, const std::string& option) {
  if (!fs::exists(path))
    throw InputError("--" + option + " '" + path + "': file does not exist");
  return CsvTable::read(path);
}

// A user's UMAT as a law to calibrate: `--laws umat:LIB.so:CMNAME[:NSTATV]` with its PROPS
// described by `--umat-props name=default:min:max,...` in PROPS order (a built-in law knows
// its names, defaults and ranges; a foreign library does not, and the global start of the
// fit needs the ranges). Every evaluation builds the material through make_material, the
// same path `drive` and `fem` take, so the calibrated PROPS mean the same there.
constitutive::MaterialInfo umat_law(const std::string& law, const std::string& spec) {
  if (spec.empty())
    throw InputError("--laws " + law + ": a UMAT needs --umat-props name=default:min:max,... "
                     "(its PROPS in order, with the range the fit may search)");
  constitutive::MaterialInfo info;
  info.name = law;
  // CMNAME: the last field, or the one before a numeric NSTATV.
  std::vector<std::string> parts;
  std::stringstream ss(law);
  for (std::string f; std::getline(ss, f, ':');) parts.push_back(f);
  std::size_t c = parts.size() - 1;
  if (c > 2 && !parts[c].empty() && parts[c].find_first_not_of("0123456789") == std::string::npos) --c;
  info.cmname_prefix = parts[c];
  info.description = "user UMAT " + law;
  for (const auto& item : split_list(spec, "umat-props")) {
    const auto eq = item.find('=');
    std::vector<std::string> v;
    if (eq != std::string::npos) {
      std::stringstream vs(item.substr(eq + 1));
      for (std::string f; std::getline(vs, f, ':');) v.push_back(f);
    }
    // (Each number whole and finite: std::stod alone reads "1e8x" as 1e8.)
    auto number = [](const std::string& text) {
      double x = 0;
      if (!parse_whole_number(text, x) || !std::isfinite(x)) throw std::invalid_argument("not a number");
      return x;
    };
    double d = 0, lo = 0, hi = 0;
    try {
      if (v.size() != 3) throw std::invalid_argument("fields");
      d = number(v[0]);
      lo = number(v[1]);
      hi = number(v[2]);
    } catch (const std::exception&) {
      throw InputError("--umat-props '" + item + "': expected name=default:min:max (e.g. E=1e8:1e6:1e10)");
    }
    if (!(lo <= d && d <= hi))
      throw InputError("--umat-props '" + item + "': expected min <= default <= max");
    info.parameters.push_back({item.substr(0, eq), "", "PROPS(" + std::to_string(info.parameters.size() + 1) + ")", d, lo, hi});
  }
  info.make = [law](const std::vector<double>& props) {
    std::string text;
    char buf[32];
    for (double x : props) {
      std::snprintf(buf, sizeof buf, "%.17g", x);
      text += (text.empty() ? "" : ",") + std::string(buf);
    }
    return constitutive::make_material(law, text);
  };
  // The spelling (a bad NSTATV, say) and the library are checked here, where their
  // InputError reaches the user: inside the fit a material that cannot be made is only an
  // infeasible trial, and the fit would fail without saying why.
  std::vector<double> defaults;
  for (const auto& p : info.parameters) defaults.push_back(p.default_value);
  info.make(defaults);
  return info;
}

class CalibrateCommand final : public cli::Command {
 public:
  std::string name() const override { return "calibrate"; }
  std::string summary() const override {
    return "fit elasto-plastic / hypoplastic envelopes, h(p,q), the failure line and the "
           "material laws to incremental responses; write params.json";
  }
  void add_options(cli::CommandOptions& o) override {
    o.add("envelope", envelope_, "envelope.csv file(s), comma-separated (theta_deg, dp_Pa, dq_Pa, de, dgamma)");
    o.add("p", p_, "probe state p [Pa] of the envelope(s) when their provenance does not give it (0: unknown)", 0.0, 1e12);
    o.add("q", q_, "probe state q [Pa] of the envelope(s), see --p", -1e12, 1e12);
    o.add("biaxial", biaxial_, "biaxial.csv file(s), comma-separated: failure line and law fits");
    o.add("laws", laws_, "laws to fit through the point driver, comma-separated (e.g. drucker-prager,ep2z)");
    o.add("umat-props", umat_props_, "PROPS of a umat:LIB.so:CMNAME law in --laws: name=default:min:max,... in PROPS order");
    o.add("fit", fit_, "PROPS names to fit (comma-separated; empty: all) for every law in --laws");
    o.add("start", start_, "start PROPS of the law fits as name=value pairs (one law) or a params.json");
    o.add("stairs", stairs_, "stairs.csv (step_Pa, delta_eps): superposition extrapolation");
    o.add("yield", yield_, "yield.csv (theta_deg, reload_Pa, de, dgamma): sharp-yield detection");
    o.add("tolerance", tolerance_, "superposition: Delta eps at zero step below which it holds [1]", 0.0, 1.0);
    o.add("p0", p0_, "reference pressure of h(p,q) and of the failure line [Pa]", 1.0, 1e12);
    o.add("min-directions", min_directions_, "fewest probe directions a local fit accepts", 7, 100000);
    o.add("global-evaluations", global_evaluations_, "NLopt evaluations of the global start of a law fit", 0, 1000000);
    o.add("probe-increments", probe_increments_, "law fits: point-driver increments per probe", 1, 100000);
    o.add("biaxial-increments", biaxial_increments_, "law fits: point-driver increments of a biaxial test", 2, 1000000);
    o.add("approach-increments", approach_increments_, "law fits: point-driver increments to reach a probe state", 1, 100000);
    o.add("threads", threads_, "law fits side by side on this many threads (0: one per core; a umat: law is fitted alone)", 0, 1024);
  }

  int run(const cli::CommandContext& ctx) override {
    Provenance prov = ctx.provenance();
    // The fit tables, written with params.json once every input is read and every fit done:
    // a command that fails on its input writes nothing (a failed run once left local_fit.csv
    // of the new data beside the params.json of the old).
    std::vector<std::pair<fs::path, CsvTable>> tables;
    ParamsFile params;
    const auto envelope_files = split_list(envelope_, "envelope");
    const auto biaxial_files = split_list(biaxial_, "biaxial");
    if (envelope_files.empty() && biaxial_files.empty() && stairs_.empty() && yield_.empty())
      throw InputError("calibrate: nothing to fit; expected --envelope, --biaxial, --stairs or --yield");
    // The stair and yield tables are used after the law fits: read and checked first, so
    // that a bad one fails at once rather than after the fits.
    if (!stairs_.empty())
      schema::require_values(read_existing(stairs_, "stairs"), {schema::col::step, schema::col::delta_eps}, stairs_);
    if (!yield_.empty())
      schema::require_values(read_existing(yield_, "yield"),
                             {schema::col::theta_deg, schema::col::reload, schema::col::de, schema::col::dgamma}, yield_);

    // ---------------------------------------------------------------- local fits
    std::vector<EnvelopeData> envelopes;
    std::vector<StatePoint> moduli;
    std::vector<StabilityAtState> from_fit, from_probes;
    nlohmann::json local_fits = nlohmann::json::array();
    CsvTable local_table({"envelope", "theta_deg", "dp_Pa", "dq_Pa", "de", "dgamma",
                          "de_elasto_plastic", "dgamma_elasto_plastic", "de_hypoplastic",
                          "dgamma_hypoplastic"});
    LocalFitOptions lopt;
    lopt.min_directions = static_cast<std::size_t>(min_directions_);
    for (std::size_t k = 0; k < envelope_files.size(); ++k) {
      const std::string& file = envelope_files[k];
      Envelope env = Envelope::read_csv(file);
      prov.add_input(file);
      if (!env.p_Pa && p_ > 0.0) {
        env.p_Pa = p_;
        env.q_Pa = q_;
      }
      const LocalFitComparison c = compare_local_fits(env, lopt, file);
      spdlog::info("{}: {} fits better (dAIC = {:.1f}); h = {:.4g} Pa, rms e-p {:.3g}, hypo {:.3g}",
                   file, c.better, c.delta_aic, c.elasto_plastic.form.h,
                   c.elasto_plastic.summary.rms_residual, c.hypoplastic.summary.rms_residual);
      if (k == 0) params.set_local_fit(c);
      nlohmann::json entry = c.to_json();
      entry["source"] = file;
      if (env.p_Pa) {
        entry["p_Pa"] = *env.p_Pa;
        entry["q_Pa"] = *env.q_Pa;
      }
      local_fits.push_back(entry);
      const CsvTable t = c.fit_table(env);
      for (std::size_t r = 0; r < t.rows(); ++r) {
        std::vector<double> row{static_cast<double>(k)};
        for (std::size_t col = 0; col < t.columns().size(); ++col) row.push_back(t.at(r, col));
        local_table.add_row(row);
      }
      if (env.p_Pa) {
        const double eta = *env.q_Pa / *env.p_Pa;
        moduli.push_back({*env.p_Pa, *env.q_Pa, c.elasto_plastic.form.h});
        from_fit.push_back({eta, negative_sectors(c.elasto_plastic.form),
                            minimum_second_order_work(c.elasto_plastic.form)});
        const auto w = second_order_work(env);
        from_probes.push_back({eta, negative_sectors(env), *std::min_element(w.begin(), w.end())});
        envelopes.push_back({{*env.p_Pa, *env.q_Pa}, env, file});
      }
    }
    if (!envelope_files.empty()) {
      params.add_section("local_fits", local_fits);
      tables.emplace_back(ctx.out / "local_fit.csv", local_table);
    }
    if (!from_fit.empty())
      params.add_section("second_order_work", {{"from_elasto_plastic_fit", stability_to_json(from_fit)},
                                               {"from_probes", stability_to_json(from_probes)}});
    if (moduli.size() >= 5) {
      const PlasticModulusFit f = fit_plastic_modulus(moduli, p0_);
      params.add_section("plastic_modulus", f.summary.to_json());
      CsvTable t({"p_Pa", "q_Pa", "h_Pa", "h_fit_Pa"});
      for (const auto& s : moduli) t.add_row({s.p_Pa, s.q_Pa, s.value, f.law(s.p_Pa, s.q_Pa)});
      tables.emplace_back(ctx.out / "plastic_modulus_fit.csv", t);
    } else if (!envelope_files.empty()) {
      spdlog::info("h(p,q) not fitted: {} envelope(s) with a known state, 5 needed", moduli.size());
    }

    // ---------------------------------------------------------------- biaxial
    std::vector<BiaxialData> biaxial;
    std::vector<StatePoint> peaks;
    for (const auto& file : biaxial_files) {
      const CsvTable t = read_existing(file, "biaxial");
      prov.add_input(file);
      biaxial.push_back(BiaxialData::from_table(t, file));
      schema::require_values(t, {schema::col::p}, file);
      const auto p = t.column(schema::col::p), q = t.column(schema::col::q);
      const std::size_t i = static_cast<std::size_t>(std::max_element(q.begin(), q.end()) - q.begin());
      peaks.push_back({p[i], q[i], q[i]});
    }
    if (peaks.size() >= 3) {
      const FailureLineFit f = fit_failure_line(peaks, p0_);
      params.add_section("failure_line", f.summary.to_json());
      CsvTable t({"p_Pa", "q_Pa", "q_fit_Pa"});
      for (const auto& s : peaks) t.add_row({s.p_Pa, s.q_Pa, f.line(s.p_Pa)});
      tables.emplace_back(ctx.out / "failure_line_fit.csv", t);
    } else if (!peaks.empty()) {
      spdlog::info("failure line not fitted: {} biaxial test(s), 3 needed", peaks.size());
    }

    // ---------------------------------------------------------------- laws
    // The fits of different laws share nothing (each drives its own law objects; the UMAT
    // cache and NLopt's random state are per thread), so the built-in laws are fitted side by
    // side on --threads threads and their results written in --laws order: the same files as
    // one after the other. A user's UMAT (umat:LIB.so) may keep state between calls (Fortran
    // SAVE, COMMON blocks), so it is fitted alone, after the built-in laws.
    struct LawTask {
      std::string law, tag;
      constitutive::MaterialInfo info;
      LawCalibrationOptions options;
      bool user_umat = false;
      std::optional<LawFit> fit;
      std::exception_ptr error;
    };
    std::vector<LawTask> tasks;
    for (const auto& law : split_list(laws_, "laws")) {
      LawTask task;
      task.law = law;
      task.user_umat = law.rfind("umat:", 0) == 0;
      task.info = task.user_umat ? umat_law(law, umat_props_) : constitutive::find_material(law);
      // A file name for the fit table: a UMAT's law name holds a path.
      task.tag = task.user_umat ? "umat_" + task.info.cmname_prefix : law;
      LawCalibrationOptions& o = task.options;
      o.fit = split_list(fit_, "fit");
      o.global_evaluations = global_evaluations_;
      o.probe_increments = probe_increments_;
      o.biaxial_increments = biaxial_increments_;
      o.approach_increments = approach_increments_;
      if (!start_.empty()) o.start = constitutive::parse_props(task.info, start_);
      if (envelopes.empty() && biaxial.empty())
        throw InputError("--laws " + law + ": no data; expected --envelope with a known state "
                         "(--p/--q or provenance) and/or --biaxial");
      tasks.push_back(std::move(task));
    }
    if (!tasks.empty()) {
      // One progress line for all laws: the sum of their evaluations (the display counts
      // 1000 per law, as many as a fit rarely exceeds).
      Progress progress(tasks.size() == 1 ? "calibrate " + tasks.front().law
                                          : "calibrate " + std::to_string(tasks.size()) + " laws",
                        1000.0 * static_cast<double>(tasks.size()));
      std::mutex progress_mutex;
      std::vector<int> evaluations(tasks.size(), 0);
      const auto fit_task = [&](std::size_t k) {
        LawTask& task = tasks[k];
        task.options.progress = [&, k](int n) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          evaluations[k] = std::min(999, n);
          double sum = 0.0;
          for (int e : evaluations) sum += e;
          progress.update(sum);
        };
        try {
          task.fit = calibrate_law(task.info, {envelopes, biaxial}, task.options);
        } catch (...) {
          task.error = std::current_exception();
        }
      };
      std::vector<std::size_t> shared, alone;
      for (std::size_t k = 0; k < tasks.size(); ++k) (tasks[k].user_umat ? alone : shared).push_back(k);
      const int threads = threads_ > 0 ? threads_ : static_cast<int>(std::thread::hardware_concurrency());
      // (fit_task catches its law's failure, so every law is fitted.)
      run_in_parallel(shared.size(), threads, [&](std::size_t i) { fit_task(shared[i]); });
      for (std::size_t k : alone) fit_task(k);
      progress.finish();
      // In --laws order. A failed fit ends the command with the first failure (by --laws
      // order) after the tables of every fit that succeeded are written; params.json is not
      // (it would lack a law the user asked for).
      std::exception_ptr first_error;
      for (LawTask& task : tasks) {
        if (task.error) {
          if (!first_error) first_error = task.error;
          continue;
        }
        const LawFit& fit = *task.fit;
        spdlog::info("{}: {} evaluations in {:.1f} s", task.law, fit.evaluations, fit.seconds);
        if (!fit.model.fit.covariance_ok)
          spdlog::warn("{}: no standard errors or confidence intervals: {} (fewer fitted "
                       "parameters, --fit, or more kinds of data would determine them)",
                       task.law, fit.model.fit.covariance_message);
        params.add_model(task.law, fit.model);
        tables.emplace_back(ctx.out / ("law_" + task.tag + "_fit.csv"), fit.table);
        law_groups_[task.law] = fit.groups_json();
      }
      if (first_error) {
        // (A computation failure, not bad input: the inputs were read and the fits that
        // succeeded keep their tables, as the comment above says.)
        for (const auto& [path, table] : tables) table.write(path, prov);
        std::rethrow_exception(first_error);
      }
    }
    if (!law_groups_.empty()) params.add_section("law_fit_groups", law_groups_);

    // ---------------------------------------------------------------- superposition
    if (!stairs_.empty()) {
      const CsvTable t = read_existing(stairs_, "stairs");
      prov.add_input(stairs_);
      schema::require_values(t, {schema::col::step, schema::col::delta_eps}, stairs_);
      const auto r = extrapolate_to_zero_step(t.column(schema::col::step), t.column(schema::col::delta_eps));
      params.add_section("superposition", r.to_json(tolerance_));
    }

    // ---------------------------------------------------------------- yield
    if (!yield_.empty()) {
      const CsvTable t = read_existing(yield_, "yield");
      prov.add_input(yield_);
      schema::require_values(t, {schema::col::theta_deg, schema::col::reload, schema::col::de,
                                 schema::col::dgamma}, yield_);
      const auto th = t.column(schema::col::theta_deg), x = t.column(schema::col::reload),
                 de = t.column(schema::col::de), dg = t.column(schema::col::dgamma);
      std::map<double, ReloadCurve> curves;
      for (std::size_t i = 0; i < t.rows(); ++i) {
        auto& c = curves[th[i]];
        c.theta_rad = deg_to_rad(th[i]);
        c.x.push_back(x[i]);
        c.y.push_back(std::hypot(de[i], dg[i]));
      }
      nlohmann::json out = nlohmann::json::array();
      int sharp = 0;
      for (const auto& [theta, c] : curves) {
        const YieldVerdict v = detect_yield(c);
        sharp += v.sharp;
        out.push_back(v.to_json());
      }
      params.add_section("yield", {{"directions", out}, {"sharp_directions", sharp},
                                   {"strain_measure", "sqrt(de^2 + dgamma^2) from the reload start"}});
    }

    for (const auto& [path, table] : tables) table.write(path, prov);
    params.write(ctx.out / "params.json", prov);
    spdlog::info("wrote {}", (ctx.out / "params.json").string());
    return 0;
  }

 private:
  std::string envelope_, biaxial_, laws_, fit_, start_, stairs_, yield_, umat_props_;
  double p_ = 0.0, q_ = 0.0, tolerance_ = 0.0, p0_ = 1e6;
  int min_directions_ = 8, global_evaluations_ = 150, probe_increments_ = 2, biaxial_increments_ = 80,
      approach_increments_ = 20, threads_ = 0;
  nlohmann::json law_groups_ = nlohmann::json::object();
};

SOILPROBE_REGISTER_COMMAND(CalibrateCommand);

}  // namespace

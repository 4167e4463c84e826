#include "dem/biaxial_test.hpp"

#include <cmath>
#include <optional>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/response_schema.hpp"
#include "dem/rve.hpp"

namespace soilprobe::dem {

void BiaxialSettings::validate(const std::string& where) const {
  approach.validate(where);
  if (!(strain_rate_per_ts > 0.0) || !(strain_rate_per_ts < 1e-2))
    throw InputError(describe_bad_value(where, "strain-rate", "an axial strain rate per t_s in (0, 1e-2)",
                                        std::to_string(strain_rate_per_ts)));
}

CsvTable run_biaxial(Simulation& sim, const loading::BiaxialCompression& program,
                     const BiaxialSettings& settings, const std::function<void(double)>& progress,
                     RunCheckpoint* checkpoint, RunCheckpoint* approach_checkpoint) {
  program.validate("biaxial");
  settings.validate("biaxial");
  std::vector<std::string> cols = schema::biaxial_columns();
  cols.push_back("kinetic_ratio");
  cols.push_back("contacts");
  // The dashpots' part of the sample's stress (contacts and walls, sample_stress_parts): how
  // much of the stresses above is viscous rather than carried by the springs.
  cols.push_back("p_viscous_Pa");
  cols.push_back("q_viscous_Pa");
  CsvTable table(cols);
  const int rows = std::max(4, program.increments);

  // A checkpoint of this test (saved now and then during the axial loading): continue from
  // its state with its rows and frame, bit for bit as if never stopped.
  const std::optional<nlohmann::json> saved = checkpoint ? checkpoint->resume(sim) : std::nullopt;
  double W0 = 0.0, H0 = 0.0;
  int first_row = 1;
  if (saved) {
    const nlohmann::json& j = *saved;
    const auto& saved_rows = j.at("rows");
    first_row = j.at("next_row");
    if (j.at("columns") != nlohmann::json(cols) || first_row < 1 || first_row > rows ||
        saved_rows.size() != static_cast<std::size_t>(first_row))
      throw ComputationError(checkpoint->progress_file().string() +
                             ": a checkpoint of another biaxial test; delete it");
    for (const auto& r : saved_rows) table.add_row(r.get<std::vector<double>>());
    W0 = j.at("W0");
    H0 = j.at("H0");
    spdlog::info("biaxial: resuming at row {} of {} (checkpoint {})", first_row, rows,
                 checkpoint->progress_file().filename().string());
  } else {
    bring_to_stress(sim, {program.lateral_Pa, 0.0}, settings.approach, {}, approach_checkpoint);
    W0 = sim.width(), H0 = sim.height();
  }
  auto add_row = [&] {
    schema::BiaxialRow row;
    row.axial_strain = (H0 - sim.height()) / H0;
    row.lateral_strain = (W0 - sim.width()) / W0;
    row.sigma_a_Pa = sim.wall_stress(Axis::Y);
    row.sigma_l_Pa = sim.wall_stress(Axis::X);
    row.void_ratio = sim.void_ratio();
    std::vector<double> v = row.values();
    const std::size_t schema_columns = v.size();
    v.push_back(relaxation_ratios(sim).kinetic);
    v.push_back(sim.contact_count());
    // Compression-positive like the walls' stresses: p = -tr/2, q = (sigma_xx - sigma_yy)/2
    // of the tension-positive tensor is (sigma_a - sigma_l)/2 of the compressive ones.
    const Eigen::Matrix2d viscous = sample_stress_parts(sim).viscous();
    v.push_back(-0.5 * viscous.trace());
    v.push_back(0.5 * (viscous(0, 0) - viscous(1, 1)));
    for (std::size_t k = 0; k < schema_columns; ++k)  // the schema columns must be finite
      if (!std::isfinite(v[k]))
        throw ComputationError("biaxial: a non-finite value in column " + table.columns()[k] +
                               " of row " + std::to_string(table.rows()));
    table.add_row(v);
  };
  const double ts = sim.parameters().t_s();
  if (!saved) {
    add_row();
    // Displacement control: dH/dt = -closing_speed, with the rate relative to the initial H.
    // (Stored in the state's axis programs, so a resumed test keeps it.)
    sim.set_axis_control(Axis::X, AxisControl::constant_stress(program.lateral_Pa));
    sim.set_axis_control(Axis::Y, AxisControl::displacement(settings.strain_rate_per_ts * H0 / ts));
  }
  const double row_time = program.axial_strain / settings.strain_rate_per_ts * ts / rows;
  for (int r = first_row; r <= rows; ++r) {
    sim.advance_to(sim.time() + row_time);
    add_row();
    if (progress) progress(static_cast<double>(r) / rows);
    if (checkpoint && r < rows)
      checkpoint->maybe_save(sim, [&] {
        nlohmann::json rs = nlohmann::json::array();
        for (std::size_t i = 0; i < table.rows(); ++i) {
          std::vector<double> v(cols.size());
          for (std::size_t c = 0; c < cols.size(); ++c) v[c] = table.at(i, c);
          rs.push_back(v);
        }
        return nlohmann::json{{"columns", cols}, {"next_row", r + 1}, {"W0", W0}, {"H0", H0},
                              {"rows", rs}};
      });
  }
  return table;
}

}  // namespace soilprobe::dem

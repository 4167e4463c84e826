// The biaxial test of the DEM (paper "Simulation results"; loading::BiaxialCompression of
// common/loading_program.hpp; docs/dem-experiments.md): isotropic compression to p = sigma_l, then
// axial compression under displacement control of the top and bottom walls at a constant
// axial strain rate while the side walls hold sigma_l, to the final axial strain.
//
// Rows of biaxial.csv (common/response_schema.hpp): the strains of the frame from the start
// of the axial loading (axial_strain = (H0 - H)/H0, lateral_strain = (W0 - W)/W0, i.e. the
// compression-positive -eps_yy, -eps_xx of the walls), the stresses the walls feel, and the
// void ratio. The frame is the natural measure here: strains reach 10 % and the RVE of the
// homogenization is an incremental measure (docs/dem-experiments.md).
#pragma once

#include <functional>

#include "common/loading_program.hpp"
#include "common/result_files.hpp"
#include "dem/run_checkpoint.hpp"
#include "dem/stress_path_loading.hpp"

namespace soilprobe::dem {

struct BiaxialSettings {
  LoadingSettings approach;         ///< isotropic compression to sigma_l and its relaxation
  double strain_rate_per_ts = 1e-5; ///< axial strain rate, per t_s
  void validate(const std::string& where) const;
};

/// Runs the test on `sim` (modified: it ends at the final axial strain). The table has the
/// schema's biaxial columns plus kinetic_ratio, contacts and p_viscous_Pa, q_viscous_Pa (the
/// dashpots' part of the sample's stress, dem/rve.hpp StressParts, compression-positive);
/// its first row is the isotropic start. `progress(fraction)` is called now and then.
///
/// With a checkpoint (dem/run_checkpoint.hpp; its fingerprint must name `sim`'s start state
/// and these settings) the test saves its state, frame and rows now and then during the
/// axial loading, and a test that finds a checkpoint of its inputs continues from it
/// instead of from `sim`: the table is bit-identical to an uninterrupted test's.
/// `approach_checkpoint` (its own files, the same fingerprint) is that of the approach to
/// the isotropic start (dem::bring_to_stress): a test killed during the approach's
/// relaxation continues it from there. The caller removes both when the results are
/// written.
CsvTable run_biaxial(Simulation& sim, const loading::BiaxialCompression& program,
                     const BiaxialSettings& settings,
                     const std::function<void(double)>& progress = {},
                     RunCheckpoint* checkpoint = nullptr, RunCheckpoint* approach_checkpoint = nullptr);

}  // namespace soilprobe::dem

// VTU output of the FE biaxial problem for ParaView (docs/fem-demo.md): the displacement as a
// nodal vector field and any number of named cell fields (quadrature-point averages).
// Under MPI every rank writes its own piece and rank 0 the .pvtu record that joins them;
// each file is written atomically (common/atomic_file.hpp). A .pvd record of all
// snapshots lets ParaView play the loading as a time series.
//
// Private to fem_demo (it exposes deal.II types).
#pragma once

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace soilprobe::fem {

struct CellField {
  std::string name;
  dealii::Vector<float> values;  ///< one value per active cell (active_cell_index)
};

/// Writes `directory/fields_NNNN(.RRRR).vtu` (+ `.pvtu` under MPI) and returns the path of
/// the file to open in ParaView. `solution` must have ghost entries.
std::filesystem::path write_vtu_fields(const dealii::DoFHandler<2>& dof_handler,
                                       const dealii::TrilinosWrappers::MPI::Vector& solution,
                                       const std::vector<CellField>& cell_fields,
                                       const std::filesystem::path& directory, int index,
                                       MPI_Comm comm);

/// Writes `directory/fields.pvd` listing (time, file) pairs; rank 0 only.
void write_pvd_record(const std::filesystem::path& directory,
                      const std::vector<std::pair<double, std::filesystem::path>>& snapshots);

}  // namespace soilprobe::fem

#include "fem_demo/field_output.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_component_interpretation.h>
#include <deal.II/numerics/data_out.h>

#include <cstdio>

#include "common/atomic_file.hpp"

namespace soilprobe::fem {
namespace {

std::string numbered(const std::string& stem, int index, int width) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*d", width, index);
  return stem + buf;
}

}  // namespace

std::filesystem::path write_vtu_fields(const dealii::DoFHandler<2>& dof_handler,
                                       const dealii::TrilinosWrappers::MPI::Vector& solution,
                                       const std::vector<CellField>& cell_fields,
                                       const std::filesystem::path& directory, int index,
                                       MPI_Comm comm) {
  using namespace dealii;
  const unsigned rank = Utilities::MPI::this_mpi_process(comm);
  const unsigned size = Utilities::MPI::n_mpi_processes(comm);

  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  const std::vector<std::string> names(2, "displacement");
  const std::vector<DataComponentInterpretation::DataComponentInterpretation> interpretation(
      2, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(solution, names, DataOut<2>::type_dof_data, interpretation);
  for (const CellField& f : cell_fields)
    data_out.add_data_vector(f.values, f.name, DataOut<2>::type_cell_data);
  data_out.build_patches();

  create_output_directories(directory);
  const std::string stem = numbered("fields_", index, 4);
  if (size == 1) {
    const auto path = directory / (stem + ".vtu");
    AtomicOfstream out(path);
    data_out.write_vtu(out.stream());
    out.commit();
    return path;
  }
  const std::string piece = numbered(stem + ".", static_cast<int>(rank), 4) + ".vtu";
  {
    AtomicOfstream out(directory / piece);
    data_out.write_vtu(out.stream());
    out.commit();
  }
  const auto record = directory / (stem + ".pvtu");
  if (rank == 0) {
    std::vector<std::string> pieces;
    for (unsigned r = 0; r < size; ++r)
      pieces.push_back(numbered(stem + ".", static_cast<int>(r), 4) + ".vtu");
    AtomicOfstream out(record);
    data_out.write_pvtu_record(out.stream(), pieces);
    out.commit();
  }
  return record;
}

void write_pvd_record(const std::filesystem::path& directory,
                      const std::vector<std::pair<double, std::filesystem::path>>& snapshots) {
  std::vector<std::pair<double, std::string>> entries;
  for (const auto& [time, path] : snapshots) entries.emplace_back(time, path.filename().string());
  AtomicOfstream out(directory / "fields.pvd");
  dealii::DataOutBase::write_pvd_record(out.stream(), entries);
  out.commit();
}

}  // namespace soilprobe::fem

# The `soilprobe` executable. Each subcommand is one app/cmd_<name>.cpp that registers
# itself with SOILPROBE_REGISTER_COMMAND; the glob picks new ones up at configure time.
file(GLOB soilprobe_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(soilprobe main.cpp ${soilprobe_commands})
target_link_libraries(soilprobe PRIVATE soilprobe_common soilprobe_dem soilprobe_constitutive
                                        soilprobe_calibration soilprobe_code_fingerprint)
soilprobe_lto_link(soilprobe)
if(SOILPROBE_WITH_DEALII)
  target_link_libraries(soilprobe PRIVATE soilprobe_fem)
  target_compile_definitions(soilprobe PRIVATE SOILPROBE_WITH_DEALII=1)
endif()
# MPI for the DEM campaigns (app/campaign_mpi.hpp): linked only into the executable; without
# it (or with -DSOILPROBE_WITH_MPI=OFF) every command runs as one rank.
option(SOILPROBE_WITH_MPI "MPI ranks for the DEM campaigns (mpirun -n K soilprobe probe ...)" ON)
if(SOILPROBE_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(soilprobe PRIVATE MPI::MPI_C)
    target_compile_definitions(soilprobe PRIVATE SOILPROBE_WITH_MPI=1)
  endif()
endif()
soilprobe_target_defaults(soilprobe)
target_compile_definitions(soilprobe PRIVATE SOILPROBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The report script lives beside the executable: build/share/soilprobe/make_report.py.
configure_file(report/make_report.py ${CMAKE_BINARY_DIR}/share/soilprobe/make_report.py COPYONLY)

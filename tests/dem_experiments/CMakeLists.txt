# DEM experiment tests (label dem): RVE homogenization, campaigns, yield probing, MPI
# campaigns. The dynamic tests share a cached 8 x 8 isotropic packing
# (packing_fixture.hpp) and relaxation criteria looser than the experiments' default.
# The held-probe tests take ~9 min each on the idle 2-core machine (the first to run builds
# the sheared packing fixture, and two run at once under ctest -j2); 900 s timed both out when
# the machine was shared, so the limit is 30 min.
soilprobe_add_test(test_dem_experiments LABEL dem TIMEOUT 1800
  SOURCES test_rve.cpp test_campaign.cpp test_yield.cpp test_held_probe.cpp
  LIBS soilprobe_dem)
# The MPI test runs the soilprobe executable under mpirun (skipped without one). Its start
# state is a strict relaxation of the 8 x 8 packing that took over 9 min on a cold cache
# (69 s when the helper's cached fixture was warm): label dem-slow, like the probe tests.
soilprobe_add_test(test_dem_mpi_campaign LABEL dem-slow TIMEOUT 3600
  SOURCES test_mpi_campaign.cpp
  LIBS soilprobe_dem)
add_dependencies(test_dem_mpi_campaign soilprobe)
find_package(MPI COMPONENTS C QUIET)
if(SOILPROBE_WITH_MPI AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_dem_mpi_campaign PRIVATE SOILPROBE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
# The stress-probe tests relax sheared packings to a strict equilibrium (over ten minutes
# each on 2 cores), the stair test takes 3 min of CPU: label dem-slow (selected by -L dem,
# excluded from the default suite by scripts/test.sh through -LE slow) until the engine
# relaxes faster (docs/dem-experiments.md, Tests).
soilprobe_add_test(test_dem_experiments_slow LABEL dem-slow TIMEOUT 3600
  SOURCES test_probe.cpp test_stairs.cpp
  LIBS soilprobe_dem soilprobe_calibration)

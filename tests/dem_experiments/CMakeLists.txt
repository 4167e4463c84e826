# DEM experiment tests (label dem): RVE homogenization, campaigns, checkpoints of long runs,
# yield probing, MPI campaigns. The dynamic tests share a cached 8 x 8 isotropic packing
# (packing_fixture.hpp) and relaxation criteria looser than the experiments' default.
# The cached packings (packing_fixture.hpp) are built by one test of their own,
# CachedPackings.Build, which ctest runs before every other test of the binary
# (FIXTURES_SETUP / FIXTURES_REQUIRED), while the other core runs other binaries' tests.
# Before, the first held-probe tests to start built the sheared packing side by side: 716
# and 741 s of the 2 277 s of tests on the 17 Dec VM, where the third, loading it, took 50 s.
# The limit stays at 30 min: 900 s timed out when the machine was shared.
soilprobe_add_test(test_dem_experiments LABEL dem TIMEOUT 1800 FIXTURES_REQUIRED dem_cached_packings
  SOURCES test_packing_fixture.cpp test_rve.cpp test_campaign.cpp test_yield.cpp test_held_probe.cpp
          test_run_checkpoint.cpp test_quasi_static.cpp
  LIBS soilprobe_dem)
add_test(NAME CachedPackings.Build
         COMMAND test_dem_experiments --gtest_filter=CachedPackings.StandAtTheirStresses)
# COST: started first, so that the binary's tests are not left for the end of the suite.
set_tests_properties(CachedPackings.Build PROPERTIES
  FIXTURES_SETUP dem_cached_packings LABELS dem TIMEOUT 1800 COST 100000)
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

cmake_minimum_required(VERSION 3.25)
project(soilprobe VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------
# soilprobe: from a DEM of polygon packings to calibrated continuum laws.
# One library per module (docs/design.md, "What flows where"):
#   common/        conventions, provenance, atomic files, CLI framework
#   dem/           2D DEM engine of Voronoi polygons
#   constitutive/  material routines (UMAT ABI) and the point driver
#   calibration/   Ceres/NLopt fits, second-order work, power laws
#   fem_demo/      deal.II plane-strain biaxial test   (SOILPROBE_WITH_DEALII)
# ---------------------------------------------------------------------------

option(SOILPROBE_WITH_DEALII "Build the deal.II finite-element demo (fem_demo/)" ON)
option(SOILPROBE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SOILPROBE_BUILD_BENCH "Build the Google Benchmark executable soilprobe-bench" ON)
option(SOILPROBE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SOILPROBE_WITH_OPENMP "Parallel DEM force loop with OpenMP" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# deal.II 9.4 is built with C++17 and deal_ii_setup_target forces -std=c++17 on the
# FE targets, which include our headers: the whole project stays on C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SoilprobeOptions)      # warnings, sanitizers, ccache
include(SoilprobeDependencies) # every find_package in one place

add_subdirectory(common)
add_subdirectory(dem)
add_subdirectory(constitutive)
add_subdirectory(calibration)
if(SOILPROBE_WITH_DEALII)
  add_subdirectory(fem_demo)
endif()
add_subdirectory(app)

if(SOILPROBE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SOILPROBE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

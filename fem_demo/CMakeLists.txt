# soilprobe_fem: the deal.II plane-strain biaxial FE demo (docs/fem-demo.md).
#
# The public headers (biaxial_problem.hpp, imperfection.hpp, localization.hpp,
# biaxial_output.hpp) do not include deal.II, so everything that links soilprobe_fem
# compiles without deal.II's flags and headers. deal.II is a PRIVATE dependency.
#
# Why not deal_ii_setup_target() here: it calls target_link_libraries() with the plain
# signature, which CMake (policy CMP0023) refuses on a target that also uses the keyword
# signature, as soilprobe_target_defaults() does; and it adds deal.II's flags (-g, -O2,
# include dirs) PUBLIC, which would leak into the `soilprobe` executable and every test.
# soilprobe_use_dealii() does what it does for a RELEASE build, but PRIVATE.
#
# deal.II's imported target `deal.ii` (with Trilinos, p4est, MPI behind it) is defined by
# its targets file, which deal_ii_setup_target() would include lazily. It is made GLOBAL so
# that the executables linking soilprobe_fem (app/, tests/) resolve it as a target too.
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()
set_target_properties(${DEAL_II_TARGET_RELEASE} PROPERTIES IMPORTED_GLOBAL TRUE)

function(soilprobe_use_dealii target)
  target_include_directories(${target} SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
  target_compile_definitions(${target} PRIVATE ${DEAL_II_USER_DEFINITIONS}
                                               ${DEAL_II_USER_DEFINITIONS_RELEASE})
  # deal.II's own warning suppressions for its headers (the rest of DEAL_II_CXX_FLAGS is
  # optimisation and hardening that CMAKE_BUILD_TYPE already decides).
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-psabi
                         -Wno-nonnull-compare -Wno-address -Wno-unused-local-typedefs>)
  target_link_libraries(${target} PRIVATE ${DEAL_II_TARGET_RELEASE})
endfunction()

file(GLOB fem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER fem_sources EXCLUDE REGEX "/bench_[^/]*\\.cpp$")
add_library(soilprobe_fem ${fem_sources})
target_link_libraries(soilprobe_fem PUBLIC soilprobe_common soilprobe_constitutive)
soilprobe_use_dealii(soilprobe_fem)
soilprobe_target_defaults(soilprobe_fem)

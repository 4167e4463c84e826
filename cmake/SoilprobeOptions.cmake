# Compiler settings shared by every soilprobe target. Targets opt in with
# soilprobe_target_defaults(<target>), so third-party code is not warned about.

find_program(SOILPROBE_CCACHE ccache)
if(SOILPROBE_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${SOILPROBE_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SOILPROBE_CCACHE})
  set(CMAKE_Fortran_COMPILER_LAUNCHER ${SOILPROBE_CCACHE})
endif()

add_library(soilprobe_warnings INTERFACE)
target_compile_options(soilprobe_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor>)

if(SOILPROBE_SANITIZE)
  # Applied globally so that every object (including GoogleTest's main) agrees on the
  # instrumented runtime.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

function(soilprobe_target_defaults target)
  target_link_libraries(${target} PRIVATE soilprobe_warnings)
endfunction()

# Link-time optimisation of the DEM step, for the programs whose speed matters (soilprobe,
# soilprobe-bench) and only for them. The step calls the narrow phase, the contact law, the
# vertex placement and the Gear predictor, each in its own file, once per candidate pair or
# particle; optimised across those files a step is 4-8 % faster (docs/dem-engine.md,
# "Performance", with the same result bits). A library marked by soilprobe_fat_lto() is
# compiled to "fat" objects (machine code plus the compiler's intermediate code); a program
# marked by soilprobe_lto_link() is linked with -flto and optimised across them; every other
# program (the tests) links the machine code as usual, so the LTO work is done at two links,
# not at every test's.
option(SOILPROBE_LTO "link soilprobe and soilprobe-bench with link-time optimisation (GCC)" ON)
set(SOILPROBE_LTO_ACTIVE OFF)
if(SOILPROBE_LTO AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT SOILPROBE_SANITIZE
   AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(SOILPROBE_LTO_ACTIVE ON)
endif()
function(soilprobe_fat_lto target)
  if(SOILPROBE_LTO_ACTIVE)
    target_compile_options(${target} PRIVATE -flto=auto -ffat-lto-objects)
  endif()
endfunction()
function(soilprobe_lto_link target)
  if(SOILPROBE_LTO_ACTIVE)
    target_link_options(${target} PRIVATE -flto=auto)
  endif()
  if(SOILPROBE_PGO STREQUAL "use")
    # The LTO link optimises the DEM code again: it needs the profile too.
    target_link_options(${target} PRIVATE ${SOILPROBE_PGO_USE_FLAGS})
  endif()
endfunction()

# Profile-guided optimisation of the DEM library (GCC), a two-pass build that
# scripts/build.sh runs when SOILPROBE_PGO=1 is in its environment (docs/building.md):
#   generate  the DEM library is instrumented; soilprobe-bench is built and its DEM step
#             benchmarks are run once, which writes the profile into SOILPROBE_PGO_DIR;
#   use       the same build folder is rebuilt with that profile (the profile files are
#             named after the object paths, so both passes must use one folder).
# The step is branchy scalar code (the narrow phase's clip, the slip test): the profile
# tells the compiler which way each branch goes in a packing and which loops are short,
# measured at 2.5-5.5 % per step on top of LTO (docs/dem-engine.md, "Performance").
# Untrained functions keep their ordinary optimisation (-fprofile-partial-training).
set(SOILPROBE_PGO "" CACHE STRING
    "profile-guided optimisation of the DEM library (GCC): empty (off), generate or use")
set_property(CACHE SOILPROBE_PGO PROPERTY STRINGS "" generate use)
set(SOILPROBE_PGO_DIR "${CMAKE_BINARY_DIR}/pgo-profile" CACHE PATH
    "where the generate pass writes the profile and the use pass reads it")
if(NOT SOILPROBE_PGO STREQUAL "")
  if(NOT SOILPROBE_PGO MATCHES "^(generate|use)$")
    message(FATAL_ERROR "SOILPROBE_PGO='${SOILPROBE_PGO}': expected empty, 'generate' or 'use'")
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    message(FATAL_ERROR "SOILPROBE_PGO=${SOILPROBE_PGO} needs GCC (the compiler is ${CMAKE_CXX_COMPILER_ID})")
  endif()
  if(SOILPROBE_PGO STREQUAL "use" AND NOT EXISTS "${SOILPROBE_PGO_DIR}")
    message(FATAL_ERROR "SOILPROBE_PGO=use: no profile in ${SOILPROBE_PGO_DIR}; "
                        "build with SOILPROBE_PGO=generate and run the training first (scripts/build.sh does both)")
  endif()
endif()
set(SOILPROBE_PGO_USE_FLAGS -fprofile-use -fprofile-dir=${SOILPROBE_PGO_DIR}
    -fprofile-partial-training -Wno-missing-profile)
function(soilprobe_pgo target)
  if(SOILPROBE_PGO STREQUAL "generate")
    # Atomic counters: the training may run the step on two threads.
    target_compile_options(${target} PRIVATE -fprofile-generate -fprofile-update=atomic
                           -fprofile-dir=${SOILPROBE_PGO_DIR})
    # Every program that links the instrumented library needs the profiling runtime.
    target_link_options(${target} INTERFACE -fprofile-generate)
  elseif(SOILPROBE_PGO STREQUAL "use")
    target_compile_options(${target} PRIVATE ${SOILPROBE_PGO_USE_FLAGS})
  endif()
endfunction()

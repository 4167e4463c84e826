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
endfunction()

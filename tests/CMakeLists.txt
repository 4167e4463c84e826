# GoogleTest suite. Every test is discovered by ctest and labelled with its module:
#   ctest -L common | -L dem | -L constitutive | -L calibration | -L fem
# Each module keeps its tests in tests/<module>/ with a CMakeLists.txt that calls
# soilprobe_add_test().

include(GoogleTest)

# soilprobe_add_test(<name> LABEL <module> SOURCES <files...> [LIBS <targets...>]
#                    [TIMEOUT <s>] [FIXTURES_REQUIRED <fixture>])
# FIXTURES_REQUIRED: every test of the binary waits for ctest's FIXTURES_SETUP test of that
# name (tests/dem_experiments: the cached packings).
function(soilprobe_add_test name)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT;FIXTURES_REQUIRED" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gmock GTest::gtest_main soilprobe_common ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    SOILPROBE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    SOILPROBE_LIB_DIR="${CMAKE_BINARY_DIR}/lib"
    SOILPROBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  soilprobe_target_defaults(${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set(properties LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT})
  if(T_FIXTURES_REQUIRED)
    list(APPEND properties FIXTURES_REQUIRED ${T_FIXTURES_REQUIRED})
  endif()
  gtest_discover_tests(${name}
    PROPERTIES ${properties}
    DISCOVERY_TIMEOUT 60)
endfunction()

# SOILPROBE_TEST_DIRS restricts the configured test folders during development
# (e.g. -DSOILPROBE_TEST_DIRS="common;dem"); empty means all of them.
set(SOILPROBE_TEST_DIRS "" CACHE STRING "Test folders to configure (empty: all)")
file(GLOB module_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${module_test_dirs})
  get_filename_component(dir_name ${dir} NAME)
  if(SOILPROBE_TEST_DIRS AND NOT dir_name IN_LIST SOILPROBE_TEST_DIRS)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

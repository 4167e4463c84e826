# soilprobe_common: conventions, errors, atomic result files with provenance, logging,
# progress display and the subcommand/configuration framework.

set(version_cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(soilprobe_version
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
          -DOUTPUT=${version_cpp}
          -DFALLBACK_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake
  BYPRODUCTS ${version_cpp}
  COMMENT "soilprobe version from git describe")

add_library(soilprobe_common
  atomic_file.cpp
  biaxial_summary.cpp
  cli.cpp
  loading_program.cpp
  log.cpp
  parallel_tasks.cpp
  pipeline.cpp
  progress.cpp
  provenance.cpp
  response_schema.cpp
  result_files.cpp
  ${version_cpp})
add_dependencies(soilprobe_common soilprobe_version)
target_include_directories(soilprobe_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(soilprobe_common
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog
  PRIVATE tomlplusplus::tomlplusplus OpenSSL::Crypto)
soilprobe_target_defaults(soilprobe_common)

# soilprobe_code_fingerprint: the SHA-256 of each module's source files (common/code_fingerprint.hpp),
# recomputed at every build by cmake/CodeFingerprint.cmake; the table is rewritten only when a
# fingerprint changed. A library of its own so that editing a source relinks only what links
# it (the executable and test_common), not everything that links soilprobe_common.
set(fingerprint_inc ${CMAKE_CURRENT_BINARY_DIR}/code_fingerprint.inc)
add_custom_target(soilprobe_fingerprint_table
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${fingerprint_inc}
          -P ${PROJECT_SOURCE_DIR}/cmake/CodeFingerprint.cmake
  BYPRODUCTS ${fingerprint_inc}
  COMMENT "soilprobe code fingerprints of the source modules")
add_library(soilprobe_code_fingerprint STATIC code_fingerprint.cpp)
add_dependencies(soilprobe_code_fingerprint soilprobe_fingerprint_table)
target_include_directories(soilprobe_code_fingerprint
  PUBLIC ${PROJECT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
soilprobe_target_defaults(soilprobe_code_fingerprint)

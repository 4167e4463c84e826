soilprobe_add_test(test_common LABEL common
  SOURCES test_conventions.cpp test_result_files.cpp test_config.cpp test_command_line.cpp test_pipeline.cpp
          test_parallel_tasks.cpp
  LIBS soilprobe_code_fingerprint)
# The command-line tests run the real executable.
add_dependencies(test_common soilprobe)
# The build step of the code fingerprints (cmake/CodeFingerprint.cmake) on a scratch tree.
add_test(NAME Pipeline.CodeFingerprintAtBuildTime
  COMMAND ${CMAKE_COMMAND} -DSCRIPT=${PROJECT_SOURCE_DIR}/cmake/CodeFingerprint.cmake
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/code_fingerprint_test
          -P ${CMAKE_CURRENT_SOURCE_DIR}/test_code_fingerprint.cmake)
set_tests_properties(Pipeline.CodeFingerprintAtBuildTime PROPERTIES LABELS common TIMEOUT 120)

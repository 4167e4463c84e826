# The robustness corpus (label robustness): malformed inputs of every file type and
# subcommand given to the real executable, one line of corpus.txt per case, each a ctest
# test of its own (about a second each: the executable's start). The valid inputs the
# faults are made from are made once per build of the executable, in fixtures/ here.
soilprobe_add_test(test_robustness LABEL robustness TIMEOUT 300
  SOURCES test_robustness.cpp
  LIBS soilprobe_dem)
target_compile_definitions(test_robustness PRIVATE
  SOILPROBE_ROBUSTNESS_FIXTURES="${CMAKE_CURRENT_BINARY_DIR}/fixtures")
add_dependencies(test_robustness soilprobe soilprobe_umat)
# (A new line of corpus.txt is a new test: the binary is rebuilt, and its tests discovered
# again, when it changes.)
set_source_files_properties(test_robustness.cpp PROPERTIES OBJECT_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus.txt)

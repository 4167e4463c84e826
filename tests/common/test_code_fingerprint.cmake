# ctest -R Pipeline.CodeFingerprintAtBuildTime: cmake/CodeFingerprint.cmake (the build step
# that makes the code fingerprints of the pipeline's job keys) run on a small source tree
# in WORK_DIR, without git. Changing a source file changes its module's fingerprint and no
# other; docs, tests, hidden files and unchanged reruns change nothing (and do not rewrite
# the generated file).
#   cmake -DSCRIPT=<cmake/CodeFingerprint.cmake> -DWORK_DIR=<scratch folder> -P <this file>
cmake_minimum_required(VERSION 3.25)
set(tree "${WORK_DIR}/tree")
set(out "${WORK_DIR}/code_fingerprint.inc")
file(REMOVE_RECURSE "${WORK_DIR}")
foreach(f common/log.cpp common/log.hpp common/CMakeLists.txt common/pipeline.cpp
          common/pipeline.hpp dem/simulation.cpp
          constitutive/elastic.cpp calibration/envelope.cpp fem_demo/biaxial_problem.cpp
          app/main.cpp app/CMakeLists.txt app/cmd_sample.cpp app/cmd_fem.cpp
          app/report/make_report.py docs/pipeline.md tests/common/test_x.cpp README.md)
  file(WRITE "${tree}/${f}" "content of ${f}\n")
endforeach()

# Runs the script and sets fp_<module> (and fp_text) in the caller.
macro(fingerprint)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${tree} -DOUTPUT=${out} -P ${SCRIPT}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "CodeFingerprint.cmake failed: ${log}")
  endif()
  file(READ "${out}" fp_text)
  foreach(m common pipeline dem constitutive calibration fem_demo app app/cmd_sample app/cmd_fem
            report)
    string(REPLACE "/" "_" v "${m}")
    if(fp_text MATCHES "{\"${m}\", \"([0-9a-f]+)\", ([0-9]+)}")
      set(fp_${v} "${CMAKE_MATCH_1}")
      set(n_${v} "${CMAKE_MATCH_2}")
    else()
      message(FATAL_ERROR "no fingerprint of '${m}' in:\n${fp_text}")
    endif()
  endforeach()
endmacro()
set(modules common pipeline dem constitutive calibration fem_demo app app_cmd_sample app_cmd_fem
            report)
macro(remember)
  foreach(v IN LISTS modules)
    set(old_${v} "${fp_${v}}")
  endforeach()
endmacro()
# Expects exactly the modules in ARGN (variable spelling: app_cmd_sample) to have changed.
function(expect_changed what)
  foreach(v IN LISTS modules)
    string(LENGTH "${fp_${v}}" len)
    if(NOT len EQUAL 64)
      message(SEND_ERROR "FAILED (${what}): fingerprint of ${v} is '${fp_${v}}'")
    endif()
    if(v IN_LIST ARGN)
      if(fp_${v} STREQUAL old_${v})
        message(SEND_ERROR "FAILED (${what}): the fingerprint of ${v} did not change")
      endif()
    elseif(NOT fp_${v} STREQUAL old_${v})
      message(SEND_ERROR "FAILED (${what}): the fingerprint of ${v} changed")
    endif()
  endforeach()
endfunction()

fingerprint()
remember()
set(first_dem "${fp_dem}")
if(NOT n_common EQUAL 3 OR NOT n_pipeline EQUAL 2 OR NOT n_app EQUAL 2 OR
   NOT n_app_cmd_sample EQUAL 1 OR NOT n_report EQUAL 1)
  message(SEND_ERROR "FAILED: file counts common ${n_common} (3), pipeline ${n_pipeline} (2), "
                     "app ${n_app} (2), app/cmd_sample ${n_app_cmd_sample} (1), report ${n_report} (1)")
endif()
if(fp_app_cmd_sample STREQUAL fp_app_cmd_fem)
  message(SEND_ERROR "FAILED: two subcommands with different files have one fingerprint")
endif()

# An unchanged tree: same fingerprints, and the generated file is not rewritten.
file(TIMESTAMP "${out}" t0 "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -E sleep 1.1)
fingerprint()
file(TIMESTAMP "${out}" t1 "%s")
expect_changed("unchanged tree")
if(NOT t0 STREQUAL t1)
  message(SEND_ERROR "FAILED: the unchanged table was rewritten (${t0} -> ${t1})")
endif()

# Docs, tests, top-level files, hidden files, Python caches and backups are not sources;
# touching a file without changing it changes nothing.
file(APPEND "${tree}/docs/pipeline.md" "more docs\n")
file(APPEND "${tree}/tests/common/test_x.cpp" "// more tests\n")
file(APPEND "${tree}/README.md" "more\n")
file(WRITE "${tree}/dem/.simulation.cpp.swp" "editor state")
file(WRITE "${tree}/dem/simulation.cpp~" "backup")
file(WRITE "${tree}/app/report/__pycache__/make_report.cpython-311.pyc" "bytecode")
file(TOUCH "${tree}/common/log.cpp")
fingerprint()
expect_changed("docs, tests, hidden files")
remember()

# A changed source file changes its module only.
file(APPEND "${tree}/dem/simulation.cpp" "// a faster step\n")
fingerprint()
expect_changed("dem/simulation.cpp edited" dem)
remember()
file(APPEND "${tree}/common/log.hpp" "// a comment\n")
fingerprint()
expect_changed("common/log.hpp edited" common)
remember()
# The orchestrator (common/pipeline.*) is a module of its own, which no job runs.
file(APPEND "${tree}/common/pipeline.cpp" "// a scheduling fix\n")
fingerprint()
expect_changed("common/pipeline.cpp edited" pipeline)
remember()
file(APPEND "${tree}/app/cmd_fem.cpp" "// a new option\n")
fingerprint()
expect_changed("app/cmd_fem.cpp edited" app_cmd_fem)
remember()
file(APPEND "${tree}/app/main.cpp" "// shared by every subcommand\n")
fingerprint()
expect_changed("app/main.cpp edited" app)
remember()
file(APPEND "${tree}/app/report/make_report.py" "# a new figure\n")
fingerprint()
expect_changed("make_report.py edited" report)
remember()

# Adding, removing and renaming files count; a rename keeps the content, not the path.
file(WRITE "${tree}/constitutive/ep2z.cpp" "new law\n")
fingerprint()
expect_changed("constitutive/ep2z.cpp added" constitutive)
remember()
file(REMOVE "${tree}/constitutive/ep2z.cpp")
fingerprint()
expect_changed("constitutive/ep2z.cpp removed" constitutive)
remember()
file(RENAME "${tree}/calibration/envelope.cpp" "${tree}/calibration/envelope_fit.cpp")
fingerprint()
expect_changed("calibration/envelope.cpp renamed" calibration)
remember()
file(WRITE "${tree}/fem_demo/sub/field_output.cpp" "fields\n")
fingerprint()
expect_changed("fem_demo/sub/field_output.cpp added" fem_demo)
remember()

# Undoing an edit restores the fingerprint (content, not time, counts).
file(WRITE "${tree}/dem/simulation.cpp" "content of dem/simulation.cpp\n")
fingerprint()
expect_changed("dem/simulation.cpp restored" dem)
if(NOT fp_dem STREQUAL first_dem)
  message(SEND_ERROR "FAILED: the restored dem/ has not its first fingerprint")
endif()

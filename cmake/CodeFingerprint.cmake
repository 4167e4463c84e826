# Run at build time (cmake -P): writes OUTPUT, the table of code fingerprints compiled into
# common/code_fingerprint.cpp, from the source tree SOURCE_DIR, rewriting it only on change
# so that nothing recompiles needlessly (like cmake/GitVersion.cmake).
#
# A module's fingerprint is the SHA-256 of the lines "<path> <SHA-256 of the file>\n" of its
# source files, sorted by path (relative to SOURCE_DIR): it changes when a file's content
# changes, a file is added, removed or renamed, and with nothing else. No git is involved, so
# a source tarball has the same fingerprints as the checkout it was made from. Files and
# folders whose name starts with '.', __pycache__/, *.pyc and editor backups (*~) are not
# sources. The modules (docs/pipeline.md, "Resuming and skipping"):
#   common, dem, constitutive, calibration, fem_demo   the library folders (common without
#                  common/pipeline.*)
#   pipeline       common/pipeline.* (the orchestrator of `soilprobe run`, which no job runs)
#   app            app/ without its subcommands and app/report/ (main.cpp, shared headers)
#   app/cmd_<name> one subcommand, app/cmd_<name>.cpp
#   report         app/report/ (make_report.py, which `soilprobe report` runs)
# Everything else (docs/, tests/, bench/, configs/, scripts/, the top-level CMake files) is
# in no module: changing it changes no fingerprint.
cmake_minimum_required(VERSION 3.25)
if(NOT SOURCE_DIR OR NOT OUTPUT)
  message(FATAL_ERROR "usage: cmake -DSOURCE_DIR=<tree> -DOUTPUT=<file> -P CodeFingerprint.cmake")
endif()

# The source files below SOURCE_DIR/<dir>, as sorted paths relative to SOURCE_DIR.
function(soilprobe_source_files out dir)
  file(GLOB_RECURSE found LIST_DIRECTORIES false RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/${dir}/*")
  set(kept "")
  foreach(f IN LISTS found)
    if(f MATCHES "(^|/)\\." OR f MATCHES "(^|/)__pycache__/" OR f MATCHES "\\.pyc$" OR f MATCHES "~$")
      continue()
    endif()
    list(APPEND kept "${f}")
  endforeach()
  list(SORT kept)
  set(${out} "${kept}" PARENT_SCOPE)
endfunction()

set(table "")
# Appends the table line of module `name` made of the files `files`.
function(soilprobe_fingerprint name files)
  set(lines "")
  set(n 0)
  foreach(f IN LISTS files)
    file(SHA256 "${SOURCE_DIR}/${f}" h)
    string(APPEND lines "${f} ${h}\n")
    math(EXPR n "${n} + 1")
  endforeach()
  string(SHA256 digest "${lines}")
  set(table "${table}{\"${name}\", \"${digest}\", ${n}},\n" PARENT_SCOPE)
endfunction()

foreach(lib common dem constitutive calibration fem_demo)
  soilprobe_source_files(files ${lib})
  if(lib STREQUAL "common")
    # The orchestrator of `soilprobe run` (common/pipeline.*) is its own module: no job runs
    # it, so a change to it must not rerun the jobs of an existing study.
    set(orchestrator "")
    foreach(f IN LISTS files)
      if(f MATCHES "^common/pipeline\\.")
        list(APPEND orchestrator "${f}")
      endif()
    endforeach()
    list(REMOVE_ITEM files ${orchestrator})
    soilprobe_fingerprint(pipeline "${orchestrator}")
  endif()
  soilprobe_fingerprint(${lib} "${files}")
endforeach()

soilprobe_source_files(app_files app)
set(shared "")
set(report "")
set(commands "")
foreach(f IN LISTS app_files)
  if(f MATCHES "^app/report/")
    list(APPEND report "${f}")
  elseif(f MATCHES "^app/(cmd_[^/]+)\\.cpp$")
    list(APPEND commands "${CMAKE_MATCH_1}")
  else()
    list(APPEND shared "${f}")
  endif()
endforeach()
soilprobe_fingerprint(app "${shared}")
foreach(c IN LISTS commands)
  soilprobe_fingerprint(app/${c} "app/${c}.cpp")
endforeach()
soilprobe_fingerprint(report "${report}")

file(WRITE "${OUTPUT}.new"
  "// Generated at build time by cmake/CodeFingerprint.cmake: do not edit.\n"
  "// {module, SHA-256 of its source files, number of files}\n"
  "${table}")
file(COPY_FILE "${OUTPUT}.new" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.new")

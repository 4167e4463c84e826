#!/usr/bin/env bash
# Configures and builds soilprobe into build/ (or $SOILPROBE_BUILD_DIR), after installing
# missing dependencies. Extra arguments go to the CMake configure step.
#
# SOILPROBE_PGO=1: a profile-guided build of the DEM library (GCC; docs/building.md). The
# first pass builds an instrumented soilprobe-bench and runs the DEM step benchmarks once
# (about a minute; with SOILPROBE_BENCH_SAMPLE set, on that sample too), the second rebuilds
# the library with the profile. Without it the build is the ordinary one (and a folder that
# was built with a profile is reconfigured without).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$top/scripts/install-deps.sh"
build=${SOILPROBE_BUILD_DIR:-$top/build}
jobs=${SOILPROBE_JOBS:-$(nproc)}
export CCACHE_DIR=${CCACHE_DIR:-$top/.cache/ccache}
configure() {
  cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=${SOILPROBE_BUILD_TYPE:-Release} \
    -DSOILPROBE_PGO_DIR="$build/pgo-profile" "$@"
}
if [ "${SOILPROBE_PGO:-0}" = 1 ]; then
  configure "$@" -DSOILPROBE_PGO=generate
  cmake --build "$build" -j "$jobs" --target soilprobe-bench
  rm -rf "$build/pgo-profile"
  echo "build.sh: training the DEM library's profile (BM_DemStep and BM_DemStepTiling at N = 400 and 1600)"
  "$build/bin/soilprobe-bench" --benchmark_filter='BM_DemStep(Sample|Tiling)?/(N:(400|1600)/)?threads:1/' \
    --benchmark_min_time=0.3 > "$build/pgo-training.txt"
  configure "$@" -DSOILPROBE_PGO=use
  # No cached object compiled against an older profile may be reused: compile them afresh.
  CCACHE_DISABLE=1 cmake --build "$build" -j "$jobs" --target soilprobe_dem
else
  configure "$@" -DSOILPROBE_PGO=
fi
cmake --build "$build" -j "$jobs"

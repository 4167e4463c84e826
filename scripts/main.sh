#!/usr/bin/env bash
# The README's first command: install the dependencies, build, then run the main job
# `soilprobe run` on the built-in default (the 400-polygon sample, DEM biaxial tests at three
# lateral pressures, a 36-direction envelope, calibration of every law, point driver and FE
# runs, the report) into out/ (or the folder given as the first argument).
#
#   bash scripts/main.sh                  # the default study into out/
#   bash scripts/main.sh DIR --quick      # the CI-sized study (a few minutes) into DIR
#   bash scripts/main.sh DIR --config configs/paper-scale.toml
#
# Arguments after the folder go to `soilprobe run`. The run is resumable: rerunning the same
# command skips every finished job, a killed run resumes where it stopped. Progress (per job,
# overall, time left) goes to the console; each job's own log is <folder>/<job>/.log.txt.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$top/scripts/build.sh"
build=${SOILPROBE_BUILD_DIR:-$top/build}
out=${1:-$top/out}
shift || true
"$build/bin/soilprobe" run --out "$out" "$@"
echo "report: $out/report/index.html"

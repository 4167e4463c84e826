#!/usr/bin/env bash
# Interleaved A/B timing of two (or more) soilprobe-bench binaries: on a machine whose speed
# drifts (a shared VM: up to 1.5x over tens of minutes, docs/dem-engine.md "Performance"), a
# change is judged by running the binaries in turn, round after round, and comparing them
# round by round, never by two runs an hour apart.
#
#   bash scripts/bench-ab.sh ROUNDS FILTER BIN_A BIN_B [BIN_C ...]
#   bash scripts/bench-ab.sh 3 'BM_DemStep/N:(400|1600)/threads:1/' /tmp/bench-old build/bin/soilprobe-bench
#
# Prints one line per binary and benchmark with the real time of every round (in the
# benchmark's unit). SOILPROBE_BENCH_SAMPLE (a `soilprobe sample` folder) is passed through
# for BM_DemStepSample, and so is OMP_WAIT_POLICY: leave it unset on an idle machine (with
# `passive` every barrier of a two-thread step sleeps and wakes, ~40 us each on a VM) and set
# it to passive only when the cores are shared (docs/dem-engine.md, "Performance").
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 ROUNDS FILTER BIN_A BIN_B [BIN_C ...]" >&2
  exit 2
fi
rounds=$1 filter=$2
shift 2
for bin in "$@"; do
  [ -x "$bin" ] || { echo "$0: $bin is not an executable" >&2; exit 2; }
done
for ((r = 1; r <= rounds; ++r)); do
  for bin in "$@"; do
    "$bin" --benchmark_filter="$filter" --benchmark_min_time=0.4 2>/dev/null |
      awk -v b="$bin" '/^BM_/ {print b, $1, $2}'
  done
done | awk '{k = $1 " " $2; t[k] = t[k] " " $3} END {for (k in t) print k ":" t[k]}' | sort -k2

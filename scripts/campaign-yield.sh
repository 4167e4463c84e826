#!/usr/bin/env bash
# Keep a long campaign (process group PGID) out of the way of builds and tests on a shared
# 2-core machine: SIGSTOP the whole group while CI (scripts/test.sh), a compiler, ctest or
# a hold file is present; SIGCONT when they are gone. Every stop and continue is logged
# (epoch seconds), so the paused time can be subtracted from the campaign's wall time (how
# the paper-scale times of docs/pipeline.md were measured on a machine also used to build).
#
#   setsid soilprobe run --config configs/paper-scale.toml --out out/paper > out/paper.log 2>&1 &
#   setsid bash scripts/campaign-yield.sh <pgid of the run> out/paper.pauses &
#   touch /tmp/campaign.hold   # ... a benchmark that needs the machine ...   rm /tmp/campaign.hold
#
# A stopped job's wall clock runs on, so its .job.json "seconds" include the stops inside it;
# its CPU time (cpu_seconds) does not.
pgid=$1 log=$2 hold=${3:-/tmp/campaign.hold}
stopped=0
while kill -0 -- "-$pgid" 2>/dev/null; do
  busy=
  [ -e "$hold" ] && busy=hold
  [ -z "$busy" ] && pgrep -f 'scripts/test\.sh' >/dev/null && busy=ci
  [ -z "$busy" ] && pgrep -x 'cc1plus|ctest|ld|collect2|lto1|lto-wrapper' >/dev/null && busy=build
  if [ -n "$busy" ] && [ $stopped = 0 ]; then
    kill -STOP -- "-$pgid"; stopped=1
    echo "$(date +%s.%N) $(date -u +%FT%TZ) stop $busy" >> "$log"
  elif [ -z "$busy" ] && [ $stopped = 1 ]; then
    kill -CONT -- "-$pgid"; stopped=0
    echo "$(date +%s.%N) $(date -u +%FT%TZ) cont" >> "$log"
  fi
  sleep 3
done
echo "$(date +%s.%N) $(date -u +%FT%TZ) campaign gone" >> "$log"

#!/usr/bin/env bash
# How the biaxial answer depends on the sample's size: samples of N polygons for each seed,
# a biaxial test of each at one lateral pressure under the adopted damping reading, and a
# table of phi, psi, nu, peak q/p and the dashpots' share of the peak q, per N as
# mean +- standard deviation over the seeds (docs/results.md, "Size of the sample").
#
#   bash scripts/size_study.sh OUT [N...]          # default N = 100 400 1600
#   SEEDS="1 2 3" LATERAL=160e3 bash scripts/size_study.sh out/size 100 400
#
# Resumable: a finished sample or test (its summary.json exists) is not run again. The cost
# grows with N: at N = 1600 a sample takes ~20 min and a test ~12 min of one core.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
exe=${SOILPROBE:-${SOILPROBE_BUILD_DIR:-$top/build}/bin/soilprobe}
out=${1:?usage: size_study.sh OUT [N...]}
shift
sizes=${*:-100 400 1600}
seeds=${SEEDS:-1 2 3}
lateral=${LATERAL:-160e3}
rate=${RATE:-5e-6}
strain=${AXIAL_STRAIN:-0.05}
mkdir -p "$out"
for n in $sizes; do
  for s in $seeds; do
    d="$out/n$n/s$s"
    [ -f "$d/sample/sample.json" ] || "$exe" sample --n "$n" --seed "$s" --out "$d/sample"
    [ -f "$d/biaxial/summary.json" ] || "$exe" biaxial --state "$d/sample" --lateral "$lateral" \
      --axial-strain "$strain" --strain-rate "$rate" --out "$d/biaxial"
  done
done
/usr/bin/python3 - "$out" $sizes <<'EOF'
import json, os, statistics, sys
out, sizes = sys.argv[1], sys.argv[2:]
keys = [("friction_angle_deg", "phi [deg]", 1), ("dilatancy_angle_deg", "psi [deg]", 1),
        ("poisson_initial", "nu", 1), ("peak_q_over_p", "peak q/p", 1),
        ("viscous_q_share_at_peak", "dashpots' share [%]", 100)]
print("| N | seeds | " + " | ".join(k[1] for k in keys) + " | void ratio at the start |")
print("|---" * (len(keys) + 3) + "|")
def cell(values):
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.3g}"
    return f"{statistics.mean(values):.3g} ± {statistics.stdev(values):.2g}"
for n in sizes:
    base = os.path.join(out, "n" + n)
    rows = []
    for s in sorted(os.listdir(base)) if os.path.isdir(base) else []:
        path = os.path.join(base, s, "biaxial", "summary.json")
        if os.path.exists(path):
            with open(path) as f:
                rows.append(json.load(f))
    cols = [cell([r[k] * scale for r in rows if isinstance(r.get(k), (int, float))]) for k, _, scale in keys]
    voids = cell([r["initial_void_ratio"] for r in rows if "initial_void_ratio" in r])
    print(f"| {n} | {len(rows)} | " + " | ".join(cols) + f" | {voids} |")
EOF

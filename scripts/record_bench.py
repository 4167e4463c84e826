#!/usr/bin/python3
"""Run soilprobe-bench and append its results to the measurement history in bench/results/.

    /usr/bin/python3 scripts/record_bench.py --benchmark_filter='BM_DemStep/N:400/threads:1/' \\
        --benchmark_min_time=0.3 --benchmark_repetitions=5
    /usr/bin/python3 scripts/record_bench.py --from-json run.json --note 'fast state'

Every argument the script does not know (and everything after `--`) goes to soilprobe-bench
unchanged. The benchmark writes its results as Google Benchmark JSON to a temporary file
(`--benchmark_out=... --benchmark_out_format=json`), so its console output, and the log lines
the DEM benchmarks print while they prepare their packings, stay on the terminal and out of
the JSON. `--from-json FILE` reads such a file instead of running anything (the output of
`soilprobe-bench --benchmark_format=json > FILE` works too: log lines before the JSON are
skipped).

Each benchmark run becomes one CSV row

    date,commit,machine,benchmark,value,unit

  date       when the benchmark ran, UTC, ISO 8601 (the JSON's own date when it has one)
  commit     `git rev-parse HEAD` of this checkout (`--commit` to override)
  machine    CPU model and counts from /proc/cpuinfo, the L2 and L3 sizes from sysfs, and
             `--note` (e.g. the state of a shared VM); `--machine` replaces it all
  benchmark  the benchmark's name as Google Benchmark prints it (aggregates keep their
             suffix, e.g. BM_DemStep/N:400/threads:1/real_time_median); `--cpu-time` adds
             a row NAME#cpu_time, `--counter C[:UNIT]` a row NAME#C for a user counter
  value      the real time (or the counter) as reported
  unit       the benchmark's time unit (ns, us, ms, s); "fraction" for a coefficient of
             variation; the given UNIT (default "1") for a counter

With repetitions, only the aggregates (mean, median, stddev, cv) are recorded unless
`--all-runs` is given. Rows go to bench/results/<module>.csv by the benchmark's name (dem,
constitutive, calibration, fem, common; other.csv for a name not listed below), or all to
`--csv FILE`. A new file gets the header; an existing one must have it.

Python 3 standard library only. docs/performance.md explains the files.
"""

import argparse
import csv
import datetime
import json
import os
import subprocess
import sys
import tempfile

COLUMNS = ["date", "commit", "machine", "benchmark", "value", "unit"]

# Which results file a benchmark belongs to, by the prefix of its name (first match wins).
ROUTES = [
    ("BM_DemStep", "dem"),
    ("BM_NarrowPhase", "dem"),
    ("BM_ConvexOverlap", "dem"),
    ("BM_PlaceVertices", "dem"),
    ("BM_BroadPhase", "dem"),
    ("BM_VoronoiCells", "dem"),
    ("BM_LawUpdate", "constitutive"),
    ("BM_VonWolffersdorffRate", "constitutive"),
    ("BM_DirectUpdate", "constitutive"),
    ("BM_UmatAbi", "constitutive"),
    ("BM_ExternalUmat", "constitutive"),
    ("BM_DriverBiaxialStep", "constitutive"),
    ("BM_LocalEnvelopeFit", "calibration"),
    ("BM_LawCostEvaluation", "calibration"),
    ("BM_VonWolffersdorffCalibration", "calibration"),
    ("BM_Fem", "fem"),
    ("BM_VoigtRoundTrip", "common"),
]

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def module_of(name):
    for prefix, module in ROUTES:
        if name.startswith(prefix):
            return module
    return "other"


def parse_json_text(text, where):
    """The Google Benchmark JSON object in `text`, skipping anything printed before it."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        pass
    decoder = json.JSONDecoder()
    start = 0
    while True:
        i = text.find("{", start)
        if i < 0:
            break
        if i == 0 or text[i - 1] == "\n":
            try:
                obj, _ = decoder.raw_decode(text, i)
                if isinstance(obj, dict) and "benchmarks" in obj:
                    return obj
            except json.JSONDecodeError:
                pass
        start = i + 1
    sys.exit(f"record_bench.py: {where}: no Google Benchmark JSON object found")


def utc_date(context):
    """The date of the run: the JSON context's date in UTC, else now."""
    text = context.get("date") if isinstance(context, dict) else None
    if text:
        try:
            d = datetime.datetime.fromisoformat(text)
            if d.tzinfo is not None:
                return d.astimezone(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        except ValueError:
            pass
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def git_commit():
    try:
        head = subprocess.run(["git", "-C", TOP, "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""
    dirty = subprocess.run(["git", "-C", TOP, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    if dirty:
        print("record_bench.py: warning: the checkout has uncommitted changes; the commit "
              "column names HEAD", file=sys.stderr)
    return head


def cache_size(level):
    """The size of the first cache of `level` of CPU 0 from sysfs, e.g. '512K', or None."""
    base = "/sys/devices/system/cpu/cpu0/cache"
    try:
        entries = sorted(os.listdir(base))
    except OSError:
        return None
    for entry in entries:
        try:
            with open(os.path.join(base, entry, "level")) as f:
                if int(f.read().strip()) != level:
                    continue
            with open(os.path.join(base, entry, "type")) as f:
                if f.read().strip() not in ("Unified", "Data"):
                    continue
            with open(os.path.join(base, entry, "size")) as f:
                return f.read().strip()
        except (OSError, ValueError):
            continue
    return None


def machine_description(note):
    """CPU model, family and model numbers, CPU and core counts, L2 and L3 sizes."""
    fields = {}
    processors = 0
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, sep, value = line.partition(":")
                if not sep:
                    continue
                key, value = key.strip(), value.strip()
                if key == "processor":
                    processors += 1
                fields.setdefault(key, value)
    except OSError:
        pass
    parts = [fields.get("model name", "unknown CPU")]
    if "cpu family" in fields and "model" in fields:
        parts.append(f"family {fields['cpu family']} model {fields['model']}")
    cpus = processors or os.cpu_count() or 0
    parts.append(f"{cpus} logical CPUs")
    if "cpu cores" in fields:
        parts.append(f"{fields['cpu cores']} cores per socket")
    for level in (2, 3):
        size = cache_size(level)
        if size:
            parts.append(f"L{level} {size}")
    if note:
        parts.append(note)
    return "; ".join(parts)


def rows_of(data, date, commit, machine, cpu_time, counters, all_runs):
    benchmarks = data.get("benchmarks", [])

    def run_name(b):
        if b.get("run_name"):
            return b["run_name"]
        name = b.get("name", "")
        if b.get("run_type") == "aggregate" and b.get("aggregate_name"):
            suffix = "_" + b["aggregate_name"]
            if name.endswith(suffix):
                return name[: -len(suffix)]
        return name

    # The runs that have aggregates (repetitions): their single runs are left out.
    aggregated = {run_name(b) for b in benchmarks if b.get("run_type") == "aggregate"}
    rows = []
    for b in benchmarks:
        name = b.get("name", "")
        if b.get("error_occurred"):
            print(f"record_bench.py: {name}: skipped ({b.get('error_message', 'error')})",
                  file=sys.stderr)
            continue
        if (not all_runs and b.get("run_type") != "aggregate" and run_name(b) in aggregated):
            continue
        unit = b.get("time_unit", "ns")
        if b.get("aggregate_unit") == "percentage":
            unit = "fraction"
        if "real_time" in b:
            rows.append([date, commit, machine, name, format(b["real_time"], ".6g"), unit])
        if cpu_time and "cpu_time" in b:
            rows.append([date, commit, machine, name + "#cpu_time", format(b["cpu_time"], ".6g"),
                         unit])
        for counter, counter_unit in counters:
            if counter in b:
                rows.append([date, commit, machine, name + "#" + counter,
                             format(b[counter], ".6g"), counter_unit])
    return rows


def append(path, rows):
    exists = os.path.exists(path) and os.path.getsize(path) > 0
    if exists:
        with open(path, newline="") as f:
            header = next(csv.reader(f), None)
        if header != COLUMNS:
            sys.exit(f"record_bench.py: {path}: header {header} is not {COLUMNS}")
    else:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "a", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        if not exists:
            w.writerow(COLUMNS)
        w.writerows(rows)


def main(argv):
    parser = argparse.ArgumentParser(
        description="Run soilprobe-bench and append its results to bench/results/*.csv.",
        epilog="Unknown arguments go to soilprobe-bench.", allow_abbrev=False)
    parser.add_argument("--executable", help="the benchmark binary (default: "
                        "$SOILPROBE_BUILD_DIR/bin/soilprobe-bench or build/bin/soilprobe-bench)")
    parser.add_argument("--from-json", metavar="FILE", help="read this JSON instead of running")
    parser.add_argument("--csv", metavar="FILE", help="append every row to this file")
    parser.add_argument("--results-dir", metavar="DIR", default=os.path.join(TOP, "bench", "results"),
                        help="where the per-module files are (default bench/results)")
    parser.add_argument("--note", default="", help="appended to the machine description")
    parser.add_argument("--machine", help="the whole machine description instead of /proc/cpuinfo's")
    parser.add_argument("--commit", help="the commit instead of `git rev-parse HEAD`")
    parser.add_argument("--cpu-time", action="store_true", help="also record the CPU time")
    parser.add_argument("--counter", action="append", default=[], metavar="NAME[:UNIT]",
                        help="also record this user counter (repeatable)")
    parser.add_argument("--all-runs", action="store_true",
                        help="with repetitions, record every run, not only the aggregates")
    parser.add_argument("--dry-run", action="store_true", help="print the rows, write nothing")
    if "--" in argv:
        k = argv.index("--")
        own, extra = parser.parse_known_args(argv[:k])
        extra += argv[k + 1:]
    else:
        own, extra = parser.parse_known_args(argv)

    if own.from_json:
        if extra:
            sys.exit(f"record_bench.py: --from-json takes no benchmark arguments: {extra}")
        with open(own.from_json) as f:
            data = parse_json_text(f.read(), own.from_json)
    else:
        exe = own.executable or os.path.join(
            os.environ.get("SOILPROBE_BUILD_DIR") or os.path.join(TOP, "build"), "bin",
            "soilprobe-bench")
        if not os.access(exe, os.X_OK):
            sys.exit(f"record_bench.py: {exe} is not an executable (build first: bash scripts/build.sh)")
        if any(a.startswith("--benchmark_out") for a in extra):
            sys.exit("record_bench.py: --benchmark_out is set by this script")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bench.json")
            rc = subprocess.call([exe, *extra, "--benchmark_out=" + out,
                                  "--benchmark_out_format=json"])
            if rc != 0:
                sys.exit(f"record_bench.py: {exe} exited with {rc}; nothing recorded")
            with open(out) as f:
                data = parse_json_text(f.read(), out)

    counters = []
    for c in own.counter:
        name, _, unit = c.partition(":")
        counters.append((name, unit or "1"))
    date = utc_date(data.get("context", {}))
    commit = own.commit if own.commit is not None else git_commit()
    machine = own.machine if own.machine is not None else machine_description(own.note)
    rows = rows_of(data, date, commit, machine, own.cpu_time, counters, own.all_runs)
    if not rows:
        sys.exit("record_bench.py: no benchmark results to record")

    by_file = {}
    for row in rows:
        path = own.csv or os.path.join(own.results_dir, module_of(row[3]) + ".csv")
        by_file.setdefault(path, []).append(row)
    for path, file_rows in by_file.items():
        if own.dry_run:
            w = csv.writer(sys.stdout, lineterminator="\n")
            print(f"# {path}")
            w.writerows(file_rows)
        else:
            append(path, file_rows)
            shown = os.path.relpath(path)
            print(f"record_bench.py: {len(file_rows)} row(s) appended to "
                  f"{path if shown.startswith('..') else shown}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

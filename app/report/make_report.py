#!/usr/bin/python3
"""The soilprobe comparison report: one self-contained report/index.html for a run folder.

Called by `soilprobe report --run DIR --out DIR/report` (app/cmd_report.cpp), usually as the
last stage of `soilprobe run`. It reads only files that soilprobe wrote (their column names
are those of common/response_schema.hpp, the JSON members those of calibration/params_file.cpp)
and draws every figure with matplotlib (Debian's python3-matplotlib), embedding the PNGs as
data: URIs so the page opens from disk without a network.

Provenance: every section lists the files its numbers come from, each with the tool version,
date and SHA-256 recorded in the file itself; the last section lists every file read with the
full command line that wrote it, and every pipeline job with its run time.

A section whose inputs are absent says what is missing and which stage writes it, instead of
failing: the report grows with the pipeline. A section that fails on malformed input shows the
error in the page (and on stderr) and the rest of the report is still written; the number of
such failures is in <body data-section-errors="N"> so tests can assert it is zero.

The paper's values are shown BESIDE ours, each with the section of the paper it comes from;
they are never used to compute anything.
"""
import argparse
import base64
import errno
import glob
import hashlib
import html
import io
import json
import math
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's reference values (Alonso-Marroquin & Herrmann), with the section they come from.
# Section numbers follow the paper's order (I Introduction, II Homogenization, III Incremental
# theory, IV Discrete model, V Simulation results, VI Instabilities).
PAPER = {
    "edges_mean": ("6", "Sec. IV.A Generation of polygons"),
    "edges_4_8_fraction": ("0.987", "Sec. IV.A Generation of polygons"),
    "area_mean": ("1 (mean area l^2)", "Sec. IV.A Generation of polygons"),
    "area_variance": ("0.36 (stated as 0.36 l^2)", "Sec. IV.A Generation of polygons"),
    "void_ratio": ("~0.22 (tests); 0.15 reachable, 0.28 maximal",
                   "Sec. IV.D Sample preparation, Sec. V Simulation results"),
    "friction_angle_deg": ("30-40", "Sec. IV.C Molecular dynamics simulation"),
    "dilatancy_angle_deg": ("10-20", "Sec. IV.C Molecular dynamics simulation"),
    "poisson_initial": ("0.07", "Sec. IV.C Molecular dynamics simulation"),
    "peak_q_over_p": ("0.90 with q = s1 - s2 (0.45 in this toolkit's q) on the failure line at p = 160 kPa",
                      "Sec. VI Instabilities, Eq. (fline) with q_c = 0.78 MPa, beta = 0.92"),
    "viscous_q_share_at_peak": ("~0 (t0 long enough for a quasi-static response)",
                                "Sec. IV.C Molecular dynamics simulation"),
    "h0": ("14.5 +- 0.05 (units not stated; MPa if p0 = 1 MPa is meant)", "Sec. VI Instabilities, Eq. (hardening2)"),
    "q0": ("0.85 +- 0.05 (units not stated; MPa if p0 = 1 MPa is meant)", "Sec. VI Instabilities, Eq. (hardening2)"),
    "eta": ("2.7 +- 0.04", "Sec. VI Instabilities, Eq. (hardening2)"),
    "vartheta": ("0.99 +- 0.02", "Sec. VI Instabilities, Eq. (hardening2)"),
    "q_c": ("0.78 +- 0.03 MPa (p0 = 1 MPa)", "Sec. VI Instabilities, Eq. (fline)"),
    "beta": ("0.92 +- 0.02", "Sec. VI Instabilities, Eq. (fline)"),
    "d2W": ("> 0 for q/p <= 0.7; < 0 for 27 < theta < 36 deg and 206 < theta < 225 deg at q/p = 0.8",
            "Sec. VI Instabilities, Fig. d2W"),
    "superposition": ("Delta eps -> 3e-7 as the step -> 0 (quasi-static error 3e-4)",
                      "Sec. V.A Superposition principle"),
    "envelope": ("elasto-plastic (two ellipse pieces) fits better than hypoplastic (one ellipse)",
                 "Sec. V.B Incremental response"),
    "yield": ("no sharp yield point except in the loading direction (45 deg)",
              "Sec. V.C Yield function"),
}

# Every file any section read: relative path -> provenance dict (or None). Filled by Sources.
ALL_FILES = {}


class Sources:
    """Collects the provenance of every file a section reads."""

    def __init__(self, run):
        self.run = run
        self.files = []

    def add(self, path):
        rel = os.path.relpath(path, self.run)
        if rel not in self.files:
            self.files.append(rel)
        if rel not in ALL_FILES:
            ALL_FILES[rel] = (read_provenance(path), sha256(path))

    def html(self):
        if not self.files:
            return ""
        rows = "".join(
            f"<li><code>{html.escape(rel)}</code>: {html.escape(short_provenance(rel))}</li>"
            for rel in self.files)
        return (f"<details class='prov'><summary>provenance: the numbers above come from "
                f"{len(self.files)} file(s)</summary><ul>{rows}</ul></details>")


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


def read_provenance(path):
    """The provenance record of a soilprobe file: a CSV's first line or a JSON's member."""
    try:
        if path.endswith(".csv"):
            with open(path) as f:
                first = f.readline()
            if first.startswith("# provenance: "):
                return json.loads(first[len("# provenance: "):])
        elif path.endswith(".json"):
            with open(path) as f:
                j = json.load(f)
            if isinstance(j, dict):
                return j.get("provenance")
    except (OSError, ValueError):
        pass
    return None


def short_provenance(rel):
    prov, digest = ALL_FILES[rel]
    if not prov:
        return f"sha256 {digest[:16]}... (no provenance record)"
    return (f"{prov.get('tool', '?')} {prov.get('version', '?')}, {prov.get('date', '?')}, "
            f"seed {prov.get('seed', '?')}, sha256 {digest[:16]}...")


def read_csv(path):
    """A soilprobe CSV as {column: [floats]}."""
    cols, data = None, []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            if cols is None:
                cols = line.split(",")
                continue
            data.append([float(x) for x in line.split(",")])
    if cols is None:
        raise ValueError(f"{path}: no header row")
    return {c: [row[i] for row in data] for i, c in enumerate(cols)}


def read_json(path):
    with open(path) as f:
        return json.load(f)


def figure_html(fig, caption):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return (f"<figure><img alt='{html.escape(caption)}' src='data:image/png;base64,{data}'/>"
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def table_html(header, rows):
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(fmt(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        if v == 0 or (1e-3 <= abs(v) < 1e5):
            return f"{v:.4g}"
        return f"{v:.3e}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    return str(v)


def implausible(key, value):
    """Why `value` of the quantity `key` cannot be a physical result, or None. The report
    prints the value with this reason beside it instead of silently."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    if not math.isfinite(value):
        return "not finite"
    # The biaxial summaries' ratio is the in-plane -d(eps_l)/d(eps_a): for a plane-strain
    # solid nu/(1 - nu), in (0, 1); a law's own (3D) Poisson ratio lies in (0, 0.5).
    if key == "poisson_initial" and not 0 < value < 1:
        return "outside (0, 1), the range of the in-plane ratio"
    if key == "nu" and not 0 < value < 0.5:
        return "outside (0, 0.5)"
    if key == "friction_angle_deg" and value <= 0:
        return "not positive"
    if key == "dilatancy_angle_deg" and value <= 0:
        return "not positive: the test never dilated"
    if key == "tolerance" and value <= 0:
        return "a verdict made with zero tolerance"
    # The dashpots' share of a DEM test's peak q (dem/rve.hpp StressParts): a quasi-static
    # test's stress is its springs'; at the adopted damping and rate the share is ~0.2 %.
    if key == "viscous_q_share_at_peak" and abs(value) > 0.01:
        return "the dashpots carry over 1 % of q: not a quasi-static stress"
    return None


def flagged(key, value, text=None):
    """`text` (default: the formatted value) with the reason it is implausible, if any."""
    shown = fmt(value) if text is None else text
    why = implausible(key, value)
    return shown if why is None else f"{shown} [implausible: {why}]"


def missing(what):
    return f"<p class='missing'>Not in this run: {html.escape(what)}.</p>"


def paper_note(key):
    value, where = PAPER[key]
    return f"<p class='ref'>Paper: {html.escape(value)} ({html.escape(where)}).</p>"


def params_file(run):
    """calibration/params.json (or None)."""
    path = os.path.join(run, "calibration", "params.json")
    return (path, read_json(path)) if os.path.exists(path) else (None, None)


def param_value(summary, name):
    """(value, std_error) of a named parameter of a FitSummary JSON, or (None, None). A
    standard error that the file carries as null (a rank-deficient or NaN covariance) comes
    back as NaN, so that pm() flags it."""
    for p in (summary or {}).get("parameters", []):
        if p.get("name") == name:
            err = p.get("std_error")
            if err is None and "std_error" in p:
                err = float("nan")
            return p.get("value"), err
    return None, None


def pm(value, err, scale=1.0, unit=""):
    if value is None:
        return "-"
    s = fmt(value / scale)
    if err is not None:
        if isinstance(err, float) and not math.isfinite(err):
            s += " +- ? [implausible: no standard error (rank-deficient or NaN covariance)]"
        else:
            s += " +- " + fmt(err / scale)
    return s + (" " + unit if unit else "")


def pm_both_q(value, err, scale=1.0, unit=""):
    """A value proportional to q, in this toolkit's q = (sigma1 - sigma2)/2 and as the
    paper's results use it, q = sigma1 - sigma2 (twice ours; docs/design.md, "The q of the
    paper's results"), so that it can be read beside the paper's figure."""
    if value is None:
        return "-"
    doubled = None if err is None else 2 * err
    return (f"{pm(value, err, scale, unit)} with q = (s1 - s2)/2; "
            f"{pm(2 * value, doubled, scale, unit)} with the paper's q = s1 - s2")


def _globs(run, pattern):
    """The files of a pattern below run; a dem/ or sample/ pattern also matches the per-sample
    folders s<seed>/dem/..., s<seed>/sample/... of `soilprobe run --samples K`."""
    paths = glob.glob(os.path.join(run, pattern))
    if pattern.startswith(("dem/", "sample/")):
        paths += glob.glob(os.path.join(run, "s[0-9]*", pattern))
    return sorted(set(paths))


def _series(run, pattern):
    """{label: (path, table)} for every CSV matching the glob below run."""
    found = {}
    for path in _globs(run, pattern):
        label = os.path.relpath(os.path.dirname(path), run)
        try:
            found[label] = (path, read_csv(path))
        except (OSError, ValueError) as e:
            print(f"report: skipping {path}: {e}", file=sys.stderr)
    return found


# --------------------------------------------------------------------------------------
# The incremental forms (calibration/incremental_forms.hpp), for smooth fit curves
# --------------------------------------------------------------------------------------

def ep_strain(params, theta, amp):
    """Elasto-plastic: de = M ds + (1/h) <cos(theta - phi)> (cos psi, sin psi) |ds|."""
    g = {p["name"]: p["value"] for p in params}
    s = (math.cos(theta), math.sin(theta))
    load = max(0.0, math.cos(theta - g["phi"])) / g["h"]
    de = g["M11"] * s[0] + g["M12"] * s[1] + load * math.cos(g["psi"])
    dg = g["M12"] * s[0] + g["M22"] * s[1] + load * math.sin(g["psi"])
    return amp * de, amp * dg


def hypo_curve(params, amp, n=720):
    """Hypoplastic: ds = L de + N |de|. The strain envelope of stress probes of size amp is
    traced by the strain direction u: de = amp u / |L u + N| (its stress lies on the circle)."""
    g = {p["name"]: p["value"] for p in params}
    xs, ys = [], []
    for k in range(n + 1):
        a = 2 * math.pi * k / n
        u = (math.cos(a), math.sin(a))
        v = (g["L11"] * u[0] + g["L12"] * u[1] + g["N1"], g["L21"] * u[0] + g["L22"] * u[1] + g["N2"])
        norm = math.hypot(*v)
        if norm <= 0:
            continue
        xs.append(amp * u[0] / norm)
        ys.append(amp * u[1] / norm)
    return xs, ys


def local_fits(run):
    """[(envelope index, entry of params.json local_fits, rows of local_fit.csv)], or []."""
    path, params = params_file(run)
    csv_path = os.path.join(run, "calibration", "local_fit.csv")
    if not params or "local_fits" not in params:
        return [], None, None
    table = read_csv(csv_path) if os.path.exists(csv_path) else None
    out = []
    for k, entry in enumerate(params["local_fits"]):
        rows = None
        if table:
            idx = [i for i, e in enumerate(table["envelope"]) if int(e) == k]
            rows = {c: [table[c][i] for i in idx] for c in table}
        out.append((k, entry, rows))
    return out, path, (csv_path if table else None)


# --------------------------------------------------------------------------------------
# Sections
# --------------------------------------------------------------------------------------

def section_sample(run):
    src = Sources(run)
    paths = _globs(run, "sample/sample.json")
    out = "<h2 id='sample'>Sample</h2>"
    if not paths:
        return out + missing("sample/sample.json (stage sample)")
    samples = []
    for path in paths:
        src.add(path)
        samples.append((os.path.relpath(os.path.dirname(path), run), read_json(path)))
    rows = []
    for key, label in [("particles", "polygons"), ("void_ratio", "void ratio"),
                       ("edges_mean", "mean number of edges"),
                       ("edges_4_8_fraction", "fraction with 4-8 edges"),
                       ("area_mean", "mean area / l^2"), ("area_variance", "area variance / l^4")]:
        if any(key in s for _, s in samples):
            ref, where = PAPER.get(key, ("", ""))
            rows.append([label] + [s.get(key) for _, s in samples] + [ref, where])
    return out + table_html(["quantity"] + [f"this run: {n}" for n, _ in samples] + ["paper", "paper section"],
                            rows) + src.html()


def _lateral_label(label):
    return label.rstrip("/").split("/")[-1]


def section_biaxial(run):
    src = Sources(run)
    out = "<h2 id='biaxial'>Biaxial tests: DEM, point driver and FE</h2>"
    groups = [("DEM", "dem/biaxial/*/biaxial.csv", "-", 2.2),
              ("driver", "driver/*/*/biaxial.csv", "--", 1.3),
              ("FE", "fem/*/*/biaxial.csv", ":", 1.8)]
    by_lateral = {}
    for kind, pattern, style, width in groups:
        for label, (path, t) in _series(run, pattern).items():
            if "axial_strain" in t and "q_over_p" in t and "e" in t:
                if kind == "DEM":
                    name = "DEM" + (" " + label.split("/")[0] if label.startswith("s") else "")
                else:
                    name = f"{kind} {label.split('/')[1]}"
                by_lateral.setdefault(_lateral_label(label), []).append((name, style, width, t))
                src.add(path)
    if not by_lateral:
        return out + missing("biaxial.csv files (stages dem, drive, fem)")
    have = {k for v in by_lateral.values() for k, *_ in v}
    notes = []
    if not any(k.startswith("DEM") for k in have):
        notes.append("no DEM biaxial test (stage dem, subcommand biaxial)")
    if not any(k.startswith("driver") for k in have):
        notes.append("no point-driver biaxial test (stage drive)")
    if not any(k.startswith("FE") for k in have):
        notes.append("no FE biaxial test (stage fem)")
    laterals = sorted(by_lateral, key=lambda s: float("".join(c for c in s if c.isdigit() or c in ".e-") or 0))
    fig, axes = plt.subplots(len(laterals), 2, figsize=(11, 3.8 * len(laterals)), squeeze=False)
    for r, lat in enumerate(laterals):
        for name, style, width, t in by_lateral[lat]:
            eps = [100 * x for x in t["axial_strain"]]
            axes[r][0].plot(eps, t["q_over_p"], style, lw=width, label=name)
            axes[r][1].plot(eps, [100 * x for x in t["e"]], style, lw=width, label=name)
        axes[r][0].set_ylabel("q/p")
        axes[r][1].set_ylabel("volumetric strain e [%] (compaction > 0)")
        axes[r][0].set_title(f"lateral pressure {lat}", fontsize=9)
        axes[r][1].set_title(f"lateral pressure {lat}", fontsize=9)
        axes[r][0].legend(fontsize=7)
        for a in axes[r]:
            a.set_xlabel("axial strain [%]")
            a.grid(alpha=0.3)
    out += figure_html(fig, "Stress ratio q/p and volumetric strain e against axial strain: the DEM "
                            "(solid), the calibrated laws in the point driver (dashed) and in the FE "
                            "biaxial test (dotted)")
    if notes:
        out += missing("; ".join(notes))

    rows = []
    for path in sorted(glob.glob(os.path.join(run, "**", "summary.json"), recursive=True)):
        s = read_json(path)
        if s.get("program") != "biaxial":
            continue
        src.add(path)
        # An FE test that ended early says why (at a limit point: where the homogeneous
        # continuum solution stops being unique, docs/fem-demo.md).
        fem = s.get("fem") if isinstance(s.get("fem"), dict) else {}
        ended = ""
        if fem and not fem.get("completed", True):
            reason = str(fem.get("stop_reason", ""))
            ended = reason if fem.get("ended_at_limit_point") else "stopped: " + reason
        rows.append([os.path.relpath(os.path.dirname(path), run), s.get("material", "?"),
                     s.get("lateral_Pa"), flagged("friction_angle_deg", s.get("friction_angle_deg")),
                     flagged("dilatancy_angle_deg", s.get("dilatancy_angle_deg")),
                     flagged("poisson_initial", s.get("poisson_initial")), s.get("peak_q_over_p"),
                     flagged("viscous_q_share_at_peak", s.get("viscous_q_share_at_peak"))
                     if "viscous_q_share_at_peak" in s else "",
                     s.get("quasi_static_ok"), ended])
    if rows:
        rows.append(["paper (DEM)", "dem", "", PAPER["friction_angle_deg"][0], PAPER["dilatancy_angle_deg"][0],
                     PAPER["poisson_initial"][0], "", "", "", ""])
        out += table_html(["run", "material", "lateral [Pa]", "friction angle [deg]",
                           "dilatancy angle [deg]", "initial Poisson ratio", "peak q/p",
                           "dashpots' share of the peak q", "quasi-static check passed",
                           "ended early"], rows)
        out += f"<p class='ref'>Paper values: {html.escape(PAPER['friction_angle_deg'][1])}.</p>"
    return out + src.html()


def section_envelopes(run):
    src = Sources(run)
    out = "<h2 id='envelopes'>Response envelopes and their local fits</h2>"
    fits, ppath, cpath = local_fits(run)
    raw = _series(run, "dem/probe/*/envelope.csv")
    if not fits and not raw:
        return out + missing("envelope.csv files (stage dem, subcommand probe)")
    panels = []  # (title, data table, fit entry or None)
    if fits:
        src.add(ppath)
        if cpath:
            src.add(cpath)
        for k, entry, rows in fits:
            source = entry.get("source", f"envelope {k}")
            full = source if os.path.isabs(source) else os.path.join(run, source)
            if os.path.exists(full):
                src.add(full)
            title = os.path.relpath(os.path.dirname(full), run) if os.path.exists(full) else source
            panels.append((title, rows, entry))
    else:
        out += missing("calibration/params.json local fits (stage calibrate): probes only")
        for label, (path, t) in raw.items():
            src.add(path)
            panels.append((label, t, None))
    cols = min(len(panels), 3)
    nrows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.4 * cols, 4.2 * nrows), squeeze=False)
    table = []
    for k, (title, t, entry) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        if t and t.get("de"):
            ax.plot(t["de"], t["dgamma"], "o", ms=4, color="k", label="DEM probes")
            amp = sum(math.hypot(a, b) for a, b in zip(t["dp_Pa"], t["dq_Pa"])) / len(t["dp_Pa"])
        else:
            amp = None
        if entry and amp:
            ep = entry.get("elasto_plastic", {}).get("parameters", [])
            hy = entry.get("hypoplastic", {}).get("parameters", [])
            if ep:
                th = [2 * math.pi * i / 720 for i in range(721)]
                pts = [ep_strain(ep, a, amp) for a in th]
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color="C0",
                        label="elasto-plastic fit (two ellipse pieces)")
            if hy:
                xs, ys = hypo_curve(hy, amp)
                ax.plot(xs, ys, "--", color="C3", label="hypoplastic fit (one ellipse)")
            e_p, h_p = entry.get("elasto_plastic", {}), entry.get("hypoplastic", {})
            table.append([title, entry.get("p_Pa"), entry.get("q_Pa"), len(t["de"]),
                          e_p.get("rms_residual"), h_p.get("rms_residual"), e_p.get("aic"), h_p.get("aic"),
                          entry.get("better"), entry.get("akaike_weight_elasto_plastic")])
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("de")
        ax.set_ylabel("dgamma")
        ax.axis("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    for k in range(len(panels), nrows * cols):
        axes[k // cols][k % cols].axis("off")
    out += figure_html(fig, "Strain response envelopes (DEM probes, dots) with the elasto-plastic "
                            "(two ellipse pieces, solid) and hypoplastic (one ellipse, dashed) fits")
    if table:
        out += table_html(["envelope", "p [Pa]", "q [Pa]", "directions", "rms e-p", "rms hypo",
                           "AIC e-p", "AIC hypo", "better", "Akaike weight e-p"], table)
    out += paper_note("envelope")
    return out + src.html()


def section_plastic_modulus(run):
    src = Sources(run)
    out = "<h2 id='hpq'>Plastic modulus h(p, q)</h2>"
    ppath, params = params_file(run)
    fits, _, _ = local_fits(run)
    if not params or "plastic_modulus" not in params:
        known = sum(1 for _, e, _ in fits if "p_Pa" in e)
        return out + missing(f"the h(p,q) fit (stage calibrate needs envelopes at >= 5 stress states; "
                             f"this run has {known} with a known state)") + paper_note("h0")
    src.add(ppath)
    pm_fit = params["plastic_modulus"]
    csv_path = os.path.join(run, "calibration", "plastic_modulus_fit.csv")
    if os.path.exists(csv_path):
        src.add(csv_path)
        t = read_csv(csv_path)
        fig, ax = plt.subplots(figsize=(6, 4))
        eta = [q / p for p, q in zip(t["p_Pa"], t["q_Pa"])]
        ax.semilogy(eta, t["h_Pa"], "o", label="local elasto-plastic fits")
        ax.semilogy(eta, [max(v, 1e-30) for v in t["h_fit_Pa"]], "x", label="h(p,q) fit")
        ax.set_xlabel("q/p")
        ax.set_ylabel("h [Pa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        out += figure_html(fig, "Plastic modulus of the local fits and the power law h = h0 [1 - (q/q0)(p0/p)^theta]^eta")
    rows = []
    for name, unit, scale, key in [("h0", "MPa", 1e6, "h0"), ("q0", "MPa", 1e6, "q0"),
                                   ("eta", "", 1.0, "eta"), ("vartheta", "", 1.0, "vartheta")]:
        v, e = param_value(pm_fit, name)
        rows.append([name, pm(v, e, scale, unit), PAPER[key][0], PAPER[key][1]])
    out += table_html(["parameter", "this run", "paper", "paper section"], rows)
    out += "<p class='ref'>h0 and q0 are fitted in Pa (reference pressure p0 of `calibrate --p0`, default 1 MPa) and shown in MPa.</p>"
    return out + src.html()


def section_failure_line(run):
    src = Sources(run)
    out = "<h2 id='failure'>Failure line</h2>"
    ppath, params = params_file(run)
    if not params or "failure_line" not in params:
        n = len(_globs(run, "dem/biaxial/*/biaxial.csv"))
        return out + missing(f"the failure-line fit (stage calibrate needs DEM biaxial tests at >= 3 "
                             f"lateral pressures; this run has {n})") + paper_note("q_c")
    src.add(ppath)
    fl = params["failure_line"]
    csv_path = os.path.join(run, "calibration", "failure_line_fit.csv")
    if os.path.exists(csv_path):
        src.add(csv_path)
        t = read_csv(csv_path)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot([p / 1e3 for p in t["p_Pa"]], [q / 1e3 for q in t["q_Pa"]], "o", label="DEM biaxial peaks")
        qc, _ = param_value(fl, "q_c")
        beta, _ = param_value(fl, "beta")
        p0 = fl.get("p0_Pa", 1e6)
        if qc is not None and beta is not None:
            pmax = max(t["p_Pa"]) * 1.2
            ps = [pmax * i / 100 for i in range(1, 101)]
            ax.plot([p / 1e3 for p in ps], [qc * (p / p0) ** beta / 1e3 for p in ps], "-",
                    label="q = q_c (p/p0)^beta")
        ax.set_xlabel("p [kPa]")
        ax.set_ylabel("q [kPa]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        out += figure_html(fig, "Peak states of the DEM biaxial tests and the failure line")
    v, e = param_value(fl, "q_c")
    b, be = param_value(fl, "beta")
    out += table_html(["parameter", "this run", "paper", "paper section"],
                      [["q_c", pm(v, e, 1e6, "MPa"), PAPER["q_c"][0], PAPER["q_c"][1]],
                       ["beta", pm(b, be), PAPER["beta"][0], PAPER["beta"][1]]])
    return out + src.html()


def _sectors(stab, k):
    """Negative sectors (deg) of state k of a second_order_work member, or []."""
    try:
        return stab["states"][k].get("negative_sectors_deg", [])
    except (KeyError, IndexError, TypeError):
        return []


def section_second_order_work(run):
    src = Sources(run)
    out = "<h2 id='d2w'>Second-order work d2W (Hill's stability criterion)</h2>"
    fits, ppath, cpath = local_fits(run)
    _, params = params_file(run)
    raw = _series(run, "dem/probe/*/envelope.csv")
    if not fits and not raw:
        return out + missing("envelope.csv files (stage dem, subcommand probe)") + paper_note("d2W")
    panels = []
    if fits:
        src.add(ppath)
        if cpath:
            src.add(cpath)
        known = 0
        for k, entry, rows in fits:
            j = known if "p_Pa" in entry else None
            if j is not None:
                known += 1
            title = os.path.relpath(os.path.dirname(os.path.join(run, entry.get("source", ""))), run)
            panels.append((title, rows, entry, j))
    else:
        for label, (path, t) in raw.items():
            src.add(path)
            panels.append((label, t, None, None))
    stab = (params or {}).get("second_order_work", {})
    cols = min(len(panels), 3)
    nrows = math.ceil(len(panels) / cols)
    fig = plt.figure(figsize=(4.4 * cols, 4.4 * nrows))
    rows_t = []
    for n, (title, t, entry, j) in enumerate(panels):
        ax = fig.add_subplot(nrows, cols, n + 1, projection="polar")
        if not t or not t.get("de"):
            continue
        th = [math.radians(x) for x in t["theta_deg"]]
        w = [(dp * de + dq * dg) / (dp * dp + dq * dq)
             for dp, dq, de, dg in zip(t["dp_Pa"], t["dq_Pa"], t["de"], t["dgamma"])]
        curves = [("DEM probes", th, w, "o")]
        if entry:
            ep = entry.get("elasto_plastic", {}).get("parameters", [])
            if ep:
                tt = [2 * math.pi * i / 360 for i in range(361)]
                ww = []
                for a in tt:
                    de, dg = ep_strain(ep, a, 1.0)
                    ww.append(math.cos(a) * de + math.sin(a) * dg)
                curves.append(("elasto-plastic fit", tt, ww, "-"))
        # Radius = 1 + d2W / max|d2W|: the dashed unit circle is d2W = 0, inside it d2W < 0.
        scale = max(abs(v) for _, _, ws, _ in curves for v in ws) or 1.0
        for name, a, ws, style in curves:
            ax.plot(a, [1 + v / scale for v in ws], style, ms=4, label=name)
        neg = [(a, 1 + v / scale) for a, v in zip(th, w) if v < 0]
        if neg:
            ax.plot([a for a, _ in neg], [r for _, r in neg], "o", color="red", ms=6, label="d2W < 0 (probes)")
        ring = [2 * math.pi * i / 200 for i in range(201)]
        ax.plot(ring, [1.0] * len(ring), "k--", lw=0.8, label="d2W = 0")
        secs_fit = _sectors(stab.get("from_elasto_plastic_fit", {}), j) if j is not None else []
        secs_probe = _sectors(stab.get("from_probes", {}), j) if j is not None else []
        for i, (b, e) in enumerate(secs_fit):  # shaded wedges: the fit's sectors with d2W < 0
            ax.bar(math.radians((b + e) / 2), 2.05, width=math.radians(e - b), color="red", alpha=0.2,
                   label="negative sector (e-p fit)" if i == 0 else None)
        ax.set_ylim(0, 2.05)
        ax.set_yticklabels([])
        ax.set_title(title, fontsize=8)
        ax.legend(fontsize=6, loc="lower left", bbox_to_anchor=(-0.15, -0.25))
        eta = entry.get("q_Pa", 0) / entry["p_Pa"] if entry and entry.get("p_Pa") else None
        rows_t.append([title, eta, min(w), secs_probe, secs_fit])
    out += figure_html(fig, "Polar plots of the normalized second-order work d2W(theta) = "
                            "dsigma.deps/|dsigma|^2: radius 1 + d2W/max|d2W|, so the dashed circle is "
                            "d2W = 0; red: directions and sectors where d2W < 0")
    out += table_html(["envelope", "q/p", "min d2W over probes [1/Pa]", "negative sectors from probes [deg]",
                       "negative sectors from the e-p fit [deg]"], rows_t)
    first = stab.get("from_elasto_plastic_fit", {}).get("first_unstable_q_over_p")
    if stab:
        out += f"<p>First unstable stress ratio of the elasto-plastic fits: <b>{html.escape(fmt(first))}</b>.</p>"
    out += paper_note("d2W")
    return out + src.html()


def section_superposition(run):
    src = Sources(run)
    out = "<h2 id='superposition'>Superposition: stair-like paths</h2>"
    series = _series(run, "dem/stairs/stairs.csv")
    if not series:
        return out + missing("dem/stairs/stairs.csv (stage dem, subcommand stairs)") + paper_note("superposition")
    path, t = next(iter(series.values()))
    src.add(path)
    ppath, params = params_file(run)
    sup = (params or {}).get("superposition")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    ax[0].plot(t["step_Pa"], t["delta_eps"], "o", label="DEM")
    if sup:
        src.add(ppath)
        smax = max(t["step_Pa"])
        xs = [0, smax]
        ax[0].plot(xs, [sup["intercept"] + sup["slope_per_Pa"] * x for x in xs], "-",
                   label=f"linear extrapolation: {fmt(sup['intercept'])} at zero step")
    ax[0].set_xlim(left=0)
    ax[0].set_xlabel("stair step [Pa]")
    ax[0].set_ylabel("Delta eps = max |gamma - gamma0|")
    ax[0].grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    paths = os.path.join(os.path.dirname(path), "stair_paths.csv")
    if os.path.exists(paths):
        src.add(paths)
        pt = read_csv(paths)
        steps = sorted(set(pt["step_Pa"]))
        for s in steps:
            idx = [i for i, x in enumerate(pt["step_Pa"]) if x == s]
            ax[1].plot([pt["e"][i] for i in idx], [pt["gamma"][i] for i in idx],
                       "-" if s == 0 else ".-", ms=2, lw=2 if s == 0 else 1,
                       label="proportional path" if s == 0 else f"step {fmt(s)} Pa")
        ax[1].set_xlabel("e")
        ax[1].set_ylabel("gamma")
        ax[1].grid(alpha=0.3)
        ax[1].legend(fontsize=7)
    else:
        ax[1].axis("off")
    out += figure_html(fig, "Deviation of the stair paths from the proportional path against the step "
                            "size, extrapolated to zero step; the strain paths")
    if sup:
        out += table_html(["quantity", "this run", "paper", "paper section"],
                          [["Delta eps at zero step", pm(sup["intercept"], sup.get("intercept_std_error")),
                            PAPER["superposition"][0], PAPER["superposition"][1]],
                           ["superposition holds (tolerance)", f"{fmt(sup.get('superposition_holds'))} "
                            f"({flagged('tolerance', sup.get('tolerance'))})", "", ""]])
    else:
        out += missing("the superposition extrapolation in calibration/params.json (stage calibrate with --stairs)")
        out += paper_note("superposition")
    return out + src.html()


def section_yield(run):
    src = Sources(run)
    out = "<h2 id='yield'>Yield probing: load-unload-reload</h2>"
    series = _series(run, "dem/yield/yield.csv")
    if not series:
        return out + missing("dem/yield/yield.csv (stage dem, subcommand yield)") + paper_note("yield")
    path, t = next(iter(series.values()))
    src.add(path)
    ppath, params = params_file(run)
    verdicts = {}
    if params and "yield" in params:
        src.add(ppath)
        for v in params["yield"].get("directions", []):
            verdicts[round(v["theta_deg"], 6)] = v
    thetas = sorted(set(t["theta_deg"]))
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, th in enumerate(thetas):
        idx = [i for i, x in enumerate(t["theta_deg"]) if x == th]
        x = [t["reload_Pa"][i] for i in idx]
        y = [math.hypot(t["de"][i], t["dgamma"][i]) for i in idx]
        ax[0].plot(x, y, ".-", ms=3, color=f"C{k % 10}", label=f"theta = {fmt(th)} deg")
        ax[1].plot([t["de"][i] for i in idx], [t["dgamma"][i] for i in idx], "-", color=f"C{k % 10}")
        v = verdicts.get(round(th, 6))
        if v and v.get("sharp_yield_point") and v.get("breakpoint_Pa") is not None:
            ax[0].axvline(v["breakpoint_Pa"], color=f"C{k % 10}", ls=":", lw=1)
    ax[0].set_xlabel("reload distance [Pa]")
    ax[0].set_ylabel("|deps| from the unloaded state")
    ax[0].legend(fontsize=6)
    ax[1].set_xlabel("de")
    ax[1].set_ylabel("dgamma")
    for a in ax:
        a.grid(alpha=0.3)
    out += figure_html(fig, "Strain response along the reload paths of every direction (dotted lines: "
                            "sharp yield points found by the slope-change test)")
    pts_path = os.path.join(os.path.dirname(path), "yield_points.csv")
    if os.path.exists(pts_path):
        src.add(pts_path)
    if verdicts:
        rows = [[v["theta_deg"], v.get("sharp_yield_point"), v.get("breakpoint_Pa"),
                 v.get("breakpoint_std_error_Pa"), v.get("delta_aic")] for v in verdicts.values()]
        out += table_html(["reload direction [deg]", "sharp yield point", "breakpoint [Pa]",
                           "standard error [Pa]", "AIC smooth - bilinear"], rows)
    else:
        out += missing("the yield verdicts in calibration/params.json (stage calibrate with --yield)")
    out += paper_note("yield")
    return out + src.html()


def _param_rows(params, fitted_flag=False):
    rows = []
    for q in params:
        ci = q.get("ci95")
        err = q.get("std_error")
        if err is None and "std_error" in q and q.get("fitted", True):
            err = "? [implausible: no standard error (rank-deficient or NaN covariance)]"
        rows.append([q.get("name"), flagged(q.get("name"), q.get("value")), q.get("unit", ""), err,
                     ci if ci else None] + ([q.get("fitted")] if fitted_flag else []))
    return rows


def section_calibration(run):
    src = Sources(run)
    out = "<h2 id='params'>Calibrated parameters</h2>"
    path, p = params_file(run)
    if not p:
        return out + missing("calibration/params.json (stage calibrate)")
    src.add(path)
    head = ["parameter", "value", "unit", "standard error", "95 % interval"]
    for k, lf in enumerate(p.get("local_fits", [p["local_fit"]] if "local_fit" in p else [])):
        out += (f"<h3>Local envelope fit {k}: {html.escape(str(lf.get('source', '')))}</h3>"
                f"<p>Better theory: <b>{html.escape(str(lf.get('better', '?')))}</b> "
                f"(criterion {html.escape(str(lf.get('criterion', '?')))}, delta AIC {html.escape(fmt(lf.get('delta_aic')))})</p>")
        for theory in ("elasto_plastic", "hypoplastic"):
            fit = lf.get(theory, {})
            if fit.get("parameters"):
                out += f"<h4>{theory.replace('_', '-')}</h4>" + table_html(head, _param_rows(fit["parameters"]))
    for name in ("plastic_modulus", "failure_line"):
        if name in p:
            out += f"<h3>{name.replace('_', ' ')}</h3>" + table_html(head, _param_rows(p[name].get("parameters", [])))
    groups = p.get("law_fit_groups", {})
    for name, model in sorted(p.get("models", {}).items()):
        out += (f"<h3>Law {html.escape(name)} (UMAT CMNAME {html.escape(str(model.get('cmname', '')))}, "
                f"rms residual {html.escape(fmt(model.get('rms_residual')))}, "
                f"covariance {'ok' if model.get('covariance_ok') else 'NOT ok'})</h3>")
        out += table_html(head + ["fitted"], _param_rows(model.get("parameters", []), True))
        if "props" in model:
            out += "<p>PROPS: <code>" + html.escape(", ".join(fmt(float(v)) for v in model["props"])) + "</code></p>"
        if name in groups:
            out += table_html(["residual group", "kind", "source", "residuals", "rms relative"],
                              [[g.get("group"), g.get("kind"), os.path.relpath(g.get("source", ""), run)
                                if g.get("source") else "", g.get("residuals"), g.get("rms_relative")]
                               for g in groups[name]])
    return out + src.html()


def section_paper(run):
    """One table: every number of the paper beside ours, with the file ours comes from."""
    out = "<h2 id='paper'>The paper's values beside ours</h2>"
    rows = []

    def add(what, ours, key, source):
        rows.append([what, ours if ours is not None else "not in this run", PAPER[key][0], PAPER[key][1],
                     source or "-"])

    sps = _globs(run, "sample/sample.json")
    s = read_json(sps[0]) if sps else {}
    for key, label in [("edges_mean", "mean number of edges"), ("edges_4_8_fraction", "fraction with 4-8 edges"),
                       ("area_variance", "area variance / l^4"), ("void_ratio", "void ratio")]:
        add(label, fmt(s[key]) if key in s else None, key, os.path.relpath(sps[0], run) if key in s else None)

    dem = []
    for path in _globs(run, "dem/biaxial/*/summary.json"):
        dem.append((os.path.relpath(path, run), read_json(path)))
    for key, label in [("friction_angle_deg", "friction angle [deg]"),
                       ("dilatancy_angle_deg", "dilatancy angle [deg]"),
                       ("poisson_initial", "initial Poisson ratio"),
                       ("viscous_q_share_at_peak", "dashpots' share of the peak q")]:
        vals = [(r, d[key]) for r, d in dem if isinstance(d.get(key), (int, float))]
        ours = ", ".join(flagged(key, float(v)) for _, v in vals) if vals else None
        add(label + " (per lateral pressure)", ours, key, ", ".join(r for r, _ in vals))

    peaks = [(r, d) for r, d in dem if isinstance(d.get("peak_q_over_p"), (int, float))]
    add("peak q/p (per lateral pressure)",
        "; ".join(f"{fmt(d.get('lateral_Pa'))} Pa: {pm_both_q(float(d['peak_q_over_p']), None)}" for _, d in peaks)
        if peaks else None, "peak_q_over_p", ", ".join(r for r, _ in peaks))

    ppath, p = params_file(run)
    p = p or {}
    src = "calibration/params.json" if ppath else None
    pmf = p.get("plastic_modulus")
    # q-scaled values (q0, q_c) are shown in both readings of q; h0 is not converted (its
    # scale depends on the flow rule's normalisation as well as on q's).
    for name, key, scale, unit, both in [("h0", "h0", 1e6, "MPa", False), ("q0", "q0", 1e6, "MPa", True),
                                         ("eta", "eta", 1, "", False), ("vartheta", "vartheta", 1, "", False)]:
        v, e = param_value(pmf, name)
        shown = (pm_both_q if both else pm)(v, e, scale, unit) if v is not None else None
        add(f"h(p,q): {name}", shown, key, src if v is not None else None)
    fl = p.get("failure_line")
    v, e = param_value(fl, "q_c")
    add("failure line q_c", pm_both_q(v, e, 1e6, "MPa") if v is not None else None, "q_c",
        src if v is not None else None)
    v, e = param_value(fl, "beta")
    add("failure line beta", pm(v, e) if v is not None else None, "beta", src if v is not None else None)

    stab = p.get("second_order_work")
    if stab:
        states = stab.get("from_probes", {}).get("states", [])
        def state(r):
            return f"{fmt(r)} ({fmt(2 * r)} with the paper's q = s1 - s2)" if isinstance(r, (int, float)) else fmt(r)
        desc = "; ".join(f"q/p = {state(st.get('q_over_p'))}: " +
                         (", ".join(f"{fmt(b)}-{fmt(e)} deg" for b, e in st.get("negative_sectors_deg", []))
                          or "d2W > 0 in every direction") for st in states)
        add("d2W negative sectors (probes)", desc, "d2W", src)
    else:
        add("d2W negative sectors", None, "d2W", None)
    sup = p.get("superposition")
    add("superposition: Delta eps at zero step", pm(sup["intercept"], sup.get("intercept_std_error")) if sup else None,
        "superposition", src if sup else None)
    lfs = p.get("local_fits", [])
    if lfs:
        verdict = ", ".join(str(x.get("better")) for x in lfs)
        add("better local theory (per envelope)", verdict, "envelope", src)
    else:
        add("better local theory", None, "envelope", None)
    y = p.get("yield")
    if y:
        sharp = [fmt(d["theta_deg"]) for d in y.get("directions", []) if d.get("sharp_yield_point")]
        add("sharp yield points", f"{y.get('sharp_directions', 0)} of {len(y.get('directions', []))} directions"
            + (f" (at {', '.join(sharp)} deg)" if sharp else ""), "yield", src)
    else:
        add("sharp yield points", None, "yield", None)
    out += table_html(["quantity", "this run", "paper", "paper section", "our source file"], rows)
    out += ("<p class='ref'>The paper's values are shown for comparison only; nothing in this run "
            "is computed from them.</p>")
    return out


def section_provenance(run):
    """Every file read, with the command line and version that wrote it; every pipeline job."""
    out = "<h2 id='provenance'>Provenance</h2>"
    rows = []
    for rel in sorted(ALL_FILES):
        prov, digest = ALL_FILES[rel]
        prov = prov or {}
        rows.append([rel, prov.get("version", "?"), prov.get("date", "?"), prov.get("command_line", "?"),
                     digest[:16] + "..."])
    if rows:
        out += "<h3>Files the numbers of this report come from</h3>"
        out += table_html(["file", "soilprobe version", "date", "command line", "sha256"], rows)
    jobs = []
    for path in sorted(glob.glob(os.path.join(run, "**", ".job.json"), recursive=True)):
        try:
            j = read_json(path)
        except (OSError, ValueError):
            continue
        jobs.append([os.path.relpath(os.path.dirname(path), run), j.get("label", ""),
                     "soilprobe " + " ".join(j.get("args", [])), j.get("seconds"),
                     j.get("cpu_seconds", "?"), j.get("date", "")])
    if jobs:
        total = sum(r[3] for r in jobs if isinstance(r[3], (int, float)))
        cpu = sum(r[4] for r in jobs if isinstance(r[4], (int, float)))
        out += (f"<h3>Pipeline jobs (from each folder's .job.json; {len(jobs)} jobs, "
                f"{fmt(total)} s of job time, {fmt(cpu)} s of CPU)</h3>")
        out += table_html(["folder", "job", "command (run in the run folder, with --out FOLDER)",
                           "seconds", "CPU seconds", "finished"], jobs)
    return out


STYLE = """
body{font-family:sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:85%}
th{background:#f3f3f3}figure{margin:1em 0}img{max-width:100%}figcaption{font-size:90%;color:#555}
.missing{color:#a60}.error{color:#b00;white-space:pre-wrap}.ref{font-size:90%;color:#555}
.prov{font-size:80%;color:#555}code{font-size:90%}nav a{margin-right:0.8em}
"""

# Marks the page once every image has finished: the browser test (tests/report) reads
# data-images / data-images-loaded from the DOM that headless Chromium dumps.
SCRIPT = """
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++)
    if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;
  document.body.setAttribute('data-images', String(imgs.length));
  document.body.setAttribute('data-images-loaded', String(ok));
});
"""

SECTIONS = [section_sample, section_biaxial, section_envelopes, section_plastic_modulus,
            section_failure_line, section_second_order_work, section_superposition, section_yield,
            section_calibration, section_paper, section_provenance]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="run folder written by `soilprobe run`")
    ap.add_argument("--out", required=True, help="report folder (index.html is written here)")
    ap.add_argument("--version", default="?", help="soilprobe version writing the report")
    args = ap.parse_args()
    if not os.path.isdir(args.run):
        print(f"report: run folder '{args.run}' does not exist", file=sys.stderr)
        return 2
    body, errors = [], 0
    for s in SECTIONS:
        try:
            body.append(s(args.run))
        except Exception as e:  # one malformed file must not cost the whole report
            errors += 1
            print(f"report: section {s.__name__} failed:\n{traceback.format_exc()}", file=sys.stderr)
            body.append(f"<h2>{html.escape(s.__name__)}</h2><p class='error'>This section failed: "
                        f"{html.escape(type(e).__name__)}: {html.escape(str(e))}</p>")
    nav = "".join(f"<a href='#{i}'>{t}</a>" for i, t in [
        ("sample", "sample"), ("biaxial", "biaxial"), ("envelopes", "envelopes"), ("hpq", "h(p,q)"),
        ("failure", "failure line"), ("d2w", "d2W"), ("superposition", "superposition"),
        ("yield", "yield"), ("params", "parameters"), ("paper", "paper vs ours"),
        ("provenance", "provenance")])
    page = (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>soilprobe report</title>"
            f"<link rel='icon' href='data:,'><style>{STYLE}</style><script>{SCRIPT}</script></head>"
            f"<body data-section-errors='{errors}'><h1>soilprobe comparison report</h1>"
            f"<p>Run folder <code>{html.escape(os.path.abspath(args.run))}</code>, report written by soilprobe "
            f"{html.escape(args.version)}. Paper: Alonso-Marroquin &amp; Herrmann, <i>Investigation of the "
            f"incremental response of soils using a discrete element model</i>.</p><nav>{nav}</nav>"
            f"{''.join(body)}</body></html>")
    # Written like every soilprobe result: a temporary file named .NAME.tmp.PID.N (which the
    # next soilprobe command in the folder removes if a kill left it), fsynced, renamed.
    # A write that fails is an output failure: exit code 4 (docs/command-line.md).
    target = os.path.join(args.out, "index.html")
    tmp = os.path.join(args.out, f".index.html.tmp.{os.getpid()}.0")
    try:
        os.makedirs(args.out, exist_ok=True)
        with open(tmp, "w") as f:
            f.write(page)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        name = errno.errorcode.get(e.errno, "") if e.errno else ""
        print(f"report: cannot write '{target}': {e.strerror}" + (f" ({name})" if name else ""), file=sys.stderr)
        return 4
    if errors:
        print(f"report: {errors} section(s) failed; see above", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

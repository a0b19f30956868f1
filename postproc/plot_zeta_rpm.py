#!/usr/bin/python3
"""Damping ratio against wheel speed, one curve per fill, the simulated drop
tests of a sweep beside the measured table (as the thesis's figure 5-2).

Reads SWEEP_OUT/sweep.csv (pfwheel sweep over drop test configs; docs/sweeps.md)
and the measured parameters (default configs/measured/rdt_parameters.csv, the
thesis's Table 4-1), and writes one PNG (default SWEEP_OUT/zeta_vs_rpm.png):

  - simulated: the identified zeta of every completed drop, the mean per
    (fill, rpm) with its standard deviation over the sweep's repeats and an
    ensemble's drops (each drop of an ensemble drawn with its own flags, from
    its ensemble.json), filled markers where the PIA is certified and open
    markers where it is not (zeta outside 0-0.3, at its filter's floor, or
    not agreeing with the timefit: docs/identification.md), the timefit's
    zeta as small crosses;
  - measured: the table's zeta per fill, joined by dashed lines.

A second panel shows fd the same way (the thesis's 3-4 Hz at every speed).

`--where COLUMN=VALUE` (repeatable) keeps the runs whose sweep.csv column
equals VALUE, so that one model of a `pfwheel extend` folder (whose sweep
holds the baseline and every candidate) can be drawn alone; an empty VALUE
keeps the runs that did not set the column (an extend's baseline).

Usage:
  /usr/bin/python3 postproc/plot_zeta_rpm.py out/rdt_sweep
  /usr/bin/python3 postproc/plot_zeta_rpm.py out/rdt_sweep --measured my_table.csv --out zeta.png
  /usr/bin/python3 postproc/plot_zeta_rpm.py out/extend_x --where carcass.sizing=from_fill --title "from_fill"
"""
import argparse
import csv
import math
import os
import sys

from critical_speed import ensemble_identified, run_summary  # postproc/, beside this script

HERE = os.path.dirname(os.path.abspath(__file__))
MEASURED = os.path.join(os.path.dirname(HERE), "configs", "measured", "rdt_parameters.csv")


def number(row, key):
    try:
        return float(row.get(key, ""))
    except ValueError:
        return float("nan")


def read_simulated(sweep_out, where=()):
    path = os.path.join(sweep_out, "sweep.csv")
    if not os.path.isfile(path):
        sys.exit(f"plot_zeta_rpm.py: {path}: no such file (give the --out folder of a pfwheel sweep)")
    out = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        for column, _ in where:
            if column not in (reader.fieldnames or []):
                print(f"plot_zeta_rpm.py: --where {column}=...: {path} has no column '{column}' "
                      f"(columns: {', '.join(reader.fieldnames or [])})", file=sys.stderr)
                sys.exit(2)
        for r in reader:
            if any(r[column] != value for column, value in where):
                continue
            if r.get("status") != "completed" or not math.isfinite(number(r, "zeta")):
                continue
            fill, rpm = number(r, "fill.fill_pct"), number(r, "wheel_test.rpm")
            if not (math.isfinite(fill) and math.isfinite(rpm)):  # not swept: the run's own summary has it
                summary = run_summary(os.path.join(sweep_out, "points", r["task"]))
                fill = fill if math.isfinite(fill) else float(summary["fill_pct"])
                rpm = rpm if math.isfinite(rpm) else float(summary["rpm"])
            # An ensemble's row is the mean of its drops, with no flags of its
            # own: each of its drops is drawn instead, with its own.
            if math.isfinite(number(r, "drops")):
                for i in ensemble_identified(os.path.join(sweep_out, "points", r["task"])):
                    out.append({"fill": fill, "rpm": rpm, "zeta": i["zeta"], "fd": i["fd_hz"],
                                "certified": bool(i["pia"]["certified"]), "timefit_zeta": i["timefit"]["zeta"],
                                "task": r["task"]})
                continue
            out.append({"fill": fill, "rpm": rpm, "zeta": number(r, "zeta"), "fd": number(r, "fd_hz"),
                        "certified": number(r, "pia_certified") == 1.0,
                        "timefit_zeta": number(r, "timefit_zeta"), "task": r["task"]})
    return out


def read_measured(path):
    if not os.path.isfile(path):
        sys.exit(f"plot_zeta_rpm.py: {path}: no such measured table")
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r.get("wheel") == "iRings" and math.isfinite(number(r, "fill_pct")):
                rows.append({"fill": number(r, "fill_pct"), "rpm": number(r, "rpm"), "zeta": number(r, "zeta"),
                             "fd": number(r, "fd_hz")})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_out", help="the --out folder of a pfwheel sweep of drop tests (holds sweep.csv)")
    ap.add_argument("--measured", default=MEASURED,
                    help="measured table in the format of configs/measured/rdt_parameters.csv (default: that file)")
    ap.add_argument("--out", help="PNG to write (default SWEEP_OUT/zeta_vs_rpm.png)")
    ap.add_argument("--where", action="append", default=[], metavar="COLUMN=VALUE",
                    help="keep only the runs whose sweep.csv COLUMN is VALUE (repeatable; empty VALUE: not set)")
    ap.add_argument("--title", help="the figure's title (default: a description of what it shows)")
    args = ap.parse_args(argv)
    where = []
    for w in args.where:
        if "=" not in w or w.startswith("="):
            print(f"plot_zeta_rpm.py: --where {w}: must be COLUMN=VALUE", file=sys.stderr)
            return 2
        column, value = w.split("=", 1)
        where.append((column, value))
    sim = read_simulated(args.sweep_out, where)
    meas = read_measured(args.measured)
    if not sim:
        sys.exit(f"plot_zeta_rpm.py: {args.sweep_out}/sweep.csv has no completed drop test with an identified zeta"
                 + (" among the runs --where keeps" if where else ""))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    fills = sorted({s["fill"] for s in sim} | {m["fill"] for m in meas})
    colours = dict(zip(fills, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    for ax, key, label in ((axes[0], "zeta", "damping ratio ζ"), (axes[1], "fd", "damped frequency fd (Hz)")):
        for fill in fills:
            c = colours[fill]
            m = sorted((x["rpm"], x[key]) for x in meas if x["fill"] == fill)
            if m:
                ax.plot([p[0] for p in m], [p[1] for p in m], "s--", color=c, mfc="white", ms=7,
                        label=f"{fill:g} % measured (Table 4-1)")
            groups = {}
            for s in sim:
                if s["fill"] == fill:
                    groups.setdefault(s["rpm"], []).append(s)
            if not groups:
                continue
            rpms = sorted(groups)
            mean = [np.mean([s[key] for s in groups[r]]) for r in rpms]
            sd = [np.std([s[key] for s in groups[r]], ddof=1) if len(groups[r]) > 1 else 0.0 for r in rpms]
            ax.errorbar(rpms, mean, yerr=sd, color=c, lw=1.5, capsize=3, label=f"{fill:g} % simulated (mean ± sd)")
            for r in rpms:
                for s in groups[r]:
                    ax.plot(r, s[key], "o", color=c, ms=5, mfc=c if s["certified"] else "white", alpha=0.8)
                    if key == "zeta" and math.isfinite(s["timefit_zeta"]):
                        ax.plot(r, s["timefit_zeta"], "x", color=c, ms=5)
        ax.set_xlabel("wheel speed (rpm)")
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].axhline(0.3, color="grey", lw=0.8, ls=":")
    axes[0].text(0.01, 0.305, "PIA certified below", transform=axes[0].get_yaxis_transform(), fontsize=7,
                 color="grey", va="bottom")
    handles, labels = axes[0].get_legend_handles_labels()
    from matplotlib.lines import Line2D
    handles += [Line2D([], [], marker="o", ls="", color="k", label="one drop, PIA certified"),
                Line2D([], [], marker="o", ls="", color="k", mfc="white", label="one drop, PIA not certified")]
    if any(math.isfinite(s["timefit_zeta"]) for s in sim):
        handles.append(Line2D([], [], marker="x", ls="", color="k", label="one drop, timefit ζ"))
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(args.title or "Damping and frequency against speed: simulated drops beside the thesis's table")
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    out = args.out or os.path.join(args.sweep_out, "zeta_vs_rpm.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}: {len({s['task'] for s in sim})} simulated runs ({len(sim)} drops), "
          f"{len(meas)} measured conditions")
    return 0


if __name__ == "__main__":
    sys.exit(main())

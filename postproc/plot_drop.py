#!/usr/bin/python3
"""Plot a rolling drop test run (pfwheel run configs/rdt/...): the virtual
sensors against time, with the release and the impact marked, and the
identified model in the title.

    /usr/bin/python3 postproc/plot_drop.py OUT_DIR [-o OUT_DIR/drop.png]

Left column, against the run's time: the record (the accelerometer on the
arm times the thesis's gain 1.2626, 1 / rig.accelerometer_fraction: the
channel of record.csv, which the identification reads), the raw arm and hub-centre accelerations, the pad's
force, the wheel speed, the carcass radius at the probe angles, and the
whole system's energy balance (its drift from zero is the integration and
coupling error: the balance already subtracts the Mindlin springs' stiffness
work, summary.json energy_balance.stiffness_work_j, docs/wheel.md). Right column: the record and the pad force around the
impact, and the key.

Three vertical lines in every panel:
  release          the arm lets go (summary.json release_time_s);
  first contact    the simulation's impact, the first step with the carcass
                   touching the pad (summary.json impact_time_s);
  detected impact  the impact the identification finds in the record alone,
                   as it would in a measured one: the first sample more than
                   4 standard deviations above the free-fall plateau
                   (summary.json identified.impact_time_s; the analysis
                   window starts there). The soft carcass lifts the record
                   gradually, so it comes some milliseconds after the first
                   contact; the figure prints the gap.

Reads OUT_DIR/run.h5 (/sensors, /wheel, its root attribute
radius_probe_angles_deg) and OUT_DIR/summary.json (docs/output_format.md,
"Drop test runs"). For an ensemble, plot one drop: OUT_DIR/drop_01. Needs
Debian's python3-h5py, -numpy, -matplotlib (/usr/bin/python3).
"""
import argparse
import json
import pathlib
import sys
import textwrap

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

# One style per event line, the same in every panel and in the key.
EVENTS = (
    ("release", dict(color="0.35", linestyle=":", linewidth=1.2)),
    ("contact", dict(color="tab:brown", linestyle="--", linewidth=1.3)),
    ("detected", dict(color="tab:purple", linestyle="-.", linewidth=1.2)),
)
RECORD_STYLE = dict(color="black", linewidth=1.3, zorder=5)
ARM_STYLE = dict(color="tab:orange", linewidth=0.9, alpha=0.75, zorder=3)
HUB_STYLE = dict(color="tab:cyan", linewidth=0.9, alpha=0.75, zorder=2)
PROBE_COLOURS = ("tab:blue", "tab:green", "tab:olive", "tab:pink", "tab:gray", "gold")
ZOOM_BEFORE_S, ZOOM_AFTER_S = 0.06, 0.2  # the right column's span around the first contact


def fail(msg):
    print(f"plot_drop.py: error: {msg}", file=sys.stderr)
    sys.exit(2)


def event_times(summary):
    """{name: (time, legend label)} of the events the summary has."""
    ev = {}
    rel = summary.get("release_time_s", -1.0)
    if rel is not None and rel >= 0:
        ev["release"] = (rel, f"release: the arm lets go, t = {rel:.3f} s")
    imp = summary.get("impact_time_s", -1.0)
    if imp is not None and imp >= 0:
        ev["contact"] = (imp, f"first contact, t = {imp:.3f} s: the simulation's impact,\n"
                              "the first step with the carcass on the pad")
    ident = summary.get("identified") or {}
    det = ident.get("impact_time_s")
    if det is not None:
        gap = ""
        if "contact" in ev:
            ms = 1e3 * (det - imp)
            gap = f" ({abs(ms):.0f} ms {'after' if ms >= 0 else 'before'} first contact)"
        ev["detected"] = (det, f"detected impact, t = {det:.3f} s{gap}:\n"
                               "the identification's, found in the record; its window starts here")
    return ev


def mark_events(ax, ev):
    for name, style in EVENTS:
        if name in ev:
            ax.axvline(ev[name][0], zorder=6, **style)


def probe_label(deg):
    where = {-90: "down, at the pad", 270: "down, at the pad", 90: "up", 0: "+x", 180: "-x"}
    w = where.get(int(round(deg))) if abs(deg - round(deg)) < 1e-9 else None
    return f"{deg:g}°" + (f" ({w})" if w else "")


def title_text(summary):
    title = (f"{summary.get('config_file', '?')}: {summary.get('rpm', float('nan')):g} rpm, "
             f"{summary.get('fill_pct', float('nan')):g} % fill, {summary.get('carcass_model', '?')} carcass, "
             f"status {summary.get('status', '?')}")
    ident = summary.get("identified")
    if ident:
        title += (f"\nidentified from the record ({ident['method']}): zeta {ident['zeta']:.3g}, "
                  f"fd {ident['fd_hz']:.3g} Hz, k {ident['k_N_per_m'] / 1e3:.3g} kN/m, "
                  f"c {ident['c_Ns_per_m']:.3g} N s/m")
        tf = ident.get("timefit")
        if tf:
            title += f"   (timefit: zeta {tf['zeta']:.3g}, fd {tf['fd_hz']:.3g} Hz)"
    elif summary.get("identified_note"):
        title += "\nnot identified: " + summary["identified_note"]
    return title


CAPTION = (
    "The record is the accelerometer on the arm times the gain {gain:.5g} (the thesis's 1.2626 = 1 / "
    "rig.accelerometer_fraction), the channel of record.csv "
    "(which starts 0.5 s before the release): 0 at rest, about -g in free fall. "
    "Two impact times. First contact is the simulation's own: the first step at which the carcass touches "
    "the pad (summary.json impact_time_s). The detected impact is the one the identification finds in the "
    "record alone, as it must in a measured record: the first sample more than 4 standard deviations above "
    "the free-fall plateau (summary.json identified.impact_time_s; docs/identification.md, impact detection). "
    "The PIA's 2 s window starts there. The carcass is soft: the pad force, and with it the record, rises "
    "gradually, and the anti-alias filter delays the record by a few ms, so the detected impact comes after "
    "the first contact."
)


def main():
    ap = argparse.ArgumentParser(prog="plot_drop.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path, metavar="OUT_DIR",
                    help="a drop test's output folder (pfwheel run ... --out OUT_DIR), holding run.h5 and summary.json")
    ap.add_argument("-o", "--output", type=pathlib.Path, metavar="PNG",
                    help="image file to write (default: OUT_DIR/drop.png); the format follows its extension")
    a = ap.parse_args()

    h5_path, sum_path = a.out_dir / "run.h5", a.out_dir / "summary.json"
    if not h5_path.is_file():
        hint = ""
        if sorted(a.out_dir.glob("drop_[0-9]*")):
            hint = f" (an ensemble: plot one of its drops, e.g. {sorted(a.out_dir.glob('drop_[0-9]*'))[0]})"
        fail(f"{h5_path}: no such file{hint}")
    if not sum_path.is_file():
        fail(f"{sum_path}: no such file (the run has not finished)")
    summary = json.loads(sum_path.read_text())
    png = a.output or a.out_dir / "drop.png"
    ev = event_times(summary)

    fig = plt.figure(figsize=(15, 15), layout="constrained")
    gs = fig.add_gridspec(6, 2, width_ratios=[2.7, 1], height_ratios=[1.5, 1, 1, 1, 1, 1])
    ax_rec = fig.add_subplot(gs[0, 0])
    left = [ax_rec] + [fig.add_subplot(gs[i, 0], sharex=ax_rec) for i in range(1, 6)]
    ax_rec, ax_arm, ax_pad, ax_speed, ax_rad, ax_bal = left
    z_rec = fig.add_subplot(gs[0, 1])
    z_pad = fig.add_subplot(gs[1, 1], sharex=z_rec)
    key = fig.add_subplot(gs[2:, 1])
    key.axis("off")

    with h5py.File(h5_path) as f:
        if "sensors" not in f or "wheel" not in f:
            fail(f"{h5_path}: no /sensors or /wheel group: not a drop test run (a wheel_test: config)")
        s, w = f["sensors"], f["wheel"]
        t = s["time_s"][:]
        rec, arm, hub = s["accel_record_mps2"][:], s["accel_arm_mps2"][:], s["accel_centre_mps2"][:]
        pad = s["pad_force_n"][:]
        raw = f.attrs.get("radius_probe_angles_deg", [])
        # A float64 array; files written before 2026-12-19 hold it as JSON text.
        angles = json.loads(raw) if isinstance(raw, (str, bytes)) else [float(a) for a in np.atleast_1d(raw)]
        radius = s["carcass_radius_m"][:]
        speed = s["wheel_speed_rpm"][:]
        tw, balance = w["time_s"][:], w["balance_j"][:]
    moving = np.abs(arm) > 1e-3
    gain = float(np.median(rec[moving] / arm[moving])) if moving.any() else float("nan")

    ax_rec.plot(t, rec, **RECORD_STYLE)
    ax_rec.set_ylabel("record: vertical\nacceleration [m/s²]")
    ax_rec.set_title("the record (what the identification reads)", fontsize=10, loc="left")
    ax_arm.plot(t, arm, **ARM_STYLE)
    ax_arm.plot(t, hub, **HUB_STYLE)
    ax_arm.set_ylabel("vertical\nacceleration [m/s²]")
    ax_arm.set_title("accelerometer on the arm (raw, without the gain) and hub centre", fontsize=10, loc="left")
    ax_pad.plot(t, pad, color="tab:red", linewidth=1.0)
    ax_pad.set_ylabel("pad force [N]")
    ax_speed.plot(t, speed, color="tab:blue", linewidth=1.0)
    ax_speed.set_ylabel("wheel speed [rpm]")
    for k, deg in enumerate(angles):
        ax_rad.plot(t, radius[:, k], color=PROBE_COLOURS[k % len(PROBE_COLOURS)], linewidth=1.0)
    ax_rad.set_ylabel("carcass radius [m]")
    ax_bal.plot(tw, balance, color="tab:green", linewidth=1.0)
    ax_bal.set_ylabel("energy balance [J]\n(0: no integration error;\nstiffness work subtracted)")
    ax_bal.set_xlabel("time since the start of the run [s]")
    for ax in left:
        mark_events(ax, ev)
        ax.grid(alpha=0.3)
        if ax is not ax_bal:
            ax.tick_params(labelbottom=False)

    # The impact up close: the record sample by sample and the pad force.
    centre = ev.get("contact", ev.get("detected", (None,)))[0]
    if centre is not None:
        sel = (t >= centre - ZOOM_BEFORE_S) & (t <= centre + ZOOM_AFTER_S)
        z_rec.plot(t[sel], rec[sel], marker=".", markersize=3, **RECORD_STYLE)
        z_pad.plot(t[sel], pad[sel], color="tab:red", linewidth=1.0)
        z_rec.set_xlim(centre - ZOOM_BEFORE_S, centre + ZOOM_AFTER_S)
    else:
        for ax in (z_rec, z_pad):
            ax.text(0.5, 0.5, "no impact in this run", transform=ax.transAxes, ha="center", va="center")
    z_rec.set_title("the impact up close (one dot per sample)", fontsize=10, loc="left")
    z_rec.set_ylabel("record [m/s²]")
    z_pad.set_ylabel("pad force [N]")
    z_pad.set_xlabel("time since the start of the run [s]")
    z_rec.tick_params(labelbottom=False)
    for ax in (z_rec, z_pad):
        mark_events(ax, ev)
        ax.grid(alpha=0.3)

    # The key: every line of the figure, then what the two impact times are.
    head = dict(linestyle="none", marker="none")
    handles = [Line2D([], [], label="Accelerations", **head),
               Line2D([], [], label=f"record (arm x {gain:.5g}): record.csv's channel", **RECORD_STYLE),
               Line2D([], [], label="arm, raw (the accelerometer's point)", **ARM_STYLE),
               Line2D([], [], label="hub centre", **HUB_STYLE),
               Line2D([], [], label="Events (every panel)", **head)]
    for name, style in EVENTS:
        if name in ev:
            handles.append(Line2D([], [], label=ev[name][1], **style))
    if angles:
        handles.append(Line2D([], [], label="Carcass radius, at the lab angle", **head))
        for k, deg in enumerate(angles):
            handles.append(Line2D([], [], color=PROBE_COLOURS[k % len(PROBE_COLOURS)], linewidth=1.0,
                                  label=probe_label(deg)))
    leg = key.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, 1.0), fontsize=8.5,
                     frameon=False, handlelength=2.6, borderaxespad=0.0)
    for h, txt in zip(handles, leg.get_texts()):
        if h.get_linestyle() == "None" and h.get_marker() in ("none", "None", None, ""):
            txt.set_fontweight("bold")
    # The caption just below the key, wherever the layout puts it.
    key.annotate(textwrap.fill(CAPTION.format(gain=gain), 62), xy=(0.0, 0.0), xycoords=leg, xytext=(0, -12),
                 textcoords="offset points", fontsize=8.5, va="top", ha="left", color="0.15")

    fig.suptitle(title_text(summary), fontsize=11)
    fig.savefig(png, dpi=110)
    print(png)


if __name__ == "__main__":
    main()

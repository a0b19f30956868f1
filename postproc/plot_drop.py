#!/usr/bin/python3
"""Plot a rolling drop test run (pfwheel run configs/rdt/...): the virtual
sensors against time, with the release and the impact marked, and the
identified model in the title.

    /usr/bin/python3 postproc/plot_drop.py OUT_DIR [-o OUT_DIR/drop.png]

Panels: the accelerometer (raw on the arm, with the thesis's gain as in
record.csv, and the hub centre's), the pad's force, the wheel speed, the
carcass radius at the probe angles, and the whole system's energy balance
(its drift from zero is the integration and coupling error). Reads
OUT_DIR/run.h5 (/sensors, /wheel) and OUT_DIR/summary.json
(docs/output_format.md, "Drop test runs"). Needs Debian's python3-h5py,
-numpy, -matplotlib.
"""
import argparse
import json
import pathlib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out_dir", type=pathlib.Path)
    ap.add_argument("-o", "--output", type=pathlib.Path, help="PNG to write (default OUT_DIR/drop.png)")
    a = ap.parse_args()
    summary = json.loads((a.out_dir / "summary.json").read_text())
    png = a.output or a.out_dir / "drop.png"
    with h5py.File(a.out_dir / "run.h5") as f:
        s, w = f["sensors"], f["wheel"]
        t = s["time_s"][:]
        angles = json.loads(str(f.attrs["radius_probe_angles_deg"]))
        fig, ax = plt.subplots(5, 1, figsize=(10, 12), sharex=True)
        ax[0].plot(t, s["accel_record_mps2"][:], label="record (arm x 1.2626)")
        ax[0].plot(t, s["accel_arm_mps2"][:], label="arm (raw)", alpha=0.6)
        ax[0].plot(t, s["accel_centre_mps2"][:], label="hub centre", alpha=0.6)
        ax[0].set_ylabel("vertical accel. [m/s²]")
        ax[1].plot(t, s["pad_force_n"][:])
        ax[1].set_ylabel("pad force [N]")
        ax[2].plot(t, s["wheel_speed_rpm"][:])
        ax[2].set_ylabel("wheel speed [rpm]")
        radius = s["carcass_radius_m"][:]
        for k, deg in enumerate(angles):
            ax[3].plot(t, radius[:, k], label=f"{deg:g}°")
        ax[3].set_ylabel("carcass radius [m]")
        ax[4].plot(w["time_s"][:], w["balance_j"][:])
        ax[4].set_ylabel("energy balance [J]")
        ax[4].set_xlabel("time [s]")
    for x in ax:
        for key, style in (("release_time_s", ":"), ("impact_time_s", "--")):
            if summary.get(key, -1) >= 0:
                x.axvline(summary[key], color="k", linestyle=style, linewidth=0.8)
        x.grid(alpha=0.3)
    ax[0].legend(loc="lower right", fontsize=8)
    ax[3].legend(loc="lower right", fontsize=8, title="lab angle")
    ident = summary.get("identified")
    title = f"{summary['config_file']}: {summary['rpm']:g} rpm, {summary['fill_pct']:g} % fill, {summary['carcass_model']}"
    if ident:
        title += (f"\nidentified ({ident['method']}): zeta {ident['zeta']:.3g}, fd {ident['fd_hz']:.3g} Hz, "
                  f"k {ident['k_N_per_m'] / 1e3:.3g} kN/m, c {ident['c_Ns_per_m']:.3g} N s/m")
    ax[0].set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(png)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""pfwheel's annular drum against LAMMPS: a table (markdown) and a figure of
the charge measures against Froude number, from a pfwheel sweep of the drum
(configs/sweeps/drum_annulus_speeds.yaml) and LAMMPS runs of the same speeds
(in.lammps.annulus, their dumps read by charge_from_dump.py into JSON).

  /usr/bin/python3 compare.py SWEEP_OUT --lammps 0.3=fr03.json 1.0=fr1.json ... [--png compare.png]

A LAMMPS file is matched to the sweep's run whose Froude number is within 1 %.
"""
import argparse
import glob
import json
import os

KEYS = [("fraction_corotating", "co-rotating", "{:.2f}"), ("com_offset_mm", "centre offset (mm)", "{:.0f}"),
        ("com_angle_from_down_deg", "angle from down (°)", "{:.1f}"),
        ("granular_temperature_frac", "granular temperature / ωR", "{:.3f}"),
        ("fraction_near_wall", "near the wall", "{:.2f}")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_out", help="the --out folder of the pfwheel sweep of the drum")
    ap.add_argument("--lammps", nargs="*", default=[], metavar="FR=FILE",
                    help="a LAMMPS run's charge JSON (charge_from_dump.py) at Froude number FR")
    ap.add_argument("--png", help="also draw the measures against Fr into this PNG")
    a = ap.parse_args(argv)
    runs = []
    for path in sorted(glob.glob(os.path.join(a.sweep_out, "points", "*", "summary.json"))):
        with open(path) as f:
            s = json.load(f)
        if "charge" in s:
            runs.append((s["charge"]["froude_number"], s["charge"]["mean_rpm"], s["charge"]))
    runs.sort(key=lambda r: r[0])
    lammps = {}
    for item in a.lammps:
        fr, _, path = item.partition("=")
        with open(path) as f:
            lammps[float(fr)] = json.load(f)

    def match(fr):
        near = [k for k in lammps if abs(k - fr) <= 0.01 * fr]
        return lammps[near[0]] if near else None

    print("| Fr | rpm | " + " | ".join(f"{h}: pfwheel / LAMMPS" for _, h, _ in KEYS) + " |")
    print("|" + "---|" * (len(KEYS) + 2))
    for fr, rpm, c in runs:
        m = match(fr)
        cells = [f"{fmt.format(c[k]) if c.get(k) is not None else 'null'} / "
                 f"{fmt.format(m[k]) if m and m.get(k) is not None else '-'}" for k, _, fmt in KEYS]
        print(f"| {fr:.2f} | {rpm:.2f} | " + " | ".join(cells) + " |")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, len(KEYS), figsize=(4 * len(KEYS), 3.6))
        for ax, (k, h, _) in zip(axes, KEYS):
            ax.plot([r[0] for r in runs], [r[2][k] for r in runs], "o-", label="pfwheel")
            lm = sorted((fr, v[k]) for fr, v in lammps.items() if v.get(k) is not None)
            ax.plot([x for x, _ in lm], [y for _, y in lm], "s--", mfc="none", label="LAMMPS")
            ax.axvline(1.0, color="k", ls=":", lw=1)
            ax.set_xlabel("Froude number ω²R/g")
            ax.set_title(h, fontsize=10)
        axes[0].legend()
        fig.suptitle("Annular drum, 50 % fill: pfwheel and LAMMPS from the same bed (dotted: Davis, Fr = 1)")
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()

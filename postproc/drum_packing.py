#!/usr/bin/python3
"""Solid fraction of a bed settled in the annular drum (configs/drum_annulus.yaml),
and the maximum pack it implies: the sphere count at which the annulus would be
full at that packing, of which the drum's fills (particles.count) are fractions.

Reads the last snapshot of RUN_DIR/run.h5 (and the slab from summary.json) (a run of configs/drum_annulus_pack.yaml:
the lattice poured into the annulus with both walls at rest, settled) and counts
the spheres whose centres lie in a probe region well inside the bed: the sector
within --sector-deg of straight down (gravity -y), between --wall-gap-d sphere
diameters off the inner rim and off the outer drum, over the whole periodic slab.
The probe keeps clear of the walls (a bed is layered and looser within a couple
of diameters of a wall) and of the free surface (the probe's top must lie below
the bed's lowest surface point; the script checks it and stops if not). Counting
centres gives the solid fraction with an error of about one boundary layer of
spheres over the probe's volume; the script prints it (the spread of the
fraction over the probe's four quarters).

Prints JSON: solid_fraction, its spread, the probe's sphere count, the annulus'
volume, the maximum pack N_max = fraction * V_annulus / V_sphere.
"""
import argparse
import json
import math
import sys

import h5py
import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", help="a run's output folder (run.h5 of a settled annulus bed)")
    ap.add_argument("--outer-m", type=float, default=0.3048, help="outer drum radius, m (default 0.3048)")
    ap.add_argument("--inner-m", type=float, default=0.127, help="inner rim radius, m (default 0.127)")
    ap.add_argument("--sector-deg", type=float, default=40.0,
                    help="half-angle of the probe sector about straight down, degrees (default 40)")
    ap.add_argument("--wall-gap-d", type=float, default=2.0,
                    help="probe clearance from each wall, sphere diameters (default 2)")
    ap.add_argument("--json", help="also write the result to this file")
    a = ap.parse_args(argv)

    with h5py.File(f"{a.run_dir}/run.h5", "r") as f:
        snaps = f["snapshots"]
        last = sorted(snaps.keys())[-1]
        x = snaps[last]["position_m"][...]
        r = snaps[last]["radius_m"][...]
    d = 2.0 * float(np.median(r))
    # The periodic slab (summary.json's periodic: axis, min_m, max_m).
    with open(f"{a.run_dir}/summary.json") as fh:
        per = json.load(fh).get("periodic") or {}
    if per.get("axis") != "z":
        sys.exit(f"{a.run_dir}/summary.json: no periodic axis z (this script is for the annular drum)")
    length_m = float(per["max_m"]) - float(per["min_m"])

    rho = np.hypot(x[:, 0], x[:, 1])
    theta = np.degrees(np.arctan2(x[:, 0], -x[:, 1]))  # 0: straight down
    r_lo, r_hi = a.inner_m + a.wall_gap_d * d, a.outer_m - a.wall_gap_d * d
    # The bed's free surface must lie above the probe: the probe's highest
    # point is at radius r_lo, angle sector_deg from straight down.
    probe_top_y = -r_lo * math.cos(math.radians(a.sector_deg))
    surface_y = np.max(x[:, 1])  # the bed's highest sphere
    if surface_y < probe_top_y + 2 * d:
        sys.exit(f"the bed's top (y = {surface_y:.3f} m) is not 2 diameters above the probe's top "
                 f"(y = {probe_top_y:.3f} m): pour more spheres or shrink --sector-deg")
    inside = (rho >= r_lo) & (rho <= r_hi) & (np.abs(theta) <= a.sector_deg)
    v_sphere = math.pi / 6.0 * d ** 3

    def fraction(mask, th0, th1):
        area = 0.5 * math.radians(th1 - th0) * (r_hi ** 2 - r_lo ** 2)
        return mask.sum() * v_sphere / (area * length_m)

    phi = fraction(inside, -a.sector_deg, a.sector_deg)
    edges = np.linspace(-a.sector_deg, a.sector_deg, 5)
    parts = [fraction(inside & (theta >= lo) & (theta < hi), lo, hi) for lo, hi in zip(edges[:-1], edges[1:])]
    v_annulus = math.pi * (a.outer_m ** 2 - a.inner_m ** 2) * length_m
    out = {"snapshot": last, "sphere_diameter_m": d, "probe_spheres": int(inside.sum()),
           "solid_fraction": phi, "solid_fraction_quarters": parts,
           "solid_fraction_spread": float(np.std(parts)),
           "annulus_volume_m3": v_annulus, "sphere_volume_m3": v_sphere,
           "max_pack_spheres": int(round(phi * v_annulus / v_sphere)),
           "spheres_in_run": int(len(r))}
    text = json.dumps(out, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()

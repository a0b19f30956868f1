#!/usr/bin/python3
"""The charge measures of pfwheel's summary.json `charge` (core/charge_measures.hpp,
docs/critical_speed.md) computed from a LAMMPS dump of the annular drum
(in.lammps.annulus: columns id radius x y z vx vy vz, sorted by id), written
anew here from their definitions, so that the two codes' charges are compared
by the same measures (and pfwheel's C++ against an independent reading):

  com_offset_mm              |time mean (trapezoid) of the centre of mass's offset across the axis z|
  com_drift_mm               |mean offset over the last floor(rev/2) whole turns - over the first|
  com_angle_from_down_deg    the mean centre's angle from -y towards the wall's motion at the bottom
  granular_temperature_frac  rms |v - omega x r| over spheres and samples, over omega R
  fraction_near_wall         spheres whose surface stays within 2 diameters of the drum (R) at every sample
  fraction_corotating        spheres whose mean angular velocity about z is within 5 % of omega

  /usr/bin/python3 charge_from_dump.py dump.charge --rpm 93.83 [--dt 5e-5 --nsample 177]
Prints JSON.
"""
import argparse
import json
import math

import numpy as np

R_M = 0.3048


def read_dump(path):
    """Yields (step, array[n, 8]) per dump frame."""
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                return
            if line.startswith("ITEM: TIMESTEP"):
                step = int(f.readline())
                f.readline()
                n = int(f.readline())
                for _ in range(4):  # ITEM: BOX BOUNDS and its 3 lines
                    f.readline()
                f.readline()  # ITEM: ATOMS id radius x y z vx vy vz
                yield step, np.loadtxt([f.readline() for _ in range(n)], ndmin=2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump", help="LAMMPS dump of in.lammps.annulus")
    ap.add_argument("--rpm", type=float, required=True, help="the drum's speed, rev/min")
    ap.add_argument("--dt", type=float, default=5e-5, help="the time step, s (default 5e-5)")
    a = ap.parse_args(argv)
    w = a.rpm * math.pi / 30.0
    times, coms, angles = [], [], []
    sum_v2, count = 0.0, 0
    near = None
    for step, d in read_dump(a.dump):
        x, y = d[:, 2], d[:, 3]
        vx, vy, vz = d[:, 5], d[:, 6], d[:, 7]
        r = d[:, 1]
        times.append(step * a.dt)
        coms.append((x.mean(), y.mean()))  # equal masses
        rel = np.stack([vx + w * y, vy - w * x, vz])  # v - omega z x r
        sum_v2 += float((rel ** 2).sum())
        count += len(x)
        angles.append(np.arctan2(y, x))
        ok = (R_M - np.hypot(x, y) - r) <= 4.0 * r
        near = ok if near is None else near & ok
    t = np.array(times)
    com = np.array(coms)
    window = t[-1] - t[0]
    mean = np.trapz(com, t, axis=0) / window
    revs = w * window / (2 * math.pi)
    whole = math.floor(revs / 2 + 0.01)  # the dump's whole-step sampling may fall a fraction of a sample short
    per_rev = 2 * math.pi / w / (window / (len(t) - 1))
    span = int(round(whole * per_rev))
    drift = (float(1e3 * np.linalg.norm(com[-span:].mean(axis=0) - com[:span].mean(axis=0)))
             if whole >= 1 and 0 < span < len(t) else None)
    ang = np.array(angles)
    d_ang = np.diff(ang, axis=0)
    d_ang -= 2 * math.pi * np.round(d_ang / (2 * math.pi))
    omega_i = d_ang.sum(axis=0) / window
    # The angle of the mean centre from straight down (-y), towards the wall's
    # motion at the bottom (+x for a positive rpm about +z).
    angle = math.degrees(math.atan2(mean[0] * math.copysign(1.0, w), -mean[1]))
    out = {"samples": len(t), "window_s": window, "revolutions_measured": revs,
           "com_offset_mm": float(1e3 * np.linalg.norm(mean)), "com_drift_mm": drift,
           "com_angle_from_down_deg": angle,
           "granular_temperature_frac": math.sqrt(sum_v2 / count) / (w * R_M),
           "fraction_near_wall": float(near.mean()),
           "fraction_corotating": float((np.abs(omega_i - w) <= 0.05 * w).mean())}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The carcass's sag at rest at two sphere moduli (issue 12, part 1), long label.

configs/rdt/small.yaml at 0 rpm: the charge settles in the hoisted wheel and
the limp carcass takes its shape (the top falls onto the charge from 305 to
about 187 mm). Nothing of the net may follow the spheres' modulus (the old
step-limited links did: their stiffness came from the step, which the
modulus sets). So the carcass radii at the end of the hold, at the four
probes, must be the same at 4 times the modulus (the step halves) as at the
config's: within 3 sample standard deviations of three fill seeds at the
config's modulus (about 99.7 % of a normal spread; a 1 mm floor for probes
whose seeds agree closely). The identified model is printed for both moduli
and not asserted: the spheres' stiffness is their physics (at 4x it nearly
doubles k), which is why the softened modulus is a choice to study, not to
hide. About 3 minutes on 2 cores.

Usage: sag_two_moduli.py PFWHEEL [WORKDIR]
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL = os.path.join(SRC, "configs", "rdt", "small.yaml")


def hold_radii(pfwheel, out, modulus, seed):
    r = subprocess.run([pfwheel, "run", SMALL, "--out", out, "--quiet", "--threads", "2",
                        "--set", "wheel_test.rpm=0", "--set", f"time.seed={seed}",
                        "--set", f"materials[0].youngs_modulus_pa={modulus}"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"E {modulus}, seed {seed}: exit {r.returncode}: {r.stderr}")
    with h5py.File(os.path.join(out, "run.h5")) as f:
        s = f["sensors"]
        phase, t, radius = s["phase"][:], s["time_s"][:], s["carcass_radius_m"][:]
        angles = list(f.attrs["radius_probe_angles_deg"])
    hold = np.where(phase == 0)[0]
    last = hold[t[hold] > t[hold][-1] - 0.1]  # the hold's last 0.1 s, steady
    ident = json.load(open(os.path.join(out, "summary.json")))["identified"]
    return angles, 1000.0 * radius[last].mean(axis=0), ident


def main():
    pfwheel = sys.argv[1]
    work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="pfw_two_moduli_")
    seeds = [hold_radii(pfwheel, os.path.join(work, f"E1e7_seed{s}"), 1.0e7, s) for s in (1, 2, 3)]
    angles, stiff, ident4 = hold_radii(pfwheel, os.path.join(work, "E4e7_seed1"), 4.0e7, 1)
    base = np.array([r for _, r, _ in seeds])
    mean, sd = base.mean(axis=0), base.std(axis=0, ddof=1)
    failed = []
    for k, a in enumerate(angles):
        bound = max(3.0 * sd[k], 1.0)
        print(f"probe {a:+6.1f} deg: E 1e7 {mean[k]:.1f} +- {sd[k]:.1f} mm (3 seeds), E 4e7 {stiff[k]:.1f} mm, "
              f"bound {bound:.1f} mm")
        if abs(stiff[k] - mean[k]) > bound:
            failed.append(f"{a} deg: {stiff[k]:.1f} against {mean[k]:.1f} +- {bound:.1f} mm")
    for name, i in [("E 1e7 seed " + str(s + 1), seeds[s][2]) for s in range(3)] + [("E 4e7 seed 1", ident4)]:
        print(f"{name}: zeta {i['zeta']:.3f}, fd {i['fd_hz']:.3f} Hz, k {i['k_N_per_m'] / 1e3:.1f} kN/m")
    if failed:
        sys.exit("the carcass's sag at rest moved with the spheres' modulus: " + "; ".join(failed))
    print("the same carcass sag at rest at both moduli, within the fill seeds' spread")


if __name__ == "__main__":
    main()

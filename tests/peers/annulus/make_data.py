#!/usr/bin/python3
"""Writes init.data, a LAMMPS data file (atom_style sphere) of the starting
bed of a pfwheel run of the annular drum: the first snapshot of RUN_DIR/run.h5,
so that LAMMPS starts from the very same spheres (in.lammps.annulus).

  /usr/bin/python3 make_data.py RUN_DIR [--out init.data]
"""
import argparse
import json

import h5py
import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir", help="a pfwheel run of configs/drum_annulus.yaml (its run.h5 and summary.json)")
    ap.add_argument("--out", default="init.data", help="the data file to write (default init.data)")
    ap.add_argument("--density", type=float, default=900.0, help="sphere density, kg/m^3 (default 900)")
    a = ap.parse_args(argv)
    with open(f"{a.run_dir}/summary.json") as f:
        per = json.load(f)["periodic"]
    with h5py.File(f"{a.run_dir}/run.h5") as f:
        first = sorted(f["snapshots"])[0]
        g = f["snapshots"][first]
        ids, x, r = g["id"][:], g["position_m"][:], g["radius_m"][:]
    lines = ["LAMMPS data: the starting bed of a pfwheel annular drum run", "",
             f"{len(ids)} atoms", "1 atom types", "",
             "-0.31 0.31 xlo xhi", "-0.31 0.31 ylo yhi", f"{per['min_m']!r} {per['max_m']!r} zlo zhi", "",
             "Atoms # sphere", ""]
    for i, p, rad in zip(ids, x, r):
        lines.append(f"{int(i)} 1 {2 * rad!r} {a.density!r} {p[0]!r} {p[1]!r} {p[2]!r}")
    with open(a.out, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"{a.out}: {len(ids)} spheres, z in [{np.min(x[:, 2]):.4f}, {np.max(x[:, 2]):.4f}] m")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Rebuild the fixtures of test_postproc.py from a real drop run.

    cd /work/main
    ./build/ci/src/cli/pfwheel run configs/rdt/small.yaml --out /tmp/pp_small --threads 1 --quiet
    /usr/bin/python3 tests/postproc/make_fixtures.py /tmp/pp_small

writes tests/postproc/data/drop_small/ with what postproc/plot_drop.py and
postproc/plot_identify.py read, and nothing else (about 140 kB): run.h5 with
/sensors and /wheel only (the channels the plot draws, float32, gzip, from
the start of record.csv on) and the root attribute radius_probe_angles_deg;
summary.json and record.csv as the run wrote them.
"""
import argparse
import pathlib
import shutil

import h5py
import numpy as np

DATA = pathlib.Path(__file__).resolve().parent / "data" / "drop_small"
SENSORS = ("time_s", "accel_record_mps2", "accel_arm_mps2", "accel_centre_mps2", "pad_force_n",
           "wheel_speed_rpm", "carcass_radius_m")
WHEEL = ("time_s", "balance_j")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", type=pathlib.Path, help="a finished drop run's folder (pfwheel run ... --out OUT_DIR)")
    a = ap.parse_args()
    DATA.mkdir(parents=True, exist_ok=True)
    for name in ("summary.json", "record.csv"):
        shutil.copyfile(a.out_dir / name, DATA / name)
    t0 = None  # the record's first time: the first line that starts with a number
    with open(a.out_dir / "record.csv") as f:
        for line in f:
            if line[0].isdigit() or line[0] == "-":
                t0 = float(line.split(",")[0])
                break
    with h5py.File(a.out_dir / "run.h5") as src, h5py.File(DATA / "run.h5", "w") as dst:
        dst.attrs["radius_probe_angles_deg"] = src.attrs["radius_probe_angles_deg"]
        dst.attrs["fixture_note"] = ("tests/postproc/make_fixtures.py: /sensors and /wheel of a small drop run "
                                     "from t = record.csv's start, float32")
        for group, names in (("sensors", SENSORS), ("wheel", WHEEL)):
            keep = src[group]["time_s"][:] >= t0 - 1e-9
            g = dst.create_group(group)
            for n in names:
                data = src[group][n][:][keep]
                dtype = np.float64 if n == "time_s" else np.float32
                g.create_dataset(n, data=data.astype(dtype), compression="gzip", shuffle=True)
    for p in sorted(DATA.iterdir()):
        print(p, p.stat().st_size)


if __name__ == "__main__":
    main()

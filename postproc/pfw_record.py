"""Reader and writer for pfwheel's drop-record CSV format (docs/identification.md).
A library to import, not a command.

    # key = value        optional metadata lines before the header
    time_s,accel_mps2[,wheel_angle_rad]
    0,0
    ...

read_record(path) -> dict with numpy arrays "time_s", "accel_mps2", optionally
"wheel_angle_rad", and "metadata" (dict of str -> str, unknown keys kept);
a bad record raises RecordError naming the file, the line and the rule.
write_record(path, rec) writes such a dict back (floats round-trip exactly);
meta_float(rec, key, default) reads a metadata value as a number.

Usage, from the repository root (or with postproc/ on sys.path):

    /usr/bin/python3 -c '
    import sys; sys.path.insert(0, "postproc")
    import pfw_record
    rec = pfw_record.read_record("out/rdt_small/record.csv")
    print(len(rec["time_s"]), pfw_record.meta_float(rec, "mass_kg"))'

Only numpy is needed (Debian: python3-numpy, /usr/bin/python3). The plots
are postproc/plot_identify.py (a record and its identification) and
postproc/plot_drop.py (a drop run's sensors).
"""
import math
import sys

import numpy as np

KNOWN_KEYS = ("rpm", "mass_kg", "fill_pct", "gravity_mps2")


class RecordError(ValueError):
    """A bad record: names the file, the line and the rule, like pfwheel."""

    def __init__(self, path, line, rule):
        super().__init__(f"{path}: line {line}: {rule}")


def read_record(path):
    meta, cols, rows = {}, None, []
    with open(path, encoding="utf-8") as f:
        for lineno, raw in enumerate(f, start=1):
            line = raw.strip()
            if not line:
                continue
            if cols is None and line.startswith("#"):
                if "=" in line:
                    key, value = line[1:].split("=", 1)
                    meta[key.strip()] = value.strip()
                continue
            if cols is None:
                cols = [c.strip() for c in line.split(",")]
                for need in ("time_s", "accel_mps2"):
                    if need not in cols:
                        raise RecordError(path, lineno, f"missing column '{need}'")
                continue
            cells = [c.strip() for c in line.split(",")]
            if len(cells) != len(cols):
                raise RecordError(path, lineno, f"expected {len(cols)} cells")
            try:
                vals = [float(c) for c in cells]
            except ValueError:
                raise RecordError(path, lineno, "not a number") from None
            if not all(math.isfinite(v) for v in vals):
                raise RecordError(path, lineno, "NaN or infinite value")
            rows.append(vals)
    if cols is None:
        raise RecordError(path, 1, "no header line")
    data = np.array(rows, dtype=float).reshape(-1, len(cols))
    rec = {"metadata": meta, "path": path}
    for name in ("time_s", "accel_mps2", "wheel_angle_rad"):
        if name in cols:
            rec[name] = data[:, cols.index(name)]
    return rec


def write_record(path, rec):
    """Writes with repr() floats, which round-trip exactly."""
    names = ["time_s", "accel_mps2"] + (["wheel_angle_rad"] if "wheel_angle_rad" in rec else [])
    with open(path, "w", encoding="utf-8") as f:
        for k, v in sorted(rec.get("metadata", {}).items()):
            f.write(f"# {k} = {v}\n")
        f.write(",".join(names) + "\n")
        for row in zip(*(rec[n] for n in names)):
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def meta_float(rec, key, default=None):
    v = rec["metadata"].get(key)
    return default if v is None else float(v)


def _main(argv):
    """Run as a script: say that this is a library and how to use it; exit 0
    for --help / -h, 2 for anything else."""
    if argv in (["--help"], ["-h"]):
        print(__doc__)
        return 0
    print("pfw_record.py: error: a library, not a command: there is nothing to run (import it, as below)\n", file=sys.stderr)
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))

"""`pfwheel identify --json` on three synthetic drops: the contract's keys,
both estimators, the batch statistics, and a bad record among good ones.
Standard library only (h5py where installed)."""
import json
import subprocess
import sys

pfwheel, tool, outdir = sys.argv[1:4]
files = []
for seed in (1, 2, 3):
    f = f"{outdir}/batch_{seed}.csv"
    subprocess.run([tool, "make", f, "4.0", "0.1", str(seed)], check=True)
    files.append(f)
for method in ("pia", "timefit"):
    out = subprocess.run([pfwheel, "identify", "--json", "--method", method, *files], check=True,
                         capture_output=True, text=True).stdout
    doc = json.loads(out)
    assert len(doc["records"]) == 3
    for r in doc["records"]:
        for key in ("file", "method", "zeta", "fd_hz", "fn_hz", "alpha_per_s", "k_N_per_m", "c_Ns_per_m", "window_s"):
            assert key in r, key
        assert r["method"] == method
        assert r["window_s"] == 2.0
        assert abs(r["zeta"] - 0.1) < 0.015, r["zeta"]
        assert "pia" in r and "timefit" in r
        for key in ("zeta", "fd_hz", "fn_hz", "alpha_per_s", "k_N_per_m", "c_Ns_per_m"):
            assert r[key] == r[method][key], (key, method)  # top level = the chosen estimator
        assert r["timefit"]["zeta_sigma"] > 0
    b = doc["batch"]
    assert b["n"] == 3 and b["method"] == method
    for key in ("zeta", "fd_hz", "fn_hz", "alpha_per_s", "k_N_per_m", "c_Ns_per_m"):
        assert set(b[key]) == {"mean", "sd", "lo_2sigma", "hi_2sigma"}, b[key]
    assert 0 < b["zeta_normality"]["W"] <= 1
# A bad record among good ones: an error entry in its place, the others
# identified and pooled, the message on stderr, exit status 2.
bad = __file__.rsplit("/", 1)[0] + "/data/bad_nan.csv"
r = subprocess.run([pfwheel, "identify", "--json", files[0], bad, files[1]], capture_output=True, text=True)
assert r.returncode == 2, r.returncode
assert "bad_nan.csv: line 3" in r.stderr, r.stderr
doc = json.loads(r.stdout)
assert [("error" in x) for x in doc["records"]] == [False, True, False]
assert doc["records"][1]["file"] == bad and "NaN or infinite value" in doc["records"][1]["error"]
assert doc["batch"]["n"] == 2
# An HDF5 record that crashes libhdf5 among good ones: an error entry too
# (it is read in a child process), the others still identified.
segv = __file__.rsplit("/", 1)[0] + "/data/bad_libhdf5_segv.h5:/record"
r = subprocess.run([pfwheel, "identify", "--json", files[0], segv, files[1]], capture_output=True, text=True)
assert r.returncode == 2, (r.returncode, r.stderr)
doc = json.loads(r.stdout)
assert [("error" in x) for x in doc["records"]] == [False, True, False]
assert "the reader process" in doc["records"][1]["error"], doc["records"][1]
assert doc["batch"]["n"] == 2
# --mass overrides; a single record has no batch.
out = subprocess.run([pfwheel, "identify", "--json", "--mass", "10", files[0]], check=True, capture_output=True,
                     text=True).stdout
doc = json.loads(out)
assert "batch" not in doc and doc["records"][0]["mass_kg"] == 10.0
# The same record as an HDF5 group (written by h5py: the layout of
# src/io/record_h5.hpp) gives the same result as the CSV.
try:
    import h5py
    import numpy as np
    sys.path.insert(0, __file__.rsplit("/tests/", 1)[0] + "/postproc")
    from pfw_record import read_record
    rec = read_record(files[0])
    h5 = f"{outdir}/batch_1.h5"
    with h5py.File(h5, "w") as f:
        g = f.create_group("drops/run_1")
        g["time_s"] = rec["time_s"]
        g["accel_mps2"] = rec["accel_mps2"]
        for k, v in rec["metadata"].items():
            g.attrs[k] = v  # h5py writes str as a variable-length string
    a = json.loads(subprocess.run([pfwheel, "identify", "--json", files[0]], check=True, capture_output=True,
                                  text=True).stdout)["records"][0]
    b = json.loads(subprocess.run([pfwheel, "identify", "--json", h5 + ":/drops/run_1"], check=True,
                                  capture_output=True, text=True).stdout)["records"][0]
    assert a["zeta"] == b["zeta"] and a["k_N_per_m"] == b["k_N_per_m"], (a["zeta"], b["zeta"])
except ImportError:
    print("h5py not installed: HDF5 check skipped")
# The table form runs too.
subprocess.run([pfwheel, "identify", *files], check=True, capture_output=True)
print("ok")

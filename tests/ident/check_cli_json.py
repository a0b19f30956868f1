"""`pfwheel identify --json` on three synthetic drops: the contract's keys,
both estimators, and the batch statistics. Standard library only."""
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
        assert r["timefit"]["zeta_sigma"] > 0
    b = doc["batch"]
    assert b["n"] == 3 and b["method"] == method
    for key in ("zeta", "fd_hz", "fn_hz", "alpha_per_s", "k_N_per_m", "c_Ns_per_m"):
        assert set(b[key]) == {"mean", "sd", "lo_2sigma", "hi_2sigma"}, b[key]
    assert 0 < b["zeta_normality"]["W"] <= 1
# --mass overrides; a single record has no batch.
out = subprocess.run([pfwheel, "identify", "--json", "--mass", "10", files[0]], check=True, capture_output=True,
                     text=True).stdout
doc = json.loads(out)
assert "batch" not in doc and doc["records"][0]["mass_kg"] == 10.0
# The table form runs too.
subprocess.run([pfwheel, "identify", *files], check=True, capture_output=True)
print("ok")

"""`pfwheel diagnose` on the command line: the issue's JSON keys, a clean
record, a pooled pair of one condition, refusals (exit 2, nothing on stdout),
and `pfwheel identify --model`. Standard library only."""
import json
import subprocess
import sys

pfwheel, tool, outdir = sys.argv[1:4]


def make(name, effect, seed, noise_seed=None):
    f = f"{outdir}/{name}.csv"
    cmd = [tool, "make", f, effect, str(seed)] + ([str(noise_seed)] if noise_seed else [])
    subprocess.run(cmd, check=True, capture_output=True)
    return f


def diagnose(*files):
    out = subprocess.run([pfwheel, "diagnose", "--json", *files], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


clean = make("clean", "none", 1)
rot_a = make("rot_a", "rotation_locked", 3)
rot_b = make("rot_b", "rotation_locked", 3, 77)
fric = make("fric", "dry_friction", 2)

doc = diagnose(clean)
for key in ("baseline", "candidates", "named_cause", "gain"):
    assert key in doc, key
for key in ("parameters", "residual_rms_mps2", "residual_statistics"):
    assert key in doc["baseline"], key
assert doc["named_cause"] == "none", doc["named_cause"]
assert doc["gain"] == 0.0 and doc["pooled"] is False
names = [c["name"] for c in doc["candidates"]]
assert names == ["rotation_locked", "stiffness_nonlinearity", "dry_friction", "contact_loss", "second_mode"], names
for c in doc["candidates"]:
    if not c["applicable"]:
        continue
    for key in ("signature", "p_value", "parameters", "heldout_rms_mps2", "aicc", "gain"):
        assert key in c, (c["name"], key)

doc = diagnose(rot_a, rot_b)
assert doc["pooled"] is True and doc["pooling"]["n_records"] == 2, doc.get("pooling")
assert doc["named_cause"] == "rotation_locked", doc["named_cause"]
assert doc["gain"] > 0.5, doc["gain"]
rl = doc["candidates"][0]
assert rl["parameters"]["order"] >= 1 and rl["parameters"]["line_amplitude_mps2"] > 0

# Text output.
subprocess.run([pfwheel, "diagnose", fric], check=True, capture_output=True)


def refuses(args, needle):
    p = subprocess.run([pfwheel, *args], capture_output=True, text=True)
    assert p.returncode == 2, (args, p.returncode, p.stderr)
    assert needle in p.stderr, (needle, p.stderr)
    assert p.stdout == "", p.stdout


refuses(["diagnose", f"{outdir}/no_such.csv"], "cannot open")
refuses(["diagnose", clean, rot_a], "one condition")
refuses(["diagnose", "--window", "-1", clean], "--window")

# The extended models on their own (identify --model), when wired.
p = subprocess.run([pfwheel, "identify", "--help"], capture_output=True, text=True)
if "--model" in p.stdout:
    out = subprocess.run([pfwheel, "identify", "--json", "--model", "dry_friction", fric], check=True,
                         capture_output=True, text=True).stdout
    m = json.loads(out)["records"][0]["model"]
    assert m["name"] == "dry_friction" and m["parameters"]["friction_n"] > 0, m
    refuses(["identify", "--model", "spline", fric], "--model")
print("ok")

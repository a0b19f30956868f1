#!/usr/bin/python3
"""The same drop at two time steps (issue 12, part 1), long label.

configs/rdt/small.yaml as an ensemble of 5 drops (one spun-up state, five
release phases) at rayleigh_fraction 0.075 (the config's) and 0.0375, for
the ring-geometry link law (the default) and the old step-limited one. A
physics that does not follow the step gives the same identified model at
both steps within the drop-to-drop spread: for ring_geometry, Welch's t of
the two means of zeta, fd and k must stay below the 95 % two-sided critical
value (the test fails when a mean moves by more than the spread allows).
The step-limited law is run beside it as the contrast and only reported;
since the link guard (docs/reliability.md: a carcass link stretched past
5 % stops the run, exit 3) its soft links stop the run where they would
have let the net stretch, and that is reported as the contrast's outcome.
About 12 minutes on 2 cores.

Usage: link_law_two_steps.py PFWHEEL [WORKDIR]
"""
import json
import os
import subprocess
import sys
import tempfile

from scipy import stats

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL = os.path.join(SRC, "configs", "rdt", "small.yaml")
PARAMS = ("zeta", "fd_hz", "k_N_per_m")


def ensemble(pfwheel, out, law, fraction):
    r = subprocess.run([pfwheel, "run", SMALL, "--out", out, "--quiet", "--threads", "2",
                        "--set", f"carcass.link_law={law}", "--set", f"time.rayleigh_fraction={fraction}",
                        "--set", "wheel_test.ensemble_drops=5"], capture_output=True, text=True)
    if r.returncode == 3 and law == "step_limited":
        lines = [l for l in (r.stdout + "\n" + r.stderr).splitlines() if l.strip()]
        print(f"{law} at {fraction}: stopped by a guard (exit 3): {lines[-1] if lines else ''}")
        return None
    if r.returncode != 0:
        sys.exit(f"{law} at {fraction}: exit {r.returncode}: {r.stderr}")
    e = json.load(open(os.path.join(out, "ensemble.json")))
    return {p: [d["identified"][p] for d in e["drops"] if d["identified"]] for p in PARAMS}


def main():
    pfwheel = sys.argv[1]
    work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="pfw_two_steps_")
    failed = []
    for law in ("ring_geometry", "step_limited"):
        runs = {f: ensemble(pfwheel, os.path.join(work, f"{law}_{f}"), law, f) for f in ("0.075", "0.0375")}
        if None in runs.values():
            continue  # the contrast stopped by a guard: reported above
        for p in PARAMS:
            a, b = runs["0.075"][p], runs["0.0375"][p]
            t, pval = stats.ttest_ind(a, b, equal_var=False)
            mean = lambda v: sum(v) / len(v)
            print(f"{law:13s} {p:10s} dt: {mean(a):.4g} (n {len(a)})  dt/2: {mean(b):.4g} (n {len(b)})  "
                  f"Welch t {t:+.2f}, p {pval:.3f}")
            if law == "ring_geometry" and (len(a) < 4 or len(b) < 4 or pval < 0.05):
                failed.append(f"{law} {p}: p {pval:.3f} (n {len(a)}, {len(b)})")
    if failed:
        sys.exit("the identified model moved with the step: " + "; ".join(failed))
    print("ring_geometry: the same identified model at both steps within the drop-to-drop spread")


if __name__ == "__main__":
    main()

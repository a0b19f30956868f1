#!/usr/bin/python3
"""Tests that hide an effect (issue 12, part 5), long label.

"Measured" data are made by the simulation itself on the tiny wheel
(tests/wheel/tiny_wheel.yaml) with one candidate ingredient switched on,
drawn at random among the candidates marked DRAWN below (or none), and
with fill seeds that none of extend's runs uses (1001 + 10 draw + seed;
extend's runs use the base's 1, 2, ...). Each draw's ensembles (SEEDS fills
x DROPS drops per condition) are identified by the same stage as any record
(`pfwheel compare`'s PIA) and their means written as a measured table, with
every column weighted 1 (weight_zeta, weight_fd_hz, weight_k: simulated
data have none of the thesis's table's inconsistencies, so fd and k count
at every speed). `pfwheel extend` is then given the
whole candidate list and that table, not the draw, and must
  - name the drawn candidate, with a significant positive gain;
  - name nothing (no significant gain) where the data were made with none.
extend's own runs do not depend on the table, so after the first draw every
later one reruns nothing (one sweep folder, resumed).

The draws are random (Python's random.Random(SEED)); SEED is printed and
can be given, and DRAWS is how many (one of them always "none").

Usage: hidden_effect.py PFWHEEL [WORKDIR] [--draws N] [--seed S] [--seeds N] [--drops N]
Prints each draw, what extend named and the gains, and how often it was
right; writes WORKDIR/hidden_effect.json. Exit 1 if any draw was wrong.
"""
import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = os.path.join(SRC, "tests", "wheel", "tiny_wheel.yaml")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")
# 0 and 44 rpm: at 131 rpm the tiny wheel's bounce is a spike that the PIA
# reads at its filter's floor in most drops (zeta 0.13-0.88 from one hold),
# noise that hides any ingredient (docs/validation.md).
CONDITIONS = [(50, 0), (50, 44)]

# The ingredients, each a physical change of a size a modeller would try
# (docs/extend.md): the spheres 4x stiffer (toward the real PP modulus), the
# spheres far lossier, rolling resistance between the spheres, the rig's
# pivot on a chassis that moves on a compliance (a 3-4 Hz rig mode, the
# thesis's peak at every speed), and the mill codes' rigid carcass.
CANDIDATES = [
    ("stiff_spheres", ["materials[0].youngs_modulus_pa=4.0e7"]),
    ("lossy_spheres", ["materials[0].restitution=0.2"]),
    ("rolling_resistance", ["contact.rolling=epsd", "materials[0].rolling_friction=0.3"]),
    ("chassis_compliance", ["rig.chassis_stiffness_n_per_m=3.0e4", "rig.chassis_mass_kg=40",
                            "rig.chassis_damping_ns_per_m=200"]),
    ("rigid_carcass", ["carcass.model=rigid"]),
]
DRAWN = [name for name, _ in CANDIDATES]


def run(pfwheel, args):
    r = subprocess.run([pfwheel, *args], capture_output=True, text=True, env=ENV)
    if r.returncode != 0:
        sys.exit(f"pfwheel {' '.join(args)}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.stdout


def yaml_point(overrides):
    lines = []
    for i, o in enumerate(overrides):
        k, v = o.split("=", 1)
        lines.append(("  - " if i == 0 else "    ") + f"{k}: {v}")
    return "\n".join(lines)


def truth_tables(pfwheel, work, draws, seeds, drops):
    """Runs every draw's ensembles in one sweep and writes one measured table per draw."""
    points = []
    for d, (name, sets) in enumerate(draws):
        for fill, rpm in CONDITIONS:
            for s in range(seeds):
                points.append(yaml_point([f"fill.fill_pct={fill}", f"wheel_test.rpm={rpm}",
                                          f"wheel_test.ensemble_drops={drops}", f"time.seed={1001 + 10 * d + s}",
                                          *sets]))
    sweep = os.path.join(work, "truth_sweep.yaml")
    with open(sweep, "w") as f:
        f.write(f"base: {TINY}\nthreads_per_point: 1\npoints:\n" + "\n".join(points) + "\n")
    out = os.path.join(work, "truth")
    run(pfwheel, ["sweep", sweep, "--out", out, "--jobs", "2", "--quiet"])
    placeholder = os.path.join(work, "placeholder.csv")
    with open(placeholder, "w") as f:
        f.write("fill_pct,rpm,zeta,fd_hz,k_kN_per_m\n" + "".join(f"{a},{b},0.3,5,30\n" for a, b in CONDITIONS))
    tables = []
    for d in range(len(draws)):
        per_draw = len(CONDITIONS) * seeds
        dirs = [os.path.join(out, "points", f"p{1 + d * per_draw + c:04d}") for c in range(per_draw)]
        j = json.loads(run(pfwheel, ["compare", *dirs, "--measured", placeholder, "--json", "--no-diagnose"]))
        rows = ["fill_pct,rpm,zeta,fd_hz,k_kN_per_m,weight_zeta,weight_fd_hz,weight_k"]
        for c in j["conditions"]:
            s = c["simulated"]
            rows.append(f"{c['fill_pct']},{c['rpm']},{s['zeta']['mean']!r},{s['fd_hz']['mean']!r},"
                        f"{s['k_N_per_m']['mean'] / 1e3!r},1,1,1")
        table = os.path.join(work, f"measured_draw{d + 1}.csv")
        with open(table, "w") as f:
            f.write("\n".join(rows) + "\n")
        tables.append(table)
    return tables


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("pfwheel")
    ap.add_argument("workdir", nargs="?")
    ap.add_argument("--draws", type=int, default=int(os.environ.get("PFW_HIDDEN_DRAWS", "6")))
    ap.add_argument("--seed", type=int, default=int(os.environ.get("PFW_HIDDEN_SEED", "20261220")))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--drops", type=int, default=2)
    a = ap.parse_args()
    work = a.workdir or tempfile.mkdtemp(prefix="pfw_hidden_")
    os.makedirs(work, exist_ok=True)
    rng = random.Random(a.seed)
    # One draw is always "none"; the others among the candidates, at random.
    drawn = [c for c in CANDIDATES if c[0] in DRAWN]
    draws = [drawn[rng.randrange(len(drawn))] for _ in range(a.draws - 1)] + [("none", [])]
    rng.shuffle(draws)
    print(f"hidden_effect: seed {a.seed}, {a.draws} draws ({', '.join(n for n, _ in draws)}), "
          f"{a.seeds} seeds x {a.drops} drops per condition, conditions {CONDITIONS}; work in {work}", flush=True)
    t0 = time.time()
    tables = truth_tables(a.pfwheel, work, draws, a.seeds, a.drops)
    cands = os.path.join(work, "candidates.yaml")
    with open(cands, "w") as f:
        for name, sets in CANDIDATES:
            f.write(f"- name: {name}\n  set: [{', '.join(json.dumps(s) for s in sets)}]\n")
    results, right = [], 0
    for d, ((name, _), table) in enumerate(zip(draws, tables)):
        j = json.loads(run(a.pfwheel, ["extend", TINY, "--candidates", cands, "--measured", table, "--out",
                                       os.path.join(work, "extend"), "--drops", str(a.drops), "--seeds", str(a.seeds), "--jobs", "2",
                                       "--json"]))
        named = j["named_cause"]
        want = None if name == "none" else name
        ok = named == want
        if want is not None:
            c = next(c for c in j["candidates"] if c["name"] == want)
            ok = ok and c["significant"] and c["gain"] > 0
        right += ok
        gains = {c["name"]: (c["gain"], c["gain_sd"], c["significant"]) for c in j["candidates"]}
        results.append({"draw": d + 1, "hidden": name, "named": named, "right": ok,
                        "indistinguishable_from": j["indistinguishable_from"],
                        "baseline_score": j["baseline_score"], "gains": gains})
        print(f"draw {d + 1}: hidden {name:20s} named {str(named):20s} {'right' if ok else 'WRONG'}"
              f"{' (not told apart from ' + ', '.join(j['indistinguishable_from']) + ')' if j['indistinguishable_from'] else ''}"
              f"; baseline score "
              f"{j['baseline_score']:.3f}; gains " +
              ", ".join(f"{n} {g:+.3f}+-{s:.3f}{'*' if sig else ''}" for n, (g, s, sig) in gains.items()),
              flush=True)
    summary = {"seed": a.seed, "draws": a.draws, "seeds": a.seeds, "drops": a.drops, "conditions": CONDITIONS, "right": right,
               "results": results, "wall_s": time.time() - t0}
    with open(os.path.join(work, "hidden_effect.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(f"hidden_effect: {right} of {a.draws} draws right ({time.time() - t0:.0f} s)")
    sys.exit(0 if right == a.draws else 1)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The drop test's speed against the core's, side by side in one job.

    /usr/bin/python3 tests/perf/drop_vs_drum.py [--reps N] [--config CONFIG]
                     [--threads T] [--pfwheel BIN] [--peers DIR] [--json]
                     [--keep-records DIR]

Alternates, REPS times: the drum benchmark (`pfwheel bench` on the peers'
spun drum, 3,000 steps) and one whole drop test (`pfwheel run CONFIG`), both
on THREADS threads, and prints the medians of their particle-steps/s, the
ratio of medians (issue 13's target: the full-scale drop at >= 70 % of the
drum), the drop's wall time and stage split, and each drop's peak resident
memory (its own, from wait4; the target: under 200 MB for the full wheel).
--keep-records DIR copies each drop's record.csv to DIR/record_N.csv, to
check that a change which claims to change no physics gives the same record
(compare the files but for their code_version line). A report, not a pass/fail: speed is never asserted in tests (the machine is noisy); it exits non-zero
only when a run fails. ctest runs it under the label `long` on the reduced
wheel (configs/rdt/small.yaml).
"""
import argparse
import gzip
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run_measured(cmd, **kw):
    """Runs cmd; returns (exit code, stdout, stderr, its peak resident memory in MB)."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err, **kw)
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return p.returncode, out.read().decode(), err.read().decode(), usage.ru_maxrss / 1024.0  # kB on Linux


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=3, help="repeats of each, alternated (default 3)")
    ap.add_argument("--config", default=os.path.join(ROOT, "configs", "rdt", "small.yaml"),
                    help="drop test config (default configs/rdt/small.yaml)")
    ap.add_argument("--threads", type=int, default=2, help="threads of both (default 2)")
    ap.add_argument("--pfwheel", default=os.path.join(ROOT, "build", "release", "src", "cli", "pfwheel"),
                    help="the pfwheel binary (default build/release/src/cli/pfwheel)")
    ap.add_argument("--peers", default=os.path.join(ROOT, "..", "shared", "peers"),
                    help="the peers' folder with spun_clean.data.gz (default ../shared/peers)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--keep-records", metavar="DIR", help="copy each drop's record.csv to DIR/record_N.csv")
    a = ap.parse_args()
    a.pfwheel, a.config = os.path.abspath(a.pfwheel), os.path.abspath(a.config)  # the drum runs in a scratch folder
    if not os.access(a.pfwheel, os.X_OK):
        sys.exit(f"drop_vs_drum: no pfwheel binary at {a.pfwheel} (build it, or pass --pfwheel)")
    data = os.path.join(a.peers, "spun_clean.data.gz")
    if not os.path.isfile(data):
        sys.exit(f"drop_vs_drum: {data}: the peers' spun state is missing (pass --peers)")
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    work = tempfile.mkdtemp(prefix="drop_vs_drum_")
    try:
        with gzip.open(data, "rb") as src, open(os.path.join(work, "spun_clean.data"), "wb") as dst:
            shutil.copyfileobj(src, dst)
        shutil.copy(os.path.join(ROOT, "tests", "perf", "drum_benchmark_spun.yaml"), work)
        drum, drop, walls, splits, rss = [], [], [], [], []
        for rep in range(a.reps):
            r = subprocess.run([a.pfwheel, "bench", "drum_benchmark_spun.yaml", "--settle-steps", "0", "--steps",
                                "3000", "--threads", str(a.threads), "--json"],
                               cwd=work, env=env, capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(f"drop_vs_drum: drum bench failed: {r.stderr}")
            drum.append(json.loads(r.stdout)["particle_steps_per_s"])
            out = os.path.join(work, f"drop_{rep}")
            code, _, err, peak_mb = run_measured(
                [a.pfwheel, "run", a.config, "--out", out, "--threads", str(a.threads), "--quiet"], env=env)
            if code != 0:
                sys.exit(f"drop_vs_drum: drop test failed (exit {code}): {err}")
            rss.append(peak_mb)
            if a.keep_records:
                os.makedirs(a.keep_records, exist_ok=True)
                shutil.copy(os.path.join(out, "record.csv"), os.path.join(a.keep_records, f"record_{rep + 1}.csv"))
            s = json.load(open(os.path.join(out, "summary.json")))
            drop.append(s["particle_steps_per_s"])
            walls.append(s["wall_seconds"])
            splits.append(s["stage_seconds_by_phase"]["all"])
            print(f"  repeat {rep + 1}: drum {drum[-1]:.3g}, drop {drop[-1]:.3g} particle-steps/s "
                  f"({walls[-1]:.1f} s wall, peak {rss[-1]:.0f} MB)", file=sys.stderr)
        med = statistics.median
        report = {"config": a.config, "threads": a.threads, "reps": a.reps,
                  "drum_particle_steps_per_s": drum, "drop_particle_steps_per_s": drop, "drop_wall_seconds": walls,
                  "drum_median": med(drum), "drop_median": med(drop), "ratio_of_medians": med(drop) / med(drum),
                  "drop_wall_seconds_median": med(walls),
                  "drop_stage_seconds_last": splits[-1],
                  "drop_peak_rss_mb": rss, "drop_peak_rss_mb_max": max(rss)}
        if a.json:
            print(json.dumps(report))
        else:
            print(f"drum {report['drum_median']:.3g}, drop {report['drop_median']:.3g} particle-steps/s (medians of "
                  f"{a.reps}): drop / drum {report['ratio_of_medians']:.2f} (target 0.70 at full scale); drop wall "
                  f"{report['drop_wall_seconds_median']:.1f} s, peak memory {report['drop_peak_rss_mb_max']:.0f} MB "
                  f"(target under 200 MB)")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()

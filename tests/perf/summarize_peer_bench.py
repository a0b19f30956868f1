#!/usr/bin/env python3
"""Summarise tests/perf/run_peer_bench.sh: medians, ratios, memory.

Usage: summarize_peer_bench.py OUT_DIR STEPS   (writes OUT_DIR/summary.md and summary.json)
"""
import glob
import json
import os
import re
import statistics
import sys

N = 20000


def peak_rss_mb(path):
    """Max resident set size from a /usr/bin/time -v report (MB; for mpirun, the launcher's largest child)."""
    try:
        text = open(path).read()
    except OSError:
        return None
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    return int(m.group(1)) / 1024.0 if m else None


def main():
    out, steps = sys.argv[1], int(sys.argv[2])
    runs = {}
    for path in sorted(glob.glob(os.path.join(out, "*_r*.*"))):
        base = os.path.basename(path)
        tag, ext = base.rsplit(".", 1)
        cfg, rep_no = tag.rsplit("_r", 1)
        if ext == "log":  # LAMMPS / LIGGGHTS: "Loop time of T on P procs"
            m = re.search(r"Loop time of ([0-9.eE+-]+) on", open(path).read())
            if m:
                runs.setdefault(cfg, []).append({"seconds": float(m.group(1)), "rep": rep_no,
                                                 "rss": peak_rss_mb(os.path.join(out, tag + ".time"))})
        elif ext == "json" and base != "summary.json":
            j = json.load(open(path))
            runs.setdefault(cfg, []).append({"seconds": j["seconds"], "rep": rep_no,
                                             "rss": peak_rss_mb(os.path.join(out, tag + ".time")),
                                             "contacts": j["contacts_per_particle"], "builds": j["neighbour_builds"]})
    table = {}
    for cfg, rs in sorted(runs.items()):
        rates = sorted(N * steps / r["seconds"] for r in rs)
        rss = [r["rss"] for r in rs if r["rss"] is not None]
        table[cfg] = {"runs": len(rs), "min": rates[0], "median": statistics.median(rates), "max": rates[-1],
                      "peak_rss_mb": max(rss) if rss else None}
    ratios = {}
    def ratio(a, b):
        if a in table and b in table:
            ratios[f"{a} / {b}"] = table[a]["median"] / table[b]["median"]
    ratio("pfwheel_t2", "lammps_np2")
    ratio("pfwheel_t1", "lammps_np1")
    ratio("pfwheel_t2", "liggghts_np2")
    # The same ratios within each repeat: the codes of one repeat ran minutes
    # apart, so these pair runs that saw the same state of a noisy machine.
    rate = {(cfg, r["rep"]): N * steps / r["seconds"] for cfg, rs in runs.items() for r in rs}
    reps = sorted({r for (_, r) in rate}, key=int)
    pairs = [("pfwheel_t2", "lammps_np2"), ("pfwheel_t1", "lammps_np1")]
    per_repeat = {f"{a} / {b}": {r: rate[(a, r)] / rate[(b, r)] for r in reps if (a, r) in rate and (b, r) in rate}
                  for a, b in pairs}
    json.dump({"steps": steps, "particles": N, "table": table, "ratios_of_medians": ratios,
               "ratios_per_repeat": per_repeat},
              open(os.path.join(out, "summary.json"), "w"), indent=2)
    lines = [f"# Peer benchmark: {N} spheres, {steps} steps, particle-steps/s", "",
             "| code | runs | min | median | max | peak RSS (MB) |", "|---|---|---|---|---|---|"]
    for cfg, t in table.items():
        rss = f"{t['peak_rss_mb']:.0f}" if t["peak_rss_mb"] else "?"
        lines.append(f"| {cfg} | {t['runs']} | {t['min']:.3g} | **{t['median']:.3g}** | {t['max']:.3g} | {rss} |")
    lines += ["", "| ratio of medians | value |", "|---|---|"]
    lines += [f"| {k} | {v:.2f} |" for k, v in ratios.items()]
    lines += ["", "| ratio in each repeat | " + " | ".join(reps) + " | median |", "|---|" + "---|" * (len(reps) + 1)]
    for k, v in per_repeat.items():
        cells = [f"{v[r]:.2f}" if r in v else "" for r in reps]
        med = f"{statistics.median(v.values()):.2f}" if v else ""
        lines.append(f"| {k} | " + " | ".join(cells) + f" | {med} |")
    open(os.path.join(out, "summary.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

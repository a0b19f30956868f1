#!/usr/bin/python3
"""Fit solver benchmark (docs/benchmarks.md, "Fit solver"): two pfwheel
binaries on the same records, interleaved.

usage: bench_fit_solver.py REPS OUTDIR A=PFWHEEL B=PFWHEEL -- RECORD...
For each rep, each record, each binary (order alternating per rep): runs
`diagnose --json` and `identify --method timefit --json` and takes the
child's user+sys CPU time (getrusage: the machine is shared, wall time is
not the cost); keeps the JSON of the first rep. Prints per-record medians
and their ratios, then the fits' differences: named cause, relative
parameter differences (baseline, named cause, timefit), which binary found
the lower fitted RMS residual of each fit.
"""
import glob, json, os, resource, statistics, subprocess, sys, time

reps = int(sys.argv[1]); outdir = sys.argv[2]
i = sys.argv.index('--')
bins = [a.split('=', 1) for a in sys.argv[3:i]]
recs = sys.argv[i + 1:]
os.makedirs(outdir, exist_ok=True)
cmds = {'diagnose': ['diagnose', '--json'], 'timefit': ['identify', '--method', 'timefit', '--json']}
cpu = {}  # (bin, cmd, rec) -> [s]
wall = {}
for rep in range(reps):
    order = bins if rep % 2 == 0 else bins[::-1]
    for rec in recs:
        for cname, args in cmds.items():
            for bname, exe in order:
                r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                out = subprocess.run([exe] + args + [rec], capture_output=True, text=True, check=True).stdout
                t1 = time.perf_counter()
                r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                c = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
                key = (bname, cname, os.path.basename(rec))
                cpu.setdefault(key, []).append(c)
                wall.setdefault(key, []).append(t1 - t0)
                if rep == 0:
                    with open(os.path.join(outdir, f'{bname}.{cname}.{os.path.basename(rec)}.json'), 'w') as f:
                        f.write(out)
json.dump({'|'.join(k): v for k, v in cpu.items()}, open(os.path.join(outdir, 'cpu.json'), 'w'), indent=1)
json.dump({'|'.join(k): v for k, v in wall.items()}, open(os.path.join(outdir, 'wall.json'), 'w'), indent=1)
names = [b for b, _ in bins]
for cname in cmds:
    print(f'== {cname}: median CPU s per record over {reps} reps ' + ' '.join(names) +
          (f'  ratio {names[1]}/{names[0]}' if len(names) == 2 else ''))
    tot = {b: [] for b in names}
    ratios = []
    for rec in recs:
        r = os.path.basename(rec)
        meds = [statistics.median(cpu[(b, cname, r)]) for b in names]
        for b, m in zip(names, meds): tot[b].append(m)
        line = f'  {r:32s}' + ''.join(f' {m:7.3f}' for m in meds)
        if len(meds) == 2:
            ratios.append(meds[1] / meds[0]); line += f'  {meds[1] / meds[0]:6.3f}'
        print(line)
    line = '  median over records            ' + ''.join(f' {statistics.median(tot[b]):7.3f}' for b in names)
    if ratios: line += f'  {statistics.median(ratios):6.3f} (median ratio), {sum(tot[names[1]]) / sum(tot[names[0]]):6.3f} (total ratio)'
    print(line)

# ---- the fits' differences ----
A, B = names
def rel(a, b): return 0.0 if a == b else abs(a - b) / max(abs(a), 1e-12)
def pdiff(pa, pb):
    return max(((rel(pa[k], pb[k]), k) for k in pa if isinstance(pa[k], float) and 'offset' not in k and 'phase' not in k), default=(0.0, ''))
lower = {'A': 0, 'B': 0, 'same': 0}; rms_ratio = []
worst_rms = []
print(f'{"record":28s} {"named cause":24s} {"baseline max rel dp":>22s} {"named max rel dp":>30s} {"timefit max rel dp":>26s}')
for fa in sorted(glob.glob(os.path.join(outdir, f'{A}.diagnose.*.json'))):
    rec = os.path.basename(fa)[len(A) + len('.diagnose.'):-len('.json')]
    ja = json.load(open(fa)); jb = json.load(open(fa.replace(f'/{A}.', f'/{B}.')))
    ta = json.load(open(os.path.join(outdir, f'{A}.timefit.{rec}.json')))
    tb = json.load(open(os.path.join(outdir, f'{B}.timefit.{rec}.json')))
    ra, rb = ja['records'][0], jb['records'][0]
    fits = [('baseline', ra['baseline'], rb['baseline'])] + [
        (ca['name'], ca, cb) for ca, cb in zip(ra['candidates'], rb['candidates']) if ca.get('applicable')]
    for name, fa_, fb_ in fits:
        a = fa_['residual']['rms_mps2'] if 'residual' in fa_ else fa_['residual_rms_mps2']
        b = fb_['residual']['rms_mps2'] if 'residual' in fb_ else fb_['residual_rms_mps2']
        r = b / a; rms_ratio.append((r, rec, name))
        lower['same' if abs(r - 1) < 1e-6 else ('B' if r < 1 else 'A')] += 1
    bd = pdiff(ja['baseline']['parameters'], jb['baseline']['parameters'])
    nc = ja['named_cause']; nd = (0.0, '-')
    if nc == jb['named_cause']:
        ca = [c for c in ja['candidates'] if c['name'] == nc]; cb = [c for c in jb['candidates'] if c['name'] == nc]
        if ca: nd = pdiff(ca[0]['parameters'], cb[0]['parameters'])
    else: nc += f' -> {jb["named_cause"]} DIFFERENT'
    ka = ta['records'][0]['timefit'] if 'records' in ta else ta
    kb = tb['records'][0]['timefit'] if 'records' in tb else tb
    td = pdiff({k: v for k, v in ka.items() if not k.endswith('sigma') and 'sigma' not in k}, kb)
    print(f'{rec[:-4]:28s} {nc:24s} {bd[0]:9.1e} {bd[1]:12s} {nd[0]:9.1e} {nd[1]:20s} {td[0]:9.1e} {td[1]:16s}')
print(f'fits (baseline + applicable candidates) with the lower fitted RMS: {A} {lower["A"]}, {B} {lower["B"]}, equal to 1e-6: {lower["same"]}')
rms_ratio.sort()
print('RMS ratio B/A: smallest', [f'{r:.4f} {rec} {n}' for r, rec, n in rms_ratio[:4]])
print('               largest ', [f'{r:.4f} {rec} {n}' for r, rec, n in rms_ratio[-4:]])
# offsets (near 0: absolute differences)
mo = []
for fa in sorted(glob.glob(os.path.join(outdir, f'{A}.diagnose.*.json'))):
    ja = json.load(open(fa)); jb = json.load(open(fa.replace(f'/{A}.', f'/{B}.')))
    mo.append((abs(ja['baseline']['parameters']['offset_mps2'] - jb['baseline']['parameters']['offset_mps2']), os.path.basename(fa), 'baseline'))
    nc = ja['named_cause']
    for ca, cb in zip(ja['candidates'], jb['candidates']):
        if ca['name'] == nc and 'parameters' in ca:
            mo.append((abs(ca['parameters']['offset_mps2'] - cb['parameters']['offset_mps2']), os.path.basename(fa), nc))
print('largest offset difference (baseline and named cause): %.2e m/s^2 (%s %s)' % max(mo))

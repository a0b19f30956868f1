#!/usr/bin/python3
"""Plot a drop record and its identification: raw and filtered acceleration,
the impact up close, the Hilbert envelope with the PIA's exponential fit, the
timefit model, and the window's spectrum with the PIA's fd.

    /usr/bin/python3 postproc/plot_identify.py RECORD.csv [--pfwheel PATH] [-o out.png]

The numbers (impact, fits, fd) come from `pfwheel identify --json`; the
filtered signal, envelope and spectrum are recomputed here with scipy.signal
by the same construction (Butterworth order 12 at 28 Hz, sosfiltfilt with odd
padding, FFT Hilbert, 8x zero-padded rectangular-window spectrum), which
tests/ident/test_scipy_crosscheck.py checks against pfwheel sample by sample.

Impact times drawn:
  detected impact  the identification's: the first sample more than 4
                   standard deviations above the free-fall plateau; the
                   analysis window (--window, 2 s) starts there;
  timefit impact   the sample the timefit chose, the best fit among those
                   from 24 ms before to 3 samples after the detected one;
  first contact    for a simulated record only: the simulation's own impact,
                   the first step with the carcass on the pad, from the run's
                   summary.json (found beside the record, or --summary).

pfwheel is looked for, in this order: --pfwheel PATH; the environment
variable PFWHEEL; the build trees of this checkout (build/ci, build/release,
build/debug beside this script's folder, whatever the current directory);
pfwheel on PATH. A --pfwheel or PFWHEEL that names no executable is an error
(exit 2), not a reason to use another binary; so is finding none, with the
places looked at.

Needs Debian's python3-numpy, -scipy, -matplotlib (/usr/bin/python3).
"""
import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from pfw_record import RecordError, read_record  # noqa: E402

ORDER, CUTOFF_HZ = 12, 28.0  # src/signal/butterworth.hpp defaults
SOURCE_ROOT = HERE.parent
# The configure presets' build folders (CMakePresets.json), in order of preference.
BUILD_TREES = ("build/ci", "build/release", "build/debug")
BINARY_IN_TREE = "src/cli/pfwheel"
HOW_TO_SAY = ("Say where it is with --pfwheel PATH or the environment variable PFWHEEL=PATH, or build it "
              f"(in {SOURCE_ROOT}: cmake --preset ci && cmake --build --preset ci --target pfwheel).")

# The same styles as plot_drop.py's event lines.
DETECTED = dict(color="tab:purple", linestyle="-.", linewidth=1.3)
TIMEFIT_IMPACT = dict(color="tab:green", linestyle=":", linewidth=1.6)
CONTACT = dict(color="tab:brown", linestyle="--", linewidth=1.3)
RELEASE = dict(color="0.35", linestyle=":", linewidth=1.2)


def fail(msg, code=2):
    print(f"plot_identify.py: error: {msg}", file=sys.stderr)
    sys.exit(code)


def _executable(path):
    return os.path.isfile(path) and os.access(path, os.X_OK)


def _why_not(path):
    if not os.path.exists(path):
        return "no such file"
    if not os.path.isfile(path):
        return "not a file"
    return "not executable"


def find_pfwheel(option):
    """The pfwheel binary: --pfwheel, $PFWHEEL, this checkout's build trees,
    then PATH. Exits 2 naming the places looked at when there is none."""
    for how, value in (("--pfwheel", option), ("PFWHEEL", os.environ.get("PFWHEEL"))):
        if not value:
            continue
        if _executable(value):
            return os.path.abspath(value)
        if os.sep not in value and shutil.which(value):  # a bare command name
            return shutil.which(value)
        shown = f"--pfwheel {value}" if how == "--pfwheel" else f"PFWHEEL={value}"
        fail(f"cannot use pfwheel: {shown}: {_why_not(value)}.\n"
             f"Looked at: {os.path.abspath(value)} (named by {how}; a binary named there is used alone, "
             f"nothing else is searched).\n{HOW_TO_SAY}")
    looked = ["--pfwheel: not given", "PFWHEEL: not set"]
    for tree in BUILD_TREES:
        path = SOURCE_ROOT / tree / BINARY_IN_TREE
        if _executable(path):
            return str(path)
        looked.append(f"{path}: {_why_not(path)}")
    found = shutil.which("pfwheel")
    if found:
        return found
    looked.append(f"PATH ({os.environ.get('PATH', '')}): no pfwheel")
    fail("cannot find pfwheel. Looked at, in order:\n  " + "\n  ".join(looked) + "\n" + HOW_TO_SAY)


def identify(pfwheel, record, window_s, mass_kg):
    cmd = [pfwheel, "identify", "--json", "--window", repr(window_s), record]
    if mass_kg is not None:
        cmd += ["--mass", repr(mass_kg)]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        fail(f"cannot run {pfwheel}: {e}")
    if r.returncode != 0:
        sys.stderr.write(r.stderr)
        fail(f"`{' '.join(cmd)}` failed (exit status {r.returncode}); its message is above", r.returncode)
    rec = json.loads(r.stdout)["records"][0]
    if "error" in rec:
        fail(rec["error"])
    return rec


def drop_summary(option, record):
    """The drop run's summary.json: --summary, or the one beside the record."""
    if option == "none":
        return None
    path = pathlib.Path(option) if option else pathlib.Path(record).resolve().parent / "summary.json"
    if not path.is_file():
        if option:
            fail(f"--summary {option}: no such file")
        return None
    try:
        s = json.loads(path.read_text())
    except ValueError as e:
        fail(f"{path}: not JSON: {e}")
    return s if isinstance(s, dict) and "impact_time_s" in s else None


def main():
    ap = argparse.ArgumentParser(prog="plot_identify.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("record", metavar="RECORD.csv",
                    help="a drop record in the CSV format of docs/identification.md (e.g. OUT/record.csv of a drop run)")
    ap.add_argument("--pfwheel", metavar="PATH",
                    help="the pfwheel binary (default: $PFWHEEL, then build/{ci,release,debug}/src/cli/pfwheel "
                         "of this checkout, then pfwheel on PATH)")
    ap.add_argument("--window", type=float, default=2.0, metavar="S",
                    help="analysis window after the impact, s (pfwheel identify --window; default 2)")
    ap.add_argument("--mass", type=float, metavar="KG",
                    help="wheel mass, kg, for k and c (pfwheel identify --mass; default: the record's mass_kg)")
    ap.add_argument("--summary", metavar="JSON",
                    help="summary.json of the drop run that wrote the record, for its first-contact and release "
                         "times (default: summary.json beside RECORD, if there is one; 'none': leave them out)")
    ap.add_argument("-o", "--output", metavar="PNG",
                    help="image file to write (default: RECORD with .png); the format follows its extension")
    a = ap.parse_args()

    pfwheel = find_pfwheel(a.pfwheel)
    res = identify(pfwheel, a.record, a.window, a.mass)
    try:
        rec = read_record(a.record)
    except (OSError, RecordError) as e:
        fail(str(e))
    summary = drop_summary(a.summary, a.record)
    t, acc = rec["time_s"], rec["accel_mps2"]
    fs = res["fs_hz"]
    sos = signal.butter(ORDER, CUTOFF_HZ, fs=fs, output="sos")
    filt = signal.sosfiltfilt(sos, acc)
    t_det = res["impact_time_s"]
    i0 = int(np.argmin(np.abs(t - t_det)))
    n = int(round(res["window_s"] * fs))
    tw = np.arange(n) / fs
    win = filt[i0:i0 + n]
    env = np.abs(signal.hilbert(win))
    pia, tf = res["pia"], res["timefit"]
    t_tf = tf["impact_time_s"]

    events = [(t_det, DETECTED, f"detected impact, t = {t_det:.3f} s: the identification's, the first\n"
                                f"sample > 4 sd above the free-fall plateau; the window starts here"),
              (t_tf, TIMEFIT_IMPACT, f"timefit impact, t = {t_tf:.3f} s ({1e3 * (t_tf - t_det):+.0f} ms): the best\n"
                                     f"fit among -24 ms .. +3 samples of the detected one")]
    if summary is not None and summary.get("impact_time_s", -1) >= 0:
        tc = summary["impact_time_s"]
        events.append((tc, CONTACT, f"first contact, t = {tc:.3f} s ({abs(1e3 * (t_det - tc)):.0f} ms "
                                    f"{'before' if t_det >= tc else 'after'} the detected):\n"
                                    f"the simulation's impact, the carcass touches the pad (summary.json)"))
    if summary is not None and summary.get("release_time_s", -1) >= 0:
        tr = summary["release_time_s"]
        events.append((tr, RELEASE, f"release, t = {tr:.3f} s: the arm lets go (summary.json)"))

    fig, ax = plt.subplots(4, 1, figsize=(13, 15), layout="constrained", height_ratios=[1, 1, 1.1, 1])
    name = os.path.basename(a.record)
    ax[0].set_title(f"{name}: {res['method']} zeta {res['zeta']:.3g}, fd {res['fd_hz']:.3g} Hz, "
                    f"k {res['k_N_per_m'] / 1e3:.3g} kN/m, c {res['c_Ns_per_m']:.3g} N s/m, mass {res['mass_kg']:.3g} kg"
                    f"   (timefit: zeta {tf['zeta']:.3g}, fd {tf['fd_hz']:.3g} Hz)", fontsize=10)
    for k in (0, 1):
        ax[k].plot(t, acc, lw=0.7, color="0.55", label="record (raw)", zorder=3)
        ax[k].plot(t, filt, lw=1.2, color="tab:blue", label=f"low-pass {CUTOFF_HZ:g} Hz, order {ORDER}, zero phase\n"
                                                            "(the PIA's filter)", zorder=4)
        ax[k].axvspan(t_det, t_det + res["window_s"], color="tab:purple", alpha=0.06, zorder=1,
                      label=f"analysis window: {res['window_s']:g} s from the detected impact")
        for tx, style, label in events:
            ax[k].axvline(tx, zorder=5, label=label, **style)
        ax[k].set_ylabel("acceleration [m/s²]")
        ax[k].grid(alpha=0.3)
    ax[0].set_xlabel("time [s] (the record's time_s)")
    h, lab = ax[0].get_legend_handles_labels()
    ax[0].legend(h[:3], lab[:3], fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    t_first = min(tx for tx, style, _ in events if style is not RELEASE)
    ax[1].set_xlim(t_first - 0.08, t_det + 0.25)
    sel = (t >= t_first - 0.08) & (t <= t_det + 0.25)
    lo, hi = min(acc[sel].min(), filt[sel].min()), max(acc[sel].max(), filt[sel].max())
    ax[1].set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    ax[1].set_title("the impact up close (same lines)", fontsize=10, loc="left")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(h[3:], lab[3:], fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0,
                 title="events (in both panels above)", title_fontsize=9)

    ax[2].plot(tw, win, lw=1.5, color="tab:blue", label="filtered record in the window", zorder=3)
    ax[2].plot(tw, env, lw=1.1, color="tab:orange", label="its Hilbert envelope", zorder=2)
    lo, hi = pia["envelope_fit_s"]
    tt = np.linspace(lo, hi, 200)
    ax[2].plot(tt, pia["envelope_amplitude_mps2"] * np.exp(-pia["alpha_per_s"] * tt), "r--", lw=1.6, zorder=5,
               label=f"PIA's exponential fit to the envelope\n({lo:.2f}-{hi:.2f} s): "
                     f"alpha {pia['alpha_per_s']:.3g} 1/s, zeta {pia['zeta']:.3f}")
    wn = 2 * np.pi * tf["fn_hz"]
    ti = tw - (t_tf - t_det)
    with np.errstate(invalid="ignore"):
        model = np.where(ti >= 0, tf["amplitude_mps2"] * np.exp(-tf["zeta"] * wn * ti)
                         * np.cos(wn * np.sqrt(1 - tf["zeta"] ** 2) * ti + tf["phase_rad"]) + tf["offset_mps2"], np.nan)
    ax[2].plot(tw, model, color="tab:green", ls="--", lw=1.1, zorder=4,
               label=f"timefit model (unfiltered), from its impact:\nfn {tf['fn_hz']:.3f} Hz, zeta {tf['zeta']:.3f}")
    ax[2].set(xlabel="time after the detected impact [s]", ylabel="acceleration [m/s²]")
    ax[2].set_title("the analysis window: the PIA's envelope fit and the timefit", fontsize=10, loc="left")
    ax[2].grid(alpha=0.3)
    ax[2].legend(fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)

    nfft = 1
    while nfft < 8 * n:
        nfft *= 2
    f = np.fft.rfftfreq(nfft, 1 / fs)
    amp = np.abs(np.fft.rfft(win, nfft)) / fs
    ax[3].plot(f, amp, color="tab:blue", label="amplitude spectrum of the window\n(8x zero-padded)")
    ax[3].axvline(pia["fd_hz"], color="r", ls="--", label=f"PIA fd {pia['fd_hz']:.3f} Hz (the highest peak)")
    ax[3].axvline(tf["fd_hz"], color="g", ls=":", lw=1.6, label=f"timefit fd {tf['fd_hz']:.3f} Hz")
    ax[3].axvline(CUTOFF_HZ, color="0.5", ls="-", lw=0.8, label=f"low-pass cutoff {CUTOFF_HZ:g} Hz")
    ax[3].set(xlim=(0, min(40.0, fs / 2)), xlabel="frequency [Hz]", ylabel="|A(f)| [m/s]")
    ax[3].set_title("the window's spectrum", fontsize=10, loc="left")
    ax[3].grid(alpha=0.3)
    ax[3].legend(fontsize=8.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)

    out = a.output or os.path.splitext(a.record)[0] + ".png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Plot a drop record and its identification: raw and filtered acceleration,
the Hilbert envelope with the PIA's exponential fit, the timefit model, and
the window's spectrum with the PIA's fd.

    /usr/bin/python3 postproc/plot_identify.py RECORD.csv [--pfwheel build/ci/src/cli/pfwheel] [-o out.png]

The numbers (impact, fits, fd) come from `pfwheel identify --json`; the
filtered signal, envelope and spectrum are recomputed here with scipy.signal
by the same construction (Butterworth order 12 at 28 Hz, sosfiltfilt with odd
padding, FFT Hilbert, 8x zero-padded rectangular-window spectrum), which
tests/ident/test_scipy_crosscheck.py checks against pfwheel sample by sample.
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import signal  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pfw_record import read_record  # noqa: E402

ORDER, CUTOFF_HZ = 12, 28.0  # src/signal/butterworth.hpp defaults


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("record")
    ap.add_argument("--pfwheel", default="build/ci/src/cli/pfwheel")
    ap.add_argument("--window", type=float, default=2.0)
    ap.add_argument("--mass", type=float)
    ap.add_argument("-o", "--output", default=None, help="image file (default: RECORD.png)")
    a = ap.parse_args()

    cmd = [a.pfwheel, "identify", "--json", "--window", str(a.window), a.record]
    if a.mass:
        cmd += ["--mass", str(a.mass)]
    res = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)["records"][0]
    rec = read_record(a.record)
    t, acc = rec["time_s"], rec["accel_mps2"]
    fs = res["fs_hz"]
    sos = signal.butter(ORDER, CUTOFF_HZ, fs=fs, output="sos")
    filt = signal.sosfiltfilt(sos, acc)
    i0 = int(np.argmin(np.abs(t - res["impact_time_s"])))
    n = int(round(res["window_s"] * fs))
    tw = np.arange(n) / fs
    win = filt[i0:i0 + n]
    env = np.abs(signal.hilbert(win))
    pia, tf = res["pia"], res["timefit"]

    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    ax[0].plot(t, acc, lw=0.5, color="0.6", label="record")
    ax[0].plot(t, filt, lw=1.0, label=f"low-pass {CUTOFF_HZ:g} Hz, order {ORDER}, zero phase")
    ax[0].axvline(res["impact_time_s"], color="k", ls=":", label="impact")
    ax[0].set(xlabel="time (s)", ylabel="acceleration (m/s$^2$)", title=os.path.basename(a.record))
    ax[0].legend(fontsize=8)

    ax[1].plot(tw, win, lw=0.8, label="filtered window")
    ax[1].plot(tw, env, lw=1.0, label="Hilbert envelope")
    lo, hi = pia["envelope_fit_s"]
    tt = np.linspace(lo, hi, 200)
    ax[1].plot(tt, pia["envelope_amplitude_mps2"] * np.exp(-pia["alpha_per_s"] * tt), "r--",
               label=f"PIA fit: alpha {pia['alpha_per_s']:.3g}/s, zeta {pia['zeta']:.3f}")
    wn = 2 * np.pi * tf["fn_hz"]
    ti = tw - (res["timefit"]["impact_time_s"] - res["impact_time_s"])
    model = np.where(ti >= 0, tf["amplitude_mps2"] * np.exp(-tf["zeta"] * wn * ti)
                     * np.cos(wn * np.sqrt(1 - tf["zeta"] ** 2) * ti + tf["phase_rad"]) + tf["offset_mps2"], np.nan)
    ax[1].plot(tw, model, "g", lw=0.8, alpha=0.8,
               label=f"timefit: fn {tf['fn_hz']:.3f} Hz, zeta {tf['zeta']:.3f} (unfiltered model)")
    ax[1].set(xlabel="time after impact (s)", ylabel="m/s$^2$")
    ax[1].legend(fontsize=8)

    nfft = 1
    while nfft < 8 * n:
        nfft *= 2
    f = np.fft.rfftfreq(nfft, 1 / fs)
    amp = np.abs(np.fft.rfft(win, nfft)) / fs
    ax[2].plot(f, amp)
    ax[2].axvline(pia["fd_hz"], color="r", ls="--", label=f"PIA fd {pia['fd_hz']:.3f} Hz (highest peak)")
    ax[2].axvline(tf["fd_hz"], color="g", ls=":", label=f"timefit fd {tf['fd_hz']:.3f} Hz")
    ax[2].set(xlim=(0, 40), xlabel="frequency (Hz)", ylabel="|A(f)| (m/s)")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    out = a.output or os.path.splitext(a.record)[0] + ".png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()

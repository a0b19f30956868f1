"""Cross-check of the PIA's filter, envelope and spectrum against scipy.signal
on the same record. Skipped, with a message, where Debian's python3-scipy is
not installed. The C++ side is dumped by pfw_ident_tool (env PFW_IDENT_TOOL).
"""
import json
import os
import subprocess

import pytest

np = pytest.importorskip("numpy", reason="numpy not installed (Debian: python3-numpy)")
signal = pytest.importorskip("scipy.signal", reason="scipy not installed (Debian: python3-scipy): cross-check skipped")

TOOL = os.environ.get("PFW_IDENT_TOOL")


@pytest.fixture(scope="module")
def dumped(tmp_path_factory):
    if not TOOL:
        pytest.skip("PFW_IDENT_TOOL not set (run through ctest)")
    d = tmp_path_factory.mktemp("xcheck")
    rec = d / "drop.csv"
    subprocess.run([TOOL, "make", str(rec), "4.0", "0.1", "3"], check=True)
    subprocess.run([TOOL, "dump", str(rec), str(d)], check=True)
    import sys
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "postproc"))
    from pfw_record import read_record  # the project's own reader

    r = read_record(str(rec))
    info = json.loads((d / "info.json").read_text())
    return r, info, d


def _col(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)


def test_filter_matches_sosfiltfilt(dumped):
    r, info, d = dumped
    sos = signal.butter(info["order"], info["cutoff_hz"], fs=info["fs_hz"], output="sos")
    ref = signal.sosfiltfilt(sos, r["accel_mps2"])  # default: odd padding, padlen 3 (2 n + 1)
    ours = _col(d / "filtered.csv")
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(ours - ref)) < 1e-9 * scale


def test_envelope_matches_hilbert(dumped):
    r, info, d = dumped
    filt = _col(d / "filtered.csv")
    i0, n = info["impact_index"], info["window_n"]
    ref = np.abs(signal.hilbert(filt[i0:i0 + n]))
    ours = _col(d / "envelope.csv")
    assert ours.shape == ref.shape
    assert np.max(np.abs(ours - ref)) < 1e-9 * np.max(ref)


def test_spectrum_matches_rfft(dumped):
    r, info, d = dumped
    filt = _col(d / "filtered.csv")
    i0, n = info["impact_index"], info["window_n"]
    nfft = 1
    while nfft < 8 * n:
        nfft *= 2
    ref = np.abs(np.fft.rfft(filt[i0:i0 + n], nfft)) / info["fs_hz"]
    ours = _col(d / "spectrum.csv")
    assert np.allclose(ours[:, 0], np.fft.rfftfreq(nfft, 1 / info["fs_hz"]), rtol=0, atol=1e-12)
    assert np.max(np.abs(ours[:, 1] - ref)) < 1e-9 * np.max(ref)
    # the highest peak above 1/T, refined parabolically on log amplitude
    f = ours[:, 0]
    k = np.argmax(np.where(f >= 1 / (n / info["fs_hz"]), ref, -1))
    a, b, c = np.log(ref[k - 1:k + 2])
    fpk = f[k] + 0.5 * (a - c) / (a - 2 * b + c) * (f[1] - f[0])
    assert abs(fpk - info["fd_hz"]) < 1e-9

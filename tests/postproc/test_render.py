"""postproc/render_run.py through ParaView's pvbatch under Xvfb, on a short
drop of the reduced wheel (long label: needs Debian's paraview,
python3-paraview and xvfb, which .ci/install-deps.sh does not install)."""
import os
import shutil
import subprocess

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_frames_of_a_drop(tmp_path):
    assert shutil.which("pvbatch") and shutil.which("xvfb-run"), \
        "needs pvbatch and xvfb-run: apt-get install paraview python3-paraview xvfb xauth"
    out = tmp_path / "drop"
    subprocess.run([PFWHEEL, "run", os.path.join(SRC, "configs", "rdt", "small.yaml"), "--set", "fill.fill_pct=30",
                    "--set", "wheel_test.spin_min_s=0.05", "--set", "wheel_test.spin_max_s=0.1",
                    "--set", "wheel_test.drop_height_m=0.01", "--set", "wheel_test.after_impact_s=0.3",
                    "--out", str(out), "--quiet"], check=True)
    p = subprocess.run(["xvfb-run", "-a", "pvbatch", os.path.join(SRC, "postproc", "render_run.py"), str(out),
                        "--every", "4", "--size", "640", "480"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    frames = sorted((out / "frames").glob("frame_*.png"))
    assert frames and all(f.stat().st_size > 5000 for f in frames), frames
    assert "frames" in p.stdout and "speed range" in p.stdout

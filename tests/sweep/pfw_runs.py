"""What the charge and drum tests of this folder share: the binary (PFWHEEL,
set by ctest), the environment its runs get, and `pfwheel run` with its
summary.json."""
import json
import os
import subprocess

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")


def run(*args, check=True):
    """pfwheel run ARGS; with check, an exit other than 0 fails the test with its output."""
    p = subprocess.run([PFWHEEL, "run", *args], capture_output=True, text=True, env=ENV)
    if check and p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)

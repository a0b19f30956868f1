"""The postproc scripts (postproc/*.py): their --help, their every option's
help text, the plots on a real small drop run's outputs, and how
plot_identify.py finds pfwheel.

Fixtures: data/drop_small/, what the plots read of a run of
configs/rdt/small.yaml (rebuilt by make_fixtures.py). Run by ctest
(tests/postproc/CMakeLists.txt) with PFWHEEL set to the binary, or by hand:

    /usr/bin/python3 -m pytest -q tests/postproc

(PFWHEEL unset: the build trees of this checkout; the test that needs a real
pfwheel is skipped where there is none.)
"""
import ast
import os
import pathlib
import shutil
import stat
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
SRC = HERE.parent.parent
POSTPROC = SRC / "postproc"
DATA = HERE / "data" / "drop_small"
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
SCRIPTS = ("plot_drop.py", "plot_identify.py", "pfw_record.py", "critical_speed.py", "plot_zeta_rpm.py", "render_run.py")


def run(script, args, env=None, cwd=None):
    return subprocess.run([PYTHON, str(script)] + [str(a) for a in args], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=120)


def docstring(name):
    return ast.get_docstring(ast.parse((POSTPROC / name).read_text()), clean=False)


def env_without_pfwheel(**extra):
    env = dict(os.environ)
    env.pop("PFWHEEL", None)
    env.update(extra)
    return env


def real_pfwheel():
    candidates = [os.environ.get("PFWHEEL")] + [str(SRC / t / "src/cli/pfwheel")
                                                for t in ("build/ci", "build/release", "build/debug")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return shutil.which("pfwheel")


def assert_png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    assert len(data) > 50_000, f"{path}: {len(data)} bytes, not a real figure"


@pytest.mark.parametrize("name", SCRIPTS)
def test_help_prints_the_whole_docstring(name):
    r = run(POSTPROC / name, ["--help"])
    assert r.returncode == 0, r.stderr
    doc = docstring(name)
    paragraphs = [p for p in doc.strip().split("\n\n") if p.strip()]
    assert paragraphs[0].strip() in r.stdout  # the first paragraph, verbatim
    assert paragraphs[-1].strip() in r.stdout  # and the last: the whole of it
    assert r.stderr == ""


@pytest.mark.parametrize("name", SCRIPTS)
def test_every_option_has_help_text(name):
    tree = ast.parse((POSTPROC / name).read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "attr", "") == "add_argument"]
    for c in calls:
        helps = [k for k in c.keywords if k.arg == "help"]
        assert helps and isinstance(helps[0].value, (ast.Constant, ast.JoinedStr)), \
            f"{name}:{c.lineno}: add_argument without help text"
        if isinstance(helps[0].value, ast.Constant):
            assert len(helps[0].value.value) > 10, f"{name}:{c.lineno}: help text too short"


def test_pfw_record_says_it_is_a_library():
    r = run(POSTPROC / "pfw_record.py", ["--help"])
    assert r.returncode == 0
    assert "A library to import, not a command." in r.stdout
    assert "import pfw_record" in r.stdout and "read_record(" in r.stdout
    for args in ([], ["record.csv"], ["--bogus"]):
        r = run(POSTPROC / "pfw_record.py", args)
        assert r.returncode == 2, args
        assert "a library, not a command" in r.stderr and "import pfw_record" in r.stderr
        assert r.stdout == ""


def test_pfw_record_usage_example_runs():
    """The usage example in the docstring, on the fixture record."""
    sys.path.insert(0, str(POSTPROC))
    try:
        import pfw_record
    finally:
        sys.path.pop(0)
    rec = pfw_record.read_record(str(DATA / "record.csv"))
    assert len(rec["time_s"]) > 1000 and pfw_record.meta_float(rec, "mass_kg") > 0


def test_plot_drop_on_a_real_run(tmp_path):
    png = tmp_path / "drop.png"
    r = run(POSTPROC / "plot_drop.py", [DATA, "-o", png], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(png)
    assert_png(png)


def test_plot_drop_names_a_missing_run(tmp_path):
    r = run(POSTPROC / "plot_drop.py", [tmp_path / "nothing_here"])
    assert r.returncode == 2
    assert "nothing_here/run.h5: no such file" in r.stderr
    assert "Traceback" not in r.stderr


def test_plot_drop_points_an_ensemble_to_its_drops(tmp_path):
    (tmp_path / "drop_01").mkdir()
    r = run(POSTPROC / "plot_drop.py", [tmp_path])
    assert r.returncode == 2 and "drop_01" in r.stderr


def test_plot_identify_on_a_real_record(tmp_path):
    pfwheel = real_pfwheel()
    if not pfwheel:
        pytest.skip("no pfwheel binary: set PFWHEEL or build (cmake --build --preset ci)")
    png = tmp_path / "ident.png"
    # From another folder: the script finds its own modules and the binary.
    r = run(POSTPROC / "plot_identify.py", [DATA / "record.csv", "-o", png], cwd=tmp_path,
            env=dict(os.environ, PFWHEEL=pfwheel))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(png)
    assert_png(png)


def test_plot_identify_refuses_a_missing_pfwheel_env(tmp_path):
    missing = tmp_path / "no" / "pfwheel"
    r = run(POSTPROC / "plot_identify.py", [DATA / "record.csv", "-o", tmp_path / "x.png"],
            env=env_without_pfwheel(PFWHEEL=str(missing)))
    assert r.returncode == 2, r.stdout + r.stderr
    assert f"PFWHEEL={missing}: no such file" in r.stderr
    assert f"Looked at: {missing}" in r.stderr
    assert "--pfwheel PATH" in r.stderr  # how to say where it is
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x.png").exists()


def test_plot_identify_refuses_a_missing_pfwheel_option(tmp_path):
    missing = tmp_path / "pfwheel"
    r = run(POSTPROC / "plot_identify.py", [DATA / "record.csv", "--pfwheel", missing],
            env=env_without_pfwheel())
    assert r.returncode == 2
    assert f"--pfwheel {missing}: no such file" in r.stderr and "Traceback" not in r.stderr


def copy_postproc(root):
    (root / "postproc").mkdir(parents=True)
    for name in ("plot_identify.py", "pfw_record.py"):
        shutil.copy(POSTPROC / name, root / "postproc" / name)
    return root / "postproc" / "plot_identify.py"


def test_plot_identify_lists_where_it_looked(tmp_path):
    """No --pfwheel, no PFWHEEL, no build tree beside the script, none on
    PATH: exit 2 with every place looked at and how to say where it is."""
    script = copy_postproc(tmp_path / "checkout")
    empty_bin = tmp_path / "bin"
    empty_bin.mkdir()
    r = run(script, [DATA / "record.csv"], env=env_without_pfwheel(PATH=str(empty_bin)), cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    err = r.stderr
    assert "cannot find pfwheel" in err
    assert "--pfwheel: not given" in err and "PFWHEEL: not set" in err
    for tree in ("build/ci", "build/release", "build/debug"):
        assert f"{tmp_path / 'checkout' / tree / 'src/cli/pfwheel'}: no such file" in err, tree
    assert f"PATH ({empty_bin}): no pfwheel" in err
    assert "--pfwheel PATH" in err and "PFWHEEL=PATH" in err
    assert "Traceback" not in err


def test_plot_identify_finds_the_build_tree_beside_it_from_anywhere(tmp_path):
    """A pfwheel at build/ci/src/cli/ of the script's checkout is used from
    any current directory (here a stand-in that fails: its message and exit
    status are passed on)."""
    script = copy_postproc(tmp_path / "checkout")
    fake = tmp_path / "checkout" / "build" / "ci" / "src" / "cli" / "pfwheel"
    fake.parent.mkdir(parents=True)
    fake.write_text("#!/bin/sh\necho \"stand-in pfwheel called with: $*\" >&2\nexit 7\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    r = run(script, [DATA / "record.csv"], env=env_without_pfwheel(PATH=str(elsewhere)), cwd=elsewhere)
    assert r.returncode == 7, r.stdout + r.stderr
    assert "stand-in pfwheel called with: identify --json" in r.stderr
    assert "failed (exit status 7)" in r.stderr and "Traceback" not in r.stderr

"""The release wheel installs into a fresh virtual environment and works outside the repo.

Slow: it builds the wheel with `maturin build --release` (in the CARGO_TARGET_DIR of the test
environment, by default the repository's target/) and pip-installs it with numpy from PyPI.
Deselect it with `-m "not slow"`.
"""

import os
import pathlib
import shutil
import subprocess
import sys
import textwrap
import venv

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def find_maturin():
    # ./scripts/test runs .venv/bin/python without putting .venv/bin on PATH: look beside the
    # interpreter running the tests as well.
    found = shutil.which("maturin")
    if found:
        return found
    for name in ("maturin", "maturin.exe"):
        beside = pathlib.Path(sys.executable).parent / name
        if beside.exists():
            return str(beside)
    return None


MATURIN = find_maturin()


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=1800, **kw)
    assert p.returncode == 0, f"{cmd} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}"
    return p.stdout


@pytest.mark.slow
@pytest.mark.skipif(MATURIN is None, reason="maturin is not on PATH nor beside the test interpreter")
def test_the_wheel_installs_into_a_fresh_venv_and_flies(tmp_path):
    env = dict(os.environ)
    env.setdefault("CARGO_TARGET_DIR", str(REPO / "target"))
    for k in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
        env.pop(k, None)
    wheels = tmp_path / "wheels"
    run(
        [
            MATURIN,
            "build",
            "--release",
            "--quiet",
            "--manifest-path",
            str(REPO / "crates/rocketsim-py/Cargo.toml"),
            "--interpreter",
            sys.executable,
            "-o",
            str(wheels),
        ],
        env=env,
        cwd=REPO,
    )
    built = sorted(wheels.glob("rocketsim-*.whl"))
    assert len(built) == 1, built

    target = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(target)
    bindir = target / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / ("python.exe" if os.name == "nt" else "python")
    run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", str(built[0]), "numpy"], env=env)

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    script = textwrap.dedent(
        """
        import pathlib, rocketsim
        here = pathlib.Path(rocketsim.__file__).resolve()
        assert "site-packages" in here.parts, here
        assert pathlib.Path(rocketsim.__file__).with_name("__init__.pyi").exists()
        f = rocketsim.simulate(fidelity="point-mass", until=5.0)
        assert f.outcome == "completed" and f.time[-1] == 5.0, (f.outcome, f.time[-1])
        assert f.position.shape == (len(f), 3) and f.at(5.0)["y_m"] > 10.0
        print("ok", here)
        """
    )
    out = run([str(python), "-c", script], env=env, cwd=elsewhere)
    assert out.startswith("ok"), out
    assert str(REPO) not in out

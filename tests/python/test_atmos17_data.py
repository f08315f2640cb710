"""NASA's case 17 files are what their scripts write: the tables from the DAVE-ML constants
(data/nesc/atmos_17/tables.py) and the independent re-flight tests/validation.rs reads
(scripts/atmos17_reflight.py), so neither can drift from its source."""
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CASE = ROOT / "data" / "nesc" / "atmos_17"
TABLES = ["aero.csv", "mass_stage1.csv", "mass_stage2.csv", "thrust_stage1.csv", "thrust_stage2.csv"]


def test_the_tables_are_what_tables_py_writes(tmp_path):
    shutil.copy(CASE / "tables.py", tmp_path / "tables.py")
    subprocess.run([sys.executable, str(tmp_path / "tables.py")], check=True)
    for name in TABLES:
        assert (tmp_path / name).read_bytes() == (CASE / name).read_bytes(), name


def test_the_reflight_is_what_the_script_flies():
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "atmos17_reflight.py")],
        check=True,
        capture_output=True,
    ).stdout
    assert out == (ROOT / "data" / "nesc" / "atmos_17_reflight.csv").read_bytes()


def test_the_figure_sets_rocketsim_beside_nasas_sim06(tmp_path):
    # The script's comparison holds NASA's SIM 06 as published (data/nesc/atmos_17.csv, in
    # NASA's units there) and rocketsim's flights beside it: with SIM 06's two inputs the
    # rigid body's Earth-relative speed at 200 s within 5e-4 of SIM 06's (what
    # tests/validation.rs asserts from its own flight), the flight in the equatorial plane.
    import csv
    import math

    pytest.importorskip("matplotlib")
    subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "atmos17_figure.py"), "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    png = (tmp_path / "atmos_17.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 50_000

    def rows(path):
        with open(path, newline="") as f:
            return list(csv.DictReader(line for line in f if not line.startswith("#")))

    nasa = {round(float(r["time_s"])): r for r in rows(ROOT / "data" / "nesc" / "atmos_17.csv")}
    got = rows(tmp_path / "atmos_17_comparison.csv")
    assert len(got) == 2 * 3 * 21
    ft = 0.3048
    for r in got:
        n = nasa[round(float(r["time_s"]))]
        assert math.isclose(float(r["alt_m_sim06"]), float(n["altitudeMsl_ft"]) * ft, rel_tol=1e-9)
        assert math.isclose(float(r["v_east_m_s_sim06"]), float(n["feVelocity_ft_s_Y"]) * ft, rel_tol=1e-9)
        assert abs(float(r["lat_deg_rocketsim"])) < 1e-9
    end = next(r for r in got if r["variant"] == "sim06_inputs" and r["granularity"] == "rigid-body" and r["time_s"] == "200")
    speed = lambda who: math.sqrt(sum(float(end[f"{c}_{who}"]) ** 2 for c in ("v_north_m_s", "v_east_m_s", "v_down_m_s")))  # noqa: E731
    assert abs(speed("rocketsim") / speed("sim06") - 1) < 5e-4

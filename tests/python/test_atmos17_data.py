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


def test_the_figure_and_the_comparison_are_what_the_script_writes(tmp_path):
    # The flights are rocketsim's (built here); the CSV beside VALIDATION.md must be what they
    # give now, to 1e-9 (its numbers are written to 10 significant digits).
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
            return list(csv.reader(line for line in f if not line.startswith("#")))

    new, kept = rows(tmp_path / "atmos_17_comparison.csv"), rows(ROOT / "data" / "nesc" / "atmos_17_comparison.csv")
    assert new[0] == kept[0] and len(new) == len(kept) == 1 + 2 * 3 * 21
    for a, b in zip(new[1:], kept[1:]):
        assert a[:3] == b[:3]
        for x, y in zip(a[3:], b[3:]):
            assert math.isclose(float(x), float(y), rel_tol=1e-9, abs_tol=1e-12), (a[:3], x, y)

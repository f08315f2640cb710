"""NASA's case 17 files are what their scripts write: the tables from the DAVE-ML constants
(data/nesc/atmos_17/tables.py) and the independent re-flight tests/validation.rs reads
(scripts/atmos17_reflight.py), so neither can drift from its source."""
import pathlib
import shutil
import subprocess
import sys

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

"""rocketsim.plots: the paper's Figures 11–14 as PNG files and its Table 2 as text."""

import runpy
import sys

import numpy as np
import pytest

import rocketsim
import rocketsim.plots

PNG = b"\x89PNG\r\n\x1a\n"
NAMES = ["fig11_position.png", "fig12_mass.png", "fig13_velocity.png", "fig14_attitude.png"]


def check_png(path):
    import matplotlib.image

    assert path.exists(), path
    assert path.read_bytes()[:8] == PNG, path
    assert path.stat().st_size > 20_000, (path, path.stat().st_size)
    img = matplotlib.image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 500 and img.shape[1] > 800
    # Not blank: the pixels vary, and a fair share of them is not white.
    assert np.var(img[..., :3]) > 1e-3, path
    assert np.mean(img[..., :3].min(axis=-1) < 0.9) > 0.01, path


def test_paper_figures_are_written_as_non_trivial_pngs(tmp_path):
    pytest.importorskip("matplotlib")
    paths = rocketsim.plots.paper_figures(tmp_path / "figs")
    assert [p.name for p in paths] == NAMES
    for p in paths:
        check_png(p)


def test_several_granularities_draw_one_line_each(tmp_path):
    pytest.importorskip("matplotlib")
    one = rocketsim.plots.paper_figures(tmp_path / "one", fidelities=("point-mass",))
    two = rocketsim.plots.paper_figures(tmp_path / "two", fidelities=("point-mass", "rigid-body"))
    for a, b in zip(one, two):
        check_png(b)
        assert a.read_bytes() != b.read_bytes()
    with pytest.raises(ValueError, match="at least one"):
        rocketsim.plots.paper_figures(tmp_path / "none", fidelities=())


def test_without_matplotlib_the_error_says_how_to_get_it(tmp_path, monkeypatch):
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match="pip install matplotlib"):
        rocketsim.plots.paper_figures(tmp_path)
    assert not any(tmp_path.iterdir())


def test_table2_compares_with_the_papers_std_column(repo):
    text = rocketsim.plots.table2()
    assert "point-mass flight" in text
    for t in ("t = 30 s", "t = 60 s", "t = 90 s", "t = 120 s"):
        assert t in text
    assert "paper Std" in text and "note:" in text
    # The X row at 30 s: rocketsim, the paper's 12008.7 m, a difference under a metre.
    block = text.split("t = 30 s")[1].split("\n")
    sim, std, diff, pct = (float(x) for x in block[1].split()[1:])
    assert block[1].split()[0] == "X/m"
    assert std == 12008.7 and abs(diff) < 1.0 and abs(pct) < 0.01
    assert sim == pytest.approx(rocketsim.simulate(fidelity="point-mass").at(30.0)["x_m"], abs=5e-4)


def test_table2_of_a_given_flight_and_the_vehicle_reference():
    ref = rocketsim.Vehicle.default().reference
    assert ref["source"] == "paper Std"
    assert [p["time_s"] for p in ref["points"]] == [30.0, 60.0, 90.0, 120.0]
    assert ref["points"][0]["x_m"] == 12008.7
    short = rocketsim.simulate(until=50.0)
    text = rocketsim.plots.table2(short)
    assert "rigid-body flight" in text
    assert "90 s: not reached (the run ended at 50.000 s)" in text


def test_the_example_script_runs(repo, tmp_path, capsys, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.setattr(sys, "argv", ["paper_figures.py", str(tmp_path), "point-mass"])
    runpy.run_path(str(repo / "python/examples/paper_figures.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert out.count("wrote ") == 4 and "t = 120 s" in out
    for name in NAMES:
        check_png(tmp_path / name)

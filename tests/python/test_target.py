"""rocketsim.target: the Python face of trajectory design solves what the CLI solves, and its
`set` list, applied with Vehicle.with_overrides, flies to the goal."""

import pytest

import rocketsim

PROBLEM = """
fidelity = "point-mass"
[target]
[[target.free]]
key = "engines.core_1.thrust_scale"
min = 0.95
max = 1.05
scale = 0.01
[[target.goal]]
column = "alt_m"
at = "stage2_cutoff"
value = 118500.0
tolerance = 0.5
"""


def test_a_goal_is_met_and_the_solution_flies_again(tmp_path):
    p = tmp_path / "problem.toml"
    p.write_text(PROBLEM)
    r = rocketsim.target(p)
    assert r["converged"] and r["ending"] == "converged", r["message"]
    assert r["history"][0]["parameters"] == [1.0]
    assert r["history"][-1]["worst"] <= 1.0
    (o,) = r["outcomes"]
    assert o["met"] and abs(o["value"] - 118500.0) <= 0.5
    # The assignments, applied by the Python API and flown, reach the goal.
    key, value = r["set"][0].split("=")
    v = rocketsim.Vehicle.default().with_overrides({key: float(value)})
    f = rocketsim.simulate(v, "point-mass")
    cut = [t for t, n, _ in f.events if n == "stage2_cutoff"][0]
    alt = f.columns["alt_m"][list(f.time).index(cut)]
    assert abs(alt - 118500.0) <= 0.5
    assert r["flight"].events == f.events


def test_a_bad_problem_raises_input_error_with_the_line(tmp_path):
    p = tmp_path / "problem.toml"
    p.write_text(PROBLEM.replace('"alt_m"', '"altitude"'))
    with pytest.raises(rocketsim.InputError, match=r"problem.toml:10: target.goal\[0\].column"):
        rocketsim.target(p)
    with pytest.raises(rocketsim.InputError, match="unreadable"):
        rocketsim.target(tmp_path / "missing.toml")

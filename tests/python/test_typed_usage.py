"""User code as a type checker sees it: the test command runs ``mypy --strict`` on this file
(and on ``python/examples``), so a stub that stopped describing the module fails there, and
pytest runs it, so the types it states are the ones the module returns."""

from __future__ import annotations

from typing import List, Optional

import numpy as np
import numpy.typing as npt

import rocketsim


def test_states_summaries_and_campaigns_have_the_types_the_stub_gives() -> None:
    v: rocketsim.Vehicle = rocketsim.Vehicle.default()
    f: rocketsim.Flight = rocketsim.simulate(v, fidelity="point-mass", until=70.0)
    s: rocketsim.State = f.at(30.0)
    alt: float = s["alt_m"]
    body: str = s["body"]
    assert isinstance(alt, float) and body == "vehicle"
    many: rocketsim.States = f.at([10.0, 20.0])
    speeds: npt.NDArray[np.float64] = many["vertical_speed_m_s"]
    assert speeds.shape == (2,) and speeds.dtype == np.float64
    cut: Optional[rocketsim.State] = f.cutoff()
    assert cut is not None and cut["time_s"] > 0.0
    summary: rocketsim.Summary = f.summary()
    top: Optional[rocketsim.Extreme] = summary["max_dynamic_pressure_pa"]
    assert top is not None and top["value"] > 0.0
    impacts: List[rocketsim.Impact] = f.impacts
    assert all(isinstance(i["speed_m_s"], float) for i in impacts)
    sim = rocketsim.Simulation(v, fidelity="point-mass")
    sim.run_until(5.0)
    now: rocketsim.State = sim.state
    assert set(now) == set(s)
    rows = rocketsim.montecarlo(runs=2, fidelity="point-mass")
    # Every column of a campaign is an array, so a mask of one selects rows of any other.
    done = rows["failure"] == ""
    times: npt.NDArray[np.float64] = rows["cutoff_time_s"][done]
    assert times.shape == (2,)


def test_the_stubs_state_lists_every_column() -> None:
    # The runtime TypedDicts are built from the module's columns; the stub's are written out
    # for type checkers, so a column added to the record and not to the stub fails here.
    import ast
    import pathlib

    stub = ast.parse(pathlib.Path(rocketsim.__file__).with_name("__init__.pyi").read_text())
    want = set(rocketsim.column_names()) | {"body"}
    for name in ("State", "States"):
        (cls,) = [n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == name]
        fields = {
            n.target.id
            for n in cls.body
            if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
        }
        assert fields == want, name
        assert set(getattr(rocketsim, name).__annotations__) == want

"""Trajectory design: ``rocketsim.target``, the Python face of ``rocketsim target``."""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Union

from . import _rocketsim


def target(
    problem: Union[str, "os.PathLike[str]"],
    vehicle: Optional[Any] = None,
    fidelity: Optional[str] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """Solve a targeting problem file, as ``rocketsim target PROBLEM.toml`` does.

    The file declares ``[[target.free]]`` parameters (a ``key`` of ``rocketsim keys``, an
    array element ``key[N]``, or a programme's shape: ``table``, ``at_s``, ``width_s``; with
    ``min``, ``max``, ``scale``, ``start``), ``[[target.goal]]`` terminal conditions
    (``column``, ``at`` an event or ``"end"``, ``value``, ``tolerance``),
    ``[[target.constraint]]`` path limits (``column``, ``max`` or ``min``, ``tolerance``,
    optional ``from``/``to`` events) and an optional ``[target.objective]`` (``minimize`` or
    ``maximize`` a column ``at`` an instant). ``vehicle`` replaces the file's ``vehicle``;
    ``fidelity`` its granularity (default point-mass). A shaped programme is written to
    ``out`` (a directory), which the ``set`` list then names by absolute path.

    Returns a dict: ``converged`` (bool), ``ending`` ("converged", "iteration-limit",
    "stalled" or "flight-failed"), ``message``, ``parameters`` (name → value), ``set`` (the
    solution as ``KEY=VALUE`` assignments for ``Vehicle.with_overrides`` or ``--set``),
    ``history`` (one dict per iteration: number, parameters, worst — the largest goal or limit
    error in tolerances —, objective, projected_gradient, flights), ``outcomes`` (each goal,
    limit and the objective in the final flight: what, value, target, tolerance, met),
    ``flights`` (flown in all) and ``flight`` (the final :class:`Flight`). A bad problem
    raises :class:`InputError` naming the file, line and key; a problem without a solution
    returns its best point with ``converged`` False and the reason in ``message``. The GIL is
    released while the flights fly (on every core)."""
    return _rocketsim._target(
        os.fspath(problem),
        vehicle,
        fidelity,
        None if out is None else os.fspath(out),
    )

"""Monte Carlo campaigns: :func:`montecarlo` and the task it hands to an executor.

A campaign's run ``k`` is drawn from the master seed and ``k`` alone, so runs can be flown in
any order, on any machine: the rows are the same. Without an executor the runs are flown in
Rust on every core (the GIL released); with one (any ``concurrent.futures.Executor``, e.g. a
``ThreadPoolExecutor``, a ``ProcessPoolExecutor`` or Dask's ``client.get_executor()``) one
task per run is submitted to it. A task carries only picklable inputs (the vehicle's file
path or text and overrides, the campaign text, fidelity and seed) and rebuilds the campaign in the
worker, once per process.
"""

from __future__ import annotations

import os
import pathlib
import threading
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _rocketsim
from ._rocketsim import Flight, InputError, Vehicle, _Campaign

__all__ = ["montecarlo"]

#: Where a vehicle is read from: None (the embedded one), a file path, or (TOML text, the
#: directory its tables are relative to) for ``Vehicle.from_toml``.
Source = Union[None, str, Tuple[str, str]]

#: (vehicle source, overrides as (key, value) pairs, campaign name, campaign text or None for
#: the paper's, fidelity, seed, at, at_event): what a worker needs to rebuild a campaign.
Spec = Tuple[
    Source, Tuple[Tuple[str, Any], ...], str, Optional[str], str, int, Optional[float], Optional[str]
]

_CACHE: Dict[Spec, _Campaign] = {}
_CACHE_SIZE = 8
_LOCK = threading.Lock()


def _freeze(value: Any) -> Any:
    """Override values as hashable ones (lists become tuples; ``with_overrides`` takes both)."""
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


def _vehicle_from_parts(source: Source, overrides: Sequence[Tuple[str, Any]]) -> Vehicle:
    """A vehicle from its source (see :data:`Source`) and overrides; ``Vehicle.__reduce__``
    pickles a vehicle as these."""
    if source is None:
        v = Vehicle.default()
    elif isinstance(source, tuple):
        v = Vehicle.from_toml(source[0], base_dir=source[1])
    else:
        v = Vehicle.load(source)
    if overrides:
        v = v.with_overrides(list(overrides))
    return v


def _flight_from_state(state: bytes, body: int) -> Flight:
    """A Flight from the record ``Flight.__reduce__`` pickled (its bytes, the body it views)."""
    return _rocketsim._flight_from_state(state, body)


def _campaign(spec: Spec) -> _Campaign:
    """The campaign of ``spec``, built once per process."""
    with _LOCK:
        c = _CACHE.get(spec)
    if c is not None:
        return c
    path, overrides, name, text, fidelity, seed, at, at_event = spec
    c = _Campaign(_vehicle_from_parts(path, overrides), name, text, fidelity, seed, at, at_event)
    with _LOCK:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE.setdefault(spec, c)
    return c


def _run(spec: Spec, k: int) -> Tuple[int, List[float], List[float], str]:
    """Flies run ``k`` of the campaign ``spec``: the task submitted to an executor."""
    return _campaign(spec).run(k)


def _header(spec: Spec) -> List[str]:
    return _campaign(spec).header()


def _read_campaign(campaign: Union[str, os.PathLike, None]) -> Tuple[str, Optional[str]]:
    """(name for messages, text) of ``campaign``: a path to a campaign TOML or its text."""
    if campaign is None:
        return "<embedded>/paper/campaign.toml", None
    if isinstance(campaign, os.PathLike):
        p = pathlib.Path(campaign)
        return str(p), p.read_text()
    if not isinstance(campaign, str):
        raise TypeError(
            f"campaign must be a path to a campaign TOML or its text (got {type(campaign).__name__})"
        )
    one_line = "\n" not in campaign and "=" not in campaign
    if one_line and os.path.isfile(campaign):
        return campaign, pathlib.Path(campaign).read_text()
    if one_line and campaign.strip().endswith(".toml"):
        raise FileNotFoundError(f"campaign: no such file {campaign!r}")
    return "<campaign>", campaign


def _columns(header: List[str], rows: List[Tuple[int, List[float], List[float], str]]) -> Dict[str, Any]:
    rows = sorted(rows, key=lambda r: r[0])
    out: Dict[str, Any] = {"run": np.array([r[0] for r in rows], dtype=np.int64)}
    numeric = np.array([list(r[1]) + list(r[2]) for r in rows], dtype=np.float64).reshape(
        len(rows), len(header) - 2
    )
    for i, name in enumerate(header[1:-1]):
        out[name] = numeric[:, i].copy()
    # An array like the others (of str), so that a mask of any column selects its rows too.
    out[header[-1]] = np.array([r[3] for r in rows], dtype=np.str_)
    return out


def montecarlo(
    vehicle: Optional[Vehicle] = None,
    runs: int = 100,
    seed: int = 0,
    fidelity: str = "rigid-body",
    campaign: Union[str, os.PathLike, None] = None,
    executor: Any = None,
    as_pandas: bool = False,
    at: Optional[float] = None,
    at_event: Optional[str] = None,
) -> Any:
    """Fly a Monte Carlo campaign of ``runs`` dispersed flights and return one row per run.

    Parameters
    ----------
    vehicle:
        A :class:`Vehicle`; by default the embedded paper vehicle.
    runs:
        Number of runs, flown as runs ``0 .. runs-1``. Run ``k`` depends on ``seed`` and ``k``
        alone: it is the same row in a campaign of any size, flown anywhere.
    seed:
        Master seed (the dispersed values and each run's own random streams).
    fidelity:
        Granularity, as for :func:`simulate`. A multibody campaign adds the spent bodies'
        impact points as columns.
    campaign:
        A campaign TOML (its ``[dispersions]``): a path, or the TOML text itself. By default,
        for the paper vehicle (embedded, with or without overrides), the paper's campaign
        (``data/paper/campaign.toml``); any other vehicle needs one (``ValueError``).
    executor:
        None: the runs are flown in Rust on every core, the GIL released. Otherwise any
        ``concurrent.futures.Executor`` (``ThreadPoolExecutor``, ``ProcessPoolExecutor``,
        Dask's ``client.get_executor()``...): one task per run is submitted to it; the
        task rebuilds the campaign from the vehicle's file and overrides (once per worker
        process), so the workers must see the vehicle file at the same path.
    as_pandas:
        Return a pandas DataFrame instead of a dict (needs pandas).
    at, at_event:
        One instant whose state each row holds too, as the CLI's ``mc --at T`` /
        ``--at-event NAME``: a flight time in s, or an event's name (declared, or watched:
        ``<tank>_depleted``, ``<engine>_burnout``, ``impact``; an unknown one raises
        ``InputError`` with the vehicle's list). The columns ``at_time_s``, ``at_x_m`` …
        ``at_vz_m_s`` (launch frame), ``at_alt_m``, ``at_speed_m_s``, ``at_lat_deg``,
        ``at_lon_deg`` come after the cut-off's, NaN where the run ended before the instant
        or the event did not fire. Not both.

    Returns
    -------
    A dict keyed by the columns of the CLI's ``runs.csv``, rows in run order: ``run``
    (int64), each dispersed key (its drawn value), the results (``cutoff_time_s``,
    ``cutoff_x_m`` … ``iip_lat_deg``, ``iip_lon_deg``, ``max_q_pa``,
    ``max_attitude_error_deg``; float64, NaN when not reached) as numpy arrays, and
    ``failure`` (an array of str, empty for a completed run, else why it stopped).
    """
    if vehicle is None:
        vehicle = Vehicle.default()
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"vehicle must be a rocketsim.Vehicle (got {type(vehicle).__name__})")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 0:
        raise InputError(f"runs: must be a non-negative integer (got {runs!r})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed: must be a non-negative integer (got {seed!r})")
    name, text = _read_campaign(campaign)
    if text is None and vehicle._source is not None:
        where = vehicle.source_path or "given as text"
        raise InputError(
            f"campaign: the vehicle {vehicle.name!r} ({where}) needs its campaign "
            "(campaign= a campaign TOML path or text with its [dispersions]); the default "
            "campaign is the paper vehicle's"
        )
    if as_pandas:
        try:
            import pandas
        except ImportError as e:
            raise ImportError("montecarlo(as_pandas=True) needs pandas: pip install pandas") from e
    spec: Spec = (
        vehicle._source,
        tuple((k, _freeze(v)) for k, v in vehicle.overrides),
        name,
        text,
        str(fidelity),
        int(seed),
        None if at is None else float(at),
        None if at_event is None else str(at_event),
    )
    runs = int(runs)
    if executor is None:
        c = _Campaign(vehicle, name, text, str(fidelity), int(seed), spec[6], spec[7])
        header, rows = c.header(), c.run_all(runs)
    else:
        # Build here first: a bad campaign raises once, here, not in every task.
        header = _header(spec)
        futures = [executor.submit(_run, spec, k) for k in range(runs)]
        rows = [tuple(f.result()) for f in futures]
    out = _columns(header, rows)
    if as_pandas:
        return pandas.DataFrame(out)
    return out

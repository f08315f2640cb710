"""rocketsim: flight simulation of multi-stage launch vehicles whose structure changes in flight.

The physics runs in Rust (rocketsim-core); this module gives it a numpy face::

    import rocketsim
    flight = rocketsim.simulate()                 # the embedded paper vehicle, 6-DOF
    flight.position[-1], flight.events[:3]
    flight.to_pandas()                            # every column as a DataFrame (needs pandas)
    rocketsim.atmosphere([0.0, 11e3, 86e3])["density_kg_m3"]

    sim = rocketsim.Simulation(until=40.0)        # the same flight, stepped from Python
    sim.set_attitude(90.0, 0.0, 0.0)              # hold the nose up instead of the program
    sim.run_until(20.0); sim.state["alt_m"]
    flight = sim.finish()

    flight = rocketsim.simulate(faults=["imu1:no-response@40"])   # avionics faults
    flight.bus_log["command_word"][:4], flight.bus_stats           # every bus transfer

    rows = rocketsim.montecarlo(runs=100, fidelity="point-mass")  # a dispersed campaign
    rows["cutoff_time_s"].std(), rows["iip_lat_deg"].mean()
    rocketsim.montecarlo(runs=100, executor=client.get_executor())  # ... on a Dask cluster

``rocketsim.plots`` draws the paper's Figures 11–14 and prints its Table 2 (needs matplotlib).

Units are SI (m, s, kg, N, Pa, K); angles are degrees in results and arguments unless a name
says ``_rad``. Positions and velocities are in the launch-inertial frame (x downrange along the
azimuth, y up along the site's ellipsoid normal, z completing the right-handed set).
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Protocol, Sequence, TypedDict, Union

import sys

import numpy as np
import numpy.typing as npt

from . import _rocketsim
from ._rocketsim import (
    BuiltinFlightSoftware,
    Flight,
    FlightStopped,
    InputError,
    Simulation,
    SimulationError,
    Vehicle,
    column_names,
    fidelities,
    orbital_elements,
)
from .campaign import montecarlo
from .targeting import target


class InputFileNotFoundError(InputError, FileNotFoundError):
    """A vehicle file, or a table it names, is not there: both an :class:`InputError` (the
    message names the file and the key that named it) and a ``FileNotFoundError``."""


Messages = Dict[str, Dict[str, float]]
"""Messages by name, each a dict of its fields' values in their declared units."""


class FlightSoftware(Protocol):
    """What ``flight_software=`` takes (``simulate``, ``Simulation``): an object whose
    ``cycle(t_s, received)`` gets the messages that arrived at each computer cycle and returns
    the messages to send, with ``"telemetry"`` if it reports any; ``start(t_s, alignment)``,
    before the first cycle, and ``command_attitude(attitude_rad)`` are optional. See the
    README, "Your own flight software"."""

    def cycle(self, t_s: float, received: Messages) -> Mapping[str, Any]: ...


class Extreme(TypedDict):
    """A largest value and when it happened (``Flight.summary()``)."""

    value: float
    time_s: float


class Impact(TypedDict):
    """Where a body reached the ground (``Flight.impacts``): its Earth-relative speed, m/s."""

    body: str
    time_s: float
    lat_deg: float
    lon_deg: float
    speed_m_s: float


# Built from the module's own columns, so that they cannot fall behind them (the stub lists
# them for type checkers; a test compares the two).
State = TypedDict("State", {**{c: float for c in _rocketsim.column_names()}, "body": str})
State.__doc__ = """One recorded state (``Flight.at(t)``, ``Flight.cutoff()``, ``Simulation.state``):
every column of ``column_names()`` (units in their suffixes; NaN where not applicable) as a
float, and the body's name."""

States = TypedDict(
    "States", {**{c: npt.NDArray[np.float64] for c in _rocketsim.column_names()}, "body": str}
)
States.__doc__ = """States at an array of times (``Flight.at([t0, t1, ...])``): every column as an
array, and the body's name."""


class Summary(TypedDict):
    """``Flight.summary()``: the vehicle proper's extremes, the impacts and the outcome."""

    apogee_m: Optional[Extreme]
    max_altitude_m: Optional[Extreme]
    max_dynamic_pressure_pa: Optional[Extreme]
    max_mach: Optional[Extreme]
    max_axial_load_g: Optional[Extreme]
    rail_exit_speed_m_s: Optional[Extreme]
    impacts: List[Impact]
    end_time_s: Optional[float]
    outcome: str
    stopped_by: Optional[str]


__version__: str = _rocketsim.__version__
MAX_STEPS: int = _rocketsim.MAX_STEPS
"""The most physics steps a run takes without ``allow_long_run=True``."""

__all__ = [
    "BuiltinFlightSoftware",
    "Extreme",
    "Flight",
    "FlightSoftware",
    "FlightStopped",
    "Impact",
    "InputFileNotFoundError",
    "InputError",
    "Simulation",
    "SimulationError",
    "State",
    "States",
    "Summary",
    "Vehicle",
    "atmosphere",
    "column_names",
    "fidelities",
    "gravity",
    "MAX_STEPS",
    "montecarlo",
    "orbital_elements",
    "simulate",
    "target",
]

ArrayLike = Union[float, Sequence[float], np.ndarray]


def _stderr_is_terminal() -> bool:
    try:
        return sys.stderr is not None and sys.stderr.isatty()
    except (AttributeError, ValueError):
        # A replaced or closed stream.
        return False


def simulate(
    vehicle: Optional[Vehicle] = None,
    fidelity: str = "rigid-body",
    dt: Optional[float] = None,
    until: Optional[float] = None,
    seed: int = 0,
    at: Optional[Sequence[float]] = None,
    faults: Optional[Sequence[str]] = None,
    allow_long_run: bool = False,
    progress: Optional[bool] = None,
    flight_software: Optional[object] = None,
) -> Flight:
    """Fly a vehicle and return its record.

    Parameters
    ----------
    vehicle:
        A :class:`Vehicle`; by default the embedded paper vehicle (``Vehicle.default()``).
    fidelity:
        ``"rigid-body"`` (6-DOF, flown by the vehicle's flight computer), ``"point-mass"``
        (3-DOF, attitude = the guidance program) or ``"multibody"`` (every segment a body,
        joined by joints that let go at separation; the spent bodies fly on to the ground).
        ``rocketsim.fidelities()`` tells which can be flown in this build; any other name
        raises :class:`InputError`.
    dt:
        Physics step in s; by default the vehicle's declared step.
    until:
        Stop at this time (s from lift-off) at the latest; by default the vehicle's end event.
    seed:
        Master seed of every random stream (the same seed gives the same flight).
    at:
        Times (s) at which a sample must exist exactly; by default the vehicle's characterized
        points.
    faults:
        Avionics faults injected on top of the vehicle's own ``[[faults]]``, each
        ``"TERMINAL:KIND@TIME_S"``: TERMINAL a 1553B terminal (``imu1``, ``sequencer`` …),
        ``bus-a``/``bus-b`` or the 458 link's name; KIND ``no-response``, ``parity``,
        ``message-error`` (the next message refused as illegal, on both buses),
        ``illegal-command`` (every message from then on) (terminals), ``lost`` (buses) or
        ``corrupt``, ``drop`` (a byte lost), ``insert`` (a spurious byte), ``framing``,
        ``dead`` (the 458 link); from
        TIME_S s on, e.g. ``["imu1:no-response@40"]``. A string that does not parse, or names
        nothing the vehicle declares, raises :class:`InputError` (a ``ValueError``) saying what
        is valid. The transfers are in ``flight.bus_log``, the load summary in
        ``flight.bus_stats``.
    allow_long_run:
        Fly a run of more than ``rocketsim.MAX_STEPS`` (20 million) physics steps; without it
        such a run (``dt=1e-9`` over 200 s) raises :class:`InputError` at once instead of
        running for hours.
    progress:
        Show a progress line on ``sys.stderr`` once the run has taken a second of wall time
        (simulated time against the end time, and an estimate of what is left), cleared at the
        end. By default only when ``sys.stderr`` is a terminal; ``True`` also shows it in
        Jupyter, ``False`` never.
    flight_software:
        Your own flight software instead of the built-in one (rigid body and multibody, a
        vehicle with ``[computer]``): an object whose ``cycle(t_s, received)`` is called at
        every computer cycle with the messages that arrived, ``{message: {field: value}}`` in
        the ICD's units, and returns the messages to send; an optional ``start(t_s,
        alignment)`` is called before the first cycle. See the README, "Your own flight
        software", and :class:`BuiltinFlightSoftware`. An exception it raises stops the run
        with ``stopped_by`` ``"flight_software_error"`` and its traceback in the outcome.

    The GIL is released while the flight runs. A run that a guard stops still returns its
    record: ``flight.outcome`` says why it stopped. To step a run and command it from Python
    between steps, use :class:`Simulation` (with the same arguments, it flies the same flight).
    """
    if vehicle is None:
        vehicle = Vehicle.default()
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"vehicle must be a rocketsim.Vehicle (got {type(vehicle).__name__})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed: must be a non-negative integer (got {seed!r})")
    at_list = None if at is None else [float(t) for t in np.atleast_1d(np.asarray(at, dtype=float))]
    return _rocketsim.simulate(
        vehicle,
        str(fidelity),
        None if dt is None else float(dt),
        None if until is None else float(until),
        int(seed),
        at_list,
        faults,
        bool(allow_long_run),
        _stderr_is_terminal() if progress is None else bool(progress),
        flight_software,
    )


def atmosphere(alt_m: ArrayLike) -> dict:
    """US Standard Atmosphere 1976 at geometric altitude ``alt_m`` (m), vectorised.

    Returns a dict of arrays shaped like ``alt_m`` (floats for a scalar): ``temperature_k``,
    ``pressure_pa``, ``density_kg_m3``, ``speed_of_sound_m_s``. Density and pressure are zero
    above 1000 km; below −5 km the values of −5 km hold.
    """
    alt = np.asarray(alt_m, dtype=float)
    t, p, rho, a = _rocketsim.atmosphere_arrays(np.ascontiguousarray(alt.ravel()))
    out = {
        "temperature_k": t,
        "pressure_pa": p,
        "density_kg_m3": rho,
        "speed_of_sound_m_s": a,
    }
    if alt.ndim == 0:
        return {k: float(v[0]) for k, v in out.items()}
    return {k: v.reshape(alt.shape) for k, v in out.items()}


def gravity(lat_deg: ArrayLike, lon_deg: ArrayLike, alt_m: ArrayLike) -> np.ndarray:
    """WGS84 J2 gravitation (no centrifugal term) in north-east-down, m/s², vectorised.

    The arguments broadcast against each other; the result has their shape plus a last axis of
    3 (north, east, down).
    """
    lat, lon, alt = np.broadcast_arrays(
        np.asarray(lat_deg, dtype=float), np.asarray(lon_deg, dtype=float), np.asarray(alt_m, dtype=float)
    )
    g = _rocketsim.gravity_array(
        np.ascontiguousarray(lat.ravel()), np.ascontiguousarray(lon.ravel()), np.ascontiguousarray(alt.ravel())
    )
    return g.reshape(lat.shape + (3,))

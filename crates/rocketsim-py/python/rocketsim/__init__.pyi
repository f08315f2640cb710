"""rocketsim: flight simulation of multi-stage launch vehicles whose structure changes in flight.

SI units (m, s, kg, N, Pa, K); angles in degrees in results unless a name says ``_rad``.
Positions and velocities are in the launch-inertial frame L (x downrange along the azimuth,
y up along the site's ellipsoid normal, z completing the right-handed set).
"""

import concurrent.futures
import os
from typing import TYPE_CHECKING, Any, Dict, Iterable, List, Literal, Mapping, Optional, Protocol, Sequence, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    import pandas

ArrayLike = Union[float, Sequence[float], npt.NDArray[np.float64]]

class InputFileNotFoundError(InputError, FileNotFoundError):
    """A vehicle file, or a table it names, is not there: an InputError and a FileNotFoundError."""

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

class State(TypedDict):
    """One recorded state (``Flight.at(t)``, ``Flight.cutoff()``, ``Simulation.state``): every
    column of ``column_names()`` (units in their suffixes; NaN where not applicable) and the
    body's name."""
    time_s: float
    x_m: float
    y_m: float
    z_m: float
    vx_m_s: float
    vy_m_s: float
    vz_m_s: float
    mass_kg: float
    lat_deg: float
    lon_deg: float
    alt_m: float
    pitch_deg: float
    yaw_deg: float
    roll_deg: float
    pitch_program_deg: float
    yaw_program_deg: float
    roll_program_deg: float
    yaw_ned_deg: float
    pitch_ned_deg: float
    roll_ned_deg: float
    q_w: float
    q_x: float
    q_y: float
    q_z: float
    p_rad_s: float
    q_rad_s: float
    r_rad_s: float
    dynamic_pressure_pa: float
    mach: float
    alpha_deg: float
    beta_deg: float
    axial_load_factor: float
    thrust_n: float
    pitch_error_deg: float
    yaw_error_deg: float
    roll_error_deg: float
    nav_dx_m: float
    nav_dy_m: float
    nav_dz_m: float
    nav_dvx_m_s: float
    nav_dvy_m_s: float
    nav_dvz_m_s: float
    cutoff_to_go_m: float
    lateral_yaw_deg: float
    ground_range_m: float
    cross_range_m: float
    v_north_m_s: float
    v_east_m_s: float
    v_down_m_s: float
    vertical_speed_m_s: float
    flight_path_angle_deg: float
    heading_deg: float
    sma_m: float
    ecc: float
    inc_deg: float
    raan_deg: float
    argp_deg: float
    true_anomaly_deg: float
    apoapsis_alt_m: float
    periapsis_alt_m: float
    inertial_speed_m_s: float
    inertial_fpa_deg: float
    specific_energy_j_kg: float
    body: str

class States(TypedDict):
    """States at an array of times (``Flight.at([t0, t1, ...])``): every column as an array, and
    the body's name."""
    time_s: npt.NDArray[np.float64]
    x_m: npt.NDArray[np.float64]
    y_m: npt.NDArray[np.float64]
    z_m: npt.NDArray[np.float64]
    vx_m_s: npt.NDArray[np.float64]
    vy_m_s: npt.NDArray[np.float64]
    vz_m_s: npt.NDArray[np.float64]
    mass_kg: npt.NDArray[np.float64]
    lat_deg: npt.NDArray[np.float64]
    lon_deg: npt.NDArray[np.float64]
    alt_m: npt.NDArray[np.float64]
    pitch_deg: npt.NDArray[np.float64]
    yaw_deg: npt.NDArray[np.float64]
    roll_deg: npt.NDArray[np.float64]
    pitch_program_deg: npt.NDArray[np.float64]
    yaw_program_deg: npt.NDArray[np.float64]
    roll_program_deg: npt.NDArray[np.float64]
    yaw_ned_deg: npt.NDArray[np.float64]
    pitch_ned_deg: npt.NDArray[np.float64]
    roll_ned_deg: npt.NDArray[np.float64]
    q_w: npt.NDArray[np.float64]
    q_x: npt.NDArray[np.float64]
    q_y: npt.NDArray[np.float64]
    q_z: npt.NDArray[np.float64]
    p_rad_s: npt.NDArray[np.float64]
    q_rad_s: npt.NDArray[np.float64]
    r_rad_s: npt.NDArray[np.float64]
    dynamic_pressure_pa: npt.NDArray[np.float64]
    mach: npt.NDArray[np.float64]
    alpha_deg: npt.NDArray[np.float64]
    beta_deg: npt.NDArray[np.float64]
    axial_load_factor: npt.NDArray[np.float64]
    thrust_n: npt.NDArray[np.float64]
    pitch_error_deg: npt.NDArray[np.float64]
    yaw_error_deg: npt.NDArray[np.float64]
    roll_error_deg: npt.NDArray[np.float64]
    nav_dx_m: npt.NDArray[np.float64]
    nav_dy_m: npt.NDArray[np.float64]
    nav_dz_m: npt.NDArray[np.float64]
    nav_dvx_m_s: npt.NDArray[np.float64]
    nav_dvy_m_s: npt.NDArray[np.float64]
    nav_dvz_m_s: npt.NDArray[np.float64]
    cutoff_to_go_m: npt.NDArray[np.float64]
    lateral_yaw_deg: npt.NDArray[np.float64]
    ground_range_m: npt.NDArray[np.float64]
    cross_range_m: npt.NDArray[np.float64]
    v_north_m_s: npt.NDArray[np.float64]
    v_east_m_s: npt.NDArray[np.float64]
    v_down_m_s: npt.NDArray[np.float64]
    vertical_speed_m_s: npt.NDArray[np.float64]
    flight_path_angle_deg: npt.NDArray[np.float64]
    heading_deg: npt.NDArray[np.float64]
    sma_m: npt.NDArray[np.float64]
    ecc: npt.NDArray[np.float64]
    inc_deg: npt.NDArray[np.float64]
    raan_deg: npt.NDArray[np.float64]
    argp_deg: npt.NDArray[np.float64]
    true_anomaly_deg: npt.NDArray[np.float64]
    apoapsis_alt_m: npt.NDArray[np.float64]
    periapsis_alt_m: npt.NDArray[np.float64]
    inertial_speed_m_s: npt.NDArray[np.float64]
    inertial_fpa_deg: npt.NDArray[np.float64]
    specific_energy_j_kg: npt.NDArray[np.float64]
    body: str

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

__version__: str
MAX_STEPS: int
"""The most physics steps a run takes without ``allow_long_run=True`` (20 million)."""

class InputError(ValueError):
    """A vehicle file, table, override or argument was refused; the message names the file,
    line and key."""

class SimulationError(Exception):
    """A run could not be carried out (e.g. an output directory that cannot be written)."""

class FlightStopped(RuntimeError):
    """A guard or a failure stopped the flight; the message names the time, the body and the
    cause. Raised by ``Simulation.step``/``run_until`` in the call that stops it and in every
    later one."""

class Vehicle:
    """A declared vehicle, validated and ready to fly."""

    @staticmethod
    def default() -> "Vehicle":
        """The embedded paper vehicle (two stages, four boosters, seven segments)."""
    @staticmethod
    def load(path: str) -> "Vehicle":
        """Loads and validates a vehicle file (TOML and the CSV tables it names)."""
    @staticmethod
    def from_toml(text: str, base_dir: Optional[str] = None) -> "Vehicle":
        """Loads and validates a vehicle from the text of a vehicle file (``<string>`` in
        error messages); its tables are read relative to ``base_dir`` (default: the current
        directory, taken now)."""
    @property
    def _source(self) -> Union[None, str, Tuple[str, str]]:
        """Where it was read from: None (embedded), the file's path, or (text, base_dir)."""
    def with_overrides(
        self, overrides: Union[Mapping[str, object], Iterable[Tuple[str, object]]]
    ) -> "Vehicle":
        """A copy with declared values replaced by dotted key, e.g.
        ``{"engines.core_1.thrust_scale": 1.02}`` (or (key, value) pairs, applied in order),
        on top of the overrides it already has. The copy is made from the vehicle file and
        tables as they were read for this vehicle: none is read again (a campaign's runs
        all fly the files as loaded)."""
    @property
    def source_path(self) -> Optional[str]:
        """The vehicle file it was loaded from (absolute), or None for the embedded vehicle."""
    @property
    def overrides(self) -> List[Tuple[str, object]]:
        """The overrides applied to the file's values, in order, as (key, value) pairs.
        ``Vehicle.load(v.source_path).with_overrides(v.overrides)`` is ``v`` again, and that
        is how a Vehicle pickles."""
    @property
    def name(self) -> str:
        """The vehicle's declared name."""
    @property
    def segments(self) -> List[str]:
        """Segment names."""
    @property
    def reference(self) -> Optional[Dict[str, object]]:
        """The published trajectory the vehicle declares (``[reference]``), or None: "source"
        (e.g. "paper Std"), "note" (str or None) and "points", a list of dicts with time_s,
        x_m, y_m, z_m, vx_m_s, vy_m_s, vz_m_s in the launch frame (m, m/s)."""
    def summary(self) -> str:
        """The summary ``rocketsim validate`` prints."""
    def flight_software_interface(self) -> str:
        """Its flight software's interface as text (``rocketsim fsw --describe``): every
        message by its number on the wire, its fields, units and ICD scaling."""
    def keys(self) -> Dict[str, Tuple[Any, Optional[str]]]:
        """Every declared value by the dotted key overrides take: key → (value, unit or None)."""
    def get(self, key: str) -> Tuple[Any, Optional[str]]:
        """One declared value by its dotted key: (value, unit or None); an unknown key raises
        InputError listing the valid names where it went wrong."""
    def to_toml(self) -> str:
        """The declaration as TOML (overrides applied, defaults written out); saved beside its
        tables it loads as this vehicle."""
    def warnings(self) -> List[str]:
        """What ``rocketsim validate`` warns of: sequence events due after the run ends, faults
        with no flight computer to act on, a statically unstable lift-off stack."""
    def static_margins(self) -> List[Tuple[float, float]]:
        """The lift-off stack's static margin (mach, m; positive: centre of pressure behind the
        centre of mass) at a few Mach numbers."""

class Flight:
    """The record of one run; arrays are those of one body (the vehicle proper by default)."""

    @property
    def time(self) -> npt.NDArray[np.float64]:
        """Sample times, s from lift-off (N)."""
    @property
    def position(self) -> npt.NDArray[np.float64]:
        """Position in L, m (N×3)."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Inertial velocity in L, m/s (N×3)."""
    @property
    def mass(self) -> npt.NDArray[np.float64]:
        """Mass, kg (N)."""
    @property
    def attitude(self) -> npt.NDArray[np.float64]:
        """Pitch, yaw, roll in L, degrees (N×3)."""
    @property
    def rates(self) -> npt.NDArray[np.float64]:
        """Body rates relative to inertial space, body axes, rad/s (N×3)."""
    @property
    def geodetic(self) -> npt.NDArray[np.float64]:
        """Latitude (deg), longitude (deg), altitude (m) (N×3)."""
    @property
    def columns(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every recorded column by name (the header of trajectory.csv)."""
    @property
    def events(self) -> List[Tuple[float, str, str]]:
        """Events in the order they fired: (time_s, name, cause)."""
    @property
    def impacts(self) -> List[Impact]:
        """Ground impacts: body, time_s, lat_deg, lon_deg, speed_m_s."""
    @property
    def bodies(self) -> Dict[str, "Flight"]:
        """Per-body flights by name: the vehicle proper first, then separated bodies."""
    @property
    def gimbals(self) -> Dict[str, npt.NDArray[np.float64]]:
        """"time_s" and, per engine, N×4 commanded δy, δy, commanded δz, δz (degrees); empty for a
        spent body's view."""
    @property
    def loads(self) -> Dict[str, npt.NDArray[np.float64]]:
        """"time_s" and, per joint this body holds together, N×3 axial force N, shear N, bending
        N·m (NaN while it is another body's or let go): a spent body's view has its own joints
        from its separation on, and is empty without any; empty but for the multibody."""
    @property
    def bus_log(self) -> Dict[str, Any]:
        """Every avionics bus transfer, in order: "time_s" (float64, start on the wire, s),
        "bus" (list of str: "A", "B" or the 458 link's name), "command_word" (uint16: the
        1553B command word, or source << 8 | destination on the 458 link), "status_word"
        (int32, -1 where none came back), "data_words" (list of lists of int: data words or
        458 payload bytes), "outcome" (list of str: ok, no-response, parity-error,
        message-error, bus-lost; parity-error, crc-error, incomplete, framing-error, line-dead on the 458 link)."""
    @property
    def bus_stats(self) -> List[Dict[str, object]]:
        """Per bus (``A``, ``B``, the 458 link), then the bus ``controller`` (both 1553B buses'
        transfers, busy on either): bus, transfers, errors, retries, mean_load, peak_load
        (fractions of a minor frame). Empty without ``[buses]``."""
    @property
    def diagnostics(self) -> Dict[str, float]:
        """Numbers the granularity measured about itself (e.g. ``max_joint_drift_m``)."""
    @property
    def body(self) -> str:
        """Name of the body these arrays belong to."""
    @property
    def vehicle(self) -> str:
        """Vehicle name."""
    @property
    def fidelity(self) -> str:
        """Granularity flown."""
    @property
    def dt(self) -> float:
        """Physics step, s."""
    @property
    def seed(self) -> int:
        """Master seed."""
    @property
    def outcome(self) -> str:
        """"completed", or the message of the guard or failure that stopped the run."""
    @property
    def stopped_by(self) -> Optional[str]:
        """The event that ended the run (its ``end`` event, or the guard's: ``guard_rate``, …),
        or None when it ran to its end time."""
    @overload
    def at(self, t: float) -> State:
        """The state at time t (s), interpolated between samples but never across an event
        (the record has a row before and a row after each; at the event's time, the state
        after), as a dict of columns; for an array of times, a dict of column arrays."""
    @overload
    def at(self, t: Union[Sequence[float], npt.NDArray[np.float64]]) -> States: ...
    def cutoff(self) -> Optional[State]:
        """The vehicle proper at its last engine cut-off, or None."""
    def summary(self) -> Summary:
        """Apogee (None while still climbing at the end; ``max_altitude_m`` is the highest
        point), the largest dynamic pressure (Pa), Mach number and axial load (g0), each
        ``{"value", "time_s"}`` of the vehicle proper; ``rail_exit_speed_m_s`` (None without a
        launch rail); the impacts, ``end_time_s``,
        ``outcome`` (as :attr:`outcome`) and ``stopped_by``."""
    def to_json(self, at: Optional[Sequence[float]] = None) -> str:
        """The ``rocketsim run --json`` document (points at the times ``at``, s)."""
    def write_csv(self, directory: str) -> None:
        """Writes trajectory.csv, events.csv (and gimbals.csv, loads.csv) into directory."""
    def write(self, directory: str, vehicle: Vehicle) -> List[str]:
        """Writes every file ``rocketsim run --out`` writes into directory: the CSV files,
        bus_decoded.csv and bus.ch10 (IRIG 106 Chapter 10) when the vehicle has buses,
        flight.czml and flight.kml. ``vehicle`` is the one flown (ValueError for another).
        Returns the names of the files written."""
    def to_pandas(self) -> "pandas.DataFrame":
        """Every column (``columns``) as a pandas DataFrame, one row per sample, ``time_s`` a
        column. Raises ImportError without pandas (``pip install pandas``)."""
    def __len__(self) -> int: ...

Messages = Dict[str, Dict[str, float]]
"""Messages by name, each a dict of its fields' values in their declared units."""

class FlightSoftware(Protocol):
    """What ``flight_software=`` takes: an object with ``cycle(t_s, received)``, which returns
    the messages to send (and optionally ``"telemetry"``); ``start(t_s, alignment)`` is
    optional."""

    def cycle(self, t_s: float, received: Messages) -> Mapping[str, Any]: ...

class BuiltinFlightSoftware:
    """The built-in flight software, callable from Python: an object that forwards
    ``start`` and ``cycle`` to it flies the built-in's flight, byte for byte."""

    def __init__(self, vehicle: Vehicle) -> None: ...
    def start(self, t_s: float, alignment: Dict[str, Dict[str, List[float]]]) -> Dict[str, Any]:
        """Aligns it on the ground's alignment; returns ``{"telemetry": ...}``."""
    def cycle(self, t_s: float, received: Messages) -> Dict[str, Any]:
        """One cycle: the messages it sends, with ``"telemetry"``."""
    def command_attitude(self, attitude_rad: Optional[Sequence[float]]) -> None:
        """Replaces the guidance programme by this attitude (rad) until given None."""

class Simulation:
    """A run in progress, stepped from Python; with the same arguments as :func:`simulate`
    and no overrides it flies exactly the flight ``simulate`` returns (at point mass, which
    sizes its own sub-steps, stepped in other chunks it flies to its error control: under a
    millimetre for the paper's flight). The GIL is released while it steps. Angles are
    degrees at this boundary."""

    def __init__(
        self,
        vehicle: Optional[Vehicle] = None,
        fidelity: str = "rigid-body",
        dt: Optional[float] = None,
        until: Optional[float] = None,
        seed: int = 0,
        at: Optional[Sequence[float]] = None,
        faults: Optional[Sequence[str]] = None,
        allow_long_run: bool = False,
        flight_software: Optional[FlightSoftware] = None,
    ) -> None:
        """Prepares the run (fires the events due at the start, records its first sample)."""
    def step(self, n: int = 1) -> bool:
        """Advances n steps of the grid, dt (fewer if the run ends); returns whether the run goes on
        (False once it has completed). Raises :class:`FlightStopped` if a guard or a failure
        stops the flight, in this call or before it."""
    def run_until(self, t: float) -> bool:
        """Runs until time t (s from lift-off) or the end; returns whether the run goes on.
        Raises :class:`FlightStopped` as ``step`` does."""
    @property
    def outcome(self) -> Optional[str]:
        """None while the run goes on; then "completed", or the message of the guard or
        failure that stopped it."""
    @property
    def stopped_by(self) -> Optional[str]:
        """The event that ended the run (its ``end`` event, or the guard's), or None."""
    @property
    def time(self) -> float:
        """Current time, s from lift-off (negative on the pad, before the hold-down lets go)."""
    @property
    def finished(self) -> bool:
        """Whether the run has ended."""
    @property
    def state(self) -> State:
        """The vehicle proper now, with the keys and units of ``Flight.at``. Between recorded
        samples the flight computer's columns (pitch_error_deg … lateral_yaw_deg) are NaN
        when the run has a computer."""
    def set_attitude(self, pitch_deg: float, yaw_deg: float, roll_deg: float) -> None:
        """Holds the attitude command at pitch, yaw, roll (degrees, launch frame) instead of
        the guidance program, until :meth:`clear_attitude`. The flight computer steers to it
        (rigid body, multibody); the point mass takes it as its attitude. ValueError for a
        rigid-body or multibody run of a vehicle without ``[computer]``: it flies free, and
        nothing would steer it to the command."""
    def clear_attitude(self) -> None:
        """Gives the attitude command back to the guidance program."""
    def set_gimbal(self, engine: str, dy_deg: float, dz_deg: float) -> None:
        """Commands the swing angles δy, δz (degrees) of one engine instead of the flight
        computer's allocation, until :meth:`clear_gimbal`. ValueError for an unknown engine or
        a run without a flight computer (point mass, or no ``[computer]``)."""
    def clear_gimbal(self, engine: str) -> None:
        """Gives the engine back to the flight computer's allocation."""
    def flight(self) -> Flight:
        """The record so far (a copy that does not grow as the run goes on); its
        ``bus_log`` holds the transfers so far, its ``bus_stats`` are empty until the end."""
    def finish(self) -> Flight:
        """Runs to the end and returns the record; afterwards stepping does nothing and the
        overrides raise :class:`SimulationError`."""

def orbital_elements(
    position_eci_m: Sequence[float],
    velocity_eci_m_s: Sequence[float],
    mu_m3_s2: float = 3.986004418e14,
    radius_m: float = 6378137.0,
) -> Dict[str, float]:
    """The osculating two-body orbit of an Earth-centred inertial state (z along the spin
    axis): the trajectory's orbit columns (``sma_m`` … ``specific_energy_j_kg``), NaN where an
    element is not defined; the apsides' heights above ``radius_m``."""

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
    flight_software: Optional[FlightSoftware] = None,
) -> Flight:
    """Fly a vehicle (by default the paper's) at a granularity ("rigid-body", "point-mass" or
    "multibody") and return its record. ``faults`` are avionics faults
    ``"TERMINAL:KIND@TIME_S"`` (e.g. ``"imu1:no-response@40"``, ``"bus-a:lost@0"``; KIND
    one of no-response, parity, message-error, lost, corrupt, drop, insert, framing, dead,
    illegal-command); a bad one raises
    :class:`InputError`. ``progress`` shows a progress line on ``sys.stderr`` once the run
    has taken a second (default: when ``sys.stderr`` is a terminal). The GIL is released while it runs; to step a run and command it
    between steps, use :class:`Simulation`."""

@overload
def montecarlo(
    vehicle: Optional[Vehicle] = None,
    runs: int = 100,
    seed: int = 0,
    fidelity: str = "rigid-body",
    campaign: Union[str, "os.PathLike[str]", None] = None,
    executor: Optional[concurrent.futures.Executor] = None,
    as_pandas: Literal[False] = False,
    at: Optional[float] = None,
    at_event: Optional[str] = None,
) -> Dict[str, npt.NDArray[Any]]: ...
@overload
def montecarlo(
    vehicle: Optional[Vehicle] = None,
    runs: int = 100,
    seed: int = 0,
    fidelity: str = "rigid-body",
    campaign: Union[str, "os.PathLike[str]", None] = None,
    executor: Optional[concurrent.futures.Executor] = None,
    *,
    as_pandas: Literal[True],
    at: Optional[float] = None,
    at_event: Optional[str] = None,
) -> "pandas.DataFrame": ...
def montecarlo(
    vehicle: Optional[Vehicle] = None,
    runs: int = 100,
    seed: int = 0,
    fidelity: str = "rigid-body",
    campaign: Union[str, "os.PathLike[str]", None] = None,
    executor: Optional[concurrent.futures.Executor] = None,
    as_pandas: bool = False,
    at: Optional[float] = None,
    at_event: Optional[str] = None,
) -> Any:
    """A Monte Carlo campaign: ``runs`` dispersed flights (runs 0 .. runs-1), run k drawn
    from ``seed`` and k alone. ``campaign`` is a campaign TOML path or its text (default:
    the paper's, for the paper vehicle; another vehicle needs one). Without ``executor`` the
    runs fly in Rust on every core, the GIL released; with one (any
    ``concurrent.futures.Executor``, e.g. Dask's ``client.get_executor()``) one task per run
    is submitted. Returns a dict keyed by the ``runs.csv`` columns, rows in run order:
    ``run`` (int64), the dispersed keys and results (float64, NaN when not reached),
    ``failure`` (str array, "" for a completed run); a DataFrame with ``as_pandas=True`` (needs pandas).
    ``at`` (s) or ``at_event`` (an event's name) adds the state at that instant, the columns
    ``at_time_s`` … ``at_lon_deg`` of ``mc --at`` / ``--at-event``."""

def atmosphere(alt_m: ArrayLike) -> Dict[str, Union[float, npt.NDArray[np.float64]]]:
    """US Standard Atmosphere 1976 at geometric altitude (m): temperature_k, pressure_pa,
    density_kg_m3, speed_of_sound_m_s, shaped like the input."""

def gravity(lat_deg: ArrayLike, lon_deg: ArrayLike, alt_m: ArrayLike) -> npt.NDArray[np.float64]:
    """WGS84 J2 gravitation in north-east-down, m/s²; the broadcast shape plus an axis of 3."""

def fidelities() -> List[Tuple[str, bool]]:
    """Granularity names and whether each can be flown in this build."""

def column_names() -> List[str]:
    """Column names of a flight record, in order."""

def target(
    problem: Union[str, "os.PathLike[str]"],
    vehicle: Optional[Vehicle] = None,
    fidelity: Optional[str] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """Solve a targeting problem file, as ``rocketsim target PROBLEM.toml`` does: free
    parameters, goals, path limits and an objective (README, "Designing a trajectory"). Returns
    converged, ending, message, parameters, set (KEY=VALUE assignments), history, outcomes,
    flights and the final flight; a bad problem raises InputError."""

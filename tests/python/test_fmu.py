"""rocketsim as an FMI 2.0 co-simulation FMU, imported by a real importer: fmpy.

The FMU is written by the CLI (`rocketsim fmu`) of the test build (scripts/test builds the
CLI and the FMU library into CARGO_TARGET_DIR/debug before pytest). The FMU's flight is
compared with the CLI's own flight of the same build, and its inputs with what they stand for.
"""

import csv
import ctypes
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy", reason="fmpy is in tests/python/requirements.txt")
from fmpy import fmi2  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import fmi2Discard, fmi2Error  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
CLI = TARGET / "debug" / "rocketsim"


def cli(*args, check=True):
    if not CLI.exists():
        pytest.fail(f"{CLI} is not built: run `cargo build -p rocketsim-cli -p rocketsim-fmu`")
    return subprocess.run([str(CLI), *args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    path = tmp_path_factory.mktemp("fmu") / "paper.fmu"
    out = cli("fmu", "--out", str(path))
    assert "wrote" in out.stdout
    return str(path)


def test_fmpy_validation_reports_nothing(fmu):
    assert validate_fmu(fmu) == []
    md = fmpy.read_model_description(fmu)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "rocketsim_fmu"
    # FMU time is the vehicle's own: ignition on the pad at -1 s.
    assert float(md.defaultExperiment.startTime) == -1.0
    names = {v.name: v for v in md.modelVariables}
    for name in ["x_m", "vz_m_s", "alt_m", "lat_deg", "mass_kg", "pitch_deg", "r_rad_s",
                 "dynamic_pressure_pa", "mach", "thrust_n", "nav_dx_m", "nav_x_m"]:
        assert names[name].causality == "output", name
    assert names["finished"].type == "Boolean"
    assert names["event_stage1_separation"].type == "Boolean"
    for name in ["pitch_cmd_deg", "use_external_attitude", "gimbal_core_1_y_deg",
                 "use_external_gimbals", "wind_north_m_s", "wind_east_m_s"]:
        assert names[name].causality == "input", name
    assert names["seed"].causality == "parameter" and names["seed"].type == "Integer"
    assert names["overrides"].causality == "parameter" and names["overrides"].type == "String"


def test_simulate_fmu_flies_the_cli_flight(fmu):
    result = fmpy.simulate_fmu(fmu, stop_time=121.0, step_size=0.1, output_interval=0.1)
    flight = json.loads(cli("run", "--fidelity", "rigid-body", "--until", "121", "--json").stdout)
    points = {round(p["time_s"]): p for p in flight["points"] if p["body"] == "vehicle"}
    for t in [30, 60, 90, 120]:
        i = int(np.argmin(np.abs(result["time"] - t)))
        assert abs(result["time"][i] - t) < 1e-9
        p = points[t]
        expected = {
            "x_m": p["position_m"][0], "y_m": p["position_m"][1], "z_m": p["position_m"][2],
            "vx_m_s": p["velocity_m_s"][0], "vy_m_s": p["velocity_m_s"][1],
            "vz_m_s": p["velocity_m_s"][2], "alt_m": p["geodetic"]["alt_m"],
            "lat_deg": p["geodetic"]["lat_deg"], "mass_kg": p["mass_kg"],
            "pitch_deg": p["attitude_deg"]["pitch"],
        }
        for name, want in expected.items():
            got = float(result[name][i])
            assert abs(got - want) <= max(1e-9 * abs(want), 1e-6), (t, name, got, want)
    # The events the CLI flight logged before 120 s have fired in the FMU by 120 s.
    i120 = int(np.argmin(np.abs(result["time"] - 120)))
    for e in flight["events"]:
        if e["time_s"] < 119.9:
            assert result[f"event_{e['name']}"][i120], e["name"]
    assert not result["finished"][i120]


def test_a_pitch_held_at_90_deg_flies_vertically(fmu):
    result = fmpy.simulate_fmu(
        fmu, stop_time=60.0, step_size=0.1, output_interval=0.1,
        start_values={"use_external_attitude": True, "pitch_cmd_deg": 90.0},
        output=["lat_deg", "lon_deg", "alt_m", "x_m", "pitch_program_deg"],
    )
    lat0, lon0 = math.radians(result["lat_deg"][0]), math.radians(result["lon_deg"][0])
    lat, lon = math.radians(result["lat_deg"][-1]), math.radians(result["lon_deg"][-1])
    # Horizontal distance from the pad over the Earth (the pad moves with it: its own
    # inertial motion is taken out), local flat approximation, 6.37e6 m radius.
    r = 6.371e6
    drift = math.hypot(r * (lat - lat0), r * math.cos(lat0) * (lon - lon0))
    height = result["alt_m"][-1]
    assert height > 5e3
    assert drift < 0.02 * height, (drift, height)
    # Left alone, the programme pitches over: by 60 s the vehicle is tens of km downrange.
    free = fmpy.simulate_fmu(fmu, stop_time=60.0, step_size=0.1, output=["x_m"])
    assert free["x_m"][-1] > 10 * (drift + 1e3)


def _slave(fmu, tmp_path, messages, unzipped=None, logging=False):
    md = fmpy.read_model_description(fmu)
    unzipped = fmpy.extract(fmu, unzipdir=str(unzipped or tmp_path / "unzipped"))
    slave = fmi2.FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")

    def logger(component, instance, status, category, message):
        messages.append((status, message.decode()))

    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
    slave.instantiate(callbacks=callbacks, loggingOn=logging)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    return slave, refs, callbacks


# Outputs read back at every communication point (a few, to keep the recorder light).
COLUMNS = ["x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "mass_kg", "alt_m", "pitch_deg",
           "q_rad_s", "thrust_n", "dynamic_pressure_pa"]


def _cli_rows(tmp_path, until, *extra):
    """The CLI's trajectory.csv rows of the vehicle proper, in time order, as numbers (the
    file writes the shortest text that reads back to the same double)."""
    out = tmp_path / f"cli-{until}-{len(extra)}"
    cli("run", "--fidelity", "rigid-body", "--until", repr(until), "--out", str(out), *extra)
    with open(out / "trajectory.csv") as f:
        return [{k: (v if k == "body" else float(v)) for k, v in row.items()}
                for row in csv.DictReader(f) if row["body"] == "vehicle"]


def _on_grid(rows):
    """The rows on the 0.01 s grid by hundredths of a second (an event's own row off the grid
    left out); at an event's time the last, the state after it."""
    return {round(r["time_s"] * 100): r for r in rows
            if abs(r["time_s"] * 100 - round(r["time_s"] * 100)) < 1e-6}


def _same_as_the_cli(t, values, grid):
    """The FMU's outputs at a communication point on the grid are the CLI's to the bit."""
    row = grid[round(t * 100)]
    assert abs(row["time_s"] - t) < 1e-9, (t, row["time_s"])
    for name, got in values.items():
        assert got == row[name], (t, name, got, row[name])


@pytest.mark.parametrize("interval", [0.001, 0.005])
def test_fmpy_at_1_khz_and_200_hz_flies_the_cli_flight_at_every_common_point(
        fmu, tmp_path, interval):
    # A GNC master at 1 kHz or 200 Hz: every communication point between the 0.01 s physics
    # steps is answered (the outputs interpolated between the steps), and at the points both
    # have — every 0.1 s of the CLI's record — the flight is the CLI's to the bit.
    stop = 15.0
    r = fmpy.simulate_fmu(fmu, stop_time=stop, output_interval=interval, output=COLUMNS)
    assert len(r) == round((stop + 1.0) / interval) + 1
    rows = _cli_rows(tmp_path, stop)
    grid = _on_grid(rows)
    common = 0
    for i, t in enumerate(r["time"]):
        if abs(t * 10 - round(t * 10)) < 1e-8:
            _same_as_the_cli(t, {n: float(r[n][i]) for n in COLUMNS}, grid)
            common += 1
    assert common == 161
    # Between them, continuous: no jump in altitude from one point to the next is more than
    # the fastest climb of the CLI's flight gives in one communication step (outputs held
    # for the 10 ms of a physics step would jump by ten of them at once).
    climb = max(abs(row["vertical_speed_m_s"]) for row in rows)
    assert float(np.max(np.abs(np.diff(r["alt_m"])))) <= climb * interval * 1.001


def test_a_varying_master_step_flies_the_cli_flight(fmu, tmp_path):
    # Steps of 13.7, 26.3, 4, 21 and 35 ms in turn (a 100 ms cycle): off the grid but for
    # each cycle's end, where the flight is the CLI's to the bit; at two points inside the
    # grid's steps the outputs are the state the CLI's run cut there (`--until t`) ends in,
    # within a chord's error: (t−t0)(t1−t)/2 times the acceleration (the mean over the grid
    # step, from the CLI's velocities at its ends, plus 1 m/s² for a jerk up to 100 m/s³).
    messages = []
    slave, refs, _keep = _slave(fmu, tmp_path, messages)
    slave.setupExperiment(startTime=-1.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    vrs = [refs[n] for n in COLUMNS]
    steps = [0.0137, 0.0263, 0.004, 0.021, 0.035]
    grid = _on_grid(_cli_rows(tmp_path, 8.0, "--set", "simulation.record_interval_s=0.01"))
    t, k, common, inside = -1.0, 0, 0, []
    while t < 8.0 - 1e-9:
        h = steps[k % len(steps)]
        slave.doStep(t, h)
        t += h
        k += 1
        values = dict(zip(COLUMNS, slave.getReal(vrs)))
        if k % len(steps) == 0:
            _same_as_the_cli(t, values, grid)
            common += 1
        elif k in (136, 293):
            inside.append((t, values))
    # The master's sum of steps carries round-off; the FMU's time is the grid's instant.
    assert common == 90 and abs(slave.getRealStatus(fmi2.fmi2LastSuccessfulTime) - t) < 1e-9
    slave.terminate()
    slave.freeInstance()
    position, velocity = ("x_m", "y_m", "z_m"), ("vx_m_s", "vy_m_s", "vz_m_s")
    for t, values in inside:
        t0 = math.floor(t * 100) / 100
        a, b = grid[round(t0 * 100)], grid[round(t0 * 100) + 1]
        cut = _cli_rows(tmp_path, t)[-1]
        assert abs(cut["time_s"] - t) < 1e-12
        accel = math.dist([a[n] for n in velocity], [b[n] for n in velocity]) / 0.01 + 1.0
        bound = (t - t0) * (t0 + 0.01 - t) / 2 * accel
        off = math.dist([values[n] for n in position], [cut[n] for n in position])
        assert off <= bound, (t, off, bound)


def test_the_end_of_the_flight_is_a_discard_and_fmpy_stops_there(fmu, tmp_path):
    # The stage-2 cut-off ends the run at 120.04 s, inside a communication step: fmi2DoStep
    # returns fmi2Discard, fmi2Terminated reads true and fmi2LastSuccessfulTime is the
    # cut-off's time — where fmpy's own loop stops and takes its last sample.
    flight = json.loads(cli("run", "--fidelity", "rigid-body", "--json").stdout)
    cutoff = next(e["time_s"] for e in flight["events"] if e["name"] == "stage2_cutoff")
    assert flight["stopped_by"] == "stage2_cutoff"
    r = fmpy.simulate_fmu(fmu, stop_time=125.0, output_interval=0.1,
                          output=["finished", "mass_kg", "event_stage2_cutoff"])
    assert r["time"][-1] == cutoff and r["time"][-2] < cutoff
    assert r["finished"][-1] and not r["finished"][-2] and r["event_stage2_cutoff"][-1]
    last = _cli_rows(tmp_path, 125.0)[-1]
    assert last["time_s"] == cutoff and r["mass_kg"][-1] == last["mass_kg"]

    messages = []
    slave, refs, _keep = _slave(fmu, tmp_path, messages)
    slave.setupExperiment(startTime=-1.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    # No step is pending and no integer or string status is kept: fmi2Discard, the status
    # FMI 2.0 gives a status the slave cannot give.
    for ask in (lambda: slave.getStatus(fmi2.fmi2DoStepStatus),
                lambda: slave.getIntegerStatus(fmi2.fmi2LastSuccessfulTime),
                lambda: slave.getStringStatus(fmi2.fmi2PendingStatus)):
        with pytest.raises(FMICallException) as e:
            ask()
        assert e.value.status == fmi2Discard
    for n in range(1210):
        slave.doStep(-1.0 + n * 0.1, 0.1)
    t = -1.0 + 1210 * 0.1
    assert not slave.getBooleanStatus(fmi2.fmi2Terminated)
    with pytest.raises(FMICallException) as e:
        slave.doStep(t, 0.1)
    assert e.value.status == fmi2Discard
    assert slave.getBooleanStatus(fmi2.fmi2Terminated)
    assert slave.getRealStatus(fmi2.fmi2LastSuccessfulTime) == cutoff
    assert slave.getBoolean([refs["finished"]]) == [True]
    assert any(s == fmi2Discard and "stage2_cutoff" in m for s, m in messages), messages
    # FMI 2.0's stepFailed state: terminate (or reset, or free); the flight is over.
    slave.terminate()
    slave.freeInstance()


def test_a_refused_call_leaves_the_instance_to_reset_or_free_only(fmu, tmp_path):
    # fmi2Error: "the simulation cannot be continued with this FMU instance". A step that
    # does not start where the last one ended is refused with the reason, every call but
    # the getters is refused from then on, and fmi2Reset gives a fresh instance.
    messages = []
    slave, refs, _keep = _slave(fmu, tmp_path, messages)

    def start():
        slave.setupExperiment(startTime=-1.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()

    start()
    slave.doStep(-1.0, 0.5)
    with pytest.raises(FMICallException) as e:
        slave.doStep(-0.4, 0.1)
    assert e.value.status == fmi2Error
    assert any("not where the last step ended" in m for _, m in messages), messages
    with pytest.raises(FMICallException):
        slave.doStep(-0.5, 0.1)
    assert any("refused" in m and "fmi2Reset" in m for _, m in messages), messages
    assert abs(slave.getReal([refs["alt_m"]])[0]) < 1e-3  # the getters say where it was
    slave.reset()
    start()
    slave.doStep(-1.0, 0.0137)
    assert slave.getRealStatus(fmi2.fmi2LastSuccessfulTime) == -1.0 + 0.0137
    slave.terminate()
    slave.freeInstance()


def test_a_resource_path_with_a_percent_before_a_non_ascii_character_instantiates(fmu, tmp_path):
    # An importer that writes the path into the URI as it is (no percent-encoding): `%é`
    # is no escape, and the directory is found (the decoding used to panic there, and
    # fmi2Instantiate returned NULL).
    md = fmpy.read_model_description(fmu)
    unzipped = pathlib.Path(fmpy.extract(fmu, unzipdir=str(tmp_path / "100%é")))
    lib = fmi2.FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                         modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")
    messages = []
    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(
        lambda c, i, status, cat, m: messages.append((status, m.decode())))
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
    raw = ("file://" + str(unzipped / "resources")).encode("utf-8")
    lib.component = lib.fmi2Instantiate(b"t", fmi2.fmi2CoSimulation, md.guid.encode(), raw,
                                        ctypes.byref(callbacks), 0, 0)
    assert lib.component, messages
    lib.setupExperiment(startTime=-1.0)
    lib.enterInitializationMode()
    lib.exitInitializationMode()
    lib.doStep(-1.0, 0.1)
    lib.terminate()
    lib.freeInstance()
    # The encoded form of the same directory names it too.
    slave, _, _keep = _slave(fmu, tmp_path, [], unzipped=tmp_path / "100%é")
    slave.freeInstance()


def test_a_bad_override_reaches_the_logger_with_the_cli_text(fmu, tmp_path):
    messages = []
    slave, refs, _keep = _slave(fmu, tmp_path, messages)
    slave.setupExperiment(startTime=-1.0)
    slave.setString([refs["overrides"]], ["segments.payload.dry_mas_kg=3"])
    slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    cli_err = cli("validate", "--set", "segments.payload.dry_mas_kg=3",
                  str(REPO / "data/paper/vehicle.toml"), check=False)
    assert cli_err.returncode == 1
    logged = "\n".join(m for _, m in messages)
    # The CLI prints each line behind `error: `; the FMU logs the same lines. The file is
    # named differently (the FMU's resources/vehicle.toml), the line and the message not.
    cli_lines = [l.removeprefix("error: ") for l in cli_err.stderr.splitlines() if "dry_mas_kg" in l]
    assert cli_lines, cli_err.stderr
    for line in cli_lines:
        tail = line.split("vehicle.toml", 1)[-1]
        assert tail in logged, (tail, logged)
    slave.freeInstance()


def test_the_gimbal_inputs_swing_the_engines_the_same_in_both_axes(fmu):
    # Both core engines held at 2 deg from the start, about y in one flight and about z in
    # the other, replacing the computer's commands: the axisymmetric vehicle turns at the
    # same rate about the other two body axes (q for dy, r for dz), while left alone it
    # holds its programme (no yaw).
    outputs = ["q_rad_s", "r_rad_s", "yaw_deg"]

    def fly(**start):
        r = fmpy.simulate_fmu(fmu, stop_time=3.0, step_size=0.1, start_values=start,
                              output=outputs)
        return {k: float(r[k][-1]) for k in outputs}

    dy = fly(use_external_gimbals=True, gimbal_core_1_y_deg=2.0, gimbal_core_2_y_deg=2.0)
    dz = fly(use_external_gimbals=True, gimbal_core_1_z_deg=2.0, gimbal_core_2_z_deg=2.0)
    free = fly()
    assert abs(dy["q_rad_s"]) > 0.05 and abs(dz["r_rad_s"]) > 0.05, (dy, dz)
    assert abs(abs(dy["q_rad_s"]) / abs(dz["r_rad_s"]) - 1.0) < 0.02, (dy, dz)
    assert abs(dy["yaw_deg"]) > 5.0 and abs(free["yaw_deg"]) < 0.01, (dy, free)
    # Switched off again, the inputs are ignored: the flight is the free one.
    off = fly(use_external_gimbals=False, gimbal_core_1_y_deg=2.0)
    assert off == free


def test_the_readme_fmpy_example_runs(fmu, tmp_path, monkeypatch, capsys):
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## The FMU"):]
    start = section.index("```python\n") + len("```python\n")
    code = section[start:section.index("```", start)]
    assert len(code.strip().splitlines()) <= 12
    import shutil

    shutil.copy(fmu, tmp_path / "paper.fmu")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out.strip().splitlines()
    # The last line: height and latitude after 60 s straight up, over the pad (30 deg N).
    alt, lat = (float(x) for x in out[-1].split())
    assert alt > 5e3 and abs(lat - 30.0) < 0.05

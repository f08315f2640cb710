"""rocketsim as an FMI 2.0 co-simulation FMU, imported by a real importer: fmpy.

The FMU is written by the CLI (`rocketsim fmu`) of the test build (scripts/test builds the
CLI and the FMU library into CARGO_TARGET_DIR/debug before pytest). The FMU's flight is
compared with the CLI's own flight of the same build, and its inputs with what they stand for.
"""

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


def _slave(fmu, tmp_path, messages):
    md = fmpy.read_model_description(fmu)
    unzipped = fmpy.extract(fmu, unzipdir=str(tmp_path / "unzipped"))
    slave = fmi2.FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")

    def logger(component, instance, status, category, message):
        messages.append((status, message.decode()))

    callbacks = fmi2.fmi2CallbackFunctions()
    callbacks.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
    callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
    slave.instantiate(callbacks=callbacks)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    return slave, refs, callbacks


def test_an_off_grid_step_is_refused_with_a_clear_message(fmu, tmp_path):
    messages = []
    slave, refs, _keep = _slave(fmu, tmp_path, messages)
    slave.setupExperiment(startTime=-1.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.doStep(-1.0, 0.5)
    with pytest.raises(FMICallException):
        slave.doStep(-0.5, 0.015)
    assert any("not on the physics step grid" in m for _, m in messages), messages
    # The instance goes on from where it was.
    slave.doStep(-0.5, 0.5)
    assert slave.getRealStatus(fmi2.fmi2LastSuccessfulTime) == 0.0
    assert abs(slave.getReal([refs["alt_m"]])[0]) < 1e-3  # still held on the pad
    slave.terminate()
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

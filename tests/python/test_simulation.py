"""rocketsim.Simulation: a run stepped from Python, with attitude and gimbal overrides."""

import pathlib
import threading

import numpy as np
import pytest

import rocketsim

REPO = pathlib.Path(__file__).resolve().parents[2]

def stepped(fidelity, until):
    """The run of `simulate(fidelity, until, seed=5)`, stepped in uneven chunks."""
    sim = rocketsim.Simulation(fidelity=fidelity, until=until, seed=5)
    assert not sim.finished
    # Uneven chunks of steps, a run_until off the step grid, then the rest.
    assert sim.step() and sim.step(7)
    sim.run_until(12.345)
    assert sim.time == pytest.approx(12.34, abs=1e-9)
    while sim.step(333):
        pass
    assert sim.finished and not sim.step()
    return sim.finish()


def test_stepping_the_point_mass_changes_its_flight_only_within_its_error_control():
    # The point mass sizes its own sub-steps whatever it is handed off the pad (a record
    # interval at once under `simulate`, a tick here); on the pad they end at each span's end,
    # so the two lift off with propellant differing in its last digits, and a sub-step whose
    # acceptance is marginal may then go either way: the error control's scale (1e-5 m and
    # 1e-7 m/s a sub-step).
    want = rocketsim.simulate(fidelity="point-mass", seed=5)
    got = stepped("point-mass", None)
    assert [e[1] for e in got.events] == [e[1] for e in want.events]
    np.testing.assert_allclose([e[0] for e in got.events], [e[0] for e in want.events], atol=1e-6)
    np.testing.assert_allclose(got.time, want.time, atol=1e-6)
    np.testing.assert_allclose(got.position, want.position, rtol=0, atol=1e-3)
    np.testing.assert_allclose(got.velocity, want.velocity, rtol=0, atol=1e-5)
    assert got.outcome == want.outcome


@pytest.mark.parametrize("fidelity", ["rigid-body", "multibody"])
def test_stepping_without_overrides_is_simulate_bit_for_bit(fidelity):
    until = 70.0 if fidelity == "multibody" else None
    want = rocketsim.simulate(fidelity=fidelity, until=until, seed=5)
    got = stepped(fidelity, until)
    np.testing.assert_array_equal(got.time, want.time)
    np.testing.assert_array_equal(got.position, want.position)
    np.testing.assert_array_equal(got.velocity, want.velocity)
    np.testing.assert_array_equal(got.attitude, want.attitude)
    assert got.events == want.events
    assert got.outcome == want.outcome and got.impacts == want.impacts
    for k, v in want.gimbals.items():
        np.testing.assert_array_equal(got.gimbals[k], v)


def test_state_is_the_vehicle_proper_now_with_the_keys_of_at():
    sim = rocketsim.Simulation(until=30.0)
    sim.run_until(20.0)
    s = sim.state
    f = sim.flight()
    assert set(s) == set(f.at(20.0))
    assert s["time_s"] == 20.0 and s["body"] == "vehicle"
    # At a recorded time the state is the recorded sample.
    assert s == f.at(20.0)
    # Between recorded samples (every 0.1 s) the motion is the current one, and the flight
    # computer's columns are unknown.
    sim.step(3)
    s = sim.state
    assert s["time_s"] == pytest.approx(20.03, abs=1e-9)
    assert s["y_m"] > f.at(20.0)["y_m"]
    assert np.isnan(s["pitch_error_deg"])
    assert sim.flight().at(20.0) == f.at(20.0)
    # The record so far is a copy: it does not grow as the run goes on.
    n = len(f)
    sim.run_until(25.0)
    assert len(f) == n and len(sim.flight()) > n


def test_an_attitude_override_that_holds_pitch_at_90_flies_vertically():
    sim = rocketsim.Simulation(until=40.0)
    sim.set_attitude(90.0, 0.0, 0.0)
    f = sim.finish()
    nominal = rocketsim.simulate(until=40.0)

    def drift(fl):
        # The launch frame is inertial: the pad moves with the Earth's rotation (≈ 400 m/s
        # here), so "vertical" is the displacement beyond the lift-off velocity's.
        t, p, v = fl.time, fl.position, fl.velocity
        i = int(np.searchsorted(t, 0.0))
        return p - (p[i] + np.outer(t - t[i], v[i]))

    d = drift(f)
    assert np.max(np.abs(d[:, 0])) < 15.0  # downrange
    assert np.max(np.abs(d[:, 2])) < 15.0  # cross-range
    assert d[-1, 1] > 10e3  # the altitude climbs by kilometres
    assert f.geodetic[-1, 2] - f.geodetic[0, 2] > 10e3
    assert np.all(np.abs(f.attitude[f.time > 1.0, 0] - 90.0) < 0.05)
    # The guidance program would have pitched over by kilometres downrange.
    assert drift(nominal)[-1, 0] > 3e3
    # Cleared, the program takes over again: the vehicle pitches over. (The step back onto
    # the program is a 10° slew at 10 s, beyond the paper's envelope: faster than its 10°/s
    # rate guard, and it flies at 37° of incidence through 20 kPa. The guards, which would
    # rightly stop it, are lifted for this part.)
    free = rocketsim.Vehicle.default().with_overrides(
        {"limits.max_rate_deg_s": 1000.0, "limits.max_alpha_deg": 90.0}
    )
    sim = rocketsim.Simulation(free, until=40.0)
    sim.set_attitude(90.0, 0.0, 0.0)
    sim.run_until(10.0)
    sim.clear_attitude()
    assert sim.finish().at(40.0)["pitch_deg"] < 85.0


def test_a_point_mass_takes_the_override_as_its_attitude():
    sim = rocketsim.Simulation(fidelity="point-mass", until=20.0)
    sim.set_attitude(80.0, 5.0, 0.0)
    f = sim.finish()
    after = f.time > 0.0
    np.testing.assert_allclose(f.attitude[after, 0], 80.0, atol=1e-9)
    np.testing.assert_allclose(f.attitude[after, 1], 5.0, atol=1e-9)


def test_a_gimbal_override_shows_up_in_the_gimbals():
    sim = rocketsim.Simulation(until=12.0)
    sim.run_until(5.0)
    sim.set_gimbal("core_1", 2.0, -1.5)
    sim.run_until(8.0)
    sim.clear_gimbal("core_1")
    f = sim.finish()
    g = f.gimbals
    t, core = g["time_s"], g["core_1"]
    held = (t > 5.05) & (t <= 8.0)
    # Commanded δy, δz are the override; the servos reach it within their rate.
    np.testing.assert_allclose(core[held, 0], 2.0, atol=1e-12)
    np.testing.assert_allclose(core[held, 2], -1.5, atol=1e-12)
    late = (t > 6.5) & (t <= 8.0)
    np.testing.assert_allclose(core[late, 1], 2.0, atol=1e-3)
    np.testing.assert_allclose(core[late, 3], -1.5, atol=1e-3)
    # Before and after, the flight computer's allocation commands small angles.
    assert np.max(np.abs(core[(t > 1.0) & (t < 5.0), 0])) < 1.0
    assert np.max(np.abs(core[t > 10.0, 0])) < 1.0
    # The other engines are not overridden.
    assert np.max(np.abs(g["core_2"][held, 0] - 2.0)) > 0.5


def test_bad_overrides_raise_value_errors_with_the_cores_message():
    sim = rocketsim.Simulation(until=5.0)
    with pytest.raises(ValueError, match="no engine `core_9`.*core_1"):
        sim.set_gimbal("core_9", 1.0, 0.0)
    with pytest.raises(ValueError, match="no engine"):
        sim.clear_gimbal("core_9")
    with pytest.raises(ValueError, match="finite"):
        sim.set_attitude(float("nan"), 0.0, 0.0)
    pm = rocketsim.Simulation(fidelity="point-mass", until=5.0)
    with pytest.raises(ValueError, match="no flight computer"):
        pm.set_gimbal("core_1", 1.0, 0.0)
    with pytest.raises(ValueError, match="n:"):
        sim.step(-1)


def test_a_finished_simulation_keeps_its_record():
    sim = rocketsim.Simulation(fidelity="point-mass", until=3.0)
    f = sim.finish()
    assert sim.finished and sim.time == 3.0 and not sim.step() and not sim.run_until(10.0)
    assert sim.finish().events == f.events
    assert len(sim.flight()) == len(f)
    assert sim.state["time_s"] == 3.0
    with pytest.raises(rocketsim.SimulationError, match="finished"):
        sim.set_attitude(90.0, 0.0, 0.0)
    assert "finished" in repr(sim)


def test_arguments_are_checked_like_simulates():
    with pytest.raises(rocketsim.InputError, match="one of"):
        rocketsim.Simulation(fidelity="6dof")
    with pytest.raises(rocketsim.InputError, match="seed"):
        rocketsim.Simulation(seed=-1)
    with pytest.raises(rocketsim.InputError, match="seed"):
        rocketsim.Simulation(seed=True)
    with pytest.raises(TypeError, match="Vehicle"):
        rocketsim.Simulation(vehicle="paper")
    with pytest.raises(rocketsim.InputError, match="dt"):
        rocketsim.Simulation(dt=-0.01)
    v = rocketsim.Vehicle.default()
    assert rocketsim.Simulation(v, "point-mass", None, 1.0, 2).finish().seed == 2


def test_the_gil_is_released_while_it_steps():
    done = threading.Event()
    count = 0
    sim = rocketsim.Simulation(fidelity="multibody", until=60.0)

    def fly():
        sim.run_until(60.0)
        done.set()

    t = threading.Thread(target=fly)
    t.start()
    while not done.is_set():
        count += 1
    t.join()
    assert sim.time == 60.0
    assert count > 1000, count


def test_help_reads_well():
    doc = rocketsim.Simulation.__doc__
    assert "stepped from Python" in doc
    assert rocketsim.Simulation.__text_signature__.startswith("(vehicle=None, fidelity='rigid-body'")
    for name in ("step", "run_until", "set_attitude", "set_gimbal", "flight", "finish", "state"):
        assert getattr(rocketsim.Simulation, name).__doc__, name
    assert "multibody" in rocketsim.simulate.__doc__ and "raises :class:`InputError`\n        until" not in rocketsim.simulate.__doc__


def test_a_run_that_ends_inside_a_step_reports_its_end_time():
    # until = 2.345 s is off the 10 ms step grid: the last step is cut short there.
    sim = rocketsim.Simulation(fidelity="point-mass", until=2.345)
    assert not sim.run_until(100.0)
    assert sim.time == 2.345 and sim.state["time_s"] == 2.345
    state, at = sim.state, sim.flight().at(2.345)
    # The same values, NaN (what does not apply to a point mass) where NaN.
    assert state.keys() == at.keys()
    assert all(state[k] == at[k] or (state[k] != state[k] and at[k] != at[k]) for k in state)
    assert sim.finish().time[-1] == 2.345 and sim.time == 2.345


def test_a_guard_that_stops_the_flight_raises_flight_stopped_and_says_why():
    import rocketsim

    sim = rocketsim.Simulation(fidelity="rigid-body")
    sim.run_until(30.0)
    assert sim.outcome is None and sim.stopped_by is None
    # 15 deg above the programme at once: faster than the 10 deg/s envelope allows.
    sim.set_attitude(80.0, 0.0, 0.0)
    with pytest.raises(rocketsim.FlightStopped) as e:
        sim.step(100)
    assert isinstance(e.value, RuntimeError)
    assert "guard_rate" in str(e.value) and "body rate" in str(e.value)
    assert sim.finished and sim.stopped_by == "guard_rate"
    assert sim.outcome.startswith("body `vehicle` at t = 30.")
    # Stepping it again is not silent either.
    with pytest.raises(rocketsim.FlightStopped):
        sim.run_until(60.0)
    f = sim.flight()
    assert f.outcome == sim.outcome and f.stopped_by == "guard_rate"
    assert f.events[-1][1] == "guard_rate"


def test_the_readme_stepping_example_flies_and_completes():
    import rocketsim

    readme = (REPO / "README.md").read_text()
    line = next(l for l in readme.splitlines() if l.startswith("sim.run_until(30.0);"))
    sim = rocketsim.Simulation(fidelity="rigid-body")
    exec(line, {"sim": sim})
    assert sim.time == pytest.approx(31.0) and sim.outcome is None
    f = sim.finish()
    assert sim.outcome == "completed" == f.outcome
    # Its end is its declared `end` event.
    assert sim.stopped_by == f.stopped_by == "stage2_cutoff"
    assert sim.step() is False


def test_a_run_of_billions_of_steps_is_refused_at_once_unless_asked():
    import rocketsim

    # Refused before a step is taken (were it flown, this test would run for hours).
    with pytest.raises(rocketsim.InputError, match="allow_long_run"):
        rocketsim.simulate(fidelity="point-mass", dt=1e-9, until=200.0)
    with pytest.raises(rocketsim.InputError, match="201000000000 physics steps"):
        rocketsim.Simulation(fidelity="point-mass", dt=1e-9, until=200.0)
    assert rocketsim.MAX_STEPS == 20_000_000
    # Asked, it is prepared (and could be stepped): a few steps of it fly.
    sim = rocketsim.Simulation(fidelity="point-mass", dt=1e-9, until=200.0, allow_long_run=True)
    assert sim.step(10) and sim.time == pytest.approx(-1.0 + 1e-8)


def test_ctrl_c_stops_a_long_flight_promptly_with_keyboard_interrupt():
    import signal
    import subprocess
    import sys
    import time

    # A multibody flight at a 0.5 ms step lasts minutes; SIGINT must end it within 2 s
    # (the module looks for signals every 0.1 s of wall time), in simulate and in stepping.
    for call in (
        "rocketsim.simulate(fidelity='multibody', dt=0.0005)",
        "rocketsim.Simulation(fidelity='multibody', dt=0.0005).run_until(900.0)",
    ):
        code = (
            "import sys, rocketsim\n"
            "print('flying', flush=True)\n"
            "try:\n"
            f"    {call}\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n"
            "    sys.exit(7)\n"
        )
        # SIGINT back to its default in the child: a process that starts with it ignored (as a
        # test runner's children may, after a process pool or a Dask cluster has run) never
        # gets Python's KeyboardInterrupt handler.
        p = subprocess.Popen(
            [sys.executable, "-c", code],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        assert p.stdout.readline().strip() == "flying"
        time.sleep(1.0)
        assert p.poll() is None, "the flight ended before it was interrupted"
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
        assert p.returncode == 7, (call, out, err)
        assert "interrupted" in out
        assert time.monotonic() - sent < 2.0, call


def test_the_readme_python_examples_run(tmp_path, monkeypatch):
    # Every ```python block of the README's Python section, as a user would paste them (the
    # plots write into the working directory: a scratch one).
    readme = (REPO / "README.md").read_text()
    section = readme.split("## The Python module", 1)[1].split("\n## ", 1)[0]
    blocks = [b.split("```", 1)[0] for b in section.split("```python\n")[1:]]
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    scope = {}  # one session, as in a notebook: the later blocks use the first's names
    for code in blocks:
        exec(compile(code, "README.md", "exec"), scope)
    assert (tmp_path / "figures").is_dir()


def test_a_run_longer_than_a_second_shows_its_progress_and_clears_it(capsys):
    # 400 000 rigid-body steps: about 3.5 s on the 2-core machine this was written on, so
    # more than the one second before the line appears on a machine several times faster.
    f = rocketsim.simulate(fidelity="rigid-body", dt=1e-4, until=40.0, progress=True)
    assert f.outcome == "completed"
    err = capsys.readouterr().err
    lines = [l for l in err.split("\r") if l.strip()]
    assert lines and all("of 40.0 s (ETA" in l for l in lines), err[:200]
    # Simulated time goes forward from line to line, and the line is wiped at the end.
    times = [float(l.split("t = ")[1].split(" of")[0]) for l in lines]
    assert times == sorted(times) and 0.0 < times[-1] <= 40.0
    assert err.endswith("\r" + " " * 80 + "\r")
    # Not asked, under pytest (stderr is not a terminal): nothing.
    rocketsim.simulate(fidelity="point-mass", until=5.0)
    assert capsys.readouterr().err == ""

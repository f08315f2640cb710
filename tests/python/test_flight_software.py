"""Flight software in Python: an object's ``cycle(t_s, received)`` flies the vehicle on its
messages. One that forwards to ``BuiltinFlightSoftware`` flies the built-in's flight byte for
byte (the dicts carry every value exactly); an exception stops the run with a named outcome
and its traceback, the record kept whole; bad messages are refused with what would be valid;
and the example's own law flies the paper vehicle to a stage-2 cut-off where its
accelerometers say it should."""

import csv
import importlib.util
import math

import numpy as np
import pytest

import rocketsim


class Forward:
    """Forwards every call to the built-in, and keeps what it saw."""

    def __init__(self, vehicle):
        self.builtin = rocketsim.BuiltinFlightSoftware(vehicle)
        self.cycles = []

    def start(self, t_s, alignment):
        self.alignment = alignment
        return self.builtin.start(t_s, alignment)

    def cycle(self, t_s, received):
        self.cycles.append((t_s, received))
        return self.builtin.cycle(t_s, received)


def same_flight(a, b):
    assert a.outcome == b.outcome and a.events == b.events
    for name, x in a.columns.items():
        assert np.array_equal(x, b.columns[name], equal_nan=True), name
    for table in ("bus_log", "gimbals"):
        x, y = getattr(a, table), getattr(b, table)
        assert x.keys() == y.keys()
        for k in x:
            p, q = np.asarray(x[k], dtype=object), np.asarray(y[k], dtype=object)
            assert p.shape == q.shape and all(
                u == w or (u != u and w != w) for u, w in zip(p.ravel(), q.ravel())
            ), (table, k)


@pytest.mark.parametrize("faults", [None, ["imu1:no-response@40"]])
def test_a_python_object_forwarding_to_the_builtin_flies_its_flight_to_the_bit(faults):
    v = rocketsim.Vehicle.default()
    direct = rocketsim.simulate(v, faults=faults)
    fwd = Forward(v)
    through = rocketsim.simulate(v, faults=faults, flight_software=fwd)
    same_flight(direct, through)
    # It was handed every cycle of the 20 ms computer, from the first after the start.
    times = [t for t, _ in fwd.cycles]
    assert times[0] == pytest.approx(-0.98, abs=1e-12)
    assert np.allclose(np.diff(times), 0.02, atol=1e-9)
    # What it received: the IMUs' messages by their ICD names and fields, in m/s and rad.
    t, rx = fwd.cycles[100]
    assert set(rx["imu1_increments"]) == {"dv_x", "dv_y", "dv_z", "dtheta_x", "dtheta_y", "dtheta_z"}
    # Decoded from the ICD's words: whole counts of 1e-4 m/s and 1e-7 rad.
    for field, x in rx["imu1_increments"].items():
        lsb = 1e-4 if field.startswith("dv") else 1e-7
        assert abs(x / lsb - round(x / lsb)) < 1e-6, (field, x)
    # The ground's alignment: each IMU at its mounting point on the pad (height 9 m apart).
    a = fwd.alignment
    assert set(a) == {"imu_stage1", "imu_stage2"}
    assert math.dist(a["imu_stage1"]["position_m"], a["imu_stage2"]["position_m"]) > 1.0
    assert math.isclose(sum(x * x for x in a["imu_stage1"]["quaternion"]), 1.0, rel_tol=1e-12)


def test_the_sequence_reaches_it_with_each_events_time():
    v = rocketsim.Vehicle.default()
    fwd = Forward(v)
    f = rocketsim.simulate(v, flight_software=fwd)
    heard = {name: (t_cycle, at) for t_cycle, rx in fwd.cycles for name, at in rx.get("sequence", {}).items()}
    for t_event, name, _ in f.events[:-1]:
        t_cycle, at = heard[name]
        assert at == t_event and t_event <= t_cycle < t_event + 0.02 + 1e-9, name


def test_an_exception_in_cycle_stops_the_run_with_its_traceback_and_a_whole_record(tmp_path):
    class Broken(Forward):
        def cycle(self, t_s, received):
            if t_s >= 10.0:
                return self.fail_at(t_s)
            return super().cycle(t_s, received)

        def fail_at(self, t_s):
            raise ZeroDivisionError(f"no thrust table at {t_s:.2f} s")

    v = rocketsim.Vehicle.default()
    f = rocketsim.simulate(v, flight_software=Broken(v))
    assert f.stopped_by == "flight_software_error"
    assert "ZeroDivisionError: no thrust table at 10.00 s" in f.outcome
    assert "in fail_at" in f.outcome and "Traceback (most recent call last)" in f.outcome
    assert f.time[-1] == pytest.approx(10.0, abs=1e-9)
    f.write(str(tmp_path), v)
    with open(tmp_path / "events.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert rows[-1]["name"] == "flight_software_error" and "fail_at" in rows[-1]["cause"]
    with open(tmp_path / "trajectory.csv", newline="") as fh:
        assert sum(1 for _ in csv.reader(fh)) > 100
    # Stepped, the same stop raises FlightStopped, and again after.
    sim = rocketsim.Simulation(v, flight_software=Broken(v))
    with pytest.raises(rocketsim.FlightStopped, match="flight_software_error"):
        sim.run_until(20.0)
    with pytest.raises(rocketsim.FlightStopped, match="ZeroDivisionError"):
        sim.step()


@pytest.mark.parametrize(
    "reply, says",
    [
        ({"servo2_command": {}}, "no message `servo2_command` to send; the messages are servo2_commands"),
        ({"imu1_increments": {}}, "a message the flight software receives"),
        ({"rcs_command": {"x_n_m": 0.0, "y_n_m": 0.0}}, "lacks field `z_n_m`"),
        ({"rcs_command": {"x_n_m": 0.0, "y_n_m": 0.0, "z": 1.0}}, "has no field `z`"),
        ({"rcs_command": {"x_n_m": "0", "y_n_m": 0.0, "z_n_m": 0.0}}, "must be a number"),
        ({"rcs_command": {"x_n_m": math.inf, "y_n_m": 0.0, "z_n_m": 0.0}}, "finite"),
        ([], "must return a dict of messages"),
        ({"sequence_command": {"stage3_ignition": 1.0}}, "no field `stage3_ignition`"),
        ({"telemetry": {"navigation": {"imu": "imu9"}}}, "no IMU `imu9` (the IMUs are imu_stage1, imu_stage2)"),
        ({"telemetry": {"navigation": {"imu": "imu_stage1"}}}, "lacks `position_m`"),
    ],
)
def test_a_message_it_cannot_send_stops_the_run_saying_what_would_be_valid(reply, says):
    class Bad:
        def cycle(self, t_s, received):
            return reply

    f = rocketsim.simulate(flight_software=Bad(), until=1.0)
    assert f.stopped_by == "flight_software_error"
    assert says in f.outcome, f.outcome


def test_it_cannot_reach_into_the_simulation_it_flies():
    box = {}

    class Peek:
        def cycle(self, t_s, received):
            box["sim"].state  # the truth is not its to see
            return {}

    sim = rocketsim.Simulation(flight_software=Peek(), until=1.0)
    box["sim"] = sim
    with pytest.raises(rocketsim.FlightStopped, match="cannot be used from inside its flight software"):
        sim.step(10)


def test_a_flight_software_is_refused_where_nothing_would_fly_it():
    with pytest.raises(rocketsim.InputError, match="rigid-body or multibody"):
        rocketsim.simulate(fidelity="point-mass", flight_software=Forward(rocketsim.Vehicle.default()))
    with pytest.raises(TypeError, match="cycle"):
        rocketsim.simulate(flight_software=object())


def test_the_example_flies_its_own_law_to_a_stage2_cutoff_where_its_accelerometers_say(repo):
    spec = importlib.util.spec_from_file_location("own", repo / "python/examples/own_flight_software.py")
    own = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(own)
    law = own.OwnFlightSoftware()
    f = rocketsim.simulate(flight_software=law)
    assert f.outcome == "completed" and f.stopped_by == "stage2_cutoff", f.outcome
    names = [e[1] for e in f.events]
    assert names == ["stage1_ignition", "liftoff", "stage1_cutoff", "stage1_separation",
                     "stage2_ignition", "stage2_tvc_authority", "stage2_cutoff"]
    t_cut = f.events[-1][0]
    # Time-tagged inside its cycle: not on the 20 ms grid.
    assert abs(t_cut / 0.02 - round(t_cut / 0.02)) > 1e-6
    # Its law: cut off when stage 2's accelerometers have gained CUTOFF_DV since the cycle
    # that heard stage2_tvc_authority (66.0 s; it adds that cycle's Δv, from 65.98 s). The
    # truth's specific force is thrust over mass (the drag at 80+ km is below 1e-4 of it):
    # its integral over those times, by the trapezoid on the 0.1 s record (error below
    # 0.1 m/s on a smooth thrust), is CUTOFF_DV within the law's own errors: its Δv words are
    # rounded to 1e-4 m/s (2800 cycles: < 0.3 m/s), and the gimbals' cosine is 1 − 1e-4.
    t = f.time
    m = (t >= 65.98 - 1e-9) & (t <= t_cut + 1e-9) & (np.asarray(f.columns["mass_kg"]) > 0)
    specific = np.asarray(f.columns["thrust_n"])[m] / np.asarray(f.columns["mass_kg"])[m]
    gained = np.trapezoid(specific, t[m])
    assert gained == pytest.approx(own.CUTOFF_DV, abs=2.0), gained
    # And it reached what a stage-2 cut-off of this vehicle is: near the built-in's.
    builtin = rocketsim.simulate().cutoff()
    c = f.cutoff()
    assert abs(c["time_s"] - builtin["time_s"]) < 1.0
    assert abs(c["alt_m"] - builtin["alt_m"]) < 2000.0


def test_the_readmes_example_runs(repo):
    text = (repo / "README.md").read_text()
    start = text.index("```python\nimport rocketsim\nclass Hold")
    block = text[start + len("```python\n"): text.index("```", start + 10)]
    scope = {}
    exec(compile(block, "README.md", "exec"), scope)
    flight = scope["flight"]
    # Held at zero, the stage-2 commands cross the bus as zero words.
    assert flight.outcome == "completed" and flight.time[-1] == pytest.approx(5.0)
    words = [w for w, c in zip(flight.bus_log["data_words"], flight.bus_log["command_word"]) if c == 0x1848]
    assert words and all(w == [0] * 8 for w in words)
    assert isinstance(scope["builtin"], rocketsim.BuiltinFlightSoftware)

"""simulate() and Flight: the paper's Table 2, events, arrays, interpolation and writers."""

import csv
import json
import threading

import numpy as np
import pytest

import rocketsim


def paper_std(repo):
    with open(repo / "data/paper/paper_table2.csv") as f:
        return [r for r in csv.DictReader(f) if r["source"] == "paper Std"]


def test_paper_table_2(repo, paper_flight):
    rows = paper_std(repo)
    assert [float(r["time_s"]) for r in rows] == [30.0, 60.0, 90.0, 120.0]
    for r in rows:
        s = paper_flight.at(float(r["time_s"]))
        for k in ("x_m", "y_m", "vx_m_s", "vy_m_s"):
            assert s[k] == pytest.approx(float(r[k]), rel=5e-4), (r["time_s"], k)
        assert s["z_m"] == pytest.approx(float(r["z_m"]), rel=5e-2)
        assert s["vz_m_s"] == pytest.approx(float(r["vz_m_s"]), rel=1e-1)


def test_stage1_cuts_off_on_its_level_sensor_at_62_73_s(paper_flight):
    events = {name: (t, cause) for t, name, cause in paper_flight.events}
    t, cause = events["stage1_cutoff"]
    assert t == pytest.approx(62.73, abs=0.01)
    assert "level" in cause
    assert [e[1] for e in paper_flight.events][-1] == "stage2_cutoff"
    assert paper_flight.outcome == "completed"


def test_arrays_agree_with_each_other(paper_flight):
    f = paper_flight
    n = len(f)
    assert f.time.shape == (n,) and f.position.shape == (n, 3) and f.velocity.shape == (n, 3)
    assert f.attitude.shape == (n, 3) and f.geodetic.shape == (n, 3) and f.rates.shape == (n, 3)
    assert np.all(np.diff(f.time) >= 0)
    cols = f.columns
    assert list(cols) == rocketsim.column_names()
    np.testing.assert_array_equal(cols["x_m"], f.position[:, 0])
    np.testing.assert_array_equal(cols["mass_kg"], f.mass)
    # Mass only falls; the velocity is the derivative of the position (trapezoid, dt 0.1 s).
    assert np.all(np.diff(f.mass) <= 1e-9)
    keep = np.diff(f.time) > 0.05
    dv = (f.velocity[1:] + f.velocity[:-1]) / 2 * np.diff(f.time)[:, None]
    dr = np.diff(f.position, axis=0)
    np.testing.assert_allclose(dr[keep], dv[keep], rtol=0, atol=0.02)


def test_at_interpolates_and_refuses_outside(paper_flight):
    f = paper_flight
    a, b = f.at(30.0), f.at(30.1)
    mid = f.at(30.05)
    assert mid["x_m"] == pytest.approx((a["x_m"] + b["x_m"]) / 2, rel=1e-9)
    with pytest.raises(ValueError, match="outside"):
        f.at(1e6)


def test_json_and_csv_carry_the_same_flight(paper_flight, tmp_path):
    doc = json.loads(paper_flight.to_json([30.0, 60.0]))
    assert doc["fidelity"] == "point-mass" and doc["vehicle"] == paper_flight.vehicle
    p = doc["points"][0]
    assert p["time_s"] == 30.0
    assert p["position_m"][0] == pytest.approx(paper_flight.at(30.0)["x_m"], rel=1e-15)
    q = np.array(p["quaternion_l_to_b"])
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
    paper_flight.write_csv(tmp_path / "out")
    data = np.genfromtxt(tmp_path / "out/trajectory.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    np.testing.assert_array_equal(data["x_m"], paper_flight.position[:, 0])
    with open(tmp_path / "out/events.csv") as fh:
        names = [r["name"] for r in csv.DictReader(fh)]
    assert names == [e[1] for e in paper_flight.events]


def test_the_default_is_the_closed_loop_rigid_body(rigid_flight):
    f = rigid_flight
    assert f.fidelity == "rigid-body" and f.outcome == "completed"
    cols = f.columns
    after = f.time > 12.0
    # The flight computer holds the program within a degree after the pitch-over.
    for k in ("pitch_error_deg", "yaw_error_deg", "roll_error_deg"):
        assert np.max(np.abs(cols[k][after])) < 1.0, k
    # The attitude columns are the program plus the error the computer navigated (its
    # navigation is good to well under a millidegree here).
    np.testing.assert_allclose(cols["pitch_deg"][after] - cols["pitch_program_deg"][after], cols["pitch_error_deg"][after], atol=0.05)
    cut = dict((name, t) for t, name, _ in f.events)["stage2_cutoff"]
    assert cut == pytest.approx(120.043, abs=0.02)


def test_same_seed_same_flight():
    a = rocketsim.simulate(until=20.0, seed=3).position
    b = rocketsim.simulate(until=20.0, seed=3).position
    np.testing.assert_array_equal(a, b)


def test_the_gil_is_released_while_a_flight_runs():
    # If the flight held the GIL, this thread could not count while it runs.
    done = threading.Event()
    count = 0

    def fly():
        rocketsim.simulate(fidelity="multibody", until=60.0)
        done.set()

    t = threading.Thread(target=fly)
    t.start()
    while not done.is_set():
        count += 1
    t.join()
    assert count > 1000, count


def test_unknown_or_unbuilt_fidelity_is_refused():
    with pytest.raises(rocketsim.InputError, match="one of"):
        rocketsim.simulate(fidelity="6dof")
    built = dict(rocketsim.fidelities())
    assert built["point-mass"]
    for name, ok in built.items():
        if not ok:
            with pytest.raises(rocketsim.InputError, match=name):
                rocketsim.simulate(fidelity=name)


def test_bad_arguments_are_refused():
    with pytest.raises(rocketsim.InputError, match="seed"):
        rocketsim.simulate(seed=-1)
    with pytest.raises(TypeError, match="Vehicle"):
        rocketsim.simulate(vehicle="paper")
    with pytest.raises(rocketsim.InputError, match="dt"):
        rocketsim.simulate(dt=-0.01)


def test_gimbals_loads_and_impacts_of_the_multibody():
    f = rocketsim.simulate(fidelity="multibody")
    g = f.gimbals
    n = len(g["time_s"])
    assert g["booster_1"].shape == (n, 4)
    # The servos keep every booster engine within its 5° gimbal limit.
    assert np.nanmax(np.abs(g["booster_1"][:, 1::2])) <= 5.0 + 1e-9
    loads = f.loads
    t = loads["time_s"]
    upper = loads["core_stage2"]
    # Compression on the interface in stage 1, nothing once it has let go.
    assert np.all(upper[(t > 1.0) & (t < 62.0), 0] < 0.0)
    assert np.all(np.isnan(upper[t > 64.2, 0]))
    assert f.diagnostics["max_joint_drift_m"] < 1e-3
    assert sorted(i["body"] for i in f.impacts) == ["booster_1", "booster_2", "booster_3", "booster_4", "core"]
    assert set(f.bodies) == {"vehicle", "booster_1", "booster_2", "booster_3", "booster_4", "core"}
    core = f.bodies["core"]
    # The spent core's record ends where it landed.
    assert core.geodetic[-1, 2] < 50.0


def test_summary_is_the_extremes_of_the_record(rigid_flight):
    f = rigid_flight
    s = f.summary()
    c = f.columns
    proper = np.arange(len(f))  # the Flight's arrays are the vehicle proper's
    q = c["dynamic_pressure_pa"][proper]
    i = int(np.argmax(q))
    assert s["max_dynamic_pressure_pa"] == {"value": q[i], "time_s": f.time[i]}
    assert s["max_mach"]["value"] == np.max(c["mach"])
    assert s["max_axial_load_g"]["value"] == np.max(c["axial_load_factor"])
    assert s["apogee_m"] is None  # the paper's run ends at cut-off, climbing
    assert s["max_altitude_m"]["value"] == np.max(c["alt_m"])
    assert s["outcome"] == f.outcome == "completed"
    assert s["stopped_by"] == f.stopped_by == "stage2_cutoff"
    assert s["impacts"] == f.impacts
    assert json.loads(f.to_json())["summary"]["max_mach"]["value"] == s["max_mach"]["value"]


def test_a_flight_pickles_deep_copies_and_crosses_a_process_pool(rigid_flight):
    import concurrent.futures
    import copy
    import pickle

    f = rigid_flight
    g = pickle.loads(pickle.dumps(f))
    assert g.to_json() == f.to_json() and len(g) == len(f)
    np.testing.assert_array_equal(g.position, f.position)
    # NaN where not applicable survives (compared as bits).
    assert np.array_equal(g.columns["heading_deg"], f.columns["heading_deg"], equal_nan=True)
    h = copy.deepcopy(f)
    assert h.to_json() == f.to_json() and copy.copy(f).events == f.events
    # A body's view pickles as that body's.
    mb = rocketsim.simulate(fidelity="multibody", until=70.0)
    name, booster = list(mb.bodies.items())[1]
    b = pickle.loads(pickle.dumps(booster))
    assert len(b) == len(booster) > 0
    np.testing.assert_array_equal(b.position, booster.position)
    # The ProcessPoolExecutor pattern the issue asked for: simulate runs in a worker and its
    # Flight comes back whole.
    with concurrent.futures.ProcessPoolExecutor(max_workers=1) as pool:
        remote = pool.submit(rocketsim.simulate, fidelity="point-mass", until=30.0).result()
    local = rocketsim.simulate(fidelity="point-mass", until=30.0)
    assert remote.to_json() == local.to_json()
    with pytest.raises(ValueError, match="not a rocketsim flight record"):
        rocketsim.campaign._flight_from_state(b"junk", 0)


def test_at_takes_an_array_of_times(paper_flight):
    f = paper_flight
    t = np.array([30.0, 60.05, 90.0])
    cols = f.at(t)
    assert cols["x_m"].shape == (3,)
    for k, ti in enumerate(t):
        one = f.at(float(ti))
        assert cols["x_m"][k] == one["x_m"] and cols["mass_kg"][k] == one["mass_kg"]
    assert f.at([30.0])["alt_m"][0] == f.at(30.0)["alt_m"]
    with pytest.raises(ValueError, match="outside the record"):
        f.at([30.0, 1e6])
    with pytest.raises(TypeError, match="sequence or array"):
        f.at("thirty")


def test_per_body_views_are_per_body_and_a_missing_file_is_file_not_found(tmp_path, repo):
    mb = rocketsim.simulate(fidelity="multibody", until=70.0)
    core = mb.bodies["core"]
    assert core.gimbals == {} and core.loads == {} and core.cutoff() is None
    assert len(mb.gimbals["time_s"]) > 0 and len(mb.loads["time_s"]) > 0
    # The point mass does not fly the spent stages: they are not listed.
    assert list(rocketsim.simulate(fidelity="point-mass", until=70.0).bodies) == ["vehicle"]
    with pytest.raises(FileNotFoundError) as e:
        rocketsim.Vehicle.load(str(tmp_path / "nowhere.toml"))
    assert isinstance(e.value, rocketsim.InputError) and "file not found" in str(e.value)
    # A table the file names that is not there: the same, naming the key that named it.
    import shutil

    d = tmp_path / "paper"
    shutil.copytree(repo / "data/paper", d)
    (d / "aero_upper.csv").unlink()
    with pytest.raises(FileNotFoundError) as e:
        rocketsim.Vehicle.load(str(d / "vehicle.toml"))
    assert isinstance(e.value, rocketsim.InputError) and "aero_upper.csv" in str(e.value)


def test_columns_are_built_once_and_read_only(paper_flight):
    c = paper_flight.columns
    assert paper_flight.columns is c  # the same dict: built on first use
    with pytest.raises(ValueError):
        c["x_m"][0] = 1.0
    np.testing.assert_array_equal(c["x_m"], paper_flight.position[:, 0])


def test_a_spent_stage_that_keeps_its_boosters_has_their_joint_loads(repo):
    # Stage 1 separates from stage 2 with its boosters still on: the spent core carries the
    # four booster joints from 64.1 s on, and the vehicle proper no longer does.
    text = (repo / "data/paper/vehicle.toml").read_text()
    old = 'separate = ["core_booster_1", "core_booster_2", "core_booster_3", "core_booster_4", "core_stage2"]'
    assert old in text
    v = rocketsim.Vehicle.from_toml(
        text.replace(old, 'separate = ["core_stage2"]'), base_dir=str(repo / "data/paper")
    )
    mb = rocketsim.simulate(v, fidelity="multibody", until=68.0)
    boosters = [f"core_booster_{k}" for k in range(1, 5)]
    core = mb.bodies["core"].loads
    assert sorted(k for k in core if k != "time_s") == boosters
    t = core["time_s"]
    assert t[0] == pytest.approx(64.1) and t[-1] == pytest.approx(68.0)
    proper = mb.loads
    tp = proper["time_s"]
    for name in boosters:
        # The same joint, the same numbers, in whichever view holds it at the time; the vehicle
        # proper's column is NaN once the joint is the core's.
        assert np.all(np.isfinite(core[name][t > 64.1]))
        after = tp > 64.1
        assert np.all(np.isnan(proper[name][after]))
        assert np.all(np.isfinite(proper[name][(tp > 0.0) & (tp < 64.1)]))
        # Burnt out and coasting, the spent stack's booster joints carry almost none of the
        # thrust-borne axial load they held before (only the drag differs between the bodies:
        # 533 N against 986 kN, measured).
        before = np.max(np.abs(proper[name][(tp > 50.0) & (tp < 64.0), 0]))
        coasting = np.max(np.abs(core[name][t > 65.0, 0]))
        assert coasting < 0.01 * before, (name, coasting, before)
    # The stage-2 joints are the vehicle proper's only.
    assert "stage2_payload" in proper and "stage2_payload" not in core

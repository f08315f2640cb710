"""Vehicle loading, overrides and the errors they raise."""

import numpy as np
import pytest

import rocketsim


def test_default_is_the_paper_vehicle():
    v = rocketsim.Vehicle.default()
    assert v.name == "paper-two-stage-four-boosters"
    assert len(v.segments) == 7
    assert "7 (" in v.summary()


def test_overrides_change_the_flight_and_leave_the_original_alone():
    v = rocketsim.Vehicle.default()
    # More thrust at the same Isp burns the core faster (a weaker engine would outlast its
    # thrust table, which validation refuses).
    strong = v.with_overrides({"engines.core_1.thrust_scale": 1.02, "engines.core_2.thrust_scale": 1.02})
    a = rocketsim.simulate(v, fidelity="point-mass", until=30.0)
    b = rocketsim.simulate(strong, fidelity="point-mass", until=30.0)
    assert b.at(30.0)["y_m"] > a.at(30.0)["y_m"]
    assert rocketsim.simulate(v, fidelity="point-mass", until=30.0).at(30.0)["y_m"] == a.at(30.0)["y_m"]


def test_unknown_override_key_names_the_key():
    v = rocketsim.Vehicle.default()
    with pytest.raises(rocketsim.InputError, match="engines.core_9"):
        v.with_overrides({"engines.core_9.thrust_scale": 1.0})
    # (Since the core's campaign commit a 2 % thrust dispersion is a valid vehicle; 20 % less
    # thrust burns the tank past the end of the table.)
    with pytest.raises(rocketsim.InputError, match="thrust table ends"):
        v.with_overrides({"engines.core_1.thrust_scale": 0.8})
    # A bad value from an override is said to come from it, not only from the file's line.
    with pytest.raises(rocketsim.InputError, match="override `engines.core_1.thrust_scale`"):
        v.with_overrides({"engines.core_1.thrust_scale": float("nan")})
    with pytest.raises(TypeError, match="thrust_scale"):
        v.with_overrides({"engines.core_1.thrust_scale": object()})


def test_bad_vehicle_file_names_file_line_and_key(tmp_path):
    bad = tmp_path / "v.toml"
    bad.write_text(
        '[vehicle]\nname = "x"\n\n[initial]\nkind = "free"\nlatitude_deg = 0.0\nlongitude_deg = 0.0\n\n'
        "[segments.body]\ndry_mass_kg = -10.0\ndry_cg_m = [0.0, 0.0, 0.0]\n"
        "dry_inertia_kg_m2 = { xx = 1.0, yy = 1.0, zz = 1.0 }\n"
    )
    with pytest.raises(rocketsim.InputError) as e:
        rocketsim.Vehicle.load(bad)
    msg = str(e.value)
    assert "v.toml:10" in msg and "segments.body.dry_mass_kg" in msg
    assert isinstance(e.value, ValueError)


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(rocketsim.InputError, match="nope.toml"):
        rocketsim.Vehicle.load(tmp_path / "nope.toml")


def test_a_vehicle_pickles_as_its_source_and_overrides(repo):
    import pickle

    v = rocketsim.Vehicle.default()
    assert v.source_path is None and v.overrides == []
    w = pickle.loads(pickle.dumps(v))
    assert w.name == v.name and w.source_path is None and w.overrides == []
    # Overrides as (key, value) pairs are applied in order, after those the vehicle has.
    u = v.with_overrides({"engines.core_1.thrust_scale": 1.01}).with_overrides(
        [("engines.core_2.thrust_scale", 0.99), ("engines.core_1.thrust_scale", 1.02)]
    )
    assert u.overrides == [
        ("engines.core_1.thrust_scale", 1.01),
        ("engines.core_2.thrust_scale", 0.99),
        ("engines.core_1.thrust_scale", 1.02),
    ]
    p = pickle.loads(pickle.dumps(u))
    assert p.overrides == u.overrides
    a = rocketsim.simulate(u, fidelity="point-mass", until=20.0)
    b = rocketsim.simulate(p, fidelity="point-mass", until=20.0)
    # Bit-identical (NaN where a point mass has no computer, as in both).
    assert repr(a.at(20.0)) == repr(b.at(20.0))
    with pytest.raises(TypeError, match="pairs"):
        v.with_overrides(3)
    # A file's path is kept absolute, so another working directory loads it again.
    f = rocketsim.Vehicle.load(repo / "data" / "paper" / "vehicle.toml")
    assert f.source_path == str(repo / "data" / "paper" / "vehicle.toml")


def test_warnings_say_what_validate_says():
    v = rocketsim.Vehicle.default()
    assert any("statically unstable" in w for w in v.warnings())
    margins = v.static_margins()
    assert margins and all(m < 0.0 for _, m in margins)
    # Faults where no computer flies are a RuntimeWarning, and the flight still flies.
    with pytest.warns(RuntimeWarning, match="no flight computer"):
        f = rocketsim.simulate(fidelity="point-mass", until=1.0, faults=["imu1:no-response@0.5"])
    assert f.outcome == "completed"


def test_keys_get_and_to_toml_name_every_declared_value(tmp_path, repo):
    import shutil

    v = rocketsim.Vehicle.default()
    keys = v.keys()
    assert keys["segments.payload.dry_mass_kg"][1] == "kg"
    assert v.get("sequence.stage2_ignition.at_s") == (65.0, "s")
    heavier = v.with_overrides({"segments.payload.dry_mass_kg": 2000.0})
    assert heavier.get("segments.payload.dry_mass_kg") == (2000.0, "kg")
    with pytest.raises(rocketsim.InputError, match="dry_mass_kg"):
        v.get("segments.payload.dry_mas_kg")
    # Every key listed is a valid override to its own value.
    k, (value, _) = next(iter(keys.items()))
    assert v.with_overrides({k: value}).get(k)[0] == value
    # Written beside the tables, the declaration is the same vehicle.
    d = tmp_path / "copy"
    shutil.copytree(repo / "data/paper", d)
    (d / "vehicle.toml").write_text(heavier.to_toml())
    w = rocketsim.Vehicle.load(str(d / "vehicle.toml"))
    a = rocketsim.simulate(heavier, fidelity="point-mass", until=30.0)
    b = rocketsim.simulate(w, fidelity="point-mass", until=30.0)
    assert a.to_json() == b.to_json()


def test_from_toml_reads_text_and_its_tables_from_base_dir(tmp_path, repo, monkeypatch):
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    paper = repo / "data" / "paper"
    text = (paper / "vehicle.toml").read_text()
    v = rocketsim.Vehicle.from_toml(text, base_dir=str(paper))
    assert v.source_path is None
    a = rocketsim.simulate(v, fidelity="point-mass", until=20.0)
    b = rocketsim.simulate(rocketsim.Vehicle.default(), fidelity="point-mass", until=20.0)
    assert repr(a.at(20.0)) == repr(b.at(20.0))
    # base_dir defaults to the current directory, taken at the call: later moves do not matter.
    monkeypatch.chdir(paper)
    w = rocketsim.Vehicle.from_toml(text).with_overrides({"engines.core_1.thrust_scale": 1.01})
    monkeypatch.chdir(tmp_path)
    u = pickle.loads(pickle.dumps(w))
    assert u.overrides == w.overrides and u.get("engines.core_1.thrust_scale")[0] == 1.01
    # A campaign over processes rebuilds it from its text in every worker.
    campaign = (paper / "campaign.toml").read_text()
    with ProcessPoolExecutor(max_workers=2) as ex:
        spread = rocketsim.montecarlo(
            w, campaign=campaign, runs=2, fidelity="point-mass", executor=ex
        )
    here = rocketsim.montecarlo(w, campaign=campaign, runs=2, fidelity="point-mass")
    np.testing.assert_array_equal(spread["cutoff_x_m"], here["cutoff_x_m"])
    assert np.all(np.isfinite(here["cutoff_x_m"]))
    # Errors name the text `<string>` and its line; tables are looked for in base_dir.
    bad = text.replace("dt_s = ", "dt_s = -", 1)
    line = next(i for i, l in enumerate(bad.splitlines(), 1) if "dt_s = -" in l)
    with pytest.raises(rocketsim.InputError, match=f"<string>:{line}"):
        rocketsim.Vehicle.from_toml(bad, base_dir=str(paper))
    with pytest.raises(FileNotFoundError, match="thrust_stage1.csv"):
        rocketsim.Vehicle.from_toml(text, base_dir=str(tmp_path))


def test_a_launch_rail_is_left_as_an_event_with_its_speed(repo):
    text = (repo / "data" / "paper" / "vehicle.toml").read_text()
    railed = text.replace("[simulation]", "[initial.rail]\nlength_m = 20.0\n\n[simulation]", 1)
    v = rocketsim.Vehicle.from_toml(railed, base_dir=str(repo / "data" / "paper"))
    assert v.get("initial.rail.length_m") == (20.0, "m")
    f = rocketsim.simulate(v, fidelity="rigid-body", until=5.0)
    t_exit = next(t for t, name, _ in f.events if name == "rail_exit")
    s = f.summary()["rail_exit_speed_m_s"]
    assert s["time_s"] == t_exit
    # Off the rail 20 m above the pad: the state after the event is that high and that fast.
    after = f.at(t_exit)
    assert abs(after["alt_m"] - f.at(-1.0)["alt_m"] - 20.0) < 1e-6
    assert s["value"] == pytest.approx(
        np.hypot(np.hypot(after["v_north_m_s"], after["v_east_m_s"]), after["v_down_m_s"]), rel=1e-12
    )
    with pytest.raises(rocketsim.InputError, match="initial.rail.elevation_deg"):
        v.with_overrides({"initial.rail.elevation_deg": 120.0})

"""Vehicle loading, overrides and the errors they raise."""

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
    with pytest.raises(rocketsim.InputError, match="thrust table ends"):
        v.with_overrides({"engines.core_1.thrust_scale": 0.98})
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

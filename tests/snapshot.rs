//! A vehicle written as a snapshot and read back (`Vehicle::to_snapshot`,
//! `Vehicle::from_snapshot`) is the vehicle it was: the same bytes again, the same flight to
//! the bit, and the same vehicle when overridden afterwards, for vehicles read from a
//! directory, from text, from the embedded files, and overridden.

mod common;

use rocketsim::{Fidelity, Override, Source, Vehicle};

fn read_back(v: &Vehicle) -> Vehicle {
    let bytes = v.to_snapshot();
    let w = Vehicle::from_snapshot(&bytes).unwrap_or_else(|e| panic!("{}: {e}", v.name));
    assert!(w.to_snapshot() == bytes, "{}: the bytes differ", v.name);
    w
}

fn same_flight(a: &Vehicle, b: &Vehicle, fidelity: Fidelity, until_s: f64) {
    let opts = rocketsim::RunOptions {
        fidelity,
        until_s: Some(until_s),
        ..rocketsim::RunOptions::default()
    };
    let fa = rocketsim::simulate(a, &opts).unwrap();
    let fb = rocketsim::simulate(b, &opts).unwrap();
    assert!(fa.samples.len() > 10, "{}", a.name);
    assert!(fa.to_bytes() == fb.to_bytes(), "{} at {fidelity:?}", a.name);
}

fn overrides(sets: &[&str]) -> Vec<Override> {
    sets.iter().map(|s| Override::parse(s).unwrap()).collect()
}

#[test]
fn small_vehicles_read_back_fly_as_written() {
    let rocket = common::load(&common::free_space_rocket(Some(0.5), ""));
    let ball = Vehicle::from_toml(&common::ballistic(""), ".").unwrap();
    assert!(matches!(ball.source, Source::Text { .. }));
    for v in [rocket, ball] {
        let w = read_back(&v);
        same_flight(&v, &w, Fidelity::PointMass, 15.0);
        same_flight(&v, &w, Fidelity::RigidBody, 15.0);
    }
}

#[test]
fn the_paper_vehicle_from_its_directory_reads_back_and_overrides_as_built() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper/vehicle.toml");
    let v = Vehicle::load(&dir).unwrap();
    let w = read_back(&v);
    same_flight(&v, &w, Fidelity::RigidBody, 10.0);
    // The files are not in the bytes: the vehicle read back reads them again to override.
    let sets = overrides(&["engines.core_1.thrust_scale=1.01", "initial.azimuth_deg=54"]);
    let (a, b) = (
        v.with_overrides(&sets).unwrap(),
        w.with_overrides(&sets).unwrap(),
    );
    assert!(a.to_snapshot() == b.to_snapshot());
    assert!(a.to_snapshot() != v.to_snapshot());
    // An overridden vehicle keeps its overrides through the bytes.
    let c = read_back(&a);
    assert_eq!(c.overrides, a.overrides);
    same_flight(&a, &c, Fidelity::PointMass, 30.0);
    // Every kind of value an override holds (a float, an integer, a boolean, a string)
    // comes back as it was.
    let kinds = overrides(&[
        "initial.altitude_m=-0.0",
        "initial.epoch=\"2008-06-01 12:00:01\"",
        "initial.hold_down=true",
        "simulation.end_s=130",
    ]);
    let d = read_back(&v.with_overrides(&kinds).unwrap());
    assert_eq!(d.overrides, kinds);
    assert_eq!(d.overrides[3].value.as_integer(), Some(130));
    let zero = d.overrides[0].value.as_float().unwrap();
    assert!(zero == 0.0 && zero.is_sign_negative());
}

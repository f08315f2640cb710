//! A Flight's binary form (what a pickled Python Flight holds) gives back the same record.

mod common;

use rocketsim::model::network::parse_fault;
use rocketsim::{Fidelity, Flight, RunOptions, Vehicle, simulate};

#[test]
fn a_flight_read_back_from_its_bytes_is_the_same_record() {
    // The multibody with a bus fault: per-body samples (NaN where not applicable), loads of
    // the joints, gimbals, failed transfers and the diagnostics all go through.
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        fidelity: Fidelity::Multibody,
        until_s: Some(70.0),
        faults: vec![parse_fault("imu1:parity@30").unwrap()],
        ..RunOptions::default()
    };
    let f = simulate(&v, &opts).unwrap();
    assert!(!f.loads.is_empty() && !f.bus.is_empty() && f.bodies.len() > 1);
    assert!(f.bus.iter().any(|b| b.outcome == "parity-error"));
    let bytes = f.to_bytes();
    let g = Flight::from_bytes(&bytes).unwrap();
    // Bit for bit: the same bytes again, the same files (NaN compares unequal, so PartialEq
    // cannot say it).
    assert_eq!(g.to_bytes(), bytes);
    assert_eq!(g.trajectory_csv(), f.trajectory_csv());
    assert_eq!(g.bus_csv(), f.bus_csv());
    assert_eq!(g.loads_csv(), f.loads_csv());
    assert_eq!(g.to_json(&[30.0, 60.0]), f.to_json(&[30.0, 60.0]));
    assert_eq!(g.summary().to_json(), f.summary().to_json());
}

#[test]
fn bytes_that_are_not_a_record_are_refused_with_a_message() {
    let e = Flight::from_bytes(b"not a flight").unwrap_err();
    assert!(e.contains("not a rocketsim flight record"), "{e}");
    let f = common::fly(&Vehicle::paper().unwrap(), None, &[]);
    let bytes = f.to_bytes();
    assert!(Flight::from_bytes(&bytes[..bytes.len() / 2]).is_err());
}

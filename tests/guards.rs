//! The guards of a flight: beyond its envelope (declared angle-of-attack and rate limits) or
//! below the ground, the run stops with an error event that names the time, the body and the
//! quantity, and everything recorded up to then is kept.

mod common;

use common::{ballistic, fly_as, load};
use rocketsim::avionics::bus::network::parse_fault;
use rocketsim::record::Outcome;
use rocketsim::{Fidelity, Override, RunOptions, Vehicle, simulate};

#[test]
fn a_vehicle_that_comes_down_stops_at_the_ground() {
    let v = load(&ballistic("").replace("end_s = 20.0", "end_s = 30.0"));
    let f = fly_as(&v, Fidelity::PointMass, None, &[]);
    // Up at 100 m/s under 9.80665 m/s²: one metre below its start at
    // t = (100 + √(100² + 2g))/g = 20.4044 s; found at the first 0.1 s step after it.
    let g = 9.80665;
    let want = (100.0 + (100.0f64 * 100.0 + 2.0 * g).sqrt()) / g;
    let e = f.event("guard_ground").expect("stopped at the ground");
    assert!(
        e.time_s > want && e.time_s <= want + 0.1 + 1e-9,
        "{} vs {want}",
        e.time_s
    );
    assert!(
        e.cause.contains("vehicle") && e.cause.contains("altitude"),
        "{}",
        e.cause
    );
    assert!(matches!(f.outcome, Outcome::Stopped(_)));
    // The record runs to the guard's time.
    assert_eq!(f.samples.last().unwrap().time_s, e.time_s);
}

#[test]
fn an_angle_of_attack_beyond_the_limit_stops_the_flight() {
    // The paper's flight reaches 4.5° of incidence near 10 s (its pitch-over) with more than
    // 5 kPa of dynamic pressure: a 2° limit above 5 kPa stops it there.
    let v = Vehicle::paper()
        .unwrap()
        .with_overrides(&[
            Override::new("limits.max_alpha_deg", 2.0),
            Override::new("limits.alpha_above_q_pa", 5000.0),
        ])
        .unwrap();
    let f = fly_as(&v, Fidelity::RigidBody, None, &[]);
    let e = f.event("guard_alpha").expect("stopped");
    let s = f.samples.iter().rev().find(|s| s.body == 0).unwrap();
    assert_eq!(s.time_s, e.time_s);
    let alpha = s.alpha_rad.hypot(s.beta_rad).to_degrees();
    assert!(
        alpha > 2.0 && s.dynamic_pressure_pa > 5000.0,
        "{alpha}° at {} Pa",
        s.dynamic_pressure_pa
    );
    // The step before was still inside the envelope.
    let before = f
        .samples
        .iter()
        .rev()
        .filter(|s| s.body == 0)
        .nth(1)
        .unwrap();
    assert!(
        before.alpha_rad.hypot(before.beta_rad).to_degrees() <= 2.0
            || before.dynamic_pressure_pa <= 5000.0
    );
    assert!(
        e.cause.contains("angle of attack") && e.cause.contains("2.00°"),
        "{}",
        e.cause
    );
}

#[test]
fn a_vehicle_that_loses_its_steering_stops_at_its_rate_limit() {
    // The stage-2 servo controller silent from 80 s: the nozzles hold their last angles and
    // the vehicle turns away until its body rate passes the declared 10°/s.
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        fidelity: Fidelity::RigidBody,
        faults: vec![parse_fault("servo2:no-response@80").unwrap()],
        ..RunOptions::default()
    };
    let f = simulate(&v, &opts).unwrap();
    assert!(f.event("servo2_lost").is_some());
    let e = f.event("guard_rate").expect("stopped");
    assert!(e.time_s > 80.0);
    let s = f.samples.iter().rev().find(|s| s.body == 0).unwrap();
    assert_eq!(s.time_s, e.time_s);
    assert!(s.body_rates_rad_s.norm().to_degrees() > 10.0);
    assert!(matches!(&f.outcome, Outcome::Stopped(m) if m.contains("body rate")));
}

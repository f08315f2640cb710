//! The guards of a flight: beyond its envelope (declared angle-of-attack and rate limits) or
//! below the ground, the run stops with an error event that names the time, the body and the
//! quantity, and everything recorded up to then is kept.

mod common;

use common::{ballistic, fly_as, load};
use rocketsim::model::network::parse_fault;
use rocketsim::record::Outcome;
use rocketsim::{Fidelity, Override, RunOptions, Vehicle, simulate};

#[test]
fn a_vehicle_that_comes_down_impacts_the_ground_and_the_run_completes() {
    // Up at 100 m/s (and 100 m/s north) under g0 on a flat Earth without air: back on the
    // ground at t = 2·100/g0, 200·100/g0 m north, at √2·100 m/s. The crossing is located
    // inside its step at every granularity, and it is an impact, not an error.
    let v = load(&ballistic("").replace("end_s = 20.0", "end_s = 30.0"));
    let g = 9.80665;
    let t_want = 200.0 / g;
    for fidelity in [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ] {
        let f = fly_as(&v, fidelity, None, &[]);
        assert_eq!(f.outcome, Outcome::Completed, "{fidelity:?}");
        assert_eq!(f.stopped_by.as_deref(), Some("impact"));
        let e = f.event("impact").expect("an impact event");
        assert!(
            (e.time_s - t_want).abs() < 1e-6,
            "{fidelity:?}: {} vs {t_want}",
            e.time_s
        );
        assert!(f.event("guard_ground").is_none());
        let [i] = f.impacts.as_slice() else {
            panic!("{fidelity:?}: one impact, got {:?}", f.impacts)
        };
        assert_eq!(i.body, "vehicle");
        assert_eq!(i.time_s, e.time_s);
        assert!(
            (i.speed_m_s - 100.0 * 2f64.sqrt()).abs() < 1e-6,
            "{}",
            i.speed_m_s
        );
        // 2039.4 m north of the origin (flat Earth: metres over the WGS84 radius).
        let north = i.lat_deg.to_radians() * rocketsim::env::constants::WGS84_A_M;
        assert!((north - 100.0 * t_want).abs() < 1e-3, "{north}");
        // The record ends on the ground.
        let last = f.samples.iter().rev().find(|s| s.body == 0).unwrap();
        assert_eq!(last.time_s, e.time_s);
        assert!(last.alt_m.abs() < 1e-6, "{}", last.alt_m);
    }
}

#[test]
fn the_ground_is_the_declared_height_or_the_ellipsoid() {
    // Thrown from 500 m above the ellipsoid onto a ground declared there: back at 2·100/g0.
    let high = |ground: &str| {
        load(
            &ballistic("")
                .replace("end_s = 20.0", "end_s = 40.0")
                .replace(
                    "longitude_deg = 0.0\n",
                    &format!("longitude_deg = 0.0\naltitude_m = 500.0\n{ground}"),
                ),
        )
    };
    let g = 9.80665;
    let f = fly_as(
        &high("ground_altitude_m = 500.0\n"),
        Fidelity::PointMass,
        None,
        &[],
    );
    let e = f.event("impact").expect("an impact");
    assert!((e.time_s - 200.0 / g).abs() < 1e-6, "{}", e.time_s);
    // Without a declared ground a free state falls to the ellipsoid: 500 m further down,
    // t = (100 + √(100² + 2·g0·500))/g0.
    let want = (100.0 + (100.0f64 * 100.0 + 2.0 * g * 500.0).sqrt()) / g;
    let f = fly_as(&high(""), Fidelity::PointMass, None, &[]);
    let e = f.event("impact").expect("an impact");
    assert!((e.time_s - want).abs() < 1e-6, "{} vs {want}", e.time_s);
    // Declared below the start: a vehicle that starts under the ground is still an error
    // (it never came down through it).
    let v = load(&ballistic("").replace(
        "longitude_deg = 0.0\n",
        "longitude_deg = 0.0\nground_altitude_m = 50.0\n",
    ));
    let f = fly_as(&v, Fidelity::PointMass, None, &[]);
    assert!(f.event("guard_ground").is_some(), "{:?}", f.events);
    assert!(matches!(f.outcome, Outcome::Stopped(_)));
    // An event may not take the impact's name.
    let e = rocketsim::Vehicle::from_source(
        &rocketsim::Source::file(common::Scratch::new().write(
            "v.toml",
            &ballistic("[[sequence]]\nname = \"impact\"\nat_s = 1.0\n"),
        )),
        &[],
    )
    .unwrap_err();
    assert!(e.to_string().contains("reaches the ground"), "{e}");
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

#[test]
fn a_descent_at_mach_8_is_an_impact_located_inside_its_step_whose_reference_point_is_off_the_centre_of_mass()
 {
    // A two-part body falling nose first at 2722 m/s (Mach 8 in sea-level air) from 1000 m
    // over a flat Earth under g0, no air: its nose (below) goes at the start, and the vehicle
    // proper is its tail, whose centre of mass is 6 m above the reference point (the stack's
    // centre of mass at the start, where the record's `alt_m` is). Nothing turns it, so the
    // reference point reaches the ground when 1000 − 2722·t − g0·t²/2 = 0, at 0.367134 s.
    // Before the fix the impact watched the centre of mass, 6 m up: the ground guard found
    // the reference point below −1 m first and stopped the run with `guard_ground` (the
    // issue's "at −3.56 m, exit 3, even at --dt 0.001").
    let text = r#"
[vehicle]
name = "dart"
payload_segment = "tail"

[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "none"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = 1000.0
velocity_ned_m_s = [0.0, 0.0, 2722.0]
attitude_ned_deg = [0.0, -90.0, 0.0]

[simulation]
dt_s = 0.01
end_s = 2.0

[segments.tail]
dry_mass_kg = 100.0
dry_cg_m = [-6.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 10.0, yy = 100.0, zz = 100.0 }

[segments.nose]
parent = "tail"
dry_mass_kg = 100.0
dry_cg_m = [6.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 10.0, yy = 100.0, zz = 100.0 }

[joints.split]
between = ["tail", "nose"]

[[sequence]]
name = "split"
at_s = 0.0
separate = ["split"]
"#;
    let v = load(text);
    let g = 9.80665;
    let t_want = (-2722.0 + (2722.0f64 * 2722.0 + 2.0 * g * 1000.0).sqrt()) / g;
    for dt in [0.01, 0.001] {
        for fidelity in [
            Fidelity::PointMass,
            Fidelity::RigidBody,
            Fidelity::Multibody,
        ] {
            let f = fly_as(&v, fidelity, Some(dt), &[]);
            let at = format!("{fidelity:?} at dt {dt}");
            assert_eq!(
                f.stopped_by.as_deref(),
                Some("impact"),
                "{at}: {:?}",
                f.outcome
            );
            assert_eq!(f.outcome, Outcome::Completed, "{at}");
            let e = f.event("impact").unwrap();
            assert!(
                (e.time_s - t_want).abs() < 1e-6,
                "{at}: {} vs {t_want}",
                e.time_s
            );
            let last = f.samples.iter().rev().find(|s| s.body == 0).unwrap();
            assert!(last.alt_m.abs() < 1e-3, "{at}: {}", last.alt_m);
            // (At the multibody the nose lands too, first: its own impact.)
            let mine = f.impacts.iter().find(|i| i.body == "vehicle").unwrap();
            assert!(
                (mine.speed_m_s - (2722.0 + g * t_want)).abs() < 1e-3,
                "{at}: {mine:?}"
            );
        }
    }
}

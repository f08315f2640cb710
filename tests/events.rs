//! The event engine: state-dependent events located inside the step, chains, the level sensor.

mod common;

use common::{G0, ballistic, fly, free_space_rocket, load};
use rocketsim::record::Sample;

/// Time at which the ballistic arc (100 m/s up) first reaches height h, s.
fn rising_through(h: f64) -> f64 {
    (100.0 - (100.0f64 * 100.0 - 2.0 * G0 * h).sqrt()) / G0
}

#[test]
fn a_condition_that_becomes_true_mid_step_is_located_to_a_microsecond() {
    let seq = r#"
[[sequence]]
name = "high"
when = { quantity = "altitude_m", above = 400.0 }

[[sequence]]
name = "later"
after = "high"
delay_s = 1.5

[[sequence]]
name = "then"
after = "later"

[[sequence]]
name = "low"
when = { quantity = "altitude_m", below = 300.0 }

[[sequence]]
name = "fast_again"
when = { quantity = "speed_m_s", above = 120.0 }
end = true
"#;
    let f = fly(&load(&ballistic(seq)), None, &[]);
    let high = f.event("high").expect("high fired").time_s;
    let want = rising_through(400.0);
    assert!((high - want).abs() < 1e-6, "{high} vs {want}");
    // 4.5 s is not on the 0.1 s grid: the crossing really was inside a step.
    assert!(((want / 0.1).round() - want / 0.1).abs() > 0.01);
    // Chains: exactly the delay after, and a zero delay fires at the same instant.
    let later = f.event("later").unwrap().time_s;
    assert!((later - (high + 1.5)).abs() < 1e-9, "{later}");
    assert_eq!(f.event("then").unwrap().time_s, later);
    // |v|² = 100² + (100 − g t)² = 120² on the way down; `end` stops the run there.
    let t_fast = (100.0 + (120.0f64 * 120.0 - 100.0 * 100.0).sqrt()) / G0;
    let end = f.event("fast_again").unwrap().time_s;
    assert!((end - t_fast).abs() < 1e-6, "{end} vs {t_fast}");
    let last = f.samples.last().unwrap();
    assert!((last.time_s - end).abs() < 1e-12);
    assert!((last.velocity_m_s.norm() - 120.0).abs() < 1e-4);
    // `low` is true from the start (height 0 < 300 m): a condition is an edge, so it fires only when
    // it becomes true again on the way down, not when `high` fires.
    let low = f.event("low").unwrap().time_s;
    let t_low = (100.0 + (100.0f64 * 100.0 - 2.0 * G0 * 300.0).sqrt()) / G0;
    assert!((low - t_low).abs() < 1e-6, "{low} vs {t_low}");
    // The order of the log is the order of time.
    assert!(f.events.windows(2).all(|w| w[0].time_s <= w[1].time_s));
}

#[test]
fn the_level_sensor_trips_when_the_propellant_left_gives_the_declared_level() {
    let seq = r#"
[[sequence]]
name = "cutoff"
when = { level_sensor = ["fuel"] }
cutoff = ["main"]
"#;
    let f = fly(&load(&free_space_rocket(Some(1.0), seq)), None, &[]);
    let mdot = 200_000.0 / (300.0 * G0);
    // 1 m of a 1 m radius tank of 1000 kg/m³ propellant.
    let at_sensor = 1000.0 * std::f64::consts::PI;
    let want = (9000.0 - at_sensor) / mdot;
    let got = f.event("cutoff").expect("cutoff fired").time_s;
    assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    assert!(f.event("fuel_depleted").is_none(), "the tank never ran dry");
    // After the cut-off the mass holds: dry mass plus what the sensor leaves.
    let last = f.samples.last().unwrap();
    assert!(
        (last.mass_kg - (1000.0 + at_sensor)).abs() < 1e-6,
        "{}",
        last.mass_kg
    );
    let at_cut = f.at(0, got).unwrap();
    assert!((at_cut.mass_kg - last.mass_kg).abs() < 1e-9);
    assert_eq!(
        at_cut.thrust_n, 0.0,
        "the sample at the event shows its effect"
    );
}

#[test]
fn a_condition_on_any_recorded_column_is_located_at_every_granularity() {
    // The ballistic arc (100 m/s up and north, g0, no air): the vertical speed crosses zero at
    // apogee, 100/g0 s; the flight-path angle reaches −30° when the upward speed is
    // −100·tan 30° m/s, at (100 + 100 tan 30°)/g0 s; and `alt_m` (the column, the same
    // quantity as `altitude_m`) falls through 300 m on the way down.
    let seq = r#"
[[sequence]]
name = "apogee"
when = { quantity = "vertical_speed_m_s", below = 0.0 }

[[sequence]]
name = "steep"
when = { quantity = "flight_path_angle_deg", below = -30.0 }

[[sequence]]
name = "low"
when = { quantity = "alt_m", below = 300.0 }

[[sequence]]
name = "low_observed"
when = { quantity = "altitude_m", below = 300.0 }
"#;
    let v = load(&ballistic(seq));
    let t_apogee = 100.0 / G0;
    let t_steep = (100.0 + 100.0 * 30f64.to_radians().tan()) / G0;
    let t_low = (100.0 + (100.0f64 * 100.0 - 2.0 * G0 * 300.0).sqrt()) / G0;
    for fidelity in [
        rocketsim::Fidelity::PointMass,
        rocketsim::Fidelity::RigidBody,
        rocketsim::Fidelity::Multibody,
    ] {
        let f = common::fly_as(&v, fidelity, None, &[]);
        for (name, want) in [
            ("apogee", t_apogee),
            ("steep", t_steep),
            ("low", t_low),
            ("low_observed", t_low),
        ] {
            let got = f.event(name).unwrap_or_else(|| panic!("{name}")).time_s;
            assert!(
                (got - want).abs() < 1e-6,
                "{fidelity:?} {name}: {got} vs {want}"
            );
        }
        // Where it fired, the quantity is at its threshold (the state after the event).
        let s = f.at(0, f.event("low").unwrap().time_s).unwrap();
        assert!((s.alt_m - 300.0).abs() < 1e-4, "{fidelity:?}: {}", s.alt_m);
    }
}

#[test]
fn a_run_without_the_ground_track_records_the_same_flight_and_still_watches_it() {
    // The ballistic arc northward at 100 m/s over a flat Earth: the ground range passes
    // 500 m at 5 s. A run that does not place its samples on the ground track (a campaign's
    // rows) records NaN in its two columns and everything else to the bit, and a condition
    // on the ground range is located as in a run that records it.
    let seq = r#"
[[sequence]]
name = "far"
when = { quantity = "ground_range_m", above = 500.0 }
"#;
    let v = load(&ballistic(seq));
    for fidelity in [
        rocketsim::Fidelity::PointMass,
        rocketsim::Fidelity::RigidBody,
    ] {
        let fly = |ground_track| {
            let opts = rocketsim::RunOptions {
                fidelity,
                ground_track,
                ..rocketsim::RunOptions::default()
            };
            rocketsim::simulate(&v, &opts).unwrap()
        };
        let (with, without) = (fly(true), fly(false));
        let far = |f: &rocketsim::Flight| f.event("far").map(|e| e.time_s);
        assert_eq!(far(&with), far(&without));
        let t = far(&with).unwrap();
        assert!((t - 5.0).abs() < 1e-6, "{fidelity:?}: {t}");
        assert_eq!(with.samples.len(), without.samples.len());
        let track = ["ground_range_m", "cross_range_m"];
        for (a, b) in with.samples.iter().zip(&without.samples) {
            for ((name, x), y) in Sample::COLUMNS.iter().zip(a.values()).zip(b.values()) {
                if track.contains(name) {
                    assert!(x.is_finite() && y.is_nan(), "{name}: {x} {y}");
                } else {
                    assert!(
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                        "{name}"
                    );
                }
            }
        }
    }
}

#[test]
fn an_event_has_a_row_before_and_after_it_and_at_does_not_interpolate_across() {
    // The paper's separation at 64.1 s drops the boosters and the first stage: between the
    // stage-1 cut-off (62.73 s) and the stage-2 ignition (65 s) nothing burns, so the vehicle
    // proper's mass is constant on each side of the separation.
    let f = fly(&rocketsim::Vehicle::paper().unwrap(), None, &[]);
    let t = f.event("stage1_separation").unwrap().time_s;
    let rows: Vec<_> = f.body_samples(0).filter(|s| s.time_s == t).collect();
    assert_eq!(rows.len(), 2, "a row before and a row after");
    let (before, after) = (rows[0].mass_kg, rows[1].mass_kg);
    // The four boosters go (134.4 t → 119.6 t).
    assert!(before - after > 1e4, "{before} → {after}");
    let m64 = f.at(0, 64.0).unwrap().mass_kg;
    assert_eq!(m64, before);
    // Half-way to the separation, the mass that was there, not a blend with the one after.
    assert_eq!(f.at(0, 64.05).unwrap().mass_kg, before);
    // At the event's instant, the state after; just after it, interpolated from there.
    assert_eq!(f.at(0, t).unwrap().mass_kg, after);
    assert_eq!(f.at(0, t + 0.05).unwrap().mass_kg, after);
    assert_eq!(f.states_at(t)[0].mass_kg, after);
    // The CSV has both rows, in order.
    let csv = f.trajectory_csv();
    let at_t: Vec<&str> = csv
        .lines()
        .filter(|l| l.starts_with(&format!("{t},vehicle,")))
        .collect();
    assert_eq!(at_t.len(), 2);
}

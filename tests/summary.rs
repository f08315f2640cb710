//! `Flight::summary`: the apogee, the largest loads and the outcome against analytic flights.

mod common;

use common::{G0, ballistic, fly_as, free_space_rocket, load};
use rocketsim::record::Outcome;
use rocketsim::{Fidelity, Vehicle};

#[test]
fn a_ballistic_throw_has_its_apogee_at_v_squared_over_two_g() {
    // Up at 100 m/s under g0 without air: apogee 100²/(2 g0) = 509.858 m at 100/g0 = 10.197 s,
    // at every granularity; the record's 0.1 s rows straddle it, and the turning point is
    // interpolated exactly (the acceleration is constant).
    let v = load(&ballistic("").replace("end_s = 20.0", "end_s = 30.0"));
    for fidelity in [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ] {
        let s = fly_as(&v, fidelity, None, &[]).summary();
        let a = s.apogee_m.expect("an apogee");
        assert!(
            (a.value - 1e4 / (2.0 * G0)).abs() < 1e-6,
            "{fidelity:?}: {}",
            a.value
        );
        assert!(
            (a.time_s - 100.0 / G0).abs() < 1e-9,
            "{fidelity:?}: {}",
            a.time_s
        );
        // The highest recorded row is below the apogee, within g·(0.05 s)²/2.
        assert!(s.max_altitude_m.value <= a.value);
        assert!(a.value - s.max_altitude_m.value < G0 * 0.05f64.powi(2) / 2.0 + 1e-9);
        // No air, no thrust: nothing loads it.
        assert_eq!(s.max_dynamic_pressure_pa.value, 0.0);
        assert_eq!(s.max_axial_load_g.value, 0.0);
        assert_eq!(s.outcome, Outcome::Completed);
        assert_eq!(s.stopped_by.as_deref(), Some("impact"));
        assert_eq!(s.impacts.len(), 1);
        assert!((s.end_time_s - 200.0 / G0).abs() < 1e-6);
    }
}

#[test]
fn a_rocket_burning_to_empty_peaks_at_thrust_over_dry_weight() {
    // 200 kN on 1 t dry + 9 t propellant at Isp 300 s: the load factor F/(m g0) rises to
    // F/(1000 kg · g0) = 20.39 at burn-out, t = 9000 kg · 300 s · g0 / 200 kN = 132.4 s.
    // The last row before it is within one 0.1 s row's propellant (6.8 kg, 0.7 %).
    let v = load(&free_space_rocket(None, ""));
    let s = fly_as(&v, Fidelity::PointMass, None, &[]).summary();
    let want = 200_000.0 / (1000.0 * G0);
    let m = s.max_axial_load_g;
    assert!(
        m.value <= want + 1e-9 && m.value > want * 0.99,
        "{}",
        m.value
    );
    let burnout = 9000.0 * 300.0 * G0 / 200_000.0;
    assert!((m.time_s - burnout).abs() <= 0.1 + 1e-9, "{}", m.time_s);
    // Still climbing (no gravity) when the run ends: no apogee, the highest point the last.
    assert!(s.apogee_m.is_none());
    assert_eq!(s.max_altitude_m.time_s, s.end_time_s);
}

#[test]
fn the_papers_summary_is_the_extremes_of_its_record_and_run_json_carries_it() {
    let f = fly_as(&Vehicle::paper().unwrap(), Fidelity::RigidBody, None, &[]);
    let s = f.summary();
    let rows: Vec<_> = f.body_samples(0).collect();
    let max = |g: fn(&rocketsim::record::Sample) -> f64| {
        rows.iter().map(|s| g(s)).fold(f64::NEG_INFINITY, f64::max)
    };
    assert_eq!(
        s.max_dynamic_pressure_pa.value,
        max(|s| s.dynamic_pressure_pa)
    );
    assert_eq!(s.max_mach.value, max(|s| s.mach));
    // Max q of an ascent through the dense air: tens of kPa in its first minute.
    assert!(s.max_dynamic_pressure_pa.value > 3e4 && s.max_dynamic_pressure_pa.time_s < 60.0);
    assert!(
        s.apogee_m.is_none(),
        "the paper's run ends at cut-off, climbing"
    );
    assert_eq!(s.stopped_by.as_deref(), Some("stage2_cutoff"));
    let j = f.to_json(&[]);
    let q = &j["summary"]["max_dynamic_pressure_pa"];
    assert_eq!(q["value"].as_f64(), Some(s.max_dynamic_pressure_pa.value));
    assert_eq!(q["time_s"].as_f64(), Some(s.max_dynamic_pressure_pa.time_s));
    assert!(j["summary"]["apogee_m"].is_null());
    assert_eq!(j["summary"]["outcome"], "completed");
}

//! The point-mass integrator against analytic answers: the rocket equation, a ballistic arc,
//! a circular orbit.

mod common;

use common::{G0, ballistic, fly, fly_as, free_space_rocket, load};
use rocketsim_core::Fidelity;

const F: f64 = 200_000.0;
const ISP: f64 = 300.0;
const M0: f64 = 10_000.0;

#[test]
fn constant_thrust_in_free_space_follows_the_rocket_equation() {
    let v = load(&free_space_rocket(None, ""));
    let f = fly(&v, None, &[50.0, 100.0]);
    let mdot = F / (ISP * G0);
    for t in [50.0, 100.0] {
        let s = f.at(0, t).unwrap();
        let dv = ISP * G0 * (M0 / (M0 - mdot * t)).ln();
        let speed = s.velocity_m_s.norm();
        assert!((speed - dv).abs() / dv < 1e-6, "t {t}: {speed} vs {dv}");
        assert!(
            (s.mass_kg - (M0 - mdot * t)).abs() < 1e-6 * M0,
            "mass at {t}: {}",
            s.mass_kg
        );
        // Straight up: the launch frame's y.
        assert!(s.velocity_m_s.x.abs() < 1e-9 * speed && s.velocity_m_s.z.abs() < 1e-9 * speed);
    }
    // Burn-out by depletion, located inside its step, then coasting at the ideal Δv.
    let burnout = 9000.0 / mdot;
    let ev = f.event("fuel_depleted").expect("depletion event");
    assert!(
        (ev.time_s - burnout).abs() < 1e-6,
        "{} vs {burnout}",
        ev.time_s
    );
    let end = f.samples.last().unwrap();
    let dv = ISP * G0 * (M0 / 1000.0_f64).ln();
    assert!((end.velocity_m_s.norm() - dv).abs() / dv < 1e-6);
    assert!((end.mass_kg - 1000.0).abs() < 1e-6);
}

#[test]
fn a_dragless_ballistic_arc_on_a_flat_earth_is_a_parabola() {
    let v = load(&ballistic(""));
    let f = fly(&v, None, &[]);
    assert!(f.samples.len() > 100);
    for s in &f.samples {
        let t = s.time_s;
        let (x, y) = (100.0 * t, 100.0 * t - 0.5 * G0 * t * t);
        // Any Runge–Kutta method of order ≥ 2 integrates a quadratic exactly: only round-off
        // remains.
        assert!(
            (s.position_m.x - x).abs() < 1e-8 && (s.position_m.y - y).abs() < 1e-8,
            "t {t}: {:?}",
            s.position_m
        );
        assert!((s.velocity_m_s.y - (100.0 - G0 * t)).abs() < 1e-9);
        assert!(s.position_m.z.abs() < 1e-9);
        assert!((s.alt_m - y).abs() < 1e-8);
    }
}

fn orbit(fidelity: Fidelity, dt: f64) -> f64 {
    // Spherical, still Earth with point-mass gravity: a circular orbit at 400 km.
    let mu: f64 = 3.986_004_418e14;
    let r: f64 = 6_378_137.0 + 400_000.0;
    let v_c = (mu / r).sqrt();
    let period = 2.0 * std::f64::consts::PI * (r * r * r / mu).sqrt();
    let end = (period / 80.0).ceil() * 80.0;
    let text = format!(
        r#"
[vehicle]
name = "orbit"
[environment]
earth = "spherical"
rotation = false
gravity = "point-mass"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = 400000.0
velocity_ned_m_s = [0.0, {v_c}, 0.0]
attitude_ned_deg = [90.0, 0.0, 0.0]
[simulation]
dt_s = {dt}
end_s = {end}
record_interval_s = 80.0
[segments.sat]
dry_mass_kg = 100.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}
"#
    );
    let f = fly_as(&load(&text), fidelity, None, &[]);
    assert!(
        f.samples.last().unwrap().time_s >= period,
        "one revolution flown"
    );
    f.samples
        .iter()
        .map(|s| ((s.alt_m + 6_378_137.0) - r).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_circular_orbit_keeps_its_radius_with_an_error_shrinking_as_dt_to_the_fourth() {
    // The rigid body integrates at the grid's step with RK4.
    let errs: Vec<f64> = [80.0, 40.0, 20.0]
        .iter()
        .map(|&dt| orbit(Fidelity::RigidBody, dt))
        .collect();
    println!(
        "rigid body, circular orbit, one revolution: max radius error {errs:?} m at dt 80, 40, 20 s"
    );
    // RK4's radial drift over one period is O(dt⁴); halving dt must gain ≥ 12× (16 ideal).
    assert!(
        errs[0] / errs[1] > 12.0 && errs[1] / errs[2] > 12.0,
        "{errs:?}"
    );
    assert!(errs[2] < 0.1, "{errs:?}");
}

#[test]
fn the_point_mass_keeps_a_circular_orbit_to_its_error_control_whatever_the_grid() {
    // The point mass chooses its own sub-steps (Dormand–Prince 5(4), each sub-step's local
    // error below 1e-5 m and 1e-7 m/s): its error no longer depends on the grid's step. Over
    // one revolution (~5 550 s, sub-steps of at most 1 s) those local errors add up to at most
    // a few centimetres in the worst case; 1 mm leaves a margin over the 3e-5 m it keeps.
    let errs: Vec<f64> = [80.0, 40.0, 20.0]
        .iter()
        .map(|&dt| orbit(Fidelity::PointMass, dt))
        .collect();
    println!(
        "point mass, circular orbit, one revolution: max radius error {errs:?} m at dt 80, 40, 20 s"
    );
    assert!(errs.iter().all(|e| *e < 1e-3), "{errs:?}");
    // RK4 at 80 s steps, as the point mass used to integrate, drifts by metres.
    assert!(orbit(Fidelity::RigidBody, 80.0) > 1e3 * errs[0], "{errs:?}");
}

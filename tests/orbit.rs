//! The trajectory's orbit columns: a body coasting in a vacuum about a point-mass Earth keeps
//! its osculating elements over a whole orbit (Kepler's problem has them as integrals of
//! motion), at every granularity, to what each integrator keeps; its true anomaly sweeps a
//! full turn in the period 2π√(a³/μ); a condition on a column of the orbit fires; and the
//! columns are NaN where the orbit is not defined.

mod common;

use rocketsim::{Fidelity, RunOptions, Vehicle, simulate};

const MU: f64 = 3.986004418e14;

/// A 1000 kg body at 400 km over the equator's point (0°, 0°) of a non-rotating sphere
/// with point-mass gravity, no air, thrown east and a little north a bit faster than a
/// circular orbit's speed, for `end_s` s.
fn satellite(end_s: f64, extra: &str) -> Vehicle {
    let r = 6_378_137.0 + 400e3;
    let v = (MU / r).sqrt() * 1.01;
    common::load(&format!(
        r#"[vehicle]
name = "satellite"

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
velocity_ned_m_s = [{north}, {east}, -30.0]
attitude_ned_deg = [90.0, 0.0, 0.0]

[simulation]
dt_s = 0.01
end_s = {end_s}
record_interval_s = 10.0

[segments.body]
dry_mass_kg = 1000.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 100.0, yy = 120.0, zz = 140.0 }}
{extra}
"#,
        north = v * 0.3,
        east = v * 0.3f64.acos().sin(),
    ))
}

fn col(name: &str) -> usize {
    rocketsim::record::Sample::COLUMNS
        .iter()
        .position(|c| *c == name)
        .unwrap()
}

#[test]
fn a_coasting_body_keeps_its_elements_over_an_orbit_at_every_granularity() {
    // The period from the elements at the start.
    let probe = simulate(&satellite(1.0, ""), &RunOptions::default()).unwrap();
    let first = probe.samples[0].values();
    let a = first[col("sma_m")];
    let period = std::f64::consts::TAU * (a * a * a / MU).sqrt();
    assert!(
        first[col("ecc")] > 0.005 && first[col("inc_deg")] > 10.0,
        "{first:?}"
    );
    for (fidelity, bound) in [
        // Dormand–Prince at its error control, RK4 at 10 ms: integrals to 1e-9.
        (Fidelity::PointMass, 1e-9),
        (Fidelity::RigidBody, 1e-9),
        // rapier's symplectic Euler (4 substeps of 2.5 ms) keeps them bounded, not drifting:
        // 8.2e-10 measured, the argument of periapsis the worst.
        (Fidelity::Multibody, 1e-9),
    ] {
        let v = satellite(period, "");
        let f = simulate(
            &v,
            &RunOptions {
                fidelity,
                ..RunOptions::default()
            },
        )
        .unwrap();
        let rows: Vec<[f64; 63]> = f
            .samples
            .iter()
            .filter(|s| s.body == 0)
            .map(|s| s.values())
            .collect();
        let start = rows[0];
        // Relative for the semi-major axis and the energy; absolute for the eccentricity
        // and the angles (in radians): each against its own scale.
        let mut worst = 0.0f64;
        for r in &rows {
            for (c, scale) in [
                ("sma_m", start[col("sma_m")]),
                ("specific_energy_j_kg", start[col("specific_energy_j_kg")]),
                ("ecc", 1.0),
                ("inc_deg", 180.0 / std::f64::consts::PI),
                ("raan_deg", 180.0 / std::f64::consts::PI),
                ("argp_deg", 180.0 / std::f64::consts::PI),
            ] {
                let (x, x0) = (r[col(c)], start[col(c)]);
                let e = (x - x0).abs() / scale.abs();
                worst = worst.max(e);
            }
        }
        eprintln!("{fidelity:?}: elements within {worst:.2e} (relative) over one orbit");
        assert!(worst < bound, "{fidelity:?}: {worst:e}");
        // A full turn of true anomaly in the period: back where it started.
        let end = rows.last().unwrap();
        let dnu =
            (end[col("true_anomaly_deg")] - start[col("true_anomaly_deg")] + 540.0) % 360.0 - 180.0;
        assert!(dnu.abs() < 1e-3, "{fidelity:?}: {dnu}°");
    }
}

#[test]
fn a_condition_on_the_periapsis_fires_and_undefined_elements_are_nan() {
    // A motor pushing along the body's x (east, level) raises the periapsis: cut it off when
    // it passes 400 km (from 397.4), by the `quantity` mechanism on the column.
    let motor = r#"
[tanks.fuel]
segment = "body"
propellant_kg = 500.0
density_kg_m3 = 1000.0
radius_m = 0.5
height_m = 1.0
bottom_m = [0.0, 0.0, 0.0]

[engine_types.motor]
thrust_vac_n = 2000.0
isp_vac_s = 300.0

[engines.main]
type = "motor"
segment = "body"
tank = "fuel"

[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["main"]

[[sequence]]
name = "raised"
when = { quantity = "periapsis_alt_m", above = 400000.0 }
cutoff = ["main"]
end = true
"#;
    let v = satellite(2000.0, motor);
    let f = simulate(&v, &RunOptions::default()).unwrap();
    let e = f.event("raised").expect("the periapsis condition fired");
    let at = f.at(0, e.time_s).unwrap().values();
    assert!(
        (at[col("periapsis_alt_m")] - 400000.0).abs() < 1.0,
        "{}",
        at[col("periapsis_alt_m")]
    );
    let before = f.samples[0].values()[col("periapsis_alt_m")];
    assert!(before < 399000.0, "{before}");
    // A flat Earth has no orbit: every orbit column is NaN.
    let flat = common::load(&common::ballistic(""));
    let f = simulate(&flat, &RunOptions::default()).unwrap();
    let s = f.samples[0].values();
    for c in [
        "sma_m",
        "ecc",
        "inc_deg",
        "periapsis_alt_m",
        "specific_energy_j_kg",
    ] {
        assert!(s[col(c)].is_nan(), "{c}: {}", s[col(c)]);
    }
}

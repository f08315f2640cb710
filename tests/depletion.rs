//! Burning to depletion: a tank that runs dry is the located event `<tank>_depleted`, the
//! engine's end of thrust `<engine>_burnout`, both usable in `after`; the engines stop there
//! and the tank is left at empty, never below it, so the mass guard never fires on a burn to
//! depletion (issue [T], defect 1).

mod common;

use common::{G0, load};
use rocketsim::Fidelity;
use rocketsim::record::Outcome;

/// NASA's stage 1 (17 MN at an Isp of 360 s, 180 t of propellant, 35 t dry) alone, free at
/// 1 km over a flat Earth with constant gravity and no air, its nose `pitch_deg` above the
/// horizon toward the east (the body's y axis up: roll −90°). Its engine pushes through the
/// centre of mass: nothing turns it, at any granularity.
fn stage(pitch_deg: f64, extra: &str) -> String {
    format!(
        r#"
[vehicle]
name = "stage"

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
attitude_ned_deg = [90.0, {pitch_deg}, -90.0]

[simulation]
dt_s = 0.01
end_s = 38.0
record_interval_s = 0.1

[segments.stage1]
dry_mass_kg = 35000.0
dry_cg_m = [12.5, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 39375.0, yy = 1842604.1666666667, zz = 1842604.1666666667 }}

[tanks.stage1]
segment = "stage1"
propellant_kg = 180000.0
density_kg_m3 = 1018.5916357881302
radius_m = 1.5
height_m = 25.0
bottom_m = [0.0, 0.0, 0.0]

[engine_types.stage1]
thrust_vac_n = 17.0e6
isp_vac_s = 360.0

[engines.stage1]
type = "stage1"
segment = "stage1"
tank = "stage1"

[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["stage1"]
{extra}
"#
    )
}

const GRANULARITIES: [Fidelity; 3] = [
    Fidelity::PointMass,
    Fidelity::RigidBody,
    Fidelity::Multibody,
];

#[test]
fn a_burn_to_depletion_ends_at_m0_over_mdot_with_the_rocket_equations_speed_at_every_pitch() {
    // ṁ = F/(Isp·g0) = 4815.3 kg/s; the tank runs dry at t_b = m_p/ṁ = 37.380640 s. The
    // event is located within 1e-9 s on the side where the tank counts as dry, at most
    // 2·ṁ·1e-9 s of propellant (9.6e-6 kg) from empty: so t_b − 3e-9 s ≤ t ≤ t_b, and the
    // tank holds between 0 and 1e-5 kg from then on. Before the fix the event was taken up
    // to 1e-9 s past the crossing, the tank up to 5e-6 kg below empty, and the 1e-6 kg mass
    // guard stopped the point-mass flight at 37.400 s at some pitches and not at others
    // (here at 55.22°, 70°, 89° and 90°; the issue met it at 50° and 55.22°).
    let mdot = 17.0e6 / (360.0 * G0);
    let t_b = 180000.0 / mdot;
    let u = 360.0 * G0;
    let dv = u * (215000.0f64 / 35000.0).ln();
    for pitch in [45.0, 50.0, 55.0, 55.22, 60.0, 65.0, 70.0, 80.0, 89.0, 90.0] {
        let v = load(&stage(pitch, ""));
        for fidelity in GRANULARITIES {
            let f = common::fly_as(&v, fidelity, None, &[]);
            let at = format!("{fidelity:?} at {pitch}°");
            assert_eq!(f.outcome, Outcome::Completed, "{at}: {:?}", f.outcome);
            let dry = f.event("stage1_depleted").unwrap_or_else(|| panic!("{at}"));
            let out = f.event("stage1_burnout").unwrap_or_else(|| panic!("{at}"));
            assert_eq!(dry.time_s, out.time_s, "{at}");
            assert!(
                dry.time_s <= t_b && dry.time_s >= t_b - 3e-9,
                "{at}: {} vs {t_b}",
                dry.time_s
            );
            // Empty, not below, from the event to the end (the last sample, 38 s).
            let after = f.at(0, dry.time_s).unwrap();
            let end = *f.body_samples(0).last().unwrap();
            for s in [&after, &end] {
                let left = s.mass_kg - 35000.0;
                assert!((0.0..=1e-5).contains(&left), "{at}: {left} kg left");
                assert_eq!(s.thrust_n, 0.0, "{at}");
            }
            // The rocket equation along the nose, and gravity's g0·t_b down (the attitude
            // never turns: the thrust acts through the centre of mass), to the integrators'
            // error over the burn (measured: at most 3e-6 m/s at the point mass, 1e-6 m/s at
            // the rigid body, 2.7e-4 m/s at the multibody, whose rigid-body solver steps
            // differently; of 6500 m/s).
            let p = pitch.to_radians();
            let (east, up) = (dv * p.cos(), dv * p.sin() - G0 * t_b);
            let ned = after.velocity_ned_m_s;
            let err = ((ned.y - east).powi(2) + (-ned.z - up).powi(2) + ned.x.powi(2)).sqrt();
            let tol = if fidelity == Fidelity::Multibody {
                1e-3
            } else {
                1e-5
            };
            assert!(err < tol, "{at}: {err} m/s off the rocket equation");
        }
    }
}

#[test]
fn an_event_after_a_depletion_or_a_burnout_fires_its_delay_after_it() {
    // `after` names the events a run watches for itself: the coast of NASA's vehicle,
    // 96.79 s after stage 1's depletion, and a marker 0.5 s after its burnout.
    let extra = r#"
[[sequence]]
name = "coast_end"
after = "stage1_depleted"
delay_s = 0.25

[[sequence]]
name = "marker"
after = "stage1_burnout"
delay_s = 0.5
"#;
    let v = load(&stage(55.22, extra));
    for fidelity in GRANULARITIES {
        let f = common::fly_as(&v, fidelity, None, &[]);
        let dry = f.event("stage1_depleted").unwrap().time_s;
        let coast = f.event("coast_end").unwrap().time_s;
        let marker = f.event("marker").unwrap().time_s;
        assert!((coast - dry - 0.25).abs() < 1e-12, "{fidelity:?}");
        assert!((marker - dry - 0.5).abs() < 1e-12, "{fidelity:?}");
    }
    // A declared event may not take the name of a watched one.
    let s = common::Scratch::new();
    let p = s.write(
        "vehicle.toml",
        &stage(
            60.0,
            "[[sequence]]\nname = \"stage1_depleted\"\nat_s = 1.0\n",
        ),
    );
    let e = rocketsim::Vehicle::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("sequence[1].name") && e.contains("runs dry"),
        "{e}"
    );
}

#[test]
fn an_engine_whose_table_ends_at_zero_thrust_burns_out_at_its_end_with_propellant_left() {
    // A motor's curve: 200 kN and 68 kg/s from 0 to 9 s, tailing off to zero at 10 s; its
    // tank holds 1000 kg, more than the 646 kg the curve burns (9·68 + 68/2). The burnout is
    // at the table's end, burn time 10 s, located inside the 0.3 s step that holds it; the
    // tank is not dry (no depletion), and holds 1000 − 646 = 354 kg.
    let s = common::Scratch::new();
    s.write(
        "thrust.csv",
        "burn_time_s,thrust_vac_N,mass_flow_kg_s\n0.0,200000.0,68.0\n9.0,200000.0,68.0\n10.0,0.0,0.0\n",
    );
    let text = r#"
[vehicle]
name = "motor"

[environment]
earth = "flat"
rotation = false
gravity = "none"
atmosphere = "none"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [0.0, 90.0, 0.0]

[simulation]
dt_s = 0.3
end_s = 12.0
record_interval_s = 0.3

[segments.body]
dry_mass_kg = 500.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 10.0, yy = 50.0, zz = 50.0 }

[tanks.grain]
segment = "body"
propellant_kg = 1000.0
density_kg_m3 = 1000.0
radius_m = 0.5
height_m = 2.0
bottom_m = [0.0, 0.0, 0.0]

[engine_types.motor]
thrust_table = "thrust.csv"

[engines.motor]
type = "motor"
segment = "body"
tank = "grain"

[[sequence]]
name = "ignition"
at_s = 0.6
ignite = ["motor"]
"#;
    let p = s.write("vehicle.toml", text);
    let v = rocketsim::Vehicle::load(&p).unwrap();
    for fidelity in GRANULARITIES {
        let f = common::fly_as(&v, fidelity, None, &[]);
        assert_eq!(f.outcome, Outcome::Completed, "{fidelity:?}");
        let out = f.event("motor_burnout").unwrap().time_s;
        assert!((out - 10.6).abs() < 2e-9, "{fidelity:?}: {out}");
        assert!(f.event("grain_depleted").is_none(), "{fidelity:?}");
        let left = f.body_samples(0).last().unwrap().mass_kg - 500.0;
        assert!((left - 354.0).abs() < 1e-6, "{fidelity:?}: {left}");
    }
}

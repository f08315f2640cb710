//! What `validate` warns of, against vehicles whose answer is known by construction.

mod common;

use common::{Scratch, free_space_rocket, load};
use rocketsim::{Fidelity, RunOptions, Simulation, Vehicle};

/// A 10 m stick whose centre of mass is 4 m from its tail (x toward the nose), with the
/// paper's shorthand aerodynamics: C_Nα = 3/rad acting at `x_cp` m.
fn stick(s: &Scratch, x_cp: f64) -> Vehicle {
    s.write(
        "aero.csv",
        &format!(
            "mach,ca,cn_alpha_per_rad,x_cp_m,cmq_per_rad\n0.0,0.3,3.0,{x_cp},-10.0\n10.0,0.3,3.0,{x_cp},-10.0\n"
        ),
    );
    let text = r#"
[vehicle]
name = "stick"

[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "us76"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [0.0, 90.0, 0.0]

[simulation]
dt_s = 0.01
end_s = 5.0
record_interval_s = 0.1

[segments.stick]
dry_mass_kg = 100.0
dry_cg_m = [4.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 1.0, yy = 800.0, zz = 800.0 }

[aero.stick]
stacks = [["stick"]]
reference_area_m2 = 0.1
reference_length_m = 0.35
table = "aero.csv"
"#;
    Vehicle::load(s.write("vehicle.toml", text)).unwrap()
}

#[test]
fn the_static_margin_is_the_centre_of_pressure_behind_the_centre_of_mass() {
    // Centre of pressure at 2.5 m: 1.5 m behind the centre of mass at every Mach, stable.
    let s = Scratch::new();
    let v = stick(&s, 2.5);
    let m = v.static_margins();
    assert_eq!(m.len(), 8);
    for (mach, x) in &m {
        assert!((x - 1.5).abs() < 1e-9, "Mach {mach}: {x}");
    }
    assert!(v.warnings().is_empty(), "{:?}", v.warnings());
    // At 6 m it is 2 m ahead: statically unstable, and said so with the margin.
    let s = Scratch::new();
    let v = stick(&s, 6.0);
    assert!(
        v.static_margins()
            .iter()
            .all(|(_, x)| (x + 2.0).abs() < 1e-9)
    );
    let w = v.warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("ahead of the centre of mass") && w[0].contains("-2.00 m at Mach 0.3"));
}

#[test]
fn the_papers_lift_off_stack_is_statically_unstable_and_validate_says_so() {
    // The paper's launcher flies on its control system: at lift-off its centre of pressure
    // (x_cp of aero_full.csv in the core's frame) is ahead of the loaded stack's centre of
    // mass at every Mach tabulated.
    let v = Vehicle::paper().unwrap();
    let m = v.static_margins();
    assert!(!m.is_empty() && m.iter().all(|(_, x)| *x < 0.0), "{m:?}");
    assert!(
        v.warnings()
            .iter()
            .any(|w| w.contains("statically unstable"))
    );
}

#[test]
fn an_event_due_after_the_end_never_fires_and_is_named() {
    // end_s = 200 s: an event at 1000 s, and one 150 s after another at 100 s, cannot fire.
    let v = load(&free_space_rocket(
        None,
        r#"
[[sequence]]
name = "late"
at_s = 1000.0
cutoff = ["main"]

[[sequence]]
name = "marker"
at_s = 100.0

[[sequence]]
name = "chained"
after = "marker"
delay_s = 150.0
"#,
    ));
    let w = v.warnings();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("`late` is due at 1000 s") && w[0].contains("never fires"));
    assert!(w[1].contains("`chained` is due at 250 s"));
}

#[test]
fn faults_where_no_computer_flies_are_said_to_change_nothing() {
    let v = Vehicle::paper().unwrap();
    let fault = rocketsim::model::network::parse_fault("imu1:no-response@40").unwrap();
    let opts = |fidelity| RunOptions {
        fidelity,
        faults: vec![fault.clone()],
        until_s: Some(0.0),
        ..RunOptions::default()
    };
    let pm = Simulation::new(&v, &opts(Fidelity::PointMass)).unwrap();
    assert_eq!(pm.warnings().len(), 1);
    assert!(
        pm.warnings()[0].contains("no flight computer"),
        "{:?}",
        pm.warnings()
    );
    let rb = Simulation::new(&v, &opts(Fidelity::RigidBody)).unwrap();
    assert!(rb.warnings().is_empty());
}

//! No silent no-ops (issue [T], defect 3): an attitude command with nothing to steer to it, an
//! attitude programme a rigid body cannot fly and a set of segments that flies without
//! aerodynamics are each an error or a warning that says what would make them act.

mod common;

use rocketsim::sim::Simulation;
use rocketsim::{Fidelity, Override, RunOptions, Vehicle};

fn nasa() -> Vehicle {
    Vehicle::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/vehicles/nasa_tsto/vehicle.toml"),
    )
    .unwrap()
}

fn sim(v: &Vehicle, fidelity: Fidelity) -> Result<Simulation, rocketsim::error::Error> {
    Simulation::new(
        v,
        &RunOptions {
            fidelity,
            ..RunOptions::default()
        },
    )
}

#[test]
fn an_attitude_command_with_no_computer_to_fly_it_is_refused_where_the_body_flies_free() {
    // NASA's rocket has no [computer]: at the rigid body and the multibody it flies free, and
    // an attitude command would do nothing (it did nothing, silently, before the fix); at the
    // point mass the command is the attitude itself.
    let v = nasa();
    for fidelity in [Fidelity::RigidBody, Fidelity::Multibody] {
        let mut s = sim(&v, fidelity).unwrap();
        s.run_until(1.0);
        let e = s
            .set_attitude_override(Some([1.0, 0.0, 0.0]))
            .expect_err("nothing steers a free body");
        assert!(
            e.contains("no flight computer") && e.contains("[computer]"),
            "{e}"
        );
        // Clearing a command that was never set is no command at all: fine.
        assert!(s.set_attitude_override(None).is_ok());
    }
    let mut s = sim(&v, Fidelity::PointMass).unwrap();
    s.run_until(1.0);
    s.set_attitude_override(Some([1.0, 0.2, 0.0])).unwrap();
    s.run_until(2.0);
    let now = &s.current_samples()[0];
    assert!((now.attitude_rad[0] - 1.0).abs() < 1e-12 && (now.attitude_rad[1] - 0.2).abs() < 1e-12);
}

#[test]
fn a_programme_without_the_means_to_fly_it_is_refused_at_the_rigid_body_and_flown_at_the_point_mass()
 {
    // NASA's rocket with only a pitch programme under [computer]: no IMU, no control, no
    // allocation. Before the fix the rigid body ignored the programme and printed a largest
    // pitch error of 0.000°; now the run is refused, saying what the flight software lacks,
    // and `validate` says so. The point mass flies the programme as its attitude.
    let s = common::Scratch::new();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vehicles/nasa_tsto");
    for f in ["aero_full.csv", "aero_upper.csv", "aero_spent.csv"] {
        s.write(f, &std::fs::read_to_string(dir.join(f)).unwrap());
    }
    s.write("pitch.csv", "time_s,pitch_deg\n0.0,55.22\n100.0,20.0\n");
    let text = std::fs::read_to_string(dir.join("vehicle.toml")).unwrap()
        + "\n[computer]\n[computer.guidance]\npitch_program = \"pitch.csv\"\n";
    let p = s.write("vehicle.toml", &text);
    let v = Vehicle::load(&p).unwrap();
    for fidelity in [Fidelity::RigidBody, Fidelity::Multibody] {
        let e = sim(&v, fidelity).err().expect("refused").to_string();
        for need in ["an IMU", "attitude control", "allocation", "point mass"] {
            assert!(e.contains(need), "{fidelity:?}: {e}");
        }
    }
    assert!(
        v.warnings()
            .iter()
            .any(|w| w.contains("cannot fly") && w.contains("refused")),
        "{:?}",
        v.warnings()
    );
    let f = common::fly_as(&v, Fidelity::PointMass, None, &[50.0]);
    let s = f.at(0, 50.0).unwrap();
    let want = (55.22 + (20.0 - 55.22) * 0.5f64).to_radians();
    assert!(
        (s.attitude_rad[0] - want).abs() < 1e-12,
        "{}",
        s.attitude_rad[0]
    );
}

#[test]
fn a_set_of_segments_that_flies_without_aerodynamics_is_warned_of() {
    // The issue's `--set 'aero.full.stacks=[["stage1"]]'`: the full stack then has no
    // configuration and would fly through the air as in a vacuum while `validate` said `ok`.
    // Now `validate` and the run say which set, from when, and what to declare; at the
    // multibody the spent stage 1 is then described (by `full` and `spent` both: the first
    // that describes it acts), and nothing is said of it.
    let v = nasa()
        .with_overrides(&[Override::new(
            "aero.full.stacks",
            toml::Value::Array(vec![toml::Value::Array(vec!["stage1".into()])]),
        )])
        .unwrap();
    let said = |w: &[String]| {
        w.iter()
            .any(|w| w.contains("[stage1, stage2]") && w.contains("from the start"))
    };
    assert!(said(&v.warnings()), "{:?}", v.warnings());
    for fidelity in [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ] {
        let s = sim(&v, fidelity).unwrap();
        assert!(said(s.warnings()), "{fidelity:?}: {:?}", s.warnings());
    }
    // The declared vehicle, and the paper's, describe every set they fly: nothing to say.
    for v in [nasa(), Vehicle::paper().unwrap()] {
        assert!(
            !v.warnings()
                .iter()
                .any(|w| w.contains("aerodynamic configuration")),
            "{}: {:?}",
            v.name,
            v.warnings()
        );
    }
    // Without the spent stage's tumbling drag, the multibody's stage 1 falls through the air
    // undescribed after the staging: said, at the multibody only.
    let bare = nasa()
        .with_overrides(&[Override::new(
            "aero.spent.stacks",
            toml::Value::Array(vec![toml::Value::Array(vec!["stage2".into()])]),
        )])
        .unwrap();
    let spent = |w: &[String]| {
        w.iter().any(|w| {
            w.contains("spent body") && w.contains("[stage1]") && w.contains("from `staging` on")
        })
    };
    assert!(spent(&bare.warnings()), "{:?}", bare.warnings());
    assert!(spent(sim(&bare, Fidelity::Multibody).unwrap().warnings()));
    assert!(!spent(sim(&bare, Fidelity::RigidBody).unwrap().warnings()));
}

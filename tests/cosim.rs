//! The co-simulation instance behind the FMU (`rocketsim_core::cosim`), checked against the
//! simulation it wraps: left alone it is the CLI's flight step for step; each input is the
//! declared or programmed quantity it stands for. The C API and a real importer (fmpy) are
//! checked in tests/python/test_fmu.py.

use rocketsim_core::cosim::{CoSimulation, Phase, Role, StepEnd, VarType, guid, variables};
use rocketsim_core::{Fidelity, Override, RunOptions, Vehicle, simulate};

fn vr(c: &CoSimulation, name: &str) -> u32 {
    c.variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable `{name}`"))
        .vr
}

fn started(v: &Vehicle, fidelity: Fidelity, setup: impl FnOnce(&mut CoSimulation)) -> CoSimulation {
    let mut c = CoSimulation::new(v.clone(), fidelity);
    c.setup_experiment(None).unwrap();
    setup(&mut c);
    c.enter_initialization().unwrap();
    c.exit_initialization().unwrap();
    c
}

/// Steps of `h` seconds until `t_end`, as an importer adds them up (float accumulation).
fn step_to(c: &mut CoSimulation, h: f64, t_end: f64) {
    let mut t = c.time();
    while t < t_end - 1e-9 {
        c.do_step(t, h).unwrap();
        t += h;
    }
}

#[test]
fn left_alone_the_fmu_flies_the_cli_flight_at_every_granularity() {
    let v = Vehicle::paper().unwrap();
    for fidelity in [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ] {
        let flight = simulate(
            &v,
            &RunOptions {
                fidelity,
                until_s: Some(61.0),
                ..RunOptions::default()
            },
        )
        .unwrap();
        let mut c = started(&v, fidelity, |_| {});
        assert_eq!(c.time(), -1.0, "FMU time is the vehicle's own");
        for t in [30.0, 60.0] {
            step_to(&mut c, 0.1, t);
            let s = flight
                .samples
                .iter()
                .find(|s| s.body == 0 && (s.time_s - t).abs() < 1e-9)
                .unwrap();
            for (col, x) in [
                ("x_m", s.position_m.x),
                ("y_m", s.position_m.y),
                ("z_m", s.position_m.z),
                ("vx_m_s", s.velocity_m_s.x),
                ("mass_kg", s.mass_kg),
                ("pitch_deg", s.attitude_rad[0].to_degrees()),
                ("thrust_n", s.thrust_n),
            ] {
                let y = c.get_real(vr(&c, col)).unwrap();
                // The same steps in the same order: the same numbers.
                assert_eq!(x, y, "{fidelity:?} {col} at {t} s");
            }
        }
        let fired = |c: &mut CoSimulation, e: &str| {
            let r = vr(c, &format!("event_{e}"));
            c.get_boolean(r).unwrap()
        };
        assert!(fired(&mut c, "liftoff"));
        assert!(!fired(&mut c, "stage2_cutoff"));
    }
}

#[test]
fn a_step_off_the_physics_grid_is_refused_and_changes_nothing() {
    let v = Vehicle::paper().unwrap();
    let mut c = started(&v, Fidelity::PointMass, |_| {});
    let x = vr(&c, "x_m");
    c.do_step(-1.0, 0.5).unwrap();
    let before = c.get_real(x).unwrap();
    let e = c.do_step(-0.5, 0.015).unwrap_err();
    assert!(e.contains("grid") && e.contains("0.01 s"), "{e}");
    let e = c.do_step(-0.4, 0.1).unwrap_err();
    assert!(e.contains("not where the last step ended"), "{e}");
    assert!(c.do_step(-0.5, 0.0).is_err());
    assert_eq!(c.get_real(x).unwrap(), before);
    assert_eq!(c.time(), -0.5);
    // Within a nanosecond of the grid is on it.
    c.do_step(-0.5, 0.02 + 4e-10).unwrap();
    assert_eq!(c.time(), -0.48);
}

#[test]
fn the_added_wind_input_flies_as_the_same_declared_wind() {
    let v = Vehicle::paper().unwrap();
    // From 270° (west) at 6 m/s: the air moves east at 6 m/s (north: 6·cos 270° ≈ 1e-15).
    let declared = v
        .with_overrides(&[Override::new("environment.wind.speed_m_s", 6.0)])
        .unwrap();
    let mut a = started(&declared, Fidelity::PointMass, |_| {});
    let mut b = started(&v, Fidelity::PointMass, |c| {
        let east = vr(c, "wind_east_m_s");
        c.set_real(east, 6.0).unwrap();
    });
    let mut still = started(&v, Fidelity::PointMass, |_| {});
    for c in [&mut a, &mut b, &mut still] {
        step_to(c, 0.1, 100.0);
    }
    let y = |c: &mut CoSimulation| {
        let r = vr(c, "y_m");
        let z = vr(c, "z_m");
        (c.get_real(r).unwrap(), c.get_real(z).unwrap())
    };
    let (ya, za) = y(&mut a);
    let (yb, zb) = y(&mut b);
    let (ys, zs) = y(&mut still);
    // The declared wind from 270° keeps a north component of 6·cos 270° ≈ −1e-15 m/s that the
    // added one has not: the same flight but for the last digits, which the point mass's
    // error control may answer with other sub-steps (1e-5 m and 1e-7 m/s each): within 1 mm.
    assert!(
        (ya - yb).abs() < 1e-3 && (za - zb).abs() < 1e-3,
        "{ya} {yb} {za} {zb}"
    );
    // And the wind did move the flight (drag along the air-relative velocity).
    assert!((za - zs).abs() + (ya - ys).abs() > 1.0, "{za} {zs}");
}

#[test]
fn overrides_and_seed_are_the_vehicles_and_a_bad_one_says_what_the_cli_says() {
    let v = Vehicle::paper().unwrap();
    let key = "segments.payload.dry_mass_kg";
    let heavier = v
        .with_overrides(&[Override::parse(&format!("{key}=1500")).unwrap()])
        .unwrap();
    let flight = simulate(
        &heavier,
        &RunOptions {
            fidelity: Fidelity::PointMass,
            until_s: Some(41.0),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let mut c = started(&v, Fidelity::PointMass, |c| {
        let o = vr(c, "overrides");
        c.set_string(o, &format!(" {key} = 1500 ; ")).unwrap();
        let seed = vr(c, "seed");
        assert!(c.set_integer(seed, -1).is_err());
        c.set_integer(seed, 7).unwrap();
    });
    step_to(&mut c, 0.1, 40.0);
    let s = flight
        .samples
        .iter()
        .find(|s| s.body == 0 && (s.time_s - 40.0).abs() < 1e-9)
        .unwrap();
    assert_eq!(c.get_real(vr(&c, "mass_kg")).unwrap(), s.mass_kg);
    assert_eq!(c.get_integer(vr(&c, "seed")).unwrap(), 7);
    // Fixed parameters are fixed once stepping; outputs are never set.
    assert!(c.set_integer(vr(&c, "seed"), 3).is_err());
    assert!(c.set_real(vr(&c, "x_m"), 3.0).is_err());

    let mut bad = CoSimulation::new(v.clone(), Fidelity::PointMass);
    bad.setup_experiment(None).unwrap();
    let o = vr(&bad, "overrides");
    assert!(bad.set_string(o, "segments.payload.dry_mass_kg").is_err());
    bad.set_string(o, "segments.payload.dry_mas_kg=3").unwrap();
    bad.enter_initialization().unwrap();
    let e = bad.exit_initialization().unwrap_err();
    let cli = v
        .with_overrides(&[Override::new("segments.payload.dry_mas_kg", 3)])
        .unwrap_err()
        .to_string();
    assert_eq!(e, cli);
    assert!(e.contains("dry_mas_kg"), "{e}");
}

#[test]
fn after_the_end_steps_succeed_with_outputs_held_and_finished_set() {
    let v = Vehicle::paper()
        .unwrap()
        .with_overrides(&[Override::new("simulation.end_s", 2.0)])
        .unwrap();
    let mut c = started(&v, Fidelity::PointMass, |_| {});
    let fin = vr(&c, "finished");
    assert!(!c.get_boolean(fin).unwrap());
    step_to(&mut c, 0.1, 2.0);
    assert!(c.get_boolean(fin).unwrap());
    let z = c.get_real(vr(&c, "z_m")).unwrap();
    assert_eq!(c.do_step(2.0, 0.5).unwrap(), StepEnd::Done);
    assert_eq!(c.get_real(vr(&c, "z_m")).unwrap(), z);
    assert_eq!(c.time(), 2.5);
    c.terminate().unwrap();
    assert_eq!(c.phase(), Phase::Terminated);
    c.reset();
    assert_eq!(c.phase(), Phase::Instantiated);
    assert_eq!(c.time(), -1.0);
}

#[test]
fn a_later_start_time_is_flown_to_and_an_earlier_one_refused() {
    let v = Vehicle::paper().unwrap();
    let mut early = CoSimulation::new(v.clone(), Fidelity::PointMass);
    let e = early.setup_experiment(Some(-2.0)).unwrap_err();
    assert!(e.contains("vehicle's start"), "{e}");
    let mut late = CoSimulation::new(v.clone(), Fidelity::PointMass);
    late.setup_experiment(Some(10.0)).unwrap();
    late.enter_initialization().unwrap();
    late.exit_initialization().unwrap();
    assert_eq!(late.time(), 10.0);
    let mut from_start = started(&v, Fidelity::PointMass, |_| {});
    step_to(&mut from_start, 0.1, 10.0);
    let x = vr(&late, "z_m");
    assert_eq!(late.get_real(x).unwrap(), from_start.get_real(x).unwrap());
}

#[test]
fn the_guid_follows_the_resources_and_the_variables() {
    let v = Vehicle::paper().unwrap();
    let g = guid(&v, Fidelity::RigidBody).unwrap();
    assert_eq!(g, guid(&v, Fidelity::RigidBody).unwrap());
    assert_eq!(g.len(), 38, "{g}");
    assert_ne!(g, guid(&v, Fidelity::PointMass).unwrap());
    // The input list: every declared input of the issue, per engine at rigid body.
    let vars = variables(&v, Fidelity::RigidBody);
    for name in [
        "pitch_cmd_deg",
        "yaw_cmd_deg",
        "roll_cmd_deg",
        "use_external_attitude",
        "gimbal_core_1_y_deg",
        "gimbal_stage2_4_z_deg",
        "use_external_gimbals",
        "wind_north_m_s",
        "wind_east_m_s",
        "seed",
        "overrides",
        "finished",
        "nav_x_m",
        "nav_dx_m",
    ] {
        assert!(vars.iter().any(|x| x.name == name), "{name}");
    }
    let booleans = vars
        .iter()
        .filter(|x| x.ty == VarType::Boolean && matches!(x.role, Role::Event(_)))
        .count();
    assert_eq!(booleans, v.sequence.len());
}

#[test]
fn the_rail_exit_is_an_output_set_when_the_flight_leaves_its_rail() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let text = std::fs::read_to_string(dir.join("vehicle.toml"))
        .unwrap()
        .replacen(
            "[simulation]",
            "[initial.rail]\nlength_m = 20.0\n\n[simulation]",
            1,
        );
    let v = Vehicle::from_toml(&text, &dir).unwrap();
    let f = simulate(
        &v,
        &RunOptions {
            until_s: Some(3.0),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let t_exit = f.event("rail_exit").unwrap().time_s;
    let mut c = started(&v, Fidelity::RigidBody, |_| {});
    let exit = vr(&c, "event_rail_exit");
    // Unset on the rail, set from the first communication point after the flight's exit.
    step_to(&mut c, 0.01, 1.6);
    assert!(t_exit > 1.6 && !c.get_boolean(exit).unwrap());
    step_to(&mut c, 0.01, 1.7);
    assert!(t_exit < 1.7 && c.get_boolean(exit).unwrap());
    // The paper vehicle has no rail, so no such output.
    let plain = CoSimulation::new(Vehicle::paper().unwrap(), Fidelity::RigidBody);
    assert!(
        plain
            .variables()
            .iter()
            .all(|x| x.name != "event_rail_exit")
    );
}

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

/// Steps of the sizes `steps` (cycled) until `t_end`, as an importer adds them up; calls
/// `at` at every communication point with the instance.
fn step_cycle(
    c: &mut CoSimulation,
    steps: &[f64],
    t_end: f64,
    mut at: impl FnMut(&mut CoSimulation),
) {
    let mut t = c.time();
    let mut k = 0;
    while t < t_end - 1e-9 {
        let h = steps[k % steps.len()];
        assert_eq!(c.do_step(t, h).unwrap(), StepEnd::Done, "step {k} at {t} s");
        t += h;
        k += 1;
        at(c);
    }
}

/// Every Real output at once.
fn reals(c: &mut CoSimulation) -> Vec<(String, f64)> {
    let outs: Vec<(String, u32)> = c
        .variables()
        .iter()
        .filter(|v| {
            v.ty == VarType::Real && v.causality == rocketsim_core::cosim::Causality::Output
        })
        .map(|v| (v.name.clone(), v.vr))
        .collect();
    outs.into_iter()
        .map(|(n, r)| (n, c.get_real(r).unwrap()))
        .collect()
}

#[test]
fn any_master_step_leaves_the_grid_flight_the_clis() {
    // 1 kHz and 200 Hz masters, a step that never divides the grid's, and a varying one: at
    // every communication point on the grid (within 1 ns) each output is the CLI flight's
    // to the bit, so the look-ahead past the off-grid points changed nothing on the grid.
    let v = Vehicle::paper().unwrap();
    let flight = simulate(
        &v,
        &RunOptions {
            fidelity: Fidelity::RigidBody,
            until_s: Some(13.0),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let masters: [(&str, &[f64]); 4] = [
        ("1 kHz", &[0.001]),
        ("200 Hz", &[0.005]),
        ("0.0137 s", &[0.0137]),
        ("varying", &[0.0137, 0.0263, 0.004, 0.021, 0.035]),
    ];
    for (name, steps) in masters {
        let mut c = started(&v, Fidelity::RigidBody, |_| {});
        let mut common = 0;
        step_cycle(&mut c, steps, 12.8, |c| {
            let t = c.time();
            // At an event's time the last row, the state after it.
            let Some(s) = flight
                .samples
                .iter()
                .rev()
                .find(|s| s.body == 0 && (s.time_s - t).abs() < 1e-9)
            else {
                return;
            };
            common += 1;
            let want = s.values();
            for (col, y) in reals(c) {
                if let Some(i) = rocketsim_core::record::Sample::COLUMNS
                    .iter()
                    .position(|x| *x == col)
                {
                    let x = want[i];
                    assert!(
                        x == y || (x.is_nan() && y.is_nan()),
                        "{name}: {col} at {t} s: {y} vs the CLI's {x}"
                    );
                }
            }
        });
        // 0.0137 s meets the record grid at 12.7 s only; the others every 0.1 s.
        let expected = if name == "0.0137 s" { 1 } else { 138 };
        assert_eq!(common, expected, "{name}");
    }
}

#[test]
fn off_the_grid_the_outputs_are_the_state_there_within_the_interpolations_bound() {
    // Between two instants of the grid the outputs are interpolated linearly. Against the
    // exact state at that instant (the CLI's run cut there, `--until t`: a partial last
    // step), a chord errs by at most (t−t0)(t1−t)/2 times the largest second derivative in
    // the step: for the position the acceleration, bounded by the mean acceleration over
    // the step (from the velocities at its two ends) plus what a jerk of 100 m/s³ (a
    // swinging nozzle, a thrust transient) adds in 10 ms; for the velocity that jerk.
    let v = Vehicle::paper().unwrap();
    let run = |t: f64, every: f64| {
        simulate(
            &v.with_overrides(&[Override::new("simulation.record_interval_s", every)])
                .unwrap(),
            &RunOptions {
                fidelity: Fidelity::RigidBody,
                until_s: Some(t),
                ..RunOptions::default()
            },
        )
        .unwrap()
    };
    const JERK: f64 = 100.0;
    let grid = run(131.0, 0.01);
    let at = |t: f64| {
        *grid
            .samples
            .iter()
            .rev()
            .find(|s| s.body == 0 && (s.time_s - t).abs() < 1e-9)
            .unwrap()
    };
    let mut c = started(&v, Fidelity::RigidBody, |_| {});
    let mut worst = [0.0f64; 2];
    // Steps of 0.0137 s through lift-off, max-q and the boosters' separation to the
    // stage-2 cut-off that ends the run, every 347th checked (points all over the inside of
    // the grid's steps).
    let mut n = 0;
    step_cycle(&mut c, &[0.0137], 120.0, |c| {
        n += 1;
        if n % 347 != 0 {
            return;
        }
        let t = c.time();
        let t0 = (t * 100.0).floor() / 100.0;
        let t1 = t0 + 0.01;
        let (a, b) = (at(t0), at(t1));
        let x = *run(t, 0.1)
            .samples
            .iter()
            .rev()
            .find(|s| s.body == 0)
            .unwrap();
        let w = (t - t0) * (t1 - t) / 2.0;
        let accel = (b.velocity_m_s - a.velocity_m_s).norm() / (t1 - t0) + JERK * (t1 - t0);
        let get = |c: &mut CoSimulation, n: &str| c.get_real(vr(c, n)).unwrap();
        let r = rocketsim_core::na::Vector3::new(get(c, "x_m"), get(c, "y_m"), get(c, "z_m"));
        let u =
            rocketsim_core::na::Vector3::new(get(c, "vx_m_s"), get(c, "vy_m_s"), get(c, "vz_m_s"));
        let (dr, dv) = ((r - x.position_m).norm(), (u - x.velocity_m_s).norm());
        assert!(
            dr <= w * accel,
            "at {t} s: position off by {dr} m, bound {}",
            w * accel
        );
        assert!(
            dv <= w * JERK,
            "at {t} s: velocity off by {dv} m/s, bound {}",
            w * JERK
        );
        worst = [worst[0].max(dr / (w * accel)), worst[1].max(dv / w)];
    });
    println!(
        "off-grid interpolation: position error up to {:.2} of its bound, velocity's implies a jerk of {:.2} m/s³",
        worst[0], worst[1]
    );
    assert!(n > 8000);
    // The cut-off that ends the run, located inside a grid step and a communication step:
    // the step stops there (fmi2Discard) with the CLI's last state.
    let cutoff = grid.event("stage2_cutoff").unwrap().time_s;
    let last = *grid.samples.iter().rev().find(|s| s.body == 0).unwrap();
    let mut t = c.time();
    let end = loop {
        match c.do_step(t, 0.0137).unwrap() {
            StepEnd::Done => t += 0.0137,
            StepEnd::Ended { at_s, .. } => break at_s,
        }
    };
    assert_eq!((end, last.time_s), (cutoff, cutoff));
    assert_eq!(c.get_real(vr(&c, "mass_kg")).unwrap(), last.mass_kg);
    assert_eq!(c.get_real(vr(&c, "x_m")).unwrap(), last.position_m.x);
}

#[test]
fn an_input_set_off_the_grid_flies_from_the_next_instant_of_the_grid() {
    // Inputs are sampled at the grid: a wind set at 0.0001 s (an off-grid point of a
    // 0.0137 s master) is flown from 0.01 s, exactly as a 0.01 s master that sets it there.
    let v = Vehicle::paper().unwrap();
    let east = |c: &CoSimulation| vr(c, "wind_east_m_s");
    let mut off = started(&v, Fidelity::RigidBody, |_| {});
    step_to(&mut off, 0.0137, 0.0001 - 1e-12);
    assert!((off.time() - 0.0001).abs() < 1e-9, "{}", off.time());
    let r = east(&off);
    off.set_real(r, 6.0).unwrap();
    let mut on = started(&v, Fidelity::RigidBody, |_| {});
    step_to(&mut on, 0.01, 0.01);
    let r = east(&on);
    on.set_real(r, 6.0).unwrap();
    // Compare at the instants of the grid both masters reach.
    let mut on_grid = std::collections::HashMap::new();
    step_cycle(&mut on, &[0.01], 12.0, |c| {
        on_grid.insert((c.time() * 100.0).round() as i64, reals(c));
    });
    let mut met = 0;
    step_cycle(&mut off, &[0.0137], 12.0, |c| {
        let t = c.time();
        let k = (t * 100.0).round();
        if (t * 100.0 - k).abs() < 1e-7 {
            met += 1;
            assert_eq!(reals(c), on_grid[&(k as i64)], "at {t} s");
        }
    });
    assert!(met >= 1);
    // And the wind did move it: without it the flight differs.
    let mut still = started(&v, Fidelity::RigidBody, |_| {});
    step_to(&mut still, 0.01, 12.0);
    let k = (still.time() * 100.0).round() as i64;
    assert_ne!(reals(&mut still), on_grid[&k]);
}

#[test]
fn a_run_that_ends_inside_a_step_stops_there_with_discard() {
    // The end time off the grid, inside a communication step: the step is computed to the
    // end alone (fmi2Discard), the time is the end's, the outputs the CLI's last state, and
    // the instance is stepped no further.
    let v = Vehicle::paper()
        .unwrap()
        .with_overrides(&[Override::new("simulation.end_s", 1.995)])
        .unwrap();
    let cli = simulate(
        &v,
        &RunOptions {
            fidelity: Fidelity::PointMass,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let last = *cli.samples.iter().rev().find(|s| s.body == 0).unwrap();
    assert_eq!(last.time_s, 1.995);
    let mut c = started(&v, Fidelity::PointMass, |_| {});
    step_to(&mut c, 0.1, 1.9);
    assert!(!c.finished());
    match c.do_step(c.time(), 0.1).unwrap() {
        StepEnd::Ended { at_s, why } => {
            assert_eq!(at_s, 1.995);
            assert!(why.contains("end time"), "{why}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(c.phase(), Phase::Ended);
    assert_eq!(c.time(), 1.995);
    assert!(c.finished());
    let fin = vr(&c, "finished");
    assert!(c.get_boolean(fin).unwrap());
    for (col, x) in [("z_m", last.position_m.z), ("mass_kg", last.mass_kg)] {
        assert_eq!(c.get_real(vr(&c, col)).unwrap(), x, "{col}");
    }
    c.terminate().unwrap();
    // Stepped or given an input after that, it refuses (fmi2Error: the last call but the
    // getters, fmi2Reset and fmi2FreeInstance that FMI 2.0 lets an instance take).
    let ended = || {
        let mut c = started(&v, Fidelity::PointMass, |_| {});
        step_to(&mut c, 0.1, 2.0);
        assert_eq!(c.phase(), Phase::Ended);
        c
    };
    let e = ended().do_step(1.995, 0.1).unwrap_err();
    assert!(e.contains("Ended"), "{e}");
    let mut c = ended();
    let r = vr(&c, "wind_east_m_s");
    let e = c.set_real(r, 1.0).unwrap_err();
    assert!(e.contains("ended"), "{e}");
}

#[test]
fn a_guard_stop_is_a_discard_at_the_guards_time() {
    // The README's case: at 30 s commanding 80° of pitch at once turns the vehicle faster
    // than its 10°/s envelope, and the guard stops the flight. The reference: the same run
    // through the Simulation API.
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        fidelity: Fidelity::RigidBody,
        ..RunOptions::default()
    };
    let mut sim = rocketsim_core::Simulation::new(&v, &opts).unwrap();
    sim.run_until(30.0);
    sim.set_attitude_override(Some([80f64.to_radians(), 0.0, 0.0]))
        .unwrap();
    sim.run_until(60.0);
    let f = sim.flight();
    let guard = f.event("guard_rate").expect("the guard stops it").time_s;
    let mut c = started(&v, Fidelity::RigidBody, |_| {});
    step_to(&mut c, 0.1, 30.0);
    let (p, on) = (vr(&c, "pitch_cmd_deg"), vr(&c, "use_external_attitude"));
    c.set_real(p, 80.0).unwrap();
    c.set_boolean(on, true).unwrap();
    let mut t = c.time();
    let ended = loop {
        match c.do_step(t, 0.0137).unwrap() {
            StepEnd::Done => t += 0.0137,
            StepEnd::Ended { at_s, why } => break (at_s, why),
        }
        assert!(t < 60.0);
    };
    assert_eq!(ended.0, guard);
    assert!(ended.1.contains("body rate"), "{}", ended.1);
    assert!(c.finished() && c.time() == guard);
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
    // Fixed parameters are fixed once stepping; outputs are never set; a seed is not
    // negative, an override is `key=value` (each refusal on an instance of its own: after
    // fmi2Error an instance takes nothing more).
    assert!(c.set_integer(vr(&c, "seed"), 3).is_err());
    let mut c = started(&v, Fidelity::PointMass, |_| {});
    assert!(c.set_real(vr(&c, "x_m"), 3.0).is_err());
    let mut c = CoSimulation::new(v.clone(), Fidelity::PointMass);
    assert!(c.set_integer(vr(&c, "seed"), -1).is_err());
    let mut c = CoSimulation::new(v.clone(), Fidelity::PointMass);
    assert!(
        c.set_string(vr(&c, "overrides"), "segments.payload.dry_mass_kg")
            .is_err()
    );

    let mut bad = CoSimulation::new(v.clone(), Fidelity::PointMass);
    bad.setup_experiment(None).unwrap();
    let o = vr(&bad, "overrides");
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
fn a_step_after_the_end_is_a_discard_that_computes_nothing() {
    // The end on the grid, at a communication point: that step is whole (fmi2OK, `finished`
    // and fmi2Terminated set), the next one can fly nothing (fmi2Discard at the end's time).
    let v = Vehicle::paper()
        .unwrap()
        .with_overrides(&[Override::new("simulation.end_s", 2.0)])
        .unwrap();
    let mut c = started(&v, Fidelity::PointMass, |_| {});
    let fin = vr(&c, "finished");
    assert!(!c.get_boolean(fin).unwrap());
    step_to(&mut c, 0.1, 2.0);
    assert!(c.get_boolean(fin).unwrap() && c.finished());
    let z = c.get_real(vr(&c, "z_m")).unwrap();
    assert_eq!(
        c.do_step(2.0, 0.5).unwrap(),
        StepEnd::Ended {
            at_s: 2.0,
            why: "the run reached its end time, 2 s".into()
        }
    );
    assert_eq!(c.get_real(vr(&c, "z_m")).unwrap(), z);
    assert_eq!(c.time(), 2.0);
    assert_eq!(c.phase(), Phase::Ended);
    c.terminate().unwrap();
    assert_eq!(c.phase(), Phase::Terminated);
    c.reset();
    assert_eq!(c.phase(), Phase::Instantiated);
    assert_eq!(c.time(), -1.0);
}

#[test]
fn a_step_that_is_not_a_step_is_refused_and_changes_nothing() {
    // Each refusal on an instance of its own (after fmi2Error FMI 2.0 lets it take only the
    // getters, a reset and a free): the getters show it where it was.
    let v = Vehicle::paper().unwrap();
    let at_half = || {
        let mut c = started(&v, Fidelity::PointMass, |_| {});
        c.do_step(-1.0, 0.5).unwrap();
        c
    };
    let x = vr(&at_half(), "x_m");
    let before = at_half().get_real(x).unwrap();
    let bad: [(f64, f64, &str); 5] = [
        (-0.4, 0.1, "not where the last step ended"),
        (-0.5, 0.0, "positive"),
        (-0.5, -0.1, "positive"),
        (-0.5, f64::NAN, "positive"),
        (-0.5, f64::INFINITY, "positive"),
    ];
    for (t, h, says) in bad {
        let mut c = at_half();
        let e = c.do_step(t, h).unwrap_err();
        assert!(e.contains(says), "{t} {h}: {e}");
        assert_eq!(c.get_real(x).unwrap(), before);
        assert_eq!(c.time(), -0.5);
    }
    // Within a nanosecond of the grid is on it.
    let mut c = at_half();
    c.do_step(-0.5, 0.02 + 4e-10).unwrap();
    assert_eq!(c.time(), -0.48);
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
    // Off the grid too: the rigid body's state there is the interpolated one a master
    // stepping to it sees.
    let mut off = CoSimulation::new(v.clone(), Fidelity::RigidBody);
    off.setup_experiment(Some(10.005)).unwrap();
    off.enter_initialization().unwrap();
    off.exit_initialization().unwrap();
    assert_eq!(off.time(), 10.005);
    let mut stepped = started(&v, Fidelity::RigidBody, |_| {});
    step_to(&mut stepped, 0.1, 10.0);
    stepped.do_step(10.0, 0.005).unwrap();
    assert_eq!(reals(&mut off), reals(&mut stepped));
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

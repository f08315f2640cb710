//! Events on any column fire (issue [T], defect 2): a condition on every `trajectory.csv`
//! column of the vehicle proper is located where the recorded column crosses its threshold, at
//! every granularity, including those that jump at an event (`thrust_n` and
//! `axial_load_factor` at a burnout) and the flight computer's; a condition that cannot fire is
//! warned of.

mod common;

use common::{G0, load};
use rocketsim::model::run::TRAJECTORY_COLUMNS;
use rocketsim::{Fidelity, Override, RunOptions, Vehicle, simulate};

const GRANULARITIES: [Fidelity; 3] = [
    Fidelity::PointMass,
    Fidelity::RigidBody,
    Fidelity::Multibody,
];

/// NASA's stage 1 in free space (no gravity, no air), pointing up: 17 MN, Isp 360 s, 215 t at
/// ignition, 35 t dry.
fn stage(extra: &str) -> String {
    format!(
        r#"
[vehicle]
name = "stage"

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

#[test]
fn thrust_axial_load_and_mass_conditions_fire_at_their_analytic_times() {
    // In free space the axial load factor is F/(m·g0): it passes 20 g0 when the mass is
    // F/(20 g0) = 86 675 kg, at (215 000 − 86 675)/ṁ = 26.650 s (ṁ = F/(Isp·g0)); the mass
    // passes 100 t at 115 000/ṁ = 23.883 s; at the depletion (t_b = 180 000/ṁ) the thrust and
    // the load fall to zero at once. Before the fix `thrust_n` below 1 N and
    // `axial_load_factor` below 0.5 never fired: they fell there by the depletion's own
    // cut-off, and only a crossing inside a step was looked for, never one an event's action
    // makes.
    let extra = r#"
[[sequence]]
name = "heavy"
when = { quantity = "axial_load_factor", above = 20.0 }

[[sequence]]
name = "light"
when = { quantity = "mass_kg", below = 100000.0 }

[[sequence]]
name = "no_thrust"
when = { quantity = "thrust_n", below = 1.0 }

[[sequence]]
name = "no_load"
when = { quantity = "axial_load_factor", below = 0.5 }

[[sequence]]
name = "after_no_thrust"
after = "no_thrust"
delay_s = 0.5
"#;
    let v = load(&stage(extra));
    let mdot = 17.0e6 / (360.0 * G0);
    let t_b = 180000.0 / mdot;
    let t_heavy = (215000.0 - 17.0e6 / (20.0 * G0)) / mdot;
    let t_light = 115000.0 / mdot;
    for fidelity in GRANULARITIES {
        let f = common::fly_as(&v, fidelity, None, &[]);
        let t = |n: &str| {
            f.event(n)
                .unwrap_or_else(|| panic!("{fidelity:?}: `{n}` never fired"))
                .time_s
        };
        assert!((t("heavy") - t_heavy).abs() < 1e-8, "{fidelity:?}");
        assert!((t("light") - t_light).abs() < 1e-8, "{fidelity:?}");
        let dry = t("stage1_depleted");
        assert!((dry - t_b).abs() < 3e-9, "{fidelity:?}");
        assert_eq!(t("no_thrust"), dry, "{fidelity:?}");
        assert_eq!(t("no_load"), dry, "{fidelity:?}");
        assert!((t("after_no_thrust") - dry - 0.5).abs() < 1e-12);
        // Each fires once, after the depletion's cut-off in the record.
        let order: Vec<&str> = f.events.iter().map(|e| e.name.as_str()).collect();
        let at = |n: &str| order.iter().position(|x| *x == n).unwrap();
        assert!(at("stage1_depleted") < at("no_thrust"), "{order:?}");
        assert_eq!(order.iter().filter(|n| **n == "no_thrust").count(), 1);
    }
}

/// The paper's vehicle from the start (−1 s, held down) to 6 s, every step recorded.
fn paper(fidelity: Fidelity, extra_events: &str) -> (Vehicle, rocketsim::Flight) {
    let (_dir, path) = common::paper_copy(&[(
        "vehicle.toml",
        "[reference]",
        &format!("{extra_events}\n[reference]"),
    )]);
    let v = Vehicle::load(&path)
        .unwrap()
        .with_overrides(&[Override::new("simulation.record_interval_s", 0.01)])
        .unwrap();
    let opts = RunOptions {
        fidelity,
        until_s: Some(6.0),
        ..RunOptions::default()
    };
    let f = simulate(&v, &opts).unwrap();
    (v, f)
}

#[test]
fn a_condition_on_every_column_fires_where_the_recorded_column_crosses() {
    // For each column that moves in the first seconds of the paper's flight (at the rigid body
    // and the multibody with its flight computer; at the point mass without), a threshold
    // half-way across its largest step after lift-off in a first flight. Flown again with a
    // condition on each, every step recorded: each must fire at the end of the first step of
    // its own record that crosses the threshold its way (from not true to true: an edge),
    // where the column then reads the threshold, to its rate times the locating tolerance.
    // Before the fix the flight computer's columns (`pitch_error_deg`, `nav_*`,
    // `cutoff_to_go_m`, ...) were NaN to the conditions, which never fired. A column NaN
    // throughout the run is warned of instead.
    for fidelity in GRANULARITIES {
        let (_, reference) = paper(fidelity, "");
        let samples: Vec<_> = reference.body_samples(0).cloned().collect();
        let mut events = String::new();
        // (event, column, threshold, above)
        let mut expected = Vec::new();
        let mut nan_columns = Vec::new();
        for (c, name) in TRAJECTORY_COLUMNS.iter().enumerate().skip(1) {
            let col: Vec<f64> = samples.iter().map(|s| s.values()[c]).collect();
            if col.iter().all(|x| x.is_nan()) {
                nan_columns.push(*name);
                continue;
            }
            let Some(k) = (0..col.len() - 1)
                .filter(|&k| {
                    // An angle's wrap (±180°, or the NED angles' turn through the vertical)
                    // is a jump a condition sees at once, not a crossing to locate.
                    let wraps = name.ends_with("_deg") && (col[k + 1] - col[k]).abs() > 45.0;
                    // Well inside the flight (to 6 s), as the flight with the conditions
                    // differs a little from this one (its computer hears of each event).
                    (0.3..5.0).contains(&samples[k].time_s)
                        && col[k].is_finite()
                        && col[k + 1].is_finite()
                        && !wraps
                })
                .max_by(|&a, &b| {
                    (col[a + 1] - col[a])
                        .abs()
                        .total_cmp(&(col[b + 1] - col[b]).abs())
                })
                .filter(|&k| (col[k + 1] - col[k]).abs() > 1e-7 * (1.0 + col[k].abs()))
            else {
                continue;
            };
            let x = 0.5 * (col[k] + col[k + 1]);
            let above = col[k + 1] > col[k];
            let ev = format!("on_{name}");
            events.push_str(&format!(
                "[[sequence]]\nname = \"{ev}\"\nwhen = {{ quantity = \"{name}\", {} = {x:?} }}\n",
                if above { "above" } else { "below" }
            ));
            expected.push((ev, c, x, above));
        }
        let least = if fidelity == Fidelity::PointMass {
            30
        } else {
            45
        };
        assert!(expected.len() >= least, "{fidelity:?}: {}", expected.len());
        let (_, f) = paper(fidelity, &events);
        let flown: Vec<_> = f.body_samples(0).cloned().collect();
        let mut fired_count = 0;
        for (ev, c, x, above) in &expected {
            let name = TRAJECTORY_COLUMNS[*c];
            let g = |s: &rocketsim::record::Sample| {
                let v = s.values()[*c];
                if *above { x - v } else { v - x }
            };
            let crossing =
                (0..flown.len() - 1).find(|&j| g(&flown[j]) > 0.0 && g(&flown[j + 1]) <= 0.0);
            // The second flight hears of every added event (the sequencer's messages), so a
            // column that moves by the computer's noise (a navigation error) may not cross the
            // first flight's threshold at all: then the condition must not fire either.
            let Some(fired) = f.event(ev) else {
                assert!(
                    crossing.is_none(),
                    "{fidelity:?}: the condition on `{name}` never fired, though the record crosses it at {} s",
                    flown[crossing.unwrap() + 1].time_s
                );
                continue;
            };
            fired_count += 1;
            let t = fired.time_s;
            let j =
                crossing.unwrap_or_else(|| panic!("{fidelity:?} `{name}`: no crossing recorded"));
            assert_eq!(
                flown[j + 1].time_s,
                t,
                "{fidelity:?} `{name}`: fired at {t}, first recorded crossing in ({}, {}]",
                flown[j].time_s,
                flown[j + 1].time_s
            );
            // The column at the event: within ten times its rate over the locating tolerance
            // (1e-9 s) of the threshold, and its round-off (the geodesic ranges are good to
            // Karney's 15 nm).
            let step = (flown[j + 1].values()[*c] - flown[j].values()[*c]).abs();
            let h = flown[j + 1].time_s - flown[j].time_s;
            let got = flown[j + 1].values()[*c];
            let floor = if name.ends_with("_range_m") {
                2e-8
            } else {
                0.0
            };
            // A column that crossed by a jump fired at the jump, where no value is between:
            // an angle's wrap; the incidence on the pad before lift-off (0 s), of air at rest
            // relative to the vehicle; the flight computer's held columns at its cycle, on
            // the step grid (a crossing inside a step is not on it).
            let on_grid = (t * 100.0 - (t * 100.0).round()).abs() < 1e-6;
            if (name.ends_with("_deg") && step > 45.0) || t < 0.0 || on_grid {
                continue;
            }
            // The multibody's step is not continuous in its length: under a quarter of dt it
            // moves each set as one rigid body, above it rapier solves the joints, and the
            // two differ (2.3e-4 m/s of `vz_m_s` over 2.5 ms for the paper's stack, measured),
            // so a crossing may be located at that switch and read up to that much off: within
            // a few steps' change of the column there.
            let rate_tol = if fidelity == Fidelity::Multibody {
                3.0 * step
            } else {
                step * 1e-9 / h.max(1e-9) * 10.0
            };
            assert!(
                (got - x).abs() <= rate_tol + 1e-12 * x.abs().max(1.0) + floor,
                "{fidelity:?} `{name}`: {got} at {t} vs {x}"
            );
        }
        assert!(
            fired_count >= least,
            "{fidelity:?}: {fired_count} conditions fired"
        );
        // The columns NaN throughout: a condition on one of them never fires, and the run
        // says so before it flies.
        for name in &nan_columns {
            let text = format!(
                "[[sequence]]\nname = \"on_nan\"\nwhen = {{ quantity = \"{name}\", above = 0.0 }}\n"
            );
            let (_dir, path) = common::paper_copy(&[(
                "vehicle.toml",
                "[reference]",
                &format!("{text}\n[reference]"),
            )]);
            let v = Vehicle::load(&path).unwrap();
            let sim = rocketsim::sim::Simulation::new(
                &v,
                &RunOptions {
                    fidelity,
                    ..RunOptions::default()
                },
            )
            .unwrap();
            assert!(
                sim.warnings()
                    .iter()
                    .any(|w| w.contains("on_nan") && w.contains(name)),
                "{fidelity:?} `{name}`: {:?}",
                sim.warnings()
            );
        }
    }
}

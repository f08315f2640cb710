//! The mass interpolating block: a segment's mass properties tabulated against the propellant
//! its tanks have given up. The paper vehicle, with each tanked segment's own tank-derived
//! mass properties tabulated from a first flight every 0.5 s, flies the tank flight again
//! within the interpolation's error; and a table that cannot be is refused with its file, line
//! and column.

mod common;

use rocketsim::{Fidelity, RunOptions, Simulation, Vehicle, simulate};

fn opts(fidelity: Fidelity) -> RunOptions {
    RunOptions {
        fidelity,
        ..RunOptions::default()
    }
}

/// The propellant per tank every 0.5 s of a flight of `v` to its cut-off.
fn propellant_history(v: &Vehicle) -> Vec<Vec<f64>> {
    let mut sim = Simulation::new(v, &opts(Fidelity::RigidBody)).unwrap();
    let mut out = vec![sim.propellant().to_vec()];
    let mut t = 0.0;
    while !sim.is_finished() {
        t += 0.5;
        sim.run_until(t);
        out.push(sim.propellant().to_vec());
    }
    out
}

/// The paper vehicle's directory with every tanked segment's mass properties tabulated from
/// `history` (their tanks keep their geometry, for the level sensors, but no longer give the
/// mass properties); and, per such segment, its table's nodes.
fn tabulated_paper(history: &[Vec<f64>]) -> (common::Scratch, std::path::PathBuf) {
    let v = Vehicle::paper().unwrap();
    let (scratch, path) = common::paper_copy(&[]);
    let mut file: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let segments = file["segments"].as_table_mut().unwrap();
    for (s, seg) in v.segments.iter().enumerate() {
        let tanks: Vec<usize> = (0..v.tanks.len())
            .filter(|&i| v.tanks[i].segment == s)
            .collect();
        if tanks.is_empty() {
            continue;
        }
        let mut csv = String::from(
            "consumed_kg,mass_kg,cg_x_m,cg_y_m,cg_z_m,ixx_kg_m2,iyy_kg_m2,izz_kg_m2,ixy_kg_m2,ixz_kg_m2,iyz_kg_m2\n",
        );
        let mut last = -1.0;
        for p in history {
            let consumed: f64 = tanks
                .iter()
                .map(|&i| v.tanks[i].initial_propellant_kg - p[i].max(0.0))
                .sum();
            if consumed <= last {
                continue; // not burning: the same row again
            }
            last = consumed;
            let m = v.segment_mass_properties(s, p);
            let i = m.inertia_kg_m2;
            csv.push_str(&format!(
                "{consumed:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                m.mass_kg,
                m.cg_m.x,
                m.cg_m.y,
                m.cg_m.z,
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)]
            ));
        }
        let name = format!("mass_{}.csv", seg.name);
        scratch.write(&name, &csv);
        let t = segments[&seg.name].as_table_mut().unwrap();
        for k in ["dry_mass_kg", "dry_cg_m", "dry_inertia_kg_m2"] {
            t.remove(k);
        }
        let mut table = toml::Table::new();
        table.insert("table".into(), name.into());
        let names: Vec<toml::Value> = tanks
            .iter()
            .map(|&i| v.tanks[i].name.clone().into())
            .collect();
        table.insert("consumed".into(), names.into());
        t.insert("mass_table".into(), table.into());
    }
    scratch.write("vehicle.toml", &toml::to_string(&file).unwrap());
    (scratch, path)
}

#[test]
fn the_paper_tabulated_from_its_own_flight_flies_that_flight_within_the_interpolations_error() {
    let tanks = Vehicle::paper().unwrap();
    let history = propellant_history(&tanks);
    let (_s, path) = tabulated_paper(&history);
    let table = Vehicle::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        table
            .segments
            .iter()
            .filter(|s| s.mass_table.is_some())
            .count()
            == 6
    );
    let summary = table.summary();
    assert!(summary.contains("core mass table:"), "{summary}");

    // The interpolation's error, at every midpoint between two nodes, against the tank model
    // there: the mass is linear in what is consumed, so exact; the centre of mass and the
    // inertia bend with the slug's height (h = m/k), and a chord over Δ kg misses a smooth
    // f by Δ²/8·f'' at its middle (to O(Δ⁴)), f'' the tank model's own, by a central
    // difference there. Each component is held to that bound (5 % and 1e-12 relative for the
    // higher orders and the round-off).
    let (mut cg_err, mut rel_i_err) = (0.0f64, 0.0f64);
    for w in history.windows(2) {
        let mid: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| 0.5 * (a + b)).collect();
        for (s, seg) in table.segments.iter().enumerate() {
            let Some(t) = &seg.mass_table else { continue };
            let delta = t.consumed_kg(&w[1]) - t.consumed_kg(&w[0]);
            if delta <= 0.0 {
                continue;
            }
            // The exact properties a fraction `f` of the interval further on.
            let at = |f: f64| {
                let p: Vec<f64> = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + (b - a) * (0.5 + f))
                    .collect();
                tanks.segment_mass_properties(s, &p)
            };
            let (lo, mid_exact, hi) = (at(-0.01), at(0.0), at(0.01));
            let d2 = |g: &dyn Fn(&rocketsim::parts::MassProperties) -> f64| {
                (g(&lo) - 2.0 * g(&mid_exact) + g(&hi)) / (0.01 * 0.01)
            };
            let tab = table.segment_mass_properties(s, &mid);
            assert!((mid_exact.mass_kg - tab.mass_kg).abs() <= 1e-9 * tab.mass_kg);
            let mut comps: Vec<(f64, f64, f64)> = Vec::new();
            for k in 0..3 {
                comps.push((
                    mid_exact.cg_m[k],
                    tab.cg_m[k],
                    d2(&|p: &rocketsim::parts::MassProperties| p.cg_m[k]),
                ));
            }
            for (r, c) in [(0, 0), (1, 1), (2, 2)] {
                comps.push((
                    mid_exact.inertia_kg_m2[(r, c)],
                    tab.inertia_kg_m2[(r, c)],
                    d2(&|p: &rocketsim::parts::MassProperties| p.inertia_kg_m2[(r, c)]),
                ));
            }
            for (exact, tabulated, second) in comps {
                // `second` is per (interval)², so the chord's error at the middle is second/8.
                let bound = (second / 8.0).abs() * 1.05 + 1e-12 * exact.abs().max(1.0);
                assert!(
                    (tabulated - exact).abs() <= bound,
                    "{}: {tabulated} vs {exact} (bound {bound}) over {delta} kg",
                    seg.name
                );
            }
            cg_err = cg_err.max((mid_exact.cg_m - tab.cg_m).norm());
            rel_i_err = rel_i_err.max(
                (mid_exact.inertia_kg_m2 - tab.inertia_kg_m2).norm()
                    / mid_exact.inertia_kg_m2.norm(),
            );
        }
    }
    // What the flights below then see: under a millimetre, and a few 1e-4 of the inertia.
    assert!(cg_err < 2e-3 && rel_i_err < 5e-4, "{cg_err} m, {rel_i_err}");
    eprintln!(
        "interpolation: centre of mass within {cg_err:.2e} m, inertia within {rel_i_err:.2e}"
    );

    // At point mass only the mass flies: it is exact, so the flights agree to the adaptive
    // steps' error control.
    let a = simulate(&tanks, &opts(Fidelity::PointMass)).unwrap();
    let b = simulate(&table, &opts(Fidelity::PointMass)).unwrap();
    let (ca, cb) = (a.cutoff().unwrap(), b.cutoff().unwrap());
    eprintln!(
        "point mass: cut-off {:.3e} m, {:.3e} m/s apart",
        (ca.position_m - cb.position_m).norm(),
        (ca.velocity_m_s - cb.velocity_m_s).norm()
    );
    assert!(
        (ca.position_m - cb.position_m).norm() < 1e-3,
        "{:?}",
        ca.position_m - cb.position_m
    );
    assert!((ca.velocity_m_s - cb.velocity_m_s).norm() < 1e-6);

    // At rigid body the centre of mass and the inertia enter the attitude's closed loop,
    // whose quantised commands grow any difference to the round-off floor
    // (scripts/roundoff_floor.py: 1-ulp changes of a dry mass move the cut-off by up to
    // 0.33 m and 0.039 m/s): the interpolation's millimetres stay below it.
    for fidelity in [Fidelity::RigidBody, Fidelity::Multibody] {
        let o = RunOptions {
            until_s: Some(125.0),
            ..opts(fidelity)
        };
        let a = simulate(&tanks, &o).unwrap();
        let b = simulate(&table, &o).unwrap();
        let (ca, cb) = (a.cutoff().unwrap(), b.cutoff().unwrap());
        let (dr, dv) = (
            (ca.position_m - cb.position_m).norm(),
            (ca.velocity_m_s - cb.velocity_m_s).norm(),
        );
        eprintln!("{fidelity:?}: cut-off {dr:.3} m, {dv:.4} m/s apart");
        assert!(dr < 1.0 && dv < 0.08, "{fidelity:?}: {dr} m, {dv} m/s");
        assert_eq!(
            a.events.iter().map(|e| &e.name).collect::<Vec<_>>(),
            b.events.iter().map(|e| &e.name).collect::<Vec<_>>()
        );
    }
}

/// A stage whose mass properties are tabulated (NASA's form: full and empty, linear between),
/// its tank with no geometry; `{table}` is replaced by the mass table's text.
const STAGE: &str = r#"[vehicle]
name = "tabulated"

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
end_s = 100.0
record_interval_s = 0.1

[segments.stage]
length_m = 20.0
mass_table = { table = "mass.csv", consumed = ["main"] }

[tanks.fuel]
segment = "stage"
propellant_kg = 8000.0

[engine_types.motor]
thrust_vac_n = 300000.0
isp_vac_s = 300.0

[engines.main]
type = "motor"
segment = "stage"
tank = "fuel"

[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["main"]
"#;

const MASS: &str = "# full, then empty\nconsumed_kg,mass_kg,cg_x_m,cg_y_m,cg_z_m,ixx_kg_m2,iyy_kg_m2,izz_kg_m2\n0,10000,8,0,0,4000,300000,300000\n8000,2000,12,0,0,1000,60000,60000\n";

fn stage(
    mass_csv: &str,
    edit: Option<(&str, &str)>,
) -> (common::Scratch, Result<Vehicle, rocketsim::InputErrors>) {
    let s = common::Scratch::new();
    s.write("mass.csv", mass_csv);
    let text = match edit {
        Some((a, b)) => {
            assert!(STAGE.contains(a), "{a}");
            STAGE.replace(a, b)
        }
        None => STAGE.to_string(),
    };
    let p = s.write("vehicle.toml", &text);
    let v = Vehicle::load(&p);
    (s, v)
}

#[test]
fn a_tabulated_stage_burns_by_the_rocket_equation_with_the_tables_centre_of_mass() {
    let (_s, v) = stage(MASS, None);
    let v = v.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v.initial_mass_kg(), 10000.0);
    let o = RunOptions {
        fidelity: Fidelity::RigidBody,
        ..RunOptions::default()
    };
    let f = simulate(&v, &o).unwrap();
    // Depletion of 8000 kg at ṁ = F/(Isp g0).
    let mdot = 300000.0 / (300.0 * 9.80665);
    let burnout = 8000.0 / mdot;
    let ev = f.event("fuel_depleted").expect("depletion");
    assert!(
        (ev.time_s - burnout).abs() < 1e-6,
        "{} vs {burnout}",
        ev.time_s
    );
    // In free space, along its axis: Δv = Isp g0 ln(m0/m1) (the table's mass is the propellant's).
    let end = f.samples.iter().rev().find(|s| s.body == 0).unwrap();
    let dv = 300.0 * 9.80665 * (10000.0f64 / 2000.0).ln();
    assert!(
        (end.velocity_m_s.norm() - dv).abs() < 1e-3 * dv,
        "{} vs {dv}",
        end.velocity_m_s.norm()
    );
    assert!((end.mass_kg - 2000.0).abs() < 1e-6);
    // Half-way through the burn the table gives the centre of mass and inertia half-way.
    let half = v.segment_mass_properties(0, &[4000.0]);
    assert!(
        (half.cg_m.x - 10.0).abs() < 1e-12 && (half.inertia_kg_m2[(1, 1)] - 180000.0).abs() < 1e-6
    );
    // The validate summary shows it.
    assert!(
        v.summary()
            .contains("stage mass table: 2 rows against the propellant of fuel consumed"),
        "{}",
        v.summary()
    );
}

/// The errors of loading the stage with `mass_csv` (and `edit` to the file).
fn refused(mass_csv: &str, edit: Option<(&str, &str)>) -> Vec<rocketsim::InputError> {
    match stage(mass_csv, edit).1 {
        Ok(_) => panic!("should have been refused"),
        Err(e) => e.0,
    }
}

fn says(errs: &[rocketsim::InputError], file: &str, line: Option<usize>, key: &str, what: &str) {
    assert!(
        errs.iter().any(|e| e.file.ends_with(file)
            && e.line == line
            && e.key.as_deref() == Some(key)
            && e.message.contains(what)),
        "expected {file}:{line:?}: {key}: {what} among {:#?}",
        errs.iter().map(|e| e.to_string()).collect::<Vec<_>>()
    );
}

#[test]
fn a_table_that_cannot_be_is_refused_with_its_file_line_and_column() {
    let row = |r: &str| MASS.replace("8000,2000,12,0,0,1000,60000,60000", r);
    // The abscissa must increase (line 4 is the second row).
    says(
        &refused(&row("0,2000,12,0,0,1000,60000,60000"), None),
        "mass.csv",
        Some(4),
        "consumed_kg",
        "increase strictly",
    );
    // It starts full.
    says(
        &refused(&MASS.replace("\n0,10000", "\n5,10000"), None),
        "mass.csv",
        Some(3),
        "consumed_kg",
        "must start at 0",
    );
    // A negative mass.
    says(
        &refused(&row("8000,-2,12,0,0,1000,60000,60000"), None),
        "mass.csv",
        Some(4),
        "mass_kg",
        "positive mass",
    );
    // An inertia that breaks the triangle inequality (1000 + 60000 < 100000 … about x).
    says(
        &refused(&row("8000,2000,12,0,0,130000,60000,60000"), None),
        "mass.csv",
        Some(4),
        "ixx_kg_m2",
        "triangle inequality",
    );
    // Not positive definite.
    says(
        &refused(&row("8000,2000,12,0,0,-1,60000,60000"), None),
        "mass.csv",
        Some(4),
        "ixx_kg_m2",
        "must be positive",
    );
    // A centre of mass outside the segment's 20 m.
    says(
        &refused(&row("8000,2000,25,0,0,1000,60000,60000"), None),
        "mass.csv",
        Some(4),
        "cg_x_m",
        "outside the segment's length",
    );
    // More consumed than the tanks hold.
    let e = refused(&row("9000,1000,12,0,0,1000,60000,60000"), None);
    assert!(
        e.iter().any(
            |e| e.key.as_deref() == Some("segments.stage.mass_table.table")
                && e.message.contains("past the 8000 kg")
        ),
        "{e:?}"
    );
    // A column missing.
    let no_izz: String = MASS
        .lines()
        .map(|l| match l.rsplit_once(',') {
            Some((head, _)) if !l.starts_with('#') => format!("{head}\n"),
            _ => format!("{l}\n"),
        })
        .collect();
    let e = refused(&no_izz, None);
    assert!(
        e.iter().any(|e| e.key.as_deref() == Some("izz_kg_m2")),
        "{e:?}"
    );
    // An unknown tank or engine.
    let e = refused(
        MASS,
        Some(("consumed = [\"main\"]", "consumed = [\"mian\"]")),
    );
    assert!(
        e.iter().any(|e| e
            .message
            .contains("unknown tank or engine `mian` (known: fuel, main)")),
        "{e:?}"
    );
    // Both the table and the dry mass properties.
    let e = refused(
        MASS,
        Some(("length_m = 20.0", "length_m = 20.0\ndry_mass_kg = 5.0")),
    );
    assert!(e.iter().any(|e| e.message.contains("not both")), "{e:?}");
    // Neither.
    let e = refused(
        MASS,
        Some((
            "mass_table = { table = \"mass.csv\", consumed = [\"main\"] }",
            "",
        )),
    );
    assert!(
        e.iter().any(|e| e.message.contains("or a mass_table")),
        "{e:?}"
    );
    // A level sensor on a tank without geometry.
    let e = refused(
        MASS,
        Some((
            "propellant_kg = 8000.0",
            "propellant_kg = 8000.0\nlevel_sensor_m = 0.1",
        )),
    );
    assert!(
        e.iter().any(|e| e
            .message
            .contains("a level sensor needs the tank's geometry")),
        "{e:?}"
    );
}

//! `validate` on geometry (issue [T], defect 8): a tank outside its segment, a gap or an
//! overlap between stacked segments and a centre of mass outside the stack are warned of, and
//! each stack's mass, centre of mass and inertia are printed at the start and at each event
//! that changes them — here against NASA's published mass properties of its two-stage rocket.

use rocketsim::{Override, Vehicle};

fn nasa_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vehicles/nasa_tsto/vehicle.toml")
}

fn nasa(sets: &[(&str, toml::Value)]) -> Vehicle {
    let o: Vec<Override> = sets
        .iter()
        .map(|(k, v)| Override::new(*k, v.clone()))
        .collect();
    Vehicle::from_source(&rocketsim::model::Source::file(nasa_path()), &o).unwrap()
}

fn array(x: [f64; 3]) -> toml::Value {
    toml::Value::Array(x.iter().map(|v| toml::Value::Float(*v)).collect())
}

#[test]
fn the_stacks_mass_properties_at_each_event_are_nasas_published_ones() {
    // NASA's two-stage model (twostage_inertia.dml) publishes the mass, the centre of mass
    // (from the nose: 35 m long stacked, stage 2 10 m) and I_xx at lift-off, stage-1 burnout,
    // stage-2 ignition and stage-2 burnout. The declared file reproduces them: the timeline of
    // the burns alone places the depletions at m_p/ṁ (37.381 s, then 96.79 s of coast to the
    // staging and 61.194 s of stage 2), and the masses are exact, the centres to the 1 mm the
    // declaration was rounded to, I_xx (solid cylinders of 1.5 m radius) to 1e-9. (NASA's I_yy
    // are about other points and do not compare.)
    let v = nasa(&[]);
    let line = v.stack_timeline();
    let names: Vec<Option<&str>> = line.iter().map(|i| i.event.as_deref()).collect();
    assert_eq!(
        names,
        [
            None,
            Some("stage1_depleted"),
            Some("staging"),
            Some("stage2_depleted")
        ]
    );
    let mdot1 = 17.0e6 / (360.0 * 9.80665);
    let mdot2 = 5.0e6 / (390.0 * 9.80665);
    let t_b1 = 180000.0 / mdot1;
    let times = [0.0, t_b1, t_b1 + 96.79, t_b1 + 96.79 + 80000.0 / mdot2];
    // (mass kg, centre from the nose m, I_xx kg·m²), NASA's.
    let published = [
        (314000.0, 16.91879, 353250.0),
        (134000.0, 9.421642, 150750.0),
        (99000.0, 4.79798, 111375.0),
        (19000.0, 3.947368, 21375.0),
    ];
    // The nose, stage 2's top, is 35 m above stage 1's base in the stack frame throughout.
    let nose = 35.0;
    for (k, at) in line.iter().enumerate() {
        assert!((at.time_s - times[k]).abs() < 1e-3, "{k}: {}", at.time_s);
        let mp = v.stack_mass_properties(&at.sets[0], &at.propellant_kg);
        let (m, from_nose, ixx) = published[k];
        assert!((mp.mass_kg - m).abs() < 1e-6, "{k}: {}", mp.mass_kg);
        assert!(
            (nose - mp.cg_m.x - from_nose).abs() < 1e-3,
            "{k}: {}",
            nose - mp.cg_m.x
        );
        assert!((mp.inertia_kg_m2[(0, 0)] / ixx - 1.0).abs() < 1e-9, "{k}");
    }
    // The staging leaves stage 1 behind: a spent body of its dry 35 t.
    assert_eq!(line[2].sets.len(), 2);
    let spent = v.stack_mass_properties(&line[2].sets[1], &line[2].propellant_kg);
    assert!((spent.mass_kg - 35000.0).abs() < 1e-9);
    // `validate` prints them, and a vehicle without a description no dangling dash.
    let text = v.summary();
    assert!(text.contains("at `staging`, 134.171 s"), "{text}");
    assert!(
        text.contains("vehicle  [stage2]  99000.0 kg  cg (30.202, 0.000, 0.000)"),
        "{text}"
    );
    let bare = nasa(&[("vehicle.description", toml::Value::String(String::new()))]);
    assert!(
        bare.summary().starts_with("vehicle   nasa-tsto\n"),
        "{}",
        bare.summary()
    );
    assert!(
        v.geometry_warnings().is_empty(),
        "{:?}",
        v.geometry_warnings()
    );
    // The paper's vehicle too: nothing to say of its geometry, and its stage 1 cut off by
    // the level sensors at the 62.73 s its flights show.
    let paper = Vehicle::paper().unwrap();
    assert!(
        paper.geometry_warnings().is_empty(),
        "{:?}",
        paper.geometry_warnings()
    );
    let cut = paper.stack_timeline();
    let cut = cut
        .iter()
        .find(|i| i.event.as_deref() == Some("stage1_cutoff"))
        .unwrap();
    assert!((cut.time_s - 62.73).abs() < 5e-3, "{}", cut.time_s);
}

#[test]
fn geometry_that_cannot_be_is_warned_of() {
    // The issue's: a tank outside its segment, a 15 m gap between the stages; and an overlap,
    // a centre of mass outside the stack. Before the fix `validate` said `ok` to all of them.
    let said = |v: &Vehicle, words: &[&str]| {
        let w = v.warnings();
        assert!(
            w.iter().any(|w| words.iter().all(|x| w.contains(x))),
            "{words:?} in {w:?}"
        );
    };
    let v = nasa(&[("tanks.stage1.bottom_m", array([20.0, 0.0, 0.0]))]);
    said(
        &v,
        &["tank `stage1`", "20.000 m to 45.000 m", "does not fit"],
    );
    let v = nasa(&[("tanks.stage2.radius_m", toml::Value::Float(1.6))]);
    said(
        &v,
        &["tank `stage2`", "1.600 m from the axis", "does not fit"],
    );
    let v = nasa(&[("segments.stage2.origin_m", array([40.0, 0.0, 0.0]))]);
    said(
        &v,
        &[
            "segment `stage2`",
            "15.000 m above the top of `stage1`",
            "gap",
        ],
    );
    let v = nasa(&[("segments.stage2.origin_m", array([24.0, 0.0, 0.0]))]);
    said(
        &v,
        &["segment `stage2`", "1.000 m below the top", "overlap"],
    );
    let v = nasa(&[("segments.stage2.dry_cg_m", array([40.0, 0.0, 0.0]))]);
    said(
        &v,
        &["centre of mass of [stage2] with its tanks empty", "outside"],
    );
    // Side by side: the paper's boosters touch the core (2.8 m = 1.675 + 1.125): nothing; one
    // moved in by 10 cm overlaps it.
    let (_dir, path) = paper_with("origin_m = [0.0, 2.8, 0.0]", "origin_m = [0.0, 2.7, 0.0]");
    let v = Vehicle::load(path).unwrap();
    said(
        &v,
        &[
            "segment `booster_1`",
            "2.700 m off the axis of `core`",
            "overlap",
        ],
    );
}

fn paper_with(find: &str, replace: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        let mut text = std::fs::read_to_string(e.path()).unwrap();
        if e.file_name() == "vehicle.toml" {
            assert!(text.contains(find));
            text = text.replacen(find, replace, 1);
        }
        std::fs::write(dir.path().join(e.file_name()), text).unwrap();
    }
    let p = dir.path().join("vehicle.toml");
    (dir, p)
}

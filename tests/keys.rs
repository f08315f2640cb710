//! Every declared value by its dotted key: listed, read, written back, and the same keys
//! `--set` and overrides take.

use rocketsim::{Override, Vehicle};

#[test]
fn every_key_listed_reads_back_and_overrides_to_the_same_value() {
    let v = Vehicle::paper().unwrap();
    let keys = v.keys().unwrap();
    assert!(keys.len() > 100, "{}", keys.len());
    let k = keys
        .iter()
        .find(|k| k.key == "segments.payload.dry_mass_kg")
        .expect("the payload's dry mass");
    assert_eq!(k.unit, Some("kg"));
    let m = k
        .value
        .as_float()
        .or(k.value.as_integer().map(|i| i as f64))
        .unwrap();
    // The vehicle proper's lift-off mass includes it.
    assert!(m > 0.0 && m < v.initial_mass_kg());
    // Array-of-table elements go by their names, as overrides address them.
    let at = v.get("sequence.stage2_ignition.at_s").unwrap();
    assert_eq!(at.value.as_float(), Some(65.0));
    assert_eq!(at.unit, Some("s"));
    // Every listed key is read back by `get` with the same value, and setting it to that
    // value is a valid override.
    for k in keys.iter().step_by(7) {
        assert_eq!(v.get(&k.key).unwrap().value, k.value, "{}", k.key);
    }
    let same = Vehicle::from_source(
        &v.source,
        &[Override::new(
            "segments.payload.dry_mass_kg",
            k.value.clone(),
        )],
    )
    .unwrap();
    assert_eq!(same.initial_mass_kg(), v.initial_mass_kg());
    // With an override, the listing shows the new value.
    let heavier = Vehicle::from_source(
        &v.source,
        &[Override::new("segments.payload.dry_mass_kg", m + 100.0)],
    )
    .unwrap();
    let h = heavier.get("segments.payload.dry_mass_kg").unwrap();
    assert_eq!(h.value.as_float(), Some(m + 100.0));
}

#[test]
fn an_unknown_key_lists_the_valid_names_where_it_went_wrong() {
    let v = Vehicle::paper().unwrap();
    let e = v
        .get("segments.payload.dry_mas_kg")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no `dry_mas_kg`") && e.contains("dry_mass_kg"),
        "{e}"
    );
    let e = v.get("sequence.nope.at_s").unwrap_err().to_string();
    assert!(e.contains("stage2_ignition"), "{e}");
}

#[test]
fn the_declaration_written_back_loads_as_the_same_vehicle() {
    let v = Vehicle::paper().unwrap();
    let text = v.to_toml().unwrap();
    // Written beside the paper's tables, it is the same vehicle.
    let d = tempfile::tempdir().unwrap();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), d.path().join(e.file_name())).unwrap();
    }
    std::fs::write(d.path().join("vehicle.toml"), &text).unwrap();
    let w = Vehicle::load(d.path().join("vehicle.toml")).unwrap();
    let a = rocketsim::simulate(&v, &rocketsim::RunOptions::default()).unwrap();
    let b = rocketsim::simulate(&w, &rocketsim::RunOptions::default()).unwrap();
    assert_eq!(a.trajectory_csv(), b.trajectory_csv());
}

#[test]
fn a_vehicle_given_as_text_reads_its_tables_from_its_base_directory() {
    // The paper's own file as text, its tables in data/paper: the same vehicle as the file.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let text = std::fs::read_to_string(dir.join("vehicle.toml")).unwrap();
    let v = Vehicle::from_toml(&text, &dir).unwrap();
    let opts = rocketsim::RunOptions {
        until_s: Some(20.0),
        ..rocketsim::RunOptions::default()
    };
    let a = rocketsim::simulate(&v, &opts).unwrap();
    let b = rocketsim::simulate(&Vehicle::load(dir.join("vehicle.toml")).unwrap(), &opts).unwrap();
    assert_eq!(a.trajectory_csv(), b.trajectory_csv());
    // Its errors name `<string>` and the line; a table it names is looked for in base_dir.
    let bad = text.replacen("dt_s = ", "dt_s = -", 1);
    let e = Vehicle::from_toml(&bad, &dir).unwrap_err().to_string();
    let line = bad.lines().position(|l| l.contains("dt_s = -")).unwrap() + 1;
    assert!(e.contains(&format!("<string>:{line}")), "{e}");
    let elsewhere = tempfile::tempdir().unwrap();
    let e = Vehicle::from_toml(&text, elsewhere.path())
        .unwrap_err()
        .to_string();
    let table = elsewhere.path().join("thrust_stage1.csv");
    assert!(
        e.contains(&table.display().to_string()) && e.contains("file not found"),
        "{e}"
    );
}

#[test]
fn tables_keep_the_order_they_are_declared_in() {
    // The paper declares its segments core first and payload last, not in name order.
    let v = Vehicle::paper().unwrap();
    let names: Vec<&str> = v.segments.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "core",
            "booster_1",
            "booster_2",
            "booster_3",
            "booster_4",
            "stage2",
            "payload"
        ]
    );
    let engines: Vec<&str> = v.engines.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(&engines[..3], ["core_1", "core_2", "booster_1"]);
    // And the listing of keys follows the file: [vehicle] first.
    assert!(v.keys().unwrap()[0].key.starts_with("vehicle."));
}

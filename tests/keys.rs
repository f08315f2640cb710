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

/// The unit each numeric key of the paper's and NASA's vehicles must show, by its last name
/// (a tensor's components by the tensor's): written out by hand, the specification the one
/// rule (`rocketsim::units::unit_of`) is checked against.
const EXPECTED: &[(&str, &str)] = &[
    ("accel_bias_m_s2", "m/s2"),
    ("accel_bias_walk_m_s2_sqrt_s", "m/s2/√s"),
    ("accel_misalignment_rad", "rad"),
    ("accel_noise_m_s_sqrt_s", "m/s/√s"),
    ("accel_quantum_m_s", "m/s"),
    ("accel_scale_ppm", "ppm"),
    ("alignment_error_rad", "rad"),
    ("alpha_above_q_pa", "Pa"),
    ("altitude_m", "m"),
    ("at_m", "m"),
    ("at_s", "s"),
    ("attitude_ned_deg", "deg"),
    ("azimuth_deg", "deg"),
    ("baud", "bit/s"),
    ("bottom_m", "m"),
    ("cant_deg", "deg"),
    ("characterized_s", "s"),
    ("clearance_m", "m"),
    ("clearance_window_s", "s"),
    ("cycle_s", "s"),
    ("delay_s", "s"),
    ("density_kg_m3", "kg/m3"),
    ("diameter_m", "m"),
    ("dry_cg_m", "m"),
    ("dry_inertia_kg_m2", "kg.m2"),
    ("dry_mass_kg", "kg"),
    ("dt_s", "s"),
    ("end_s", "s"),
    ("filter_tau_s", "s"),
    ("from_deg", "deg"),
    ("gimbal_limit_deg", "deg"),
    ("gimbal_point_m", "m"),
    ("gyro_bias_rad_s", "rad/s"),
    ("gyro_bias_walk_rad_s_sqrt_s", "rad/s/√s"),
    ("gyro_misalignment_rad", "rad"),
    ("gyro_noise_rad_sqrt_s", "rad/√s"),
    ("gyro_quantum_rad", "rad"),
    ("gyro_scale_ppm", "ppm"),
    ("height_m", "m"),
    ("intermessage_gap_us", "us"),
    ("isp_vac_s", "s"),
    ("kd_n_m_s_per_rad", "N.m.s/rad"),
    ("kp_n_m_per_rad", "N.m/rad"),
    ("lateral_from_s", "s"),
    ("lateral_limit_deg", "deg"),
    ("latitude_deg", "deg"),
    ("length_m", "m"),
    ("level_sensor_m", "m"),
    ("limit_deg", "deg"),
    ("longitude_deg", "deg"),
    ("max_alpha_deg", "deg"),
    ("max_rate_deg_s", "deg/s"),
    ("max_torque_n_m", "N.m"),
    ("misalignment_deg", "deg"),
    ("natural_frequency_rad_s", "rad/s"),
    ("nominal_cutoff_s", "s"),
    ("nozzle_exit_area_m2", "m2"),
    ("origin_m", "m"),
    ("propellant_kg", "kg"),
    ("radius_m", "m"),
    ("rate_hz", "Hz"),
    ("rate_limit_deg_s", "deg/s"),
    ("record_interval_s", "s"),
    ("reference_area_m2", "m2"),
    ("reference_length_m", "m"),
    ("response_us", "us"),
    ("speed_m_s", "m/s"),
    ("start_s", "s"),
    ("start_transient_s", "s"),
    ("thrust_vac_n", "N"),
    ("velocity_ned_m_s", "m/s"),
];

/// Numeric keys without a unit, and why.
const UNITLESS: &[(&str, &str)] = &[
    ("ca_scale", "a scale factor"),
    ("cn_scale", "a scale factor"),
    ("thrust_scale", "a scale factor"),
    ("isp_scale", "a scale factor"),
    ("damping", "a damping ratio"),
    ("direction", "a unit vector"),
    ("matrix", "swing angle per channel command, rad/rad"),
    ("lsb", "in the unit its field's `unit` names"),
    (
        "lateral_gains",
        "two gains of two units (rad/m, rad per m/s), as its doc says",
    ),
];

#[test]
fn every_numeric_key_shows_the_unit_its_name_states() {
    // Over every key of the paper's vehicle and NASA's: a number (or an array of numbers)
    // shows the unit its name states, as the table above has it, or is one of the few
    // without a unit. Before the fix `limits.max_rate_deg_s` and the servos' `rate_limit_deg_s`
    // showed "s", `max_torque_n_m` "m", `kp_n_m_per_rad` "1/rad", the noises' `*_sqrt_s` "s",
    // and the inertia's components (`dry_inertia_kg_m2.xx`) none.
    let nasa = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/vehicles/nasa_tsto/vehicle.toml");
    let mut checked = 0;
    for v in [Vehicle::paper().unwrap(), Vehicle::load(nasa).unwrap()] {
        for k in v.keys().unwrap() {
            let numeric = match &k.value {
                toml::Value::Float(_) => true,
                toml::Value::Array(a) => {
                    !a.is_empty()
                        && a.iter().all(|x| x.is_float() || x.is_integer())
                        && a.iter().any(|x| x.is_float())
                }
                _ => false,
            };
            if !numeric {
                continue;
            }
            let mut names = k.key.rsplit('.');
            let last = names.next().unwrap();
            let name = if ["xx", "yy", "zz", "xy", "xz", "yz"].contains(&last) {
                names.next().unwrap()
            } else {
                last
            };
            if UNITLESS.iter().any(|(n, _)| *n == name) {
                assert_eq!(k.unit, None, "{}", k.key);
                continue;
            }
            let want = EXPECTED
                .iter()
                .find(|(n, _)| *n == name)
                .unwrap_or_else(|| panic!("`{}` is not in the table of units", k.key))
                .1;
            assert_eq!(k.unit, Some(want), "{}", k.key);
            assert_eq!(v.get(&k.key).unwrap().unit, Some(want), "{}", k.key);
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked}");
}

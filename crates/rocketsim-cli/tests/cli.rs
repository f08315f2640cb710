//! The `rocketsim` command as a user runs it: output, exit codes and files.

use std::process::{Command, Output};

/// The paper vehicle's file in the repository.
const PAPER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/vehicle.toml");

fn rocketsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .args(args)
        .output()
        .expect("run rocketsim")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_prints_table_2_events_and_the_cutoff_point() {
    // From a directory with no data/ in it: the paper vehicle is compiled in.
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .arg("run")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for t in ["t = 30 s", "t = 60 s", "t = 90 s", "t = 120 s"] {
        assert!(out.contains(t), "{t} missing:\n{out}");
    }
    assert!(out.contains("paper Std") && out.contains("difference"));
    // The paper's own X at 30 s is printed beside ours.
    assert!(out.contains("12008.700"), "{out}");
    assert!(
        out.contains("out-of-plane"),
        "the one-line reason for Z and Vz:\n{out}"
    );
    assert!(out.contains("stage1_cutoff") && out.contains("62.73"));
    assert!(out.contains("cut-off point at 120.0430 s"), "{out}");
}

#[test]
fn run_json_has_the_documented_keys() {
    let o = rocketsim(&["run", "--json", "--at", "30,60"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
    for k in [
        "vehicle", "fidelity", "dt_s", "seed", "events", "points", "cutoff", "impacts",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["fidelity"], "point-mass");
    let p = &v["points"][0];
    for k in [
        "time_s",
        "body",
        "position_m",
        "velocity_m_s",
        "velocity_ned_m_s",
        "mass_kg",
        "geodetic",
        "attitude_deg",
        "attitude_ned_deg",
        "quaternion_l_to_b",
        "body_rates_rad_s",
    ] {
        assert!(p.get(k).is_some(), "point misses {k}");
    }
    assert_eq!(p["time_s"], 30.0);
    assert_eq!(v["points"].as_array().unwrap().len(), 2);
    for k in ["lat_deg", "lon_deg", "alt_m"] {
        assert!(p["geodetic"][k].is_number());
    }
    for k in ["pitch", "yaw", "roll"] {
        assert!(p["attitude_deg"][k].is_number() && p["attitude_ned_deg"][k].is_number());
    }
    let e = &v["events"][2];
    assert_eq!(e["name"], "stage1_cutoff");
    assert!((e["time_s"].as_f64().unwrap() - 62.73).abs() < 0.01);
    // The osculating orbit at the cut-off and at the end: r_a + r_p = 2a of one ellipse, and
    // the inertial speed the launch frame's velocity's norm.
    for at in ["cutoff", "end"] {
        let o = &v[at]["orbit"];
        let num = |k: &str| {
            o[k].as_f64()
                .unwrap_or_else(|| panic!("{at}: orbit.{k} = {}", o[k]))
        };
        let ra = num("apoapsis_alt_m") + 6378137.0;
        let rp = num("periapsis_alt_m") + 6378137.0;
        assert!(
            (ra + rp - 2.0 * num("sma_m")).abs() < 1e-6 * num("sma_m"),
            "{at}"
        );
        let vel: Vec<f64> = v[at]["velocity_m_s"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let speed = (vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]).sqrt();
        assert!(
            (num("inertial_speed_m_s") - speed).abs() < 1e-9 * speed,
            "{at}"
        );
        for k in [
            "ecc",
            "inc_deg",
            "raan_deg",
            "argp_deg",
            "true_anomaly_deg",
            "inertial_fpa_deg",
            "specific_energy_j_kg",
        ] {
            assert!(o[k].is_number(), "{at}: orbit.{k}");
        }
    }
}

#[test]
fn run_json_points_carry_the_earth_relative_velocity() {
    // Held on the pad at -0.5 s the vehicle is at rest relative to the Earth, while its
    // inertial velocity is the pad's ω×R: 7.292115e-5 rad/s times the distance from the axis,
    // (N + h)·cos φ at 30° N on WGS84 (N the prime-vertical radius), 402.2 m/s. At 30 s the
    // two differ by that rotation, and the Earth-relative speed is the one of trajectory.csv.
    let o = rocketsim(&["run", "--json", "--at", "-0.5,30"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let vec = |p: &serde_json::Value, k: &str| -> Vec<f64> {
        p[k].as_array()
            .unwrap_or_else(|| panic!("point misses {k}"))
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let norm = |x: &[f64]| x.iter().map(|c| c * c).sum::<f64>().sqrt();
    let pad = &v["points"][0];
    assert_eq!(pad["time_s"], -0.5);
    assert!(norm(&vec(pad, "velocity_ned_m_s")) < 1e-9, "{pad}");
    let (a, e2) = (6378137.0f64, 6.69437999014e-3f64);
    let phi = 30f64.to_radians();
    let n = a / (1.0 - e2 * phi.sin().powi(2)).sqrt();
    let omega_r = 7.292115e-5 * n * phi.cos();
    assert!(
        (norm(&vec(pad, "velocity_m_s")) - omega_r).abs() < 1e-3,
        "{pad}"
    );
    let up = &v["points"][1];
    let ned = vec(up, "velocity_ned_m_s");
    assert!(norm(&ned) > 100.0 && (norm(&vec(up, "velocity_m_s")) - norm(&ned)).abs() > 1.0);
}

#[test]
fn run_out_writes_trajectory_and_events() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flight");
    let o = rocketsim(&["run", "--until", "10", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = traj.lines().next().unwrap();
    assert!(header.starts_with("time_s,body,x_m,y_m,z_m"), "{header}");
    assert!(
        header.contains("thrust_n")
            && header.contains("dynamic_pressure_pa")
            && header.contains("mach")
    );
    let last = traj.lines().last().unwrap();
    assert!(last.starts_with("10,"), "{last}");
    // The ground track is placed on the samples of a run that writes them (a run without
    // `--out` leaves it out): the ground range grows from 0 at the pad, and the cross range
    // stays within a percent of it (the paper vehicle flies in its inertial launch plane;
    // the Earth turns under it).
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (range, cross) = (col("ground_range_m"), col("cross_range_m"));
    let cell = |row: &str, i: usize| row.split(',').nth(i).unwrap().parse::<f64>().unwrap();
    let first = traj.lines().nth(1).unwrap();
    assert!(cell(first, range).abs() < 1e-3, "{first}");
    assert!(cell(last, range) > 10.0, "{last}");
    assert!(cell(last, cross).abs() < 1e-2 * cell(last, range), "{last}");
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.starts_with("time_s,name,cause\n") && events.contains("liftoff"));
    // The bus log: the sequencer's discretes even in the point mass (the paper's vehicle
    // declares its buses); words as 0xNNNN.
    let bus = std::fs::read_to_string(out.join("bus.csv")).unwrap();
    assert!(bus.starts_with("time_s,bus,command_word,status_word,data_words,outcome\n"));
    let row = bus.lines().nth(1).unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    assert_eq!(cells.len(), 6, "{row}");
    assert!(
        cells[2].starts_with("0x") && cells[2].len() == 6 && cells[5] == "ok",
        "{row}"
    );
    // Nothing half-written is left beside them.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "bus.ch10",
            "bus.csv",
            "bus_decoded.csv",
            "events.csv",
            "flight.czml",
            "flight.kml",
            "trajectory.csv"
        ]
    );
    // The globe files (read back by real clients in tests/python/test_globe.py).
    let czml: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("flight.czml")).unwrap()).unwrap();
    assert_eq!(czml[0]["id"], "document");
    let kml = std::fs::read_to_string(out.join("flight.kml")).unwrap();
    assert!(kml.starts_with("<?xml") && kml.contains("<gx:Track>"));
}

#[test]
fn run_fault_injects_an_avionics_fault_and_a_bad_one_is_refused() {
    let o = rocketsim(&[
        "run",
        "--fidelity",
        "rigid-body",
        "--until",
        "45",
        "--fault",
        "imu1:no-response@40",
        "--fault",
        "bus-a:lost@0",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("imu1_lost") && text.contains("imu_failover"),
        "{text}"
    );
    assert!(text.contains("retries"), "{text}");
    let o = rocketsim(&["run", "--fault", "imu1:melted@3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--fault") && stderr(&o).contains("no-response"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_unknown_or_unbuilt_fidelity_is_an_error_not_a_fallback() {
    let o = rocketsim(&["run", "--fidelity", "6dof"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--fidelity") && stderr(&o).contains("point-mass"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn out_must_be_a_directory_and_is_checked_before_the_flight() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    std::fs::write(&file, "x").unwrap();
    let o = rocketsim(&["run", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("--out") && err.contains("not a directory"),
        "{err}"
    );
    assert!(stdout(&o).is_empty(), "no flight was flown: {}", stdout(&o));
}

#[test]
fn negative_times_and_a_stop_off_the_step_grid() {
    // The paper's run starts at −1 s: a characterized point before lift-off is legitimate.
    let o = rocketsim(&["run", "--json", "--at", "-0.5,10.005", "--until", "10.005"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 2);
    assert_eq!(pts[0]["time_s"], -0.5);
    // The run stops at 10.005 s exactly; the last point is that state, not a later one.
    assert_eq!(pts[1]["time_s"], 10.005);
    let o2 = rocketsim(&["run", "--json", "--at", "10.005"]);
    let full: serde_json::Value = serde_json::from_str(&stdout(&o2)).unwrap();
    let (a, b) = (&pts[1]["position_m"], &full["points"][0]["position_m"]);
    for k in 0..3 {
        let (x, y) = (a[k].as_f64().unwrap(), b[k].as_f64().unwrap());
        assert!((x - y).abs() < 1e-6, "{x} vs {y}");
    }
}

#[test]
fn guidance_design_writes_the_gains_and_the_nominal_cross_range() {
    let dir = tempfile::tempdir().unwrap();
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper");
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        let name = e.file_name();
        if name != "cutoff_gains.csv" && name != "lateral_nominal.csv" {
            std::fs::copy(e.path(), dir.path().join(name)).unwrap();
        }
    }
    let vehicle = dir.path().join("vehicle.toml");
    // Without its gains the vehicle is refused, and says how to make them.
    let o = rocketsim(&["validate", vehicle.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cutoff_gains.csv"), "{}", stderr(&o));
    let o = rocketsim(&["guidance", "design", vehicle.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let gains = std::fs::read_to_string(dir.path().join("cutoff_gains.csv")).unwrap();
    let lateral = std::fs::read_to_string(dir.path().join("lateral_nominal.csv")).unwrap();
    assert!(gains.contains("k_x,k_y,k_z,k_vx_s,k_vy_s,k_vz_s,j_nominal_m,t_nominal_s,h_x"));
    assert!(lateral.contains("time_s,crossrange_m"));
    // The designed vehicle flies, and its guided cut-off on the nominal point-mass trajectory
    // is the nominal cut-off time the gains were designed at (J reaches J* there).
    let o = rocketsim(&["run", vehicle.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let cut = v["cutoff"]["time_s"].as_f64().unwrap();
    assert!((cut - 120.043).abs() < 1e-6, "{cut}");
}

#[test]
fn a_run_without_buses_removes_the_bus_files_an_earlier_run_left_in_its_out_dir() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = rocketsim(&["run", "--until", "1", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("bus.csv").is_file() && out.join("bus.ch10").is_file());
    // The paper vehicle with its `[buses]` and `[scaling]` taken out.
    let src = std::path::Path::new(PAPER).parent().unwrap();
    let plain = dir.path().join("plain");
    std::fs::create_dir(&plain).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), plain.join(e.file_name())).unwrap();
    }
    let text = std::fs::read_to_string(PAPER).unwrap();
    let (a, b) = (
        text.find("[buses.main]").unwrap(),
        text.find("[aero.full]").unwrap(),
    );
    let vehicle = plain.join("vehicle.toml");
    std::fs::write(&vehicle, format!("{}{}", &text[..a], &text[b..])).unwrap();
    let o = rocketsim(&[
        "run",
        vehicle.to_str().unwrap(),
        "--until",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Files of another flight would be read as this one's.
    for f in ["bus.csv", "bus.ch10", "bus_decoded.csv", "gimbals.csv"] {
        assert!(!out.join(f).exists(), "{f}");
    }
    assert!(stdout(&o).contains("wrote trajectory.csv, events.csv, flight.czml, flight.kml"));
}

#[test]
fn validate_summarises_a_good_file_and_lists_every_error_of_a_bad_one() {
    let good = PAPER;
    let o = rocketsim(&["validate", good]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("segments  7"), "{}", stdout(&o));

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "[vehicle]\nname = \"b\"\n\n[initial]\nkind = \"free\"\nlatitude_deg = 95.0\nlongitude_deg = 0.0\n\n\
         [segments.s]\ndry_mass_kg = -1.0\ndry_cg_m = [0.0, 0.0, 0.0]\ndry_inertia_kg_m2 = { xx = 1.0, yy = 1.0, zz = 1.0 }\n",
    )
    .unwrap();
    let o = rocketsim(&["validate", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("bad.toml:6: initial.latitude_deg"), "{err}");
    assert!(err.contains("bad.toml:10: segments.s.dry_mass_kg"), "{err}");
    assert!(!err.contains("panicked"));

    let o = rocketsim(&[
        "validate",
        dir.path().join("missing.toml").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.toml"), "{}", stderr(&o));
}

#[test]
fn env_json_gives_us76_and_j2_gravity() {
    let o = rocketsim(&["env", "--lat", "0", "--lon", "0", "--alt", "0", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let num = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    assert!((num("temperature_k") - 288.15).abs() < 1e-9);
    assert!((num("pressure_pa") - 101_325.0).abs() < 1e-6);
    assert!((num("density_kg_m3") - 1.2250).abs() < 5e-5);
    assert!((num("speed_of_sound_m_s") - 340.294).abs() < 5e-4);
    // On the equator J2 gravitation is μ/a² (1 + 1.5 J2), straight down.
    let g = 3.986_004_418e14 / 6_378_137.0f64.powi(2) * (1.0 + 1.5 * 1.082_63e-3);
    assert!((num("gravity_m_s2") - g).abs() < 1e-12 * g);
    let ned = v["gravity_ned_m_s2"].as_array().unwrap();
    assert_eq!(ned.len(), 3);
    assert!(
        ned[0].as_f64().unwrap().abs() < 1e-12 && (ned[2].as_f64().unwrap() - g).abs() < 1e-12 * g
    );

    let o = rocketsim(&["env", "--lat", "-30", "--lon", "120", "--alt", "86000"]);
    assert!(
        o.status.success() && stdout(&o).contains("temperature"),
        "{}",
        stderr(&o)
    );
    let o = rocketsim(&["env", "--lat", "91", "--lon", "0", "--alt", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--lat"));
    // Below US76's −5 km: refused rather than answered with clamped air.
    let o = rocketsim(&["env", "--lat", "0", "--lon", "0", "--alt", "-6000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--alt") && stderr(&o).contains("5000"),
        "{}",
        stderr(&o)
    );
}

fn campaign(dir: &std::path::Path, runs: &str, jobs: &str, extra: &[&str]) -> Output {
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "mc",
        "--runs",
        runs,
        "--jobs",
        jobs,
        "--seed",
        "7",
        "--fidelity",
        "point-mass",
        "--out",
        d,
    ];
    args.extend_from_slice(extra);
    rocketsim(&args)
}

#[test]
fn mc_is_reproducible_run_by_run_with_any_jobs_and_resumes_to_the_same_file() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    let o = campaign(&a, "6", "2", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text_a = std::fs::read_to_string(a.join("runs.csv")).unwrap();
    let rows: Vec<&str> = text_a.lines().collect();
    assert_eq!(rows.len(), 7, "{text_a}");
    assert!(rows[0].starts_with("run,") && rows[0].contains(",engines.core_1.thrust_scale,"));
    assert!(rows[0].ends_with(",failure"));
    // Every run completed, with a cut-off and a vacuum impact point.
    let header: Vec<&str> = rows[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for r in &rows[1..] {
        let cells: Vec<&str> = r.split(',').collect();
        assert_eq!(cells[col("failure")], "", "{r}");
        let t: f64 = cells[col("cutoff_time_s")].parse().unwrap();
        assert!((t - 120.04).abs() < 5.0, "{t}");
        assert!(cells[col("iip_lat_deg")].parse::<f64>().is_ok());
    }
    // The same seed with one job: the same file, byte for byte.
    let o = campaign(&b, "6", "1", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(b.join("runs.csv")).unwrap(), text_a);
    // Run 4 alone gives row 4.
    let o = rocketsim(&[
        "mc",
        "--seed",
        "7",
        "--fidelity",
        "point-mass",
        "--run",
        "4",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let alone: Vec<String> = stdout(&o).lines().map(String::from).collect();
    assert_eq!(alone, [rows[0], rows[5]]);
    // An interrupted campaign (three rows and half a line written) resumed: the same file.
    std::fs::create_dir_all(&c).unwrap();
    let cut = format!(
        "{}\n{}\n{}\n{}\n{}",
        rows[0],
        rows[1],
        rows[2],
        rows[3],
        &rows[4][..10]
    );
    std::fs::write(c.join("runs.csv"), cut).unwrap();
    let o = campaign(&c, "6", "2", &[]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "without --resume it refuses to overwrite"
    );
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let o = campaign(&c, "6", "2", &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(c.join("runs.csv")).unwrap(), text_a);
    // The summary: statistics per column and the 3-sigma ellipse of the impact point.
    let summary = std::fs::read_to_string(a.join("summary.txt")).unwrap();
    assert!(
        summary.contains("campaign: 6 runs, 0 stopped or failed"),
        "{summary}"
    );
    assert!(
        summary.contains("3-sigma impact dispersion ellipses"),
        "{summary}"
    );
}

#[test]
fn mc_refuses_a_bad_campaign_with_the_file_line_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("campaign.toml");
    std::fs::write(
        &p,
        "[dispersions.\"engines.core_1.thrust_scale\"]\ndist = \"normal\"\nsigma = 0.01\n\n[dispersions.\"engines.core_9.thrust_scale\"]\ndist = \"normal\"\nsigma = 0.01\n\n[dispersions.\"segments.payload.dry_mass_kg\"]\ndist = \"lognormal\"\nsigma = 1.0\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = rocketsim(&[
        "mc",
        "--campaign",
        p.to_str().unwrap(),
        "--runs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("campaign.toml:5") && e.contains("engines.core_9.thrust_scale"),
        "{e}"
    );
    assert!(
        e.contains("campaign.toml:9") && e.contains("one of normal, uniform, truncated-normal"),
        "{e}"
    );
}

#[test]
fn the_same_run_writes_byte_identical_files_in_separate_processes() {
    let tmp = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for name in ["a", "b"] {
        let d = tmp.path().join(name);
        let o = rocketsim(&[
            "run",
            "--fidelity",
            "rigid-body",
            "--seed",
            "3",
            "--until",
            "70",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        outs.push(d);
    }
    for f in [
        "trajectory.csv",
        "events.csv",
        "gimbals.csv",
        "bus.csv",
        "bus.ch10",
    ] {
        let a = std::fs::read(outs[0].join(f)).unwrap();
        let b = std::fs::read(outs[1].join(f)).unwrap();
        assert!(!a.is_empty() && a == b, "{f} differs");
    }
    let json = |seed: &str| {
        stdout(&rocketsim(&[
            "run",
            "--fidelity",
            "rigid-body",
            "--seed",
            seed,
            "--until",
            "30",
            "--json",
        ]))
    };
    assert_eq!(json("3"), json("3"));
    assert_ne!(json("3"), json("4"), "the seed drives the IMU noise");
}

/// Runs `rocketsim ARGS`, sends it SIGINT (Ctrl-C) after `ms` milliseconds and waits for it.
#[cfg(unix)]
fn interrupted_after(args: &[&str], ms: u64) -> std::process::Output {
    let child = Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(ms));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    child.wait_with_output().unwrap()
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_run_and_writes_what_it_has() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("out");
    // A 50 µs step makes the rigid-body flight last well over the 1.5 s before the interrupt
    // (0.5 ms took 1.5 s on a fast day: the test raced the flight).
    let o = interrupted_after(
        &[
            "run",
            "--fidelity",
            "rigid-body",
            "--dt",
            "0.00005",
            "--out",
            d.to_str().unwrap(),
        ],
        1500,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("interrupted by the user"),
        "{}",
        stderr(&o)
    );
    // The files are whole: every line ends, the trajectory stops where the run was stopped.
    let traj = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    assert!(traj.ends_with('\n') && traj.lines().count() > 2);
    let last_t: f64 = traj
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last_t > -1.0 && last_t < 900.0, "{last_t}");
    let events = std::fs::read_to_string(d.join("events.csv")).unwrap();
    assert!(events.contains("liftoff"));
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        names.iter().all(|n| [".csv", ".ch10", ".czml", ".kml"]
            .iter()
            .any(|x| n.ends_with(x))),
        "no temporary file is left: {names:?}"
    );
}

fn mass_at(args: &[&str], t: f64) -> f64 {
    let mut all = vec!["run", "--json", "--until", "5", "--at", "0"];
    all.extend_from_slice(args);
    let o = rocketsim(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["time_s"].as_f64() == Some(t))
        .unwrap()["mass_kg"]
        .as_f64()
        .unwrap()
}

#[test]
fn set_changes_a_declared_value_by_its_key_and_a_bad_one_says_which() {
    // 100 kg more payload is 100 kg more vehicle at lift-off.
    let a = mass_at(&["--set", "segments.payload.dry_mass_kg=1500"], 0.0);
    let b = mass_at(&["--set", "segments.payload.dry_mass_kg = 1600.0"], 0.0);
    assert!((b - a - 100.0).abs() < 1e-9, "{a} {b}");
    let o = rocketsim(&["run", "--set", "segments.payload.dry_mass_kg"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--set") && stderr(&o).contains("KEY=VALUE"),
        "{}",
        stderr(&o)
    );
    let good = PAPER;
    let o = rocketsim(&["validate", good, "--set", "segments.payload.dry_mas_kg=3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("unknown field `dry_mas_kg`"),
        "{}",
        stderr(&o)
    );
    let o = rocketsim(&["validate", good, "--set", "segments.payload.dry_mass_kg=3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // mc: the --set value is under every run (a key the campaign does not disperse).
    let row = |extra: &[&str]| {
        let mut args = vec!["mc", "--run", "0", "--fidelity", "point-mass"];
        args.extend_from_slice(extra);
        let o = rocketsim(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
    };
    assert_ne!(row(&[]), row(&["--set", "segments.core.dry_mass_kg=4000"]));
}

/// A copy of the rocketsim executable in a directory of its own, with (or without) a stand-in
/// for the FMU library beside it.
fn lone_rocketsim(lib: Option<&[u8]>) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let exe = dir.path().join("rocketsim");
    std::fs::copy(env!("CARGO_BIN_EXE_rocketsim"), &exe).unwrap();
    if let Some(bytes) = lib {
        std::fs::write(dir.path().join("librocketsim_fmu.so"), bytes).unwrap();
    }
    (dir, exe)
}

#[cfg(target_os = "linux")]
#[test]
fn fmu_packs_the_description_the_vehicle_its_tables_and_the_library() {
    let (dir, exe) = lone_rocketsim(None);
    let out = dir.path().join("paper.fmu");
    let o = Command::new(&exe)
        .args(["fmu", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cargo build -p rocketsim-fmu"),
        "the one command that builds it:\n{}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing half-written");

    let (dir, exe) = lone_rocketsim(Some(b"\x7fELF stand-in"));
    let read = |fmu: &std::path::Path| {
        let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
        let mut files = std::collections::BTreeMap::new();
        for i in 0..z.len() {
            let mut f = z.by_index(i).unwrap();
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(&mut f, &mut bytes).unwrap();
            files.insert(f.name().to_string(), bytes);
        }
        files
    };
    let embedded = dir.path().join("embedded.fmu");
    let o = Command::new(&exe)
        .args(["fmu", "--out", embedded.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("rigid-body"), "{}", stdout(&o));
    let files = read(&embedded);
    assert_eq!(
        files["binaries/linux64/rocketsim_fmu.so"],
        b"\x7fELF stand-in"
    );
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper");
    assert_eq!(
        files["resources/vehicle.toml"],
        std::fs::read(format!("{paper}/vehicle.toml")).unwrap()
    );
    for table in [
        "thrust_stage1.csv",
        "pitch_program.csv",
        "aero_full.csv",
        "paper_table2.csv",
    ] {
        assert_eq!(
            files[&format!("resources/{table}")],
            std::fs::read(format!("{paper}/{table}")).unwrap(),
            "{table}"
        );
    }
    assert!(
        !files.contains_key("resources/campaign.toml"),
        "only what the vehicle names"
    );
    let md = String::from_utf8(files["modelDescription.xml"].clone()).unwrap();
    assert!(md.contains("fmiVersion=\"2.0\"") && md.contains("startTime=\"-1\""));
    assert!(md.contains("name=\"gimbal_stage2_1_z_deg\""));

    // The vehicle file on disk makes the same FMU as the embedded copy of it.
    let from_file = dir.path().join("file.fmu");
    let o = Command::new(&exe)
        .args([
            "fmu",
            &format!("{paper}/vehicle.toml"),
            "--out",
            from_file.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&from_file), files);

    // At the point mass: no gimbal inputs (no computer to command).
    let pm = dir.path().join("pm.fmu");
    let o = Command::new(&exe)
        .args([
            "fmu",
            "--fidelity",
            "point-mass",
            "--out",
            pm.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let md = String::from_utf8(read(&pm)["modelDescription.xml"].clone()).unwrap();
    assert!(!md.contains("gimbal_") && md.contains("pitch_cmd_deg"));

    // A table outside the vehicle's directory has no place in resources/: refused, named.
    let v = tempfile::tempdir().unwrap();
    std::fs::create_dir(v.path().join("vehicle")).unwrap();
    for e in std::fs::read_dir(paper).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), v.path().join("vehicle").join(e.file_name())).unwrap();
    }
    std::fs::copy(
        format!("{paper}/thrust_stage1.csv"),
        v.path().join("thrust_stage1.csv"),
    )
    .unwrap();
    let toml = v.path().join("vehicle/vehicle.toml");
    let text = std::fs::read_to_string(&toml)
        .unwrap()
        .replace("\"thrust_stage1.csv\"", "\"../thrust_stage1.csv\"");
    std::fs::write(&toml, text).unwrap();
    let o = Command::new(&exe)
        .args(["fmu", toml.to_str().unwrap(), "--out", pm.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("../thrust_stage1.csv"),
        "{}",
        stderr(&o)
    );
}

#[cfg(unix)]
#[test]
fn a_run_of_billions_of_steps_is_refused_unless_asked_and_validate_counts_them() {
    // dt = 1e-9 s over the paper's −1…900 s: 9.01e11 steps, hours of silence if flown.
    let o = rocketsim(&["run", "--fidelity", "point-mass", "--dt", "1e-9"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("901000000000 physics steps")
            && stderr(&o).contains("--allow-long-run"),
        "{}",
        stderr(&o)
    );
    let good = PAPER;
    let o = rocketsim(&["validate", good, "--set", "simulation.dt_s=1e-9"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("901000000000 steps — more than the 20000000"),
        "{}",
        stdout(&o)
    );
    let o = rocketsim(&["validate", good]);
    assert!(stdout(&o).contains(": 90100 steps\n"), "{}", stdout(&o));
    // Asked, it flies (until interrupted: the interrupt's exit code says it was flying). The
    // rigid body steps at the grid; the point mass would span it by its own error control
    // and finish.
    let o = interrupted_after(
        &[
            "run",
            "--fidelity",
            "rigid-body",
            "--dt",
            "1e-9",
            "--allow-long-run",
        ],
        1000,
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
}

#[test]
fn validate_warns_of_static_instability_and_run_of_faults_without_a_computer() {
    let good = PAPER;
    let o = rocketsim(&["validate", good]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("static margin at lift-off"), "{out}");
    assert!(
        out.contains("warning: at lift-off the centre of pressure is ahead"),
        "{out}"
    );
    assert!(out.trim_end().ends_with("ok"));
    let o = rocketsim(&[
        "run",
        "--fidelity",
        "point-mass",
        "--until",
        "1",
        "--fault",
        "imu1:no-response@0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: 1 fault given, but a point-mass run has no flight computer"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn keys_lists_every_declared_value_with_its_unit_and_set_changes_it() {
    let o = rocketsim(&["keys"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.lines().count() > 100);
    assert!(
        out.contains("sequence.stage2_ignition.at_s = 65.0  # s\n"),
        "{out}"
    );
    let o = rocketsim(&["keys", "--set", "segments.payload.dry_mass_kg=1234"]);
    assert!(stdout(&o).contains("segments.payload.dry_mass_kg = 1234.0  # kg\n"));
    // Every listed line is an assignment `--set` takes back.
    let line = out.lines().find(|l| l.starts_with("engines.")).unwrap();
    let assignment = line.split("  #").next().unwrap();
    let o = rocketsim(&[
        "run",
        "--fidelity",
        "point-mass",
        "--until",
        "1",
        "--set",
        assignment,
    ]);
    assert!(o.status.success(), "{assignment}: {}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn a_reader_that_stops_early_ends_the_output_quietly() {
    // `rocketsim keys | head`: the reader is gone before the 517 lines are written; the
    // process ends on SIGPIPE as Unix tools do, without a panic or a message.
    let mut child = Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .args(["keys"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

#[test]
fn mc_run_k_with_out_writes_that_runs_whole_record() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["mc", "--run", "3", "--fidelity", "point-mass"];
    let alone = rocketsim(&args);
    assert!(alone.status.success(), "{}", stderr(&alone));
    let mut with_out = args.to_vec();
    let d = dir.path().to_str().unwrap();
    with_out.extend(["--out", d]);
    let o = rocketsim(&with_out);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same row either way.
    assert_eq!(stdout(&o), stdout(&alone));
    let lines: Vec<String> = stdout(&o).lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let row: Vec<&str> = lines[1].split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    // Its record is that run's: its trajectory passes through the row's cut-off state.
    let run = dir.path().join("run-3");
    for f in [
        "trajectory.csv",
        "events.csv",
        "bus.csv",
        "bus.ch10",
        "flight.czml",
        "flight.kml",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
    let traj = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let t_cut: f64 = col("cutoff_time_s").parse().unwrap();
    let x_cut: f64 = col("cutoff_x_m").parse().unwrap();
    let at_cut = traj
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() == t_cut)
        .last()
        .unwrap_or_else(|| panic!("no row at the cut-off {t_cut}"));
    let x: f64 = at_cut.split(',').nth(2).unwrap().parse().unwrap();
    assert!((x - x_cut).abs() < 1e-3, "{x} vs {x_cut}");
}

/// `rocketsim fsw --listen 0` started in the background: the process and the address it
/// printed.
fn fsw_server(extra: &[&str]) -> (std::process::Child, String) {
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .args(["fsw", "--listen", "0"])
        .args(extra)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start rocketsim fsw");
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("{line:?}"))
        .to_string();
    (child, addr)
}

#[test]
fn the_built_in_over_a_socket_writes_the_in_process_flights_files() {
    let (mut server, addr) = fsw_server(&["--once"]);
    let (here, there) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let url = format!("tcp://{addr}");
    let remote = rocketsim(&[
        "run",
        "--fidelity",
        "rigid-body",
        "--seed",
        "5",
        "--fault",
        "imu1:parity@30",
        "--flight-software",
        &url,
        "--out",
        there.path().to_str().unwrap(),
    ]);
    assert!(remote.status.success(), "{}", stderr(&remote));
    assert!(
        server.wait().unwrap().success(),
        "the server serves one run and exits"
    );
    let local = rocketsim(&[
        "run",
        "--fidelity",
        "rigid-body",
        "--seed",
        "5",
        "--fault",
        "imu1:parity@30",
        "--out",
        here.path().to_str().unwrap(),
    ]);
    assert!(local.status.success(), "{}", stderr(&local));
    for f in [
        "trajectory.csv",
        "events.csv",
        "bus.csv",
        "gimbals.csv",
        "bus.ch10",
        "bus_decoded.csv",
    ] {
        let (a, b) = (
            std::fs::read(here.path().join(f)).unwrap(),
            std::fs::read(there.path().join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs through the socket");
    }
}

#[test]
fn fsw_describes_its_interface_and_bad_addresses_or_timeouts_are_refused() {
    let o = rocketsim(&["fsw", "--describe"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.starts_with(
            "rocketsim flight software interface 1\nport 0 imu1_increments to words 6 fields 6\n"
        ),
        "{text}"
    );
    assert!(
        text.contains("  field 0 dv_x m/s word 0 shift 0 bits 16 lsb 1e-4 signed true\n"),
        "{text}"
    );
    // The hash line is the FNV-1a of the text before it.
    let (body, hash) = text.rsplit_once("hash ").unwrap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in body.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    assert_eq!(format!("{h:016x}"), hash.trim());
    for (args, says) in [
        (
            vec![
                "run",
                "--fidelity",
                "rigid-body",
                "--flight-software",
                "udp://x:1",
            ],
            "tcp://HOST:PORT",
        ),
        (
            vec![
                "run",
                "--fidelity",
                "rigid-body",
                "--flight-software",
                "tcp://x:99999",
            ],
            "PORT a number",
        ),
        (
            vec![
                "run",
                "--fidelity",
                "rigid-body",
                "--flight-software",
                "tcp://127.0.0.1:9",
                "--flight-software-timeout",
                "0",
            ],
            "positive number of seconds",
        ),
        (vec!["fsw"], "--listen PORT"),
    ] {
        let o = rocketsim(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
    // A server of another vehicle refuses the run before it flies.
    let (mut server, addr) = fsw_server(&[
        "--once",
        "--set",
        "buses.main.messages.servo2_commands.fields.stage2_1_dy.lsb=2.0e-4",
    ]);
    let o = rocketsim(&[
        "run",
        "--fidelity",
        "rigid-body",
        "--flight-software",
        &format!("tcp://{addr}"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("different ICDs"), "{}", stderr(&o));
    let _ = server.wait();
}

#[test]
fn a_campaign_flies_each_run_against_the_flight_software_over_a_socket() {
    // One server for the campaign: each run connects on its own (two at a time).
    let (mut server, addr) = fsw_server(&[]);
    let (here, there) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    // Dispersed thrust and Isp: the plant's, not the flight software's mission data (which the
    // server takes from the nominal vehicle, the built-in in process from each run's).
    let campaign = here.path().join("campaign.toml");
    std::fs::write(
        &campaign,
        "[dispersions.\"engines.booster_1.thrust_scale\"]\ndist = \"normal\"\nsigma = 0.01\n\
         [dispersions.\"engines.stage2_1.isp_scale\"]\ndist = \"normal\"\nsigma = 0.003\n",
    )
    .unwrap();
    let campaign = campaign.to_str().unwrap();
    let remote = rocketsim(&[
        "mc",
        PAPER,
        "--campaign",
        campaign,
        "--runs",
        "3",
        "--jobs",
        "2",
        "--seed",
        "4",
        "--flight-software",
        &format!("tcp://{addr}"),
        "--out",
        there.path().to_str().unwrap(),
    ]);
    let _ = server.kill();
    let _ = server.wait();
    assert!(remote.status.success(), "{}", stderr(&remote));
    let local = rocketsim(&[
        "mc",
        PAPER,
        "--campaign",
        campaign,
        "--runs",
        "3",
        "--jobs",
        "2",
        "--seed",
        "4",
        "--out",
        here.path().join("out").to_str().unwrap(),
    ]);
    assert!(local.status.success(), "{}", stderr(&local));
    let rows = |d: &std::path::Path| std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(rows(&here.path().join("out")), rows(there.path()));
    assert_eq!(rows(there.path()).lines().count(), 4);
}

/// The numbers of `"key":` (one, or an array's) first after `from` in `json`, read with Rust's
/// exact parser: serde_json's default one can be off by an ulp (it lacks `float_roundtrip`),
/// and these are compared to the bit.
fn exact_numbers(json: &str, from: &str, key: &str) -> Vec<f64> {
    let start = json
        .find(from)
        .unwrap_or_else(|| panic!("no {from} in {json}"));
    let pat = format!("\"{key}\":");
    let at = start
        + json[start..]
            .find(&pat)
            .unwrap_or_else(|| panic!("no {key}"))
        + pat.len();
    let rest = &json[at..];
    let text = match rest.strip_prefix('[') {
        Some(r) => &r[..r.find(']').unwrap()],
        None => &rest[..rest.find([',', '}']).unwrap()],
    };
    text.split(',').map(|x| x.parse().unwrap()).collect()
}

#[test]
fn mc_rows_hold_the_state_at_a_chosen_time_or_event() {
    // `--at 30` and `--at-event stage1_cutoff`: each row holds the run's state there, the
    // state `run` flies with the row's drawn values (to the bit: the same flight), next to the
    // cut-off's. An unknown event is refused with the list of the run's events.
    let tmp = tempfile::tempdir().unwrap();
    for (flag, value) in [("--at", "30"), ("--at-event", "stage1_cutoff")] {
        let dir = tmp.path().join(flag.trim_start_matches('-'));
        let o = campaign(&dir, "2", "1", &[flag, value]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        let header = &rows[0];
        let col = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .unwrap_or_else(|| panic!("no {name} in {header:?}"))
        };
        let first_result = col("cutoff_time_s");
        for row in &rows[1..] {
            // The run flown alone with the row's drawn values.
            let mut args = vec!["run".to_string(), "--json".into()];
            for k in 1..first_result {
                args.push("--set".into());
                args.push(format!("{}={}", header[k], row[k]));
            }
            let t_at: f64 = row[col("at_time_s")].parse().unwrap();
            args.extend(["--at".into(), format!("{t_at:?}")]);
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = rocketsim(&a);
            assert!(o.status.success(), "{}", stderr(&o));
            let json = stdout(&o);
            if flag == "--at" {
                assert_eq!(t_at, 30.0);
            } else {
                let cut = exact_numbers(&json, "\"name\":\"stage1_cutoff\"", "time_s");
                assert_eq!(cut, [t_at]);
                // Stage 1's cut-off, not the vehicle's last (the row's cutoff_time_s).
                let last: f64 = row[col("cutoff_time_s")].parse().unwrap();
                assert!(0.0 < t_at && t_at < last, "{t_at} {last}");
            }
            let position = exact_numbers(&json, "\"points\"", "position_m");
            for (k, c) in ["at_x_m", "at_y_m", "at_z_m"].iter().enumerate() {
                let cell: f64 = row[col(c)].parse().unwrap();
                assert_eq!(cell, position[k], "{flag} {c}");
            }
            let alt: f64 = row[col("at_alt_m")].parse().unwrap();
            assert_eq!(
                [alt],
                *exact_numbers(&json, "\"points\"", "alt_m"),
                "{flag}"
            );
        }
    }
    // After the run's end (stage 2's cut-off, near 120 s): empty cells, not an extrapolation.
    let late = tmp.path().join("late");
    let o = campaign(&late, "1", "1", &["--at", "500"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(late.join("runs.csv")).unwrap();
    let (header, row) = text.split_once('\n').unwrap();
    let i = header.split(',').position(|h| h == "at_time_s").unwrap();
    let cells: Vec<&str> = row.trim_end().split(',').collect();
    assert!(cells[i..i + 11].iter().all(|c| c.is_empty()), "{row}");
    let o = campaign(&tmp.path().join("nan"), "1", "1", &["--at", "nan"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--at: the time must be a finite"),
        "{}",
        stderr(&o)
    );
    let o = campaign(
        &tmp.path().join("bad"),
        "1",
        "1",
        &["--at-event", "stage3_cutoff"],
    );
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("unknown event `stage3_cutoff`") && e.contains("core_depleted"),
        "{e}"
    );
}

#[test]
fn docs_schema_md_is_what_rocketsim_schema_prints() {
    // Regenerate with `rocketsim schema > docs/schema.md` after changing the vehicle file's
    // types: the reference cannot go stale.
    let o = rocketsim(&["schema"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/schema.md");
    let text = std::fs::read_to_string(doc).expect("docs/schema.md");
    assert!(
        stdout(&o) == text,
        "docs/schema.md differs from `rocketsim schema`: regenerate it"
    );
    // The JSON form is a JSON Schema of the same file: its tables, its required keys.
    let o = rocketsim(&["schema", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["$schema"].as_str().unwrap().contains("json-schema.org"));
    let required: Vec<&str> = v["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    assert_eq!(required, ["vehicle", "initial", "segments"]);
    assert_eq!(v["additionalProperties"], false);
}

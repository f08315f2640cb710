//! Any text as a vehicle file: `Vehicle::load` refuses it or loads it, and never panics.
//!
//! The file is written as `vehicle.toml` into one directory per process, beside a small valid
//! `thrust.csv` and `sep.csv` (the tables the test vehicles name) and the paper vehicle's
//! tables, so that table references of the seeds resolve and the builder is reached.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

const TABLES: &[(&str, &str)] = &[
    (
        "thrust.csv",
        "# test motor\nburn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000,67.98\n",
    ),
    ("sep.csv", "burn_time_s,thrust_N\n0,1000\n0.5,1000\n"),
    (
        "aero_full.csv",
        include_str!("../../data/paper/aero_full.csv"),
    ),
    (
        "aero_tumbling.csv",
        include_str!("../../data/paper/aero_tumbling.csv"),
    ),
    (
        "aero_upper.csv",
        include_str!("../../data/paper/aero_upper.csv"),
    ),
    (
        "booster_separation_motor.csv",
        include_str!("../../data/paper/booster_separation_motor.csv"),
    ),
    (
        "control_gains.csv",
        include_str!("../../data/paper/control_gains.csv"),
    ),
    (
        "cutoff_gains.csv",
        include_str!("../../data/paper/cutoff_gains.csv"),
    ),
    (
        "lateral_nominal.csv",
        include_str!("../../data/paper/lateral_nominal.csv"),
    ),
    (
        "paper_table2.csv",
        include_str!("../../data/paper/paper_table2.csv"),
    ),
    (
        "payload_retro_motor.csv",
        include_str!("../../data/paper/payload_retro_motor.csv"),
    ),
    (
        "pitch_program.csv",
        include_str!("../../data/paper/pitch_program.csv"),
    ),
    (
        "retro_motor.csv",
        include_str!("../../data/paper/retro_motor.csv"),
    ),
    (
        "throttle_stage2.csv",
        include_str!("../../data/paper/throttle_stage2.csv"),
    ),
    (
        "thrust_stage1.csv",
        include_str!("../../data/paper/thrust_stage1.csv"),
    ),
];

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("rocketsim-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("create the fuzz directory");
        for (name, text) in TABLES {
            std::fs::write(d.join(name), text).expect("write a table");
        }
        d
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = dir().join("vehicle.toml");
    std::fs::write(&path, text).expect("write vehicle.toml");
    let _ = rocketsim_core::Vehicle::load(&path);
});

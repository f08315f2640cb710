//! Helpers shared by the integration tests: small vehicles written to a temporary directory.
#![allow(dead_code)]

use std::path::PathBuf;

use rocketsim::{Fidelity, Flight, RunOptions, Vehicle, simulate};

/// A temporary directory holding a vehicle file and its tables.
pub struct Scratch {
    pub dir: tempfile::TempDir,
}

impl Scratch {
    pub fn new() -> Self {
        Self {
            dir: tempfile::tempdir().expect("temporary directory"),
        }
    }

    /// Writes `name` with `text` and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.dir.path().join(name);
        std::fs::write(&p, text).expect("write scratch file");
        p
    }
}

/// Writes `text` as vehicle.toml and loads it.
pub fn load(text: &str) -> Vehicle {
    let s = Scratch::new();
    let p = s.write("vehicle.toml", text);
    Vehicle::load(&p).unwrap_or_else(|e| panic!("vehicle should load:\n{e}"))
}

/// Flies a vehicle at point-mass granularity with step `dt` (s).
pub fn fly(v: &Vehicle, dt: Option<f64>, at: &[f64]) -> Flight {
    fly_as(v, Fidelity::PointMass, dt, at)
}

/// Flies a vehicle at the granularity `fidelity` with step `dt` (s).
pub fn fly_as(v: &Vehicle, fidelity: Fidelity, dt: Option<f64>, at: &[f64]) -> Flight {
    let opts = RunOptions {
        fidelity,
        dt_s: dt,
        sample_at_s: at.to_vec(),
        ..RunOptions::default()
    };
    simulate(v, &opts).unwrap_or_else(|e| panic!("flight should run: {e}"))
}

/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;

/// A 1 t body with a 9 t tank and a 200 kN, 300 s vacuum engine, pointing up, in free space
/// (flat Earth, no gravity, no air). `extra` is appended (sequence entries, overrides).
pub fn free_space_rocket(level_sensor_m: Option<f64>, extra: &str) -> String {
    let sensor = level_sensor_m.map_or(String::new(), |h| format!("level_sensor_m = {h}\n"));
    format!(
        r#"
[vehicle]
name = "free-space-rocket"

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
dt_s = 0.1
end_s = 200.0
record_interval_s = 0.1

[segments.body]
dry_mass_kg = 1000.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 100.0, yy = 500.0, zz = 500.0 }}

[tanks.fuel]
segment = "body"
propellant_kg = 9000.0
density_kg_m3 = 1000.0
radius_m = 1.0
height_m = 5.0
bottom_m = [0.0, 0.0, 0.0]
{sensor}
[engine_types.motor]
thrust_vac_n = 200000.0
isp_vac_s = 300.0

[engines.main]
type = "motor"
segment = "body"
tank = "fuel"

[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["main"]
{extra}
"#
    )
}

/// A dragless point mass thrown from a flat Earth with constant gravity: north 100 m/s, up
/// 100 m/s. `extra` is appended (sequence entries).
pub fn ballistic(extra: &str) -> String {
    format!(
        r#"
[vehicle]
name = "ballistic"

[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "none"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
velocity_ned_m_s = [100.0, 0.0, -100.0]
attitude_ned_deg = [0.0, 45.0, 0.0]

[simulation]
dt_s = 0.1
end_s = 20.0
record_interval_s = 0.1

[segments.ball]
dry_mass_kg = 10.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}
{extra}
"#
    )
}

/// A copy of the paper's vehicle directory in a temporary directory, with `edits` applied to
/// its files: (file name, text to find, replacement). Panics if a text is not found.
pub fn paper_copy(edits: &[(&str, &str, &str)]) -> (Scratch, PathBuf) {
    let s = Scratch::new();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    for entry in std::fs::read_dir(&src).expect("data/paper") {
        let entry = entry.unwrap();
        let name = entry.file_name().into_string().unwrap();
        let mut text = std::fs::read_to_string(entry.path()).unwrap();
        for (file, find, replace) in edits {
            if *file == name {
                assert!(text.contains(find), "{find:?} not in {name}");
                text = text.replace(find, replace);
            }
        }
        s.write(&name, &text);
    }
    let p = s.dir.path().join("vehicle.toml");
    (s, p)
}

/// The aerodynamic tables of the paper's vehicle with the normal force removed (C_Nα = 0),
/// as edits for [`paper_copy`].
pub fn without_normal_force() -> Vec<(String, String)> {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let mut out = Vec::new();
    for name in ["aero_full.csv", "aero_upper.csv"] {
        let text = std::fs::read_to_string(src.join(name)).unwrap();
        let lines: Vec<String> = text
            .lines()
            .map(|l| {
                if l.starts_with('#') || l.starts_with("mach") {
                    l.to_string()
                } else {
                    let mut f: Vec<&str> = l.split(',').collect();
                    f[2] = "0.0";
                    f.join(",")
                }
            })
            .collect();
        out.push((name.to_string(), lines.join("\n") + "\n"));
    }
    out
}

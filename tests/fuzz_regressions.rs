//! Inputs found by the fuzz targets of `fuzz/` (see fuzz/README.md), minimised by hand: each
//! must be refused (or loaded) without a panic.

mod common;

use common::Scratch;
use rocketsim::Vehicle;

const THRUST_CSV: &str =
    "# test motor\nburn_time_s,thrust_vac_N,mass_flow_kg_s\n0,200000,67.98\n200,200000,67.98\n";

/// Loads `toml` beside a valid `thrust.csv`; the result must be an error, not a panic.
fn refused(toml: &str) -> Vec<rocketsim::InputError> {
    let s = Scratch::new();
    s.write("thrust.csv", THRUST_CSV);
    let p = s.write("vehicle.toml", toml);
    match Vehicle::load(&p) {
        Ok(_) => panic!("the vehicle should have been refused:\n{toml}"),
        Err(e) => e.0,
    }
}

/// fuzz target `vehicle_toml`: an engine that cannot be built (here: its segment does not
/// exist) is left out of the built engines but not out of the engine names, so a control
/// allocation naming an engine declared after it indexes past the end of the engines:
/// `index out of bounds: the len is 1 but the index is 1` at
/// crates/rocketsim-core/src/model/build/avionics.rs:149 (`engines[i].gimbal_limit_rad`).
/// Fixed in model/build/avionics.rs: an allocation over an engine that was not built is not
/// checked (the engine's own error is reported).
#[test]
fn allocation_naming_an_engine_after_a_broken_one_is_refused_without_a_panic() {
    let toml = r#"[vehicle]
name = "v"
[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [0.0, 90.0, 0.0]
[simulation]
dt_s = 0.1
end_s = 1.0
record_interval_s = 0.1
[segments.body]
dry_mass_kg = 1000.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 100.0, yy = 500.0, zz = 500.0 }
[tanks.fuel]
segment = "body"
propellant_kg = 9000.0
density_kg_m3 = 1000.0
radius_m = 1.0
height_m = 5.0
bottom_m = [0.0, 0.0, 0.0]
[engine_types.motor]
thrust_table = "thrust.csv"
[engines.broken]
type = "motor"
segment = "nowhere"
tank = "fuel"
[engines.main]
type = "motor"
segment = "body"
tank = "fuel"
[computer.guidance]
pitch_program = "thrust.csv"
[computer.allocation.all]
engines = ["main"]
matrix = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
"#;
    let errors = refused(toml);
    assert!(
        errors
            .iter()
            .any(|e| e.key.as_deref() == Some("engines.broken.segment")),
        "{errors:?}"
    );
}

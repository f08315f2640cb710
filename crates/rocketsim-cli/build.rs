//! Builds the embedded paper vehicle once, when the program is compiled, so that a run of it
//! reads a snapshot at start-up instead of parsing its TOML and tables and checking them
//! again (BENCHMARKS.md, stop 28).

use std::path::PathBuf;

fn main() {
    // The vehicle's files are compiled into rocketsim-core, a build dependency: a change to
    // them or to the library rebuilds it and runs this again.
    println!("cargo::rerun-if-changed=build.rs");
    let vehicle = match rocketsim_core::Vehicle::paper() {
        Ok(v) => v,
        Err(e) => {
            eprintln!("the embedded paper vehicle does not load:\n{e}");
            std::process::exit(1);
        }
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let path = out.join("paper.snapshot");
    if let Err(e) = std::fs::write(&path, vehicle.to_snapshot()) {
        eprintln!("cannot write {}: {e}", path.display());
        std::process::exit(1);
    }
}

//! `rocketsim fmu`: pack a vehicle, its tables and the FMU library into an FMI 2.0
//! co-simulation FMU (a zip archive).

use std::io::Write;
use std::path::{Path, PathBuf};

use rocketsim_core::cosim::{MODEL_IDENTIFIER, model_description, resource_files, variables};
use rocketsim_core::{Error, Fidelity, InputError, Vehicle};

/// The FMI platform directory and the library's file names (as cargo builds it, as the
/// FMU names it) on this machine.
fn platform() -> (&'static str, String, String) {
    if cfg!(target_os = "macos") {
        (
            "darwin64",
            "librocketsim_fmu.dylib".into(),
            format!("{MODEL_IDENTIFIER}.dylib"),
        )
    } else if cfg!(target_os = "windows") {
        (
            "win64",
            "rocketsim_fmu.dll".into(),
            format!("{MODEL_IDENTIFIER}.dll"),
        )
    } else {
        (
            "linux64",
            "librocketsim_fmu.so".into(),
            format!("{MODEL_IDENTIFIER}.so"),
        )
    }
}

/// The FMU library beside this executable, or an error saying the one command that builds it.
fn library() -> Result<PathBuf, Error> {
    let (_, built, _) = platform();
    let exe = std::env::current_exe().map_err(|e| Error::Io {
        path: "<this executable>".into(),
        source: e,
    })?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let lib = dir.join(&built);
    if lib.is_file() {
        return Ok(lib);
    }
    let release = dir.file_name().is_some_and(|n| n == "release");
    Err(InputError::new(
        lib.display().to_string(),
        format!(
            "the FMU's library is not built; build it beside this executable with `cargo build{} -p rocketsim-fmu`",
            if release { " --release" } else { "" }
        ),
    )
    .into())
}

fn zip_error(out: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: out.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Writes the FMU of `vehicle` at `fidelity` to `out`; returns a one-line report.
pub fn write_fmu(vehicle: &Vehicle, fidelity: Fidelity, out: &Path) -> Result<String, Error> {
    let lib = library()?;
    let in_file = |e: String| Error::from(InputError::new(vehicle.source.vehicle_name(), e));
    let description = model_description(vehicle, fidelity, None).map_err(in_file)?;
    let resources = resource_files(vehicle, fidelity).map_err(in_file)?;
    let library = std::fs::read(&lib).map_err(|e| Error::Io {
        path: lib.display().to_string(),
        source: e,
    })?;
    let (platform, _, packed) = platform();
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let text = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut add = |name: &str, bytes: &[u8], opts| -> Result<(), Error> {
        zip.start_file(name, opts).map_err(|e| zip_error(out, e))?;
        zip.write_all(bytes).map_err(|e| zip_error(out, e))
    };
    add("modelDescription.xml", description.as_bytes(), text)?;
    for (path, contents) in &resources {
        add(&format!("resources/{path}"), contents.as_bytes(), text)?;
    }
    add(
        &format!("binaries/{platform}/{packed}"),
        &library,
        text.unix_permissions(0o755),
    )?;
    let bytes = zip.finish().map_err(|e| zip_error(out, e))?.into_inner();
    // Written whole or not at all: a half-written FMU would fail in the importer, far away.
    rocketsim_core::record::write_atomic(out, &bytes)?;
    let vars = variables(vehicle, fidelity);
    let count = |c| vars.iter().filter(|v| v.causality == c).count();
    use rocketsim_core::cosim::Causality::{Input, Output, Parameter};
    Ok(format!(
        "wrote {} ({} granularity, FMI 2.0 co-simulation, {platform}): {} outputs, {} inputs, {} parameters, {} resource files",
        out.display(),
        fidelity.name(),
        count(Output),
        count(Input),
        count(Parameter),
        resources.len()
    ))
}

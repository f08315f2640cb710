//! The FMU's files: `modelDescription.xml` (FMI 2.0, co-simulation) and `resources/` (the
//! vehicle file, its tables and which granularity flies it).

use super::variables::{Causality, UNITS, VarType, variables};
use crate::model::Vehicle;
use crate::sim::Fidelity;

/// The FMU's model identifier: the shared library is `binaries/<platform>/rocketsim_fmu.so`.
pub const MODEL_IDENTIFIER: &str = "rocketsim_fmu";
/// The vehicle file's name inside `resources/`.
pub const VEHICLE_FILE: &str = "vehicle.toml";
/// The file in `resources/` that names the granularity.
pub const SETTINGS_FILE: &str = "rocketsim-fmu.toml";

/// The files of `resources/` (path below it, contents): the vehicle file, every file it
/// names, and the settings. An error if a file cannot be read or a table path leaves the
/// vehicle's directory (it would have no place inside the FMU).
pub fn resource_files(
    vehicle: &Vehicle,
    fidelity: Fidelity,
) -> Result<Vec<(String, String)>, String> {
    let mut out = vec![(
        VEHICLE_FILE.to_string(),
        vehicle.source.read_vehicle().map_err(|e| e.to_string())?,
    )];
    for rel in &vehicle.files {
        let clean = rel.trim_start_matches("./");
        let path = std::path::Path::new(clean);
        let inside = path
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside || clean == VEHICLE_FILE || clean == SETTINGS_FILE {
            return Err(format!(
                "{}: the table `{rel}` cannot be packed into the FMU's resources: name tables by paths inside the vehicle file's directory (and not `{VEHICLE_FILE}` or `{SETTINGS_FILE}`)",
                vehicle.source.vehicle_name()
            ));
        }
        let text = vehicle.source.read(rel).map_err(|e| e.to_string())?;
        out.push((clean.to_string(), text));
    }
    out.push((
        SETTINGS_FILE.to_string(),
        format!(
            "# Written by `rocketsim fmu`: the granularity this FMU flies.\nfidelity = \"{}\"\n",
            fidelity.name()
        ),
    ));
    Ok(out)
}

/// The granularity named by a settings file's text.
pub fn parse_settings(text: &str) -> Result<Fidelity, String> {
    let table: toml::Table = toml::from_str(text).map_err(|e| format!("{SETTINGS_FILE}: {e}"))?;
    let name = table
        .get("fidelity")
        .and_then(|f| f.as_str())
        .ok_or_else(|| format!("{SETTINGS_FILE}: no `fidelity = \"…\"`"))?;
    Fidelity::parse(name).ok_or_else(|| {
        format!(
            "{SETTINGS_FILE}: unknown fidelity `{name}` (one of {})",
            Fidelity::NAMES.join(", ")
        )
    })
}

/// The FMU's GUID: a digest of its resources and its variables, so that a library given
/// another FMU's model description (or edited resources) refuses to instantiate.
pub fn guid(vehicle: &Vehicle, fidelity: Fidelity) -> Result<String, String> {
    // FNV-1a, twice with different offsets: stable across builds, unlike std's hasher.
    let mut h = [0xcbf2_9ce4_8422_2325u64, 0x6c62_272e_07bb_0142u64];
    let mut feed = |bytes: &[u8]| {
        for x in h.iter_mut() {
            for b in bytes {
                *x ^= u64::from(*b);
                *x = x.wrapping_mul(0x0000_0100_0000_01b3);
            }
            *x ^= 0xff;
        }
    };
    for (path, text) in resource_files(vehicle, fidelity)? {
        feed(path.as_bytes());
        feed(text.as_bytes());
    }
    for v in variables(vehicle, fidelity) {
        feed(v.name.as_bytes());
    }
    feed(env!("CARGO_PKG_VERSION").as_bytes());
    let hex = format!("{:016x}{:016x}", h[0], h[1]);
    Ok(format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    ))
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `modelDescription.xml` of an FMU of `vehicle` at `fidelity`; `generated_at` is the
/// `generationDateAndTime` attribute (ISO 8601, UTC) or none.
pub fn model_description(
    vehicle: &Vehicle,
    fidelity: Fidelity,
    generated_at: Option<&str>,
) -> Result<String, String> {
    let vars = variables(vehicle, fidelity);
    let guid = guid(vehicle, fidelity)?;
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{guid}\" description=\"{}\" generationTool=\"rocketsim {}\"{} variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n",
        xml_escape(&vehicle.name),
        xml_escape(&format!(
            "{} ({} granularity)",
            vehicle.description.trim(),
            fidelity.name()
        )),
        env!("CARGO_PKG_VERSION"),
        generated_at
            .map(|t| format!(" generationDateAndTime=\"{t}\""))
            .unwrap_or_default(),
    ));
    // The communication step is free (any length, varying: the run keeps its own grid and
    // the outputs between its instants are interpolated); the state cannot be saved or
    // restored (rapier's world and the random streams would need serialising).
    x.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>\n"
    ));
    x.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad], factor) in UNITS {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                base.push_str(&format!(" {sym}=\"{e}\""));
            }
        }
        if *factor != 1.0 {
            base.push_str(&format!(" factor=\"{factor:e}\""));
        }
        x.push_str(&format!(
            "    <Unit name=\"{}\"><BaseUnit{base}/></Unit>\n",
            xml_escape(name)
        ));
    }
    x.push_str("  </UnitDefinitions>\n");
    // The categories the library's logger calls use (crates/rocketsim-fmu).
    x.push_str("  <LogCategories>\n");
    for (name, what) in [
        ("logAll", "what each call did (only with debug logging on)"),
        ("logStatusWarning", "the flight stopped on a guard"),
        ("logStatusDiscard", "a status that is not kept"),
        (
            "logStatusError",
            "a refused call or bad input, with the CLI's text",
        ),
        ("logStatusFatal", "an internal error"),
    ] {
        x.push_str(&format!(
            "    <Category name=\"{name}\" description=\"{what}\"/>\n"
        ));
    }
    x.push_str("  </LogCategories>\n");
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
        vehicle.sim.start_s, vehicle.sim.end_s, vehicle.sim.record_interval_s
    ));
    x.push_str("  <ModelVariables>\n");
    let mut outputs = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        let (causality, variability) = match (v.causality, v.ty) {
            (Causality::Output, VarType::Real) => ("output", "continuous"),
            (Causality::Output, _) => ("output", "discrete"),
            (Causality::Input, VarType::Real) => ("input", "continuous"),
            (Causality::Input, _) => ("input", "discrete"),
            (Causality::Parameter, _) => ("parameter", "fixed"),
        };
        if v.causality == Causality::Output {
            outputs.push(i + 1);
        }
        let initial = match v.causality {
            Causality::Parameter => " initial=\"exact\"",
            _ => "",
        };
        x.push_str(&format!(
            "    <!-- {} --><ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"{initial}>",
            i + 1,
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description)
        ));
        let mut attrs = String::new();
        if let Some(u) = v.unit {
            attrs.push_str(&format!(" unit=\"{}\"", xml_escape(u)));
        }
        if let Some(s) = &v.start {
            attrs.push_str(&format!(" start=\"{}\"", xml_escape(s)));
        }
        x.push_str(&format!("<{}{attrs}/></ScalarVariable>\n", v.ty.xml_name()));
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for i in &outputs {
        x.push_str(&format!("      <Unknown index=\"{i}\"/>\n"));
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        x.push_str(&format!("      <Unknown index=\"{i}\"/>\n"));
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(x)
}

//! `rocketsim target PROBLEM.toml`: trajectory design over the core's `targeting` room; this
//! file only prints and writes what it returns.

use std::path::PathBuf;
use std::process::ExitCode;

use rocketsim_core::Error;
use rocketsim_core::targeting::{self, Ending, Problem};

/// Exit status of a problem solved to no solution (the best point is still reported).
const NO_SOLUTION: u8 = 4;

pub fn target(
    problem: PathBuf,
    fidelity: Option<String>,
    out: Option<PathBuf>,
) -> Result<ExitCode, Error> {
    let mut p = Problem::load(&problem)?;
    if let Some(f) = fidelity {
        p.fidelity = crate::parse_fidelity(&f)?;
    }
    eprintln!(
        "{} free, {} goals, {} limits{}, at {}",
        p.free.len(),
        p.goals.len(),
        p.constraints.len(),
        if p.objective.is_some() {
            ", an objective"
        } else {
            ""
        },
        p.fidelity.name()
    );
    let s = targeting::solve(&p, &mut |step| {
        let objective = step.objective.map_or(String::new(), |o| {
            format!("  objective {o:.6e}  |P∇f| {:.2e}", step.projected_gradient)
        });
        eprintln!(
            "iteration {:>3}  flights {:>4}  worst {:>10.3e} tolerances{objective}",
            step.number, step.flights, step.worst
        );
    })?;
    println!("{}", s.message);
    println!("parameters");
    for (name, x) in &s.parameters {
        println!("  {name} = {x}");
    }
    println!("goals, limits and objective in the final flight");
    for o in &s.outcomes {
        let margin = if o.tolerance > 0.0 {
            format!(
                " (asked {} ± {}: {})",
                o.target,
                o.tolerance,
                if o.met { "met" } else { "NOT MET" }
            )
        } else {
            String::new()
        };
        println!("  {} = {}{margin}", o.what, o.value);
    }
    for w in s.vehicle.warnings() {
        println!("warning: {w}");
    }
    let tables = s.tables(&p);
    if let Some(dir) = &out {
        std::fs::create_dir_all(dir).map_err(|e| Error::Io {
            path: dir.display().to_string(),
            source: e,
        })?;
    }
    // The tables are named by absolute path, so the list works from any directory and for
    // the embedded vehicle too.
    let table_dir = out
        .as_ref()
        .and_then(|d| std::fs::canonicalize(d).ok())
        .unwrap_or_else(|| PathBuf::from("."));
    let mut set = s.assignments(&p, &table_dir);
    if out.is_none() {
        set.retain(|a| {
            !tables
                .iter()
                .any(|(key, _, _)| a.starts_with(&format!("{key}=")))
        });
    }
    if !set.is_empty() {
        println!("the targeted vehicle, as `rocketsim run` takes it:");
        println!(
            "  {}",
            set.iter()
                .map(|a| format!("--set '{a}'"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    match &out {
        Some(dir) => {
            for (_, file, csv) in &tables {
                rocketsim_core::record::write_atomic(&dir.join(file), csv.as_bytes())?;
            }
            let mut toml = format!(
                "# rocketsim target {}: {}\n# Each entry is a `--set KEY=VALUE` of `rocketsim run`.\n[set]\n",
                problem.display(),
                s.message
            );
            for a in &set {
                let (k, v) = a.split_once('=').unwrap_or((a, ""));
                toml.push_str(&format!("{k:?} = {v}\n"));
            }
            rocketsim_core::record::write_atomic(&dir.join("solution.toml"), toml.as_bytes())?;
            eprintln!("wrote solution.toml in {}", dir.display());
        }
        None if !tables.is_empty() => {
            eprintln!("(a shaped programme is written, and listed above, only with --out DIR)");
        }
        None => {}
    }
    Ok(match s.ending {
        Ending::Converged => ExitCode::SUCCESS,
        _ => ExitCode::from(NO_SOLUTION),
    })
}

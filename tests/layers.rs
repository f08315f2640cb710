//! The house of `rocketsim-core` (README, "Layout"): its rooms from the ground floor up, and
//! imports that run downwards only. A room's code may name a room below it, never one above.
//! This test reads every source file and fails on a reference that runs upward, naming the
//! file, the line and the two rooms.
//!
//! What counts: every `crate::ROOM` path and every `use crate::{ROOM, ...}` in a room's own
//! code. Comments are not code (a doc link may point anywhere), and neither are its test
//! modules (`#[cfg(test)] mod ...`): a unit test beside a part may fly the whole simulation.

use std::path::{Path, PathBuf};

/// The rooms, ground floor first.
const LAYERS: [&str; 16] = [
    "error",
    "units",
    "table",
    "bus",
    "env",
    "parts",
    "model",
    "forces",
    "record",
    "dynamics",
    "network",
    "fsw",
    "sim",
    "cosim",
    "campaign",
    "targeting",
];

fn core_src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/rocketsim-core/src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The room a source file belongs to: its first folder under `src/`, or its own name for a
/// file there (`lib.rs`, the crate's front door, is no room).
fn room_of(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(core_src()).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let room = first.strip_suffix(".rs").unwrap_or(first);
    (room != "lib").then(|| room.to_string())
}

/// The file's lines that are its own code: comments, strings' contents aside, and test modules
/// cut out (from a `#[cfg(test)]` before a `mod` to the brace that closes it).
fn code_lines(text: &str) -> Vec<(usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let t = lines[i].trim_start();
        if t.starts_with("#[cfg(test)]")
            && lines
                .get(i + 1)
                .is_some_and(|n| n.trim_start().starts_with("mod "))
        {
            // Skip to the closing brace of the module.
            let mut depth = 0i64;
            let mut opened = false;
            i += 1;
            while i < lines.len() {
                for c in lines[i].chars() {
                    match c {
                        '{' => {
                            depth += 1;
                            opened = true;
                        }
                        '}' => depth -= 1,
                        _ => {}
                    }
                }
                i += 1;
                if opened && depth <= 0 {
                    break;
                }
            }
            continue;
        }
        let code = match t.find("//") {
            Some(k) => &t[..k],
            None => t,
        };
        if !code.trim().is_empty() {
            out.push((i + 1, code.to_string()));
        }
        i += 1;
    }
    out
}

/// The rooms a line of code names: `crate::ROOM` and the rooms of `use crate::{...}`.
fn rooms_named(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        let after = &rest[k + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            // `use crate::{a::b, c, d::{e, f}}`: the first segment of each top-level item.
            let mut depth = 0;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        found.push(first_segment(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                item.push(c);
            }
            found.push(first_segment(&item));
        } else {
            found.push(first_segment(after));
        }
        rest = after;
    }
    found.retain(|r| !r.is_empty());
    found
}

fn first_segment(s: &str) -> String {
    s.trim()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

fn level(room: &str) -> Option<usize> {
    LAYERS.iter().position(|r| *r == room)
}

#[test]
fn every_room_of_the_core_is_on_a_floor() {
    let mut files = Vec::new();
    rust_files(&core_src(), &mut files);
    let mut unknown: Vec<String> = files
        .iter()
        .filter_map(|f| room_of(f))
        .filter(|r| level(r).is_none())
        .collect();
    unknown.sort();
    unknown.dedup();
    assert!(
        unknown.is_empty(),
        "rooms not in the layer order of tests/layers.rs (and the README's layout): {unknown:?}"
    );
}

#[test]
fn imports_run_downwards_only() {
    let mut files = Vec::new();
    rust_files(&core_src(), &mut files);
    assert!(files.len() > 50, "found only {} source files", files.len());
    let mut upward = Vec::new();
    for f in &files {
        let Some(room) = room_of(f) else { continue };
        let Some(own) = level(&room) else { continue };
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for (line, code) in code_lines(&text) {
            for named in rooms_named(&code) {
                // `crate::na` (nalgebra) and the crate root's re-exports are no room.
                let Some(theirs) = level(&named) else {
                    continue;
                };
                if theirs > own {
                    upward.push(format!(
                        "{}:{line}: `{room}` imports `{named}`, a room above it: {}",
                        f.strip_prefix(core_src()).unwrap_or(f).display(),
                        code.trim()
                    ));
                }
            }
        }
    }
    assert!(
        upward.is_empty(),
        "{} import(s) run upward against the layer order {LAYERS:?}:\n{}",
        upward.len(),
        upward.join("\n")
    );
}

#[test]
fn the_reader_of_imports_finds_what_a_use_names() {
    assert_eq!(rooms_named("use crate::sim::Fidelity;"), ["sim"]);
    assert_eq!(
        rooms_named("use crate::{env::Environment, model::{Vehicle, Event}, na};"),
        ["env", "model", "na"]
    );
    assert_eq!(
        rooms_named("let x = crate::fsw::guidance::f(crate::model::run::MAX_STEPS);"),
        ["fsw", "model"]
    );
    let text = "use crate::bus;\n// crate::campaign in a comment\n#[cfg(test)]\nmod tests {\n    use crate::sim;\n}\nfn f() { crate::env::x(); }\n";
    let code: Vec<String> = code_lines(text)
        .into_iter()
        .flat_map(|(_, c)| rooms_named(&c))
        .collect();
    assert_eq!(code, ["bus", "env"]);
}

#[test]
fn the_flight_software_sees_no_truth() {
    // The flight software's room imports neither the dynamics (the true state), the network
    // (the bus controller's own records), the recorder nor the scheduler, and never names the
    // sensors' true motion: all it has are the messages of its interface.
    let mut files = Vec::new();
    rust_files(&core_src().join("fsw"), &mut files);
    assert!(files.len() >= 6, "{files:?}");
    let mut seen = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for (line, code) in code_lines(&text) {
            let named = rooms_named(&code);
            for room in ["dynamics", "network", "record", "sim"] {
                if named.iter().any(|r| r == room) {
                    seen.push(format!("{}:{line}: {room}: {}", f.display(), code.trim()));
                }
            }
            if code.contains("Sensed") {
                seen.push(format!("{}:{line}: Sensed: {}", f.display(), code.trim()));
            }
        }
    }
    assert!(
        seen.is_empty(),
        "the flight software reaches for the truth:\n{}",
        seen.join("\n")
    );
}

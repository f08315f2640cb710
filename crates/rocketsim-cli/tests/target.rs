//! `rocketsim target`: a problem solved from the command line, its `--set` list and
//! solution.toml, flown again by `rocketsim run`, and the exit status of a problem without a
//! solution.

use std::process::{Command, Output};

fn rocketsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rocketsim"))
        .args(args)
        .output()
        .expect("run rocketsim")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const PROBLEM: &str = r#"
fidelity = "point-mass"
[target]
[[target.free]]
table = "computer.guidance.pitch_program"
at_s = 40.0
width_s = 20.0
min = -10.0
max = 10.0
scale = 1.0
[[target.free]]
key = "engines.core_1.thrust_scale"
min = 0.95
max = 1.05
scale = 0.01
[[target.goal]]
column = "alt_m"
at = "stage2_cutoff"
value = 118000.0
tolerance = 1.0
"#;

#[test]
fn a_solved_problem_prints_and_writes_what_run_flies_again() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("problem.toml");
    std::fs::write(&p, PROBLEM).unwrap();
    let out = dir.path().join("solved");
    let o = rocketsim(&[
        "target",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let (so, se) = (text(&o.stdout), text(&o.stderr));
    assert_eq!(o.status.code(), Some(0), "{so}\n{se}");
    // One progress line per iteration, from iteration 0.
    assert!(se.contains("iteration   0  flights"), "{se}");
    assert!(
        so.contains("alt_m at stage2_cutoff = ") && so.contains("met)"),
        "{so}"
    );
    // The `--set` list it prints: the shaped programme (written to --out) and the thrust.
    let line = so
        .lines()
        .find(|l| l.trim_start().starts_with("--set"))
        .unwrap();
    let sets: Vec<&str> = line
        .split("--set ")
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().trim_matches('\''))
        .collect();
    assert_eq!(sets.len(), 2, "{line}");
    assert!(out.join("pitch_program.targeted.csv").exists());
    let toml_text = std::fs::read_to_string(out.join("solution.toml")).unwrap();
    let solution: toml::Table = toml::from_str(&toml_text).unwrap();
    assert_eq!(solution["set"].as_table().unwrap().len(), 2, "{toml_text}");
    // `rocketsim run` with that list flies to the goal.
    let mut args = vec!["run", "--fidelity", "point-mass", "--json"];
    for s in &sets {
        args.extend(["--set", s]);
    }
    let r = rocketsim(&args);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let v: serde_json::Value = serde_json::from_str(&text(&r.stdout)).unwrap();
    let alt = v["cutoff"]["geodetic"]["alt_m"].as_f64().unwrap();
    assert!((alt - 118_000.0).abs() <= 1.0, "{alt}");
}

#[test]
fn a_problem_without_a_solution_exits_4_with_the_best_point() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("problem.toml");
    std::fs::write(&p, PROBLEM.replace("118000.0", "5.0e6")).unwrap();
    let o = rocketsim(&["target", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(4), "{}", text(&o.stderr));
    let so = text(&o.stdout);
    assert!(
        so.starts_with("no solution") && so.contains("NOT MET"),
        "{so}"
    );
    // A bad problem is exit 1 with the file and line.
    std::fs::write(&p, PROBLEM.replace("alt_m", "altitude")).unwrap();
    let o = rocketsim(&["target", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr)
            .contains("problem.toml:17: target.goal[0].column: unknown column `altitude`"),
        "{}",
        text(&o.stderr)
    );
}

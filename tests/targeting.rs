//! Trajectory design (`targeting`): the solver recovers a known answer, holds an active path
//! limit while it improves an objective, puts NASA's two-stage rocket on a chosen periapsis,
//! and refuses bad problems with what is wrong.

mod common;

use rocketsim::Fidelity;
use rocketsim::targeting::{self, Ending, Problem};

fn problem(text: &str) -> Result<Problem, rocketsim::InputErrors> {
    Problem::from_toml(
        "problem.toml",
        text,
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")),
        None,
    )
}

fn solve(text: &str) -> targeting::Solution {
    let p = problem(text).unwrap_or_else(|e| panic!("{e}"));
    targeting::solve(&p, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// Three changes of the paper's pitch programme: a kick (6 s, ±4 s) and two broad nodes.
fn pitch_shapes(starts: [f64; 3]) -> String {
    [(6.0, 4.0), (40.0, 20.0), (90.0, 30.0)]
        .iter()
        .zip(starts)
        .map(|((at, width), start)| {
            format!(
                "[[target.free]]\ntable = \"computer.guidance.pitch_program\"\nat_s = {at:?}\nwidth_s = {width:?}\nstart = {start:?}\nmin = -10.0\nmax = 10.0\nscale = 1.0\n"
            )
        })
        .collect()
}

#[test]
fn the_papers_programme_is_recovered_from_its_cutoff_state() {
    // The nominal flight's cut-off state (r, v at the perturbation-guidance cut-off) as the
    // goals, the kick and two nodes of the programme moved by ±2° from it: the solver finds
    // the nominal programme again. Measured: 5 iterations, 25 flights, the parameters within
    // 5e-10° of nominal (the goals' tolerances, 1 mm and 1 µm/s, are a thousand times the
    // flight's round-off floor at point mass: its DP5 error control makes each output a
    // slightly non-smooth function of the parameters, at about 1e-8 m).
    let v = rocketsim::Vehicle::paper().unwrap();
    let nominal = common::fly(&v, None, &[]);
    let cut = nominal.event("stage2_cutoff").unwrap().time_s;
    let s = nominal.at(0, cut).unwrap();
    let mut text = format!(
        "fidelity = \"point-mass\"\n[target]\n{}",
        pitch_shapes([2.0, -2.0, 2.0])
    );
    for (k, c) in ["x_m", "y_m", "z_m"].iter().enumerate() {
        text += &format!(
            "[[target.goal]]\ncolumn = \"{c}\"\nat = \"stage2_cutoff\"\nvalue = {:?}\ntolerance = 0.001\n",
            s.position_m[k]
        );
    }
    for (k, c) in ["vx_m_s", "vy_m_s", "vz_m_s"].iter().enumerate() {
        text += &format!(
            "[[target.goal]]\ncolumn = \"{c}\"\nat = \"stage2_cutoff\"\nvalue = {:?}\ntolerance = 1e-6\n",
            s.velocity_m_s[k]
        );
    }
    let sol = solve(&text);
    assert_eq!(sol.ending, Ending::Converged, "{}", sol.message);
    for (name, x) in &sol.parameters {
        assert!(x.abs() < 1e-6, "{name} = {x}");
    }
    assert!(sol.outcomes.iter().all(|o| o.met));
    assert!(sol.flights <= 40, "{} flights", sol.flights);
    // The start was 2° off at each.
    assert_eq!(sol.history[0].parameters, vec![2.0, -2.0, 2.0]);
}

#[test]
fn a_max_q_limit_holds_at_the_optimum_and_the_objective_improves() {
    // Maximise the downrange distance at cut-off by the programme around max q (30 s) and
    // late (90 s), with the dynamic pressure held to 85 kPa (the nominal's maximum is 85.3
    // kPa; the start, 3° steeper, is inside it). Flatter flies farther and harder through the
    // air: at the optimum the limit is active (measured 84 999.9 Pa) and the late node at its
    // bound (−10°); 5 iterations, 19 flights.
    // The README's example, data/paper/target_maxq.toml.
    let p = Problem::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/paper/target_maxq.toml"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let sol = targeting::solve(&p, &mut |_| {}).unwrap();
    assert_eq!(sol.ending, Ending::Converged, "{}", sol.message);
    let q = &sol.outcomes[0];
    assert!(
        (q.value - 85_000.0).abs() <= 10.0,
        "max q {} is not at the limit",
        q.value
    );
    let start = sol.history[0].objective.unwrap();
    let end = sol.outcomes[1].value;
    assert!(end > start + 1000.0, "{start} → {end}");
    assert_eq!(sol.parameters[1].1, -10.0);
    // The flight the solution names, flown afresh from its overrides, is the one reported.
    let x: Vec<f64> = sol.parameters.iter().map(|(_, x)| *x).collect();
    let again = common::fly(&p.vehicle_at(&x).unwrap(), None, &[]);
    let max_q = again
        .body_samples(0)
        .map(|s| s.dynamic_pressure_pa)
        .fold(0.0, f64::max);
    assert_eq!(max_q, q.value);
}

#[test]
fn nasas_two_stage_rocket_is_put_on_a_chosen_periapsis() {
    // NESC Atmos_17 at rigid body, by its launch pitch and the coast before stage 2: the
    // periapsis after stage 2's depletion at 150 km ± 1 km (declared: −930 km, a suborbital
    // arc). A circular orbit is out of these two parameters' reach: stage 2 burns its 6.3 km/s
    // to depletion along an attitude nothing steers; in a scan (rigid body, pitch 55–80°,
    // coast 60–200 s; point mass, pitch 20–85°, coast 0–300 s) the apoapsis stays thousands
    // of km above the periapsis, and the solver asked for both at 400 km stops 6 300 km off.
    let text = format!(
        r#"
vehicle = "{}/data/nesc/atmos_17/vehicle.toml"
fidelity = "rigid-body"
[target]
[[target.free]]
key = "initial.attitude_ned_deg[1]"
min = 45.0
max = 70.0
scale = 1.0
[[target.free]]
key = "sequence.staging.delay_s"
min = 30.0
max = 100.0
scale = 10.0
[[target.goal]]
column = "periapsis_alt_m"
at = "stage2_depleted"
value = 150000.0
tolerance = 1000.0
"#,
        env!("CARGO_MANIFEST_DIR")
    );
    let p = problem(&text).unwrap();
    let sol = targeting::solve(&p, &mut |_| {}).unwrap();
    assert_eq!(sol.ending, Ending::Converged, "{}", sol.message);
    // The solution's own `--set` list, applied to the vehicle file and flown afresh.
    let set: Vec<rocketsim::Override> = sol
        .assignments(&p, std::path::Path::new("."))
        .iter()
        .map(|a| rocketsim::Override::parse(a).unwrap())
        .collect();
    let v = rocketsim::Vehicle::load(format!(
        "{}/data/nesc/atmos_17/vehicle.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .with_overrides(&set)
    .unwrap();
    let f = common::fly_as(&v, Fidelity::RigidBody, None, &[]);
    let t = f.event("stage2_depleted").unwrap().time_s;
    let peri = f.at(0, t).unwrap().orbit().periapsis_alt_m;
    assert!((peri - 150_000.0).abs() < 1000.0, "{peri}");
}

fn message(text: &str) -> String {
    match problem(text) {
        Err(e) => e.to_string(),
        Ok(p) => match targeting::solve(&p, &mut |_| {}) {
            Err(e) => e.to_string(),
            Ok(s) => panic!("solved: {}", s.message),
        },
    }
}

const GOAL: &str =
    "[[target.goal]]\ncolumn = \"alt_m\"\nat = \"stage2_cutoff\"\nvalue = 1.2e5\ntolerance = 1.0\n";

#[test]
fn bad_problems_say_what_is_wrong() {
    // An unknown key: the line, the entry and the valid names.
    let e = message(&format!(
        "[target]\n[[target.free]]\nkey = \"engines.core_1.thrust_scal\"\n{GOAL}"
    ));
    assert!(
        e.contains("problem.toml:3: target.free[0].key") && e.contains("thrust_scale"),
        "{e}"
    );
    // A goal on an event the vehicle has not, and on one that does not fire in the start's
    // flight (the paper's run ends at the cut-off, long before its impact).
    let free = "[[target.free]]\nkey = \"engines.core_1.thrust_scale\"\nmin = 0.9\nmax = 1.1\n";
    let e = message(&format!(
        "[target]\n{free}[[target.goal]]\ncolumn = \"alt_m\"\nat = \"stage3_cutoff\"\nvalue = 1.0\ntolerance = 1.0\n"
    ));
    assert!(
        e.contains("target.goal[0].at")
            && e.contains("unknown event `stage3_cutoff`")
            && e.contains("stage2_cutoff"),
        "{e}"
    );
    let e = message(&format!(
        "[target]\n{free}[[target.goal]]\ncolumn = \"alt_m\"\nat = \"impact\"\nvalue = 1.0\ntolerance = 1.0\n"
    ));
    assert!(e.contains("did not fire"), "{e}");
    // Bounds that exclude the start.
    let e = message(&format!(
        "[target]\n[[target.free]]\nkey = \"engines.core_1.thrust_scale\"\nmin = 1.05\nmax = 1.1\n{GOAL}"
    ));
    assert!(
        e.contains("the start 1 is outside its bounds [1.05, 1.1]"),
        "{e}"
    );
    // A parameter that changes nothing: the programme moved after the flight has ended.
    let e = message(&format!(
        "[target]\n{free}[[target.free]]\ntable = \"computer.guidance.pitch_program\"\nat_s = 500.0\n{GOAL}"
    ));
    assert!(
        e.contains("`computer.guidance.pitch_program@500` changes nothing"),
        "{e}"
    );
    // An unknown column, a constraint with both bounds, nothing to solve.
    let e = message(&format!(
        "[target]\n{free}[[target.constraint]]\ncolumn = \"q_bar\"\nmax = 1.0\nmin = 0.0\ntolerance = 1.0\n"
    ));
    assert!(
        e.contains("unknown column `q_bar`") && e.contains("exactly one of `max`"),
        "{e}"
    );
    let e = message(&format!("[target]\n{free}"));
    assert!(e.contains("nothing to solve for"), "{e}");
    // Unknown keys of the problem file itself.
    let e = message(&format!("[target]\n{free}{GOAL}[[target.goals]]\n"));
    assert!(e.contains("problem.toml:") && e.contains("goals"), "{e}");
}

#[test]
fn a_goal_out_of_reach_ends_at_the_best_point_with_the_reason() {
    // 10 000 km of altitude at cut-off by the engines' thrust scale within ±10 %: the solver
    // stops at the bound, reports what is unmet, and does not claim a solution.
    let sol = solve(
        "[target]\n[[target.free]]\nkey = \"engines.core_1.thrust_scale\"\nmin = 0.9\nmax = 1.1\n[[target.goal]]\ncolumn = \"alt_m\"\nat = \"stage2_cutoff\"\nvalue = 1.0e7\ntolerance = 1.0\n",
    );
    assert_ne!(sol.ending, Ending::Converged);
    assert!(
        sol.message.contains("unmet: alt_m at stage2_cutoff"),
        "{}",
        sol.message
    );
    assert!(!sol.outcomes[0].met);
}

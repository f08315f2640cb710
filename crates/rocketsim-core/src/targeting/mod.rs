//! Trajectory design as POST does it: free parameters (any declared number, or the shape of an
//! attitude programme), terminal goals, path limits and an objective, solved by flying the
//! vehicle (`rocketsim target PROBLEM.toml`, `rocketsim.target`).
//!
//! [`problem`] reads and checks the declaration; [`solver`] is the method (POST's projected
//! gradient with a damped Newton correction), which sees only scaled numbers; this module
//! flies the points the solver asks for, in parallel on every core (each flight
//! deterministic), and gathers the result.

pub mod problem;
pub mod solver;

use rayon::prelude::*;

pub use problem::{Constraint, Free, FreeKind, Goal, Instant, Objective, Problem};
pub use solver::{Ending, Iteration, Measures};

use crate::error::{Error, InputError, InputErrors};
use crate::record::{Flight, Sample};
use crate::sim::{RunOptions, simulate};

/// The state of the vehicle proper at an instant of a flight.
fn sample_at(f: &Flight, at: &Instant) -> Result<Sample, String> {
    match at {
        Instant::End => f
            .body_samples(0)
            .last()
            .cloned()
            .ok_or_else(|| "the flight recorded nothing".to_string()),
        Instant::Event(e) => {
            let ev = f.event(e).ok_or_else(|| {
                let fired: Vec<&str> = f.events.iter().map(|e| e.name.as_str()).collect();
                format!(
                    "event `{e}` did not fire (the flight's events: {})",
                    fired.join(", ")
                )
            })?;
            f.at(0, ev.time_s)
                .ok_or_else(|| format!("no state of the vehicle at `{e}`, {} s", ev.time_s))
        }
    }
}

fn event_time(f: &Flight, e: &Option<String>, default: f64) -> Result<f64, String> {
    match e.as_deref() {
        None | Some("end") => Ok(default),
        Some(name) => f
            .event(name)
            .map(|ev| ev.time_s)
            .ok_or_else(|| format!("event `{name}` did not fire")),
    }
}

/// The largest (or smallest) value of a constraint's column over its phase.
fn extreme(f: &Flight, c: &Constraint) -> Result<f64, String> {
    let from = event_time(f, &c.from, f64::NEG_INFINITY)?;
    let to = event_time(f, &c.to, f64::INFINITY)?;
    let values = f
        .body_samples(0)
        .filter(|s| s.time_s >= from && s.time_s <= to)
        .filter_map(|s| s.value(&c.column))
        .filter(|v| !v.is_nan());
    let x = if c.upper {
        values.fold(f64::NEG_INFINITY, f64::max)
    } else {
        values.fold(f64::INFINITY, f64::min)
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!(
            "`{}` has no value between {from} s and {to} s of the flight",
            c.column
        ))
    }
}

/// How one goal, limit or objective came out in a flight, in the column's unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// What it is (`alt_m at stage2_cutoff`, `max dynamic_pressure_pa`).
    pub what: String,
    /// The value the flight gave.
    pub value: f64,
    /// What was asked (the goal's value, the limit; the objective's own value).
    pub target: f64,
    /// The tolerance.
    pub tolerance: f64,
    /// Met: within the tolerance of the goal, or inside the limit by at most the tolerance
    /// past it (the objective is always met).
    pub met: bool,
}

impl Problem {
    fn options(&self) -> RunOptions {
        RunOptions {
            fidelity: self.fidelity,
            ..RunOptions::default()
        }
    }

    /// The physical parameters at scaled point `u`.
    fn physical(&self, u: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .zip(u)
            .map(|(f, u)| f.start + u * f.scale)
            .collect()
    }

    /// Flies the vehicle with the free parameters at `x`.
    pub fn fly(&self, x: &[f64]) -> Result<Flight, Error> {
        let v = self.vehicle_at(x)?;
        simulate(&v, &self.options())
    }

    /// Every goal, limit and the objective of a flight, in their units.
    pub fn outcomes(&self, f: &Flight) -> Result<Vec<Outcome>, String> {
        let mut out = Vec::new();
        for g in &self.goals {
            let v = sample_at(f, &g.at)?.value(&g.column).unwrap_or(f64::NAN);
            out.push(Outcome {
                what: format!("{} at {}", g.column, g.at),
                value: v,
                target: g.value,
                tolerance: g.tolerance,
                met: (v - g.value).abs() <= g.tolerance,
            });
        }
        for c in &self.constraints {
            let v = extreme(f, c)?;
            let excess = if c.upper { v - c.limit } else { c.limit - v };
            out.push(Outcome {
                what: format!("{} {}", if c.upper { "max" } else { "min" }, c.column),
                value: v,
                target: c.limit,
                tolerance: c.tolerance,
                met: excess <= c.tolerance,
            });
        }
        if let Some(o) = &self.objective {
            let v = sample_at(f, &o.at)?.value(&o.column).unwrap_or(f64::NAN);
            out.push(Outcome {
                what: format!(
                    "{} {} at {}",
                    if o.maximize { "maximize" } else { "minimize" },
                    o.column,
                    o.at
                ),
                value: v,
                target: v,
                tolerance: 0.0,
                met: true,
            });
        }
        Ok(out)
    }

    /// The solver's scaled measures of a flight (`objective_scale`: the objective's unit).
    fn measures(&self, f: &Flight, objective_scale: f64) -> Result<Measures, String> {
        let o = self.outcomes(f)?;
        let (ng, nc) = (self.goals.len(), self.constraints.len());
        let goals = o[..ng]
            .iter()
            .map(|g| (g.value - g.target) / g.tolerance)
            .collect::<Vec<f64>>();
        let limits = self.constraints.iter().zip(&o[ng..ng + nc]).map(|(c, x)| {
            (if c.upper {
                x.value - c.limit
            } else {
                c.limit - x.value
            }) / c.tolerance
        });
        let objective = self.objective.as_ref().map(|obj| {
            let v = o[ng + nc].value;
            (if obj.maximize { -v } else { v }) / objective_scale
        });
        let m = Measures {
            goals,
            limits: limits.collect(),
            objective,
        };
        if (m.goals.iter().chain(&m.limits).chain(m.objective.iter())).any(|x| x.is_nan()) {
            return Err("a goal, limit or objective is NaN in this flight (not applicable at this granularity or instant)".into());
        }
        Ok(m)
    }
}

struct Flights<'a> {
    problem: &'a Problem,
    objective_scale: f64,
}

impl solver::Evaluate for Flights<'_> {
    fn evaluate(&self, points: &[Vec<f64>]) -> Vec<Result<Measures, String>> {
        points
            .par_iter()
            .map(|u| {
                let f = self
                    .problem
                    .fly(&self.problem.physical(u))
                    .map_err(|e| e.to_string())?;
                if let crate::record::Outcome::Stopped(why) = &f.outcome {
                    return Err(format!("the flight stopped: {why}"));
                }
                self.problem.measures(&f, self.objective_scale)
            })
            .collect()
    }
}

/// One iteration in the problem's units.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Its number, from 0 (the start).
    pub number: usize,
    /// The free parameters, in their units, in the problem's order.
    pub parameters: Vec<f64>,
    /// The largest goal or limit error left, in tolerances (≤ 1: met).
    pub worst: f64,
    /// The objective, in its column's unit (None without one).
    pub objective: Option<f64>,
    /// The objective's slope left along the active constraints (scaled).
    pub projected_gradient: f64,
    /// Flights flown so far.
    pub flights: usize,
}

/// A solved (or best-effort) problem.
#[derive(Debug, Clone)]
pub struct Solution {
    /// How the solver ended.
    pub ending: Ending,
    /// What to tell the user: solved, or why not and what is left.
    pub message: String,
    /// The free parameters' names and values at the last accepted point.
    pub parameters: Vec<(String, f64)>,
    /// The iterations, the start first.
    pub history: Vec<Step>,
    /// Every goal, limit and the objective in the final flight.
    pub outcomes: Vec<Outcome>,
    /// Flights flown in all.
    pub flights: usize,
    /// The final flight.
    pub flight: Flight,
    /// The vehicle with the solution applied.
    pub vehicle: crate::model::Vehicle,
}

impl Solution {
    /// The solution as `--set KEY=VALUE` assignments (a programme's shape as the file
    /// `tables` names: see [`Solution::tables`]). `table_dir` is where those tables go.
    pub fn assignments(&self, problem: &Problem, table_dir: &std::path::Path) -> Vec<String> {
        let mut out: Vec<(String, String)> = Vec::new();
        for f in &problem.free {
            if let FreeKind::Key { key, .. } = &f.kind
                && let Ok(d) = self.vehicle.get(key)
            {
                out.retain(|(k, _)| k != key);
                out.push((key.clone(), d.value.to_string()));
            }
        }
        for (key, file, _) in self.tables(problem) {
            out.push((
                key,
                format!("{:?}", table_dir.join(file).display().to_string()),
            ));
        }
        out.into_iter().map(|(k, v)| format!("{k}={v}")).collect()
    }

    /// The programmes a shape parameter changed: (key, file name, CSV text in the
    /// programme's own columns, deg).
    pub fn tables(&self, problem: &Problem) -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        for key in problem::PROGRAMME_TABLES {
            let shaped = problem
                .free
                .iter()
                .any(|f| matches!(&f.kind, FreeKind::Shape { table, .. } if table == key));
            let Some(g) = self.vehicle.guidance.as_ref() else {
                continue;
            };
            let (table, column) = match key {
                "computer.guidance.pitch_program" => (Some(&g.pitch), "pitch_deg"),
                "computer.guidance.yaw_program" => (g.yaw.as_ref(), "yaw_deg"),
                _ => (g.roll.as_ref(), "roll_deg"),
            };
            let (true, Some(t)) = (shaped, table) else {
                continue;
            };
            let mut csv = format!(
                "# {key} as `rocketsim target {}` shaped it\ntime_s,{column}\n",
                problem.file
            );
            for (x, y) in t.axis().iter().zip(t.values()) {
                csv.push_str(&format!("{x:?},{:?}\n", y.to_degrees()));
            }
            let file = format!("{}.targeted.csv", key.rsplit('.').next().unwrap_or(key));
            out.push((key.to_string(), file, csv));
        }
        out
    }
}

/// Solves a problem: from the declared start, to the goals, within the limits, toward the
/// objective. `progress` hears each iteration. Bad problems (a parameter that changes nothing,
/// a start whose flight fails or misses a goal's event) are errors; a problem without a
/// solution ends with the best point found and a message saying why.
pub fn solve(problem: &Problem, progress: &mut dyn FnMut(&Step)) -> Result<Solution, Error> {
    let input = |msg: String| Error::Input(InputErrors(vec![InputError::new(&problem.file, msg)]));
    let start: Vec<f64> = problem.free.iter().map(|f| f.start).collect();
    let first = problem.fly(&start)?;
    if let crate::record::Outcome::Stopped(why) = &first.outcome {
        return Err(input(format!(
            "the flight from the start point stopped: {why}"
        )));
    }
    let o = problem
        .outcomes(&first)
        .map_err(|e| input(format!("the flight from the start point: {e}")))?;
    let objective_scale = match &problem.objective {
        Some(obj) => obj
            .scale
            .unwrap_or_else(|| o[o.len() - 1].value.abs().max(1.0)),
        None => 1.0,
    };
    let eval = Flights {
        problem,
        objective_scale,
    };
    let settings = solver::Settings {
        lower: problem
            .free
            .iter()
            .map(|f| (f.min - f.start) / f.scale)
            .collect(),
        upper: problem
            .free
            .iter()
            .map(|f| (f.max - f.start) / f.scale)
            .collect(),
        max_iterations: problem.max_iterations,
        optimality: problem.optimality,
        fd_step: 1e-3,
    };
    let sign = |obj: &Objective| if obj.maximize { -1.0 } else { 1.0 };
    let step_of = |it: &Iteration| Step {
        number: it.number,
        parameters: problem.physical(&it.point),
        worst: it.measures.worst(),
        objective: problem.objective.as_ref().and_then(|obj| {
            it.measures
                .objective
                .map(|v| sign(obj) * v * objective_scale)
        }),
        projected_gradient: it.projected_gradient,
        flights: it.flights,
    };
    let u0 = vec![0.0; start.len()];
    let (history, ending) =
        solver::solve(&eval, &u0, &settings, &mut |it| progress(&step_of(it))).map_err(|e| match e {
            solver::SolveError::Singular(k) => input(format!(
                "free parameter `{}` changes nothing the problem measures: its goals, limits and objective are the same with it moved by {} (a thousandth of its scale); free another, or give it a larger `scale`",
                problem.free[k].name,
                problem.free[k].scale * 1e-3
            )),
            solver::SolveError::Flight(m) => Error::Run(m),
        })?;
    let last = history.last().expect("the history holds the start");
    let x = problem.physical(&last.point);
    let flights = last.flights + 1;
    let vehicle = problem.vehicle_at(&x)?;
    let flight = simulate(&vehicle, &problem.options())?;
    let outcomes = problem.outcomes(&flight).map_err(Error::Run)?;
    let at_bounds: Vec<&str> = problem
        .free
        .iter()
        .zip(&x)
        .filter(|(f, x)| **x <= f.min || **x >= f.max)
        .map(|(f, _)| f.name.as_str())
        .collect();
    let unmet: Vec<String> = outcomes
        .iter()
        .filter(|o| !o.met)
        .map(|o| {
            format!(
                "{} = {} (asked {} ± {})",
                o.what, o.value, o.target, o.tolerance
            )
        })
        .collect();
    let message = match &ending {
        Ending::Converged => format!(
            "solved in {} iterations, {flights} flights",
            history.len() - 1
        ),
        Ending::IterationLimit => format!(
            "no solution in {} iterations; the best point found is kept, with {}",
            problem.max_iterations,
            if unmet.is_empty() {
                "every goal and limit met but the objective still improving".to_string()
            } else {
                format!("unmet: {}", unmet.join("; "))
            }
        ),
        Ending::FlightFailed(e) => format!(
            "stopped at the best point found: {e}; unmet: {}",
            if unmet.is_empty() {
                "nothing".to_string()
            } else {
                unmet.join("; ")
            }
        ),
        Ending::Stalled => {
            let bounds = if at_bounds.is_empty() {
                String::new()
            } else {
                format!(" (at their bounds: {})", at_bounds.join(", "))
            };
            format!(
                "no solution within the bounds: no step reduces what is unmet{bounds}; unmet: {}",
                unmet.join("; ")
            )
        }
    };
    Ok(Solution {
        ending,
        message,
        parameters: problem.free.iter().map(|f| f.name.clone()).zip(x).collect(),
        history: history.iter().map(step_of).collect(),
        outcomes,
        flights,
        flight,
        vehicle,
    })
}

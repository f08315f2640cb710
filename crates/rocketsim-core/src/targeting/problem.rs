//! The declared targeting problem (`rocketsim target PROBLEM.toml`): its file, read with
//! line numbers, and checked against the vehicle before any flight.

use serde::Deserialize;

use crate::error::{InputError, InputErrors};
use crate::model::{Override, Vehicle};
use crate::record::Sample;
use crate::sim::Fidelity;

/// The programmes a shape parameter may change (`[[target.free]] table = ...`).
pub const PROGRAMME_TABLES: [&str; 3] = [
    "computer.guidance.pitch_program",
    "computer.guidance.yaw_program",
    "computer.guidance.roll_program",
];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemFile {
    /// The vehicle file, relative to the problem file (default: the embedded paper vehicle).
    vehicle: Option<String>,
    /// Granularity the flights fly: point-mass (default), rigid-body or multibody.
    fidelity: Option<String>,
    target: TargetSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetSpec {
    #[serde(default)]
    free: Vec<toml::Spanned<FreeSpec>>,
    #[serde(default)]
    goal: Vec<toml::Spanned<GoalSpec>>,
    #[serde(default)]
    constraint: Vec<toml::Spanned<ConstraintSpec>>,
    objective: Option<toml::Spanned<ObjectiveSpec>>,
    /// Iterations at most (default 30).
    max_iterations: Option<usize>,
    /// Largest objective slope left along the constraints at a solution, in the objective's
    /// scale per parameter scale (default 1e-3).
    optimality: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FreeSpec {
    key: Option<String>,
    table: Option<String>,
    at_s: Option<f64>,
    width_s: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
    scale: Option<f64>,
    start: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalSpec {
    column: String,
    at: Option<String>,
    value: f64,
    tolerance: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstraintSpec {
    column: String,
    max: Option<f64>,
    min: Option<f64>,
    tolerance: f64,
    from: Option<String>,
    to: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveSpec {
    minimize: Option<String>,
    maximize: Option<String>,
    at: Option<String>,
    scale: Option<f64>,
}

/// What a free parameter changes.
#[derive(Debug, Clone, PartialEq)]
pub enum FreeKind {
    /// A declared number by its dotted key (`rocketsim keys`), or one element of a declared
    /// array (`initial.attitude_ned_deg[1]`).
    Key {
        /// The dotted key without the index.
        key: String,
        /// The array element, if any.
        index: Option<usize>,
    },
    /// A change of an attitude programme's shape: `delta` (the parameter, deg) added at
    /// `at_s`, tapering linearly to nothing at `at_s ± width_s` (a width of 0 moves the one
    /// node at `at_s`).
    Shape {
        /// One of [`PROGRAMME_TABLES`].
        table: String,
        /// The centre, s of flight time.
        at_s: f64,
        /// The half-width, s.
        width_s: f64,
    },
}

/// A free parameter: what it changes, its start, bounds and scale (its units: the key's, or
/// deg for a programme's shape).
#[derive(Debug, Clone, PartialEq)]
pub struct Free {
    /// How results name it: the key (with its index), or `TABLE@AT_S`.
    pub name: String,
    /// What it changes.
    pub kind: FreeKind,
    /// The value it starts from (the declared value, or 0 for a shape).
    pub start: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// A typical change, which the solver's steps and finite differences are measured in.
    pub scale: f64,
}

/// Where a goal or an objective reads its column.
#[derive(Debug, Clone, PartialEq)]
pub enum Instant {
    /// Just after the first firing of the named event.
    Event(String),
    /// The vehicle proper's last sample.
    End,
}

impl Instant {
    fn parse(at: Option<&str>) -> Instant {
        match at {
            None | Some("end") => Instant::End,
            Some(e) => Instant::Event(e.to_string()),
        }
    }
}

impl std::fmt::Display for Instant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Instant::Event(e) => write!(f, "{e}"),
            Instant::End => write!(f, "end"),
        }
    }
}

/// A terminal condition: `column` at `at` = `value` ± `tolerance`.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// A trajectory column of the vehicle proper.
    pub column: String,
    /// Where it is read.
    pub at: Instant,
    /// The value wanted, in the column's unit.
    pub value: f64,
    /// How close is met, in the column's unit.
    pub tolerance: f64,
}

/// A path limit: the largest (`max`) or smallest (`min`) value of `column` over the flight,
/// or the part of it from `from` to `to`, within `limit` (to `tolerance`).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// A trajectory column of the vehicle proper.
    pub column: String,
    /// True: the column's maximum must stay at or below `limit`; false: its minimum above.
    pub upper: bool,
    /// The limit, in the column's unit.
    pub limit: f64,
    /// How far past the limit is still met.
    pub tolerance: f64,
    /// Start of the phase (None: the start of the flight).
    pub from: Option<String>,
    /// End of the phase (None: the end of the flight).
    pub to: Option<String>,
}

/// What is minimised or maximised: a column at an instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// A trajectory column of the vehicle proper.
    pub column: String,
    /// Where it is read.
    pub at: Instant,
    /// True to maximise.
    pub maximize: bool,
    /// Its typical size (default: its magnitude at the start, at least 1).
    pub scale: Option<f64>,
}

/// A targeting problem, read and checked against its vehicle.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The problem file as the user named it (for messages).
    pub file: String,
    /// The vehicle its flights fly.
    pub vehicle: Vehicle,
    /// Their granularity.
    pub fidelity: Fidelity,
    /// Free parameters, in the file's order.
    pub free: Vec<Free>,
    /// Terminal conditions.
    pub goals: Vec<Goal>,
    /// Path limits.
    pub constraints: Vec<Constraint>,
    /// What is optimised, if anything.
    pub objective: Option<Objective>,
    /// Iterations at most.
    pub max_iterations: usize,
    /// Largest objective slope along the constraints left at a solution.
    pub optimality: f64,
}

/// The line of a problem key (`target.free[1].key`, `target.objective`): the entry's header
/// (`[[target.free]]`, the second of them), then the field's own line within the entry.
fn locate(text: &str, key: &str) -> Option<usize> {
    let (table, rest) = match key.find('[') {
        Some(i) => (&key[..i], &key[i..]),
        None => match key.strip_prefix("target.objective") {
            Some(r) => ("target.objective", r),
            None => return None,
        },
    };
    let (index, field) = match rest.strip_prefix('[') {
        Some(r) => {
            let (n, f) = r.split_once(']')?;
            (n.parse::<usize>().ok()?, f.strip_prefix('.'))
        }
        None => (0, rest.strip_prefix('.')),
    };
    let headers = [format!("[[{table}]]"), format!("[{table}]")];
    let lines: Vec<&str> = text.lines().collect();
    let start = (0..lines.len())
        .filter(|&i| headers.iter().any(|h| lines[i].trim() == h))
        .nth(index)?;
    let Some(field) = field else {
        return Some(start + 1);
    };
    let found = (start + 1..lines.len())
        .take_while(|&i| !lines[i].trim_start().starts_with('['))
        .find(|&i| {
            let t = lines[i].trim_start();
            t.strip_prefix(field)
                .is_some_and(|r| r.trim_start().starts_with('='))
        });
    Some(found.unwrap_or(start) + 1)
}

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].lines().count().max(1)
}

impl Problem {
    /// Reads a problem file; its vehicle (if named) is read relative to it.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Problem, InputErrors> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            InputErrors(vec![InputError::new(
                &name,
                format!("cannot read the problem file: {e}"),
            )])
        })?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        Self::from_toml(&name, &text, dir, None)
    }

    /// Reads a problem from its text (`name` for messages); a `vehicle` it names is read
    /// relative to `base_dir`, and `vehicle`, when given, replaces it.
    pub fn from_toml(
        name: &str,
        text: &str,
        base_dir: &std::path::Path,
        vehicle: Option<Vehicle>,
    ) -> Result<Problem, InputErrors> {
        let file: ProblemFile = toml::from_str(text).map_err(|e| {
            let mut err = InputError::new(name, e.message().to_string());
            if let Some(s) = e.span() {
                err = err.at_line(line_of(text, s.start));
            }
            InputErrors(vec![err])
        })?;
        let vehicle = match (vehicle, &file.vehicle) {
            (Some(v), _) => v,
            (None, Some(p)) => Vehicle::load(base_dir.join(p))?,
            (None, None) => Vehicle::paper()?,
        };
        let fidelity = match file.fidelity.as_deref() {
            None => Fidelity::PointMass,
            Some(f) => Fidelity::parse(f).ok_or_else(|| {
                InputErrors(vec![
                    InputError::new(
                        name,
                        format!(
                            "unknown granularity `{f}`: one of {}",
                            Fidelity::NAMES.join(", ")
                        ),
                    )
                    .with_key("fidelity"),
                ])
            })?,
        };
        let mut errors = Vec::new();
        let t = &file.target;
        let events: Vec<String> = vehicle.events_flown().into_iter().map(|e| e.name).collect();
        let err = |errors: &mut Vec<InputError>,
                   key: String,
                   span: std::ops::Range<usize>,
                   msg: String| {
            let line = locate(text, &key).unwrap_or_else(|| line_of(text, span.start));
            errors.push(InputError::new(name, msg).at_line(line).with_key(key));
        };
        let check_event = |errors: &mut Vec<InputError>, key: String, span, e: &str| {
            if e != "end" && !events.iter().any(|x| x == e) {
                err(
                    errors,
                    key,
                    span,
                    format!(
                        "unknown event `{e}`: one of `end`, {}",
                        events
                            .iter()
                            .map(|e| format!("`{e}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
            }
        };
        let check_column = |errors: &mut Vec<InputError>, key: String, span, c: &str| {
            if !Sample::COLUMNS.contains(&c) {
                err(
                    errors,
                    key,
                    span,
                    format!(
                        "unknown column `{c}`: a trajectory.csv column of the vehicle proper (e.g. alt_m, inertial_speed_m_s, dynamic_pressure_pa, periapsis_alt_m, mass_kg)"
                    ),
                );
            }
        };

        let mut free = Vec::new();
        for (i, f) in t.free.iter().enumerate() {
            let key = format!("target.free[{i}]");
            let span = f.span();
            let f = f.get_ref();
            let (kind, fname, start) = match (&f.key, &f.table) {
                (Some(k), None) => {
                    if f.at_s.is_some() || f.width_s.is_some() {
                        err(&mut errors, key.clone(), span.clone(), "`at_s` and `width_s` belong to a programme's shape (`table = ...`), not to a `key`".into());
                        continue;
                    }
                    let (base, index) = match k.strip_suffix(']').and_then(|s| s.rsplit_once('[')) {
                        Some((b, n)) => match n.parse::<usize>() {
                            Ok(n) => (b.to_string(), Some(n)),
                            Err(_) => {
                                err(
                                    &mut errors,
                                    format!("{key}.key"),
                                    span.clone(),
                                    format!(
                                        "`{k}`: an array element is KEY[N], N a whole number from 0"
                                    ),
                                );
                                continue;
                            }
                        },
                        None => (k.clone(), None),
                    };
                    let value = match vehicle.get(&base) {
                        Ok(d) => d.value,
                        Err(e) => {
                            let m = e.0.first().map(|e| e.message.clone()).unwrap_or_default();
                            err(
                                &mut errors,
                                format!("{key}.key"),
                                span.clone(),
                                format!("`{k}`: {m} (`rocketsim keys` lists every key)"),
                            );
                            continue;
                        }
                    };
                    let number = match (&value, index) {
                        (toml::Value::Array(a), Some(n)) => a.get(n).and_then(as_f64).ok_or_else(|| {
                            format!("`{k}`: `{base}` has {} elements, of which element {n} is not a number", a.len())
                        }),
                        (toml::Value::Array(a), None) => Err(format!("`{k}` is an array of {} values: name one element, `{k}[N]`", a.len())),
                        (v, None) => as_f64(v).ok_or_else(|| format!("`{k}` is not a number (it holds {v})")),
                        (v, Some(_)) => Err(format!("`{base}` is not an array (it holds {v})")),
                    };
                    match number {
                        Ok(x) => (FreeKind::Key { key: base, index }, k.clone(), x),
                        Err(m) => {
                            err(&mut errors, format!("{key}.key"), span.clone(), m);
                            continue;
                        }
                    }
                }
                (None, Some(table)) => {
                    if !PROGRAMME_TABLES.contains(&table.as_str()) {
                        err(
                            &mut errors,
                            format!("{key}.table"),
                            span.clone(),
                            format!(
                                "`{table}`: a shape parameter changes one of {}",
                                PROGRAMME_TABLES.join(", ")
                            ),
                        );
                        continue;
                    }
                    let declared =
                        vehicle
                            .guidance
                            .as_ref()
                            .is_some_and(|g| match table.as_str() {
                                "computer.guidance.pitch_program" => true,
                                "computer.guidance.yaw_program" => g.yaw.is_some(),
                                _ => g.roll.is_some(),
                            });
                    if !declared {
                        err(
                            &mut errors,
                            format!("{key}.table"),
                            span.clone(),
                            format!("vehicle `{}` declares no `{table}`", vehicle.name),
                        );
                        continue;
                    }
                    let (Some(at_s), width_s) = (f.at_s, f.width_s.unwrap_or(0.0)) else {
                        err(&mut errors, key.clone(), span.clone(), "a programme's shape needs `at_s`, the flight time it changes (and `width_s`, its half-width, default 0: the one node)".into());
                        continue;
                    };
                    if !(at_s.is_finite() && width_s.is_finite() && width_s >= 0.0) {
                        err(
                            &mut errors,
                            key.clone(),
                            span.clone(),
                            format!(
                                "`at_s` must be finite and `width_s` finite and ≥ 0 (got {at_s}, {width_s})"
                            ),
                        );
                        continue;
                    }
                    (
                        FreeKind::Shape {
                            table: table.clone(),
                            at_s,
                            width_s,
                        },
                        format!("{table}@{at_s}"),
                        0.0,
                    )
                }
                _ => {
                    err(&mut errors, key.clone(), span.clone(), "a free parameter names either a `key` (a number of `rocketsim keys`) or a programme's `table` with `at_s`".into());
                    continue;
                }
            };
            let start = f.start.unwrap_or(start);
            let (min, max) = (
                f.min.unwrap_or(f64::NEG_INFINITY),
                f.max.unwrap_or(f64::INFINITY),
            );
            if !(min < max) || min.is_nan() || max.is_nan() {
                err(
                    &mut errors,
                    key.clone(),
                    span.clone(),
                    format!("`{fname}`: min {min} must be below max {max}"),
                );
                continue;
            }
            if !(start >= min && start <= max) {
                err(
                    &mut errors,
                    key.clone(),
                    span.clone(),
                    format!(
                        "`{fname}`: the start {start} is outside its bounds [{min}, {max}]: widen them or give `start` within them"
                    ),
                );
                continue;
            }
            let scale = f.scale.unwrap_or_else(|| {
                if (max - min).is_finite() {
                    (max - min) / 10.0
                } else {
                    (start.abs() * 0.1).max(1.0)
                }
            });
            if !(scale > 0.0 && scale.is_finite()) {
                err(
                    &mut errors,
                    format!("{key}.scale"),
                    span.clone(),
                    format!("`{fname}`: the scale must be a positive number (got {scale})"),
                );
                continue;
            }
            if free.iter().any(|x: &Free| x.name == fname) {
                err(
                    &mut errors,
                    key.clone(),
                    span.clone(),
                    format!("`{fname}` is free twice"),
                );
                continue;
            }
            free.push(Free {
                name: fname,
                kind,
                start,
                min,
                max,
                scale,
            });
        }
        if t.free.is_empty() {
            errors.push(InputError::new(name, "no free parameter: declare at least one [[target.free]] with a `key` (a number of `rocketsim keys`) or a programme's `table`").with_key("target.free"));
        }

        let mut goals = Vec::new();
        for (i, g) in t.goal.iter().enumerate() {
            let key = format!("target.goal[{i}]");
            let span = g.span();
            let g = g.get_ref();
            check_column(
                &mut errors,
                format!("{key}.column"),
                span.clone(),
                &g.column,
            );
            if let Some(at) = &g.at {
                check_event(&mut errors, format!("{key}.at"), span.clone(), at);
            }
            if !(g.tolerance > 0.0 && g.tolerance.is_finite() && g.value.is_finite()) {
                err(
                    &mut errors,
                    key.clone(),
                    span.clone(),
                    format!(
                        "the value must be finite and the tolerance a positive number (got {}, {})",
                        g.value, g.tolerance
                    ),
                );
            }
            goals.push(Goal {
                column: g.column.clone(),
                at: Instant::parse(g.at.as_deref()),
                value: g.value,
                tolerance: g.tolerance,
            });
        }
        let mut constraints = Vec::new();
        for (i, c) in t.constraint.iter().enumerate() {
            let key = format!("target.constraint[{i}]");
            let span = c.span();
            let c = c.get_ref();
            check_column(
                &mut errors,
                format!("{key}.column"),
                span.clone(),
                &c.column,
            );
            for e in [&c.from, &c.to].into_iter().flatten() {
                check_event(&mut errors, key.clone(), span.clone(), e);
            }
            let (upper, limit) = match (c.max, c.min) {
                (Some(m), None) => (true, m),
                (None, Some(m)) => (false, m),
                _ => {
                    err(&mut errors, key.clone(), span.clone(), "a constraint declares exactly one of `max` (the column's largest value stays at or below it) and `min`".into());
                    continue;
                }
            };
            if !(c.tolerance > 0.0 && c.tolerance.is_finite() && limit.is_finite()) {
                err(
                    &mut errors,
                    key.clone(),
                    span.clone(),
                    format!(
                        "the limit must be finite and the tolerance a positive number (got {limit}, {})",
                        c.tolerance
                    ),
                );
            }
            constraints.push(Constraint {
                column: c.column.clone(),
                upper,
                limit,
                tolerance: c.tolerance,
                from: c.from.clone(),
                to: c.to.clone(),
            });
        }
        let objective = t.objective.as_ref().and_then(|o| {
            let span = o.span();
            let o = o.get_ref();
            let (column, maximize) = match (&o.minimize, &o.maximize) {
                (Some(c), None) => (c.clone(), false),
                (None, Some(c)) => (c.clone(), true),
                _ => {
                    err(&mut errors, "target.objective".into(), span.clone(), "the objective declares exactly one of `minimize` and `maximize`, a column's name".into());
                    return None;
                }
            };
            check_column(&mut errors, "target.objective".into(), span.clone(), &column);
            if let Some(at) = &o.at {
                check_event(&mut errors, "target.objective.at".into(), span.clone(), at);
            }
            if o.scale.is_some_and(|s| !(s > 0.0 && s.is_finite())) {
                err(&mut errors, "target.objective.scale".into(), span.clone(), "the scale must be a positive number".into());
            }
            Some(Objective { column, at: Instant::parse(o.at.as_deref()), maximize, scale: o.scale })
        });
        if goals.is_empty() && constraints.is_empty() && objective.is_none() {
            errors.push(InputError::new(name, "nothing to solve for: declare [[target.goal]]s, [[target.constraint]]s or a [target.objective]").with_key("target"));
        }
        let optimality = t.optimality.unwrap_or(1e-3);
        if !(optimality > 0.0 && optimality.is_finite()) {
            errors.push(
                InputError::new(
                    name,
                    format!("must be a positive number (got {optimality})"),
                )
                .with_key("target.optimality"),
            );
        }
        let max_iterations = t.max_iterations.unwrap_or(30);
        if max_iterations == 0 {
            errors.push(
                InputError::new(name, "must be at least 1").with_key("target.max_iterations"),
            );
        }
        if !errors.is_empty() {
            return Err(InputErrors(errors));
        }
        let p = Problem {
            file: name.to_string(),
            vehicle,
            fidelity,
            free,
            goals,
            constraints,
            objective,
            max_iterations,
            optimality,
        };
        // Every key takes its start value back (a number the loader refuses is named now).
        let start: Vec<f64> = p.free.iter().map(|f| f.start).collect();
        p.vehicle_at(&start)?;
        Ok(p)
    }

    /// The vehicle with the free parameters at `x` (one value per [`Problem::free`]).
    pub fn vehicle_at(&self, x: &[f64]) -> Result<Vehicle, InputErrors> {
        let mut overrides = Vec::new();
        for (f, &x) in self.free.iter().zip(x) {
            if let FreeKind::Key { key, index } = &f.kind {
                overrides.push(match index {
                    None => Override::new(key.as_str(), x),
                    Some(n) => {
                        // An element: the array as declared (or as an earlier parameter left
                        // it) with element n replaced.
                        let mut a = overrides
                            .iter()
                            .rev()
                            .find(|o: &&Override| o.key == *key)
                            .map(|o| o.value.clone())
                            .unwrap_or_else(|| {
                                self.vehicle
                                    .get(key)
                                    .map(|d| d.value)
                                    .unwrap_or(toml::Value::Array(vec![]))
                            });
                        if let toml::Value::Array(v) = &mut a
                            && let Some(e) = v.get_mut(*n)
                        {
                            *e = toml::Value::Float(x);
                        }
                        Override::new(key.as_str(), a)
                    }
                });
            }
        }
        let mut v = if overrides.is_empty() {
            self.vehicle.clone()
        } else {
            self.vehicle.with_overrides(&overrides)?
        };
        for (f, &x) in self.free.iter().zip(x) {
            if let FreeKind::Shape {
                table,
                at_s,
                width_s,
            } = &f.kind
                && let Some(g) = v.guidance.as_mut()
            {
                let t = match table.as_str() {
                    "computer.guidance.pitch_program" => Some(&mut g.pitch),
                    "computer.guidance.yaw_program" => g.yaw.as_mut(),
                    _ => g.roll.as_mut(),
                };
                if let Some(t) = t {
                    *t = reshaped(t, *at_s, *width_s, x.to_radians())
                        .map_err(|e| InputErrors(vec![e.with_key(f.name.clone())]))?;
                }
            }
        }
        Ok(v)
    }
}

fn as_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `t` with `delta` added at `at_s`, tapering linearly to nothing at `at_s ± width_s`; a
/// node is added at `at_s` (and at the taper's ends) where the table has none, so the change
/// has the declared shape whatever the table's spacing.
pub fn reshaped(
    t: &crate::table::Table1,
    at_s: f64,
    width_s: f64,
    delta: f64,
) -> Result<crate::table::Table1, InputError> {
    let mut xs: Vec<f64> = t.axis().to_vec();
    for x in [at_s - width_s, at_s, at_s + width_s] {
        if !xs.contains(&x) && x > xs[0] && x < xs[xs.len() - 1] {
            xs.push(x);
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let ys: Vec<f64> = xs
        .iter()
        .map(|&x| {
            let w = if width_s > 0.0 {
                (1.0 - (x - at_s).abs() / width_s).max(0.0)
            } else if x == at_s {
                1.0
            } else {
                0.0
            };
            t.eval_clamped(x) + delta * w
        })
        .collect();
    crate::table::Table1::new(t.name.clone(), xs, ys, t.outside())
}

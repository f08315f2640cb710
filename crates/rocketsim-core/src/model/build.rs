//! Validation and resolution of a parsed vehicle file into a [`Vehicle`].
//!
//! Every check pushes an error naming the key (and so the line) and what would be valid, and
//! checking goes on, so `rocketsim validate` lists every problem at once.

use std::collections::HashMap;

use crate::error::{InputError, InputErrors};
use crate::na::{Matrix3, Vector3};
use crate::table::{CsvTable, Outside, Table1};

use super::load::{Override, ParsedFile, ReadOnce};
use super::schema::*;
use super::source::Source;
use super::vehicle::*;

mod aero;
mod avionics;
mod environment;
mod icd;
mod joints;
mod network;
mod propulsion;
mod sequence;
mod structure;

struct Ctx<'a> {
    parsed: &'a ParsedFile,
    source: &'a Source,
    errors: Vec<InputError>,
    tables: HashMap<String, Option<CsvTable>>,
    /// The tables as parsed for an earlier build from the same source.
    read: &'a ReadOnce,
    /// Keys whose values came from overrides, not from the file.
    overridden: Vec<String>,
}

impl Ctx<'_> {
    fn err(&mut self, key: &str, msg: impl Into<String>) {
        let mut msg = msg.into();
        // The line is the key's in the file, but the value at fault may be an override's.
        if let Some(o) = self
            .overridden
            .iter()
            .find(|o| key == o.as_str() || key.starts_with(&format!("{o}.")))
        {
            msg.push_str(&format!(" (the value comes from the override `{o}`)"));
        }
        let e = self.parsed.error_at(key, msg);
        self.errors.push(e);
    }

    fn positive(&mut self, key: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.err(key, format!("must be a positive number (got {v})"));
        }
    }

    fn non_negative(&mut self, key: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.err(key, format!("must be zero or positive (got {v})"));
        }
    }

    fn finite(&mut self, key: &str, v: &[f64]) {
        if v.iter().any(|x| !x.is_finite()) {
            self.err(key, format!("must be finite numbers (got {v:?})"));
        }
    }

    /// Reads a CSV named in the file at `key` (cached; an unreadable table errs once).
    fn table(&mut self, key: &str, rel: &str) -> Option<CsvTable> {
        if let Some(t) = self.tables.get(rel) {
            return t.clone();
        }
        let source = self.source;
        let parsed = self
            .read
            .table(rel, &[], || {
                let text = source.read(rel)?;
                CsvTable::parse(&source.display(rel), &text).map(|t| (t, Vec::new()))
            })
            .map(|(t, _)| t);
        let t = match parsed {
            Ok(t) => Some(t),
            Err(mut e) => {
                if e.message == "file not found" {
                    e.message =
                        format!("file not found (named by `{key}` in {})", self.parsed.name);
                }
                self.errors.push(e);
                None
            }
        };
        self.tables.insert(rel.to_string(), t.clone());
        t
    }

    fn table1(
        &mut self,
        key: &str,
        rel: &str,
        x: &str,
        y: &str,
        outside: Outside,
    ) -> Option<Table1> {
        let t = self.table(key, rel)?;
        match t.table1(x, y, outside) {
            Ok(t) => Some(t),
            Err(e) => {
                self.errors.push(e);
                None
            }
        }
    }

    fn lookup(&mut self, key: &str, name: &str, what: &str, names: &[String]) -> Option<usize> {
        let i = names.iter().position(|n| n == name);
        if i.is_none() {
            let known = if names.is_empty() {
                "none is declared".to_string()
            } else {
                format!("declared: {}", names.join(", "))
            };
            self.err(key, format!("unknown {what} `{name}` ({known})"));
        }
        i
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

pub(super) fn build(
    source: &Source,
    parsed: ParsedFile,
    overrides: Vec<Override>,
    read: std::sync::Arc<ReadOnce>,
) -> Result<Vehicle, InputErrors> {
    let mut cx = Ctx {
        parsed: &parsed,
        source,
        errors: Vec::new(),
        tables: HashMap::new(),
        read: &read,
        overridden: overrides.iter().map(|o| o.key.clone()).collect(),
    };
    let f = &parsed.file;

    // The order of the calls is the order of the messages `rocketsim validate` lists.
    let (environment, initial) = environment::environment(&mut cx, f);
    let sim = environment::simulation(&mut cx, f);

    let seg_names: Vec<String> = f.segments.keys().cloned().collect();
    let mut segments = structure::segments(&mut cx, f, &seg_names);
    let tank_names: Vec<String> = f.tanks.keys().cloned().collect();
    let tanks = structure::tanks(&mut cx, f, &seg_names);
    structure::resolve_mass_tables(&mut cx, f, &mut segments, &tanks);
    let engines = propulsion::engines(&mut cx, f, &seg_names, &tank_names);
    let engine_names: Vec<String> = f.engines.keys().cloned().collect();
    let aero = aero::aero(&mut cx, f, &seg_names);
    let joints = joints::joints(&mut cx, f, &seg_names, &segments);
    let joint_names: Vec<String> = f.joints.keys().cloned().collect();

    let guidance = sequence::guidance(&mut cx, f);
    let sensor_names: Vec<String> = f.sensors.keys().cloned().collect();
    let imus = avionics::imus(&mut cx, f, &seg_names);
    let servos = avionics::servos(&mut cx, f);
    let computer = avionics::computer(&mut cx, f, &engines, &engine_names, &sensor_names);
    let minor_frame_s = computer.as_ref().map_or(f.simulation.dt_s, |c| c.cycle_s);
    let (network, faults) = network::network(&mut cx, f, &engines, &imus, minor_frame_s);

    let sequence = sequence::sequence(
        &mut cx,
        f,
        &tank_names,
        (&engines, &engine_names),
        &joint_names,
        &sensor_names,
    );
    sequence::check_burn_coverage(&mut cx, &engines, &tanks, &sequence);

    let payload_segment = match &f.vehicle.payload_segment {
        Some(p) => cx
            .lookup("vehicle.payload_segment", p, "segment", &seg_names)
            .unwrap_or(0),
        None => 0,
    };
    let reference = reference(&mut cx, f);

    if !cx.errors.is_empty() {
        return Err(InputErrors(cx.errors));
    }
    let mut files: Vec<String> = cx.tables.keys().cloned().collect();
    files.extend(f.reference.as_ref().map(|r| r.table.clone()));
    files.sort();
    files.dedup();
    Ok(Vehicle {
        name: f.vehicle.name.clone(),
        description: f.vehicle.description.clone(),
        source: source.clone(),
        files,
        overrides,
        spec: f.clone(),
        environment,
        initial,
        sim,
        segments,
        tanks,
        engines,
        aero,
        joints,
        guidance,
        imus,
        servos,
        computer,
        network,
        faults,
        sequence,
        payload_segment,
        reference,
        read,
    })
}

/// The reference trajectory to compare the flight with: the rows of its table whose `source`
/// column is the one named.
fn reference(cx: &mut Ctx, f: &VehicleFile) -> Option<ReferenceTrajectory> {
    let source = cx.source;
    f.reference.as_ref().and_then(|r| {
        let read = cx.read.table(&r.table, &["source"], || {
            let text = source.read(&r.table)?;
            CsvTable::parse_mixed(&source.display(&r.table), &text, &["source"])
        });
        match read {
            Ok((t, text_cols)) => {
                let cols: Result<Vec<&[f64]>, _> =
                    ["time_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s"]
                        .iter()
                        .map(|c| t.column(c))
                        .collect();
                match cols {
                    Ok(c) => {
                        let points: Vec<ReferencePoint> = (0..t.lines.len())
                            .filter(|&k| text_cols[0][k] == r.source)
                            .map(|k| ReferencePoint {
                                time_s: c[0][k],
                                position_m: Vector3::new(c[1][k], c[2][k], c[3][k]),
                                velocity_m_s: Vector3::new(c[4][k], c[5][k], c[6][k]),
                            })
                            .collect();
                        if points.is_empty() {
                            cx.err(
                                "reference.source",
                                format!("no row of {} has source `{}`", r.table, r.source),
                            );
                        }
                        Some(ReferenceTrajectory {
                            points,
                            source: r.source.clone(),
                            note: r.note.clone(),
                        })
                    }
                    Err(e) => {
                        cx.errors.push(e);
                        None
                    }
                }
            }
            Err(e) => {
                cx.errors.push(e);
                None
            }
        }
    })
}

fn inertia_matrix(i: &InertiaSpec) -> Matrix3<f64> {
    Matrix3::new(i.xx, i.xy, i.xz, i.xy, i.yy, i.yz, i.xz, i.yz, i.zz)
}

fn check_inertia(cx: &mut Ctx, key: &str, m: &Matrix3<f64>) {
    if let Some(msg) = inertia_problem(m) {
        cx.err(key, msg);
    }
}

/// What is wrong with an inertia tensor, if anything: a value not finite, a principal moment
/// not positive, or principal moments that break the triangle inequality.
fn inertia_problem(m: &Matrix3<f64>) -> Option<String> {
    if m.iter().any(|v| !v.is_finite()) {
        return Some("must be finite numbers".into());
    }
    let eig = m.symmetric_eigen().eigenvalues;
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-9 * (a.abs() + b.abs() + c.abs());
    if a <= 0.0 || b <= 0.0 || c <= 0.0 {
        Some(format!(
            "principal moments must be positive (got {a:.6e}, {b:.6e}, {c:.6e} kg·m²)"
        ))
    } else if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        Some(format!(
            "principal moments {a:.6e}, {b:.6e}, {c:.6e} kg·m² break the triangle inequality (each must be at most the sum of the other two)"
        ))
    } else {
        None
    }
}

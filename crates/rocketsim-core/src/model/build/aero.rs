//! Resolution and validation of the aerodynamic configurations: which sets of segments each
//! describes, its references, and its coefficient table read by the columns its kind knows.

use super::{Ctx, v3};
use crate::error::InputError;
use crate::model::schema::{AeroKind, AeroSpec, ForceAxesSpec, VehicleFile};
use crate::na::Vector3;
use crate::parts::aero::{
    AeroModel, AeroTables, AxisymmetricTables, CoefficientTable, ForceAxes, Incidence,
    MomentReference, TERMS,
};
use crate::table::{CsvTable, Outside, Table2};

/// The second axis of a 2-D table, by its column name.
const INCIDENCE_COLUMNS: [(&str, Incidence); 2] = [
    ("alpha_deg", Incidence::Alpha),
    ("alpha_total_deg", Incidence::Total),
];

/// The aerodynamic configurations in declaration order.
pub(super) fn aero(cx: &mut Ctx, f: &VehicleFile, seg_names: &[String]) -> Vec<AeroModel> {
    let mut out = Vec::new();
    for (name, ap) in &f.aero {
        if let Some(m) = model(cx, name, ap, seg_names) {
            out.push(m);
        }
    }
    out
}

/// One configuration, or None after reporting what is wrong with it.
fn model(cx: &mut Ctx, name: &str, ap: &AeroSpec, seg_names: &[String]) -> Option<AeroModel> {
    let key = format!("aero.{name}");
    cx.positive(&format!("{key}.reference_area_m2"), ap.reference_area_m2);
    cx.non_negative(&format!("{key}.reference_length_m"), ap.reference_length_m);
    let mut stacks = Vec::new();
    for (i, stack) in ap.stacks.iter().enumerate() {
        let mut idx: Vec<usize> = stack
            .iter()
            .filter_map(|s| cx.lookup(&format!("{key}.stacks[{i}]"), s, "segment", seg_names))
            .collect();
        idx.sort_unstable();
        idx.dedup();
        stacks.push(idx);
    }
    if ap.stacks.is_empty() {
        cx.err(
            &format!("{key}.stacks"),
            "list at least one set of segments this configuration describes",
        );
    }
    let acts_on = ap
        .acts_on
        .as_ref()
        .and_then(|s| cx.lookup(&format!("{key}.acts_on"), s, "segment", seg_names));
    for (k, v) in [("ca_scale", ap.ca_scale), ("cn_scale", ap.cn_scale)] {
        if !(v.is_finite() && v >= 0.0) {
            cx.err(
                &format!("{key}.{k}"),
                format!("must be a finite number >= 0 (got {v})"),
            );
        }
    }
    let full_only = |cx: &mut Ctx, field: &str, given: bool| {
        if given && ap.kind != AeroKind::Full {
            cx.err(
                &format!("{key}.{field}"),
                format!(
                    "only a `full` configuration declares `{field}` (this one is `{}`)",
                    kind_name(ap.kind)
                ),
            );
        }
    };
    full_only(cx, "moment_reference_m", ap.moment_reference_m.is_some());
    full_only(cx, "force_axes", ap.force_axes.is_some());
    let lengths = match ap.reference_lengths_m {
        Some(l) => {
            if l.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                cx.err(
                    &format!("{key}.reference_lengths_m"),
                    format!("must be three positive lengths, roll, yaw, pitch (got {l:?})"),
                );
            }
            l
        }
        None => [ap.reference_length_m; 3],
    };
    if let Some(p) = ap.moment_reference_m {
        cx.finite(&format!("{key}.moment_reference_m"), &p);
    }
    let force_axes = match ap.force_axes.unwrap_or_default() {
        ForceAxesSpec::Body => ForceAxes::Body,
        ForceAxesSpec::Wind => ForceAxes::Wind,
    };
    let tk = format!("{key}.table");
    let csv = cx.table(&tk, &ap.table)?;
    let incidence = incidence_of(cx, &tk, &csv)?;
    let columns = Columns {
        csv: &csv,
        incidence,
    };
    let (tables, force_axes, reference) = match ap.kind {
        AeroKind::Axisymmetric => {
            columns.only(
                cx,
                &tk,
                &["ca", "cd", "cn_alpha_per_rad", "x_cp_m", "cmq_per_rad"],
            )?;
            let ca = columns.required(cx, &tk, &["ca", "cd"])?;
            let tables = AeroTables::Axisymmetric(Box::new(AxisymmetricTables {
                ca,
                cn_alpha: columns.required(cx, &tk, &["cn_alpha_per_rad"])?,
                x_cp_m: columns.required(cx, &tk, &["x_cp_m"])?,
                cmq: columns.required(cx, &tk, &["cmq_per_rad"])?,
            }));
            moments_need_lengths(cx, &key, &lengths, "its centre of pressure and damping");
            (
                tables,
                ForceAxes::Body,
                MomentReference::Point(Vector3::zeros()),
            )
        }
        AeroKind::Tumbling => {
            columns.only(cx, &tk, &["cd", "ca"])?;
            let cd = columns.required(cx, &tk, &["cd", "ca"])?;
            (
                AeroTables::Tumbling { cd },
                ForceAxes::Wind,
                MomentReference::CentreOfMass,
            )
        }
        AeroKind::Full => {
            let names: Vec<&str> = TERMS.iter().map(|t| t.column(force_axes)).collect();
            columns.only(cx, &tk, &names)?;
            let mut terms = Vec::new();
            for (k, term) in TERMS.iter().enumerate() {
                let col = term.column(force_axes);
                if csv.has_column(col) {
                    terms.push((k, columns.coefficient(cx, col)?));
                }
            }
            if terms.is_empty() {
                cx.err(
                    &tk,
                    format!(
                        "the table `{}` declares no coefficient; a `full` configuration's columns are: {}",
                        ap.table,
                        names.join(", ")
                    ),
                );
                return None;
            }
            if terms.iter().any(|(k, _)| TERMS[*k].wind.is_none()) {
                moments_need_lengths(cx, &key, &lengths, "its moment coefficients");
            }
            let reference =
                MomentReference::Point(ap.moment_reference_m.map_or(Vector3::zeros(), v3));
            (AeroTables::Full(terms), force_axes, reference)
        }
    };
    Some(AeroModel {
        name: name.to_string(),
        stacks,
        acts_on,
        reference_area_m2: ap.reference_area_m2,
        reference_lengths_m: lengths,
        moment_reference: reference,
        force_axes,
        incidence: incidence.map_or(Incidence::Alpha, |(_, i)| i),
        tables,
        ca_scale: ap.ca_scale,
        cn_scale: ap.cn_scale,
    })
}

fn kind_name(kind: AeroKind) -> &'static str {
    match kind {
        AeroKind::Axisymmetric => "axisymmetric",
        AeroKind::Tumbling => "tumbling",
        AeroKind::Full => "full",
    }
}

/// Moments are normalised by the reference lengths: they must be positive.
fn moments_need_lengths(cx: &mut Ctx, key: &str, lengths: &[f64; 3], what: &str) {
    if lengths.iter().any(|l| !(*l > 0.0)) {
        cx.err(
            &format!("{key}.reference_length_m"),
            format!(
                "must be a positive length: {what} are moment coefficients normalised by it (or declare `reference_lengths_m`)"
            ),
        );
    }
}

/// The table's second axis, if it has one: (column, angle).
fn incidence_of(
    cx: &mut Ctx,
    key: &str,
    csv: &CsvTable,
) -> Option<Option<(&'static str, Incidence)>> {
    let present: Vec<(&'static str, Incidence)> = INCIDENCE_COLUMNS
        .iter()
        .copied()
        .filter(|(c, _)| csv.has_column(c))
        .collect();
    match present.as_slice() {
        [] => Some(None),
        [one] => Some(Some(*one)),
        _ => {
            cx.errors.push(
                InputError::new(
                    &csv.file,
                    format!(
                        "the aerodynamic table named by `{key}` has one incidence axis, `alpha_deg` or `alpha_total_deg`, not both"
                    ),
                )
                .at_line(csv.header_line)
                .with_key("alpha_total_deg"),
            );
            None
        }
    }
}

/// Reads coefficient columns of one table against Mach (and its incidence axis).
struct Columns<'a> {
    csv: &'a CsvTable,
    incidence: Option<(&'static str, Incidence)>,
}

impl Columns<'_> {
    /// Every column must be the axes or one of `known`.
    fn only(&self, cx: &mut Ctx, key: &str, known: &[&str]) -> Option<()> {
        let axes = ["mach", "alpha_deg", "alpha_total_deg"];
        let unknown: Vec<&String> = self
            .csv
            .headers
            .iter()
            .filter(|h| !axes.contains(&h.as_str()) && !known.contains(&h.as_str()))
            .collect();
        if unknown.is_empty() {
            return Some(());
        }
        for name in unknown {
            cx.errors.push(
                InputError::new(
                    &self.csv.file,
                    format!(
                        "unknown column `{name}` of the aerodynamic table named by `{key}` (it reads `mach`, optionally `alpha_deg` or `alpha_total_deg`, and {})",
                        known.join(", ")
                    ),
                )
                .at_line(self.csv.header_line)
                .with_key(name.clone()),
            );
        }
        None
    }

    /// The first of `names` the table has (they are alternative names of one coefficient).
    fn required(&self, cx: &mut Ctx, key: &str, names: &[&str]) -> Option<CoefficientTable> {
        let given: Vec<&str> = names
            .iter()
            .copied()
            .filter(|n| self.csv.has_column(n))
            .collect();
        // Synonyms (`cd`, `ca`): reading the first would leave the other silently unused.
        if given.len() > 1 {
            cx.errors.push(
                InputError::new(
                    &self.csv.file,
                    format!(
                        "the aerodynamic table named by `{key}` has both `{}`: they name one coefficient, keep one",
                        given.join("` and `")
                    ),
                )
                .at_line(self.csv.header_line)
                .with_key(given[1].to_string()),
            );
            return None;
        }
        match given.first() {
            Some(n) => self.coefficient(cx, n),
            None => {
                cx.errors.push(
                    InputError::new(
                        &self.csv.file,
                        format!(
                            "missing column `{}` of the aerodynamic table named by `{key}` (the header has: {})",
                            names.join("` or `"),
                            self.csv.headers.join(", ")
                        ),
                    )
                    .at_line(self.csv.header_line)
                    .with_key(names[0].to_string()),
                );
                None
            }
        }
    }

    /// Column `name` as a table against Mach, or against Mach and the incidence.
    fn coefficient(&self, cx: &mut Ctx, name: &str) -> Option<CoefficientTable> {
        let table = match self.incidence {
            None => self
                .csv
                .table1("mach", name, Outside::Clamp)
                .map(CoefficientTable::Mach),
            Some((axis, _)) => Table2::from_long(self.csv, "mach", axis, name, Outside::Clamp)
                .map(CoefficientTable::MachIncidence),
        };
        match table {
            Ok(t) => Some(t),
            Err(e) => {
                cx.errors.push(e);
                None
            }
        }
    }
}

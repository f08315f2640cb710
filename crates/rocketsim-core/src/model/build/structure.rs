//! Resolution and validation of the vehicle's structure: the segments and their stack, and the
//! tanks they carry.

use super::{Ctx, check_inertia, inertia_matrix, inertia_problem, v3};
use crate::error::InputError;
use crate::model::schema::{MassTableSpec, VehicleFile};
use crate::model::vehicle::{Segment, SegmentMassTable};
use crate::na::{Matrix3, Vector3};
use crate::parts::{MassProperties, MassTable, Tank};

/// The segments in declaration order, each with its origin in the stack frame.
pub(super) fn segments(cx: &mut Ctx, f: &VehicleFile, seg_names: &[String]) -> Vec<Segment> {
    if seg_names.is_empty() {
        cx.err("segments", "a vehicle needs at least one segment");
    }
    let mut segments = Vec::new();
    for (name, sp) in &f.segments {
        let key = format!("segments.{name}");
        cx.finite(&format!("{key}.origin_m"), &sp.origin_m);
        let dry = match (
            &sp.mass_table,
            sp.dry_mass_kg,
            sp.dry_cg_m,
            &sp.dry_inertia_kg_m2,
        ) {
            (None, Some(m), Some(cg), Some(i)) => {
                cx.positive(&format!("{key}.dry_mass_kg"), m);
                cx.finite(&format!("{key}.dry_cg_m"), &cg);
                let inertia = inertia_matrix(i);
                check_inertia(cx, &format!("{key}.dry_inertia_kg_m2"), &inertia);
                MassProperties::new(m, v3(cg), inertia)
            }
            (Some(_), None, None, None) => MassProperties::zero(),
            (Some(_), ..) => {
                cx.err(
                    &format!("{key}.mass_table"),
                    "a segment's mass properties come from its mass_table or from dry_mass_kg, dry_cg_m and dry_inertia_kg_m2, not both",
                );
                MassProperties::zero()
            }
            (None, ..) => {
                let missing: Vec<&str> = [
                    ("dry_mass_kg", sp.dry_mass_kg.is_none()),
                    ("dry_cg_m", sp.dry_cg_m.is_none()),
                    ("dry_inertia_kg_m2", sp.dry_inertia_kg_m2.is_none()),
                ]
                .iter()
                .filter(|(_, m)| *m)
                .map(|(k, _)| *k)
                .collect();
                cx.err(
                    &key,
                    format!(
                        "missing {}: give the dry mass properties (dry_mass_kg, dry_cg_m, dry_inertia_kg_m2) or a mass_table",
                        missing.join(", ")
                    ),
                );
                MassProperties::zero()
            }
        };
        let mass_table = sp
            .mass_table
            .as_ref()
            .and_then(|t| mass_table(cx, &key, t, sp.length_m));
        for (k, v) in [("length_m", sp.length_m), ("diameter_m", sp.diameter_m)] {
            if let Some(v) = v {
                cx.positive(&format!("{key}.{k}"), v);
            }
        }
        let parent = sp.parent.as_ref().and_then(|p| {
            if p == name {
                cx.err(
                    &format!("{key}.parent"),
                    "a segment cannot be its own parent",
                );
                return None;
            }
            cx.lookup(&format!("{key}.parent"), p, "segment", seg_names)
        });
        segments.push(Segment {
            name: name.clone(),
            parent,
            origin_m: v3(sp.origin_m),
            origin_in_stack_m: Vector3::zeros(),
            dry,
            mass_table,
            length_m: sp.length_m.unwrap_or(0.0),
            diameter_m: sp.diameter_m.unwrap_or(0.0),
        });
    }
    let roots: Vec<usize> = (0..segments.len())
        .filter(|&i| segments[i].parent.is_none())
        .collect();
    if roots.len() > 1 {
        let names: Vec<&str> = roots.iter().map(|&i| segments[i].name.as_str()).collect();
        cx.err(
            &format!("segments.{}", segments[roots[1]].name),
            format!(
                "only one segment may have no parent (the root of the stack); these have none: {}",
                names.join(", ")
            ),
        );
    }
    // Stack-frame origins, walking up the parents (a cycle is an error).
    for i in 0..segments.len() {
        let mut origin = Vector3::zeros();
        let mut cur = Some(i);
        let mut steps = 0;
        while let Some(c) = cur {
            if steps > segments.len() {
                cx.err(
                    &format!("segments.{}.parent", segments[i].name),
                    "the parents form a cycle",
                );
                break;
            }
            if segments[c].parent.is_some() {
                origin += segments[c].origin_m;
            }
            cur = segments[c].parent;
            steps += 1;
        }
        segments[i].origin_in_stack_m = origin;
    }
    segments
}

/// The tanks in declaration order. A tank on a segment whose mass properties are tabulated
/// may leave out its geometry (the table holds its propellant's mass properties); then it has
/// no level sensor.
pub(super) fn tanks(cx: &mut Ctx, f: &VehicleFile, seg_names: &[String]) -> Vec<Tank> {
    let mut tanks = Vec::new();
    for (name, tp) in &f.tanks {
        let key = format!("tanks.{name}");
        let segment = cx
            .lookup(&format!("{key}.segment"), &tp.segment, "segment", seg_names)
            .unwrap_or(0);
        cx.non_negative(&format!("{key}.propellant_kg"), tp.propellant_kg);
        // As declared: a table that could not be read is its own error, not the tank's.
        let tabulated = f
            .segments
            .get(&tp.segment)
            .is_some_and(|s| s.mass_table.is_some());
        let geometry = [
            ("density_kg_m3", tp.density_kg_m3),
            ("radius_m", tp.radius_m),
            ("height_m", tp.height_m),
        ];
        let declared = geometry.iter().filter(|(_, v)| v.is_some()).count()
            + usize::from(tp.bottom_m.is_some());
        if declared == 0 && tabulated {
            if tp.level_sensor_m.is_some() {
                cx.err(
                    &format!("{key}.level_sensor_m"),
                    "a level sensor needs the tank's geometry (density_kg_m3, radius_m, height_m, bottom_m)",
                );
            }
            tanks.push(Tank {
                name: name.clone(),
                segment,
                initial_propellant_kg: tp.propellant_kg,
                density_kg_m3: 0.0,
                radius_m: 0.0,
                height_m: 0.0,
                bottom_m: Vector3::zeros(),
                level_sensor_m: None,
            });
            continue;
        }
        for (k, v) in geometry {
            match v {
                Some(v) => cx.positive(&format!("{key}.{k}"), v),
                None => cx.err(
                    &format!("{key}.{k}"),
                    if tabulated {
                        "missing: give the whole geometry (density_kg_m3, radius_m, height_m, bottom_m) or none (the segment's mass_table holds the propellant)"
                    } else {
                        "missing (a tank's geometry places its propellant; or tabulate its segment's mass properties with a mass_table)"
                    },
                ),
            }
        }
        let bottom = tp.bottom_m.unwrap_or([0.0; 3]);
        match tp.bottom_m {
            Some(b) => cx.finite(&format!("{key}.bottom_m"), &b),
            None => cx.err(&format!("{key}.bottom_m"), "missing"),
        }
        let (density, radius, height) = (
            tp.density_kg_m3.unwrap_or(0.0),
            tp.radius_m.unwrap_or(0.0),
            tp.height_m.unwrap_or(0.0),
        );
        let tank = Tank {
            name: name.clone(),
            segment,
            initial_propellant_kg: tp.propellant_kg,
            density_kg_m3: density,
            radius_m: radius,
            height_m: height,
            bottom_m: v3(bottom),
            level_sensor_m: tp.level_sensor_m,
        };
        if density > 0.0
            && radius > 0.0
            && height > 0.0
            && tp.propellant_kg > tank.capacity_kg() * (1.0 + 1e-9)
        {
            cx.err(
                &format!("{key}.propellant_kg"),
                format!(
                    "{} kg does not fit: the tank holds at most {:.3} kg (density × π r² × height)",
                    tp.propellant_kg,
                    tank.capacity_kg()
                ),
            );
        }
        if let Some(h) = tp.level_sensor_m
            && !(h.is_finite() && h >= 0.0 && h <= height)
        {
            cx.err(
                &format!("{key}.level_sensor_m"),
                format!("must be within the tank, [0, {height}] m (got {h})"),
            );
        }
        tanks.push(tank);
    }
    tanks
}

/// The columns of a mass table: the abscissa, then mass, centre of mass and the inertia's
/// diagonal; the products are optional.
const MASS_COLUMNS: [&str; 8] = [
    "consumed_kg",
    "mass_kg",
    "cg_x_m",
    "cg_y_m",
    "cg_z_m",
    "ixx_kg_m2",
    "iyy_kg_m2",
    "izz_kg_m2",
];

/// A segment's mass table read from its CSV and checked row by row (the consumption from 0,
/// increasing; a positive mass; an inertia with positive principal moments that meet the
/// triangle inequality; the centre of mass within the segment's declared length); its tanks
/// are named, not yet resolved ([`resolve_mass_tables`]).
fn mass_table(
    cx: &mut Ctx,
    key: &str,
    spec: &MassTableSpec,
    length_m: Option<f64>,
) -> Option<SegmentMassTable> {
    let tk = format!("{key}.mass_table.table");
    let csv = cx.table(&tk, &spec.table)?;
    let mut cols = Vec::new();
    for c in MASS_COLUMNS {
        match csv.column(c) {
            Ok(x) => cols.push(x.to_vec()),
            Err(e) => {
                cx.errors.push(e);
                return None;
            }
        }
    }
    let optional = |c: &str| {
        csv.has_column(c)
            .then(|| csv.column(c).map(|x| x.to_vec()).ok())
            .flatten()
    };
    let (ixy, ixz, iyz) = (
        optional("ixy_kg_m2"),
        optional("ixz_kg_m2"),
        optional("iyz_kg_m2"),
    );
    let n = cols[0].len();
    let line = |i: usize| csv.lines.get(i).copied().unwrap_or(csv.header_line);
    let bad = |i: usize, col: &str, msg: String| {
        InputError::new(csv.file.clone(), msg)
            .at_line(line(i))
            .with_key(col.to_string())
    };
    let mut errors = Vec::new();
    if n < 2 {
        errors.push(
            InputError::new(
                csv.file.clone(),
                "a mass table needs at least two rows (full, and as far as it goes)",
            )
            .at_line(csv.header_line),
        );
    }
    let mut nodes = Vec::with_capacity(n);
    for i in 0..n {
        let x = cols[0][i];
        if i == 0 && x != 0.0 {
            errors.push(bad(
                i,
                "consumed_kg",
                format!("must start at 0, the segment full (got {x})"),
            ));
        }
        if i > 0 && !(x > cols[0][i - 1]) {
            errors.push(bad(
                i,
                "consumed_kg",
                format!("must increase strictly: {x} follows {}", cols[0][i - 1]),
            ));
        }
        let m = cols[1][i];
        if !(m.is_finite() && m > 0.0) {
            errors.push(bad(
                i,
                "mass_kg",
                format!("must be a positive mass (got {m})"),
            ));
        }
        let cg = Vector3::new(cols[2][i], cols[3][i], cols[4][i]);
        if let Some(l) = length_m
            && !(cg.x >= 0.0 && cg.x <= l)
        {
            errors.push(bad(
                i,
                "cg_x_m",
                format!("{} m lies outside the segment's length, [0, {l}] m", cg.x),
            ));
        }
        let p = |c: &Option<Vec<f64>>| c.as_ref().map_or(0.0, |v| v[i]);
        let inertia = Matrix3::new(
            cols[5][i],
            p(&ixy),
            p(&ixz),
            p(&ixy),
            cols[6][i],
            p(&iyz),
            p(&ixz),
            p(&iyz),
            cols[7][i],
        );
        if let Some(msg) = inertia_problem(&inertia) {
            errors.push(bad(i, "ixx_kg_m2", format!("the inertia {msg}")));
        }
        nodes.push(MassProperties::new(m, cg, inertia));
    }
    if !errors.is_empty() {
        cx.errors.extend(errors);
        return None;
    }
    Some(SegmentMassTable {
        table: std::sync::Arc::new(MassTable {
            consumed_kg: cols[0].clone(),
            nodes,
        }),
        tanks: Vec::new(),
        initial_kg: Vec::new(),
    })
}

/// The tanks each mass table follows: named as tanks or as engines (an engine's tank); its
/// last row may not consume more than they hold.
pub(super) fn resolve_mass_tables(
    cx: &mut Ctx,
    f: &VehicleFile,
    segments: &mut [Segment],
    tanks: &[Tank],
) {
    let tank_names: Vec<String> = tanks.iter().map(|t| t.name.clone()).collect();
    for (s, (name, sp)) in f.segments.iter().enumerate() {
        let (Some(spec), Some(table)) = (&sp.mass_table, segments[s].mass_table.as_mut()) else {
            continue;
        };
        let key = format!("segments.{name}.mass_table.consumed");
        if spec.consumed.is_empty() {
            cx.err(
                &key,
                "name the tanks (or engines) whose propellant the table follows",
            );
        }
        for n in &spec.consumed {
            let tank = match tank_names.iter().position(|t| t == n) {
                Some(i) => Some(i),
                None => match f.engines.get(n) {
                    Some(e) => tank_names.iter().position(|t| *t == e.tank),
                    None => {
                        let mut known = tank_names.clone();
                        known.extend(f.engines.keys().cloned());
                        cx.err(
                            &key,
                            format!("unknown tank or engine `{n}` (known: {})", known.join(", ")),
                        );
                        None
                    }
                },
            };
            if let Some(i) = tank
                && !table.tanks.contains(&i)
            {
                table.tanks.push(i);
                table.initial_kg.push(tanks[i].initial_propellant_kg);
            }
        }
        let held: f64 = table.initial_kg.iter().sum();
        let last = table.table.consumed_kg.last().copied().unwrap_or(0.0);
        if !table.tanks.is_empty() && last > held * (1.0 + 1e-9) {
            cx.err(
                &format!("segments.{name}.mass_table.table"),
                format!(
                    "its last row consumes {last} kg, past the {held} kg its tanks ({}) hold",
                    table
                        .tanks
                        .iter()
                        .map(|&i| tanks[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
    }
}

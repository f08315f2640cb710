//! Resolution and validation of the propulsion: the engine types (thrust and flow, throttle,
//! nozzle, gimbal) and the engines that instance them.

use std::collections::HashMap;

use super::{Ctx, v3};
use crate::error::InputError;
use crate::model::schema::VehicleFile;
use crate::parts::{Engine, ThrustCurve};
use crate::table::{Outside, Table1};

/// A resolved engine type: thrust curve, throttle table, nozzle exit area (m²) and gimbal
/// limit (rad).
type EngineType = (
    std::sync::Arc<ThrustCurve>,
    Option<std::sync::Arc<Table1>>,
    f64,
    f64,
);

/// The engine types that resolve, by name.
fn engine_types(cx: &mut Ctx, f: &VehicleFile) -> HashMap<String, EngineType> {
    let mut types: HashMap<String, EngineType> = HashMap::new();
    for (name, et) in &f.engine_types {
        let key = format!("engine_types.{name}");
        cx.non_negative(
            &format!("{key}.nozzle_exit_area_m2"),
            et.nozzle_exit_area_m2,
        );
        cx.non_negative(&format!("{key}.start_transient_s"), et.start_transient_s);
        if !(et.gimbal_limit_deg.is_finite() && (0.0..=30.0).contains(&et.gimbal_limit_deg)) {
            cx.err(
                &format!("{key}.gimbal_limit_deg"),
                format!(
                    "must be within [0, 30] degrees (got {})",
                    et.gimbal_limit_deg
                ),
            );
        }
        let curve = match (&et.thrust_table, et.thrust_vac_n, et.isp_vac_s) {
            (Some(file), None, None) => {
                let file = file.clone();
                let tk = format!("{key}.thrust_table");
                let th = cx.table1(&tk, &file, "burn_time_s", "thrust_vac_N", Outside::Clamp);
                let mf = cx.table1(&tk, &file, "burn_time_s", "mass_flow_kg_s", Outside::Clamp);
                if let Some(t) = cx.table(&tk, &file) {
                    for col in ["thrust_vac_N", "mass_flow_kg_s"] {
                        if let Ok(c) = t.column(col)
                            && let Some(i) = c.iter().position(|v| *v < 0.0)
                        {
                            cx.errors.push(
                                InputError::new(
                                    &t.file,
                                    format!("must not be negative (got {})", c[i]),
                                )
                                .at_line(t.lines[i])
                                .with_key(col),
                            );
                        }
                    }
                }
                match (th, mf) {
                    (Some(th), Some(mf)) => {
                        let max = mf.values().iter().copied().fold(0.0, f64::max);
                        Some(ThrustCurve::Table {
                            thrust_vac_n: th,
                            mass_flow_kg_s: mf,
                            max_mass_flow_kg_s: max,
                        })
                    }
                    _ => None,
                }
            }
            (None, Some(t), Some(isp)) => {
                cx.non_negative(&format!("{key}.thrust_vac_n"), t);
                cx.positive(&format!("{key}.isp_vac_s"), isp);
                Some(ThrustCurve::Rated {
                    thrust_vac_n: t,
                    mass_flow_kg_s: t / (isp * crate::env::constants::G0_M_S2),
                    start_transient_s: et.start_transient_s,
                })
            }
            _ => {
                cx.err(
                    &key,
                    "declare either `thrust_table` (a CSV of burn_time_s, thrust_vac_N, mass_flow_kg_s) or both `thrust_vac_n` and `isp_vac_s`",
                );
                None
            }
        };
        let throttle = et.throttle_table.clone().and_then(|file| {
            let t = cx.table1(
                &format!("{key}.throttle_table"),
                &file,
                "time_s",
                "throttle",
                Outside::Clamp,
            )?;
            if let Some(i) = t.values().iter().position(|k| !(0.0..=1.5).contains(k)) {
                let tab = cx.table(&key, &file);
                if let Some(tab) = tab {
                    cx.errors.push(
                        InputError::new(
                            &tab.file,
                            format!("a throttle must be within [0, 1.5] (got {})", t.values()[i]),
                        )
                        .at_line(tab.lines[i])
                        .with_key("throttle"),
                    );
                }
            }
            Some(t)
        });
        if let Some(curve) = curve {
            types.insert(
                name.clone(),
                (
                    std::sync::Arc::new(curve),
                    throttle.map(std::sync::Arc::new),
                    et.nozzle_exit_area_m2,
                    et.gimbal_limit_deg.to_radians(),
                ),
            );
        }
    }
    types
}

/// The engines in declaration order; one whose type, segment or tank does not resolve is left
/// out (its error is pushed, so the build fails and the indices into the engine names never
/// reach the flight).
pub(super) fn engines(
    cx: &mut Ctx,
    f: &VehicleFile,
    seg_names: &[String],
    tank_names: &[String],
) -> Vec<Engine> {
    let types = engine_types(cx, f);
    let type_names: Vec<String> = f.engine_types.keys().cloned().collect();
    let servo_names: Vec<String> = f.servos.keys().cloned().collect();
    let mut engines = Vec::new();
    for (name, ep) in &f.engines {
        let key = format!("engines.{name}");
        let segment = cx.lookup(&format!("{key}.segment"), &ep.segment, "segment", seg_names);
        let tank = cx.lookup(&format!("{key}.tank"), &ep.tank, "tank", tank_names);
        cx.lookup(
            &format!("{key}.type"),
            &ep.engine_type,
            "engine type",
            &type_names,
        );
        let servo = ep
            .servo
            .as_ref()
            .and_then(|s| cx.lookup(&format!("{key}.servo"), s, "servo", &servo_names));
        cx.positive(&format!("{key}.thrust_scale"), ep.thrust_scale);
        cx.positive(&format!("{key}.isp_scale"), ep.isp_scale);
        cx.finite(&format!("{key}.gimbal_point_m"), &ep.gimbal_point_m);
        cx.finite(&format!("{key}.misalignment_deg"), &ep.misalignment_deg);
        let Some((curve, throttle, area, limit)) = types.get(&ep.engine_type).cloned() else {
            continue;
        };
        let (Some(segment), Some(tank)) = (segment, tank) else {
            continue;
        };
        engines.push(Engine {
            name: name.clone(),
            segment,
            tank,
            curve,
            throttle,
            exit_area_m2: area,
            gimbal_point_m: v3(ep.gimbal_point_m),
            gimbal_limit_rad: limit,
            thrust_scale: ep.thrust_scale,
            isp_scale: ep.isp_scale,
            misalignment_rad: [
                ep.misalignment_deg[0].to_radians(),
                ep.misalignment_deg[1].to_radians(),
            ],
            servo,
        });
    }
    engines
}

//! Resolution and validation of the guidance programs and of the event sequence: triggers,
//! conditions, the engines, joints and IMUs the events act on, and the burns they imply.

use super::Ctx;
use crate::model::schema::{ConditionSpec, Named, TankSpec, VehicleFile};
use crate::model::vehicle::{Condition, Event, Guidance, Quantity, Trigger};
use crate::parts::{Engine, Tank};
use crate::table::{Outside, Table1};

/// The attitude programs of the guidance (None without `[computer]` or without a readable pitch
/// program).
pub(super) fn guidance(cx: &mut Ctx, f: &VehicleFile) -> Option<Guidance> {
    let guidance = f.computer.as_ref().map(|c| {
        let g = &c.guidance;
        let deg_table = |cx: &mut Ctx, key: &str, file: &str, col: &str| {
            cx.table1(key, file, "time_s", col, Outside::Clamp)
                .and_then(|t| {
                    let rad: Vec<f64> = t.values().iter().map(|v| v.to_radians()).collect();
                    Table1::new(t.name.clone(), t.axis().to_vec(), rad, Outside::Clamp).ok()
                })
        };
        let pitch = deg_table(
            cx,
            "computer.guidance.pitch_program",
            &g.pitch_program,
            "pitch_deg",
        );
        let yaw = g
            .yaw_program
            .as_ref()
            .and_then(|p| deg_table(cx, "computer.guidance.yaw_program", p, "yaw_deg"));
        let roll = g
            .roll_program
            .as_ref()
            .and_then(|p| deg_table(cx, "computer.guidance.roll_program", p, "roll_deg"));
        pitch.map(|pitch| Guidance { pitch, yaw, roll })
    });
    guidance.flatten()
}

/// The events in declaration order.
pub(super) fn sequence(
    cx: &mut Ctx,
    f: &VehicleFile,
    tank_names: &[String],
    engine_names: &[String],
    joint_names: &[String],
    sensor_names: &[String],
) -> Vec<Event> {
    let init = &f.initial;
    let event_names: Vec<String> = f.sequence.iter().map(|e| e.name.clone()).collect();
    let mut sequence = Vec::new();
    let mut ignited_by: std::collections::HashMap<String, String> =
        std::collections::HashMap::new();
    for (i, ev) in f.sequence.iter().enumerate() {
        for e in &ev.ignite {
            if let Some(first) = ignited_by.insert(e.clone(), ev.name.clone()) {
                cx.err(
                    &format!("sequence[{i}].ignite"),
                    format!(
                        "engine `{e}` is already ignited by event `{first}`: an engine ignites once (restarts are not modelled)"
                    ),
                );
            }
        }
        let key = format!("sequence[{i}]");
        if event_names[..i].contains(&ev.name) {
            cx.err(
                &format!("{key}.name"),
                format!("the event name `{}` is used twice", ev.name),
            );
        }
        let built_in = match ev.name.as_str() {
            crate::sim::IMPACT_EVENT => Some("when the vehicle proper reaches the ground"),
            crate::sim::RAIL_EXIT_EVENT => Some("when the vehicle leaves its launch rail"),
            _ => None,
        };
        if let Some(when) = built_in {
            cx.err(
                &format!("{key}.name"),
                format!(
                    "`{}` is the built-in event a run fires {when}: name this one otherwise",
                    ev.name
                ),
            );
        }
        let n_triggers =
            ev.at_s.is_some() as u8 + ev.after.is_some() as u8 + ev.when.is_some() as u8;
        if n_triggers != 1 {
            cx.err(
                &key,
                format!(
                    "event `{}` needs exactly one trigger: `at_s`, `after` (+ `delay_s`) or `when`",
                    ev.name
                ),
            );
        }
        if ev.after.is_none() && ev.delay_s != 0.0 {
            cx.err(&format!("{key}.delay_s"), "`delay_s` goes with `after`");
        }
        let trigger = if let Some(t) = ev.at_s {
            cx.finite(&format!("{key}.at_s"), &[t]);
            Trigger::At(t)
        } else if let Some(a) = &ev.after {
            cx.non_negative(&format!("{key}.delay_s"), ev.delay_s);
            let idx = cx
                .lookup(&format!("{key}.after"), a, "event", &event_names)
                .unwrap_or(0);
            Trigger::After {
                event: idx,
                delay_s: ev.delay_s,
            }
        } else if let Some(w) = &ev.when {
            Trigger::When(condition(
                cx,
                &format!("{key}.when"),
                w,
                tank_names,
                &f.tanks,
            ))
        } else {
            Trigger::At(f64::INFINITY)
        };
        let ignite = ev
            .ignite
            .iter()
            .filter_map(|e| cx.lookup(&format!("{key}.ignite"), e, "engine", engine_names))
            .collect();
        let cutoff = ev
            .cutoff
            .iter()
            .filter_map(|e| cx.lookup(&format!("{key}.cutoff"), e, "engine", engine_names))
            .collect();
        let separate = ev
            .separate
            .iter()
            .filter_map(|j| cx.lookup(&format!("{key}.separate"), j, "joint", joint_names))
            .collect();
        let switch_imu = ev
            .switch_imu
            .as_ref()
            .and_then(|imu| cx.lookup(&format!("{key}.switch_imu"), imu, "sensor", sensor_names));
        if ev.release && !init.hold_down {
            cx.err(
                &format!("{key}.release"),
                "there is nothing to release: `initial.hold_down` is false",
            );
        }
        let cause = ev.note.clone().unwrap_or_else(|| match &trigger {
            Trigger::At(t) => format!("at {t} s"),
            Trigger::After { delay_s, .. } => {
                format!("{delay_s} s after {}", ev.after.clone().unwrap_or_default())
            }
            Trigger::When(_) => "condition became true".to_string(),
        });
        sequence.push(Event {
            name: ev.name.clone(),
            trigger,
            cause,
            ignite,
            cutoff,
            separate,
            release: ev.release,
            switch_imu,
            rcs: ev.rcs,
            end: ev.end,
        });
    }
    // Cycles of `after`: follow each chain; a chain longer than the sequence loops.
    for i in 0..sequence.len() {
        let mut cur = i;
        for _ in 0..=sequence.len() {
            match sequence[cur].trigger {
                Trigger::After { event, .. } => cur = event,
                _ => break,
            }
            if cur == i {
                cx.err(
                    &format!("sequence[{i}].after"),
                    format!(
                        "event `{}` waits for itself through a cycle of `after`",
                        sequence[i].name
                    ),
                );
                break;
            }
        }
    }
    if init.hold_down && !sequence.iter().any(|e| e.release) {
        cx.err(
            "initial.hold_down",
            "the vehicle is held down but no event of the sequence has `release = true`",
        );
    }
    sequence
}

fn condition(
    cx: &mut Ctx,
    key: &str,
    w: &ConditionSpec,
    tank_names: &[String],
    tanks: &Named<TankSpec>,
) -> Condition {
    let forms = w.level_sensor.is_some() as u8
        + w.quantity.is_some() as u8
        + w.guidance_cutoff.is_some() as u8;
    if forms != 1 {
        cx.err(key, "a condition takes exactly one of `level_sensor`, `quantity` (with `above` or `below`) or `guidance_cutoff`");
    }
    if let Some(list) = &w.level_sensor {
        let mut idx = Vec::new();
        for t in list {
            if let Some(i) = cx.lookup(&format!("{key}.level_sensor"), t, "tank", tank_names) {
                if tanks[i].level_sensor_m.is_none() {
                    cx.err(
                        &format!("{key}.level_sensor"),
                        format!("tank `{t}` has no `level_sensor_m`"),
                    );
                }
                idx.push(i);
            }
        }
        if list.is_empty() {
            cx.err(&format!("{key}.level_sensor"), "name at least one tank");
        }
        return Condition::LevelSensor(idx);
    }
    if let Some(q) = &w.quantity {
        let Some(quantity) = Quantity::parse(q) else {
            cx.err(
                &format!("{key}.quantity"),
                format!(
                    "unknown quantity `{q}` (one of: {}, or any trajectory.csv column: {})",
                    Quantity::NAMES.join(", "),
                    crate::record::Sample::COLUMNS[1..].join(", ")
                ),
            );
            return Condition::GuidanceCutoff;
        };
        if w.above.iter().chain(w.below.iter()).any(|x| !x.is_finite()) {
            cx.err(key, "`above` and `below` take a finite number");
        }
        return match (w.above, w.below) {
            (Some(a), None) => Condition::Above(quantity, a),
            (None, Some(b)) => Condition::Below(quantity, b),
            _ => {
                cx.err(
                    key,
                    "a quantity condition takes exactly one of `above` or `below`",
                );
                Condition::Above(quantity, f64::INFINITY)
            }
        };
    }
    if w.above.is_some() || w.below.is_some() {
        cx.err(key, "`above` and `below` go with `quantity`");
    }
    if w.guidance_cutoff == Some(false) {
        cx.err(
            &format!("{key}.guidance_cutoff"),
            "must be `true` (or leave the condition out)",
        );
    }
    let has_gains = cx
        .parsed
        .file
        .computer
        .as_ref()
        .is_some_and(|c| c.guidance.cutoff_gains.is_some());
    if !has_gains {
        cx.err(
            &format!("{key}.guidance_cutoff"),
            "needs `computer.guidance.cutoff_gains` (write them with `rocketsim guidance design`)",
        );
    }
    Condition::GuidanceCutoff
}

/// Refuses thrust tables that run out before the engine's propellant does: an engine would
/// otherwise keep flowing at the table's last value, which no test stand measured.
pub(super) fn check_burn_coverage(
    cx: &mut Ctx,
    engines: &[Engine],
    tanks: &[Tank],
    sequence: &[Event],
) {
    let mut checked: Vec<CheckedTank> = Vec::new();
    for (ti, tank) in tanks.iter().enumerate() {
        let fed: Vec<&Engine> = engines.iter().filter(|e| e.tank == ti).collect();
        if fed.is_empty() || fed.iter().all(|e| e.table_end_s().is_infinite()) {
            continue;
        }
        let usable = tank.initial_propellant_kg - tank.propellant_at_sensor().unwrap_or(0.0);
        // Ignition time of each engine (from timed events; conditions cannot be known here).
        let ign = |e: &Engine| {
            let idx = engines.iter().position(|x| std::ptr::eq(x, e));
            sequence.iter().find_map(|ev| match ev.trigger {
                Trigger::At(t) if idx.is_some_and(|i| ev.ignite.contains(&i)) => Some(t),
                _ => None,
            })
        };
        // Found once: the search per engine and per tick was most of a vehicle's build.
        // Identical engines lit together (the core's two, stage 2's four) flow as one, times
        // their number.
        let mut feeds: Vec<Feed> = Vec::new();
        for e in &fed {
            let ignition_s = ign(e);
            match feeds
                .iter_mut()
                .find(|f| f.ignition_s == ignition_s && f.engine.same_output_as(e))
            {
                Some(twin) => twin.count += 1.0,
                None => feeds.push(Feed {
                    engine: e,
                    ignition_s,
                    count: 1.0,
                }),
            }
        }
        // A tank fed as one already checked (the four boosters) burns as that one did.
        let known = checked.iter().find(|c| {
            c.usable == usable
                && c.feeds.len() == feeds.len()
                && c.feeds.iter().zip(&feeds).all(|(a, b)| a.flows_as(b))
        });
        let overrun = match known {
            Some(c) => c.overrun,
            None => {
                let overrun = burn_overrun(&feeds, usable);
                checked.push(CheckedTank {
                    usable,
                    feeds,
                    overrun,
                });
                overrun
            }
        };
        if let Some((t_end, t)) = overrun {
            let e = fed[0];
            cx.err(
                &format!("engines.{}.type", e.name),
                format!(
                    "the thrust table ends at burn time {:.3} s (flight time {:.3} s) but tank `{}` feeds the engine until about {:.3} s: extend the table to cover the burn",
                    e.table_end_s(),
                    t_end,
                    tank.name,
                    t
                ),
            );
        }
    }
}

/// Engines of one tank that flow alike: `count` identical engines lit at `ignition_s`.
struct Feed<'a> {
    engine: &'a Engine,
    /// From a timed event; `None` for an engine lit by a condition (it cannot be known here).
    ignition_s: Option<f64>,
    count: f64,
}

impl Feed<'_> {
    fn flows_as(&self, other: &Feed) -> bool {
        self.ignition_s == other.ignition_s
            && self.count == other.count
            && self.engine.same_output_as(other.engine)
    }
}

/// A tank whose burn was integrated: its usable propellant (kg), its feeds, and what
/// [`burn_overrun`] found.
struct CheckedTank<'a> {
    usable: f64,
    feeds: Vec<Feed<'a>>,
    overrun: Option<(f64, f64)>,
}

/// Integrates a tank's feeds at full throttle until its `usable` propellant is gone; returns
/// when the first thrust table ends and when the tank would be empty, if that is after it.
fn burn_overrun(feeds: &[Feed], usable: f64) -> Option<(f64, f64)> {
    let t0 = feeds.iter().filter_map(|f| f.ignition_s).reduce(f64::min)?;
    let dt = 0.01;
    let mut used = 0.0;
    let mut t = t0;
    let t_end = feeds
        .iter()
        .filter_map(|f| f.ignition_s.map(|ti| ti + f.engine.table_end_s()))
        .fold(f64::INFINITY, f64::min);
    while used < usable && t < t_end + 1e3 {
        let flow: f64 = feeds
            .iter()
            .map(|f| {
                f.ignition_s.map_or(0.0, |ti| {
                    f.count * f.engine.mass_flow_kg_s(t - ti + dt / 2.0, t)
                })
            })
            .sum();
        if flow <= 0.0 && t > t_end {
            break;
        }
        used += flow * dt;
        t += dt;
    }
    // One step of slack: the burn and the table may end on the same tick.
    (used >= usable && t > t_end + 2.0 * dt).then_some((t_end, t))
}

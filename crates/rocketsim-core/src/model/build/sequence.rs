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
    (engines, engine_names): (&[Engine], &[String]),
    joint_names: &[String],
    sensor_names: &[String],
) -> Vec<Event> {
    let init = &f.initial;
    let event_names: Vec<String> = f.sequence.iter().map(|e| e.name.clone()).collect();
    // The events the run watches for itself follow the declared ones (their indices too):
    // `after` may name them (`after = "stage1_depleted"`), a declared event may not take
    // their names.
    let tank_list: Vec<&str> = tank_names.iter().map(String::as_str).collect();
    let engine_list: Vec<(&str, usize)> =
        engines.iter().map(|e| (e.name.as_str(), e.tank)).collect();
    let watched = crate::model::watched_event_names(&tank_list, &engine_list, init.rail.is_some());
    let mut after_names = event_names.clone();
    after_names.extend(watched.iter().cloned());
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
            crate::model::run::IMPACT_EVENT => Some("when the vehicle proper reaches the ground"),
            crate::model::run::RAIL_EXIT_EVENT => Some("when the vehicle leaves its launch rail"),
            n if watched.iter().any(|w| w == n) && n.ends_with("_depleted") => {
                Some("when that tank runs dry under a burning engine")
            }
            n if watched.iter().any(|w| w == n) => {
                Some("when that engine stops thrusting of itself")
            }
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
                .lookup(&format!("{key}.after"), a, "event", &after_names)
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
    // Cycles of `after`: follow each chain; a chain longer than the sequence loops (one that
    // reaches a watched event ends there).
    for i in 0..sequence.len() {
        let mut cur = i;
        for _ in 0..=sequence.len() {
            match sequence.get(cur).map(|e| &e.trigger) {
                Some(Trigger::After { event, .. }) => cur = *event,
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
                    crate::model::run::TRAJECTORY_COLUMNS[1..].join(", ")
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
        let feeds = feeds_of(engines, ti, sequence);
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

/// The engines that tank `tank` feeds, identical ones lit together (the core's two, stage
/// 2's four) as one feed times their number; each lit at its timed ignition (an ignition by a
/// condition cannot be known here).
fn feeds_of<'a>(engines: &'a [Engine], tank: usize, sequence: &[Event]) -> Vec<Feed<'a>> {
    let ignition = |i: usize| {
        sequence.iter().find_map(|ev| match ev.trigger {
            Trigger::At(t) if ev.ignite.contains(&i) => Some(t),
            _ => None,
        })
    };
    let mut feeds: Vec<Feed> = Vec::new();
    for (i, e) in engines.iter().enumerate().filter(|(_, e)| e.tank == tank) {
        let ignition_s = ignition(i);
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
    feeds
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

/// When a tank's feeds have drawn its `usable` propellant: the first time the integral of
/// their flow reaches it, if it does within [`BURN_HORIZON_S`] of the first table's end;
/// returns that end and the time, if the time is more than [`BURN_SLACK_S`] after it.
///
/// Each feed's flow is its throttle (linear in flight time between the throttle table's
/// nodes) times its curve's flow (linear in burn time between the thrust table's nodes, or
/// the rated engine's ramp), so the tank's flow is a quadratic between the nodes of them all,
/// which Simpson's rule integrates exactly. (It was summed in 10 ms ticks: more than half of
/// a dispersed vehicle's build, which a campaign repeats for every run.)
fn burn_overrun(feeds: &[Feed], usable: f64) -> Option<(f64, f64)> {
    let t0 = feeds.iter().filter_map(|f| f.ignition_s).reduce(f64::min)?;
    let t_end = feeds
        .iter()
        .filter_map(|f| f.ignition_s.map(|ti| ti + f.engine.table_end_s()))
        .fold(f64::INFINITY, f64::min);
    if !t_end.is_finite() {
        // Rated engines alone: no table to run out.
        return None;
    }
    let t_empty = emptying_time(feeds, usable, t0, t_end + BURN_HORIZON_S)?;
    (t_empty > t_end + BURN_SLACK_S).then_some((t_end, t_empty))
}

/// How long after the first table's end the check follows a tank, s.
const BURN_HORIZON_S: f64 = 1e3;
/// A tank may empty this long after its table ends, s: the two may end on one step.
const BURN_SLACK_S: f64 = 0.01;

/// The first time by `horizon` (s) at which the feeds, lit from `t0` (s), have drawn
/// `usable` kg, if any.
fn emptying_time(feeds: &[Feed], usable: f64, t0: f64, horizon: f64) -> Option<f64> {
    // The flow at t; at an ignition time itself the engine counts only when `lit_at_t`
    // (from the right): the flow jumps there.
    let flow = |t: f64, lit_at_t: bool| -> f64 {
        feeds
            .iter()
            .filter_map(|f| {
                let tb = t - f.ignition_s?;
                (tb > 0.0 || (lit_at_t && tb == 0.0))
                    .then(|| f.count * f.engine.mass_flow_kg_s(tb, t))
            })
            .sum()
    };
    let mut nodes: Vec<f64> = vec![t0, horizon];
    for f in feeds {
        let Some(ti) = f.ignition_s else { continue };
        nodes.push(ti);
        nodes.extend(f.engine.curve_nodes().iter().map(|n| ti + n));
        if let Some(k) = &f.engine.throttle {
            nodes.extend_from_slice(k.axis());
        }
    }
    nodes.retain(|&t| t >= t0 && t <= horizon);
    nodes.sort_by(f64::total_cmp);
    nodes.dedup();
    // ∫ₐᵇ of the flow, exact for the quadratic it is between two nodes.
    let simpson = |a: f64, b: f64| {
        (b - a) / 6.0 * (flow(a, true) + 4.0 * flow(0.5 * (a + b), true) + flow(b, false))
    };
    let mut used = 0.0;
    for w in nodes.windows(2) {
        let (a, b) = (w[0], w[1]);
        let piece = simpson(a, b);
        if used + piece >= usable {
            // Inside the piece the integral grows monotonically (the flow is not negative):
            // bisect for the time it reaches what is left.
            let need = usable - used;
            let (mut lo, mut hi) = (a, b);
            while hi - lo > 1e-9 * (1.0 + hi.abs()) {
                let mid = 0.5 * (lo + hi);
                if simpson(a, mid) >= need {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(hi);
        }
        used += piece;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Vehicle;
    use crate::na::Vector3;
    use crate::parts::ThrustCurve;
    use std::sync::Arc;

    /// The feeds' draw summed in trapezoids of 0.1 ms from `t0`: an integration independent
    /// of the check's (its error is below 0.1 ms of time, a jump at an ignition included).
    fn emptying_by_steps(feeds: &[Feed], usable: f64, t0: f64) -> f64 {
        let dt = 1e-4;
        let flow = |t: f64| -> f64 {
            feeds
                .iter()
                .filter_map(|f| {
                    let tb = t - f.ignition_s?;
                    (tb >= 0.0).then(|| f.count * f.engine.mass_flow_kg_s(tb, t))
                })
                .sum()
        };
        let (mut k, mut used, mut prev) = (0u32, 0.0, flow(t0));
        loop {
            let t = t0 + f64::from(k) * dt;
            let next = flow(t + dt);
            let piece = 0.5 * (prev + next) * dt;
            if used + piece >= usable {
                return t + dt * (usable - used) / piece;
            }
            assert!(k < 30_000_000, "the tank does not empty");
            (used, prev, k) = (used + piece, next, k + 1);
        }
    }

    fn rated(thrust_vac_n: f64, mass_flow_kg_s: f64, start_transient_s: f64) -> Engine {
        Engine {
            name: "rated".into(),
            segment: 0,
            tank: 0,
            curve: Arc::new(ThrustCurve::Rated {
                thrust_vac_n,
                mass_flow_kg_s,
                start_transient_s,
            }),
            throttle: None,
            exit_area_m2: 0.0,
            gimbal_point_m: Vector3::zeros(),
            gimbal_limit_rad: 0.0,
            thrust_scale: 1.0,
            isp_scale: 1.0,
            misalignment_rad: [0.0, 0.0],
            servo: None,
        }
    }

    #[test]
    fn two_engines_lit_apart_empty_their_tank_when_the_integral_says() {
        // Each draws m·min(tb/T, 1): lit at 0 and 5 s, they have drawn m(t − T/2) +
        // m(t − 5 − T/2) once both ramps are over, so 9000 kg at t = (9000/m + 5 + T)/2.
        // Without a ramp (T = 0) the second engine's flow jumps at 5 s, inside the burn.
        let m = 67.98;
        for ramp in [2.0, 0.0] {
            let e = rated(2.0e5, m, ramp);
            let feeds = [
                Feed {
                    engine: &e,
                    ignition_s: Some(0.0),
                    count: 1.0,
                },
                Feed {
                    engine: &e,
                    ignition_s: Some(5.0),
                    count: 1.0,
                },
                // Lit by a condition: it cannot be known, and draws nothing here.
                Feed {
                    engine: &e,
                    ignition_s: None,
                    count: 1.0,
                },
            ];
            let want = (9000.0 / m + 5.0 + ramp) / 2.0;
            let got = emptying_time(&feeds, 9000.0, 0.0, 1e3).unwrap();
            assert!(
                (got - want).abs() < 1e-6,
                "T = {ramp}: {got} against {want}"
            );
            assert!((emptying_by_steps(&feeds, 9000.0, 0.0) - want).abs() < 1e-4);
            // Not within the horizon: none.
            assert_eq!(emptying_time(&feeds, 9000.0, 0.0, want - 1.0), None);
        }
    }

    #[test]
    fn a_throttled_engine_empties_its_tank_as_fine_steps_find() {
        let mut e = rated(2.0e5, 67.98, 1.5);
        // Full flow to 10 s, down to half by 20 s, back up to 0.8 at 40 s: quadratic pieces
        // where the ramp and the throttle overlap.
        e.throttle = Some(Arc::new(
            Table1::new(
                "throttle",
                vec![0.0, 0.5, 10.0, 20.0, 40.0],
                vec![0.9, 1.0, 1.0, 0.5, 0.8],
                Outside::Clamp,
            )
            .unwrap(),
        ));
        let feeds = [Feed {
            engine: &e,
            ignition_s: Some(0.2),
            count: 2.0,
        }];
        for usable in [50.0, 1000.0, 5000.0, 9000.0] {
            let got = emptying_time(&feeds, usable, 0.2, 1e3).unwrap();
            let want = emptying_by_steps(&feeds, usable, 0.2);
            assert!(
                (got - want).abs() < 2e-4,
                "{usable} kg: {got} against {want}"
            );
        }
    }

    #[test]
    fn the_paper_tanks_empty_when_the_flight_finds_them_at_their_sensors() {
        let v = Vehicle::paper().unwrap();
        let mut checked = 0;
        for (ti, tank) in v.tanks.iter().enumerate() {
            let feeds = feeds_of(&v.engines, ti, &v.sequence);
            let Some(t0) = feeds.iter().filter_map(|f| f.ignition_s).reduce(f64::min) else {
                continue;
            };
            let usable = tank.initial_propellant_kg - tank.propellant_at_sensor().unwrap_or(0.0);
            let got = emptying_time(&feeds, usable, t0, t0 + 1e3).unwrap();
            let want = emptying_by_steps(&feeds, usable, t0);
            assert!(
                (got - want).abs() < 2e-4,
                "{}: {got} against {want}",
                tank.name
            );
            if tank.name == "core" {
                // The flight's exhausted stage-1 cut-off (tests/paper_flight.rs).
                assert!((got - 62.73).abs() < 0.01, "{got}");
            }
            checked += 1;
        }
        assert!(checked >= 3, "{checked}");
        assert!(v.engines.iter().any(|e| e.throttle.is_some()));
    }
}

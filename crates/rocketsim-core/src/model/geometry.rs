//! What `validate` checks of the declared geometry, and the stacks' mass properties it prints:
//! a tank outside its segment, a gap or an overlap between stacked segments, a centre of mass
//! outside the stack; each flying set's mass, centre of mass and inertia at the start and at
//! each event that changes it (a separation, a burn's end), on the propellant the sequence's
//! burns leave by then.
//!
//! The burns are followed without the trajectory (an engine's flow depends on its burn time
//! and the flight time alone): the events whose time follows from the declaration (a time, a
//! delay after another, a tank's depletion, a level sensor, an engine's burnout) are placed
//! on that timeline; one that waits for the flight (a quantity, the guidance cut-off) is not.

use std::fmt::Write;

use super::{Condition, Trigger, Vehicle, burnout_event, depleted_event};
use crate::na::Vector3;

/// How far a declared part may stand off the geometry before it is said, m: the declarations'
/// own rounding (a derived origin to 1e-9 m), far below a real mistake.
const SLACK_M: f64 = 1e-6;

/// One instant of the burns' timeline at which the flying sets or their mass changed.
#[derive(Debug, Clone, PartialEq)]
pub struct StackInstant {
    /// What happened: `None` for the start of the run, else the event's name.
    pub event: Option<String>,
    /// When, s from lift-off.
    pub time_s: f64,
    /// The propellant per tank then, kg (after the event's actions).
    pub propellant_kg: Vec<f64>,
    /// The flying sets then, the vehicle proper first (segment indices, sorted).
    pub sets: Vec<Vec<usize>>,
}

impl Vehicle {
    /// The geometry warnings of `validate`: a tank that does not fit in its segment, a gap or
    /// an overlap between a segment and the one it stands on, a side-mounted segment that
    /// overlaps its parent, a stack whose centre of mass lies outside its segments. A segment
    /// without `length_m` / `diameter_m` is not checked along / across.
    pub fn geometry_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for t in &self.tanks {
            let seg = &self.segments[t.segment];
            let (bottom, top) = (t.bottom_m.x, t.bottom_m.x + t.height_m);
            if seg.length_m > 0.0 && (bottom < -SLACK_M || top > seg.length_m + SLACK_M) {
                out.push(format!(
                    "tank `{}` runs from x = {bottom:.3} m to {top:.3} m of segment `{}`, which is {:.3} m long (tanks.{}.bottom_m, height_m; segments.{}.length_m): it does not fit",
                    t.name, seg.name, seg.length_m, t.name, seg.name
                ));
            }
            let off_axis = t.bottom_m.y.hypot(t.bottom_m.z);
            if seg.diameter_m > 0.0 && off_axis + t.radius_m > seg.diameter_m / 2.0 + SLACK_M {
                out.push(format!(
                    "tank `{}` reaches {:.3} m from the axis of segment `{}`, whose radius is {:.3} m (tanks.{}.radius_m, bottom_m; segments.{}.diameter_m): it does not fit",
                    t.name,
                    off_axis + t.radius_m,
                    seg.name,
                    seg.diameter_m / 2.0,
                    t.name,
                    seg.name
                ));
            }
        }
        for s in &self.segments {
            let Some(p) = s.parent.map(|p| &self.segments[p]) else {
                continue;
            };
            let o = s.origin_m;
            let across = o.y.hypot(o.z);
            if across <= SLACK_M {
                // Stacked on the parent's axis: its base should meet the parent's top.
                if p.length_m > 0.0 {
                    let gap = o.x - p.length_m;
                    if gap > SLACK_M {
                        out.push(format!(
                            "segment `{}` starts {gap:.3} m above the top of `{}` (segments.{}.origin_m x = {:.3} m, `{}` is {:.3} m long): a gap between stacked segments",
                            s.name, p.name, s.name, o.x, p.name, p.length_m
                        ));
                    } else if gap < -SLACK_M && o.x > -SLACK_M {
                        out.push(format!(
                            "segment `{}` starts {:.3} m below the top of `{}` (segments.{}.origin_m x = {:.3} m, `{}` is {:.3} m long): stacked segments overlap",
                            s.name, -gap, p.name, s.name, o.x, p.name, p.length_m
                        ));
                    }
                }
            } else if s.diameter_m > 0.0 && p.diameter_m > 0.0 {
                // Beside the parent: the two bodies must not cut into each other where they
                // stand side by side.
                let reach = (s.diameter_m + p.diameter_m) / 2.0;
                let side_by_side = p.length_m <= 0.0
                    || s.length_m <= 0.0
                    || (o.x < p.length_m && o.x + s.length_m > 0.0);
                if across < reach - SLACK_M && side_by_side {
                    out.push(format!(
                        "segment `{}` stands {across:.3} m off the axis of `{}`, less than their radii together ({reach:.3} m): they overlap (segments.{}.origin_m, diameter_m)",
                        s.name, p.name, s.name
                    ));
                }
            }
        }
        // The centre of mass of every set that flies, full and with its tanks empty.
        let full: Vec<f64> = self.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let empty = vec![0.0; self.tanks.len()];
        let mut seen: Vec<Vec<usize>> = Vec::new();
        for (_, sets) in self.flying_sets() {
            for set in sets {
                if seen.contains(&set) || !set.iter().any(|&k| self.has_envelope(k)) {
                    continue;
                }
                for (load, what) in [(&full, "loaded"), (&empty, "with its tanks empty")] {
                    let cg = self.stack_mass_properties(&set, load).cg_m;
                    if !cg.iter().all(|x| x.is_finite()) {
                        continue;
                    }
                    if !set.iter().any(|&k| self.inside(k, &cg)) {
                        let names: Vec<&str> = set
                            .iter()
                            .map(|&k| self.segments[k].name.as_str())
                            .collect();
                        out.push(format!(
                            "the centre of mass of [{}] {what} is at ({:.3}, {:.3}, {:.3}) m in the stack frame, outside its segments' lengths and diameters: check the dry_cg_m, tanks and origins",
                            names.join(", "),
                            cg.x,
                            cg.y,
                            cg.z
                        ));
                    }
                }
                seen.push(set);
            }
        }
        out
    }

    /// Whether segment `k` declares its length and diameter (an envelope to check against).
    fn has_envelope(&self, k: usize) -> bool {
        self.segments[k].length_m > 0.0 && self.segments[k].diameter_m > 0.0
    }

    /// Whether the point `p` (stack frame, m) lies in segment `k`'s cylinder (its length from
    /// its origin along x, its diameter about its axis).
    fn inside(&self, k: usize, p: &Vector3<f64>) -> bool {
        let s = &self.segments[k];
        if !self.has_envelope(k) {
            return false;
        }
        let d = p - s.origin_in_stack_m;
        (-SLACK_M..=s.length_m + SLACK_M).contains(&d.x)
            && d.y.hypot(d.z) <= s.diameter_m / 2.0 + SLACK_M
    }

    /// The instants of the burns' timeline (see the module) at which the flying sets or
    /// their mass change: the start, each separation, each end of a burn (a cut-off, a tank's
    /// depletion, an engine's burnout, a level sensor's trip), up to the run's end time.
    pub fn stack_timeline(&self) -> Vec<StackInstant> {
        Timeline::new(self).run()
    }

    /// The stacks' mass properties at each instant of [`Vehicle::stack_timeline`], as
    /// `validate` prints them (one line per flying set).
    pub fn stack_report(&self) -> String {
        let mut s = String::new();
        let root = self.root_of(&(0..self.segments.len()).collect::<Vec<_>>());
        let _ = writeln!(
            s,
            "stacks    mass, centre of mass (the stack frame: `{}`'s, m) and inertia about it (body axes, kg·m²), on the propellant the sequence's burns leave:",
            self.segments[root].name
        );
        for at in self.stack_timeline() {
            let when = match &at.event {
                None => format!("at the start, {:.3} s", at.time_s),
                Some(e) => format!("at `{e}`, {:.3} s", at.time_s),
            };
            let _ = writeln!(s, "  {when}");
            for (k, set) in at.sets.iter().enumerate() {
                let mp = self.stack_mass_properties(set, &at.propellant_kg);
                let names: Vec<&str> = set
                    .iter()
                    .map(|&i| self.segments[i].name.as_str())
                    .collect();
                let i = mp.inertia_kg_m2;
                // Products below the round-off of the moments are zero.
                let tiny = 1e-12 * i.trace();
                let products = if [i[(0, 1)], i[(0, 2)], i[(1, 2)]]
                    .iter()
                    .any(|x| x.abs() > tiny)
                {
                    format!(
                        ", xy {:.6e} xz {:.6e} yz {:.6e}",
                        i[(0, 1)],
                        i[(0, 2)],
                        i[(1, 2)]
                    )
                } else {
                    String::new()
                };
                let _ = writeln!(
                    s,
                    "    {:<8} [{}]  {:.1} kg  cg ({:.3}, {:.3}, {:.3})  I xx {:.6e} yy {:.6e} zz {:.6e}{products}",
                    if k == 0 { "vehicle" } else { "spent" },
                    names.join(", "),
                    mp.mass_kg,
                    mp.cg_m.x,
                    mp.cg_m.y,
                    mp.cg_m.z,
                    i[(0, 0)],
                    i[(1, 1)],
                    i[(2, 2)],
                );
            }
        }
        let unplaced: Vec<&str> = (self.sequence.iter())
            .filter(|e| {
                matches!(&e.trigger, Trigger::When(c) if !matches!(c, Condition::LevelSensor(_)))
            })
            .map(|e| e.name.as_str())
            .collect();
        if !unplaced.is_empty() {
            let _ = writeln!(
                s,
                "  not placed (the flight decides when they fire, and what follows them): {}",
                unplaced.join(", ")
            );
        }
        s.pop();
        s
    }
}

/// The burns followed over time without the trajectory (see the module).
struct Timeline<'a> {
    v: &'a Vehicle,
    /// The run's events (the sequence, then the watched ones), by name.
    names: Vec<String>,
    fired: Vec<Option<f64>>,
    ignited: Vec<Option<f64>>,
    cut: Vec<Option<f64>>,
    holding: Vec<bool>,
    propellant: Vec<f64>,
    out: Vec<StackInstant>,
}

impl<'a> Timeline<'a> {
    fn new(v: &'a Vehicle) -> Self {
        Timeline {
            v,
            names: v.watched_names(),
            fired: vec![None; v.sequence.len() + v.watched_names().len()],
            ignited: vec![None; v.engines.len()],
            cut: vec![None; v.engines.len()],
            holding: vec![true; v.joints.len()],
            propellant: v.tanks.iter().map(|t| t.initial_propellant_kg).collect(),
            out: Vec::new(),
        }
    }

    fn burning(&self, e: usize, t: f64) -> Option<f64> {
        match (self.ignited[e], self.cut[e]) {
            (Some(ti), None) if t >= ti => Some(t - ti),
            _ => None,
        }
    }

    /// Tank `k`'s flow out at `t`, kg/s.
    fn flow(&self, k: usize, t: f64) -> f64 {
        (0..self.v.engines.len())
            .filter(|&e| self.v.engines[e].tank == k)
            .filter_map(|e| {
                self.burning(e, t)
                    .map(|tb| self.v.engines[e].mass_flow_kg_s(tb, t))
            })
            .sum()
    }

    /// Marks event `i` fired at `t` and applies a declared event's actions; returns whether
    /// it changes the stacks (separates, or ends a burn).
    fn fire(&mut self, i: usize, t: f64) -> bool {
        if self.fired[i].is_some() {
            return false;
        }
        self.fired[i] = Some(t);
        let Some(e) = self.v.sequence.get(i) else {
            // A watched event: a depletion or a burnout ends its engines' burn.
            let name = &self.names[i - self.v.sequence.len()];
            let mut ended = false;
            for (k, engine) in self.v.engines.iter().enumerate() {
                let mine = *name == burnout_event(&engine.name)
                    || *name == depleted_event(&self.v.tanks[engine.tank].name);
                if mine && self.cut[k].is_none() && self.ignited[k].is_some() {
                    self.cut[k] = Some(t);
                    ended = true;
                }
            }
            return ended;
        };
        for &k in &e.ignite {
            self.ignited[k].get_or_insert(t);
        }
        let mut changed = !e.separate.is_empty();
        for &k in &e.cutoff {
            if self.cut[k].is_none() && self.ignited[k].is_some() {
                self.cut[k] = Some(t);
                changed = true;
            }
        }
        for &j in &e.separate {
            self.holding[j] = false;
        }
        changed
    }

    fn record(&mut self, event: Option<String>, t: f64) {
        self.out.push(StackInstant {
            event,
            time_s: t,
            propellant_kg: self.propellant.iter().map(|p| p.max(0.0)).collect(),
            sets: self.v.sets_held_by(&self.holding),
        });
    }

    /// When event `i` is due if its time follows from what has fired: a time, a delay after a
    /// fired event, the end of a burning engine's thrust table (its burnout).
    fn due_time(&self, i: usize) -> Option<f64> {
        let n = self.v.sequence.len();
        if i >= n {
            let name = &self.names[i - n];
            let (k, e) = (self.v.engines.iter().enumerate())
                .find(|(_, e)| *name == burnout_event(&e.name))?;
            return self.cut[k]
                .is_none()
                .then_some(self.ignited[k]? + e.thrust_end_s());
        }
        match self.v.sequence[i].trigger {
            Trigger::At(at) => Some(at),
            Trigger::After { event, delay_s } => self.fired[event].map(|f| f + delay_s),
            Trigger::When(_) => None,
        }
    }

    /// The events due at `t`, fired in order until none is left.
    fn fire_due(&mut self, t: f64) {
        loop {
            let due = (0..self.fired.len()).find(|&i| {
                self.fired[i].is_none() && self.due_time(i).is_some_and(|d| d <= t + 1e-12)
            });
            let Some(i) = due else {
                return;
            };
            let name = match self.v.sequence.get(i) {
                Some(e) => e.name.clone(),
                None => self.names[i - self.v.sequence.len()].clone(),
            };
            if self.fire(i, t) {
                self.record(Some(name), t);
            }
        }
    }

    /// The next time an event is due after `t` (infinite if none).
    fn next_timed(&self, t: f64) -> f64 {
        (0..self.fired.len())
            .filter(|&i| self.fired[i].is_none())
            .filter_map(|i| self.due_time(i))
            .filter(|&x| x > t)
            .fold(f64::INFINITY, f64::min)
    }

    /// How far condition-triggered event `i` is from firing at `t` (≤ 0: due), or `None`
    /// for one whose time the flight decides.
    fn distance(&self, i: usize, t: f64) -> Option<f64> {
        let v = self.v;
        let n = v.sequence.len();
        if i < n {
            return match &v.sequence[i].trigger {
                Trigger::When(Condition::LevelSensor(tanks)) => Some(
                    tanks
                        .iter()
                        .map(|&k| {
                            self.propellant[k] - v.tanks[k].propellant_at_sensor().unwrap_or(0.0)
                        })
                        .fold(f64::INFINITY, f64::min),
                ),
                _ => None,
            };
        }
        let name = &self.names[i - n];
        for (k, engine) in v.engines.iter().enumerate() {
            if *name == burnout_event(&engine.name) {
                // By its tank's running dry (the end of its table is a due time).
                self.burning(k, t)?;
                return Some(self.propellant[engine.tank]);
            }
        }
        for (k, tank) in v.tanks.iter().enumerate() {
            if *name == depleted_event(&tank.name) {
                let burning = (0..v.engines.len())
                    .any(|e| v.engines[e].tank == k && self.burning(e, t).is_some());
                return burning.then_some(self.propellant[k]);
            }
        }
        None
    }

    fn run(mut self) -> Vec<StackInstant> {
        let v = self.v;
        let dt = v.sim.dt_s.max(1e-3);
        let mut t = v.sim.start_s;
        self.fire_due(t);
        self.record(None, t);
        // Never more than a million steps of the burns (a 1000 s run at 1 ms).
        for _ in 0..1_000_000 {
            if t >= v.sim.end_s {
                break;
            }
            let h = dt.min(self.next_timed(t) - t).min(v.sim.end_s - t);
            let before: Vec<(usize, f64)> = (0..self.fired.len())
                .filter(|&i| self.fired[i].is_none())
                .filter_map(|i| self.distance(i, t).map(|d| (i, d)))
                .collect();
            let flows: Vec<f64> = (0..v.tanks.len())
                .map(|k| self.flow(k, t + h / 2.0))
                .collect();
            let p0 = self.propellant.clone();
            for (p, f) in self.propellant.iter_mut().zip(&flows) {
                *p -= f * h;
            }
            // The first condition to come true inside the step, at its linear crossing.
            let mut first: Option<(f64, usize)> = None;
            for &(i, d0) in &before {
                let Some(d1) = self.distance(i, t + h) else {
                    continue;
                };
                if d0 > 0.0 && d1 <= 0.0 {
                    let at = t + h * d0 / (d0 - d1);
                    if first.is_none_or(|(x, _)| at < x) {
                        first = Some((at, i));
                    }
                }
            }
            match first {
                Some((at, i)) => {
                    let s = (at - t) / h;
                    for ((p, p0), f) in self.propellant.iter_mut().zip(&p0).zip(&flows) {
                        *p = p0 - f * h * s;
                    }
                    t = at;
                    let name = if i < v.sequence.len() {
                        v.sequence[i].name.clone()
                    } else {
                        self.names[i - v.sequence.len()].clone()
                    };
                    if self.fire(i, t) {
                        self.record(Some(name), t);
                    }
                    // A depletion ends the burnouts of its engines at the same instant.
                    for k in 0..self.fired.len() {
                        if self.fired[k].is_none()
                            && k >= v.sequence.len()
                            && self.distance(k, t).is_some_and(|d| d <= 0.0)
                            && self.fire(k, t)
                        {
                            let name = self.names[k - v.sequence.len()].clone();
                            self.record(Some(name), t);
                        }
                    }
                }
                None => t += h,
            }
            self.fire_due(t);
            let idle = (0..v.engines.len()).all(|e| self.burning(e, t).is_none());
            if idle && self.next_timed(t).is_infinite() {
                break;
            }
        }
        self.out
    }
}

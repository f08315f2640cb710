//! The vehicle's configuration of the moment: which engines burn, which joints hold and so
//! which segments fly together, whether it is still held down, where its actuators are. The
//! sequence and the flight computer write it; the force layer and the dynamics read it.

use crate::model::{Condition, Event, Trigger, Vehicle};
use crate::na::Vector3;

/// State of one engine in the sequence.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EngineState {
    /// Ignition time, s.
    pub ignited_at: Option<f64>,
    /// Cut-off time, s.
    pub cut_at: Option<f64>,
}

/// The structure and commands of the moment: which engines burn, which joints hold, which
/// segments fly together, whether the vehicle is still held down.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Per engine.
    pub engines: Vec<EngineState>,
    /// Per joint: still holding.
    pub joint_active: Vec<bool>,
    /// Per joint: when its separation was commanded, s (its separation rockets count from it).
    pub released_at: Vec<Option<f64>>,
    /// Sorted segment indices of each flying body; body 0 carries the payload segment.
    pub bodies: Vec<Vec<usize>>,
    /// Body names, parallel to `bodies` (body 0 is `vehicle`; others take their root segment's name).
    pub body_names: Vec<String>,
    /// Held on the pad.
    pub held_down: bool,
    /// On the launch rail (`initial.rail`): once released, the vehicle slides along it until
    /// the `rail_exit` event.
    pub on_launch_rail: bool,
    /// Attitude command (pitch, yaw, roll, rad) set from outside, replacing the programme.
    pub attitude_override: Option<[f64; 3]>,
    /// Per engine: actual swing angles (δy, δz), rad, as the servos hold them over the step.
    pub gimbal_rad: Vec<[f64; 2]>,
    /// Reaction-control torque on the vehicle proper, body axes, N·m (held over the step).
    pub rcs_torque_n_m: Vector3<f64>,
}

impl Config {
    /// The configuration at the start of a run: every joint holds, no engine burns.
    pub fn initial(v: &Vehicle) -> Config {
        let mut c = Config {
            engines: vec![EngineState::default(); v.engines.len()],
            joint_active: vec![true; v.joints.len()],
            released_at: vec![None; v.joints.len()],
            bodies: Vec::new(),
            body_names: Vec::new(),
            held_down: v.initial.hold_down,
            on_launch_rail: v.initial.rail.is_some(),
            attitude_override: None,
            gimbal_rad: vec![[0.0; 2]; v.engines.len()],
            rcs_torque_n_m: Vector3::zeros(),
        };
        c.rebuild_bodies(v);
        c
    }

    /// The launch rail that guides the vehicle now: declared, released from the hold-down and
    /// not yet left.
    pub fn rail<'a>(&self, v: &'a Vehicle) -> Option<&'a crate::env::launch_rail::LaunchRail> {
        v.initial
            .rail
            .as_ref()
            .filter(|_| self.on_launch_rail && !self.held_down)
    }

    /// Burn time of engine `i` at time `t` if it is burning, s.
    pub fn burn_time(&self, i: usize, t: f64) -> Option<f64> {
        let e = &self.engines[i];
        match (e.ignited_at, e.cut_at) {
            (Some(ti), None) if t >= ti => Some(t - ti),
            _ => None,
        }
    }

    /// What the actions of event `ev` change at `t`: the engines it lights and cuts (each
    /// once), the hold-down it releases, the rail it leaves, the joints it lets go. Returns
    /// whether joints went (the bodies are regrouped, and the dynamics must follow).
    pub fn apply_event(&mut self, v: &Vehicle, ev: &Event, t: f64) -> bool {
        for &e in &ev.ignite {
            if self.engines[e].ignited_at.is_none() {
                self.engines[e].ignited_at = Some(t);
            }
        }
        for &e in &ev.cutoff {
            if self.engines[e].cut_at.is_none() {
                self.engines[e].cut_at = Some(t);
            }
        }
        if ev.release {
            self.held_down = false;
        }
        if ev.trigger == Trigger::When(Condition::RailExit) {
            self.on_launch_rail = false;
        }
        if ev.separate.is_empty() {
            return false;
        }
        self.release(v, &ev.separate, t);
        true
    }

    /// Lets the joints `joints` go together at time `t` (their devices fire) and regroups the
    /// bodies once.
    pub fn release(&mut self, v: &Vehicle, joints: &[usize], t: f64) {
        for &j in joints {
            if self.joint_active[j] {
                self.joint_active[j] = false;
                self.released_at[j] = Some(t);
            }
        }
        self.rebuild_bodies(v);
    }

    /// Regroups segments into bodies from the joints still holding. Bodies that existed keep
    /// their position in the list (a body that splits keeps the part with the lower root).
    pub fn rebuild_bodies(&mut self, v: &Vehicle) {
        let n = v.segments.len();
        let mut group: Vec<usize> = (0..n).collect();
        fn find(g: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while g[r] != r {
                r = g[r];
            }
            g[i] = r;
            r
        }
        for (j, joint) in v.joints.iter().enumerate() {
            if self.joint_active[j] {
                let (a, b) = (
                    find(&mut group, joint.parent),
                    find(&mut group, joint.child),
                );
                if a != b {
                    group[a.max(b)] = a.min(b);
                }
            }
        }
        let mut sets: Vec<Vec<usize>> = Vec::new();
        let mut root_of: Vec<usize> = Vec::new();
        for s in 0..n {
            let r = find(&mut group, s);
            match root_of.iter().position(|&x| x == r) {
                Some(k) => sets[k].push(s),
                None => {
                    root_of.push(r);
                    sets.push(vec![s]);
                }
            }
        }
        // The vehicle proper first; the others in the order their bodies first appeared.
        let proper = sets
            .iter()
            .position(|s| s.contains(&v.payload_segment))
            .unwrap_or(0);
        let mut ordered = vec![sets[proper].clone()];
        let old: Vec<&Vec<usize>> = self.bodies.iter().skip(1).collect();
        let mut rest: Vec<Vec<usize>> = sets
            .into_iter()
            .enumerate()
            .filter(|(k, _)| *k != proper)
            .map(|(_, s)| s)
            .collect();
        // Keep previously separated bodies in place so body indices stay stable in the record.
        let mut kept = Vec::new();
        for o in &old {
            if let Some(k) = rest.iter().position(|s| s == *o) {
                kept.push(rest.remove(k));
            }
        }
        ordered.extend(kept);
        ordered.extend(rest);
        self.body_names = ordered
            .iter()
            .enumerate()
            .map(|(k, s)| {
                if k == 0 {
                    "vehicle".to_string()
                } else {
                    v.segments[s[0]].name.clone()
                }
            })
            .collect();
        self.bodies = ordered;
    }
}

//! The event engine: timed events, chains (`after` + delay), and conditions whose crossing the
//! scheduler locates inside the step.

use crate::dynamics::Dynamics;
use crate::error::{Error, InputError};
use crate::forces::Config;
use crate::model::{Condition, Event, Quantity, Trigger, Vehicle};

pub(super) struct EventEngine {
    events: Vec<Event>,
    fired: Vec<Option<f64>>,
    scheduled: Vec<Option<f64>>,
    sensor_kg: Vec<f64>,
    /// Per tank, the engines it feeds (a depletion matters only while one of them burns).
    fed: Vec<Vec<usize>>,
}

impl EventEngine {
    pub(super) fn new(v: &Vehicle) -> Result<Self, Error> {
        let mut events = v.sequence.clone();
        let gains = v.computer.as_ref().and_then(|c| c.cutoff);
        for e in &events {
            if matches!(e.trigger, Trigger::When(Condition::GuidanceCutoff)) && gains.is_none() {
                return Err(InputError::new(
                    v.source.vehicle_name(),
                    format!(
                        "event `{}` waits for the perturbation-guidance cut-off, but no cut-off gains are declared",
                        e.name
                    ),
                )
                .with_key("computer.guidance.cutoff_gains")
                .into());
            }
        }
        // Every fed tank can run dry: its engines then flame out, located like any condition.
        let fed: Vec<Vec<usize>> = (0..v.tanks.len())
            .map(|ti| {
                (0..v.engines.len())
                    .filter(|&e| v.engines[e].tank == ti)
                    .collect()
            })
            .collect();
        for (ti, tank) in v.tanks.iter().enumerate() {
            if !fed[ti].is_empty() {
                events.push(Event {
                    cutoff: fed[ti].clone(),
                    ..watched(
                        format!("{}_depleted", tank.name),
                        Condition::Depleted(ti),
                        format!("tank `{}` ran dry: its engines flame out", tank.name),
                    )
                });
            }
        }
        // A vehicle on a launch rail flies free once it has travelled the rail's length.
        if let Some(rail) = &v.initial.rail {
            events.push(watched(
                crate::model::run::RAIL_EXIT_EVENT.into(),
                Condition::RailExit,
                format!(
                    "the vehicle has travelled the launch rail's {} m: it flies free",
                    rail.length_m
                ),
            ));
        }
        // Every run watches the ground: reaching it is an impact, and the run's end.
        let ground = v.initial.ground_alt_m;
        events.push(Event {
            end: true,
            ..watched(
                crate::model::run::IMPACT_EVENT.into(),
                Condition::Ground(ground),
                format!("the vehicle proper reached the ground ({ground} m above the ellipsoid)"),
            )
        });
        let scheduled = events
            .iter()
            .map(|e| {
                if let Trigger::At(t) = e.trigger {
                    Some(t)
                } else {
                    None
                }
            })
            .collect();
        let sensor_kg = v
            .tanks
            .iter()
            .map(|t| t.propellant_at_sensor().unwrap_or(0.0))
            .collect();
        Ok(Self {
            fired: vec![None; events.len()],
            scheduled,
            events,
            sensor_kg,
            fed,
        })
    }

    pub(super) fn event(&self, i: usize) -> &Event {
        &self.events[i]
    }

    pub(super) fn has_fired(&self, i: usize) -> bool {
        self.fired[i].is_some()
    }

    pub(super) fn mark_fired(&mut self, i: usize, t: f64) {
        self.fired[i] = Some(t);
        for (k, e) in self.events.iter().enumerate() {
            if let Trigger::After { event, delay_s } = e.trigger
                && event == i
                && self.fired[k].is_none()
            {
                self.scheduled[k] = Some(t + delay_s);
            }
        }
    }

    /// The earliest scheduled, unfired event time strictly after `t`.
    pub(super) fn next_timed_after(&self, t: f64) -> Option<f64> {
        self.scheduled
            .iter()
            .zip(&self.fired)
            .filter_map(|(s, f)| if f.is_none() { *s } else { None })
            .filter(|s| *s > t)
            .reduce(f64::min)
    }

    /// An unfired timed event due at or before `t`.
    pub(super) fn due_at(&self, t: f64) -> Option<usize> {
        (0..self.events.len())
            .find(|&i| self.fired[i].is_none() && self.scheduled[i].is_some_and(|s| s <= t))
    }

    /// The value of every unfired condition (positive: not yet; zero or negative: true), into
    /// `out` (cleared first; the caller keeps it, as there are two of these a step).
    pub(super) fn conditions(
        &self,
        v: &Vehicle,
        cfg: &Config,
        d: &dyn Dynamics,
        t: f64,
        out: &mut Vec<(usize, f64)>,
    ) {
        out.clear();
        out.extend(
            (0..self.events.len())
                .filter(|&i| {
                    self.fired[i].is_none() && matches!(self.events[i].trigger, Trigger::When(_))
                })
                .map(|i| (i, self.condition(i, v, cfg, d, t))),
        );
    }

    pub(super) fn condition(
        &self,
        i: usize,
        v: &Vehicle,
        cfg: &Config,
        d: &dyn Dynamics,
        t: f64,
    ) -> f64 {
        let Trigger::When(c) = &self.events[i].trigger else {
            return f64::INFINITY;
        };
        let prop = d.propellant();
        match c {
            Condition::LevelSensor(tanks) => tanks
                .iter()
                .map(|&k| prop[k] - self.sensor_kg[k])
                .fold(f64::INFINITY, f64::min),
            Condition::Depleted(tank) => {
                let burning = self
                    .fed
                    .get(*tank)
                    .is_some_and(|fed| fed.iter().any(|&e| cfg.burn_time(e, t).is_some()));
                if burning { prop[*tank] } else { f64::INFINITY }
            }
            // Conditions fire on edges (positive → not positive), so a vehicle that starts on
            // the ground impacts only once it has been above it; held down, never.
            Condition::Ground(_) if cfg.held_down || cfg.rail(v).is_some() => f64::INFINITY,
            Condition::Ground(h) => quantity(Quantity::AltitudeM, v, cfg, d, t) - h,
            Condition::Above(q, x) => x - quantity(*q, v, cfg, d, t),
            Condition::Below(q, x) => quantity(*q, v, cfg, d, t) - x,
            Condition::RailExit => match cfg.rail(v) {
                Some(rail) => {
                    let (r, vel) = d.position_velocity();
                    rail.length_m - rail.travel(&v.environment, t, &r, &vel).0
                }
                None => f64::INFINITY,
            },
            Condition::GuidanceCutoff => match v.computer.as_ref().and_then(|c| c.cutoff) {
                // J of the navigated state: the truth plus the computer's navigation error.
                Some(g) => {
                    let (r, vel) = d.position_velocity();
                    g.to_go(&(r + cfg.nav_error[0]), &(vel + cfg.nav_error[1]))
                }
                None => f64::INFINITY,
            },
        }
    }
}

/// An event the simulation watches for itself (not declared in the file): fired by
/// `condition`, with no action of its own unless the caller adds one.
fn watched(name: String, condition: Condition, cause: String) -> Event {
    Event {
        name,
        trigger: Trigger::When(condition),
        cause,
        ignite: vec![],
        cutoff: vec![],
        separate: vec![],
        release: false,
        switch_imu: None,
        rcs: None,
        end: false,
    }
}

fn quantity(q: Quantity, v: &Vehicle, cfg: &Config, d: &dyn Dynamics, t: f64) -> f64 {
    if let Quantity::Column(i) = q {
        // The vehicle proper's sample as the recorder would write it now.
        let mut out = Vec::new();
        d.samples(v, cfg, t, &mut out);
        let Some(s) = out.first_mut() else {
            return f64::NAN;
        };
        if crate::record::Sample::is_ground_track_column(i) {
            s.place_on_ground_track(&v.environment);
        }
        return s.values()[i];
    }
    let o = d.observe(v, cfg, t);
    match q {
        Quantity::AltitudeM => o.altitude_m,
        Quantity::SpeedMS => o.speed_m_s,
        Quantity::AirspeedMS => o.airspeed_m_s,
        Quantity::Mach => o.mach,
        Quantity::DynamicPressurePa => o.dynamic_pressure_pa,
        // Read from the sample above.
        Quantity::Column(_) => f64::NAN,
    }
}

//! The event engine: timed events, chains (`after` + delay), and conditions whose crossing the
//! scheduler locates inside the step.

use std::cell::RefCell;

use crate::dynamics::Dynamics;
use crate::error::{Error, InputError};
use crate::forces::Config;
use crate::model::{Condition, Event, Quantity, Trigger, Vehicle};
use crate::na::Vector3;
use crate::record::GncSample;

pub(super) struct EventEngine {
    events: Vec<Event>,
    fired: Vec<Option<f64>>,
    scheduled: Vec<Option<f64>>,
    sensor_kg: Vec<f64>,
    /// Per tank, the engines it feeds (a depletion matters only while one of them burns).
    fed: Vec<Vec<usize>>,
    /// The navigated minus the true state (position m, velocity m/s) the guidance cut-off is
    /// evaluated on; `None` while the flight software reports no navigation (the cut-off then
    /// never comes of itself).
    nav_offset: Option<[Vector3<f64>; 2]>,
    /// The flight software's last attitude errors and lateral yaw (rad), for the conditions
    /// on the computer's columns; None where none flies.
    telemetry: Option<([f64; 3], f64)>,
    /// Per tank, its [`EventEngine::tank_dry`] value within one [`EventEngine::conditions`]
    /// (None: not yet asked): a tank's depletion and each of its engines' burn-outs all ask
    /// for it, and each asking summed every engine's flow from its tables (a fifth of a
    /// rigid-body flight's instructions, measured).
    dry_memo: RefCell<Vec<Option<f64>>>,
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
        events.extend(v.watched_events());
        let fed: Vec<Vec<usize>> = (0..v.tanks.len())
            .map(|ti| {
                (0..v.engines.len())
                    .filter(|&e| v.engines[e].tank == ti)
                    .collect()
            })
            .collect();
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
            dry_memo: RefCell::new(vec![None; fed.len()]),
            fed,
            nav_offset: Some([Vector3::zeros(); 2]),
            telemetry: None,
        })
    }

    /// The navigated minus the true state from now on (see [`EventEngine::nav_offset`]).
    pub(super) fn set_nav_offset(&mut self, offset: Option<[Vector3<f64>; 2]>) {
        self.nav_offset = offset;
    }

    /// The flight software's attitude errors and lateral yaw from now on (see
    /// [`EventEngine::telemetry`]).
    pub(super) fn set_telemetry(&mut self, telemetry: Option<([f64; 3], f64)>) {
        self.telemetry = telemetry;
    }

    /// Event `i` is commanded to fire at `t` (unless it has fired, or is due earlier).
    pub(super) fn command(&mut self, i: usize, t: f64) {
        if i < self.events.len() && self.fired[i].is_none() {
            self.scheduled[i] = Some(self.scheduled[i].map_or(t, |s| s.min(t)));
        }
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
        let mut memo = self.dry_memo.borrow_mut();
        memo.fill(None);
        out.extend(
            (0..self.events.len())
                .filter(|&i| {
                    self.fired[i].is_none() && matches!(self.events[i].trigger, Trigger::When(_))
                })
                .map(|i| (i, self.condition_in(i, v, cfg, d, t, &mut memo))),
        );
    }

    /// Whether an unfired condition reads a trajectory column, which the actuators move
    /// (a swing angle, a thrust): the other conditions read only the state, the
    /// configuration's events and the flight software's last outputs.
    pub(super) fn reads_actuators(&self) -> bool {
        self.events.iter().zip(&self.fired).any(|(e, fired)| {
            fired.is_none()
                && matches!(
                    e.trigger,
                    Trigger::When(
                        Condition::Above(Quantity::Column(_), _)
                            | Condition::Below(Quantity::Column(_), _)
                    )
                )
        })
    }

    /// How many events the sequence holds.
    pub(super) fn len(&self) -> usize {
        self.events.len()
    }

    /// Event `i`'s condition at `t` (positive while it does not hold).
    pub(super) fn condition(
        &self,
        i: usize,
        v: &Vehicle,
        cfg: &Config,
        d: &dyn Dynamics,
        t: f64,
    ) -> f64 {
        let mut memo = self.dry_memo.borrow_mut();
        memo.fill(None);
        self.condition_in(i, v, cfg, d, t, &mut memo)
    }

    /// As [`EventEngine::condition`], with the tanks' dry values of this state in `memo`.
    fn condition_in(
        &self,
        i: usize,
        v: &Vehicle,
        cfg: &Config,
        d: &dyn Dynamics,
        t: f64,
        memo: &mut [Option<f64>],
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
            Condition::Depleted(tank) => self.tank_dry_memo(*tank, v, cfg, prop, t, memo),
            Condition::Burnout(e) => match cfg.burn_time(*e, t) {
                Some(tb) => {
                    let engine = &v.engines[*e];
                    let dry = self.tank_dry_memo(engine.tank, v, cfg, prop, t, memo);
                    dry.min(engine.thrust_end_s() - tb)
                }
                None => f64::INFINITY,
            },
            // Conditions fire on edges (positive → not positive), so a vehicle that starts on
            // the ground impacts only once it has been above it; held down, never.
            Condition::Ground(_) if cfg.held_down || cfg.rail(v).is_some() => f64::INFINITY,
            // The height of the point the record's `alt_m` and the ground guard follow, the
            // reference point. (The air's altitude is the centre of mass's: once the tanks
            // have drained or a stage has gone, the two may be metres apart, and the guard then
            // found the reference point below the ground before the centre of mass reached it:
            // `guard_ground` at −3.56 m instead of `impact`, at any step.)
            Condition::Ground(h) => {
                let (r, _) = d.position_velocity();
                v.environment.altitude(&r, t) - h
            }
            Condition::Above(q, x) => x - self.quantity(*q, v, cfg, d, t),
            Condition::Below(q, x) => self.quantity(*q, v, cfg, d, t) - x,
            Condition::RailExit => match cfg.rail(v) {
                Some(rail) => {
                    let (r, vel) = d.position_velocity();
                    rail.length_m - rail.travel(&v.environment, t, &r, &vel).0
                }
                None => f64::INFINITY,
            },
            Condition::GuidanceCutoff => {
                match (v.computer.as_ref().and_then(|c| c.cutoff), self.nav_offset) {
                    // J of the navigated state: the truth plus the navigation error of the
                    // flight software's last cycle, carried forward by the vehicle's motion
                    // between its cycles, so that the instant is located inside the step.
                    (Some(g), Some([dr, dv])) => {
                        let (r, vel) = d.position_velocity();
                        g.to_go(&(r + dr), &(vel + dv))
                    }
                    _ => f64::INFINITY,
                }
            }
        }
    }
}

impl EventEngine {
    /// Whether event `i`'s condition, not applicable before an event's actions (`g0`
    /// infinite), counts as having become true when the actions make it true: an engine lit on
    /// a tank already dry flames out at once. (A ground or a rail that starts to apply at the
    /// release does not: the vehicle must first have been above it, or on it.)
    pub(super) fn wakes_true(&self, i: usize, g0: f64) -> bool {
        g0 == f64::INFINITY
            && matches!(
                self.events[i].trigger,
                Trigger::When(Condition::Depleted(_) | Condition::Burnout(_))
            )
    }

    /// How far tank `tank` is from running dry while an engine it feeds burns, kg (infinite
    /// while none burns).
    ///
    /// The event is located to within [`LOCATE_TOLERANCE_S`] of the crossing, on the side
    /// where the condition holds: were the crossing the tank's emptying itself, that side
    /// would have drawn up to the tolerance's worth of flow past empty (5e-6 kg at NASA's
    /// 4815 kg/s), and the engines would be cut off a tank below empty. The tank is
    /// therefore taken as dry once it holds no more than twice that worth, so that the
    /// instant located always leaves it at or above empty (by at most 2·ṁ·1e-9 s), and a
    /// tank below empty can only be a modelling error, which the mass guard reports.
    fn tank_dry(&self, tank: usize, v: &Vehicle, cfg: &Config, prop: &[f64], t: f64) -> f64 {
        let Some(fed) = self.fed.get(tank) else {
            return f64::INFINITY;
        };
        let mut burning = false;
        let mut flow = 0.0;
        for &e in fed {
            if let Some(tb) = cfg.burn_time(e, t) {
                burning = true;
                flow += v.engines[e].mass_flow_kg_s(tb, t);
            }
        }
        if burning {
            prop[tank] - 2.0 * flow * LOCATE_TOLERANCE_S
        } else {
            f64::INFINITY
        }
    }

    /// [`EventEngine::tank_dry`] through `memo`, the tanks' values of this state so far.
    fn tank_dry_memo(
        &self,
        tank: usize,
        v: &Vehicle,
        cfg: &Config,
        prop: &[f64],
        t: f64,
        memo: &mut [Option<f64>],
    ) -> f64 {
        match memo.get(tank) {
            Some(Some(dry)) => *dry,
            _ => {
                let dry = self.tank_dry(tank, v, cfg, prop, t);
                if let Some(slot) = memo.get_mut(tank) {
                    *slot = Some(dry);
                }
                dry
            }
        }
    }
}

/// How close to its crossing a state-dependent event is located, s (on the side where its
/// condition holds).
pub(super) const LOCATE_TOLERANCE_S: f64 = 1e-9;

/// The computer's view of the vehicle proper at its reference point's position `r` and velocity
/// `vel` (L, m and m/s), as the recorder writes it: the flight software's `telemetry` held
/// from its last cycle (None where none flies: NaN), the navigated minus the true state
/// `offset` (zero where no flight software flies; None while it reports no navigation), and
/// the cut-off functional of the navigated state wherever a cut-off is declared (the point
/// mass evaluates it on the true state).
pub(super) fn gnc_at(
    v: &Vehicle,
    telemetry: Option<([f64; 3], f64)>,
    offset: Option<[Vector3<f64>; 2]>,
    r: &Vector3<f64>,
    vel: &Vector3<f64>,
) -> GncSample {
    let to_go = v
        .computer
        .as_ref()
        .and_then(|c| c.cutoff)
        .zip(offset)
        .map_or(f64::NAN, |(g, [dr, dv])| g.to_go(&(r + dr), &(vel + dv)));
    let Some((attitude_error_rad, lateral_yaw_rad)) = telemetry else {
        return GncSample {
            cutoff_to_go_m: to_go,
            ..GncSample::NOT_APPLICABLE
        };
    };
    let [dr, dv] = offset.unwrap_or([Vector3::repeat(f64::NAN); 2]);
    GncSample {
        attitude_error_rad,
        nav_error_m: [dr.x, dr.y, dr.z],
        nav_error_m_s: [dv.x, dv.y, dv.z],
        cutoff_to_go_m: to_go,
        lateral_yaw_rad,
    }
}

impl EventEngine {
    fn quantity(&self, q: Quantity, v: &Vehicle, cfg: &Config, d: &dyn Dynamics, t: f64) -> f64 {
        if let Quantity::Column(i) = q {
            // The vehicle proper's sample as the recorder would write it now, the computer's
            // columns included (they were NaN here, and their conditions never fired).
            let mut out = Vec::new();
            d.samples(v, cfg, t, &mut out);
            let Some(s) = out.first_mut() else {
                return f64::NAN;
            };
            let (r, vel) = d.position_velocity();
            s.gnc = gnc_at(v, self.telemetry, self.nav_offset, &r, &vel);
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
}

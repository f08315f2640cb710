//! The three granularities behind one interface: point mass (3-DOF), rigid body (6-DOF) and
//! multibody. They share the environment, the parts, the force layer (`crate::forces`), the
//! event engine and the recorder; they assemble the forces the layer sums and integrate, and
//! never write a force law of their own.
//!
//! Each keeps the force sum of its present state ([`Kept`]), computed when first asked for
//! after a step or a change of configuration, so that `observe`, `sensed` and `samples` read
//! it instead of summing the forces again.

pub mod multibody;
pub mod point_mass;
pub mod rigid_body;

use std::cell::{Cell, Ref, RefCell};

use crate::env::attitude;
use crate::forces::Config;
use crate::model::Vehicle;
use crate::parts::imu::Sensed;
use crate::record::Sample;

pub use multibody::Multibody;
pub use point_mass::PointMass;
pub use rigid_body::RigidBody;

/// C_BL at the start of a run: standing on the pad (pitch 90°, or along its rail) for a launch
/// site; the declared north-east-down attitude of a free state, else its guidance program,
/// else pointing up.
pub fn initial_c_bl(v: &Vehicle, t0: f64) -> crate::na::Matrix3<f64> {
    use crate::model::schema::InitialKind;
    let up = || attitude::c_bl(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
    match (v.initial.kind, v.initial.attitude_ned_rad, &v.guidance) {
        (InitialKind::LaunchSite, _, _) => match &v.initial.rail {
            Some(rail) => {
                let [p, y, r] = rail.euler_rad();
                attitude::c_bl(p, y, r)
            }
            None => up(),
        },
        (InitialKind::Free, Some([yaw, pitch, roll]), _) => attitude::c_bl_from_ned(
            yaw,
            pitch,
            roll,
            &v.environment.ned_at(&crate::na::Vector3::zeros(), t0),
        ),
        (InitialKind::Free, None, Some(g)) => {
            let [p, y, r] = g.program(t0);
            attitude::c_bl(p, y, r)
        }
        (InitialKind::Free, None, None) => up(),
    }
}

/// What the event engine watches on the vehicle proper.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Geodetic altitude, m.
    pub altitude_m: f64,
    /// Inertial speed, m/s.
    pub speed_m_s: f64,
    /// Air-relative speed, m/s.
    pub airspeed_m_s: f64,
    /// Mach number.
    pub mach: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
}

/// The interface every granularity implements.
pub trait Dynamics: Send {
    /// Saves the state, so that a trial step can be undone.
    fn checkpoint(&mut self);
    /// Restores the state saved by the last [`Dynamics::checkpoint`].
    fn rollback(&mut self);
    /// Integrates from `t` over `h` seconds with the configuration `cfg`; an error names the
    /// body and the quantity that failed.
    fn step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Result<(), String>;
    /// Whether [`Dynamics::step`] keeps its own error within bounds over any length (its
    /// sub-steps chosen by an error estimate), so that the scheduler may hand it a span of
    /// the grid at once; false for a granularity that integrates at the grid's step.
    fn controls_its_error(&self) -> bool {
        false
    }
    /// The configuration changed at the present time (an event fired, an override was set):
    /// the forces kept for the present state no longer hold.
    fn reconfigured(&mut self);
    /// Only the actuators moved at the present time (the engines' swing angles and the RCS
    /// torque of the configuration): a granularity may list its kept forces again from what
    /// the state alone gave ([`crate::forces::resum_actuated`]) instead of summing anew.
    fn actuators_moved(&mut self) {
        self.reconfigured();
    }
    /// Observables of the vehicle proper at time `t`.
    fn observe(&self, v: &Vehicle, cfg: &Config, t: f64) -> Observation;
    /// Propellant left per tank, kg.
    fn propellant(&self) -> &[f64];
    /// The structure changed (separation): bodies in `cfg` replace those before.
    fn restructure(&mut self, v: &Vehicle, cfg: &Config, t: f64);
    /// One sample per flying body, the vehicle proper first.
    fn samples(&self, v: &Vehicle, cfg: &Config, t: f64, out: &mut Vec<Sample>);
    /// The true motion of the vehicle proper for its sensors; `None` where the granularity
    /// has no attitude dynamics (point mass).
    fn sensed(&self, _v: &Vehicle, _cfg: &Config, _t: f64) -> Option<Sensed> {
        None
    }
    /// True position and velocity in L of the vehicle proper's reference point.
    fn position_velocity(&self) -> (crate::na::Vector3<f64>, crate::na::Vector3<f64>);
    /// Whether separated bodies are still in the air (only the multibody flies them).
    fn spent_bodies_flying(&self, _cfg: &Config) -> bool {
        false
    }
    /// Ground impacts so far.
    fn impacts(&self) -> &[crate::record::Impact] {
        &[]
    }
    /// Things the granularity noticed during its last steps, for the event log: (time s, name,
    /// cause) — a body leaving its rail, a re-contact. Taken once.
    fn take_notices(&mut self) -> Vec<(f64, String, String)> {
        Vec::new()
    }
    /// Per joint while it holds: (axial force N, shear force N, bending moment N·m) it carries.
    fn joint_loads(&self) -> Vec<Option<[f64; 3]>> {
        Vec::new()
    }
    /// Named numbers the granularity measured about itself (e.g. joint drift), for the record.
    fn diagnostics(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
}

/// A value computed from the present state when first asked for, and kept until the state or
/// the configuration changes (its buffers are reused: no allocation per step). It is kept for
/// the time it was computed at, so that asking at another time computes it afresh: the
/// integrators take it as their first stage.
#[derive(Debug, Default)]
pub struct Kept<T> {
    /// The time of the kept value; `None` when it is stale.
    at: Cell<Option<f64>>,
    /// The actuators moved since the value was computed (the state did not).
    actuated: Cell<bool>,
    value: RefCell<T>,
}

impl<T> Kept<T> {
    /// Kept around `value` (not yet valid).
    pub fn new(value: T) -> Kept<T> {
        Kept {
            at: Cell::new(None),
            actuated: Cell::new(false),
            value: RefCell::new(value),
        }
    }

    /// The value at time `t`, computed into its buffers by `compute` if it is stale or was
    /// kept for another time (or the actuators moved since).
    pub fn get(&self, t: f64, compute: impl FnOnce(&mut T)) -> Ref<'_, T> {
        if self.at.get() != Some(t) || self.actuated.get() {
            compute(&mut self.value.borrow_mut());
            self.at.set(Some(t));
            self.actuated.set(false);
        }
        self.value.borrow()
    }

    /// As [`Kept::get`], but a value at `t` that only the actuators have overtaken is brought
    /// up to date by `refresh` (which finds in its buffers the value it had), not computed
    /// anew.
    pub fn get_refreshed(
        &self,
        t: f64,
        compute: impl FnOnce(&mut T),
        refresh: impl FnOnce(&mut T),
    ) -> Ref<'_, T> {
        if self.at.get() != Some(t) {
            compute(&mut self.value.borrow_mut());
        } else if self.actuated.get() {
            refresh(&mut self.value.borrow_mut());
        }
        self.at.set(Some(t));
        self.actuated.set(false);
        self.value.borrow()
    }

    /// Keeps for time `t` the value `put` writes into its buffers (an integrator's last
    /// stage, evaluated at the new state itself).
    pub fn set(&self, t: f64, put: impl FnOnce(&mut T)) {
        put(&mut self.value.borrow_mut());
        self.at.set(Some(t));
        self.actuated.set(false);
    }

    /// The state or the configuration changed.
    pub fn invalidate(&self) {
        self.at.set(None);
        self.actuated.set(false);
    }

    /// Only the actuators moved: see [`Kept::get_refreshed`].
    pub fn actuators_moved(&self) {
        self.actuated.set(self.at.get().is_some());
    }
}

impl<T: Clone> Clone for Kept<T> {
    fn clone(&self) -> Self {
        Kept {
            at: Cell::new(self.at.get()),
            actuated: Cell::new(self.actuated.get()),
            value: RefCell::new(self.value.borrow().clone()),
        }
    }
}

/// Copies `state` into the checkpoint `saved`, reusing its buffers (a step allocates nothing).
pub(crate) fn save<T: Clone>(saved: &mut Option<T>, state: &T) {
    match saved {
        Some(s) => s.clone_from(state),
        None => *saved = Some(state.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::Kept;

    #[test]
    fn a_kept_value_is_refreshed_only_where_the_actuators_alone_moved() {
        // (computations, refreshes) counted in the value itself.
        let kept = Kept::new((0, 0));
        let compute = |c: &mut (i32, i32)| c.0 += 1;
        let refresh = |c: &mut (i32, i32)| c.1 += 1;
        assert_eq!(*kept.get_refreshed(1.0, compute, refresh), (1, 0));
        assert_eq!(*kept.get_refreshed(1.0, compute, refresh), (1, 0), "kept");
        kept.actuators_moved();
        assert_eq!(*kept.get_refreshed(1.0, compute, refresh), (1, 1));
        assert_eq!(
            *kept.get_refreshed(1.0, compute, refresh),
            (1, 1),
            "refreshed once"
        );
        // Another time is another state: computed, whatever moved.
        kept.actuators_moved();
        assert_eq!(*kept.get_refreshed(2.0, compute, refresh), (2, 1));
        // Invalidated (the state or the configuration changed): computed.
        kept.invalidate();
        kept.actuators_moved();
        assert_eq!(*kept.get_refreshed(2.0, compute, refresh), (3, 1));
        // The plain `get` knows no refresh: the actuators' move makes it compute.
        kept.actuators_moved();
        assert_eq!(*kept.get(2.0, compute), (4, 1));
        assert_eq!(*kept.get(2.0, compute), (4, 1));
    }
}

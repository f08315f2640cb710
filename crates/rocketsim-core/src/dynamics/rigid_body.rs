//! The rigid-body granularity (6-DOF): the vehicle proper as one rigid body whose mass,
//! centre of mass and inertia follow the propellant left in each tank.
//!
//! State: position r and velocity v in L of the *reference point* R, the point of the structure
//! where the centre of mass was at the start (for a pad launch, the launch frame's origin),
//! the attitude quaternion q (body → L), the body rates ω (inertial, body axes) and the
//! propellant per tank. Tracking a structure point rather than the centre of mass keeps the
//! kinematics of the structure (and of the IMUs on it) exact while the centre of mass drifts
//! through it as the tanks drain, and it is the point the point-mass model flies. Equations,
//! with ρ = R − cg in body axes:
//!
//! - m·a_cg = C_LB·F + m·g(r_cg), a_R = a_cg + C_LB·(ω̇×ρ + ω×(ω×ρ) + ω×ρ̇): the centre of
//!   mass moves with the momentum and R is placed from it rigidly, v_R = v_cg + C_LB·(ω×ρ), so
//!   R's acceleration carries ω×ρ̇ of the centre of mass drifting through the turning structure
//!   as the tanks drain (the multibody's convention too: a rapier body moves its centre of mass
//!   within itself at a mass update). The propellant's own flow inside the tanks and jet
//!   damping are not modelled;
//! - I·ω̇ = M − ω × (I·ω) (Euler's equations with the gyroscopic term);
//! - q̇ = ½ q ⊗ (0, ω).
//!
//! F and M (about the centre of mass, body axes, the −İ·ω term of the draining tanks in M)
//! are the resultant of the force layer's sum (`crate::forces`), evaluated at the centre of
//! mass's position and velocity. RK4 at the physics step, the gimbal angles and the
//! reaction-control torque of [`Config`] held over the step.

use super::{Dynamics, Kept, Observation};
use crate::forces::Config;
use crate::forces::{self, AeroLoads, BodyState, ForceSum};
use crate::model::schema::InitialKind;
use crate::model::{StackMass, Vehicle};
use crate::na::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use crate::record::Sample;

/// The integrated state.
#[derive(Debug, PartialEq)]
pub struct RigidBodyState {
    /// Position in L of the reference point R (a point of the structure, see `reference_m`), m.
    pub r: Vector3<f64>,
    /// Inertial velocity in L of the reference point R, m/s.
    pub v: Vector3<f64>,
    /// Attitude: maps body components to L components.
    pub q: UnitQuaternion<f64>,
    /// Inertial angular velocity, body axes, rad/s.
    pub w: Vector3<f64>,
    /// Propellant per tank, kg.
    pub propellant: Vec<f64>,
    /// Where the reference point R sits in the stack frame, m (the centre of mass at the start).
    pub reference_m: Vector3<f64>,
}

impl Clone for RigidBodyState {
    fn clone(&self) -> Self {
        let mut c = RigidBodyState {
            propellant: Vec::new(),
            ..*self
        };
        c.propellant.clone_from(&self.propellant);
        c
    }

    // Field by field, so that a checkpoint reuses the propellant's buffer.
    fn clone_from(&mut self, source: &Self) {
        (self.r, self.v, self.q, self.w) = (source.r, source.v, source.q, source.w);
        self.reference_m = source.reference_m;
        self.propellant.clone_from(&source.propellant);
    }
}

/// Rigid-body dynamics of the vehicle proper. Separated segments leave the body (they fly on
/// only in the multibody granularity).
#[derive(Debug, Clone)]
pub struct RigidBody {
    state: RigidBodyState,
    saved: Option<RigidBodyState>,
    /// Attitude standing on the pad at lift-off (held down, the body turns with the Earth).
    pad_q: UnitQuaternion<f64>,
    /// The forces of the present state.
    kept: Kept<RigidEval>,
    /// The body's dry moments and tanks, gathered for its present set of segments.
    mass: StackMass,
    /// Scratch for the integration stages.
    scratch: RigidEval,
    /// The stages' state and propellant flows, kept so that a step allocates nothing.
    stage: RigidBodyState,
    stage_flows: [Vec<f64>; 4],
}

/// The forces at one instant and what they give.
#[derive(Debug, Clone, Default)]
pub struct RigidEval {
    /// The force layer's sum.
    pub sum: ForceSum,
    /// Acceleration of the reference point in L, m/s².
    pub accel: Vector3<f64>,
    /// Angular acceleration, body axes, rad/s².
    pub w_dot: Vector3<f64>,
    /// Specific force at the centre of mass (what an accelerometer there reads), body axes, m/s².
    pub specific_force_b: Vector3<f64>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass in the stack frame, m.
    pub cg_m: Vector3<f64>,
    /// Inertia about the centre of mass, body axes, kg·m².
    pub inertia_kg_m2: Matrix3<f64>,
}

/// Quaternion derivative q̇ = ½ q ⊗ (0, ω) with ω in body axes.
fn q_dot(q: &Quaternion<f64>, w: &Vector3<f64>) -> Quaternion<f64> {
    q * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5
}

impl RigidBody {
    /// The state at the start of a run.
    pub fn new(v: &Vehicle, cfg: &Config, t0: f64) -> RigidBody {
        let env = &v.environment;
        let c = super::initial_c_bl(v, t0);
        // Standing on the pad at lift-off (t = 0, when L is defined); before that the pad has
        // not yet turned with the Earth into the launch frame's axes.
        let standing = super::attitude::quaternion_l_to_b(&c);
        let mut q = standing;
        let propellant: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let (r, vel, w) = match v.initial.kind {
            InitialKind::LaunchSite => {
                let (r, vel) = env.pad_state(t0);
                q = crate::env::pad::earth_turn(&env.earth_rate(), t0) * standing;
                (r, vel, q.inverse() * env.earth_rate())
            }
            InitialKind::Free => {
                let r = Vector3::zeros();
                (
                    r,
                    env.velocity_from_ned(&r, t0, &v.initial.velocity_ned_m_s),
                    v.initial.body_rates_rad_s,
                )
            }
        };
        let mass = v.stack_mass(&cfg.bodies[0]);
        let reference_m = mass.properties(&propellant).cg_m;
        RigidBody {
            state: RigidBodyState {
                r,
                v: vel,
                q,
                w,
                propellant,
                reference_m,
            },
            saved: None,
            pad_q: standing,
            kept: Kept::default(),
            mass,
            scratch: RigidEval::default(),
            stage: RigidBodyState {
                r,
                v: vel,
                q,
                w,
                propellant: Vec::new(),
                reference_m,
            },
            stage_flows: Default::default(),
        }
    }

    /// The current state.
    pub fn state(&self) -> &RigidBodyState {
        &self.state
    }

    /// The forces and the state's derivatives at (t, state), into `out`.
    pub fn eval(v: &Vehicle, cfg: &Config, t: f64, s: &RigidBodyState, out: &mut RigidEval) {
        Self::eval_mass(v, cfg, None, t, s, out);
    }

    /// [`RigidBody::eval`], with the body's mass from `mass` where it is that of the
    /// configuration's body (the same result, to the bit, as gathering it again).
    fn eval_mass(
        v: &Vehicle,
        cfg: &Config,
        mass: Option<&StackMass>,
        t: f64,
        s: &RigidBodyState,
        out: &mut RigidEval,
    ) {
        let body = &cfg.bodies[0];
        let mp = match mass {
            Some(m) if m.describes(body) => m.properties(&s.propellant),
            _ => v.stack_mass_properties(body, &s.propellant),
        };
        out.mass_kg = mp.mass_kg;
        out.cg_m = mp.cg_m;
        out.inertia_kg_m2 = mp.inertia_kg_m2;
        Self::eval_with(v, cfg, mass, t, s, out, forces::sum);
    }

    /// `out` (the evaluation at (t, state)) again after only the actuators moved.
    fn refresh(
        v: &Vehicle,
        cfg: &Config,
        mass: &StackMass,
        t: f64,
        s: &RigidBodyState,
        out: &mut RigidEval,
    ) {
        Self::eval_with(v, cfg, Some(mass), t, s, out, forces::resum_actuated);
    }

    /// The forces by `sum` and the derivatives, `out`'s mass properties already those of `s`
    /// (`mass`, where the body keeps it, gives the inertia rate).
    fn eval_with(
        v: &Vehicle,
        cfg: &Config,
        mass: Option<&StackMass>,
        t: f64,
        s: &RigidBodyState,
        out: &mut RigidEval,
        sum: fn(&Vehicle, &Config, &BodyState, f64, AeroLoads, &mut ForceSum),
    ) {
        let segments = &cfg.bodies[0];
        let (mass_kg, cg, inertia) = (out.mass_kg, out.cg_m, out.inertia_kg_m2);
        let rho = s.reference_m - cg;
        let body = BodyState {
            segments,
            root: v.root_of(segments),
            proper: true,
            r_cg: s.r - s.q * rho,
            v_cg: s.v - s.q * s.w.cross(&rho),
            q: s.q,
            w_b: s.w,
            cg_m: cg,
            mass_kg,
            propellant: &s.propellant,
            stack: mass,
        };
        sum(v, cfg, &body, t, AeroLoads::Full, &mut out.sum);
        let (force_b, moment_b) = out.sum.resultant(&cg);
        let rhs = moment_b - s.w.cross(&(inertia * s.w));
        let w_dot = inertia
            .try_inverse()
            .map_or(Vector3::zeros(), |inv: Matrix3<f64>| inv * rhs);
        let specific_b = force_b / mass_kg;
        // ρ̇ = −(the centre of mass's motion through the structure) as the tanks drain.
        let rho_dot = -out.sum.cg_rate_m_s;
        let relative = w_dot.cross(&rho) + s.w.cross(&s.w.cross(&rho)) + s.w.cross(&rho_dot);
        out.accel = forces::gravity(&v.environment, &body.r_cg) + s.q * (specific_b + relative);
        out.w_dot = w_dot;
        out.specific_force_b = specific_b;
    }

    fn kept(&self, v: &Vehicle, cfg: &Config, t: f64) -> std::cell::Ref<'_, RigidEval> {
        Self::kept_of(
            &self.kept,
            &self.mass,
            &self.scratch,
            v,
            cfg,
            t,
            &self.state,
        )
    }

    /// The kept evaluation of `state` (the present one) at `t`; `stages` is the buffer the
    /// integration stages summed into.
    fn kept_of<'k>(
        kept: &'k Kept<RigidEval>,
        mass: &StackMass,
        stages: &RigidEval,
        v: &Vehicle,
        cfg: &Config,
        t: f64,
        state: &RigidBodyState,
    ) -> std::cell::Ref<'k, RigidEval> {
        kept.get_refreshed(
            t,
            |e| {
                // The step's last stage summed at this time: the engines' curves are those.
                e.sum.share_curves(&stages.sum);
                Self::eval_mass(v, cfg, Some(mass), t, state, e)
            },
            |e| Self::refresh(v, cfg, mass, t, state, e),
        )
    }

    /// Pinned to the pad: position, velocity, attitude and rates of a point fixed to the Earth.
    fn pad(
        &self,
        v: &Vehicle,
        t: f64,
    ) -> (
        Vector3<f64>,
        Vector3<f64>,
        UnitQuaternion<f64>,
        Vector3<f64>,
    ) {
        let env = &v.environment;
        let (r, vel) = env.pad_state(t);
        let we = env.earth_rate();
        let q = crate::env::pad::earth_turn(&we, t) * self.pad_q;
        (r, vel, q, q.inverse() * we)
    }
}

impl Dynamics for RigidBody {
    fn checkpoint(&mut self) {
        super::save(&mut self.saved, &self.state);
    }

    fn rollback(&mut self) {
        if let Some(s) = &self.saved {
            self.state.clone_from(s);
        }
        self.kept.invalidate();
    }

    fn reconfigured(&mut self) {
        self.kept.invalidate();
    }

    fn actuators_moved(&mut self) {
        self.kept.actuators_moved();
    }

    fn step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Result<(), String> {
        let pad = cfg.held_down.then(|| self.pad(v, t + h));
        let RigidBody {
            state: s0,
            kept,
            mass,
            scratch,
            stage: s,
            stage_flows: kp,
            ..
        } = self;
        let n = s0.propellant.len();
        for k in kp.iter_mut() {
            k.resize(n, 0.0);
        }
        s.clone_from(s0);
        let fr = [0.0, 0.5, 0.5, 1.0];
        let mut kr = [Vector3::zeros(); 4];
        let mut kv = [Vector3::zeros(); 4];
        let mut kq = [Quaternion::identity(); 4];
        let mut kw = [Vector3::zeros(); 4];
        for stage in 0..4 {
            if stage == 0 {
                // The first stage is the present state's sum, kept for the computer's sensing,
                // the events and the record: taken, not recomputed.
                let e = Self::kept_of(kept, mass, scratch, v, cfg, t, s0);
                kv[0] = e.accel;
                kw[0] = e.w_dot;
                kp[0].copy_from_slice(&e.sum.flows);
                // The angles are held over the step: the stages swing the nozzles as it did.
                scratch.sum.share_directions(&e.sum);
            } else {
                let a = h * fr[stage];
                s.r = s0.r + kr[stage - 1] * a;
                s.v = s0.v + kv[stage - 1] * a;
                s.q = UnitQuaternion::new_normalize(s0.q.into_inner() + kq[stage - 1] * a);
                s.w = s0.w + kw[stage - 1] * a;
                for ((p, p0), k) in s
                    .propellant
                    .iter_mut()
                    .zip(&s0.propellant)
                    .zip(&kp[stage - 1])
                {
                    *p = p0 + k * a;
                }
                Self::eval_mass(v, cfg, Some(mass), t + fr[stage] * h, s, scratch);
                kv[stage] = scratch.accel;
                kw[stage] = scratch.w_dot;
                kp[stage].copy_from_slice(&scratch.sum.flows);
            }
            kr[stage] = s.v;
            kq[stage] = q_dot(s.q.quaternion(), &s.w);
        }
        let sum_v = |k: &[Vector3<f64>; 4]| (k[0] + k[1] * 2.0 + k[2] * 2.0 + k[3]) * (h / 6.0);
        for (j, p) in s.propellant.iter_mut().enumerate() {
            *p = s0.propellant[j]
                + h / 6.0 * (kp[0][j] + 2.0 * kp[1][j] + 2.0 * kp[2][j] + kp[3][j]);
        }
        if let Some((r, vel, q, w)) = pad {
            (s.r, s.v, s.q, s.w) = (r, vel, q, w);
        } else {
            let dq = (kq[0] + kq[1] * 2.0 + kq[2] * 2.0 + kq[3]) * (h / 6.0);
            s.r = s0.r + sum_v(&kr);
            s.v = s0.v + sum_v(&kv);
            s.q = UnitQuaternion::new_normalize(s0.q.into_inner() + dq);
            s.w = s0.w + sum_v(&kw);
            if let Some(rail) = cfg.rail(v) {
                let on = rail.constrain(&v.environment, t + h, &s.r, &s.v);
                (s.r, s.v, s.q, s.w) = (on.r, on.v, on.q, on.w_b);
            }
        }
        let finite =
            s.r.iter()
                .chain(s.v.iter())
                .chain(s.w.iter())
                .all(|x| x.is_finite())
                && s.q.coords.iter().all(|x| x.is_finite())
                && s.propellant.iter().all(|x| x.is_finite());
        if !finite {
            return Err(format!(
                "body `vehicle`: non-finite position, velocity, attitude or rate at t = {:.6} s",
                t + h
            ));
        }
        std::mem::swap(s0, s);
        kept.invalidate();
        Ok(())
    }

    fn observe(&self, v: &Vehicle, cfg: &Config, t: f64) -> Observation {
        let air = self.kept(v, cfg, t).sum.air;
        Observation {
            altitude_m: air.altitude_m,
            speed_m_s: self.state.v.norm(),
            airspeed_m_s: air.airspeed_m_s,
            mach: air.mach,
            dynamic_pressure_pa: air.dynamic_pressure_pa,
        }
    }

    fn propellant(&self) -> &[f64] {
        &self.state.propellant
    }

    fn restructure(&mut self, v: &Vehicle, cfg: &Config, _t: f64) {
        // The reference point stays where it is in the stack frame (now fixed to the remaining
        // body, even if it lies outside its material): position and velocity are continuous.
        // The body is `cfg.bodies[0]`, which the forces read.
        self.kept.invalidate();
        self.mass = v.stack_mass(&cfg.bodies[0]);
    }

    fn position_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.state.r, self.state.v)
    }

    fn sensed(&self, v: &Vehicle, cfg: &Config, t: f64) -> Option<super::Sensed> {
        let e = self.kept(v, cfg, t);
        let s = &self.state;
        let (specific, w_dot) = if cfg.held_down {
            (
                crate::env::pad::pad_specific_force(&v.environment, &s.r, &s.q),
                Vector3::zeros(),
            )
        } else if let Some(rail) = cfg.rail(v) {
            (
                rail.specific_force_b(&v.environment, t, &s.r, &s.v, &s.q, &e.specific_force_b),
                Vector3::zeros(),
            )
        } else {
            (e.specific_force_b, e.w_dot)
        };
        Some(super::Sensed {
            reference_m: s.reference_m,
            step_rotation_b: None,
            step_specific_force_b: None,
            t_s: t,
            r: s.r,
            v: s.v,
            q: s.q,
            rate_b: s.w,
            rate_dot_b: w_dot,
            specific_force_b: specific,
            cg_m: e.cg_m,
            cg_rate_m_s: e.sum.cg_rate_m_s,
        })
    }

    fn samples(&self, v: &Vehicle, cfg: &Config, t: f64, out: &mut Vec<Sample>) {
        let s = &self.state;
        let e = self.kept(v, cfg, t);
        out.push(Sample::of_body(
            v, t, 0, s.r, s.v, &s.q, s.w, e.mass_kg, &e.sum,
        ));
    }
}

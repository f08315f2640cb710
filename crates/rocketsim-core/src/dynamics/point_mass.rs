//! The point-mass granularity (3-DOF): position, velocity and each tank's propellant, with the
//! attitude taken from the guidance command. Its step controls its own error: Dormand–Prince
//! 5(4) sub-steps, each sized so that its local error stays under 1e-5 m, 1e-7 m/s and 1e-5 kg
//! a tank, which lets the scheduler hand it a whole record interval where nothing else is due
//! (it has no computer). Thrust, mass flow and the attitude programme are evaluated at each
//! stage's own time, so they stay consistent inside the step.
//!
//! The forces are the force layer's sum for the vehicle proper with the programme attitude,
//! of which the point mass takes the resultant force (no moments), and of the aerodynamics only
//! the drag at zero incidence along −v_rel ([`AeroLoads::DragOnly`]): the paper's standard
//! trajectory, a trimmed vehicle whose lift it does not model. A choice of this granularity,
//! not of the physics.

use super::{Dynamics, Kept, Observation};
use crate::env::attitude::{
    c_bl, c_bl_from_ned, euler_from_c_bl, quaternion_from_euler, quaternion_l_to_b, rates_between,
};
use crate::forces::{self, AeroLoads, BodyState, ForceSum};
use crate::model::{Config, Vehicle};
use crate::na::{UnitQuaternion, Vector3};
use crate::record::Sample;

/// The integrated state.
#[derive(Debug, PartialEq)]
pub struct PointMassState {
    /// Position in L, m.
    pub r: Vector3<f64>,
    /// Inertial velocity in L, m/s.
    pub v: Vector3<f64>,
    /// Propellant per tank, kg.
    pub propellant: Vec<f64>,
}

impl Clone for PointMassState {
    fn clone(&self) -> Self {
        PointMassState {
            r: self.r,
            v: self.v,
            propellant: self.propellant.clone(),
        }
    }

    // Field by field, so that a checkpoint reuses the propellant's buffer.
    fn clone_from(&mut self, source: &Self) {
        self.r = source.r;
        self.v = source.v;
        self.propellant.clone_from(&source.propellant);
    }
}

/// The forces at one instant and what they give.
#[derive(Debug, Clone, Default)]
struct Eval {
    sum: ForceSum,
    accel: Vector3<f64>,
    mass_kg: f64,
}

/// Point-mass dynamics of the vehicle proper. Separated segments are dropped (their mass
/// leaves the state); they fly on only in the multibody granularity.
#[derive(Debug, Clone)]
pub struct PointMass {
    state: PointMassState,
    saved: Option<PointMassState>,
    /// The forces of the present state.
    kept: Kept<Eval>,
    /// Scratch for the integration stages.
    scratch: Eval,
    /// The sub-steps' stages, kept so that a step allocates nothing.
    stages: Stages,
    /// The stages' propellant.
    stage_propellant: Vec<f64>,
    /// The sub-step the controller asks for next, s (saved with the state, so that a trial
    /// step from the checkpoint is the same function of its length every time).
    hint: f64,
    saved_hint: f64,
}

/// The seven stages of a Dormand–Prince sub-step: the derivatives of r (the velocity), of v
/// (the acceleration) and of the propellant (the flows); the last stage's forces, which are
/// those of the solution and become the next present state's (first same as last).
#[derive(Debug, Clone, Default)]
struct Stages {
    kr: [Vector3<f64>; 7],
    kv: [Vector3<f64>; 7],
    flows: [Vec<f64>; 7],
    last: Eval,
    r5: Vector3<f64>,
    v5: Vector3<f64>,
}

/// Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving ODEs I*, table II.5.2): the nodes.
const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Its coefficients, row `i` for stage `i + 1`; the last row is the fifth-order solution.
const DP_A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// The fifth-order solution less the embedded fourth-order one, per stage.
const DP_E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// The local error a sub-step may leave in position, m.
const ATOL_R_M: f64 = 1e-5;
/// The local error a sub-step may leave in velocity, m/s.
const ATOL_V_M_S: f64 = 1e-7;
/// The local error a sub-step may leave in a tank's propellant, kg.
const ATOL_PROPELLANT_KG: f64 = 1e-5;
/// The longest sub-step, s: no longer than a record interval would ever ask for.
const MAX_SUBSTEP_S: f64 = 1.0;
/// The shortest sub-step, s, taken whatever its error estimate.
const MIN_SUBSTEP_S: f64 = 1e-4;
/// The most a sub-step grows over the one before.
const MAX_GROWTH: f64 = 5.0;

impl PointMass {
    /// The state at the start of a run.
    pub fn new(v: &Vehicle, t0: f64) -> PointMass {
        let env = &v.environment;
        let (r, vel) = match v.initial.kind {
            crate::model::schema::InitialKind::LaunchSite => env.pad_state(t0),
            crate::model::schema::InitialKind::Free => {
                let r = Vector3::zeros();
                (
                    r,
                    env.velocity_from_ned(&r, t0, &v.initial.velocity_ned_m_s),
                )
            }
        };
        PointMass {
            state: PointMassState {
                r,
                v: vel,
                propellant: v.tanks.iter().map(|t| t.initial_propellant_kg).collect(),
            },
            saved: None,
            kept: Kept::default(),
            scratch: Eval::default(),
            stages: Stages::default(),
            stage_propellant: Vec::new(),
            hint: MAX_SUBSTEP_S,
            saved_hint: MAX_SUBSTEP_S,
        }
    }

    /// The current state.
    pub fn state(&self) -> &PointMassState {
        &self.state
    }

    fn attitude(v: &Vehicle, cfg: &Config, t: f64) -> [f64; 3] {
        if let Some(rail) = cfg.rail(v) {
            // The rail holds the attitude: along it, turning with the Earth.
            let turn = super::earth_turn(&v.environment.earth_rate(), t) * rail.attitude();
            return euler_from_c_bl(&turn.to_rotation_matrix().matrix().transpose());
        }
        if let Some(a) = cfg.attitude_override {
            return a;
        }
        match (&v.guidance, v.initial.attitude_ned_rad) {
            (Some(g), _) => g.program(t),
            (None, Some([yaw, pitch, roll])) => {
                let c = c_bl_from_ned(
                    yaw,
                    pitch,
                    roll,
                    &v.environment.ned_at(&Vector3::zeros(), 0.0),
                );
                euler_from_c_bl(&c)
            }
            // Unguided, the point keeps the attitude it stood with: along its rail, or up.
            (None, None) => v
                .initial
                .rail
                .map_or([std::f64::consts::FRAC_PI_2, 0.0, 0.0], |r| r.euler_rad()),
        }
    }

    /// The attitude (body → L) the point flies with at `t`.
    fn orientation(v: &Vehicle, cfg: &Config, t: f64) -> UnitQuaternion<f64> {
        let [pitch, yaw, roll] = Self::attitude(v, cfg, t);
        quaternion_from_euler(pitch, yaw, roll)
    }

    fn mass(v: &Vehicle, cfg: &Config, propellant: &[f64]) -> f64 {
        let body = &cfg.bodies[0];
        let dry: f64 = body.iter().map(|&s| v.segments[s].dry.mass_kg).sum();
        let wet: f64 = v
            .tanks
            .iter()
            .zip(propellant)
            .filter(|(t, _)| body.contains(&t.segment))
            .map(|(_, p)| p.max(0.0))
            .sum();
        dry + wet
    }

    /// The forces and the acceleration at (t, r, v, propellant).
    fn eval(
        v: &Vehicle,
        cfg: &Config,
        t: f64,
        r: &Vector3<f64>,
        vel: &Vector3<f64>,
        prop: &[f64],
        out: &mut Eval,
    ) {
        let q = Self::orientation(v, cfg, t);
        let segments = &cfg.bodies[0];
        let body = BodyState {
            segments,
            root: v.root_of(segments),
            proper: true,
            r_cg: *r,
            v_cg: *vel,
            q,
            // No rotation: the −İω term is zero, and moments are not taken.
            w_b: Vector3::zeros(),
            cg_m: Vector3::zeros(),
            mass_kg: 0.0,
            propellant: prop,
            stack: None,
        };
        forces::sum(v, cfg, &body, t, AeroLoads::DragOnly, &mut out.sum);
        out.mass_kg = Self::mass(v, cfg, prop);
        out.accel = forces::gravity(&v.environment, r) + q * out.sum.force_b() / out.mass_kg;
    }

    fn kept(&self, v: &Vehicle, cfg: &Config, t: f64) -> std::cell::Ref<'_, Eval> {
        let s = &self.state;
        self.kept
            .get(t, |e| Self::eval(v, cfg, t, &s.r, &s.v, &s.propellant, e))
    }
}

impl Dynamics for PointMass {
    fn checkpoint(&mut self) {
        super::save(&mut self.saved, &self.state);
        self.saved_hint = self.hint;
    }

    fn rollback(&mut self) {
        if let Some(s) = &self.saved {
            self.state.clone_from(s);
        }
        self.hint = self.saved_hint;
        self.kept.invalidate();
    }

    fn reconfigured(&mut self) {
        self.kept.invalidate();
    }

    fn controls_its_error(&self) -> bool {
        true
    }

    fn step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Result<(), String> {
        let PointMass {
            state: s,
            kept,
            scratch,
            stages,
            stage_propellant: p,
            hint,
            ..
        } = self;
        let n = s.propellant.len();
        for f in stages.flows.iter_mut() {
            f.resize(n, 0.0);
        }
        p.resize(n, 0.0);
        let t_end = t + h;
        let mut tc = t;
        // The first stage of the first sub-step is the present state's sum, kept for the
        // events and the record; the first of each later one is the last stage of the one
        // before (first same as last), unless the rail or the pad moved the state.
        {
            let e = kept.get(t, |e| Self::eval(v, cfg, t, &s.r, &s.v, &s.propellant, e));
            stages.kv[0] = e.accel;
            stages.flows[0].copy_from_slice(&e.sum.flows);
        }
        let mut hs = hint.min(h);
        let last_valid = loop {
            let remaining = t_end - tc;
            // A last sliver is folded into the sub-step before it (1 ns on the grid).
            let closing = hs >= remaining - 1e-9;
            let hh = if closing { remaining } else { hs };
            let (r0, v0) = (s.r, s.v);
            stages.kr[0] = v0;
            for stage in 1..7 {
                let (mut dr, mut dv) = (Vector3::zeros(), Vector3::zeros());
                for (j, a) in DP_A[stage - 1].iter().enumerate().take(stage) {
                    if *a != 0.0 {
                        dr += stages.kr[j] * *a;
                        dv += stages.kv[j] * *a;
                    }
                }
                for (i, pi) in p.iter_mut().enumerate() {
                    let mut dp = 0.0;
                    for (j, a) in DP_A[stage - 1].iter().enumerate().take(stage) {
                        dp += stages.flows[j][i] * *a;
                    }
                    *pi = s.propellant[i] + hh * dp;
                }
                let (r, vel) = (r0 + dr * hh, v0 + dv * hh);
                let ts = match stage {
                    6 if closing => t_end,
                    _ => tc + DP_C[stage] * hh,
                };
                let out = if stage == 6 {
                    &mut stages.last
                } else {
                    &mut *scratch
                };
                Self::eval(v, cfg, ts, &r, &vel, p, out);
                stages.kr[stage] = vel;
                stages.kv[stage] = out.accel;
                stages.flows[stage].copy_from_slice(&out.sum.flows);
                if stage == 6 {
                    // The seventh stage is at the fifth-order solution itself.
                    stages.r5 = r;
                    stages.v5 = vel;
                }
            }
            // The embedded fourth-order solution's difference, scaled per component.
            let (mut er, mut ev) = (Vector3::zeros(), Vector3::zeros());
            for (j, e) in DP_E.iter().enumerate() {
                er += stages.kr[j] * *e;
                ev += stages.kv[j] * *e;
            }
            let mut ratio: f64 = 0.0;
            if !cfg.held_down {
                ratio = ratio
                    .max((er * hh).amax() / ATOL_R_M)
                    .max((ev * hh).amax() / ATOL_V_M_S);
            }
            for i in 0..n {
                let e: f64 = DP_E.iter().zip(&stages.flows).map(|(c, f)| f[i] * c).sum();
                ratio = ratio.max((e * hh).abs() / ATOL_PROPELLANT_KG);
            }
            if !ratio.is_finite() {
                return Err(format!(
                    "body `vehicle`: non-finite position or velocity at t = {:.6} s",
                    tc + hh
                ));
            }
            // The usual step-size controller of an order-5 pair, with a safety factor and
            // bounded growth; a step that failed shrinks at most tenfold.
            let grow = if ratio == 0.0 {
                MAX_GROWTH
            } else {
                (0.9 * ratio.powf(-0.2)).clamp(0.1, MAX_GROWTH)
            };
            if ratio > 1.0 && hh > MIN_SUBSTEP_S {
                hs = (hh * grow).max(MIN_SUBSTEP_S);
                continue;
            }
            let t_next = if closing { t_end } else { tc + hh };
            let (r, vel) = if cfg.held_down {
                // On the pad the vehicle moves with the Earth; only its propellant is
                // integrated.
                v.environment.pad_state(t_next)
            } else {
                match cfg.rail(v) {
                    Some(rail) => {
                        let on = rail.constrain(&v.environment, t_next, &stages.r5, &stages.v5);
                        (on.r, on.v)
                    }
                    None => (stages.r5, stages.v5),
                }
            };
            if !(r.iter().chain(vel.iter()).all(|x| x.is_finite())
                && p.iter().all(|x| x.is_finite()))
            {
                return Err(format!(
                    "body `vehicle`: non-finite position or velocity at t = {t_next:.6} s"
                ));
            }
            let valid = r == stages.r5 && vel == stages.v5;
            s.r = r;
            s.v = vel;
            s.propellant.copy_from_slice(p);
            tc = t_next;
            // The hint is the size the controller asked for, not the closing sliver's.
            if !closing || hh >= hs {
                hs = hh * grow;
            }
            if closing {
                break valid;
            }
            if valid {
                stages.kv[0] = stages.kv[6];
                let (first, rest) = stages.flows.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
            } else {
                Self::eval(v, cfg, tc, &s.r, &s.v, &s.propellant, scratch);
                stages.kv[0] = scratch.accel;
                stages.flows[0].copy_from_slice(&scratch.sum.flows);
            }
        };
        *hint = hs.min(MAX_SUBSTEP_S);
        if last_valid {
            kept.set(t_end, |e| std::mem::swap(e, &mut stages.last));
        } else {
            kept.invalidate();
        }
        Ok(())
    }

    fn observe(&self, v: &Vehicle, cfg: &Config, t: f64) -> Observation {
        let e = self.kept(v, cfg, t);
        Observation {
            altitude_m: e.sum.air.altitude_m,
            speed_m_s: self.state.v.norm(),
            airspeed_m_s: e.sum.air.airspeed_m_s,
            mach: e.sum.air.mach,
            dynamic_pressure_pa: e.sum.air.dynamic_pressure_pa,
        }
    }

    fn propellant(&self) -> &[f64] {
        &self.state.propellant
    }

    fn restructure(&mut self, _v: &Vehicle, _cfg: &Config, _t: f64) {
        // The mass follows `cfg.bodies[0]`; nothing else of a point changes at a separation.
        self.kept.invalidate();
    }

    fn position_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.state.r, self.state.v)
    }

    fn samples(&self, v: &Vehicle, cfg: &Config, t: f64, out: &mut Vec<Sample>) {
        let s = &self.state;
        let e = self.kept(v, cfg, t);
        let att = Self::attitude(v, cfg, t);
        let c = c_bl(att[0], att[1], att[2]);
        // Point-mass rates are those of the commanded attitude (its right derivative).
        let eps = 1e-4;
        let a1 = Self::attitude(v, cfg, t + eps);
        let rates = rates_between(&c, &c_bl(a1[0], a1[1], a1[2]), eps);
        out.push(Sample::of_body(
            v,
            t,
            0,
            s.r,
            s.v,
            &quaternion_l_to_b(&c),
            rates,
            e.mass_kg,
            &e.sum,
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::rigid_body::{RigidBody, RigidEval};
    use crate::model::schema::InitialKind;

    #[test]
    fn at_zero_incidence_and_gimbal_the_point_mass_force_is_the_rigid_bodys() {
        // The paper vehicle climbing straight up at 300 m/s at sea level, its axis along the
        // air-relative velocity (α = β = 0), not turning, every stage-1 engine burning
        // unswung: the point mass's drag-only convention loses nothing here.
        let mut v = Vehicle::paper().unwrap();
        v.initial.kind = InitialKind::Free;
        v.initial.hold_down = false;
        v.initial.velocity_ned_m_s = Vector3::new(0.0, 0.0, -300.0);
        v.initial.attitude_ned_rad = Some([0.7, std::f64::consts::FRAC_PI_2, 0.0]);
        v.initial.body_rates_rad_s = Vector3::zeros();
        let mut cfg = Config::initial(&v);
        cfg.held_down = false;
        for e in cfg.engines.iter_mut().take(6) {
            e.ignited_at = Some(-1.0);
        }
        let t = 10.0;
        let rb = RigidBody::new(&v, &cfg, t);
        let s = rb.state();
        let mut e = RigidEval::default();
        RigidBody::eval(&v, &cfg, t, s, &mut e);
        assert!(e.sum.air.alpha_rad.abs() < 1e-9 && e.sum.air.beta_rad.abs() < 1e-9);
        assert!(e.sum.air.dynamic_pressure_pa > 5e4);
        let rigid = s.q * e.sum.resultant(&e.cg_m).0;

        let c = s.q.to_rotation_matrix().into_inner().transpose();
        cfg.attitude_override = Some(euler_from_c_bl(&c));
        let mut p = Eval::default();
        PointMass::eval(&v, &cfg, t, &s.r, &s.v, &s.propellant, &mut p);
        let point = PointMass::orientation(&v, &cfg, t) * p.sum.force_b();
        println!("rigid body {rigid:?}\npoint mass {point:?}");
        assert!(
            (point - rigid).norm() < 1e-9 * rigid.norm(),
            "{point:?} vs {rigid:?}"
        );
        // And the accelerations agree but for the rigid body's lever-arm terms (none here).
        let accel_rb = e.accel;
        assert!((p.accel - accel_rb).norm() < 1e-9 * accel_rb.norm());
    }
}

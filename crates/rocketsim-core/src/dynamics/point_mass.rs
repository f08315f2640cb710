//! The point-mass granularity (3-DOF): position, velocity and each tank's propellant, with the
//! attitude taken from the guidance command. RK4 at the physics step; thrust, mass flow and the
//! attitude programme are evaluated at each stage's own time, so they stay consistent inside
//! the step.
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
    /// The stages' propellant and flows, kept so that a step allocates nothing.
    stage_propellant: Vec<f64>,
    stage_flows: [Vec<f64>; 4],
}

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
            stage_propellant: Vec::new(),
            stage_flows: Default::default(),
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

    fn step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Result<(), String> {
        let PointMass {
            state: s,
            kept,
            scratch,
            stage_propellant: p,
            stage_flows: k,
            ..
        } = self;
        let n = s.propellant.len();
        for f in k.iter_mut() {
            f.resize(n, 0.0);
        }
        p.clone_from(&s.propellant);
        let (r0, v0) = (s.r, s.v);
        let mut kr = [Vector3::zeros(); 4];
        let mut kv = [Vector3::zeros(); 4];
        let fr = [0.0, 0.5, 0.5, 1.0];
        for stage in 0..4 {
            if stage == 0 {
                // The first stage is the present state's sum, kept for the events and the
                // record: it is taken, not recomputed (a fifth of a step's evaluations).
                let e = kept.get(t, |e| Self::eval(v, cfg, t, &s.r, &s.v, &s.propellant, e));
                kr[0] = v0;
                kv[0] = e.accel;
                k[0].copy_from_slice(&e.sum.flows);
                continue;
            }
            let a = h * fr[stage];
            let (r, vel) = (r0 + kr[stage - 1] * a, v0 + kv[stage - 1] * a);
            for j in 0..n {
                p[j] = s.propellant[j] + k[stage - 1][j] * h * fr[stage];
            }
            Self::eval(v, cfg, t + a, &r, &vel, p, scratch);
            kr[stage] = vel;
            kv[stage] = scratch.accel;
            k[stage].copy_from_slice(&scratch.sum.flows);
        }
        for j in 0..n {
            p[j] = s.propellant[j] + h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
        }
        let (r, vel) = if cfg.held_down {
            // On the pad the vehicle moves with the Earth; only its propellant is integrated.
            v.environment.pad_state(t + h)
        } else {
            let r = r0 + (kr[0] + kr[1] * 2.0 + kr[2] * 2.0 + kr[3]) * (h / 6.0);
            let vel = v0 + (kv[0] + kv[1] * 2.0 + kv[2] * 2.0 + kv[3]) * (h / 6.0);
            match cfg.rail(v) {
                Some(rail) => {
                    let on = rail.constrain(&v.environment, t + h, &r, &vel);
                    (on.r, on.v)
                }
                None => (r, vel),
            }
        };
        if !(r.iter().chain(vel.iter()).all(|x| x.is_finite()) && p.iter().all(|x| x.is_finite())) {
            return Err(format!(
                "body `vehicle`: non-finite position or velocity at t = {:.6} s",
                t + h
            ));
        }
        s.r = r;
        s.v = vel;
        std::mem::swap(&mut s.propellant, p);
        kept.invalidate();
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

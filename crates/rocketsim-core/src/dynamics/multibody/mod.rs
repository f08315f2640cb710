//! The multibody granularity: every segment a rapier3d-f64 rigid body, fixed impulse joints
//! between them, joints removed when a separation fires, and every spent body flying on under
//! its own forces until it reaches the ground.
//!
//! The world frame is the launch frame L (inertial). Each segment's rapier body has its origin
//! at the segment frame's origin and its own mass properties (dry structure plus its own tanks'
//! slugs). Each flying set of segments is one body for the force layer (`crate::forces`),
//! evaluated at mid-step — thrust, mass and attitude sampled there are second-order accurate
//! where start-of-step sampling is first-order (DESIGN.md §6), and so are the position and
//! velocity predicted there with the last step's accelerations for drag and gravity — and its
//! point forces and torques are applied to the segments' bodies as world forces for the step.
//!
//! A body with no joint left (a spent stage, or a vehicle of one segment) is disabled in
//! rapier's world and coasts on its own (`world::coast_lone`): rapier's substeps exist for the
//! joints, and without them its step and the corrections after it reduce to force and angular
//! acceleration held over the step, which is what the lone body is given (the spent bodies'
//! impacts moved by 2e-6 m when it was introduced; the vehicle proper's flight not at all).
//!
//! The files: `world` (rapier bookkeeping: conversions, parameters, mass properties, poses, the
//! pad, the lone bodies' coast, the ground), `assembly` (the force layer's sums applied to the
//! world), `joints` (rails, clearance, joint loads); this one holds the state and the step.
//!
//! rapier's defaults that would break a rocket (DESIGN.md §6), and what is set instead:
//! - world gravity is zero: J2 gravity is an external force on each body;
//! - rapier's gyroscopic correction (explicit, first order) is off: the gyroscopic term of
//!   Euler's equations, −ω × I·ω, is applied as a torque evaluated at mid-step;
//! - `normalized_max_linear_velocity` is `f64::MAX`: the default clamps bodies at 400 m/s;
//! - bodies cannot sleep: a coasting stage would otherwise freeze;
//! - mass properties are recomputed before forces are applied, or the lever arms would use a
//!   stale centre of mass;
//! - `num_internal_stabilization_iterations` at its default, not 0 (see `parameters`);
//! - every state is checked for NaN after each step (rapier quarantines a NaN body silently).

mod assembly;
mod joints;
mod world;

use world::{from_r, rot_from_r, rot_to_r, to_r};

use rapier3d_f64::math::{Pose, Vector as RVec};
use rapier3d_f64::prelude::{
    FixedJointBuilder, ImpulseJointHandle, ImpulseJointSet, IslandManager, PhysicsWorld,
    PrismaticJointBuilder, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SpringCoefficients,
};

use super::{Dynamics, Kept, Observation, Sensed};
use crate::forces::Config;
use crate::forces::{self, AeroLoads, AirData, ForceSum};
use crate::model::Vehicle;
use crate::model::schema::InitialKind;
use crate::na::{UnitQuaternion, Vector3};
use crate::parts::MassProperties;
use crate::record::{Impact, Sample};

/// Natural frequency of the fixed joints' constraint regularisation, rad/s (rapier's default
/// is 1e6): bolted interfaces are stiff. (The solver iterations, not this, set the drift
/// measured under load; see `parameters`.)
pub const JOINT_NATURAL_FREQUENCY_RAD_S: f64 = 1.0e8;

/// The part of the state rapier does not hold, saved with its sets for a trial step.
#[derive(Clone)]
struct Saved {
    bodies: RigidBodySet,
    joints: ImpulseJointSet,
    islands: IslandManager,
    propellant: Vec<f64>,
    landed: Vec<bool>,
    impacts: Vec<Impact>,
    sensed: SensedForces,
    drift: f64,
    last_reference: (Vector3<f64>, Vector3<f64>),
    rails: Vec<Option<ImpulseJointHandle>>,
    off_rail_at: Vec<Option<f64>>,
    separated_at: Vec<Option<f64>>,
    opened: Vec<bool>,
    min_clearance: Vec<Option<f64>>,
    window_end: Vec<Option<(f64, f64)>>,
    notices: Vec<(f64, String, String)>,
    last_accel: Vec<[Vector3<f64>; 2]>,
}

/// Forces on the vehicle proper from the last step, for its sensors.
#[derive(Debug, Clone, Copy, Default)]
struct SensedForces {
    /// Non-gravitational force on the vehicle proper, L frame, N.
    force_l: Vector3<f64>,
    /// Angular acceleration of its root segment, body axes, rad/s².
    w_dot: Vector3<f64>,
    /// Rotation of the root segment over the last step, body axes, rad.
    rotation: Vector3<f64>,
    /// How fast the centre of mass moved through the structure, stack frame, m/s.
    cg_rate: Vector3<f64>,
    /// The vehicle proper's attitude at mid-step, and the gravity applied to it over the step
    /// (the mass-weighted mean over its segments, L frame, m/s²).
    mid: (UnitQuaternion<f64>, Vector3<f64>),
    /// The mean specific force over the last step, body axes (None on the pad).
    step_specific: Option<Vector3<f64>>,
}

/// Every segment a rapier body.
pub struct Multibody {
    world: PhysicsWorld,
    /// Per segment.
    handles: Vec<RigidBodyHandle>,
    /// Per joint, while it holds.
    joints: Vec<Option<ImpulseJointHandle>>,
    /// Per joint: when its separation was commanded, s.
    separated_at: Vec<Option<f64>>,
    /// Per joint: the guide rail's prismatic joint while the child is on it.
    rails: Vec<Option<ImpulseJointHandle>>,
    /// Per joint: when the child left its rail, s.
    off_rail_at: Vec<Option<f64>>,
    joint_names: Vec<String>,
    /// Per joint: the interfaces have opened beyond the clearance envelope.
    opened: Vec<bool>,
    /// Per joint: smallest interface distance after opening, within the window, m.
    min_clearance: Vec<Option<f64>>,
    /// Per joint: interface distance (m) and opening speed (m/s) at the end of its window.
    window_end: Vec<Option<(f64, f64)>>,
    /// Per joint, while it holds: the bending moment it carried over the last step, N·m
    /// (from the Newton–Euler balance of the segments beyond it).
    bending: Vec<Option<f64>>,
    notices: Vec<(f64, String, String)>,
    propellant: Vec<f64>,
    /// Per segment: on the ground.
    landed: Vec<bool>,
    impacts: Vec<Impact>,
    /// The reference point (centre of mass at the start) in the stack frame, m.
    reference_m: Vector3<f64>,
    /// The stack's attitude standing on the pad at lift-off.
    pad_q: UnitQuaternion<f64>,
    sensed: SensedForces,
    /// Largest anchor separation of a holding joint so far, m.
    drift: f64,
    /// Position and velocity of the vehicle proper's reference point after the last step.
    last_reference: (Vector3<f64>, Vector3<f64>),
    saved: Option<Saved>,
    /// The force sum applied over the last step (reused buffers).
    applied: ForceSum,
    /// Per segment: the acceleration of its centre of mass and its angular acceleration over
    /// the last step (L frame), to predict the mid-step state the forces are evaluated at.
    last_accel: Vec<[Vector3<f64>; 2]>,
    /// Per segment: whether its body holds the mass properties of `mass_propellant`.
    mass_set: Vec<bool>,
    /// Per tank: the propellant its segment's body was last given its mass with, kg.
    mass_propellant: Vec<f64>,
    /// Per segment: the external torque about its centre of mass over the last step (L frame,
    /// N·m): the moments of the force layer's forces and its torques, without the gyroscopic
    /// term and the inertia transform of the torque rapier is handed (see `apply_forces`).
    external_torque: Vec<Vector3<f64>>,
    /// The force sums of the present state, per body of the configuration (None: landed).
    kept: Kept<Vec<Option<ForceSum>>>,
    /// Per segment: its angular acceleration over the step (L frame, rad/s²), from the
    /// torques `apply_forces` gives it, for a body that `coast_lone` advances.
    alpha_mid: Vec<Vector3<f64>>,
    /// Per segment: advanced by `coast_lone` over the step, not by rapier.
    lone: Vec<bool>,
    /// Per segment: the mass properties its body was last given (with `mass_propellant`).
    seg_mass: Vec<MassProperties>,
}
impl Multibody {
    /// The stack at the start of a run, every joint holding.
    pub fn new(v: &Vehicle, cfg: &Config, t0: f64) -> Multibody {
        let mut world = PhysicsWorld::new();
        world.gravity = RVec::ZERO;
        world.integration_parameters = Self::parameters(v.sim.dt_s);
        let propellant: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let reference_m = v.stack_mass_properties(&cfg.bodies[0], &propellant).cg_m;
        let env = &v.environment;
        let standing = super::attitude::quaternion_l_to_b(&super::initial_c_bl(v, t0));
        let (r_ref, v_ref, q, w_l) = match v.initial.kind {
            InitialKind::LaunchSite => {
                let (r, vel) = env.pad_state(t0);
                let q = crate::env::pad::earth_turn(&env.earth_rate(), t0) * standing;
                (r, vel, q, env.earth_rate())
            }
            InitialKind::Free => {
                let r = Vector3::zeros();
                let vel = env.velocity_from_ned(&r, t0, &v.initial.velocity_ned_m_s);
                (r, vel, standing, standing * v.initial.body_rates_rad_s)
            }
        };
        let mut handles = Vec::new();
        for (k, seg) in v.segments.iter().enumerate() {
            let origin = r_ref + q * (seg.origin_in_stack_m - reference_m);
            let mp = Self::segment_mass(v, k, &propellant);
            let com_world = origin + q * mp.cg_m;
            let body = RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(to_r(&origin), rot_to_r(&q)))
                .linvel(to_r(&(v_ref + w_l.cross(&(com_world - r_ref)))))
                .angvel(to_r(&w_l))
                .can_sleep(false)
                // Rapier's own gyroscopic correction is explicit Euler on each substep (first
                // order: a torque-free brick's rates 2 % off after 30 s at 10 ms, measured);
                // `apply_forces` adds −ω×Iω at mid-step instead.
                .gyroscopic_forces_enabled(false)
                .additional_mass_properties(Self::rapier_mass(&mp))
                .build();
            handles.push(world.bodies.insert(body));
        }
        let mut joints = Vec::new();
        for j in &v.joints {
            let p = &v.segments[j.parent];
            let c = &v.segments[j.child];
            // The child's frame sits at `origin_m` in the parent's: the same point in each.
            let a1 = j.at_m;
            let a2 = j.at_m - (c.origin_in_stack_m - p.origin_in_stack_m);
            let joint = FixedJointBuilder::new()
                .local_anchor1(to_r(&a1))
                .local_anchor2(to_r(&a2))
                .softness(SpringCoefficients::new(JOINT_NATURAL_FREQUENCY_RAD_S, 1.0))
                .build();
            joints.push(Some(world.impulse_joints.insert(
                handles[j.parent],
                handles[j.child],
                joint,
                true,
            )));
        }
        let n = v.segments.len();
        let nj = v.joints.len();
        let mut mb = Multibody {
            world,
            handles,
            joints,
            separated_at: vec![None; nj],
            rails: vec![None; nj],
            off_rail_at: vec![None; nj],
            joint_names: v.joints.iter().map(|j| j.name.clone()).collect(),
            opened: vec![false; nj],
            min_clearance: vec![None; nj],
            window_end: vec![None; nj],
            bending: vec![None; nj],
            notices: Vec::new(),
            propellant,
            landed: vec![false; n],
            impacts: Vec::new(),
            reference_m,
            pad_q: standing,
            sensed: SensedForces::default(),
            drift: 0.0,
            last_reference: (r_ref, v_ref),
            saved: None,
            applied: ForceSum::default(),
            last_accel: vec![[Vector3::zeros(); 2]; n],
            mass_set: vec![false; n],
            mass_propellant: vec![0.0; v.tanks.len()],
            external_torque: vec![Vector3::zeros(); n],
            kept: Kept::default(),
            alpha_mid: vec![Vector3::zeros(); n],
            lone: vec![false; n],
            // Given by `update_mass` below (`mass_set` is false until then).
            seg_mass: vec![v.segments[0].dry; n],
        };
        for k in 0..n {
            mb.update_mass(v, k);
        }
        mb.last_reference = mb.reference(v, cfg);
        mb
    }

    /// The force sums of the present state, per body (None for a body that has no mass or
    /// has landed).
    fn kept(&self, v: &Vehicle, cfg: &Config, t: f64) -> std::cell::Ref<'_, Vec<Option<ForceSum>>> {
        let refresh = |sums: &mut Vec<Option<ForceSum>>| {
            // Only the actuators moved: the same bodies, each listed again from its sum.
            for (bi, set) in cfg.bodies.iter().enumerate() {
                let root = v.root_of(set);
                let body = self.body_state(v, set, bi, self.pose(root).1, 0.0, &self.propellant);
                if let (Some(body), Some(Some(sum))) = (body, sums.get_mut(bi)) {
                    forces::resum_actuated(v, cfg, &body, t, AeroLoads::Full, sum);
                }
            }
        };
        self.kept.get_refreshed(
            t,
            |sums| {
                sums.resize(cfg.bodies.len(), None);
                sums.truncate(cfg.bodies.len());
                for (bi, set) in cfg.bodies.iter().enumerate() {
                    let root = v.root_of(set);
                    let flying = bi == 0 || !set.iter().all(|&k| self.landed[k]);
                    let body = self
                        .body_state(v, set, bi, self.pose(root).1, 0.0, &self.propellant)
                        .filter(|_| flying);
                    match (body, &mut sums[bi]) {
                        (Some(body), Some(sum)) => {
                            forces::sum(v, cfg, &body, t, AeroLoads::Full, sum);
                        }
                        (Some(body), slot) => {
                            let mut sum = ForceSum::new(v.tanks.len());
                            forces::sum(v, cfg, &body, t, AeroLoads::Full, &mut sum);
                            *slot = Some(sum);
                        }
                        (None, slot) => *slot = None,
                    }
                }
            },
            refresh,
        )
    }

    /// Total linear momentum of the bodies still flying, L frame, kg·m/s.
    pub fn momentum(&self) -> Vector3<f64> {
        self.handles
            .iter()
            .enumerate()
            .filter(|(k, _)| !self.landed[*k])
            .map(|(_, &h)| {
                let b = &self.world.bodies[h];
                from_r(b.linvel()) * b.mass()
            })
            .fold(Vector3::zeros(), |a, b| a + b)
    }

    /// Whether every separated body is on the ground.
    pub fn all_landed(&self, cfg: &Config) -> bool {
        cfg.bodies
            .iter()
            .skip(1)
            .all(|set| set.iter().all(|&k| self.landed[k]))
    }
}

impl Dynamics for Multibody {
    fn checkpoint(&mut self) {
        // Every step takes one: the buffers of the last are written over (`clone_from`), not
        // allocated and freed again (8 % of a lone body's flight, measured).
        let Some(s) = self.saved.as_mut() else {
            self.saved = Some(Saved {
                bodies: self.world.bodies.clone(),
                joints: self.world.impulse_joints.clone(),
                islands: self.world.islands.clone(),
                propellant: self.propellant.clone(),
                landed: self.landed.clone(),
                impacts: self.impacts.clone(),
                sensed: self.sensed,
                drift: self.drift,
                last_reference: self.last_reference,
                rails: self.rails.clone(),
                off_rail_at: self.off_rail_at.clone(),
                separated_at: self.separated_at.clone(),
                opened: self.opened.clone(),
                min_clearance: self.min_clearance.clone(),
                window_end: self.window_end.clone(),
                notices: self.notices.clone(),
                last_accel: self.last_accel.clone(),
            });
            return;
        };
        s.bodies.clone_from(&self.world.bodies);
        s.joints.clone_from(&self.world.impulse_joints);
        s.islands.clone_from(&self.world.islands);
        s.propellant.clone_from(&self.propellant);
        s.landed.clone_from(&self.landed);
        s.impacts.clone_from(&self.impacts);
        s.sensed = self.sensed;
        s.drift = self.drift;
        s.last_reference = self.last_reference;
        s.rails.clone_from(&self.rails);
        s.off_rail_at.clone_from(&self.off_rail_at);
        s.separated_at.clone_from(&self.separated_at);
        s.opened.clone_from(&self.opened);
        s.min_clearance.clone_from(&self.min_clearance);
        s.window_end.clone_from(&self.window_end);
        s.notices.clone_from(&self.notices);
        s.last_accel.clone_from(&self.last_accel);
    }

    fn rollback(&mut self) {
        if let Some(s) = self.saved.clone() {
            self.world.bodies = s.bodies;
            self.world.impulse_joints = s.joints;
            self.world.islands = s.islands;
            self.propellant = s.propellant;
            self.landed = s.landed;
            self.impacts = s.impacts;
            self.sensed = s.sensed;
            self.drift = s.drift;
            self.last_reference = s.last_reference;
            self.rails = s.rails;
            self.off_rail_at = s.off_rail_at;
            self.separated_at = s.separated_at;
            self.opened = s.opened;
            self.min_clearance = s.min_clearance;
            self.window_end = s.window_end;
            self.notices = s.notices;
            self.last_accel = s.last_accel;
            // The restored bodies carry the mass properties of the checkpoint: given afresh.
            self.mass_set.iter_mut().for_each(|m| *m = false);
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
        if h <= 0.0 {
            return Ok(());
        }
        let root = v.root_of(&cfg.bodies[0]);
        let w0 = from_r(self.world.bodies[self.handles[root]].angvel());
        let (_, q_start) = self.pose(root);
        let (m_start, _, momentum_start) = self.set_state(&cfg.bodies[0]);
        let start: Vec<[Vector3<f64>; 2]> = self
            .handles
            .iter()
            .map(|&hd| {
                let b = &self.world.bodies[hd];
                [from_r(b.linvel()), from_r(b.angvel())]
            })
            .collect();
        // Mass properties at mid-step (the propellant half-way through the step's burn), then
        // the forces at mid-step on them: F/m and the lever arms are second-order accurate.
        let p0 = self.propellant.clone();
        let flows = self.flows(v, cfg, t + h / 2.0);
        for ((p, p0), f) in self.propellant.iter_mut().zip(&p0).zip(&flows) {
            *p = p0 + f * h / 2.0;
        }
        for k in 0..self.handles.len() {
            self.update_mass(v, k);
        }
        let prop_mid = self.propellant.clone();
        let flows = self.apply_forces(v, cfg, t + h / 2.0, h);
        for ((p, p0), f) in self.propellant.iter_mut().zip(&p0).zip(&flows) {
            *p = p0 + f * h;
        }
        if cfg.held_down {
            self.pin(v, t + h);
        } else if h < 0.25 * v.sim.dt_s {
            // A sliver of a step (an event located inside it): rapier's joint stabilisation
            // divides the joints' residual error by the step and would kick the bodies apart
            // (measured: 12 rad/s of roll from a 1e-9 s step). Over such a sliver the joints
            // cannot move apart measurably, so each set moves as one rigid body.
            self.drift_bodies(v, cfg, h);
        } else {
            let v0: Vec<Vector3<f64>> = self
                .handles
                .iter()
                .map(|&hd| from_r(self.world.bodies[hd].linvel()))
                .collect();
            let w0: Vec<Vector3<f64>> = self
                .handles
                .iter()
                .map(|&hd| from_r(self.world.bodies[hd].angvel()))
                .collect();

            // A body with no joint left (a spent stage, a single-segment vehicle) leaves
            // rapier's world, whose substeps only the joints need, and coasts on its own.
            for k in 0..self.handles.len() {
                self.lone[k] = self.is_lone(v, cfg, k);
                if self.lone[k]
                    && let Some(b) = self.world.bodies.get_mut(self.handles[k])
                    && b.is_enabled()
                {
                    b.set_enabled(false);
                }
            }
            // With every body lone or landed rapier has nothing to step (a single-segment
            // vehicle, as NASA's check cases are): its empty step was an eighth of such a flight.
            if (0..self.handles.len()).any(|k| !self.lone[k] && !self.landed[k]) {
                self.world.integration_parameters.dt = h;
                self.world.step();
            }
            for k in 0..self.handles.len() {
                if self.lone[k] {
                    self.coast_lone(k, h);
                }
            }
            // Symplectic Euler over n substeps of s = h/n puts the position ½·Δv·s ahead of
            // the exact one for a constant force (x = x0 + v0 h + ½ a h² + ½ a h s); take it
            // back, or it accumulates to ½·a·t·s (several metres over a burn, DESIGN.md §6).
            let substeps = self
                .world
                .integration_parameters
                .num_solver_iterations
                .max(1) as f64;
            let s = h / substeps;
            for (k, &hd) in self.handles.iter().enumerate() {
                if self.landed[k] || self.lone[k] {
                    continue;
                }
                if let Some(b) = self.world.bodies.get_mut(hd) {
                    // The same for the attitude, advanced with each substep's final rate: turn
                    // it back by ½·Δω·s about the centre of mass, so that it is the integral
                    // of the rate the gyros see. And rapier turns a body by 2·atan(ω·s/2) a
                    // substep, its linearised quaternion step, not by ω·s: add the deficit
                    // about the step's mean rate (a sphere spinning at 37°/s fell 2.5e-4°
                    // behind in 30 s without it, measured; for the paper's stack it is 1e-14
                    // rad a step, so the joints do not feel it).
                    let dv = from_r(b.linvel()) - v0[k];
                    let w1 = from_r(b.angvel());
                    let dw = w1 - w0[k];
                    let com = from_r(b.center_of_mass()) - dv * (0.5 * s);
                    let q = rot_from_r(b.position().rotation);
                    let mean = (w0[k] + w1) * 0.5;
                    let rate = mean.norm();
                    let deficit = if rate > 0.0 {
                        mean * ((rate * h - 2.0 * substeps * (rate * s / 2.0).atan()) / rate)
                    } else {
                        Vector3::zeros()
                    };
                    let q_new = UnitQuaternion::from_scaled_axis(deficit - dw * (0.5 * s)) * q;
                    let origin = com - q_new * from_r(b.local_center_of_mass());
                    b.set_position(Pose::from_parts(to_r(&origin), rot_to_r(&q_new)), false);
                }
            }
            self.joint_moments(v, h, &prop_mid, &v0, &w0);
        }
        if !cfg.held_down {
            self.hold_on_rail(v, cfg, t + h);
        }
        for k in 0..self.handles.len() {
            self.update_mass(v, k);
        }
        for (k, seg) in v.segments.iter().enumerate() {
            let b = &self.world.bodies[self.handles[k]];
            let p = b.position();
            let finite = [
                p.translation.x,
                p.translation.y,
                p.translation.z,
                p.rotation.w,
                b.linvel().x,
                b.linvel().y,
                b.linvel().z,
                b.angvel().x,
                b.angvel().y,
                b.angvel().z,
            ]
            .iter()
            .all(|x| x.is_finite());
            if !finite {
                return Err(format!(
                    "body `{}`: non-finite position, attitude or velocity at t = {:.6} s",
                    seg.name,
                    t + h
                ));
            }
        }
        for (k, &hd) in self.handles.iter().enumerate() {
            if !self.landed[k] {
                let b = &self.world.bodies[hd];
                self.last_accel[k] = [
                    (from_r(b.linvel()) - start[k][0]) / h,
                    (from_r(b.angvel()) - start[k][1]) / h,
                ];
            }
        }
        let (_, q) = self.pose(root);
        self.sensed.rotation = (q_start.inverse() * q).scaled_axis();
        // The accelerometers' truth: the change of the vehicle proper's momentum velocity over
        // the step less the gravity applied. It is the applied force over the mass but for the
        // propellant leaving each segment with that segment's velocity (Σ ṁ_k (v_k − v_cg)/m,
        // with the stack turning), which F/m alone leaves out: 3e-5 m/s a step in the pitch-over.
        let (q_mid, g_mid) = self.sensed.mid;
        let (m1, _, p1) = self.set_state(&cfg.bodies[0]);
        self.sensed.step_specific = (!cfg.held_down && m_start > 0.0 && m1 > 0.0)
            .then(|| q_mid.inverse() * ((p1 / m1 - momentum_start / m_start) / h - g_mid));
        let w1 = from_r(self.world.bodies[self.handles[root]].angvel());
        self.sensed.w_dot = q.inverse() * ((w1 - w0) / h);
        self.drift = self.drift.max(self.joint_drift());
        self.leave_rails(v, t + h);
        self.check_clearance(v, t + h);
        self.land(v, cfg, t + h);
        self.last_reference = self.reference(v, cfg);
        self.kept.invalidate();
        Ok(())
    }

    fn observe(&self, v: &Vehicle, cfg: &Config, t: f64) -> Observation {
        let (m, _, p) = self.set_state(&cfg.bodies[0]);
        // The air data alone, as the force sum would find it at this state (JSBSim's
        // `LoadInputs`): the events ask for it at both ends of every step, and no step of
        // the multibody reuses a sum of its present state, so a whole sum per body here was
        // a tenth of a flight's instructions spent for four numbers.
        let set = &cfg.bodies[0];
        let root = v.root_of(set);
        let air = self
            .body_state(v, set, 0, self.pose(root).1, 0.0, &self.propellant)
            .map(|b| AirData::at(&v.environment, &b.r_cg, &b.v_cg, &b.q, t))
            .unwrap_or_default();
        Observation {
            altitude_m: air.altitude_m,
            speed_m_s: if m > 0.0 { (p / m).norm() } else { 0.0 },
            airspeed_m_s: air.airspeed_m_s,
            mach: air.mach,
            dynamic_pressure_pa: air.dynamic_pressure_pa,
        }
    }

    fn propellant(&self) -> &[f64] {
        &self.propellant
    }

    fn restructure(&mut self, v: &Vehicle, cfg: &Config, t: f64) {
        // Remove the joints the separation let go; a guide rail takes over from its joint as a
        // prismatic joint along the rail (from the child's present place to the rail's end).
        for (j, active) in cfg.joint_active.iter().enumerate() {
            if !active && let Some(h) = self.joints[j].take() {
                self.world.impulse_joints.remove(h, true);
                self.separated_at[j] = Some(t);
                let jd = &v.joints[j];
                if let Some((axis, length)) = jd.rail {
                    let p = &v.segments[jd.parent];
                    let c = &v.segments[jd.child];
                    let a1 = jd.at_m;
                    let a2 = jd.at_m - (c.origin_in_stack_m - p.origin_in_stack_m);
                    let rail = PrismaticJointBuilder::new(to_r(&axis))
                        .local_anchor1(to_r(&a1))
                        .local_anchor2(to_r(&a2))
                        .limits([0.0, length])
                        .softness(SpringCoefficients::new(JOINT_NATURAL_FREQUENCY_RAD_S, 1.0))
                        .build();
                    self.rails[j] = Some(self.world.impulse_joints.insert(
                        self.handles[jd.parent],
                        self.handles[jd.child],
                        rail,
                        true,
                    ));
                }
            }
        }
        self.last_reference = self.reference(v, cfg);
        self.kept.invalidate();
    }

    fn samples(&self, v: &Vehicle, cfg: &Config, t: f64, out: &mut Vec<Sample>) {
        let sums = self.kept(v, cfg, t);
        for (bi, set) in cfg.bodies.iter().enumerate() {
            if bi > 0 && set.iter().all(|&k| self.landed[k]) {
                continue;
            }
            let Some(Some(sum)) = sums.get(bi) else {
                continue;
            };
            let (m, cg, p) = self.set_state(set);
            let root = v.root_of(set);
            let (_, q) = self.pose(root);
            let (pos, vel) = if bi == 0 {
                self.reference(v, cfg)
            } else {
                (cg, p / m)
            };
            let w_b = q.inverse() * from_r(self.world.bodies[self.handles[root]].angvel());
            out.push(Sample::of_body(v, t, bi, pos, vel, &q, w_b, m, sum));
        }
    }

    fn sensed(&self, v: &Vehicle, cfg: &Config, t: f64) -> Option<Sensed> {
        let set = &cfg.bodies[0];
        let root = v.root_of(set);
        let (_, q) = self.pose(root);
        let (m, cg_l, _) = self.set_state(set);
        let (r, vel) = self.reference(v, cfg);
        let w_b = q.inverse() * from_r(self.world.bodies[self.handles[root]].angvel());
        // The centre of mass in the stack frame, through the root's pose.
        let (o, _) = self.pose(root);
        let cg_m = v.segments[root].origin_in_stack_m + q.inverse() * (cg_l - o);
        let specific = if cfg.held_down {
            crate::env::pad::pad_specific_force(&v.environment, &r, &q)
        } else if let Some(rail) = cfg.rail(v) {
            let applied = if m > 0.0 {
                q.inverse() * self.sensed.force_l / m
            } else {
                Vector3::zeros()
            };
            rail.specific_force_b(&v.environment, t, &r, &vel, &q, &applied)
        } else if m > 0.0 {
            q.inverse() * self.sensed.force_l / m
        } else {
            Vector3::zeros()
        };
        Some(Sensed {
            t_s: t,
            r,
            v: vel,
            q,
            rate_b: w_b,
            rate_dot_b: if cfg.held_down || cfg.rail(v).is_some() {
                Vector3::zeros()
            } else {
                self.sensed.w_dot
            },
            specific_force_b: specific,
            cg_m,
            cg_rate_m_s: self.sensed.cg_rate,
            reference_m: self.reference_m,
            step_rotation_b: Some(self.sensed.rotation),
            step_specific_force_b: if cfg.held_down || cfg.rail(v).is_some() {
                None
            } else {
                self.sensed.step_specific
            },
        })
    }

    fn position_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.last_reference
    }

    fn spent_bodies_flying(&self, cfg: &Config) -> bool {
        !self.all_landed(cfg)
    }

    fn impacts(&self) -> &[Impact] {
        &self.impacts
    }

    fn joint_loads(&self) -> Vec<Option<[f64; 3]>> {
        self.loads()
    }

    fn diagnostics(&self) -> Vec<(String, f64)> {
        let mut d = vec![("max_joint_drift_m".to_string(), self.drift)];
        for (j, t) in self.off_rail_at.iter().enumerate() {
            if let Some(t) = t {
                d.push((format!("{}_off_rail_s", self.joint_names[j]), *t));
            }
        }
        for (j, c) in self.min_clearance.iter().enumerate() {
            if let Some(c) = c {
                d.push((format!("{}_min_clearance_m", self.joint_names[j]), *c));
            }
        }
        for (j, w) in self.window_end.iter().enumerate() {
            if let Some((dist, speed)) = w {
                let n = &self.joint_names[j];
                d.push((format!("{n}_clearance_at_window_end_m"), *dist));
                d.push((format!("{n}_opening_speed_at_window_end_m_s"), *speed));
            }
        }
        d
    }

    fn take_notices(&mut self) -> Vec<(f64, String, String)> {
        std::mem::take(&mut self.notices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::rigid_body::{RigidBody, RigidEval};

    /// The paper vehicle in free flight at sea level 10 s into stage 1: climbing at 300 m/s
    /// with the air coming from below and the left (α, β of a few degrees), turning, every
    /// stage-1 engine burning and swung, the reaction control pushing — a state with every
    /// kind of force of the layer on the seven-segment stack.
    fn flying_stack() -> (Vehicle, Config, f64) {
        let mut v = Vehicle::paper().unwrap();
        v.initial.kind = InitialKind::Free;
        v.initial.hold_down = false;
        v.initial.velocity_ned_m_s = Vector3::new(40.0, -25.0, -300.0);
        v.initial.attitude_ned_rad = Some([0.3, 1.35, 0.1]);
        v.initial.body_rates_rad_s = Vector3::new(0.02, -0.03, 0.05);
        let mut cfg = Config::initial(&v);
        cfg.held_down = false;
        for (i, e) in cfg.engines.iter_mut().enumerate().take(6) {
            e.ignited_at = Some(-1.0);
            cfg.gimbal_rad[i] = [0.01 * (i as f64 - 2.5), -0.004 * i as f64];
        }
        cfg.rcs_torque_n_m = Vector3::new(500.0, -2000.0, 3000.0);
        (v, cfg, 10.0)
    }

    #[test]
    fn the_rigid_body_resultant_is_the_multibody_point_forces_summed_about_the_cg() {
        let (v, cfg, t) = flying_stack();
        let rb = RigidBody::new(&v, &cfg, t);
        let mut e = RigidEval::default();
        RigidBody::eval(&v, &cfg, t, rb.state(), &mut e);
        let q = rb.state().q;
        let (f_b, m_b) = e.sum.resultant(&e.cg_m);
        let (force, moment) = (q * f_b, q * m_b);
        // Every kind of force is in the sum.
        let has = |s: &dyn Fn(&crate::forces::Source) -> bool| {
            e.sum.forces.iter().any(|f| s(&f.source)) || e.sum.torques.iter().any(|t| s(&t.source))
        };
        use crate::forces::Source;
        assert!(has(&|s| matches!(s, Source::Engine(_))) && has(&|s| matches!(s, Source::Aero(_))));
        assert!(has(&|s| *s == Source::Rcs) && has(&|s| *s == Source::InertiaRate));
        assert!(e.sum.air.alpha_rad.abs() > 0.01 && e.sum.air.beta_rad.abs() > 0.01);

        // The multibody applies the same sum at its points, one rapier body per segment; its
        // non-gravitational force and moment about the stack's centre of mass, summed over the
        // bodies, is the rigid body's resultant.
        let mut mb = Multibody::new(&v, &cfg, t);
        mb.apply_forces(&v, &cfg, t, 0.0);
        let (_, cg, _) = mb.set_state(&cfg.bodies[0]);
        let (mut f_mb, mut m_mb) = (Vector3::zeros(), Vector3::zeros());
        for &k in &cfg.bodies[0] {
            let b = &mb.world.bodies[mb.handles[k]];
            let com = from_r(b.center_of_mass());
            let f = from_r(b.user_force()) - forces::gravity(&v.environment, &com) * b.mass();
            f_mb += f;
            m_mb += mb.external_torque[k] + (com - cg).cross(&f);
        }
        println!("rigid body  F {force:?} M {moment:?}\nmultibody   F {f_mb:?} M {m_mb:?}");
        assert!(
            (f_mb - force).norm() <= 1e-12 * force.norm(),
            "{f_mb:?} vs {force:?}"
        );
        assert!(
            (m_mb - moment).norm() <= 1e-12 * moment.norm(),
            "{m_mb:?} vs {moment:?}"
        );
    }

    #[test]
    fn a_body_that_goes_nan_stops_the_step_with_its_name() {
        // rapier quarantines a NaN body silently; the granularity must say which one failed.
        let v = Vehicle::paper().unwrap();
        let mut cfg = Config::initial(&v);
        cfg.held_down = false;
        let mut mb = Multibody::new(&v, &cfg, 0.0);
        mb.step(&v, &cfg, 0.0, 0.01).unwrap();
        let k = v
            .segments
            .iter()
            .position(|s| s.name == "booster_3")
            .unwrap();
        mb.world.bodies[mb.handles[k]].set_linvel(RVec::new(f64::NAN, 0.0, 0.0), true);
        let e = mb.step(&v, &cfg, 0.01, 0.01).unwrap_err();
        assert!(e.contains("booster_3") && e.contains("non-finite"), "{e}");
    }
}

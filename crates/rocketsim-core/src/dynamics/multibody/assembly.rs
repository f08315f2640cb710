//! The force layer's sums applied to the world: each flying set of segments is one body for
//! `crate::forces`, whose point forces and torques go to the rapier bodies of the segments they
//! act on, with gravity on every segment at its own centre of mass.

use super::Multibody;
use super::world::{from_r, rot_from_r, to_r};
use crate::forces::Config;
use crate::forces::{self, AeroLoads, BodyState, propulsion};
use crate::model::Vehicle;
use crate::na::{Unit, UnitQuaternion, Vector3};

impl Multibody {
    /// The kinematic state of the set of segments `set` (body `bi` of the configuration) for
    /// the force layer, with the attitude `q` of its root, predicted `ahead` seconds on with the
    /// accelerations of the last step (the mid-step state, where forces that depend on the
    /// position and velocity — drag, gravity — are second-order accurate; the state itself at 0).
    pub(super) fn body_state<'a>(
        &self,
        v: &Vehicle,
        set: &'a [usize],
        bi: usize,
        q: UnitQuaternion<f64>,
        ahead: f64,
        propellant: &'a [f64],
    ) -> Option<BodyState<'a>> {
        let (m, cg, p) = self.set_state(set);
        if m <= 0.0 {
            return None;
        }
        let accel = set
            .iter()
            .map(|&k| self.last_accel[k][0] * self.world.bodies[self.handles[k]].mass())
            .sum::<Vector3<f64>>()
            / m;
        let v_cg = p / m;
        let root = v.root_of(set);
        let (mass_kg, cg_m) = v.stack_mass_center(set, propellant);
        let w = from_r(self.world.bodies[self.handles[root]].angvel())
            + self.last_accel[root][1] * ahead;
        Some(BodyState {
            segments: set,
            root,
            proper: bi == 0,
            r_cg: cg + v_cg * ahead + accel * (0.5 * ahead * ahead),
            v_cg: v_cg + accel * ahead,
            q,
            w_b: q.inverse_transform_vector(&w),
            cg_m,
            mass_kg,
            propellant,
            stack: None,
        })
    }

    /// Forces at time `t` on every flying body, applied for the coming step of `h`; returns
    /// the propellant flows.
    ///
    /// The segments of a jointed set are one structure for the force layer: they all take the
    /// root's attitude (the joints' own compliance is a numerical regularisation, and turning
    /// each engine with its segment's micro-radian deflection put a roll torque of a few N·m
    /// on the four-booster stack, measured). That attitude is advanced to mid-step: rapier
    /// holds world forces over its substeps, and body-fixed forces held in L act on average at
    /// the mid-step attitude, their direction and their lever arm about the centre of mass both
    /// turning with the body. Rapier takes the moment about the centre of mass at the start of
    /// the step, so each point of application is placed from that centre of mass with the
    /// mid-step attitude (placing it from the segment origin at the start with the mid-step
    /// attitude put the lever arm ½·ω·h×(origin → CoM) off, a moment of the order of thrust ×
    /// metres × ω·h that held the stage-2 pitch-over 0.008° away from the rigid body at 10 ms).
    pub(super) fn apply_forces(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Vec<f64> {
        let env = &v.environment;
        let mut flows = vec![0.0; v.tanks.len()];
        let mut nongrav_body0 = Vector3::zeros();
        for k in 0..self.handles.len() {
            if let Some(b) = self.world.bodies.get_mut(self.handles[k]) {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        let mut sum = std::mem::take(&mut self.applied);
        for (bi, set) in cfg.bodies.iter().enumerate() {
            if set.iter().all(|&k| self.landed[k]) {
                continue;
            }
            let root = v.root_of(set);
            let (_, q_root) = self.pose(root);
            let w_root = from_r(self.world.bodies[self.handles[root]].angvel());
            let turn = match Unit::try_new(w_root, 0.0) {
                Some(axis) => UnitQuaternion::from_axis_angle(&axis, w_root.norm() * h / 2.0),
                None => UnitQuaternion::identity(),
            };
            let q_mid = turn * q_root;
            let Some(body) = self.body_state(v, set, bi, q_mid, h / 2.0, &self.propellant) else {
                continue;
            };
            forces::sum(v, cfg, &body, t, AeroLoads::Full, &mut sum);
            if bi == 0 {
                self.sensed.cg_rate = sum.cg_rate_m_s;
            }
            for (f, total) in sum.flows.iter().zip(flows.iter_mut()) {
                *total += f;
            }
            for f in &sum.forces {
                let Some(b) = self.world.bodies.get_mut(self.handles[f.segment]) else {
                    continue;
                };
                let local = f.at_m - v.segments[f.segment].origin_in_stack_m;
                let at =
                    from_r(b.center_of_mass()) + q_mid * (local - from_r(b.local_center_of_mass()));
                let force = q_mid * f.force_b;
                b.add_force_at_point(to_r(&force), to_r(&at), true);
                if bi == 0 {
                    nongrav_body0 += force;
                }
            }
            for tq in &sum.torques {
                if let Some(b) = self.world.bodies.get_mut(self.handles[tq.segment]) {
                    b.add_torque(to_r(&(q_mid * tq.torque_b)), true);
                }
            }
            let half = h / 2.0;
            let mut weight = Vector3::zeros();
            let mut mass = 0.0;
            for &k in set {
                let [a, alpha] = self.last_accel[k];
                let inertia = self.segment_mass_at(v, k, &self.propellant).inertia_kg_m2;
                let Some(b) = self.world.bodies.get_mut(self.handles[k]) else {
                    continue;
                };
                // Gravity on every segment at its own centre of mass at mid-step.
                let com = from_r(b.center_of_mass())
                    + from_r(b.linvel()) * half
                    + a * (0.5 * half * half);
                let g = forces::gravity(env, &com);
                b.add_force(to_r(&(g * b.mass())), true);
                weight += g * b.mass();
                mass += b.mass();
                // Euler's gyroscopic term −ω × I·ω at the mid-step rate and attitude, held
                // over the step like the forces (second order where rapier's explicit
                // per-substep correction is first order).
                let w = from_r(b.angvel());
                let w_mid = w + alpha * half;
                let own_mid = match Unit::try_new(w, 0.0) {
                    Some(axis) => UnitQuaternion::from_axis_angle(&axis, w.norm() * half),
                    None => UnitQuaternion::identity(),
                } * rot_from_r(b.position().rotation);
                let r = own_mid.to_rotation_matrix().into_inner();
                let i_mid = r * inertia * r.transpose();
                let external = from_r(b.user_torque());
                let gyroscopic = -w_mid.cross(&(i_mid * w_mid));
                // Rapier turns the torque into an angular acceleration with the world inertia
                // at the start of the step; the mid-step one is the second-order choice, so the
                // torque handed over is I_start·I_mid⁻¹·(τ − ω × I·ω).
                let r0 = rot_from_r(b.position().rotation)
                    .to_rotation_matrix()
                    .into_inner();
                let i_start = r0 * inertia * r0.transpose();
                let inv_mid = i_mid.try_inverse();
                let torque = inv_mid.map_or(external + gyroscopic, |inv| {
                    i_start * inv * (external + gyroscopic)
                });
                // A body with no joint is not given to rapier (`coast_lone`): it turns with
                // this angular acceleration over the step.
                self.alpha_mid[k] =
                    inv_mid.map_or(Vector3::zeros(), |inv| inv * (external + gyroscopic));
                b.reset_torques(true);
                b.add_torque(to_r(&torque), true);
                self.external_torque[k] = external;
            }
            if bi == 0 && mass > 0.0 {
                self.sensed.mid = (q_mid, weight / mass);
            }
        }
        self.applied = sum;
        self.sensed.force_l = nongrav_body0;
        flows
    }

    /// Propellant flows at time `t`, kg/s (negative: draining).
    pub(super) fn flows(&self, v: &Vehicle, cfg: &Config, t: f64) -> Vec<f64> {
        let env = &v.environment;
        let mut flows = vec![0.0; v.tanks.len()];
        for set in &cfg.bodies {
            let (m, cg, _) = self.set_state(set);
            if m <= 0.0 {
                continue;
            }
            let air = env.air(env.altitude(&cg, t));
            for (i, out) in propulsion::burning(v, cfg, set, t, air.pressure_pa) {
                flows[v.engines[i].tank] -= out.mass_flow_kg_s;
            }
        }
        flows
    }
}

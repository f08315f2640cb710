//! The rapier world of the multibody: conversions between nalgebra and rapier's types, the
//! integration parameters, each segment's mass properties, poses and set states, the pad's
//! hold, the sliver step without the joint solver, and the ground.

use rapier3d_f64::math::{Pose, Rotation, Vector as RVec};
use rapier3d_f64::prelude::{IntegrationParameters, MassProperties as RMass};

use super::Multibody;
use crate::forces::Config;
use crate::model::Vehicle;
use crate::na::{Matrix3, Quaternion, Unit, UnitQuaternion, Vector3};
use crate::parts::MassProperties;
use crate::record::Impact;

pub(super) fn to_r(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x, v.y, v.z)
}

pub(super) fn from_r(v: RVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(super) fn rot_to_r(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

pub(super) fn rot_from_r(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z))
}

impl Multibody {
    /// rapier's integration parameters the multibody steps a world with at the step `dt` (s):
    /// public so that a standalone rapier run (`examples/rapier_floor.rs`) is the same solver.
    pub fn parameters(dt: f64) -> IntegrationParameters {
        IntegrationParameters {
            dt,
            // No 400 m/s clamp (the default): a rocket flies at km/s.
            normalized_max_linear_velocity: f64::MAX,
            // Four substeps keep the fixed joints of a 7-body stack within 2e-4 m at 10 ms.
            // `num_internal_stabilization_iterations` stays at its default: DESIGN.md §6
            // measured better angular-momentum conservation with 0 on a single body, but with 0
            // the paper's seven-segment stack diverged in roll within a second of free flight
            // (measured): the stabilization pass is what holds the fixed joints together.
            num_solver_iterations: 4,
            // Four PGS iterations per substep: with rapier's one, the joints lagged 7.5 mm
            // behind the 5 g load at the end of stage 1 (measured); with four, 0.8 mm, at the
            // same cost per flight.
            num_internal_pgs_iterations: 4,
            // No colliders, so nothing for continuous collision detection to find: rapier's
            // CCD pass still ran every step (5 % of its step, measured), with the same result.
            max_ccd_substeps: 0,
            ..IntegrationParameters::default()
        }
    }

    /// Mass properties of segment `k` alone, in its own frame.
    pub(super) fn segment_mass(v: &Vehicle, k: usize, prop: &[f64]) -> MassProperties {
        v.segment_mass_properties(k, prop)
    }

    /// rapier's mass properties of `m` (its inertia diagonalised by rapier): public so that
    /// a standalone rapier run (`examples/rapier_floor.rs`) gives its bodies the same.
    pub fn rapier_mass(m: &MassProperties) -> RMass {
        let i = &m.inertia_kg_m2;
        let mat = rapier3d_f64::math::Matrix::from_cols(
            to_r(&i.column(0).into_owned()),
            to_r(&i.column(1).into_owned()),
            to_r(&i.column(2).into_owned()),
        );
        RMass::with_inertia_matrix(to_r(&m.cg_m), m.mass_kg, mat)
    }

    /// Puts segment `k`'s current mass properties into its body and makes them take effect now.
    /// A segment whose tanks hold what they held when its body was last given its mass keeps
    /// it: rapier's recomputation (an eigen-decomposition of the inertia) was 7 % of a
    /// multibody flight, mostly for segments that do not burn.
    pub(super) fn update_mass(&mut self, v: &Vehicle, k: usize) {
        let unchanged = self.mass_set[k]
            && v.tanks
                .iter()
                .enumerate()
                .filter(|(_, tank)| tank.segment == k)
                .all(|(i, _)| self.mass_propellant[i] == self.propellant[i]);
        if unchanged {
            return;
        }
        for (i, tank) in v.tanks.iter().enumerate() {
            if tank.segment == k {
                self.mass_propellant[i] = self.propellant[i];
            }
        }
        self.mass_set[k] = true;
        let mp = Self::segment_mass(v, k, &self.propellant);
        self.seg_mass[k] = mp;
        // A lone body is not stepped by rapier, which then needs only its mass and centre of
        // mass (its inertia is the segment's own, `coast_lone`): rapier's diagonalisation of
        // the inertia (5 % of a burning lone body's flight, measured) is skipped.
        let given = if self.lone[k] {
            RMass::new(to_r(&mp.cg_m), mp.mass_kg, RVec::ONE)
        } else {
            Self::rapier_mass(&mp)
        };
        let colliders = &self.world.colliders;
        if let Some(b) = self.world.bodies.get_mut(self.handles[k]) {
            b.set_additional_mass_properties(given, true);
            b.recompute_mass_properties_from_colliders(colliders);
        }
    }

    /// Mass properties of segment `k` with the propellant `prop`: the ones its body was last
    /// given if its tanks hold what they held then (the same numbers, not summed again: the
    /// step asks for them per segment three times), else computed.
    pub(super) fn segment_mass_at(&self, v: &Vehicle, k: usize, prop: &[f64]) -> MassProperties {
        let same = self.mass_set[k]
            && v.segments[k].mass_table.is_none()
            && v.tanks
                .iter()
                .enumerate()
                .filter(|(_, tank)| tank.segment == k)
                .all(|(i, _)| self.mass_propellant[i] == prop[i]);
        if same {
            self.seg_mass[k]
        } else {
            Self::segment_mass(v, k, prop)
        }
    }

    pub(super) fn pose(&self, k: usize) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let b = &self.world.bodies[self.handles[k]];
        let p = b.position();
        (from_r(p.translation), rot_from_r(p.rotation))
    }

    /// Mass, centre of mass and momentum of a set of segments (L frame).
    pub(super) fn set_state(&self, set: &[usize]) -> (f64, Vector3<f64>, Vector3<f64>) {
        let (mut m, mut c, mut p) = (0.0, Vector3::zeros(), Vector3::zeros());
        for &k in set {
            let b = &self.world.bodies[self.handles[k]];
            let mk = b.mass();
            m += mk;
            c += from_r(b.center_of_mass()) * mk;
            p += from_r(b.linvel()) * mk;
        }
        if m > 0.0 { (m, c / m, p) } else { (0.0, c, p) }
    }

    /// Position and velocity (L) of the vehicle proper's reference point.
    pub(super) fn reference(&self, v: &Vehicle, cfg: &Config) -> (Vector3<f64>, Vector3<f64>) {
        let root = v.root_of(&cfg.bodies[0]);
        let (o, q) = self.pose(root);
        let local = self.reference_m - v.segments[root].origin_in_stack_m;
        let p = o + q * local;
        let b = &self.world.bodies[self.handles[root]];
        (p, from_r(b.velocity_at_point(to_r(&p))))
    }

    /// Advances every flying set of segments by `h` under the forces already applied, without
    /// the joint solver (for sub-steps far shorter than the physics step): each set moves as
    /// the rigid body it is over so short a time — the acceleration of its centre of mass and
    /// its angular acceleration from its resultant and Euler's equations — each body keeping
    /// its own small motion relative to the others. (Each body drifting under its own forces
    /// alone, the core spun up at 0.3 rad/s² for 0.4 µs under the moments its joints hold
    /// back, and its IMU read that as 3.7 m/s² for the next step, measured.)
    pub(super) fn drift_bodies(&mut self, v: &Vehicle, cfg: &Config, h: f64) {
        for set in &cfg.bodies {
            if set.iter().all(|&k| self.landed[k]) {
                continue;
            }
            let (m, cg, _) = self.set_state(set);
            if m <= 0.0 {
                continue;
            }
            // The set's resultant (external forces and torques, gravity in the forces), its
            // inertia about its centre of mass and its rate (mass-weighted: the joints'
            // compliance gives each body a slightly different one).
            let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
            let (mut inertia, mut momentum) = (Matrix3::zeros(), Vector3::zeros());
            for &k in set {
                let b = &self.world.bodies[self.handles[k]];
                let f = from_r(b.user_force());
                let d = from_r(b.center_of_mass()) - cg;
                force += f;
                torque += self.external_torque[k] + d.cross(&f);
                let r = rot_from_r(b.position().rotation)
                    .to_rotation_matrix()
                    .into_inner();
                let i_k =
                    r * self.segment_mass_at(v, k, &self.propellant).inertia_kg_m2 * r.transpose();
                inertia +=
                    i_k + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass();
                momentum += i_k * from_r(b.angvel()) + d.cross(&(from_r(b.linvel()) * b.mass()));
            }
            let Some(inverse) = inertia.try_inverse() else {
                continue;
            };
            let w = inverse * momentum;
            let a = force / m;
            let w_dot = inverse * (torque - w.cross(&(inertia * w)));
            for &k in set {
                let mp = self.segment_mass_at(v, k, &self.propellant);
                let Some(b) = self.world.bodies.get_mut(self.handles[k]) else {
                    continue;
                };
                let d = from_r(b.center_of_mass()) - cg;
                let (v_old, w_old) = (from_r(b.linvel()), from_r(b.angvel()));
                let vel = v_old + (a + w_dot.cross(&d) + w.cross(&w.cross(&d))) * h;
                let w_new = w_old + w_dot * h;
                // The mean of the rates over the sliver: exact for a constant acceleration
                // (the end rate alone put a falling body ½·g·h² low, and a crossing located
                // in the sliver 2e-5 s early at 77 m/s, measured).
                let com = from_r(b.center_of_mass()) + (v_old + vel) * (0.5 * h);
                let w_mean = (w_old + w_new) * 0.5;
                let q = rot_from_r(b.position().rotation);
                let q_new = match Unit::try_new(w_mean, 0.0) {
                    Some(axis) => UnitQuaternion::from_axis_angle(&axis, w_mean.norm() * h) * q,
                    None => q,
                };
                let origin = com - q_new * mp.cg_m;
                b.set_position(Pose::from_parts(to_r(&origin), rot_to_r(&q_new)), true);
                b.set_linvel(to_r(&vel), true);
                b.set_angvel(to_r(&w_new), true);
            }
        }
    }

    /// Whether segment `k` is a body of its own: flying, with no holding joint or guide rail to
    /// another, and not the vehicle proper on the pad or its launch rail.
    pub(super) fn is_lone(&self, v: &Vehicle, cfg: &Config, k: usize) -> bool {
        if self.landed[k] {
            return false;
        }
        let jointed = v.joints.iter().enumerate().any(|(j, jd)| {
            (jd.parent == k || jd.child == k)
                && (self.joints[j].is_some() || self.rails[j].is_some())
        });
        let held = (cfg.held_down || cfg.rail(v).is_some()) && cfg.bodies[0].contains(&k);
        !jointed && !held
    }

    /// Advances a body with no joint over the step `h` under the forces `apply_forces` gave
    /// it: what rapier's step and the corrections after it (`Dynamics::step`) give such a
    /// body, without rapier's four substeps, which only its joints need. Force and angular
    /// acceleration are held over the step (as rapier holds them), so the velocity changes by
    /// F/m·h, the centre of mass moves by the mean velocity (x0 + v0·h + ½·a·h², which the
    /// substeps reach only after their correction), and the attitude turns by the mean rate.
    pub(super) fn coast_lone(&mut self, k: usize, h: f64) {
        let alpha = self.alpha_mid[k];
        let Some(b) = self.world.bodies.get_mut(self.handles[k]) else {
            return;
        };
        let m = b.mass();
        if m <= 0.0 {
            return;
        }
        let (v0, w0) = (from_r(b.linvel()), from_r(b.angvel()));
        let v1 = v0 + from_r(b.user_force()) * (h / m);
        let w1 = w0 + alpha * h;
        let com = from_r(b.center_of_mass()) + (v0 + v1) * (0.5 * h);
        let q = UnitQuaternion::from_scaled_axis((w0 + w1) * (0.5 * h))
            * rot_from_r(b.position().rotation);
        let origin = com - q * from_r(b.local_center_of_mass());
        b.set_position(Pose::from_parts(to_r(&origin), rot_to_r(&q)), false);
        b.set_linvel(to_r(&v1), false);
        b.set_angvel(to_r(&w1), false);
    }

    /// Pins the stack to the pad (held down): every segment turns with the Earth.
    pub(super) fn pin(&mut self, v: &Vehicle, t: f64) {
        let env = &v.environment;
        let (r_ref, v_ref) = env.pad_state(t);
        let q = crate::env::pad::earth_turn(&env.earth_rate(), t) * self.pad_q;
        let all: Vec<usize> = (0..v.segments.len()).collect();
        self.hold_stack(v, &all, &r_ref, &v_ref, &q);
    }

    /// On the launch rail: the stack projected onto the rail (`forces::launch_rail`) from
    /// where the free step took its reference point.
    pub(super) fn hold_on_rail(&mut self, v: &Vehicle, cfg: &Config, t: f64) {
        let Some(rail) = cfg.rail(v) else {
            return;
        };
        let (r, vel) = self.reference(v, cfg);
        let on = rail.constrain(&v.environment, t, &r, &vel);
        // The vehicle proper only: a body let go on the rail flies free.
        self.hold_stack(v, &cfg.bodies[0], &on.r, &on.v, &on.q);
    }

    /// The `segments` moved as one body turning with the Earth, its reference point at
    /// `r_ref` moving at `v_ref` (L), attitude `q`.
    fn hold_stack(
        &mut self,
        v: &Vehicle,
        segments: &[usize],
        r_ref: &Vector3<f64>,
        v_ref: &Vector3<f64>,
        q: &UnitQuaternion<f64>,
    ) {
        let (r_ref, v_ref, q) = (*r_ref, *v_ref, *q);
        let we = v.environment.earth_rate();
        for &k in segments {
            let origin = r_ref + q * (v.segments[k].origin_in_stack_m - self.reference_m);
            let h = self.handles[k];
            if let Some(b) = self.world.bodies.get_mut(h) {
                b.set_position(Pose::from_parts(to_r(&origin), rot_to_r(&q)), true);
                let com = from_r(b.center_of_mass());
                b.set_linvel(to_r(&(v_ref + we.cross(&(com - r_ref)))), true);
                b.set_angvel(to_r(&we), true);
            }
        }
    }

    /// Bodies whose centre of mass fell below the ground: record the impact, stop them.
    pub(super) fn land(&mut self, v: &Vehicle, cfg: &Config, t: f64) {
        for (bi, set) in cfg.bodies.iter().enumerate().skip(1) {
            if set.iter().all(|&k| self.landed[k]) {
                continue;
            }
            let (m, cg, p) = self.set_state(set);
            if m <= 0.0 || v.environment.altitude(&cg, t) > v.initial.ground_alt_m {
                continue;
            }
            let g = v.environment.geodetic(&cg, t);
            let vel = p / m;
            let ground = v.environment.earth_relative_velocity(&cg, &vel);
            self.impacts.push(Impact {
                body: cfg.body_names[bi].clone(),
                time_s: t,
                lat_deg: g.lat_rad.to_degrees(),
                lon_deg: g.lon_rad.to_degrees(),
                speed_m_s: ground.norm(),
            });
            for &k in set {
                self.landed[k] = true;
                if let Some(b) = self.world.bodies.get_mut(self.handles[k]) {
                    b.set_enabled(false);
                }
            }
        }
    }
}

//! The joints of the multibody: guide rails and when a segment leaves one, the interfaces'
//! clearance after a separation, and the loads (axial and shear force, bending moment) each
//! holding joint carries.

use super::Multibody;
use super::world::{from_r, rot_from_r};
use crate::model::Vehicle;
use crate::na::Vector3;

impl Multibody {
    /// The two interface points of joint `j` in L, m: the joint point as a point of the
    /// parent and as a point of the child (one point while the joint holds).
    fn anchors(&self, v: &Vehicle, j: usize) -> (Vector3<f64>, Vector3<f64>) {
        let jd = &v.joints[j];
        let p = &v.segments[jd.parent];
        let c = &v.segments[jd.child];
        let (o1, q1) = self.pose(jd.parent);
        let (o2, q2) = self.pose(jd.child);
        (
            o1 + q1 * jd.at_m,
            o2 + q2 * (jd.at_m - (c.origin_in_stack_m - p.origin_in_stack_m)),
        )
    }

    /// How far the child of joint `j` has travelled along its rail, m.
    pub fn rail_travel(&self, v: &Vehicle, j: usize) -> f64 {
        let jd = &v.joints[j];
        let Some((axis, _)) = jd.rail else { return 0.0 };
        let (a1, a2) = self.anchors(v, j);
        let (_, q1) = self.pose(jd.parent);
        (q1.inverse() * (a2 - a1)).dot(&axis)
    }

    /// Distance between the two interface points of joint `j` (the same point while it held), m.
    pub(super) fn interface_distance(&self, v: &Vehicle, j: usize) -> f64 {
        self.interface_motion(v, j).0
    }

    /// Distance between the two interface points of joint `j`, m, and the rate at which it
    /// opens, m/s.
    pub(super) fn interface_motion(&self, v: &Vehicle, j: usize) -> (f64, f64) {
        let jd = &v.joints[j];
        let (a1, a2) = self.anchors(v, j);
        let point_velocity = |k: usize, a: &Vector3<f64>| {
            let b = &self.world.bodies[self.handles[k]];
            from_r(b.linvel()) + from_r(b.angvel()).cross(&(a - from_r(b.center_of_mass())))
        };
        let d = a2 - a1;
        let dv = point_velocity(jd.child, &a2) - point_velocity(jd.parent, &a1);
        let n = d.norm();
        (n, if n > 0.0 { d.dot(&dv) / n } else { dv.norm() })
    }

    /// Within each separated joint's window: once the interfaces have opened beyond the
    /// envelope, the smallest distance, and a re-contact notice when they come back inside it.
    pub(super) fn check_clearance(&mut self, v: &Vehicle, t: f64) {
        for j in 0..v.joints.len() {
            let (Some(ts), Some((envelope, window))) =
                (self.separated_at[j], v.joints[j].clearance)
            else {
                continue;
            };
            if t > ts + window {
                if self.window_end[j].is_none() {
                    self.window_end[j] = Some(self.interface_motion(v, j));
                }
                continue;
            }
            if self.joints[j].is_some() || self.rails[j].is_some() {
                continue;
            }
            let d = self.interface_distance(v, j);
            if !self.opened[j] {
                self.opened[j] = d >= envelope;
                continue;
            }
            let was = self.min_clearance[j].unwrap_or(f64::INFINITY);
            self.min_clearance[j] = Some(was.min(d));
            if d < envelope && was >= envelope {
                self.notices.push((
                    t,
                    format!("{}_recontact", self.joint_names[j]),
                    format!("the separated interfaces came back within {envelope} m ({d:.3} m)"),
                ));
            }
        }
    }

    /// Children that reached the end of their rail are set free.
    pub(super) fn leave_rails(&mut self, v: &Vehicle, t: f64) {
        for j in 0..self.rails.len() {
            if let (Some(h), Some((_, length))) = (self.rails[j], v.joints[j].rail)
                && self.rail_travel(v, j) >= length * (1.0 - 1e-6)
            {
                self.world.impulse_joints.remove(h, true);
                self.rails[j] = None;
                self.off_rail_at[j] = Some(t);
                self.notices.push((
                    t,
                    format!("{}_off_rail", self.joint_names[j]),
                    "the departing segment reached the end of its guide rail".into(),
                ));
            }
        }
    }

    /// Force and moment each holding joint carries, from its constraint impulses of the last
    /// substep over that substep's length: (axial force along the parent's x, N; shear force,
    /// N; bending moment, N·m), in the parent segment's frame, at the joint point.
    pub(super) fn loads(&self) -> Vec<Option<[f64; 3]>> {
        let s = self.world.integration_parameters.dt
            / self
                .world
                .integration_parameters
                .num_solver_iterations
                .max(1) as f64;
        self.joints
            .iter()
            .map(|h| {
                let j = self.world.impulse_joints.get((*h)?)?;
                let i = j.impulses;
                Some([i[0] / s, i[1].hypot(i[2]) / s, 0.0])
            })
            .zip(&self.bending)
            .map(|(l, m)| {
                let mut l = l?;
                l[2] = m.unwrap_or(0.0);
                Some(l)
            })
            .collect()
    }

    /// The bending moment each holding joint carries about its interface point, N·m: of the
    /// moment about the interface (L frame), what
    /// the segments beyond it need to turn and translate as they do, less their own external
    /// moments, Σ (I·ω̇ + ω×I·ω + (c − A)×(m·a − F) − τ), from the step just taken. (Rapier's
    /// fixed-joint angular impulses are not usable for this: measured 1e-8 N·s for a joint
    /// carrying 29 N·m.)
    pub(super) fn joint_moments(
        &mut self,
        v: &Vehicle,
        h: f64,
        prop_mid: &[f64],
        v0: &[Vector3<f64>],
        w0: &[Vector3<f64>],
    ) {
        for (j, jd) in v.joints.iter().enumerate() {
            if self.joints[j].is_none() {
                self.bending[j] = None;
                continue;
            }
            let (o1, q1) = self.pose(jd.parent);
            let a = o1 + q1 * jd.at_m;
            let mut m = Vector3::zeros();
            for k in 0..v.segments.len() {
                if !self.beyond(v, j, k) {
                    continue;
                }
                let b = &self.world.bodies[self.handles[k]];
                let mp = self.segment_mass_at(v, k, prop_mid);
                let r = rot_from_r(b.position().rotation);
                let inertia =
                    r.to_rotation_matrix() * mp.inertia_kg_m2 * r.inverse().to_rotation_matrix();
                let (w1, v1) = (from_r(b.angvel()), from_r(b.linvel()));
                let w_mid = (w1 + w0[k]) / 2.0;
                let accel = (v1 - v0[k]) / h;
                let c = from_r(b.center_of_mass());
                m += inertia * ((w1 - w0[k]) / h)
                    + w_mid.cross(&(inertia * w_mid))
                    + (c - a).cross(&(accel * b.mass() - from_r(b.user_force())))
                    - self.external_torque[k];
            }
            // Bending: about the interface's lateral axes (the parent's x is the stack axis;
            // the rest of the moment is torsion).
            let axis = q1 * Vector3::x();
            self.bending[j] = Some((m - axis * m.dot(&axis)).norm());
        }
    }

    /// Segment `k` is on the child side of joint `j`, held to it through joints that hold.
    pub(super) fn beyond(&self, v: &Vehicle, j: usize, k: usize) -> bool {
        let child = v.joints[j].child;
        let mut at = k;
        loop {
            if at == child {
                return true;
            }
            let Some(p) = v.segments[at].parent else {
                return false;
            };
            let holds = v
                .joints
                .iter()
                .enumerate()
                .any(|(i, jd)| jd.child == at && jd.parent == p && self.joints[i].is_some());
            if !holds {
                return false;
            }
            at = p;
        }
    }

    pub(super) fn joint_drift(&self) -> f64 {
        let mut worst: f64 = 0.0;
        for h in self.joints.iter().flatten() {
            if let Some(j) = self.world.impulse_joints.get(*h) {
                let b1 = &self.world.bodies[j.body1()];
                let b2 = &self.world.bodies[j.body2()];
                let p1 = b1.position() * j.data.local_anchor1();
                let p2 = b2.position() * j.data.local_anchor2();
                worst = worst.max((p1 - p2).length());
            }
        }
        worst
    }
}

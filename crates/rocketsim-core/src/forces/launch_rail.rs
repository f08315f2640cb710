//! The launch rail: a straight guide fixed to the Earth that the vehicle slides along from the
//! pad until it has travelled the rail's length (`[initial.rail]`).
//!
//! On the rail the vehicle has one degree of freedom, its travel s along the rail. The rail's
//! reaction takes every force across the rail and every moment, so the vehicle keeps the
//! rail's attitude and turns with the Earth; along the rail only the applied forces and gravity
//! act (friction is not modelled). The rail's end stop holds the vehicle while the push along
//! the rail is below its weight (s ≥ 0, as on a pad).
//!
//! The constraint is written once, here, and every granularity applies it the same way: it
//! integrates one free step with the sums of [`super::sum`], then [`LaunchRail::constrain`]
//! projects the state onto the rail. The reaction is normal to the rail, so the projection
//! keeps exactly the along-rail part of the free step's acceleration (what the reaction does
//! not touch) and removes the rest: the travel is that of
//! s̈ = ê·(F/m + g) − ê·(ω × (ω × ρ)) (the Coriolis term is normal to the rail), to the order
//! of the step.
//!
//! Tip-off (the nose free while the aft lug is still on the rail) is not modelled: the vehicle
//! is held until the rail's end, then free with the rail's attitude and the Earth's rate.

use crate::env::launch_rail::{LaunchRail, OnRail};

use crate::env::Environment;
use crate::na::{UnitQuaternion, Vector3};

impl LaunchRail {
    /// The state on the rail nearest the free state (`r`, `v`) of the reference point at `t`:
    /// the projection of one free step onto the constraint. Travel and speed stop at the rail's
    /// foot (the vehicle rests on the end stop, it does not slide below it).
    pub fn constrain(
        &self,
        env: &Environment,
        t: f64,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> OnRail {
        let (mut s, mut s_dot) = self.travel(env, t, r, v);
        if s <= 0.0 {
            s = 0.0;
            s_dot = s_dot.max(0.0);
        }
        self.state_at(env, t, s, s_dot)
    }

    /// The specific force (body axes, m/s²) a body on the rail feels at `t` with its reference
    /// point at `r`, moving at `v`, attitude `q`, under the applied (non-gravitational) specific
    /// force `applied_b` (body axes): the applied force plus the rail's reaction, i.e. the
    /// constrained motion's acceleration less gravity. On the end stop and pushed into it, the
    /// pad's.
    pub fn specific_force_b(
        &self,
        env: &Environment,
        t: f64,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        q: &UnitQuaternion<f64>,
        applied_b: &Vector3<f64>,
    ) -> Vector3<f64> {
        let we = env.earth_rate();
        let rho = env.r0() + r;
        let g = env.gravity_at(r);
        let e = q * Vector3::x();
        let (s, s_dot) = self.travel(env, t, r, v);
        let centripetal = we.cross(&we.cross(&rho));
        let mut s_ddot = e.dot(&(q * applied_b + g)) - e.dot(&centripetal);
        if s <= 0.0 && s_dot <= 0.0 {
            s_ddot = s_ddot.max(0.0);
        }
        let accel = e * s_ddot + centripetal + we.cross(&e) * (2.0 * s_dot);
        q.inverse() * (accel - g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Vehicle;

    #[test]
    fn the_rail_direction_has_its_elevation_and_heading() {
        // Azimuth 53.29°: a rail heading due east at 80° is 36.71° to the right of L's x.
        let a = 53.292170909143_f64.to_radians();
        let rail = LaunchRail::new(10.0, 80f64.to_radians(), 90f64.to_radians(), a);
        let e = rail.direction_l();
        assert!((e.y - 80f64.to_radians().sin()).abs() < 1e-15);
        let horizontal = Vector3::new(e.x, 0.0, e.z);
        let off = (90.0 - 53.292170909143_f64).to_radians();
        assert!((horizontal.normalize() - Vector3::new(off.cos(), 0.0, off.sin())).norm() < 1e-14);
        // The vehicle's axis on the rail is the rail.
        assert!((rail.attitude() * Vector3::x() - e).norm() < 1e-15);
        // Vertical: the pad's attitude (pitch 90°, yaw 0, roll 0).
        let up = LaunchRail::new(10.0, std::f64::consts::FRAC_PI_2, a, a);
        let [p, y, r] = up.euler_rad();
        assert!((p - std::f64::consts::FRAC_PI_2).abs() < 1e-15 && y == 0.0 && r == 0.0);
    }

    #[test]
    fn a_state_on_the_rail_projects_onto_itself_and_turns_with_the_earth() {
        let v = Vehicle::paper().unwrap();
        let env = &v.environment;
        let rail = LaunchRail::new(20.0, 1.2, 1.0, v.initial.azimuth_rad);
        let t = 3.0;
        let on = rail.state_at(env, t, 7.5, 12.0);
        let back = rail.constrain(env, t, &on.r, &on.v);
        assert!((back.r - on.r).norm() < 1e-9 && (back.v - on.v).norm() < 1e-12);
        assert!((back.travel_m - 7.5).abs() < 1e-9 && (back.speed_m_s - 12.0).abs() < 1e-12);
        // At rest on the foot the rail's state is the pad's.
        let foot = rail.state_at(env, t, 0.0, 0.0);
        let (r, vel) = env.pad_state(t);
        assert!((foot.r - r).norm() < 1e-8 && (foot.v - vel).norm() < 1e-12);
        // The Earth-relative velocity on the rail is along the rail.
        let rel = on.v - env.earth_rate().cross(&(env.r0() + on.r));
        assert!((rel - on.q * Vector3::x() * 12.0).norm() < 1e-12);
    }

    #[test]
    fn the_specific_force_on_the_rail_is_the_applied_force_plus_a_reaction_normal_to_it() {
        let v = Vehicle::paper().unwrap();
        let env = &v.environment;
        let rail = LaunchRail::new(20.0, 1.2, 1.0, v.initial.azimuth_rad);
        let on = rail.state_at(env, 1.0, 3.0, 5.0);
        let applied = Vector3::new(30.0, 4.0, -2.0);
        let f = rail.specific_force_b(env, 1.0, &on.r, &on.v, &on.q, &applied);
        // Along the body axis (the rail) the reaction adds nothing.
        assert!((f.x - applied.x).abs() < 1e-12, "{} vs {}", f.x, applied.x);
        // Pushed into the end stop on the foot, the pad's specific force.
        let foot = rail.state_at(env, 1.0, 0.0, 0.0);
        let f = rail.specific_force_b(env, 1.0, &foot.r, &foot.v, &foot.q, &Vector3::zeros());
        let pad = crate::env::pad::pad_specific_force(env, &foot.r, &foot.q);
        assert!((f - pad).norm() < 1e-12, "{f:?} vs {pad:?}");
    }
}

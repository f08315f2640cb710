//! A launch rail's kinematics: a straight guide fixed to the Earth, the state of a body that
//! slides along it, and how far along it a state is (`[initial.rail]`). The constraint it puts
//! on the motion is the force layer's (`crate::forces::launch_rail`).

use crate::env::Environment;
use crate::env::attitude::{body_x, quaternion_from_euler};
use crate::env::pad::earth_turn;
use crate::na::{UnitQuaternion, Vector3};

/// A launch rail at the launch site.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LaunchRail {
    /// How far the vehicle travels along the rail before it is free, m.
    pub length_m: f64,
    /// Elevation above the local horizontal, rad (π/2: vertical).
    pub elevation_rad: f64,
    /// Heading of the rail's horizontal projection, rad from north toward east.
    pub heading_rad: f64,
    /// The rail's direction in L at lift-off (unit).
    direction_l: Vector3<f64>,
    /// The attitude of a vehicle on the rail at lift-off (body → L): its axis along the rail,
    /// launch-frame pitch and yaw of that axis, roll 0.
    attitude: UnitQuaternion<f64>,
    /// Launch-frame pitch and yaw of the rail at lift-off, rad.
    pitch_yaw_rad: [f64; 2],
}

/// The state a body on the rail has: of its reference point (the point that sits at the
/// launch frame's origin at lift-off), and of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnRail {
    /// Position of the reference point in L, m.
    pub r: Vector3<f64>,
    /// Inertial velocity of the reference point in L, m/s.
    pub v: Vector3<f64>,
    /// Attitude (body → L).
    pub q: UnitQuaternion<f64>,
    /// Inertial angular velocity, body axes, rad/s (the Earth's).
    pub w_b: Vector3<f64>,
    /// Travel along the rail, m.
    pub travel_m: f64,
    /// Speed along the rail (relative to the Earth), m/s.
    pub speed_m_s: f64,
}

impl LaunchRail {
    /// A rail of `length_m` at `elevation_rad` above the horizon, its horizontal projection
    /// heading `heading_rad` from north toward east, at a site whose launch frame's x axis
    /// points along `azimuth_rad`.
    pub fn new(length_m: f64, elevation_rad: f64, heading_rad: f64, azimuth_rad: f64) -> Self {
        // L: x horizontal along the azimuth, y up, z = x × y horizontal to the right of x.
        let off = heading_rad - azimuth_rad;
        let (se, ce) = elevation_rad.sin_cos();
        let direction_l = Vector3::new(ce * off.cos(), se, ce * off.sin());
        // body_x(φ, ψ) = (cos φ cos ψ, sin φ cos ψ, −sin ψ).
        let yaw = (-direction_l.z).clamp(-1.0, 1.0).asin();
        let pitch = direction_l.y.atan2(direction_l.x);
        LaunchRail {
            length_m,
            elevation_rad,
            heading_rad,
            direction_l: body_x(pitch, yaw),
            attitude: quaternion_from_euler(pitch, yaw, 0.0),
            pitch_yaw_rad: [pitch, yaw],
        }
    }

    /// The rail's direction in L at lift-off (unit).
    pub fn direction_l(&self) -> Vector3<f64> {
        self.direction_l
    }

    /// Launch-frame pitch, yaw and roll (rad) of a vehicle on the rail at lift-off.
    pub fn euler_rad(&self) -> [f64; 3] {
        [self.pitch_yaw_rad[0], self.pitch_yaw_rad[1], 0.0]
    }

    /// The attitude (body → L) of a vehicle on the rail at lift-off.
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }

    /// The state of a body on the rail at time `t`, `travel_m` along it at `speed_m_s`
    /// relative to the Earth.
    pub fn state_at(&self, env: &Environment, t: f64, travel_m: f64, speed_m_s: f64) -> OnRail {
        let we = env.earth_rate();
        let turn = earth_turn(&we, t);
        let r0 = env.r0();
        let r = turn * (r0 + self.direction_l * travel_m) - r0;
        let v = we.cross(&(r0 + r)) + turn * self.direction_l * speed_m_s;
        let q = turn * self.attitude;
        OnRail {
            r,
            v,
            q,
            w_b: q.inverse() * we,
            travel_m,
            speed_m_s,
        }
    }

    /// How far along the rail the reference point at `r` (L) is at time `t`, m, and how fast
    /// it moves along it relative to the Earth with the inertial velocity `v`, m/s.
    pub fn travel(
        &self,
        env: &Environment,
        t: f64,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> (f64, f64) {
        let we = env.earth_rate();
        let back = earth_turn(&we, t).inverse();
        let r0 = env.r0();
        let rho = back * (r0 + r) - r0;
        let v_earth = back * (v - we.cross(&(r0 + r)));
        (self.direction_l.dot(&rho), self.direction_l.dot(&v_earth))
    }
}

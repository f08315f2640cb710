//! Air data: where a body is in the atmosphere and how it moves through it, computed once per
//! force evaluation for every model that needs it (engines for the back-pressure, the
//! aerodynamics, the record).

use crate::env::Environment;
use crate::na::{UnitQuaternion, Vector3};
use crate::parts::aero::aero_angles;

/// The air a body flies through at one instant, and its motion through it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirData {
    /// Geodetic altitude of the centre of mass, m.
    pub altitude_m: f64,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Speed of sound, m/s (0 in vacuum).
    pub speed_of_sound_m_s: f64,
    /// Air-relative velocity v − ω × R − wind, launch frame, m/s.
    pub v_rel_l: Vector3<f64>,
    /// The same in body axes, m/s.
    pub v_rel_b: Vector3<f64>,
    /// Airspeed |v_rel|, m/s.
    pub airspeed_m_s: f64,
    /// Dynamic pressure ½ρV², Pa.
    pub dynamic_pressure_pa: f64,
    /// Mach number (0 where there is no air to carry sound).
    pub mach: f64,
    /// Angle of attack α = atan2(−v, u), rad.
    pub alpha_rad: f64,
    /// Sideslip β = asin(w/V), rad.
    pub beta_rad: f64,
}

impl AirData {
    /// The air data of a centre of mass at `r_cg` (L, m) moving at `v_cg` (L, inertial, m/s),
    /// with attitude `q` (body → L), at time `t`.
    pub fn at(
        env: &Environment,
        r_cg: &Vector3<f64>,
        v_cg: &Vector3<f64>,
        q: &UnitQuaternion<f64>,
        t: f64,
    ) -> AirData {
        let (altitude_m, v_rel_l) = env.altitude_and_air_velocity(r_cg, v_cg, t);
        let air = env.air(altitude_m);
        let v_rel_b = q.inverse_transform_vector(&v_rel_l);
        let airspeed_m_s = v_rel_l.norm();
        let (alpha_rad, beta_rad) = aero_angles(&v_rel_b);
        AirData {
            altitude_m,
            density_kg_m3: air.density_kg_m3,
            pressure_pa: air.pressure_pa,
            speed_of_sound_m_s: air.speed_of_sound_m_s,
            v_rel_l,
            v_rel_b,
            airspeed_m_s,
            dynamic_pressure_pa: 0.5 * air.density_kg_m3 * airspeed_m_s * airspeed_m_s,
            mach: if air.speed_of_sound_m_s > 0.0 {
                airspeed_m_s / air.speed_of_sound_m_s
            } else {
                0.0
            },
            alpha_rad,
            beta_rad,
        }
    }
}

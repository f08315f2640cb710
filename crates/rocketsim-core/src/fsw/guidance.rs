//! Stage-2 perturbation guidance: the cut-off functional J(r, v) = k · (r, v) and the predicted
//! cross-range on the declared gains ([`crate::model::CutoffGains`]), and the target they are
//! designed for, the ballistic impact of a burnout state with its range and cross-range. The
//! gains are designed on the nominal trajectory by [`crate::campaign::guidance_design`], which
//! flies the vehicle.

use crate::env::Environment;
use crate::model::CutoffGains;
use crate::na::Vector3;

/// The cut-off functional and the predicted cross-range, the laws perturbation guidance flies
/// on the declared gains.
impl CutoffGains {
    /// J(r, v) = k · (r, v), m.
    pub fn j(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let k = &self.k;
        k[0] * r.x + k[1] * r.y + k[2] * r.z + k[3] * v.x + k[4] * v.y + k[5] * v.z
    }

    /// Predicted cross-range of the impact, H = h · (r, v) (to first order about the nominal), m.
    pub fn crossrange(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let h = &self.h;
        h[0] * r.x + h[1] * r.y + h[2] * r.z + h[3] * v.x + h[4] * v.y + h[5] * v.z
    }

    /// How far J still is from J*, m: positive before the cut-off, ≤ 0 once it is due.
    pub fn to_go(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        self.j_nominal - self.j(r, v)
    }
}

/// Mean Earth radius used for ground ranges (IUGG R1), m.
pub const MEAN_EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Where a ballistic arc comes down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallisticImpact {
    /// Time of impact, s (same clock as the start time).
    pub time_s: f64,
    /// Position in L at impact, m.
    pub position_m: Vector3<f64>,
    /// Geodetic latitude and longitude of the impact, rad.
    pub lat_lon_rad: [f64; 2],
    /// Ground range from the launch site along the great circle (on the mean sphere), m.
    pub range_m: f64,
    /// Initial bearing from the site to the impact, rad (clockwise from north).
    pub bearing_rad: f64,
}

impl BallisticImpact {
    /// Signed distance of the impact from the launch plane's great circle (the one leaving
    /// the site along `azimuth_rad`), on the mean sphere, m: positive to the right of the
    /// flight direction (the launch frame's +z side).
    pub fn crossrange_m(&self, azimuth_rad: f64) -> f64 {
        let d = self.range_m / MEAN_EARTH_RADIUS_M;
        MEAN_EARTH_RADIUS_M * (d.sin() * (self.bearing_rad - azimuth_rad).sin()).asin()
    }
}

/// Propagates the state (r, v) at time t (L frame) under the environment's gravity alone —
/// no thrust and no air, the usual idealisation of a guidance target — until the altitude
/// falls to zero, and returns the impact. RK4 at `step_s`, the crossing located on the last step
/// to round-off.
pub fn ballistic_impact(
    env: &Environment,
    site_lat_lon_rad: [f64; 2],
    r: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
    step_s: f64,
) -> Result<BallisticImpact, String> {
    let deriv = |r: &Vector3<f64>, v: &Vector3<f64>| (*v, env.gravity_at(r));
    let rk4 = |r: &Vector3<f64>, v: &Vector3<f64>, h: f64| {
        let (a1, b1) = deriv(r, v);
        let (a2, b2) = deriv(&(r + a1 * (h / 2.0)), &(v + b1 * (h / 2.0)));
        let (a3, b3) = deriv(&(r + a2 * (h / 2.0)), &(v + b2 * (h / 2.0)));
        let (a4, b4) = deriv(&(r + a3 * h), &(v + b3 * h));
        (
            r + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0),
            v + (b1 + b2 * 2.0 + b3 * 2.0 + b4) * (h / 6.0),
        )
    };
    if env.altitude(&r, t) <= 0.0 {
        return Err(format!("the state at t = {t:.3} s is not above the ground"));
    }
    let (mut r0, mut v0, mut t0) = (r, v, t);
    // An arc that has not come down in a day is an orbit, not an impact.
    let limit = 86_400.0 / step_s;
    for _ in 0..limit as usize {
        let (r1, v1) = rk4(&r0, &v0, step_s);
        if env.altitude(&r1, t0 + step_s) <= 0.0 {
            // Illinois regula falsi on the altitude of a partial step: superlinear, so the
            // impact time is found to round-off and the range is smooth enough to differentiate.
            let alt = |tau: f64| env.altitude(&rk4(&r0, &v0, tau).0, t0 + tau);
            let (mut lo, mut hi) = (0.0, step_s);
            let (mut f_lo, mut f_hi) = (alt(lo), alt(hi));
            let mut side = 0;
            for _ in 0..200 {
                if hi - lo < 1e-12 {
                    break;
                }
                let mut mid = hi - f_hi * (hi - lo) / (f_hi - f_lo);
                if !(mid > lo && mid < hi) {
                    mid = 0.5 * (lo + hi);
                }
                let f_mid = alt(mid);
                if f_mid == 0.0 {
                    (lo, hi) = (mid, mid);
                    break;
                }
                if f_mid > 0.0 {
                    (lo, f_lo) = (mid, f_mid);
                    if side == -1 {
                        f_hi *= 0.5;
                    }
                    side = -1;
                } else {
                    (hi, f_hi) = (mid, f_mid);
                    if side == 1 {
                        f_lo *= 0.5;
                    }
                    side = 1;
                }
            }
            let _ = lo;
            let (ri, _) = rk4(&r0, &v0, hi);
            let ti = t0 + hi;
            let g = env.geodetic(&ri, ti);
            let range = great_circle_m(site_lat_lon_rad, [g.lat_rad, g.lon_rad]);
            return Ok(BallisticImpact {
                time_s: ti,
                position_m: ri,
                lat_lon_rad: [g.lat_rad, g.lon_rad],
                range_m: range,
                bearing_rad: bearing(site_lat_lon_rad, [g.lat_rad, g.lon_rad]),
            });
        }
        if !(r1.iter().chain(v1.iter()).all(|x| x.is_finite())) {
            return Err("the ballistic arc became non-finite".into());
        }
        (r0, v0, t0) = (r1, v1, t0 + step_s);
    }
    Err(format!(
        "the arc from t = {t:.3} s does not come down within a day (an orbit): the impact range is not a usable target"
    ))
}

/// Great-circle distance between two (lat, lon) points on the mean sphere (haversine), m.
pub fn great_circle_m(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dlat, dlon) = (b[0] - a[0], b[1] - a[1]);
    let h = (dlat / 2.0).sin().powi(2) + a[0].cos() * b[0].cos() * (dlon / 2.0).sin().powi(2);
    2.0 * MEAN_EARTH_RADIUS_M * h.sqrt().min(1.0).asin()
}

/// Initial great-circle bearing from `a` to `b` (lat, lon), rad clockwise from north.
pub fn bearing(a: [f64; 2], b: [f64; 2]) -> f64 {
    let dlon = b[1] - a[1];
    let y = dlon.sin() * b[0].cos();
    let x = a[0].cos() * b[0].sin() - a[0].sin() * b[0].cos() * dlon.cos();
    y.atan2(x)
}

#[cfg(test)]
mod tests {
    #[test]
    fn j_is_linear_and_to_go_changes_sign_at_the_nominal_state() {
        let g = CutoffGains {
            k: [1.0, 2.0, 3.0, 10.0, 20.0, 30.0],
            j_nominal: 0.0,
            t_nominal_s: 0.0,
            h: [0.0; 6],
            h_nominal: 0.0,
        };
        let (r, v) = (Vector3::new(1.0, 1.0, 1.0), Vector3::new(0.1, 0.1, 0.1));
        assert!((g.j(&r, &v) - 12.0).abs() < 1e-12);
        let g = CutoffGains {
            j_nominal: 12.0,
            ..g
        };
        assert!(g.to_go(&r, &v).abs() < 1e-12);
        assert!(g.to_go(&(r * 0.9), &(v * 0.9)) > 0.0);
    }

    use super::*;
    use crate::env::environment::flat_vacuum;

    #[test]
    fn a_flat_earth_arc_lands_where_the_parabola_says() {
        let env = flat_vacuum(9.80665);
        let (r, v) = (Vector3::new(0.0, 100.0, 0.0), Vector3::new(50.0, 30.0, 0.0));
        let imp = ballistic_impact(&env, [0.0, 0.0], r, v, 0.0, 0.5).unwrap();
        // y = 100 + 30 t − g t²/2 = 0.
        let g = 9.80665;
        let t = (30.0 + (900.0f64 + 2.0 * g * 100.0).sqrt()) / g;
        assert!((imp.time_s - t).abs() < 1e-6, "{} vs {t}", imp.time_s);
        assert!((imp.position_m.x - 50.0 * t).abs() < 1e-4);
    }

    #[test]
    fn cross_range_of_points_beside_a_northbound_plane() {
        // From the equator heading north, a point 1° east at the equator lies 1° of arc to the
        // right; one due north lies on the plane.
        let imp = |lat: f64, lon: f64| {
            let (a, b) = ([0.0, 0.0], [lat.to_radians(), lon.to_radians()]);
            BallisticImpact {
                time_s: 0.0,
                position_m: Vector3::zeros(),
                lat_lon_rad: b,
                range_m: great_circle_m(a, b),
                bearing_rad: bearing(a, b),
            }
        };
        let arc = MEAN_EARTH_RADIUS_M * 1f64.to_radians();
        assert!((imp(0.0, 1.0).crossrange_m(0.0) - arc).abs() < 1e-6);
        assert!((imp(0.0, -1.0).crossrange_m(0.0) + arc).abs() < 1e-6);
        assert!(imp(5.0, 0.0).crossrange_m(0.0).abs() < 1e-6);
        // Heading east along the equator, a point 1° north is 1° to the left.
        assert!((imp(1.0, 3.0).crossrange_m(std::f64::consts::FRAC_PI_2) + arc).abs() < 1.0);
    }

    #[test]
    fn great_circle_of_a_quarter_meridian() {
        let d = great_circle_m([0.0, 0.0], [std::f64::consts::FRAC_PI_2, 0.0]);
        assert!((d - MEAN_EARTH_RADIUS_M * std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert_eq!(great_circle_m([0.3, 1.0], [0.3, 1.0]), 0.0);
    }
}

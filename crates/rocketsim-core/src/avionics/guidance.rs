//! Stage-2 perturbation guidance: the cut-off functional J(r, v) = k · (r, v), its gains from
//! finite differences of the mission target on the nominal trajectory, and the target itself
//! (the ballistic impact range of a burnout state).
//!
//! The engine is cut when J of the navigated state reaches J* = J(r*, v*), its value at the
//! nominal cut-off. To first order this puts the burnout state on the nominal target whatever
//! the thrust or Isp did on the way: a late (weak) vehicle burns longer, a strong one shorter.

use crate::env::Environment;
use crate::na::Vector3;

/// Mean Earth radius used for ground ranges (IUGG R1), m.
pub const MEAN_EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Gains of the cut-off functional and its value at the nominal cut-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutoffGains {
    /// ∂target/∂(x, y, z, vx, vy, vz) in L: m/m for position, m/(m/s) = s for velocity.
    pub k: [f64; 6],
    /// J* = k · (r*, v*) on the nominal trajectory at the nominal cut-off, m.
    pub j_nominal: f64,
    /// The nominal cut-off time the gains were designed at, s.
    pub t_nominal_s: f64,
    /// ∂(impact cross-range)/∂(x, y, z, vx, vy, vz) for lateral guidance.
    pub h: [f64; 6],
    /// Cross-range of the nominal impact, m.
    pub h_nominal: f64,
}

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

/// Central-difference gradient of the impact range with respect to the burnout state (r, v)
/// at time t: steps of 1 m and 1 mm/s, where the range is smooth and the truncation error
/// (∝ step²) is far below the cut-off's other errors.
pub fn range_gradient(
    env: &Environment,
    site: [f64; 2],
    r: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
) -> Result<[f64; 6], String> {
    impact_gradient(env, site, r, v, t, &|i: &BallisticImpact| i.range_m)
}

/// Central-difference gradient of any function of the ballistic impact (range, cross-range)
/// with respect to the burnout state, with the steps of [`range_gradient`].
pub fn impact_gradient(
    env: &Environment,
    site: [f64; 2],
    r: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
    of: &dyn Fn(&BallisticImpact) -> f64,
) -> Result<[f64; 6], String> {
    let step = 0.5;
    let mut k = [0.0; 6];
    for (i, ki) in k.iter_mut().enumerate() {
        let d = if i < 3 { 1.0 } else { 1e-3 };
        let mut plus = (r, v);
        let mut minus = (r, v);
        if i < 3 {
            plus.0[i] += d;
            minus.0[i] -= d;
        } else {
            plus.1[i - 3] += d;
            minus.1[i - 3] -= d;
        }
        let rp = of(&ballistic_impact(env, site, plus.0, plus.1, t, step)?);
        let rm = of(&ballistic_impact(env, site, minus.0, minus.1, t, step)?);
        *ki = (rp - rm) / (2.0 * d);
    }
    Ok(k)
}

/// The cut-off gains of a vehicle and the nominal state they were designed on.
#[derive(Debug, Clone, PartialEq)]
pub struct CutoffDesign {
    /// The gains.
    pub gains: CutoffGains,
    /// Nominal burnout position and velocity in L, m and m/s.
    pub state: (Vector3<f64>, Vector3<f64>),
    /// Where the nominal burnout state comes down.
    pub impact: BallisticImpact,
    /// Predicted cross-range H = h·(r, v) along the nominal trajectory: (time s, m).
    pub lateral_nominal: Vec<(f64, f64)>,
}

impl CutoffDesign {
    /// The nominal cross-range table `computer.guidance.lateral_nominal` names.
    pub fn lateral_csv(&self, vehicle: &str) -> String {
        let mut out = format!(
            "# Predicted impact cross-range H = h·(r, v) along the nominal trajectory of `{vehicle}`,\n\
             # written by `rocketsim guidance design`; lateral guidance holds it.\n\
             time_s,crossrange_m\n"
        );
        for (t, h) in &self.lateral_nominal {
            out.push_str(&format!("{t},{h:e}\n"));
        }
        out
    }

    /// The one-row CSV the vehicle names in `computer.guidance.cutoff_gains`.
    pub fn to_csv(&self, vehicle: &str) -> String {
        let g = &self.gains;
        let k = g.k;
        format!(
            "# Perturbation-guidance cut-off gains of `{vehicle}`, written by `rocketsim guidance design`:\n\
             # k = ∂(impact range)/∂(r, v) at the nominal cut-off (point-mass nominal flight, ballistic\n\
             # arc under gravity alone), J* = k·(r*, v*). Nominal impact range {:.1} m.\n\
             # h = ∂(impact cross-range)/∂(r, v), H* = h·(r*, v*), for lateral guidance.\n\
             k_x,k_y,k_z,k_vx_s,k_vy_s,k_vz_s,j_nominal_m,t_nominal_s,h_x,h_y,h_z,h_vx_s,h_vy_s,h_vz_s,h_nominal_m\n\
             {:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            self.impact.range_m,
            k[0],
            k[1],
            k[2],
            k[3],
            k[4],
            k[5],
            g.j_nominal,
            g.t_nominal_s,
            g.h[0],
            g.h[1],
            g.h[2],
            g.h[3],
            g.h[4],
            g.h[5],
            g.h_nominal
        )
    }
}

/// Designs the cut-off gains of the vehicle declared in `source`: flies its nominal trajectory
/// (point mass, the cut-off at `computer.guidance.nominal_cutoff_s`), and differentiates the
/// ballistic impact range of the burnout state. The gains table itself need not exist yet.
pub fn design(
    source: &crate::model::Source,
    overrides: &[crate::model::Override],
) -> Result<CutoffDesign, crate::Error> {
    let nominal = crate::model::Vehicle::nominal_without_cutoff_guidance(source, overrides)?;
    let t = nominal
        .computer
        .as_ref()
        .and_then(|c| c.nominal_cutoff_s)
        .unwrap_or(f64::NAN);
    let opts = crate::RunOptions {
        fidelity: crate::Fidelity::PointMass,
        sample_at_s: vec![t],
        ..crate::RunOptions::default()
    };
    let flight = crate::simulate(&nominal, &opts)?;
    let s = flight.at(0, t).ok_or_else(|| {
        crate::Error::Run(format!(
            "the nominal flight ended before the nominal cut-off at {t} s"
        ))
    })?;
    let env = &nominal.environment;
    let site = [nominal.initial.site.lat_rad, nominal.initial.site.lon_rad];
    let (r, vel) = (s.position_m, s.velocity_m_s);
    let k = range_gradient(env, site, r, vel, t).map_err(crate::Error::Run)?;
    let az = nominal.initial.azimuth_rad;
    let h = impact_gradient(env, site, r, vel, t, &|i: &BallisticImpact| {
        i.crossrange_m(az)
    })
    .map_err(crate::Error::Run)?;
    let impact = ballistic_impact(env, site, r, vel, t, 0.5).map_err(crate::Error::Run)?;
    let mut gains = CutoffGains {
        k,
        j_nominal: 0.0,
        t_nominal_s: t,
        h,
        h_nominal: 0.0,
    };
    gains.j_nominal = gains.j(&r, &vel);
    gains.h_nominal = gains.crossrange(&r, &vel);
    // The nominal H(t) from lift-off to the cut-off, at the record's samples.
    let mut lateral_nominal: Vec<(f64, f64)> = Vec::new();
    for s in flight
        .body_samples(0)
        .filter(|s| s.time_s >= 0.0 && s.time_s <= t)
    {
        if lateral_nominal.last().is_none_or(|(tl, _)| s.time_s > *tl) {
            lateral_nominal.push((s.time_s, gains.crossrange(&s.position_m, &s.velocity_m_s)));
        }
    }
    Ok(CutoffDesign {
        gains,
        lateral_nominal,
        state: (r, vel),
        impact,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{Atmosphere, Epoch, Geodetic, GravityModel, Wind};
    use crate::model::schema::EarthShape;

    fn flat(g: f64) -> Environment {
        Environment::new(
            EarthShape::Flat,
            Geodetic::from_deg(0.0, 0.0, 0.0),
            0.0,
            Epoch::from_calendar(2000, 1, 1, 12, 0, 0.0).unwrap(),
            false,
            GravityModel::Constant { g },
            Atmosphere::Vacuum,
            Wind::None,
        )
    }

    #[test]
    fn a_flat_earth_arc_lands_where_the_parabola_says() {
        let env = flat(9.80665);
        let (r, v) = (Vector3::new(0.0, 100.0, 0.0), Vector3::new(50.0, 30.0, 0.0));
        let imp = ballistic_impact(&env, [0.0, 0.0], r, v, 0.0, 0.5).unwrap();
        // y = 100 + 30 t − g t²/2 = 0.
        let g = 9.80665;
        let t = (30.0 + (900.0f64 + 2.0 * g * 100.0).sqrt()) / g;
        assert!((imp.time_s - t).abs() < 1e-6, "{} vs {t}", imp.time_s);
        assert!((imp.position_m.x - 50.0 * t).abs() < 1e-4);
    }

    #[test]
    fn the_range_gradient_matches_the_analytic_one_on_a_flat_earth() {
        // Range x(T) with T the fall time: ∂x/∂vx = T, ∂x/∂x = 1, ∂x/∂y = vx/√(vy² + 2 g y).
        let g = 9.80665;
        let env = flat(g);
        let (r, v) = (
            Vector3::new(0.0, 1000.0, 0.0),
            Vector3::new(200.0, 50.0, 0.0),
        );
        // Ground range on the mean sphere from a flat Earth's geodetic mapping differs from x;
        // compare the gradient of x itself through the impact position instead.
        let x = |r: Vector3<f64>, v: Vector3<f64>| {
            ballistic_impact(&env, [0.0, 0.0], r, v, 0.0, 0.5)
                .unwrap()
                .position_m
                .x
        };
        let s = (50.0f64 * 50.0 + 2.0 * g * 1000.0).sqrt();
        let t_fall = (50.0 + s) / g;
        let d = 1e-3;
        let dvx = (x(r, v + Vector3::x() * d) - x(r, v - Vector3::x() * d)) / (2.0 * d);
        let dy = (x(r + Vector3::y() * d, v) - x(r - Vector3::y() * d, v)) / (2.0 * d);
        assert!((dvx - t_fall).abs() < 1e-4, "{dvx} vs {t_fall}");
        assert!((dy - 200.0 / s).abs() < 1e-4, "{dy} vs {}", 200.0 / s);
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
}

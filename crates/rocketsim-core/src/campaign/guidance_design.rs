//! Design of the perturbation-guidance gains: the vehicle's nominal trajectory is flown (point
//! mass), and the ballistic impact of its burnout state is differentiated with respect to that
//! state. A design-time tool: it flies the vehicle, and the flight software never calls it.

use crate::env::Environment;
use crate::fsw::guidance::{BallisticImpact, ballistic_impact};
use crate::model::CutoffGains;
use crate::na::Vector3;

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
    use crate::env::environment::flat_vacuum;

    #[test]
    fn the_range_gradient_matches_the_analytic_one_on_a_flat_earth() {
        // Range x(T) with T the fall time: ∂x/∂vx = T, ∂x/∂x = 1, ∂x/∂y = vx/√(vy² + 2 g y).
        let g = 9.80665;
        let env = flat_vacuum(g);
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
}

//! Gravity: J2 (the paper's equations 1–2), point mass, or a flat constant-g Earth.

use super::constants::{G0_M_S2, J2_EARTH, MU_EARTH_M3_S2, WGS84_A_M};
use crate::na::Vector3;

/// A gravity field. Accelerations are gravitational only (no centrifugal term): the
/// simulator integrates in the inertial frame L.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum GravityModel {
    /// Point mass plus the J2 zonal term.
    J2 {
        /// Gravitational parameter, m³/s².
        mu: f64,
        /// Reference (equatorial) radius of the harmonic expansion, m.
        ae: f64,
        /// Unnormalised second zonal harmonic, dimensionless.
        j2: f64,
    },
    /// Spherical Earth: −μ r̂ / r².
    PointMass {
        /// Gravitational parameter, m³/s².
        mu: f64,
    },
    /// Flat Earth: −g along the local up, independent of position.
    Constant {
        /// Magnitude, m/s².
        g: f64,
    },
}

impl Default for GravityModel {
    /// [`GravityModel::wgs84_j2`].
    fn default() -> Self {
        GravityModel::wgs84_j2()
    }
}

impl GravityModel {
    /// J2 gravity with the WGS84 μ and a and the paper's J2 (`DESIGN.md` §4).
    pub fn wgs84_j2() -> GravityModel {
        GravityModel::J2 {
            mu: MU_EARTH_M3_S2,
            ae: WGS84_A_M,
            j2: J2_EARTH,
        }
    }

    /// Point-mass gravity with the WGS84 μ.
    pub fn wgs84_point_mass() -> GravityModel {
        GravityModel::PointMass { mu: MU_EARTH_M3_S2 }
    }

    /// Constant gravity of g0 = 9.80665 m/s².
    pub fn standard_constant() -> GravityModel {
        GravityModel::Constant { g: G0_M_S2 }
    }

    /// Gravitational acceleration (m/s²) at `r_from_centre` (m, from the Earth's centre), in
    /// whatever axes `r_from_centre` and `pole` are given.
    ///
    /// J2 form of the paper: g = g_r r̂ + g_ω ω̂ with
    /// g_r = −μ/r² (1 + J (ae/r)² (1 − 5 sin²φ)), g_ω = −2 μ/r² J (ae/r)² sin φ,
    /// J = 1.5 J2, sin φ = r̂ · ω̂ (geocentric latitude). `pole` is the spin axis ω̂ (it is
    /// normalised here; a zero or non-finite pole drops the J2 term). `up` (unit) is used by
    /// [`GravityModel::Constant`] only, which returns −g·up. At r = 0 the field has no
    /// direction and zero is returned.
    pub fn acceleration(
        &self,
        r_from_centre: &Vector3<f64>,
        pole: &Vector3<f64>,
        up: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.acceleration_about(r_from_centre, spin_axis(pole).as_ref(), up)
    }

    /// [`GravityModel::acceleration`] with the spin axis given as [`spin_axis`] makes it (a
    /// caller whose pole does not change normalises it once, not at every evaluation).
    pub fn acceleration_about(
        &self,
        r_from_centre: &Vector3<f64>,
        axis: Option<&Vector3<f64>>,
        up: &Vector3<f64>,
    ) -> Vector3<f64> {
        match *self {
            GravityModel::Constant { g } => -g * up,
            GravityModel::PointMass { mu } => point_mass(mu, r_from_centre),
            GravityModel::J2 { mu, ae, j2 } => {
                let r = r_from_centre.norm();
                let Some(&w) = axis else {
                    return point_mass(mu, r_from_centre);
                };
                if !(r > 0.0) {
                    return point_mass(mu, r_from_centre);
                }
                let r_hat = r_from_centre / r;
                let sin_phi = r_hat.dot(&w);
                let mu_r2 = mu / (r * r);
                let j = 1.5 * j2 * (ae / r) * (ae / r);
                let g_r = -mu_r2 * (1.0 + j * (1.0 - 5.0 * sin_phi * sin_phi));
                let g_w = -2.0 * mu_r2 * j * sin_phi;
                r_hat * g_r + w * g_w
            }
        }
    }

    /// Gravitational potential U (m²/s²), signed so that the acceleration is +∇U.
    ///
    /// J2: U = μ/r [1 − J2 (ae/r)² P2(sin φ)], P2(x) = (3x² − 1)/2; point mass: μ/r.
    /// Constant has no `up` here, so it returns −g·|r|, the potential of a radial field of
    /// magnitude g (equal to [`GravityModel::acceleration`]'s −g·up where up = r̂).
    pub fn potential(&self, r_from_centre: &Vector3<f64>, pole: &Vector3<f64>) -> f64 {
        let r = r_from_centre.norm();
        match *self {
            GravityModel::Constant { g } => -g * r,
            GravityModel::PointMass { mu } => mu / r,
            GravityModel::J2 { mu, ae, j2 } => {
                let Some(w) = pole.try_normalize(0.0) else {
                    return mu / r;
                };
                let s = r_from_centre.dot(&w) / r;
                let p2 = 0.5 * (3.0 * s * s - 1.0);
                mu / r * (1.0 - j2 * (ae / r) * (ae / r) * p2)
            }
        }
    }
}

/// The unit spin axis of `pole` as the J2 term takes it; `None` for a zero or non-finite
/// pole (which drops the term).
pub fn spin_axis(pole: &Vector3<f64>) -> Option<Vector3<f64>> {
    pole.try_normalize(0.0)
        .filter(|w| w.iter().all(|c| c.is_finite()))
}

fn point_mass(mu: f64, r: &Vector3<f64>) -> Vector3<f64> {
    let n = r.norm();
    if !(n > 0.0) {
        return Vector3::zeros();
    }
    r * (-mu / (n * n * n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Geodetic;

    fn numerical_gradient(
        m: &GravityModel,
        r: &Vector3<f64>,
        pole: &Vector3<f64>,
        h: f64,
    ) -> Vector3<f64> {
        let mut g = Vector3::zeros();
        for i in 0..3 {
            let mut dr = Vector3::zeros();
            dr[i] = h;
            g[i] = (m.potential(&(r + dr), pole) - m.potential(&(r - dr), pole)) / (2.0 * h);
        }
        g
    }

    /// Points on and above the Earth, pole and equator included, plus a tilted pole so that
    /// the check does not rely on the axes being aligned.
    fn sample_points() -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let z = Vector3::z();
        let tilted = Vector3::new(0.3, -0.2, 0.9).normalize();
        let mut pts = Vec::new();
        for &(lat, lon, alt) in &[
            (0.0, 0.0, 0.0),
            (90.0, 0.0, 0.0),
            (-90.0, 0.0, 0.0),
            (30.0, 120.0, 0.0),
            (45.0, -60.0, 100_000.0),
            (-20.0, 10.0, 1_000_000.0),
            (60.0, 200.0, 20_000_000.0),
        ] {
            let r = Geodetic::from_deg(lat, lon, alt).to_ecef();
            pts.push((r, z));
            pts.push((r, tilted));
        }
        pts
    }

    #[test]
    fn j2_acceleration_is_the_gradient_of_the_j2_potential() {
        let m = GravityModel::wgs84_j2();
        let pm = GravityModel::wgs84_point_mass();
        for (r, pole) in sample_points() {
            // Step: the central-difference truncation error is h²/6·U''' ≈ h²·μ/r⁴, the
            // rounding error ε·U/h ≈ 2e-16·6e7/h; h = 30 m balances them at ~1e-9 m/s².
            let h = 30.0;
            let num = numerical_gradient(&m, &r, &pole, h);
            let ana = m.acceleration(&r, &pole, &Vector3::zeros());
            assert!((num - ana).norm() < 1e-8, "{r:?}: {num:?} vs {ana:?}");
            // The J2 part alone (~1.6e-2 m/s² at the surface), against the disturbing
            // potential −μ J2 ae² P2(sin φ)/r³ written out here: differencing it directly
            // keeps rounding at ε·r/h ≈ 1e-10 relative, so 1e-7 would still expose a
            // coefficient error far smaller than the J2-for-1.5·J2 slip (50 %).
            let (mu, ae) = (MU_EARTH_M3_S2, WGS84_A_M);
            let dist = |x: &Vector3<f64>| {
                let s = x.dot(&pole) / x.norm();
                -mu * J2_EARTH * ae * ae * 0.5 * (3.0 * s * s - 1.0) / x.norm().powi(3)
            };
            let mut num_j2 = Vector3::zeros();
            for i in 0..3 {
                let mut dr = Vector3::zeros();
                dr[i] = h;
                num_j2[i] = (dist(&(r + dr)) - dist(&(r - dr))) / (2.0 * h);
            }
            let ana_j2 = ana - pm.acceleration(&r, &pole, &Vector3::zeros());
            let rel = (num_j2 - ana_j2).norm() / ana_j2.norm();
            assert!(
                rel < 1e-7,
                "{r:?}: J2 part {num_j2:?} vs {ana_j2:?} ({rel:e})"
            );
        }
    }

    #[test]
    fn point_mass_is_mu_over_r_squared_toward_the_centre() {
        let m = GravityModel::wgs84_point_mass();
        let r = Vector3::new(7.0e6, -1.0e6, 2.0e6);
        let g = m.acceleration(&r, &Vector3::z(), &Vector3::zeros());
        let expect = MU_EARTH_M3_S2 / r.norm_squared();
        assert!((g.norm() - expect).abs() < 1e-12 * expect);
        assert!((g.normalize() + r.normalize()).norm() < 1e-15);
        assert!((numerical_gradient(&m, &r, &Vector3::z(), 30.0) - g).norm() < 1e-8);
    }

    #[test]
    fn j2_magnitudes_at_the_equator_and_pole() {
        let m = GravityModel::wgs84_j2();
        let eq = m.acceleration(
            &Vector3::new(WGS84_A_M, 0.0, 0.0),
            &Vector3::z(),
            &Vector3::zeros(),
        );
        // μ/a² (1 + 1.5 J2) = 9.81425 m/s² (no centrifugal term).
        assert!((eq.norm() - 9.814).abs() < 5e-4, "{}", eq.norm());
        assert!(eq.y == 0.0 && eq.z == 0.0);
        let b = crate::env::constants::WGS84_B_M;
        let pole = m.acceleration(&Vector3::new(0.0, 0.0, b), &Vector3::z(), &Vector3::zeros());
        // μ/b² (1 − 2·1.5 J2) at the pole: g_r = −μ/b²(1 − 4J), g_ω = −2Jμ/b² along the same line.
        let j = 1.5 * J2_EARTH * (WGS84_A_M / b).powi(2);
        let expect = MU_EARTH_M3_S2 / (b * b) * (1.0 - 4.0 * j + 2.0 * j);
        assert!((pole.norm() - expect).abs() < 1e-12 * expect);
        assert!(pole.x == 0.0 && pole.y == 0.0 && pole.z < 0.0);
    }

    #[test]
    fn constant_gravity_points_down_and_degenerate_inputs_do_not_panic() {
        let up = Vector3::new(0.0, 1.0, 0.0);
        let g = GravityModel::standard_constant().acceleration(
            &Vector3::new(1e9, 2.0, 3.0),
            &Vector3::z(),
            &up,
        );
        assert_eq!(g, Vector3::new(0.0, -G0_M_S2, 0.0));
        let m = GravityModel::wgs84_j2();
        assert_eq!(
            m.acceleration(&Vector3::zeros(), &Vector3::z(), &up),
            Vector3::zeros()
        );
        // A zero pole drops J2 and leaves the point-mass field.
        let r = Vector3::new(7e6, 0.0, 0.0);
        let a = m.acceleration(&r, &Vector3::zeros(), &up);
        let pm = GravityModel::wgs84_point_mass().acceleration(&r, &Vector3::z(), &up);
        assert_eq!(a, pm);
        // An unnormalised pole gives the same field as the unit one.
        let r = Vector3::new(4e6, 3e6, 2e6);
        let a1 = m.acceleration(&r, &Vector3::new(0.0, 0.0, 5.0), &up);
        let a2 = m.acceleration(&r, &Vector3::z(), &up);
        assert!((a1 - a2).norm() < 1e-15);
    }
}

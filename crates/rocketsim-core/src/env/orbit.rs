//! The osculating orbit of an inertial state about the Earth: the classical elements, the
//! apsides' heights, the inertial speed and flight-path angle and the specific energy, for
//! point-mass gravity μ (the J2 term is left out: these are the two-body elements of the
//! instant).
//!
//! Conventions (the textbook's, e.g. Vallado, *Fundamentals of Astrodynamics*, RV2COE): the
//! frame is Earth-centred inertial with z along the spin axis; angles in radians, the
//! inclination in [0, π], the others in [0, 2π). Where an element is not defined it is NaN:
//! - the right ascension of the ascending node of an equatorial orbit (no node: |n| below
//!   1e-11 of |h|), and then its argument of periapsis too (measured from the node);
//! - the argument of periapsis and the true anomaly of a circular orbit (e below 1e-11);
//! - the apoapsis of an orbit that is not closed (e ≥ 1), and the semi-major axis of a
//!   parabola;
//! - everything of a state with no position, no velocity, or no μ.

use crate::na::Vector3;

/// The osculating two-body orbit of a state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitalElements {
    /// Semi-major axis, m (negative for a hyperbola: a = −μ/(2ε)).
    pub sma_m: f64,
    /// Eccentricity.
    pub ecc: f64,
    /// Inclination, rad, in [0, π].
    pub inc_rad: f64,
    /// Right ascension of the ascending node, rad, in [0, 2π).
    pub raan_rad: f64,
    /// Argument of periapsis, rad, in [0, 2π).
    pub argp_rad: f64,
    /// True anomaly, rad, in [0, 2π).
    pub true_anomaly_rad: f64,
    /// Apoapsis radius less the reference radius, m.
    pub apoapsis_alt_m: f64,
    /// Periapsis radius less the reference radius, m.
    pub periapsis_alt_m: f64,
    /// Inertial speed, m/s.
    pub speed_m_s: f64,
    /// Inertial flight-path angle: of the inertial velocity above the plane normal to the
    /// radius, rad.
    pub flight_path_angle_rad: f64,
    /// Specific orbital energy v²/2 − μ/r, J/kg.
    pub energy_j_kg: f64,
}

impl OrbitalElements {
    /// Every element NaN (no orbit to speak of: no μ, a flat Earth).
    pub const UNDEFINED: OrbitalElements = OrbitalElements {
        sma_m: f64::NAN,
        ecc: f64::NAN,
        inc_rad: f64::NAN,
        raan_rad: f64::NAN,
        argp_rad: f64::NAN,
        true_anomaly_rad: f64::NAN,
        apoapsis_alt_m: f64::NAN,
        periapsis_alt_m: f64::NAN,
        speed_m_s: f64::NAN,
        flight_path_angle_rad: f64::NAN,
        energy_j_kg: f64::NAN,
    };

    /// The elements of position `r` (m) and velocity `v` (m/s), both Earth-centred inertial
    /// with z along the spin axis, about a body of gravitational parameter `mu` (m³/s²);
    /// apoapsis and periapsis heights above `radius_m`.
    pub fn of(r: &Vector3<f64>, v: &Vector3<f64>, mu: f64, radius_m: f64) -> OrbitalElements {
        let (rn, vn) = (r.norm(), v.norm());
        if !(mu > 0.0 && rn > 0.0 && rn.is_finite() && vn.is_finite()) {
            return OrbitalElements::UNDEFINED;
        }
        let tau = std::f64::consts::TAU;
        let wrap = |a: f64| a.rem_euclid(tau);
        let h = r.cross(v);
        let hn = h.norm();
        let energy = 0.5 * vn * vn - mu / rn;
        // The eccentricity vector points at periapsis.
        let e_vec = (v.cross(&h) / mu) - r / rn;
        let ecc = e_vec.norm();
        let p = hn * hn / mu;
        let sma = if (ecc - 1.0).abs() < 1e-12 {
            f64::NAN
        } else {
            -mu / (2.0 * energy)
        };
        let inc = if hn > 0.0 {
            (h.z / hn).clamp(-1.0, 1.0).acos()
        } else {
            f64::NAN
        };
        // The node vector, toward the ascending node.
        let n = Vector3::z().cross(&h);
        let nn = n.norm();
        let equatorial = !(nn > 1e-11 * hn);
        let circular = !(ecc > 1e-11);
        let raan = if equatorial {
            f64::NAN
        } else {
            wrap(n.y.atan2(n.x))
        };
        // Angles within the orbit's plane, by atan2 of the sine (along h) and the cosine.
        let angle = |from: &Vector3<f64>, to: &Vector3<f64>| {
            wrap((from.cross(to).dot(&h) / hn).atan2(from.dot(to)))
        };
        let argp = if equatorial || circular {
            f64::NAN
        } else {
            angle(&n, &e_vec)
        };
        let nu = if circular || hn == 0.0 {
            f64::NAN
        } else {
            angle(&e_vec, r)
        };
        let r_peri = p / (1.0 + ecc);
        let r_apo = if ecc < 1.0 { p / (1.0 - ecc) } else { f64::NAN };
        OrbitalElements {
            sma_m: sma,
            ecc,
            inc_rad: inc,
            raan_rad: raan,
            argp_rad: argp,
            true_anomaly_rad: nu,
            apoapsis_alt_m: r_apo - radius_m,
            periapsis_alt_m: r_peri - radius_m,
            speed_m_s: vn,
            flight_path_angle_rad: (r.dot(v) / (rn * vn)).clamp(-1.0, 1.0).asin(),
            energy_j_kg: energy,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MU: f64 = 3.986004418e14;
    const RE: f64 = 6_378_137.0;

    /// The state of given elements (perifocal, then rotated by raan, inc, argp), the inverse
    /// of [`OrbitalElements::of`], written from the textbook's COE2RV.
    fn state(
        a: f64,
        e: f64,
        i: f64,
        raan: f64,
        argp: f64,
        nu: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let p = a * (1.0 - e * e);
        let r_pf = Vector3::new(nu.cos(), nu.sin(), 0.0) * (p / (1.0 + e * nu.cos()));
        let v_pf = Vector3::new(-nu.sin(), e + nu.cos(), 0.0) * (MU / p).sqrt();
        let rot = crate::na::Rotation3::from_axis_angle(&Vector3::z_axis(), raan)
            * crate::na::Rotation3::from_axis_angle(&Vector3::x_axis(), i)
            * crate::na::Rotation3::from_axis_angle(&Vector3::z_axis(), argp);
        (rot * r_pf, rot * v_pf)
    }

    #[test]
    fn the_elements_of_a_state_built_from_elements_are_those_elements() {
        let (a, e, i, raan, argp, nu) = (7.2e6, 0.12, 0.9, 2.1, 4.0, 1.3);
        let (r, v) = state(a, e, i, raan, argp, nu);
        let o = OrbitalElements::of(&r, &v, MU, RE);
        for (got, want) in [
            (o.sma_m, a),
            (o.ecc, e),
            (o.inc_rad, i),
            (o.raan_rad, raan),
            (o.argp_rad, argp),
            (o.true_anomaly_rad, nu),
        ] {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
        assert!((o.apoapsis_alt_m - (a * (1.0 + e) - RE)).abs() < 1e-6);
        assert!((o.periapsis_alt_m - (a * (1.0 - e) - RE)).abs() < 1e-6);
        assert!((o.energy_j_kg + MU / (2.0 * a)).abs() < 1e-9 * MU / a);
    }

    #[test]
    fn undefined_elements_are_nan_and_the_rest_stand() {
        // Circular and equatorial: no node, no periapsis.
        let r = Vector3::new(7e6, 0.0, 0.0);
        let v = Vector3::new(0.0, (MU / 7e6).sqrt(), 0.0);
        let o = OrbitalElements::of(&r, &v, MU, RE);
        assert!(o.ecc < 1e-12 && o.inc_rad.abs() < 1e-15);
        assert!(o.raan_rad.is_nan() && o.argp_rad.is_nan() && o.true_anomaly_rad.is_nan());
        assert!(
            (o.apoapsis_alt_m - (7e6 - RE)).abs() < 1e-6 && o.flight_path_angle_rad.abs() < 1e-15
        );
        // Escaping: no apoapsis, a negative semi-major axis.
        let o = OrbitalElements::of(&r, &(v * 1.5), MU, RE);
        assert!(o.ecc > 1.0 && o.sma_m < 0.0 && o.apoapsis_alt_m.is_nan());
        assert!(
            (o.periapsis_alt_m - (7e6 - RE)).abs() < 1e-6,
            "{}",
            o.periapsis_alt_m
        );
        // No gravity, no orbit.
        assert!(OrbitalElements::of(&r, &v, f64::NAN, RE).sma_m.is_nan());
    }
}

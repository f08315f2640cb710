//! Physical constants of the Earth model (WGS84 and the paper's values, `DESIGN.md` §4).

/// WGS84 semi-major axis (equatorial radius), m.
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS84 flattening, dimensionless.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS84 semi-minor axis (polar radius) b = a (1 − f), m.
pub const WGS84_B_M: f64 = WGS84_A_M * (1.0 - WGS84_F);
/// WGS84 first eccentricity squared e² = f (2 − f), dimensionless.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);
/// Earth's gravitational parameter μ (WGS84, atmosphere included), m³/s².
pub const MU_EARTH_M3_S2: f64 = 3.986_004_418e14;
/// Second zonal harmonic J2 (unnormalised) as used by the paper, dimensionless.
pub const J2_EARTH: f64 = 1.082_63e-3;
/// Earth's rotation rate ωe, rad/s.
pub const OMEGA_EARTH_RAD_S: f64 = 7.292_115e-5;
/// Standard gravity g0 (defines Isp in seconds and the US76 geopotential metre), m/s².
pub const G0_M_S2: f64 = 9.806_65;
/// Standard sea-level pressure, Pa.
pub const P_SEA_LEVEL_PA: f64 = 101_325.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_wgs84_constants_match_published_values() {
        // NIMA TR8350.2 Table 3.1 prints b = 6356752.3142 m and e² = 6.69437999014e-3.
        assert!((WGS84_B_M - 6_356_752.314_2).abs() < 1e-4);
        assert!((WGS84_E2 - 6.694_379_990_14e-3).abs() < 1e-14);
    }
}

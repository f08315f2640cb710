//! US Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), −5 km to 1000 km.
//!
//! * Below 86 km (geometric): the standard's seven geopotential layers, exactly (its
//!   eqs. 18, 23, 33a/b, 42), with its constants R* = 8314.32 J/(kmol·K), M0 = 28.9644 kg/kmol,
//!   g0′ = 9.80665, r0 = 6356766 m. Between 80 and 86 km the kinetic temperature is
//!   T = T_M·M/M0 with the standard's Table 8 ratio, which is what makes T = 186.87 K at 86 km
//!   while the molecular-scale temperature there is 186.946 K. Pressure and density do not
//!   depend on that ratio (ρ = p M0 / (R* T_M)).
//! * 86–1000 km: pressure and density from the standard's Table I, ln p and ln ρ linear in h
//!   between nodes (the nodes at 86 km are the layer formulas' own values, which agree with
//!   the printed 0.37338 Pa and 6.958e-6 kg/m³, so the profile is continuous there).
//!   Temperature is the standard's defining kinetic-temperature profile (its eqs. 25–31:
//!   isothermal to 91 km, elliptical to 110 km, +12 K/km to 120 km, exponential toward
//!   T∞ = 1000 K), which is what Table I prints; a linear interpolation of T between 5 km
//!   nodes would be off by up to ~4 K in the elliptical segment near 108 km.
//! * Below −5 km the state is held at its −5 km value (no part of a flight is there; the
//!   clamp keeps numbers finite). Above 1000 km: vacuum, T = 1000 K. NaN gives NaN.
//!
//! Speed of sound is √(1.4 R T) with R = R*/M0 and the kinetic T everywhere, so it stays
//! continuous at 86 km; between 80 and 86 km this is up to 2.1e-4 below the standard's
//! printed sound speeds (which use T_M), and above 86 km the standard defines none.
//!
//! Sources of the tabulated values (both transcriptions of Table I, geometric-altitude pages
//! 68–73, found in stored public code and cross-checked against each other — p M/(R* T) with
//! the standard's tabulated M reproduces every printed ρ to < 0.09 %, i.e. within the 3–4
//! digits M is printed to — and against the printed T at 25 altitudes, see the tests):
//! * pressure: the data file of an open-source US76 model for NASA's Trick simulation
//!   environment ("STD1976", refs N77-16482), 5 significant digits, 86–1000 km; the 100 km
//!   value, missing there, is the 3.2011e-2 Pa that several independent transcriptions print;
//! * density: a golden-vector generator that transcribes Table I row by row with document
//!   page numbers (pages 68–73), 4 significant digits.
//!
//! The nodes include every one the reference reconstruction used (`shared/reference/README.md`
//! §2: 86, 90, 95, 100, 110, 120, 130, 150, 200 km).

use std::sync::LazyLock;

use super::constants::{G0_M_S2, P_SEA_LEVEL_PA};

/// Universal gas constant as defined by US76, J/(kmol·K).
pub const R_STAR_J_KMOL_K: f64 = 8314.32;
/// Sea-level mean molecular weight of air (US76), kg/kmol.
pub const M0_KG_KMOL: f64 = 28.9644;
/// Specific gas constant of air R = R*/M0, J/(kg·K).
pub const R_AIR_J_KG_K: f64 = R_STAR_J_KMOL_K / M0_KG_KMOL;
/// Effective Earth radius of the US76 geopotential altitude H = r0 h / (r0 + h), m.
pub const R0_GEOPOTENTIAL_M: f64 = 6_356_766.0;
/// Ratio of specific heats of air (US76), dimensionless.
pub const GAMMA_AIR: f64 = 1.4;
/// Lowest altitude of the model; below it the state is held, m.
pub const MIN_ALT_M: f64 = -5000.0;
/// Top of the model; above it the atmosphere is vacuum, m.
pub const MAX_ALT_M: f64 = 1_000_000.0;

const T0_K: f64 = 288.15;
/// Exospheric temperature T∞, K.
const T_INF_K: f64 = 1000.0;

/// The thermodynamic state of the air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereState {
    /// Kinetic temperature, K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Speed of sound √(γ R T), m/s.
    pub speed_of_sound_m_s: f64,
}

/// Which atmosphere the vehicle flies through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Atmosphere {
    /// US Standard Atmosphere 1976 ([`us76`]).
    #[default]
    Us76,
    /// No air: zero pressure and density; temperature and speed of sound still follow US76
    /// so that a Mach number stays defined.
    Vacuum,
}

impl Atmosphere {
    /// The state at geometric altitude `alt_m` (m above the ellipsoid).
    pub fn at(&self, alt_m: f64) -> AtmosphereState {
        let s = us76(alt_m);
        match self {
            Atmosphere::Us76 => s,
            Atmosphere::Vacuum => AtmosphereState {
                pressure_pa: 0.0,
                density_kg_m3: 0.0,
                ..s
            },
        }
    }
}

impl Atmosphere {
    /// The first geometric altitude more than `margin` m beyond `alt_m` (above it when
    /// `rising`) at which the air's profile turns: a base of one of US76's seven layers, where
    /// the temperature's gradient changes and with it the slopes of the density and the speed
    /// of sound, or the top of the layers at 86 km. None beyond them, and in a vacuum, whose
    /// pressure and density are zero throughout.
    pub fn kink_altitude_toward(&self, alt_m: f64, rising: bool, margin: f64) -> Option<f64> {
        if *self == Atmosphere::Vacuum {
            return None;
        }
        let geometric = |h: f64| R0_GEOPOTENTIAL_M * h / (R0_GEOPOTENTIAL_M - h);
        let bases = H_B[1..7].iter().map(|&h| geometric(h)).chain([86_000.0]);
        if rising {
            bases.filter(|&z| z > alt_m + margin).reduce(f64::min)
        } else {
            bases.filter(|&z| z < alt_m - margin).reduce(f64::max)
        }
    }
}

/// US Standard Atmosphere 1976 at geometric altitude `alt_m` (m); see the module notes for
/// the treatment of each altitude band.
pub fn us76(alt_m: f64) -> AtmosphereState {
    if alt_m.is_nan() {
        return AtmosphereState {
            temperature_k: f64::NAN,
            pressure_pa: f64::NAN,
            density_kg_m3: f64::NAN,
            speed_of_sound_m_s: f64::NAN,
        };
    }
    let z = alt_m.max(MIN_ALT_M);
    let (t, p, rho) = if z < 86_000.0 {
        let (tm, p) = lower(z);
        (
            tm * molecular_weight_ratio(z),
            p,
            p * M0_KG_KMOL / (R_STAR_J_KMOL_K * tm),
        )
    } else if z <= MAX_ALT_M {
        let up = &*UPPER;
        let zk = z / 1000.0;
        (
            upper_temperature(up, zk),
            log_linear(&up.p_km, &up.ln_p, zk),
            log_linear(&up.rho_km, &up.ln_rho, zk),
        )
    } else {
        (T_INF_K, 0.0, 0.0)
    };
    AtmosphereState {
        temperature_k: t,
        pressure_pa: p,
        density_kg_m3: rho,
        speed_of_sound_m_s: (GAMMA_AIR * R_AIR_J_KG_K * t).sqrt(),
    }
}

/// Geopotential altitude (m′) of geometric altitude `z_m` (m), US76 eq. 18.
pub fn geopotential_altitude_m(z_m: f64) -> f64 {
    R0_GEOPOTENTIAL_M * z_m / (R0_GEOPOTENTIAL_M + z_m)
}

/// Base geopotential heights H_b of the seven layers and the top (86 km geometric), m′.
const H_B: [f64; 8] = [
    0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, 84_852.0,
];
/// Molecular-scale temperature gradients L_M,b, K/m′.
const L_B: [f64; 7] = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002];

/// Hydrostatic constant g0′ M0 / R*, K/m′.
const G_M_R: f64 = G0_M_S2 * M0_KG_KMOL / R_STAR_J_KMOL_K;

/// Layer base values (T_M,b in K, p_b in Pa), propagated up from sea level as the standard
/// does, so every layer is continuous with the one below by construction.
static BASES: LazyLock<([f64; 8], [f64; 8])> = LazyLock::new(|| {
    let mut t = [T0_K; 8];
    let mut p = [P_SEA_LEVEL_PA; 8];
    for b in 0..7 {
        let dh = H_B[b + 1] - H_B[b];
        t[b + 1] = t[b] + L_B[b] * dh;
        p[b + 1] = layer_pressure(p[b], t[b], L_B[b], dh);
    }
    (t, p)
});

fn layer_pressure(p_b: f64, t_b: f64, lapse: f64, dh: f64) -> f64 {
    if lapse == 0.0 {
        p_b * (-G_M_R * dh / t_b).exp()
    } else {
        p_b * (t_b / (t_b + lapse * dh)).powf(G_M_R / lapse)
    }
}

/// Molecular-scale temperature (K) and pressure (Pa) below 86 km from the layer formulas.
/// The top layer is used up to z = 86 km exactly (H = 84852.05 m′, 5 cm past its nominal
/// top of 84852 m′, which the standard rounds to "86 km").
fn lower(z_m: f64) -> (f64, f64) {
    let h = geopotential_altitude_m(z_m);
    let b = H_B[1..7].partition_point(|&hb| hb <= h);
    let (t, p) = &*BASES;
    let dh = h - H_B[b];
    (t[b] + L_B[b] * dh, layer_pressure(p[b], t[b], L_B[b], dh))
}

/// M/M0 between 80 and 86 km geometric at 0.5 km steps (US76 Table 8, geometric column).
const M_RATIO_80_86: [f64; 13] = [
    1.000_000, 0.999_996, 0.999_989, 0.999_971, 0.999_941, 0.999_909, 0.999_870, 0.999_829,
    0.999_786, 0.999_741, 0.999_694, 0.999_641, 0.999_579,
];

fn molecular_weight_ratio(z_m: f64) -> f64 {
    if z_m <= 80_000.0 {
        return 1.0;
    }
    let x = ((z_m - 80_000.0) / 500.0).min(12.0);
    let i = (x.floor() as usize).min(11);
    let f = x - i as f64;
    M_RATIO_80_86[i] + f * (M_RATIO_80_86[i + 1] - M_RATIO_80_86[i])
}

/// US76 Table I pressure above 86 km: (geometric altitude km, Pa). See the module notes.
const P_TABLE: [(f64, f64); 88] = [
    (86.0, 3.7338e-1),
    (87.0, 3.1259e-1),
    (88.0, 2.6173e-1),
    (89.0, 2.1919e-1),
    (90.0, 1.8359e-1),
    (91.0, 1.5381e-1),
    (93.0, 1.0801e-1),
    (95.0, 7.5966e-2),
    (97.0, 5.3571e-2),
    (99.0, 3.7948e-2),
    (100.0, 3.2011e-2),
    (101.0, 2.7192e-2),
    (103.0, 1.9742e-2),
    (105.0, 1.4477e-2),
    (107.0, 1.0751e-2),
    (109.0, 8.1142e-3),
    (110.0, 7.1042e-3),
    (111.0, 6.2614e-3),
    (112.0, 5.5547e-3),
    (113.0, 4.9570e-3),
    (114.0, 4.4473e-3),
    (115.0, 4.0096e-3),
    (116.0, 3.6312e-3),
    (117.0, 3.3022e-3),
    (118.0, 3.0144e-3),
    (119.0, 2.7615e-3),
    (120.0, 2.5382e-3),
    (125.0, 1.7354e-3),
    (130.0, 1.2505e-3),
    (135.0, 9.3568e-4),
    (140.0, 7.2028e-4),
    (145.0, 5.6691e-4),
    (150.0, 4.5422e-4),
    (160.0, 3.0395e-4),
    (170.0, 2.1210e-4),
    (180.0, 1.5271e-4),
    (190.0, 1.1266e-4),
    (200.0, 8.4736e-5),
    (210.0, 6.4756e-5),
    (220.0, 5.0149e-5),
    (230.0, 3.9276e-5),
    (240.0, 3.1059e-5),
    (250.0, 2.4767e-5),
    (260.0, 1.9894e-5),
    (270.0, 1.6083e-5),
    (280.0, 1.3076e-5),
    (290.0, 1.0683e-5),
    (300.0, 8.7704e-6),
    (310.0, 7.2285e-6),
    (320.0, 5.9796e-6),
    (330.0, 4.9630e-6),
    (340.0, 4.1320e-6),
    (350.0, 3.4498e-6),
    (360.0, 2.8878e-6),
    (370.0, 2.4234e-6),
    (380.0, 2.0384e-6),
    (390.0, 1.7184e-6),
    (400.0, 1.4518e-6),
    (410.0, 1.2291e-6),
    (420.0, 1.0427e-6),
    (430.0, 8.8645e-7),
    (440.0, 7.5517e-7),
    (450.0, 6.4468e-7),
    (460.0, 5.5155e-7),
    (470.0, 4.7292e-7),
    (480.0, 4.0642e-7),
    (490.0, 3.5011e-7),
    (500.0, 3.0236e-7),
    (525.0, 2.1200e-7),
    (550.0, 1.5137e-7),
    (575.0, 1.1028e-7),
    (600.0, 8.2130e-8),
    (625.0, 6.2601e-8),
    (650.0, 4.8865e-8),
    (675.0, 3.9048e-8),
    (700.0, 3.1908e-8),
    (725.0, 2.6611e-8),
    (750.0, 2.2599e-8),
    (775.0, 1.9493e-8),
    (800.0, 1.7036e-8),
    (825.0, 1.5051e-8),
    (850.0, 1.3415e-8),
    (875.0, 1.2043e-8),
    (900.0, 1.0873e-8),
    (925.0, 9.8635e-9),
    (950.0, 8.9816e-9),
    (975.0, 8.2043e-9),
    (1000.0, 7.5138e-9),
];

/// US76 Table I density above 86 km: (geometric altitude km, kg/m³). See the module notes.
const RHO_TABLE: [(f64, f64); 101] = [
    (86.0, 6.958e-6),
    (87.0, 5.824e-6),
    (88.0, 4.875e-6),
    (89.0, 4.081e-6),
    (90.0, 3.416e-6),
    (91.0, 2.860e-6),
    (92.0, 2.393e-6),
    (93.0, 2.000e-6),
    (94.0, 1.670e-6),
    (95.0, 1.393e-6),
    (96.0, 1.162e-6),
    (97.0, 9.685e-7),
    (98.0, 8.071e-7),
    (99.0, 6.725e-7),
    (100.0, 5.604e-7),
    (102.0, 3.935e-7),
    (104.0, 2.769e-7),
    (106.0, 1.954e-7),
    (108.0, 1.381e-7),
    (110.0, 9.708e-8),
    (112.0, 6.838e-8),
    (114.0, 4.975e-8),
    (116.0, 3.720e-8),
    (118.0, 2.847e-8),
    (120.0, 2.222e-8),
    (122.0, 1.767e-8),
    (124.0, 1.428e-8),
    (126.0, 1.171e-8),
    (128.0, 9.717e-9),
    (130.0, 8.152e-9),
    (132.0, 6.904e-9),
    (134.0, 5.897e-9),
    (136.0, 5.074e-9),
    (138.0, 4.396e-9),
    (140.0, 3.831e-9),
    (142.0, 3.358e-9),
    (144.0, 2.958e-9),
    (146.0, 2.618e-9),
    (148.0, 2.326e-9),
    (150.0, 2.076e-9),
    (155.0, 1.585e-9),
    (160.0, 1.233e-9),
    (165.0, 9.750e-10),
    (170.0, 7.815e-10),
    (175.0, 6.339e-10),
    (180.0, 5.194e-10),
    (185.0, 4.295e-10),
    (190.0, 3.581e-10),
    (195.0, 3.006e-10),
    (200.0, 2.541e-10),
    (205.0, 2.160e-10),
    (210.0, 1.846e-10),
    (215.0, 1.585e-10),
    (220.0, 1.367e-10),
    (225.0, 1.184e-10),
    (230.0, 1.029e-10),
    (235.0, 8.979e-11),
    (240.0, 7.858e-11),
    (245.0, 6.898e-11),
    (250.0, 6.073e-11),
    (255.0, 5.360e-11),
    (260.0, 4.742e-11),
    (265.0, 4.206e-11),
    (270.0, 3.738e-11),
    (275.0, 3.329e-11),
    (280.0, 2.971e-11),
    (285.0, 2.656e-11),
    (290.0, 2.378e-11),
    (295.0, 2.133e-11),
    (300.0, 1.916e-11),
    (310.0, 1.552e-11),
    (320.0, 1.264e-11),
    (340.0, 8.503e-12),
    (360.0, 5.805e-12),
    (380.0, 4.013e-12),
    (400.0, 2.803e-12),
    (420.0, 1.975e-12),
    (440.0, 1.402e-12),
    (460.0, 1.002e-12),
    (480.0, 7.208e-13),
    (500.0, 5.215e-13),
    (525.0, 3.509e-13),
    (550.0, 2.384e-13),
    (575.0, 1.637e-13),
    (600.0, 1.137e-13),
    (625.0, 7.998e-14),
    (650.0, 5.712e-14),
    (675.0, 4.148e-14),
    (700.0, 3.070e-14),
    (725.0, 2.318e-14),
    (750.0, 1.788e-14),
    (775.0, 1.410e-14),
    (800.0, 1.136e-14),
    (825.0, 9.339e-15),
    (850.0, 7.824e-15),
    (875.0, 6.664e-15),
    (900.0, 5.759e-15),
    (925.0, 5.038e-15),
    (950.0, 4.453e-15),
    (975.0, 3.968e-15),
    (1000.0, 3.561e-15),
];

/// Precomputed upper-atmosphere data: node altitudes (km), logarithms of the node values
/// with the 86 km nodes taken from the layer formulas, and the temperature constants.
struct Upper {
    p_km: Vec<f64>,
    ln_p: Vec<f64>,
    rho_km: Vec<f64>,
    ln_rho: Vec<f64>,
    /// Isothermal 86–91 km kinetic temperature T7, K (the standard prints 186.8673).
    t7: f64,
    /// Centre T_c of the 91–110 km elliptical segment, K (the standard prints 263.1905).
    tc: f64,
    /// Semi-axis a of the elliptical segment, km (the standard prints −19.9429).
    a_km: f64,
}

/// Amplitude A of the 91–110 km elliptical temperature segment, K (US76).
const ELLIPSE_A_K: f64 = -76.3232;

static UPPER: LazyLock<Upper> = LazyLock::new(|| {
    let (tm86, p86) = lower(86_000.0);
    let rho86 = p86 * M0_KG_KMOL / (R_STAR_J_KMOL_K * tm86);
    let t7 = tm86 * molecular_weight_ratio(86_000.0);
    let mut ln_p: Vec<f64> = P_TABLE.iter().map(|&(_, p)| p.ln()).collect();
    let mut ln_rho: Vec<f64> = RHO_TABLE.iter().map(|&(_, r)| r.ln()).collect();
    ln_p[0] = p86.ln();
    ln_rho[0] = rho86.ln();
    // T_c and a are re-derived from T7 and the conditions T(91) = T7 and T(110) = 240 K
    // (the standard's own construction), so the profile is exactly continuous; they move
    // by < 1e-4 K and < 3e-5 km from the printed constants.
    let tc = t7 - ELLIPSE_A_K;
    let q = (240.0 - tc) / ELLIPSE_A_K;
    let a_km = -19.0 / (1.0 - q * q).sqrt();
    Upper {
        p_km: P_TABLE.iter().map(|&(z, _)| z).collect(),
        ln_p,
        rho_km: RHO_TABLE.iter().map(|&(z, _)| z).collect(),
        ln_rho,
        t7,
        tc,
        a_km,
    }
});

/// Kinetic temperature above 86 km (K) at geometric altitude `zk` (km), US76 eqs. 25–31.
fn upper_temperature(up: &Upper, zk: f64) -> f64 {
    if zk < 91.0 {
        up.t7
    } else if zk < 110.0 {
        let x = (zk - 91.0) / up.a_km;
        up.tc + ELLIPSE_A_K * (1.0 - x * x).max(0.0).sqrt()
    } else if zk < 120.0 {
        240.0 + 12.0 * (zk - 110.0)
    } else {
        const R0_KM: f64 = R0_GEOPOTENTIAL_M / 1000.0;
        let xi = (zk - 120.0) * (R0_KM + 120.0) / (R0_KM + zk);
        // λ = L_K,9 / (T∞ − T10) = 12 / 640 per km.
        T_INF_K - (T_INF_K - 360.0) * (-(12.0 / 640.0) * xi).exp()
    }
}

/// exp of the linear interpolation of `ln_v` over `x` at `xq` (`xq` within the nodes).
fn log_linear(x: &[f64], ln_v: &[f64], xq: f64) -> f64 {
    let n = x.len();
    let i = x.partition_point(|&xi| xi <= xq).clamp(1, n - 1) - 1;
    let f = (xq - x[i]) / (x[i + 1] - x[i]);
    (ln_v[i] + f * (ln_v[i + 1] - ln_v[i])).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profiles_kinks_are_the_layer_bases_where_the_temperatures_gradient_changes() {
        // The tropopause, 11 km geopotential: z = r0 H / (r0 − H) = 11 019.1 m.
        let tropopause = 6_356_766.0 * 11_000.0 / (6_356_766.0 - 11_000.0);
        let k = Atmosphere::Us76
            .kink_altitude_toward(0.0, true, 0.0)
            .unwrap();
        assert!(
            (k - tropopause).abs() < 1e-9 && (k - 11_019.1).abs() < 0.05,
            "{k}"
        );
        // Each is a kink indeed: the temperature's slope differs on either side.
        let slope = |a: f64, b: f64| (us76(b).temperature_k - us76(a).temperature_k) / (b - a);
        let mut z = 0.0;
        while let Some(next) = Atmosphere::Us76.kink_altitude_toward(z, true, 1e-6) {
            if next < 86_000.0 {
                let (below, above) = (
                    slope(next - 10.0, next - 1.0),
                    slope(next + 1.0, next + 10.0),
                );
                assert!(
                    (below - above).abs() > 1e-4,
                    "{next} m: {below} vs {above} K/m"
                );
            }
            z = next;
        }
        assert_eq!(z, 86_000.0);
        assert_eq!(
            Atmosphere::Us76.kink_altitude_toward(90_000.0, true, 0.0),
            None
        );
        // Downwards, and within the margin a base counts as passed.
        assert_eq!(
            Atmosphere::Us76.kink_altitude_toward(tropopause + 100.0, false, 0.0),
            Some(tropopause)
        );
        assert_eq!(
            Atmosphere::Us76.kink_altitude_toward(tropopause + 1e-6, false, 1e-3),
            None
        );
        // No air, no kink in the drag it gives.
        assert_eq!(
            Atmosphere::Vacuum.kink_altitude_toward(0.0, true, 0.0),
            None
        );
    }

    /// Half a unit in the last printed digit of a table entry such as "8.2196e-6" or "54048".
    fn half_unit(printed: &str) -> f64 {
        let (mant, exp) = match printed.split_once('e') {
            Some((m, e)) => (m, e.parse::<i32>().unwrap()),
            None => (printed, 0),
        };
        let decimals = mant.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
        0.5 * 10f64.powi(exp - decimals)
    }

    fn check(what: &str, z: f64, got: f64, printed: &str) {
        let want: f64 = printed.parse().unwrap();
        // The standard's tables are rounded from the same formulas, but its pages were computed
        // with slightly different arithmetic (and the 10 km row reads 2.6500 where the formula
        // gives 2.64999): agreement within one unit of the last printed digit, plus 1e-9
        // relative for our own arithmetic.
        let tol = 2.0 * half_unit(printed) + 1e-9 * want.abs();
        assert!(
            (got - want).abs() <= tol,
            "{what} at {z} m: got {got}, table {printed} (tolerance {tol:e})"
        );
    }

    /// Table I, geometric-altitude pages 53–68 (T as printed is T_M below 86 km; pressure
    /// printed in mb, given here in Pa with the same digits).
    const GEOMETRIC_ROWS: [(f64, &str, &str, &str); 23] = [
        (0.0, "288.150", "101325", "1.2250"),
        (1_000.0, "281.651", "89876", "1.1117"),
        (2_000.0, "275.154", "79501", "1.0066"),
        (5_000.0, "255.676", "54048", "7.3643e-1"),
        (10_000.0, "223.252", "2.6500e4", "4.1351e-1"),
        (11_000.0, "216.774", "2.2700e4", "3.6480e-1"),
        (15_000.0, "216.650", "12111", "1.9476e-1"),
        (20_000.0, "216.650", "5529.3", "8.8910e-2"),
        (25_000.0, "221.552", "2549.2", "4.0084e-2"),
        (30_000.0, "226.509", "1197.0", "1.8410e-2"),
        (32_000.0, "228.490", "889.06", "1.3555e-2"),
        (36_000.0, "239.282", "498.52", "7.2579e-3"),
        (40_000.0, "250.350", "287.14", "3.9957e-3"),
        (45_000.0, "264.164", "149.10", "1.9663e-3"),
        (47_400.0, "270.650", "110.22", "1.4187e-3"),
        (50_000.0, "270.650", "79.779", "1.0269e-3"),
        (55_000.0, "260.771", "42.525", "5.6810e-4"),
        (60_000.0, "247.021", "21.958", "3.0968e-4"),
        (65_000.0, "233.292", "10.929", "1.6321e-4"),
        (70_000.0, "219.585", "5.2209", "8.2829e-5"),
        (75_000.0, "208.399", "2.3881", "3.9921e-5"),
        (80_000.0, "198.639", "1.0524", "1.8458e-5"),
        (85_000.0, "188.893", "0.44568", "8.2196e-6"),
    ];

    /// Table I, geopotential-altitude pages (H in m′), as used by the `ussa1976` package's
    /// tests; these include the layer bases of Table 4.
    const GEOPOTENTIAL_ROWS: [(f64, &str, &str, &str); 20] = [
        (200.0, "286.850", "98945", "1.2017"),
        (1_450.0, "278.725", "85076", "1.0633"),
        (5_250.0, "254.025", "52239", "7.1641e-1"),
        (6_500.0, "245.900", "44034", "6.2384e-1"),
        (9_800.0, "224.450", "27255", "4.2304e-1"),
        (11_000.0, "216.65", "22632", "3.6392e-1"),
        (17_900.0, "216.650", "7624.1", "1.2259e-1"),
        (20_000.0, "216.65", "5474.8", "8.8035e-2"),
        (24_800.0, "221.450", "2589.6", "4.0739e-2"),
        (27_100.0, "223.750", "1819.4", "2.8328e-2"),
        (32_000.0, "228.65", "868.01", "1.3225e-2"),
        (37_200.0, "243.210", "408.70", "5.8542e-3"),
        (40_000.0, "251.050", "277.52", "3.8510e-3"),
        (47_000.0, "270.65", "110.90", "1.4275e-3"),
        (49_400.0, "270.650", "81.919", "1.0544e-3"),
        (51_000.0, "270.65", "66.938", "8.6160e-4"),
        (61_500.0, "241.250", "16.456", "2.3764e-4"),
        (71_000.0, "214.65", "3.9564", "6.4211e-5"),
        (79_500.0, "197.650", "0.96649", "1.7035e-5"),
        (84_000.0, "188.650", "0.43598", "8.0510e-6"),
    ];

    fn geometric_of(h: f64) -> f64 {
        R0_GEOPOTENTIAL_M * h / (R0_GEOPOTENTIAL_M - h)
    }

    /// T_M from the state (undoing the 80–86 km M/M0 factor) to compare with printed T_M.
    fn tm_of(z: f64) -> f64 {
        us76(z).temperature_k / molecular_weight_ratio(z)
    }

    #[test]
    fn layers_below_86_km_match_table_one() {
        for &(z, t, p, rho) in &GEOMETRIC_ROWS {
            let s = us76(z);
            check("T_M", z, tm_of(z), t);
            check("p", z, s.pressure_pa, p);
            check("rho", z, s.density_kg_m3, rho);
        }
        for &(h, t, p, rho) in &GEOPOTENTIAL_ROWS {
            let z = geometric_of(h);
            let s = us76(z);
            check("T_M", z, tm_of(z), t);
            check("p", z, s.pressure_pa, p);
            check("rho", z, s.density_kg_m3, rho);
        }
    }

    #[test]
    fn kinetic_temperature_between_80_and_86_km_carries_the_molecular_weight_ratio() {
        // At 85 km T_M = 188.893 K (Table I) and M/M0 = 0.999694 (Table 8).
        let t = us76(85_000.0).temperature_k;
        assert!((t - 188.893 * 0.999_694).abs() < 1e-3, "{t}");
        // At 86 km the kinetic temperature is the 186.87 K of the tables, T_M is 186.946 K.
        let t = us76(86_000.0 - 1e-6).temperature_k;
        assert!((t - 186.87).abs() < 5e-3, "{t}");
        assert!((tm_of(86_000.0 - 1e-6) - 186.946).abs() < 5e-4);
        assert_eq!(us76(79_000.0).temperature_k, tm_of(79_000.0));
    }

    #[test]
    fn speed_of_sound_matches_table_where_t_equals_t_m() {
        // Table I (geometric) sound speeds, 5 digits.
        for &(z, a) in &[
            (25_000.0, "298.39"),
            (30_000.0, "301.71"),
            (40_000.0, "317.19"),
            (50_000.0, "329.80"),
            (60_000.0, "315.07"),
            (70_000.0, "297.06"),
            (80_000.0, "282.54"),
        ] {
            check("a", z, us76(z).speed_of_sound_m_s, a);
        }
        // Sea level: √(1.4 · 287.0531 · 288.15) = 340.294 m/s.
        assert!((us76(0.0).speed_of_sound_m_s - 340.294).abs() < 1e-3);
    }

    /// Table I above 86 km at the brief's altitudes plus nodes of each temperature segment.
    /// T is printed to 0.01 K (0.1 K at 900–1000 km), p to 5 digits and ρ to 4.
    const UPPER_ROWS: [(f64, &str, &str, &str); 17] = [
        (86.0, "186.87", "3.7338e-1", "6.958e-6"),
        (90.0, "186.87", "1.8359e-1", "3.416e-6"),
        (95.0, "188.42", "7.5966e-2", "1.393e-6"),
        (100.0, "195.08", "3.2011e-2", "5.604e-7"),
        (110.0, "240.00", "7.1042e-3", "9.708e-8"),
        (120.0, "360.00", "2.5382e-3", "2.222e-8"),
        (130.0, "469.27", "1.2505e-3", "8.152e-9"),
        (140.0, "559.63", "7.2028e-4", "3.831e-9"),
        (150.0, "634.39", "4.5422e-4", "2.076e-9"),
        (160.0, "696.29", "3.0395e-4", "1.233e-9"),
        (200.0, "854.56", "8.4736e-5", "2.541e-10"),
        (250.0, "941.33", "2.4767e-5", "6.073e-11"),
        (300.0, "976.01", "8.7704e-6", "1.916e-11"),
        (400.0, "995.83", "1.4518e-6", "2.803e-12"),
        (500.0, "999.24", "3.0236e-7", "5.215e-13"),
        (700.0, "999.97", "3.1908e-8", "3.070e-14"),
        (1000.0, "1000.0", "7.5138e-9", "3.561e-15"),
    ];

    #[test]
    fn upper_atmosphere_matches_table_one() {
        for &(zk, t, p, rho) in &UPPER_ROWS {
            let s = us76(zk * 1000.0);
            check("T", zk * 1000.0, s.temperature_k, t);
            check("p", zk * 1000.0, s.pressure_pa, p);
            check("rho", zk * 1000.0, s.density_kg_m3, rho);
        }
        // Temperatures between the table's nodes, in every segment of the T profile.
        for &(zk, t) in &[
            (92.0, "186.96"),
            (105.0, "208.84"),
            (115.0, "300.00"),
            (125.0, "417.23"),
            (180.0, "790.07"),
            (230.0, "915.78"),
            (600.0, "999.85"),
            (800.0, "999.99"),
        ] {
            check("T", zk * 1000.0, us76(zk * 1000.0).temperature_k, t);
        }
    }

    #[test]
    fn upper_atmosphere_between_nodes_is_within_the_interpolation_error() {
        // Table I values at altitudes that are not nodes of our grids. The log-linear error
        // is Δh²/8 · |d² ln ρ/dh²|; from the tables' second differences that is ≤ 0.35 %
        // at these points (largest at 115 km, where ln ρ bends with the 110 km kink in T).
        for &(zk, rho) in &[
            (105.0, 2.325e-7),
            (115.0, 4.289e-8),
            (350.0, 7.014e-12),
            (450.0, 1.184e-12),
        ] {
            let got = us76(zk * 1000.0).density_kg_m3;
            assert!(
                (got / rho - 1.0).abs() < 3.5e-3,
                "rho at {zk} km: {got} vs {rho}"
            );
        }
        // 92 km pressure (1.2887e-3 mb): 1 km either side, ln p is nearly straight.
        let got = us76(92_000.0).pressure_pa;
        assert!((got / 0.128_87 - 1.0).abs() < 3e-4, "{got}");
    }

    #[test]
    fn tables_obey_the_ideal_gas_law_with_the_standards_molecular_weight() {
        // A transcription gate: where both grids have a node, p M / (R* T) must give the
        // printed ρ within the rounding of M (printed to 4 digits: ≤ 0.13 % at 3.94).
        for &(zk, m) in &[
            (90.0, 28.91),
            (95.0, 28.73),
            (110.0, 27.27),
            (120.0, 26.20),
            (130.0, 25.44),
            (150.0, 24.10),
            (200.0, 21.30),
            (300.0, 17.73),
            (400.0, 15.98),
            (500.0, 14.33),
            (600.0, 11.51),
            (700.0, 8.00),
            (800.0, 5.54),
            (900.0, 4.40),
            (1000.0, 3.94),
        ] {
            let s = us76(zk * 1000.0);
            let rho = s.pressure_pa * m / (R_STAR_J_KMOL_K * s.temperature_k);
            assert!((rho / s.density_kg_m3 - 1.0).abs() < 1.3e-3, "{zk} km");
        }
    }

    fn rel_jump(a: f64, b: f64) -> f64 {
        (a - b).abs() / a.abs().max(b.abs())
    }

    #[test]
    fn continuous_at_every_layer_boundary_and_at_86_km() {
        // Boundaries of the formula layers (geometric) and of the temperature segments.
        let mut z_b: Vec<f64> = H_B[1..].iter().map(|&h| geometric_of(h)).collect();
        z_b.extend([80_000.0, 86_000.0, 91_000.0, 110_000.0, 120_000.0]);
        for &z in &z_b {
            // ±1 µm: the profile's own change over that is < 1e-9 relative (scale height ≥ 6 km).
            let (a, b) = (us76(z - 1e-6), us76(z + 1e-6));
            for (what, x, y) in [
                ("T", a.temperature_k, b.temperature_k),
                ("p", a.pressure_pa, b.pressure_pa),
                ("rho", a.density_kg_m3, b.density_kg_m3),
                ("a", a.speed_of_sound_m_s, b.speed_of_sound_m_s),
            ] {
                assert!(rel_jump(x, y) < 1e-9, "{what} jumps at {z} m: {x} vs {y}");
            }
        }
        // The 86 km nodes from the formulas agree with the printed values to their digits.
        let s = us76(86_000.0);
        check("p", 86e3, s.pressure_pa, "3.7338e-1");
        check("rho", 86e3, s.density_kg_m3, "6.958e-6");
    }

    #[test]
    fn pressure_and_density_fall_monotonically_and_vanish_above_1000_km() {
        let mut prev = us76(MIN_ALT_M);
        let mut z = MIN_ALT_M + 50.0;
        while z <= MAX_ALT_M {
            let s = us76(z);
            assert!(s.pressure_pa < prev.pressure_pa, "p not falling at {z}");
            assert!(
                s.density_kg_m3 < prev.density_kg_m3,
                "rho not falling at {z}"
            );
            assert!(s.temperature_k > 0.0 && s.speed_of_sound_m_s > 0.0);
            prev = s;
            z += 50.0;
        }
        for z in [MAX_ALT_M + 1e-3, 2.0e6, f64::INFINITY] {
            let s = us76(z);
            assert_eq!(
                (s.pressure_pa, s.density_kg_m3, s.temperature_k),
                (0.0, 0.0, 1000.0)
            );
        }
    }

    #[test]
    fn out_of_range_inputs_are_clamped_or_nan_never_a_panic() {
        // Below −5 km the −5 km state is held; it is the first layer's value there.
        let s = us76(MIN_ALT_M);
        assert_eq!(us76(-1.0e6), s);
        assert_eq!(us76(f64::NEG_INFINITY), s);
        let h = geopotential_altitude_m(MIN_ALT_M);
        let t = 288.15 - 0.0065 * h;
        assert!((s.temperature_k - t).abs() < 1e-9);
        assert!((s.pressure_pa - 101_325.0 * (288.15 / t).powf(G_M_R / -0.0065)).abs() < 1e-6);
        let n = us76(f64::NAN);
        assert!(n.temperature_k.is_nan() && n.pressure_pa.is_nan());
        assert!(n.density_kg_m3.is_nan() && n.speed_of_sound_m_s.is_nan());
    }

    #[test]
    fn vacuum_keeps_temperature_and_sound_speed_but_no_air() {
        for z in [0.0, 30_000.0, 150_000.0] {
            let v = Atmosphere::Vacuum.at(z);
            let u = Atmosphere::Us76.at(z);
            assert_eq!((v.pressure_pa, v.density_kg_m3), (0.0, 0.0));
            assert_eq!(v.temperature_k, u.temperature_k);
            assert_eq!(v.speed_of_sound_m_s, u.speed_of_sound_m_s);
            assert_eq!(u, us76(z));
        }
        assert_eq!(Atmosphere::default(), Atmosphere::Us76);
    }
}

//! The perturbation-guidance cut-off functional J(r, v) = k · (r, v) as the vehicle declares
//! it (`computer.guidance.cutoff_gains`); the flight software evaluates it
//! (`crate::fsw::guidance`).
//!
//! The engine is cut when J of the navigated state reaches J* = J(r*, v*), its value at the
//! nominal cut-off. To first order this puts the burnout state on the nominal target whatever
//! the thrust or Isp did on the way: a late (weak) vehicle burns longer, a strong one shorter.

/// Gains of the cut-off functional and its value at the nominal cut-off.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

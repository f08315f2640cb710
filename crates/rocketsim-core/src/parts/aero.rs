//! Aerodynamics: coefficients of a configuration against Mach (the paper's equations 3–6 in
//! the axisymmetric form the reference vehicle declares), and drag of tumbling spent bodies.

use crate::table::Table1;

/// Kind of model.
pub use crate::model::schema::AeroKind;

/// An aerodynamic configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroModel {
    /// Name.
    pub name: String,
    /// Axisymmetric vehicle or tumbling body.
    pub kind: AeroKind,
    /// The sets of segments (sorted indices) this configuration describes.
    pub stacks: Vec<Vec<usize>>,
    /// Segment whose frame the centre of pressure is given in.
    pub acts_on: Option<usize>,
    /// Reference area, m².
    pub reference_area_m2: f64,
    /// Reference length, m.
    pub reference_length_m: f64,
    /// Axial-force (zero-lift drag) coefficient against Mach.
    pub ca: Table1,
    /// Normal-force slope against Mach, per rad.
    pub cn_alpha: Option<Table1>,
    /// Centre of pressure against Mach, m along x of `acts_on`.
    pub x_cp: Option<Table1>,
    /// Pitch damping coefficient against Mach, per rad.
    pub cmq: Option<Table1>,
    /// Scale of the axial-force coefficient (1 nominal).
    pub ca_scale: f64,
    /// Scale of the normal-force slope (1 nominal).
    pub cn_scale: f64,
}

/// Coefficients at one Mach number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroCoefficients {
    /// Axial force / drag coefficient.
    pub ca: f64,
    /// Normal-force slope, per rad.
    pub cn_alpha: f64,
    /// Centre of pressure, m.
    pub x_cp_m: f64,
    /// Pitch damping, per rad.
    pub cmq: f64,
}

impl AeroModel {
    /// Coefficients at `mach` (held constant outside the tables).
    pub fn coefficients(&self, mach: f64) -> AeroCoefficients {
        let get = |t: &Option<Table1>| t.as_ref().map_or(0.0, |t| t.eval_clamped(mach));
        AeroCoefficients {
            ca: self.ca.eval_clamped(mach) * self.ca_scale,
            cn_alpha: get(&self.cn_alpha) * self.cn_scale,
            x_cp_m: get(&self.x_cp),
            cmq: get(&self.cmq),
        }
    }

    /// Whether this configuration describes exactly this set of segments (sorted indices).
    pub fn describes(&self, segments: &[usize]) -> bool {
        self.stacks.iter().any(|s| s.as_slice() == segments)
    }
}

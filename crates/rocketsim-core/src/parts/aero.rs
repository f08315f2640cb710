//! Aerodynamics: the paper's equations 3–6, every term, with coefficients tabulated against
//! Mach or against Mach and an incidence angle.
//!
//! ## The equations and their sign conventions
//!
//! Body axes b: x toward the nose, y in the pitch plane, z completing the right-handed set
//! (DESIGN.md §3). Pitch is the rotation about z, yaw about y, roll about x. With the
//! air-relative velocity (u, v, w) in body axes, α = atan2(−v, u) (positive nose above the
//! velocity) and β = asin(w/V).
//!
//! Force (eqs 3, 4), q̄ = ½ρV²:
//!
//! ```text
//! R = q̄ S (−C_x, C_y, C_z)
//! C_x = C_x0 + C_x^α² α² + C_x^β² β²          (resistance: C_x > 0 pushes the body back)
//! C_y = C_y0 + C_y^α α + C_y^δz δz            (lift, along +y)
//! C_z = C_z^β β + C_z^δy δy                   (side force, along +z)
//! ```
//!
//! The paper writes R_x = q̄ S C_x with C_x called the "air resistance coefficient"; rocketsim
//! takes C_x positive as a resistance, so R_x = −q̄ S C_x (the usual axial-force sign, C_A).
//! The force may instead be declared in wind axes (`force_axes = "wind"`), with the same three
//! slots read as drag C_D (along −x_w, x_w the air-relative velocity), lift C_L (along
//! y_w = (sin α, cos α, 0), perpendicular to it in the body's x-y plane) and side force C_S
//! (along z_w = x_w × y_w): C_D = C_D0 + C_D^α² α² + C_D^β² β², C_L = C_L0 + C_L^α α + C_L^δz δz,
//! C_S = C_S^β β + C_S^δy δy.
//!
//! Moment (eqs 5, 6) about the configuration's moment reference point, with one reference
//! length per body axis (L_x, L_y, L_z; the paper has one L, NASA's check cases take the span
//! for roll and yaw and the chord for pitch) and the dimensionless rates ω̄_i = ω_i L_i / (2V),
//! ω the body's rate relative to the air (the atmosphere turns with the Earth):
//!
//! ```text
//! M = q̄ S (L_x m_x, L_y m_y, L_z m_z)
//! m_x = m_x0 + m_x^β β + m_x^δx δx + m_x^δy δy + m_x^ω̄x ω̄x + m_x^ω̄y ω̄y   (roll)
//! m_y = m_y^β β + m_y^δy δy + m_y^ω̄y ω̄y + m_y^ω̄x ω̄x                     (yaw)
//! m_z = m_z0 + m_z^α α + m_z^δz δz + m_z^ω̄z ω̄z                           (pitch)
//! ```
//!
//! δx, δy, δz are the equivalent roll, yaw and pitch channel deflections (rad), which the force
//! layer recovers from the actual swing angles through the control allocation.
//!
//! ## The three kinds, one model
//!
//! * `full`: every term above, by the paper's names (see [`TERMS`] for the table columns).
//! * `axisymmetric` (the paper vehicle's shorthand): an axial coefficient C_A, a normal-force
//!   slope C_Nα acting at the centre of pressure x_cp, and a pitch/yaw damping C_mq. It maps onto
//!   the full model as C_x0 = C_A, C_y^α = C_Nα, C_z^β = −C_Nα, m_z^α = m_y^β = C_Nα·x_cp/L
//!   (the moment reference point is the origin of the frame x_cp is given in) and
//!   m_y^ω̄y = m_z^ω̄z = C_mq.
//! * `tumbling` (a spent stage): drag only, C_D along the air-relative velocity, through the
//!   body's centre of mass.
//!
//! Each kind is matched once, in [`AeroModel::coefficients`]; the loads of every kind come from
//! the same equations ([`AeroModel::load`]).

use crate::na::Vector3;
use crate::table::{Table1, Table2};

/// One coefficient's table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum CoefficientTable {
    /// Against Mach, held constant outside the table.
    Mach(Table1),
    /// Against Mach and an incidence angle (the table's axis in degrees), held at the edges.
    MachIncidence(Table2),
}

impl CoefficientTable {
    /// The first Mach number more than `margin` beyond `mach` (above it when `rising`) at
    /// which the coefficient's slope along Mach may turn: a kink of a table against Mach, any
    /// Mach node of a table against Mach and incidence. None past the table's end.
    pub fn mach_kink_toward(&self, mach: f64, rising: bool, margin: f64) -> Option<f64> {
        match self {
            CoefficientTable::Mach(t) if rising => t.node_after(mach, margin),
            CoefficientTable::Mach(t) => t.node_before(mach, margin),
            CoefficientTable::MachIncidence(t) => t.x_node_toward(mach, rising, margin),
        }
    }

    /// The value at `mach` and `incidence_rad` (ignored by a table against Mach alone).
    pub fn eval(&self, mach: f64, incidence_rad: f64) -> f64 {
        match self {
            CoefficientTable::Mach(t) => t.eval_clamped(mach),
            // A clamping table only errs on nothing; NaN in gives NaN out.
            CoefficientTable::MachIncidence(t) => {
                t.eval(mach, incidence_rad.to_degrees()).unwrap_or(f64::NAN)
            }
        }
    }
}

/// The angle a 2-D coefficient table's second axis holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Incidence {
    /// The angle of attack α (column `alpha_deg`).
    #[default]
    Alpha,
    /// The total angle of attack, the angle between x_b and the air-relative velocity (column
    /// `alpha_total_deg`): the "general angle of attack" of an axisymmetric body.
    Total,
}

/// The axes the force coefficients are resolved in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ForceAxes {
    /// Body axes: C_x (resistance, along −x_b), C_y, C_z.
    #[default]
    Body,
    /// Wind axes: C_D (along −x_w), C_L, C_S.
    Wind,
}

/// Where the aerodynamic moment is taken and the force acts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum MomentReference {
    /// A point of the acting segment, in its frame, m.
    Point(Vector3<f64>),
    /// The body's centre of mass, wherever it is (a tumbling body: drag without moment).
    CentreOfMass,
}

/// Every coefficient of eqs 4 and 6 at one flight condition. Slopes are per rad (per rad² for
/// the α², β² terms); the rate terms are per unit ω̄. The force slots hold C_D, C_L, C_S for a
/// configuration declared in wind axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroCoefficients {
    /// C_x0: resistance at zero incidence (C_D0 in wind axes).
    pub cx0: f64,
    /// C_x^α²: resistance per α².
    pub cx_alpha2: f64,
    /// C_x^β²: resistance per β².
    pub cx_beta2: f64,
    /// C_y0: lift of an unsymmetrical structure.
    pub cy0: f64,
    /// C_y^α: lift slope.
    pub cy_alpha: f64,
    /// C_y^δz: lift per pitch deflection.
    pub cy_delta_z: f64,
    /// C_z^β: side-force slope.
    pub cz_beta: f64,
    /// C_z^δy: side force per yaw deflection.
    pub cz_delta_y: f64,
    /// m_x0: roll moment of production errors.
    pub mx0: f64,
    /// m_x^β: roll moment per sideslip.
    pub mx_beta: f64,
    /// m_x^δx: roll moment per roll deflection.
    pub mx_delta_x: f64,
    /// m_x^δy: roll moment per yaw deflection.
    pub mx_delta_y: f64,
    /// m_x^ω̄x: roll damping.
    pub mx_wx: f64,
    /// m_x^ω̄y: roll moment per yaw rate.
    pub mx_wy: f64,
    /// m_y^β: yaw moment per sideslip (static stability in yaw).
    pub my_beta: f64,
    /// m_y^δy: yaw moment per yaw deflection.
    pub my_delta_y: f64,
    /// m_y^ω̄y: yaw damping.
    pub my_wy: f64,
    /// m_y^ω̄x: yaw moment per roll rate.
    pub my_wx: f64,
    /// m_z0: pitch moment of production errors.
    pub mz0: f64,
    /// m_z^α: pitch moment per angle of attack (static stability in pitch).
    pub mz_alpha: f64,
    /// m_z^δz: pitch moment per pitch deflection.
    pub mz_delta_z: f64,
    /// m_z^ω̄z: pitch damping.
    pub mz_wz: f64,
}

/// A term of the full model: its column in a body-axes table, in a wind-axes table (force
/// terms only; moments are always in body axes), and its slot.
pub struct Term {
    /// Column name with a body-axes force (and for every moment term).
    pub body: &'static str,
    /// Column name with a wind-axes force; `None` for a moment term (the same in both).
    pub wind: Option<&'static str>,
    /// The coefficient it fills.
    pub slot: fn(&mut AeroCoefficients) -> &mut f64,
    /// Scaled by `ca_scale` (resistance / drag terms) or `cn_scale` (the α and β slopes of
    /// the lift and side force and their static moments), or by neither.
    pub scale: Scale,
}

/// Which dispersion scale a term takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `ca_scale`.
    Axial,
    /// `cn_scale`.
    Normal,
    /// Not scaled.
    None,
}

/// The terms of the `full` kind, by the paper's names (units in the column names).
#[rustfmt::skip]
pub const TERMS: [Term; 22] = [
    Term { body: "cx0", wind: Some("cd0"), slot: |c| &mut c.cx0, scale: Scale::Axial },
    Term { body: "cx_alpha2_per_rad2", wind: Some("cd_alpha2_per_rad2"), slot: |c| &mut c.cx_alpha2, scale: Scale::Axial },
    Term { body: "cx_beta2_per_rad2", wind: Some("cd_beta2_per_rad2"), slot: |c| &mut c.cx_beta2, scale: Scale::Axial },
    Term { body: "cy0", wind: Some("cl0"), slot: |c| &mut c.cy0, scale: Scale::None },
    Term { body: "cy_alpha_per_rad", wind: Some("cl_alpha_per_rad"), slot: |c| &mut c.cy_alpha, scale: Scale::Normal },
    Term { body: "cy_delta_z_per_rad", wind: Some("cl_delta_z_per_rad"), slot: |c| &mut c.cy_delta_z, scale: Scale::None },
    Term { body: "cz_beta_per_rad", wind: Some("cs_beta_per_rad"), slot: |c| &mut c.cz_beta, scale: Scale::Normal },
    Term { body: "cz_delta_y_per_rad", wind: Some("cs_delta_y_per_rad"), slot: |c| &mut c.cz_delta_y, scale: Scale::None },
    Term { body: "mx0", wind: None, slot: |c| &mut c.mx0, scale: Scale::None },
    Term { body: "mx_beta_per_rad", wind: None, slot: |c| &mut c.mx_beta, scale: Scale::None },
    Term { body: "mx_delta_x_per_rad", wind: None, slot: |c| &mut c.mx_delta_x, scale: Scale::None },
    Term { body: "mx_delta_y_per_rad", wind: None, slot: |c| &mut c.mx_delta_y, scale: Scale::None },
    Term { body: "mx_wx_per_rad", wind: None, slot: |c| &mut c.mx_wx, scale: Scale::None },
    Term { body: "mx_wy_per_rad", wind: None, slot: |c| &mut c.mx_wy, scale: Scale::None },
    Term { body: "my_beta_per_rad", wind: None, slot: |c| &mut c.my_beta, scale: Scale::Normal },
    Term { body: "my_delta_y_per_rad", wind: None, slot: |c| &mut c.my_delta_y, scale: Scale::None },
    Term { body: "my_wy_per_rad", wind: None, slot: |c| &mut c.my_wy, scale: Scale::None },
    Term { body: "my_wx_per_rad", wind: None, slot: |c| &mut c.my_wx, scale: Scale::None },
    Term { body: "mz0", wind: None, slot: |c| &mut c.mz0, scale: Scale::None },
    Term { body: "mz_alpha_per_rad", wind: None, slot: |c| &mut c.mz_alpha, scale: Scale::Normal },
    Term { body: "mz_delta_z_per_rad", wind: None, slot: |c| &mut c.mz_delta_z, scale: Scale::None },
    Term { body: "mz_wz_per_rad", wind: None, slot: |c| &mut c.mz_wz, scale: Scale::None },
];

impl Term {
    /// Its column name in a table of forces resolved in `axes`.
    pub fn column(&self, axes: ForceAxes) -> &'static str {
        match axes {
            ForceAxes::Body => self.body,
            ForceAxes::Wind => self.wind.unwrap_or(self.body),
        }
    }
}

/// The tables of the axisymmetric shorthand.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AxisymmetricTables {
    /// Axial-force coefficient C_A.
    pub ca: CoefficientTable,
    /// Normal-force slope C_Nα, per rad.
    pub cn_alpha: CoefficientTable,
    /// Centre of pressure along x of the acting segment, m.
    pub x_cp_m: CoefficientTable,
    /// Pitch and yaw damping C_mq, per unit ω̄.
    pub cmq: CoefficientTable,
}

/// The coefficient tables of a configuration, by kind.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum AeroTables {
    /// The paper vehicle's shorthand (see the module notes for its mapping).
    Axisymmetric(Box<AxisymmetricTables>),
    /// Drag only along the air-relative velocity.
    Tumbling {
        /// Drag coefficient C_D.
        cd: CoefficientTable,
    },
    /// Every term declared: (index into [`TERMS`], its table).
    Full(Vec<(usize, CoefficientTable)>),
}

/// An aerodynamic configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AeroModel {
    /// Name.
    pub name: String,
    /// The sets of segments (sorted indices) this configuration describes.
    pub stacks: Vec<Vec<usize>>,
    /// Segment whose frame the moment reference point is given in and that takes the load
    /// (None: the root of whichever set flies, the segment whose parent is outside it).
    pub acts_on: Option<usize>,
    /// Reference area S, m².
    pub reference_area_m2: f64,
    /// Reference lengths (L_x, L_y, L_z) of the roll, yaw and pitch moments and rates, m.
    pub reference_lengths_m: [f64; 3],
    /// Where the moment is taken.
    pub moment_reference: MomentReference,
    /// The axes the force coefficients are in.
    pub force_axes: ForceAxes,
    /// The angle the second axis of 2-D tables holds.
    pub incidence: Incidence,
    /// The coefficients.
    pub tables: AeroTables,
    /// Scale of the resistance (axial or drag) terms (1 nominal).
    pub ca_scale: f64,
    /// Scale of the lift and side-force slopes and their static moments (1 nominal: the
    /// centre of pressure stays where it is).
    pub cn_scale: f64,
}

/// What the aerodynamics see of one flight condition.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightCondition {
    /// Dynamic pressure q̄ = ½ρV², Pa.
    pub dynamic_pressure_pa: f64,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Mach number.
    pub mach: f64,
    /// Air-relative velocity in body axes, m/s.
    pub v_rel_b: Vector3<f64>,
    /// Angle of attack α, rad.
    pub alpha_rad: f64,
    /// Sideslip β, rad.
    pub beta_rad: f64,
    /// Body rates relative to the air, body axes, rad/s.
    pub rates_b: Vector3<f64>,
    /// Equivalent channel deflections (δx roll, δy yaw, δz pitch), rad.
    pub deflection_rad: [f64; 3],
}

impl FlightCondition {
    /// The total angle of attack: between x_b and the air-relative velocity, rad.
    pub fn total_incidence_rad(&self) -> f64 {
        let v = self.v_rel_b;
        v.y.hypot(v.z).atan2(v.x)
    }
}

/// The aerodynamic load of a configuration: a force, and the moment about its moment
/// reference point, both in body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroLoad {
    /// Force, N.
    pub force_b: Vector3<f64>,
    /// Moment about the moment reference point, N·m.
    pub moment_b: Vector3<f64>,
}

impl AeroModel {
    /// Every coefficient at `mach` and incidence `incidence_rad` (the angle of [`Incidence`]),
    /// scales applied.
    pub fn coefficients(&self, mach: f64, incidence_rad: f64) -> AeroCoefficients {
        let at = |t: &CoefficientTable| t.eval(mach, incidence_rad);
        let mut c = AeroCoefficients::default();
        match &self.tables {
            AeroTables::Axisymmetric(a) => {
                // C_Nα at x_cp, about the frame's origin: the moment arm is x_cp.
                let cn = at(&a.cn_alpha) * self.cn_scale;
                let x_cp = at(&a.x_cp_m);
                c.cx0 = at(&a.ca) * self.ca_scale;
                c.cy_alpha = cn;
                c.cz_beta = -cn;
                c.my_beta = cn * x_cp / self.reference_lengths_m[1];
                c.mz_alpha = cn * x_cp / self.reference_lengths_m[2];
                c.my_wy = at(&a.cmq);
                c.mz_wz = c.my_wy;
            }
            AeroTables::Tumbling { cd } => c.cx0 = at(cd) * self.ca_scale,
            AeroTables::Full(terms) => {
                for (k, t) in terms {
                    let term = &TERMS[*k];
                    let scale = match term.scale {
                        Scale::Axial => self.ca_scale,
                        Scale::Normal => self.cn_scale,
                        Scale::None => 1.0,
                    };
                    *(term.slot)(&mut c) = at(t) * scale;
                }
            }
        }
        c
    }

    /// The incidence a 2-D table of this configuration is read at, rad.
    fn incidence_of(&self, fc: &FlightCondition) -> f64 {
        match self.incidence {
            Incidence::Alpha => fc.alpha_rad,
            Incidence::Total => fc.total_incidence_rad(),
        }
    }

    /// The load at a flight condition (eqs 3–6): the force, and the moment about the moment
    /// reference point.
    pub fn load(&self, fc: &FlightCondition) -> AeroLoad {
        let speed = fc.v_rel_b.norm();
        if !(fc.dynamic_pressure_pa > 0.0 && speed > 0.0) {
            return AeroLoad::default();
        }
        let c = self.coefficients(fc.mach, self.incidence_of(fc));
        let (a, b) = (fc.alpha_rad, fc.beta_rad);
        let [dx, dy, dz] = fc.deflection_rad;
        let qs = fc.dynamic_pressure_pa * self.reference_area_m2;
        let c1 = c.cx0 + c.cx_alpha2 * a * a + c.cx_beta2 * b * b;
        let c2 = c.cy0 + c.cy_alpha * a + c.cy_delta_z * dz;
        let c3 = c.cz_beta * b + c.cz_delta_y * dy;
        let force_b = match self.force_axes {
            ForceAxes::Body => Vector3::new(-c1, c2, c3) * qs,
            ForceAxes::Wind => {
                let x_w = fc.v_rel_b / speed;
                let y_w = Vector3::new(a.sin(), a.cos(), 0.0);
                (-x_w * c1 + y_w * c2 + x_w.cross(&y_w) * c3) * qs
            }
        };
        let [lx, ly, lz] = self.reference_lengths_m;
        // ω̄_i = ω_i L_i / (2V).
        let w = fc.rates_b;
        let (wx, wy, wz) = (
            w.x * lx / (2.0 * speed),
            w.y * ly / (2.0 * speed),
            w.z * lz / (2.0 * speed),
        );
        let mx = c.mx0
            + c.mx_beta * b
            + c.mx_delta_x * dx
            + c.mx_delta_y * dy
            + c.mx_wx * wx
            + c.mx_wy * wy;
        let my = c.my_beta * b + c.my_delta_y * dy + c.my_wy * wy + c.my_wx * wx;
        let mz = c.mz0 + c.mz_alpha * a + c.mz_delta_z * dz + c.mz_wz * wz;
        AeroLoad {
            force_b,
            moment_b: Vector3::new(lx * mx, ly * my, lz * mz) * qs,
        }
    }

    /// The point-mass convention: the drag coefficient at zero incidence (C_x0 or C_D0), the
    /// drag of a trimmed vehicle whose lift the point mass does not model.
    pub fn zero_lift_drag_coefficient(&self, mach: f64) -> f64 {
        self.zero_lift_drag_table()
            .map_or(0.0, |t| t.eval(mach, 0.0) * self.ca_scale)
    }

    /// The next Mach number beyond `mach` (above it when `rising`, more than `margin` away)
    /// at which [`AeroModel::zero_lift_drag_coefficient`] may change slope, or None: where a
    /// granularity that steps by its error ends a step rather than straddle the kink.
    pub fn zero_lift_drag_kink(&self, mach: f64, rising: bool, margin: f64) -> Option<f64> {
        self.zero_lift_drag_table()
            .and_then(|t| t.mach_kink_toward(mach, rising, margin))
    }

    // Only the one table (the point mass asks at every force evaluation).
    fn zero_lift_drag_table(&self) -> Option<&CoefficientTable> {
        match &self.tables {
            AeroTables::Axisymmetric(a) => Some(&a.ca),
            AeroTables::Tumbling { cd } => Some(cd),
            AeroTables::Full(terms) => terms
                .iter()
                .find(|(k, _)| TERMS[*k].body == "cx0")
                .map(|(_, t)| t),
        }
    }

    /// Whether any control-deflection term is declared (the force layer recovers the
    /// equivalent deflections only then).
    pub fn uses_deflections(&self) -> bool {
        match &self.tables {
            AeroTables::Full(terms) => terms.iter().any(|(k, _)| TERMS[*k].body.contains("delta")),
            _ => false,
        }
    }

    /// Whether this configuration describes exactly this set of segments (sorted indices).
    pub fn describes(&self, segments: &[usize]) -> bool {
        self.stacks.iter().any(|s| s.as_slice() == segments)
    }
}

impl AeroModel {
    /// The static margin at Mach `mach` about the centre of mass `cg_m`, the moment taken at
    /// `at_m` (both stack frame, m), m: how far the centre of pressure of a small incidence
    /// lies behind the centre of mass along the body axis (negative: ahead of it, statically
    /// unstable). The centre of pressure is where the normal force of a 1° angle of attack
    /// (less that of none) acts to give its pitching moment, from the configuration's own
    /// load: the same coefficients and moment reference as in flight. `None` without a normal
    /// force.
    pub fn static_margin_m(
        &self,
        mach: f64,
        cg_m: &Vector3<f64>,
        at_m: &Vector3<f64>,
    ) -> Option<f64> {
        // The speed of sound at sea level turns Mach into a speed; q̄ cancels in the ratio.
        let speed = mach * 340.294;
        let load = |alpha: f64| {
            let v_rel_b = Vector3::new(alpha.cos(), -alpha.sin(), 0.0) * speed;
            let (alpha_rad, beta_rad) = aero_angles(&v_rel_b);
            let l = self.load(&FlightCondition {
                dynamic_pressure_pa: 1e4,
                density_kg_m3: 1.225,
                mach,
                v_rel_b,
                alpha_rad,
                beta_rad,
                ..FlightCondition::default()
            });
            // The moment about the centre of mass.
            (l.force_b, l.moment_b + (*at_m - *cg_m).cross(&l.force_b))
        };
        let (f1, m1) = load(1f64.to_radians());
        let (f0, m0) = load(0.0);
        let normal = f1.y - f0.y;
        if normal.abs() < 1e-9 {
            return None;
        }
        // A normal force F_y at x_cp − x_cg from the centre of mass pitches by (x_cp − x_cg)·F_y.
        Some(-(m1.z - m0.z) / normal)
    }
}

/// Angle of attack and sideslip (rad) of an air-relative velocity given in body axes
/// (zero at rest).
pub fn aero_angles(v_rel_b: &Vector3<f64>) -> (f64, f64) {
    let speed = v_rel_b.norm();
    if speed > 0.0 {
        (
            (-v_rel_b.y).atan2(v_rel_b.x),
            (v_rel_b.z / speed).clamp(-1.0, 1.0).asin(),
        )
    } else {
        (0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{CsvTable, Outside};

    /// q̄ S = 2000 N; lengths (roll, yaw, pitch) 1.5, 2.5, 0.5 m, all different so that a
    /// term normalised by the wrong one shows.
    fn full(terms: &[(&str, f64)], axes: ForceAxes) -> AeroModel {
        let tables = terms
            .iter()
            .map(|(name, value)| {
                let k = TERMS
                    .iter()
                    .position(|t| t.column(axes) == *name)
                    .unwrap_or_else(|| panic!("no term {name}"));
                (k, CoefficientTable::Mach(Table1::constant(*name, *value)))
            })
            .collect();
        AeroModel {
            name: "test".into(),
            stacks: vec![vec![0]],
            acts_on: None,
            reference_area_m2: 2.0,
            reference_lengths_m: [1.5, 2.5, 0.5],
            moment_reference: MomentReference::Point(Vector3::zeros()),
            force_axes: axes,
            incidence: Incidence::Alpha,
            tables: AeroTables::Full(tables),
            ca_scale: 1.0,
            cn_scale: 1.0,
        }
    }

    /// V = 200 m/s at α = 0.1, β = 0.05 rad, q̄ = 1000 Pa; rates relative to the air (0.2,
    /// −0.3, 0.4) rad/s, so ω̄ = ω L / 2V = (0.00075, −0.001875, 0.0005) with the lengths above;
    /// deflections δ = (0.01, 0.02, 0.03) rad.
    fn condition() -> FlightCondition {
        let (a, b, v) = (0.1f64, 0.05f64, 200.0);
        FlightCondition {
            dynamic_pressure_pa: 1000.0,
            density_kg_m3: 0.05,
            mach: 0.6,
            v_rel_b: Vector3::new(a.cos() * b.cos(), -a.sin() * b.cos(), b.sin()) * v,
            alpha_rad: a,
            beta_rad: b,
            rates_b: Vector3::new(0.2, -0.3, 0.4),
            deflection_rad: [0.01, 0.02, 0.03],
        }
    }

    fn close(a: &Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).norm() < 1e-9
    }

    #[test]
    fn each_term_gives_the_hand_computed_force_and_moment() {
        // (term, value, force N, moment about the reference point N·m), by hand from eqs 3–6:
        // F = q̄S (−C_x, C_y, C_z), M = q̄S (L_x m_x, L_y m_y, L_z m_z).
        let cases: [(&str, f64, [f64; 3], [f64; 3]); 22] = [
            ("cx0", 0.5, [-1000.0, 0.0, 0.0], [0.0; 3]),
            ("cx_alpha2_per_rad2", 2.0, [-40.0, 0.0, 0.0], [0.0; 3]),
            ("cx_beta2_per_rad2", 4.0, [-20.0, 0.0, 0.0], [0.0; 3]),
            ("cy0", 0.3, [0.0, 600.0, 0.0], [0.0; 3]),
            ("cy_alpha_per_rad", 3.0, [0.0, 600.0, 0.0], [0.0; 3]),
            ("cy_delta_z_per_rad", 1.5, [0.0, 90.0, 0.0], [0.0; 3]),
            ("cz_beta_per_rad", -3.0, [0.0, 0.0, -300.0], [0.0; 3]),
            ("cz_delta_y_per_rad", 2.0, [0.0, 0.0, 80.0], [0.0; 3]),
            ("mx0", 0.01, [0.0; 3], [30.0, 0.0, 0.0]),
            ("mx_beta_per_rad", -0.2, [0.0; 3], [-30.0, 0.0, 0.0]),
            ("mx_delta_x_per_rad", 0.5, [0.0; 3], [15.0, 0.0, 0.0]),
            ("mx_delta_y_per_rad", 0.1, [0.0; 3], [6.0, 0.0, 0.0]),
            ("mx_wx_per_rad", -4.0, [0.0; 3], [-9.0, 0.0, 0.0]),
            ("mx_wy_per_rad", 2.0, [0.0; 3], [-11.25, 0.0, 0.0]),
            ("my_beta_per_rad", 0.6, [0.0; 3], [0.0, 150.0, 0.0]),
            ("my_delta_y_per_rad", -1.0, [0.0; 3], [0.0, -100.0, 0.0]),
            ("my_wy_per_rad", -8.0, [0.0; 3], [0.0, 75.0, 0.0]),
            ("my_wx_per_rad", 3.0, [0.0; 3], [0.0, 11.25, 0.0]),
            ("mz0", 0.02, [0.0; 3], [0.0, 0.0, 20.0]),
            ("mz_alpha_per_rad", -0.5, [0.0; 3], [0.0, 0.0, -50.0]),
            ("mz_delta_z_per_rad", -2.0, [0.0; 3], [0.0, 0.0, -60.0]),
            ("mz_wz_per_rad", -10.0, [0.0; 3], [0.0, 0.0, -5.0]),
        ];
        let fc = condition();
        let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
        for (name, value, f, m) in cases {
            let load = full(&[(name, value)], ForceAxes::Body).load(&fc);
            assert!(close(&load.force_b, f), "{name}: force {:?}", load.force_b);
            assert!(
                close(&load.moment_b, m),
                "{name}: moment {:?}",
                load.moment_b
            );
            force += Vector3::from(f);
            moment += Vector3::from(m);
        }
        // Every term at once is their sum (the equations are linear in the coefficients).
        let all: Vec<(&str, f64)> = cases.iter().map(|c| (c.0, c.1)).collect();
        let load = full(&all, ForceAxes::Body).load(&fc);
        assert!((load.force_b - force).norm() < 1e-9 && (load.moment_b - moment).norm() < 1e-9);
        // The damping terms oppose their own rate: m_x^ω̄x < 0 against ω_x > 0, and so on.
        assert!(
            full(&[("mx_wx_per_rad", -1.0)], ForceAxes::Body)
                .load(&fc)
                .moment_b
                .x
                < 0.0
        );
        assert!(
            full(&[("my_wy_per_rad", -1.0)], ForceAxes::Body)
                .load(&fc)
                .moment_b
                .y
                > 0.0
        );
    }

    #[test]
    fn wind_axes_drag_lift_and_side_force_point_where_the_textbook_says() {
        let fc = condition();
        let v = fc.v_rel_b.normalize();
        // Drag: along −v, q̄ S C_D.
        let d = full(&[("cd0", 0.5)], ForceAxes::Wind).load(&fc).force_b;
        assert!((d + v * 1000.0).norm() < 1e-9, "{d:?}");
        // Lift: perpendicular to v, in the body's x-y plane, upward for α > 0.
        let l = full(&[("cl0", 0.3)], ForceAxes::Wind).load(&fc).force_b;
        assert!(l.dot(&v).abs() < 1e-9 && (l.norm() - 600.0).abs() < 1e-9);
        assert!(l.z == 0.0 && l.y > 0.0);
        // Side force: perpendicular to both.
        let s = full(&[("cs_beta_per_rad", -3.0)], ForceAxes::Wind)
            .load(&fc)
            .force_b;
        assert!(s.dot(&v).abs() < 1e-9 && s.dot(&l).abs() < 1e-6);
        assert!((s.norm() - 300.0).abs() < 1e-9);
        // At β = 0 the body-axes components are the textbook rotation of (C_D, C_L):
        // C_A = C_D cos α − C_L sin α, C_N = C_L cos α + C_D sin α.
        let mut fc0 = fc;
        fc0.beta_rad = 0.0;
        fc0.v_rel_b = Vector3::new(0.1f64.cos(), -0.1f64.sin(), 0.0) * 200.0;
        let both = full(&[("cd0", 0.5), ("cl0", 0.3)], ForceAxes::Wind).load(&fc0);
        let (ca, cn) = (
            0.5 * 0.1f64.cos() - 0.3 * 0.1f64.sin(),
            0.3 * 0.1f64.cos() + 0.5 * 0.1f64.sin(),
        );
        assert!(close(&both.force_b, [-2000.0 * ca, 2000.0 * cn, 0.0]));
    }

    #[test]
    fn the_axisymmetric_shorthand_is_a_normal_force_at_the_centre_of_pressure() {
        let c = |v: f64| CoefficientTable::Mach(Table1::constant("c", v));
        let (ca, cn, x_cp, cmq, l) = (0.8, 6.0, 15.7, -124.0, 3.35);
        let m = AeroModel {
            name: "axi".into(),
            stacks: vec![vec![0]],
            acts_on: None,
            reference_area_m2: 2.0,
            reference_lengths_m: [l; 3],
            moment_reference: MomentReference::Point(Vector3::zeros()),
            force_axes: ForceAxes::Body,
            incidence: Incidence::Alpha,
            tables: AeroTables::Axisymmetric(Box::new(AxisymmetricTables {
                ca: c(ca),
                cn_alpha: c(cn),
                x_cp_m: c(x_cp),
                cmq: c(cmq),
            })),
            ca_scale: 1.0,
            cn_scale: 1.0,
        };
        let fc = condition();
        let (a, b, qs, v) = (0.1, 0.05, 2000.0, 200.0);
        let load = m.load(&fc);
        // The normal force q̄S C_Nα (α along +y, −β along z) acts at x_cp on the axis; its
        // moment about the frame's origin is x_cp × it; damping q̄ S L C_mq ω L / 2V.
        let normal = Vector3::new(0.0, qs * cn * a, -qs * cn * b);
        assert!((load.force_b - (normal + Vector3::new(-qs * ca, 0.0, 0.0))).norm() < 1e-9);
        let damping = |w: f64| qs * l * cmq * w * l / (2.0 * v);
        let want = Vector3::new(x_cp, 0.0, 0.0).cross(&normal)
            + Vector3::new(0.0, damping(-0.3), damping(0.4));
        assert!(
            (load.moment_b - want).norm() < 1e-9,
            "{:?} vs {want:?}",
            load.moment_b
        );
    }

    #[test]
    fn two_dimensional_tables_are_read_at_mach_and_the_declared_incidence() {
        // c(M, α°) = 0.2 + 0.1 M + 0.01 α° on the grid, bilinear between.
        let mut text = String::from("mach,alpha_deg,cx0\n");
        for m in [0.0, 2.0] {
            for a in [0.0, 10.0] {
                text.push_str(&format!("{m},{a},{}\n", 0.2 + 0.1 * m + 0.01 * a));
            }
        }
        let csv = CsvTable::parse("c.csv", &text).unwrap();
        let t = Table2::from_long(&csv, "mach", "alpha_deg", "cx0", Outside::Clamp).unwrap();
        let mut m = full(&[], ForceAxes::Body);
        m.tables = AeroTables::Full(vec![(0, CoefficientTable::MachIncidence(t))]);
        let fc = condition();
        let want = 0.2 + 0.1 * 0.6 + 0.01 * 0.1f64.to_degrees();
        assert!((m.load(&fc).force_b.x + 2000.0 * want).abs() < 1e-9);
        // Against the total angle of attack instead: atan2(√(v² + w²), u).
        m.incidence = Incidence::Total;
        let total = fc.v_rel_b.y.hypot(fc.v_rel_b.z).atan2(fc.v_rel_b.x);
        assert!(total > 0.1);
        let want = 0.2 + 0.1 * 0.6 + 0.01 * total.to_degrees();
        assert!((m.load(&fc).force_b.x + 2000.0 * want).abs() < 1e-9);
        // The point mass's drag is the zero-incidence value.
        assert!((m.zero_lift_drag_coefficient(0.6) - 0.26).abs() < 1e-12);
    }

    #[test]
    fn the_point_mass_drags_kinks_are_the_nodes_of_its_one_table_where_its_slope_turns() {
        // C_x0 flat to Mach 0.8, then rising (the paper's shape): 0.5 is no kink, 0.8 is.
        let cx0 = Table1::new(
            "cx0",
            vec![0.0, 0.5, 0.8, 1.2],
            vec![0.8, 0.8, 0.8, 1.6],
            Outside::Clamp,
        )
        .unwrap();
        // A normal-force slope with nodes of its own, which the point mass never reads.
        let cn = Table1::new(
            "cn",
            vec![0.0, 0.6, 1.2],
            vec![2.0, 3.0, 2.5],
            Outside::Clamp,
        )
        .unwrap();
        let mut m = full(&[], ForceAxes::Body);
        let k = |name: &str| TERMS.iter().position(|t| t.body == name).unwrap();
        m.tables = AeroTables::Full(vec![
            (k("cx0"), CoefficientTable::Mach(cx0)),
            (k("cy_alpha_per_rad"), CoefficientTable::Mach(cn)),
        ]);
        assert_eq!(m.zero_lift_drag_kink(0.3, true, 0.0), Some(0.8));
        assert_eq!(m.zero_lift_drag_kink(0.8, true, 0.0), Some(1.2));
        assert_eq!(m.zero_lift_drag_kink(1.2, true, 0.0), None);
        assert_eq!(m.zero_lift_drag_kink(1.0, false, 0.0), Some(0.8));
        assert_eq!(m.zero_lift_drag_kink(0.8, false, 0.0), Some(0.0));
        // Within the margin a node counts as passed.
        assert_eq!(m.zero_lift_drag_kink(0.8 - 1e-6, true, 1e-3), Some(1.2));
        // Against Mach and incidence: every Mach node.
        let csv = CsvTable::parse(
            "c.csv",
            "mach,alpha_deg,cx0\n0,0,1\n0,10,1\n0.5,0,1\n0.5,10,1\n2,0,2\n2,10,2\n",
        )
        .unwrap();
        let t = Table2::from_long(&csv, "mach", "alpha_deg", "cx0", Outside::Clamp).unwrap();
        m.tables = AeroTables::Full(vec![(k("cx0"), CoefficientTable::MachIncidence(t))]);
        assert_eq!(m.zero_lift_drag_kink(0.1, true, 0.0), Some(0.5));
        assert_eq!(m.zero_lift_drag_kink(0.6, false, 0.0), Some(0.5));
        // No drag table, no kink.
        m.tables = AeroTables::Full(vec![]);
        assert_eq!(m.zero_lift_drag_kink(0.1, true, 0.0), None);
    }

    #[test]
    fn scales_act_on_the_resistance_and_on_the_normal_slopes() {
        let mut m = full(
            &[
                ("cx0", 0.5),
                ("cy_alpha_per_rad", 3.0),
                ("mz_alpha_per_rad", -0.5),
                ("cy0", 0.3),
            ],
            ForceAxes::Body,
        );
        m.ca_scale = 1.1;
        m.cn_scale = 0.9;
        let c = m.coefficients(0.6, 0.1);
        assert!((c.cx0 - 0.55).abs() < 1e-12 && (c.cy_alpha - 2.7).abs() < 1e-12);
        assert!((c.mz_alpha + 0.45).abs() < 1e-12 && c.cy0 == 0.3);
    }

    #[test]
    fn no_air_no_load() {
        let mut fc = condition();
        fc.dynamic_pressure_pa = 0.0;
        let m = full(&[("cx0", 0.5), ("mx_wx_per_rad", -4.0)], ForceAxes::Body);
        assert_eq!(m.load(&fc), AeroLoad::default());
        fc = condition();
        fc.v_rel_b = Vector3::zeros();
        assert_eq!(m.load(&fc), AeroLoad::default());
    }
}

//! Propellant tanks: an upright cylinder with the propellant settled at its bottom as a rigid
//! slug, and a level sensor that trips at a declared height ("exhausted cut-off").

use crate::na::{Matrix3, Vector3};
use crate::parts::{MassMoments, MassProperties};

/// A slug's mass moments about a point as polynomials in its mass m, from
/// [`Tank::mass_properties`] expanded: the slug drains from the top, h = m/k (k the mass per
/// height), its centre c = b + h/2·x (b the tank's bottom seen from the point, x its axis) and
/// its own inertia diag(m·r²/2, m·(r²/4 + h²/12), ·). With P(c) = |c|²1 − c·cᵀ and
/// D = 1 − x·xᵀ:
///
/// - first moment m·c = m·b + m²/(2k)·x;
/// - second moment I + m·P(c) = m·(R + P(b)) + m²·Q/(2k) + m³·D/(3k²), with
///   R = diag(r²/2, r²/4, r²/4) and Q = 2b_x·1 − (x·bᵀ + b·xᵀ).
///
/// The moments and their rates with m then come from one set of coefficients, gathered once
/// per tank and point: a stack's mass properties are its dry moments plus a polynomial per
/// tank, at every integration stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlugMoments {
    /// Coefficient of m in the first moment: b, m.
    first_1: Vector3<f64>,
    /// Coefficient of m² in the first moment's x component: 1/(2k), m/kg.
    first_2: f64,
    /// Coefficient of m in the second moment: R + P(b), m².
    second_1: Matrix3<f64>,
    /// Coefficient of m² in the second moment: Q/(2k), m³/kg.
    second_2: Matrix3<f64>,
    /// Coefficient of m³·D in the second moment: 1/(3k²), m⁴/kg².
    second_3: f64,
}

impl SlugMoments {
    /// The moments of a slug of `propellant_kg` (a negative amount counts as empty).
    pub fn moments(&self, propellant_kg: f64) -> MassMoments {
        let m = propellant_kg.max(0.0);
        let mut second = (self.second_1 + self.second_2 * m) * m;
        let d = self.second_3 * m * m * m;
        second[(1, 1)] += d;
        second[(2, 2)] += d;
        let mut first = self.first_1 * m;
        first.x += self.first_2 * m * m;
        MassMoments {
            mass_kg: m,
            first_kg_m: first,
            second_kg_m2: second,
        }
    }

    /// How the moments change with the slug's mass at `propellant_kg`: d(m·c)/dm (m) and
    /// d(I + m·P(c))/dm (m²). Zero for an empty tank (nothing is left to drain).
    pub fn derivatives(&self, propellant_kg: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let m = propellant_kg;
        if !(m > 0.0) {
            return (Vector3::zeros(), Matrix3::zeros());
        }
        let mut second = self.second_1 + self.second_2 * (2.0 * m);
        let d = 3.0 * self.second_3 * m * m;
        second[(1, 1)] += d;
        second[(2, 2)] += d;
        let mut first = self.first_1;
        first.x += 2.0 * self.first_2 * m;
        (first, second)
    }
}

/// A tank on a segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tank {
    /// Name.
    pub name: String,
    /// Index of the segment that carries it.
    pub segment: usize,
    /// Propellant at the start of the run, kg.
    pub initial_propellant_kg: f64,
    /// Bulk density, kg/m³.
    pub density_kg_m3: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Height, m.
    pub height_m: f64,
    /// Centre of the bottom in the segment frame, m.
    pub bottom_m: Vector3<f64>,
    /// Level sensor height above the bottom, m.
    pub level_sensor_m: Option<f64>,
}

impl Tank {
    /// Propellant per metre of fill height, kg/m.
    pub fn mass_per_height(&self) -> f64 {
        self.density_kg_m3 * std::f64::consts::PI * self.radius_m * self.radius_m
    }

    /// Propellant the full tank holds, kg.
    pub fn capacity_kg(&self) -> f64 {
        self.mass_per_height() * self.height_m
    }

    /// Fill height for `propellant_kg` left, m.
    pub fn fill_height(&self, propellant_kg: f64) -> f64 {
        propellant_kg.max(0.0) / self.mass_per_height()
    }

    /// Propellant left when the level reaches the sensor, kg.
    pub fn propellant_at_sensor(&self) -> Option<f64> {
        self.level_sensor_m.map(|h| h * self.mass_per_height())
    }

    /// Centre of mass of the slug of `propellant_kg` in the segment frame, m: half-way up its
    /// fill height from the tank's bottom, on the tank's axis (the segment's x).
    pub fn slug_cg_m(&self, propellant_kg: f64) -> Vector3<f64> {
        self.bottom_m + Vector3::new(self.fill_height(propellant_kg) / 2.0, 0.0, 0.0)
    }

    /// The slug's mass moments about a point, as polynomials in its mass ([`SlugMoments`]):
    /// the point is `offset_m` from the segment frame's origin (the stack origin: the
    /// segment's origin in the stack).
    pub fn slug_moments(&self, offset_m: &Vector3<f64>) -> SlugMoments {
        let k = self.mass_per_height();
        let r2 = self.radius_m * self.radius_m;
        let b = self.bottom_m + offset_m;
        let x = Vector3::x();
        let own = Matrix3::from_diagonal(&Vector3::new(r2 / 2.0, r2 / 4.0, r2 / 4.0));
        let q = Matrix3::identity() * (2.0 * b.x) - (x * b.transpose() + b * x.transpose());
        SlugMoments {
            first_1: b,
            first_2: 1.0 / (2.0 * k),
            second_1: own + super::mass::parallel_axis(&b),
            second_2: q / (2.0 * k),
            second_3: 1.0 / (3.0 * k * k),
        }
    }

    /// Mass properties of the slug in the segment frame (the tank's axis is the segment's x).
    pub fn mass_properties(&self, propellant_kg: f64) -> MassProperties {
        let m = propellant_kg.max(0.0);
        let h = self.fill_height(m);
        let r2 = self.radius_m * self.radius_m;
        let ixx = m * r2 / 2.0;
        let iyy = m * (r2 / 4.0 + h * h / 12.0);
        MassProperties::new(
            m,
            self.slug_cg_m(m),
            Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn core_tank() -> Tank {
        // The reference core tank (reference README §6).
        Tank {
            name: "core".into(),
            segment: 0,
            initial_propellant_kg: 42837.01315926957,
            density_kg_m3: 1030.0,
            radius_m: 1.655,
            height_m: 4.9782111456378235,
            bottom_m: Vector3::new(2.5, 0.0, 0.0),
            level_sensor_m: Some(0.07249822056754111),
        }
    }

    #[test]
    fn level_sensor_height_holds_the_reference_residual() {
        // The reference's residual at the sensor is 642.555 kg for the core tank.
        let t = core_tank();
        assert!((t.propellant_at_sensor().unwrap() - 642.5551973890435).abs() < 1e-6);
        // The loaded propellant fills 97 % of the volume (3 % ullage).
        assert!((t.initial_propellant_kg / t.capacity_kg() - 1.0 / 1.03).abs() < 1e-12);
    }

    #[test]
    fn slug_polynomials_are_the_slug_and_their_derivatives_its_rates() {
        // The expansion against the slug placed directly (its mass properties moved to the
        // point), for an off-axis tank seen from a point off its axis, from empty to full;
        // the derivatives against a central difference, which is exact for a cubic up to
        // ε²·f'''/6 (f''' = 2·D/k²: 2e-11 of the scale here at ε = 1 kg) and the rounding of
        // the moments, 2e4 times the derivative (a few 1e-12 of it).
        let mut t = core_tank();
        t.bottom_m = Vector3::new(2.5, 0.3, -0.2);
        let offset = Vector3::new(11.0, -0.7, 0.4);
        let poly = t.slug_moments(&offset);
        for frac in [0.0, 1e-6, 0.013, 0.4, 1.0] {
            let m = frac * t.capacity_kg();
            let direct = MassMoments::of(&t.mass_properties(m), &offset);
            let expanded = poly.moments(m);
            let scale = direct.second_kg_m2.norm().max(1.0);
            assert!((expanded.mass_kg - m).abs() == 0.0);
            assert!((expanded.first_kg_m - direct.first_kg_m).norm() <= 1e-12 * scale);
            assert!((expanded.second_kg_m2 - direct.second_kg_m2).norm() <= 1e-12 * scale);
            if m > 1.0 {
                let (d_first, d_second) = poly.derivatives(m);
                let (a, b) = (poly.moments(m + 1.0), poly.moments(m - 1.0));
                let fd_first = (a.first_kg_m - b.first_kg_m) / 2.0;
                let fd_second = (a.second_kg_m2 - b.second_kg_m2) / 2.0;
                assert!((d_first - fd_first).norm() <= 1e-9 * d_first.norm());
                assert!((d_second - fd_second).norm() <= 1e-7 * d_second.norm());
            }
        }
        // Empty (or below: a tank the step ran dry) holds nothing and drains nothing.
        assert_eq!(poly.moments(-3.0), MassMoments::zero());
        assert_eq!(poly.derivatives(0.0), (Vector3::zeros(), Matrix3::zeros()));
        assert_eq!(poly.derivatives(-3.0), (Vector3::zeros(), Matrix3::zeros()));
    }

    #[test]
    fn slug_inertia_is_a_solid_cylinder() {
        let t = core_tank();
        let m = 1000.0;
        let p = t.mass_properties(m);
        let h = m / t.mass_per_height();
        assert!((p.cg_m.x - (2.5 + h / 2.0)).abs() < 1e-12);
        assert!((p.inertia_kg_m2[(0, 0)] - m * 1.655f64.powi(2) / 2.0).abs() < 1e-9);
        assert!(
            (p.inertia_kg_m2[(1, 1)] - m * (1.655f64.powi(2) / 4.0 + h * h / 12.0)).abs() < 1e-9
        );
    }
}

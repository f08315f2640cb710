//! Propellant tanks: an upright cylinder with the propellant settled at its bottom as a rigid
//! slug, and a level sensor that trips at a declared height ("exhausted cut-off").

use crate::na::{Matrix3, Vector3};
use crate::parts::MassProperties;

/// A tank on a segment.
#[derive(Debug, Clone, PartialEq)]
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

    /// How the slug's moments about a point change with its mass: d(m·c)/dm and
    /// d(I + m·(|c|²1 − c·cᵀ))/dm, with c its centre of mass measured from that point, which
    /// is `offset_m` from the segment frame's origin (the stack origin: the segment's origin in
    /// the stack). The slug drains from the top: h = m/k, c = bottom + h/2·x, I = diag(m·r²/2,
    /// m·(r²/4 + h²/12), ·). Zero for an empty tank (nothing is left to drain).
    pub fn moment_derivatives(
        &self,
        propellant_kg: f64,
        offset_m: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        if propellant_kg <= 0.0 {
            return (Vector3::zeros(), Matrix3::zeros());
        }
        let h = self.fill_height(propellant_kg);
        let r2 = self.radius_m * self.radius_m;
        let x = Vector3::x();
        let c = self.slug_cg_m(propellant_kg) + offset_m;
        // d(m·c)/dm = c + m·dc/dm, with dc/dm = x/(2k) and m/k = h.
        let first = c + x * (h / 2.0);
        // The slug's own inertia: d(m·r²/2)/dm and d(m·(r²/4 + h²/12))/dm = r²/4 + h²/4.
        let own = Matrix3::from_diagonal(&Vector3::new(
            r2 / 2.0,
            r2 / 4.0 + h * h / 4.0,
            r2 / 4.0 + h * h / 4.0,
        ));
        // d(m·P(c))/dm = P(c) + m·dP, dP = 2(c·dc)1 − (dc·cᵀ + c·dcᵀ), m·dc = h/2·x.
        let p = super::mass::parallel_axis(&c);
        let m_dp = (Matrix3::identity() * (2.0 * c.x) - (x * c.transpose() + c * x.transpose()))
            * (h / 2.0);
        (first, own + p + m_dp)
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

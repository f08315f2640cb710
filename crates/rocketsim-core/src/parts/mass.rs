//! Mass properties: mass, centre of mass and inertia, combined by the parallel-axis theorem.

use crate::na::{Matrix3, Vector3};

/// Mass, centre of mass and inertia about the centre of mass, in one frame's axes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass, m.
    pub cg_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, kg·m².
    pub inertia_kg_m2: Matrix3<f64>,
}

impl MassProperties {
    /// Nothing.
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            cg_m: Vector3::zeros(),
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// A body of `mass_kg` at `cg_m` with `inertia_kg_m2` about its own centre of mass.
    pub fn new(mass_kg: f64, cg_m: Vector3<f64>, inertia_kg_m2: Matrix3<f64>) -> Self {
        Self {
            mass_kg,
            cg_m,
            inertia_kg_m2,
        }
    }

    /// The same body seen from a frame whose origin is at `-offset` (its points move by `offset`).
    pub fn translated(&self, offset: &Vector3<f64>) -> Self {
        Self {
            cg_m: self.cg_m + offset,
            ..*self
        }
    }

    /// The union of two bodies (parallel-axis theorem about the combined centre of mass).
    pub fn combine(&self, other: &MassProperties) -> MassProperties {
        let m = self.mass_kg + other.mass_kg;
        if m <= 0.0 {
            return MassProperties::zero();
        }
        let cg = (self.cg_m * self.mass_kg + other.cg_m * other.mass_kg) / m;
        let shift =
            |p: &MassProperties| p.inertia_kg_m2 + p.mass_kg * parallel_axis(&(p.cg_m - cg));
        MassProperties {
            mass_kg: m,
            cg_m: cg,
            inertia_kg_m2: shift(self) + shift(other),
        }
    }
}

/// The parallel-axis tensor P(c) = |c|²·1 − c·cᵀ (m²): a unit mass at `c` has inertia P(c)
/// about the origin.
pub fn parallel_axis(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * c.norm_squared() - c * c.transpose()
}

/// A body's mass moments about a frame's origin: its mass (kg), first moment Σm·c (kg·m) and
/// second moment Σ[I + m·P(c)] (kg·m²). Unlike mass properties about the centre of mass,
/// moments of parts add without re-centring, so a stack is summed as moments and moved to
/// its centre of mass once ([`MassMoments::properties`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MassMoments {
    /// Mass, kg.
    pub mass_kg: f64,
    /// First moment Σm·c, kg·m.
    pub first_kg_m: Vector3<f64>,
    /// Second moment Σ[I + m·P(c)] about the origin, kg·m².
    pub second_kg_m2: Matrix3<f64>,
}

impl MassMoments {
    /// Nothing.
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            first_kg_m: Vector3::zeros(),
            second_kg_m2: Matrix3::zeros(),
        }
    }

    /// The moments of `p` (given in a frame whose origin lies at `-offset_m`, m, from this
    /// one's: its points move by `offset_m`) about this frame's origin.
    pub fn of(p: &MassProperties, offset_m: &Vector3<f64>) -> Self {
        let c = p.cg_m + offset_m;
        Self {
            mass_kg: p.mass_kg,
            first_kg_m: c * p.mass_kg,
            second_kg_m2: p.inertia_kg_m2 + parallel_axis(&c) * p.mass_kg,
        }
    }

    /// Adds another part's moments (about the same origin).
    pub fn add(&mut self, other: &MassMoments) {
        self.mass_kg += other.mass_kg;
        self.first_kg_m += other.first_kg_m;
        self.second_kg_m2 += other.second_kg_m2;
    }

    /// Mass, centre of mass and inertia about it; nothing for a mass that is not positive.
    pub fn properties(&self) -> MassProperties {
        let m = self.mass_kg;
        if m <= 0.0 {
            return MassProperties::zero();
        }
        let cg = self.first_kg_m / m;
        MassProperties {
            mass_kg: m,
            cg_m: cg,
            inertia_kg_m2: self.second_kg_m2 - parallel_axis(&cg) * m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_point_masses_give_the_dumbbell_inertia() {
        let a = MassProperties::new(2.0, Vector3::new(0.0, 1.0, 0.0), Matrix3::zeros());
        let b = MassProperties::new(2.0, Vector3::new(0.0, -1.0, 0.0), Matrix3::zeros());
        let c = a.combine(&b);
        assert_eq!(c.mass_kg, 4.0);
        assert!(c.cg_m.norm() < 1e-15);
        // m r² about x and z, zero about the line joining them.
        assert!((c.inertia_kg_m2[(0, 0)] - 4.0).abs() < 1e-12);
        assert!((c.inertia_kg_m2[(2, 2)] - 4.0).abs() < 1e-12);
        assert!(c.inertia_kg_m2[(1, 1)].abs() < 1e-12);
    }
}

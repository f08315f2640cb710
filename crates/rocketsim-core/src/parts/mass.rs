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

/// The paper's mass interpolating block: a segment's mass properties tabulated against the
/// propellant its tanks have given up, linear between the nodes and held beyond the last (what
/// a programme hands over as a table, NASA's two-stage rocket as the values at ignition and at
/// burnout). Mass, centre of mass and inertia about the centre of mass are each interpolated.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MassTable {
    /// Propellant consumed at each node, kg, strictly increasing from 0.
    pub consumed_kg: Vec<f64>,
    /// The mass properties at each node, in the segment's frame.
    pub nodes: Vec<MassProperties>,
}

impl MassTable {
    /// The interval that holds `x` (the last one beyond the end) and where `x` lies in it.
    fn interval(&self, x: f64) -> (usize, f64) {
        let n = self.consumed_kg.len();
        if n < 2 {
            return (0, 0.0);
        }
        let k = self
            .consumed_kg
            .partition_point(|&c| c <= x)
            .clamp(1, n - 1)
            - 1;
        let (a, b) = (self.consumed_kg[k], self.consumed_kg[k + 1]);
        (k, ((x - a) / (b - a)).clamp(0.0, 1.0))
    }

    /// The mass properties with `consumed_kg` of propellant given up (held at the ends).
    pub fn properties(&self, consumed_kg: f64) -> MassProperties {
        if self.nodes.len() < 2 {
            return self
                .nodes
                .first()
                .copied()
                .unwrap_or(MassProperties::zero());
        }
        let (k, w) = self.interval(consumed_kg);
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        MassProperties {
            mass_kg: a.mass_kg + (b.mass_kg - a.mass_kg) * w,
            cg_m: a.cg_m + (b.cg_m - a.cg_m) * w,
            inertia_kg_m2: a.inertia_kg_m2 + (b.inertia_kg_m2 - a.inertia_kg_m2) * w,
        }
    }

    /// How the mass (kg), centre of mass (m) and inertia (kg·m²) change per kilogram more
    /// consumed at `consumed_kg`: the slope of the interval the consumption is going into (a
    /// node starts the interval after it); zero past the last node, where nothing is left.
    pub fn slope(&self, consumed_kg: f64) -> MassProperties {
        let n = self.consumed_kg.len();
        if n < 2 || consumed_kg >= self.consumed_kg[n - 1] || consumed_kg < self.consumed_kg[0] {
            return MassProperties::zero();
        }
        let (k, _) = self.interval(consumed_kg);
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        let dx = self.consumed_kg[k + 1] - self.consumed_kg[k];
        MassProperties {
            mass_kg: (b.mass_kg - a.mass_kg) / dx,
            cg_m: (b.cg_m - a.cg_m) / dx,
            inertia_kg_m2: (b.inertia_kg_m2 - a.inertia_kg_m2) / dx,
        }
    }

    /// The moments about a frame whose origin lies at `-offset_m` from the segment's (as
    /// [`MassMoments::of`]) with `consumed_kg` given up, and their derivatives per kilogram
    /// more consumed: (dM, dF, dS) of M = m, F = m·c, S = I + m·P(c).
    pub fn moments(
        &self,
        consumed_kg: f64,
        offset_m: &Vector3<f64>,
    ) -> (MassMoments, (f64, Vector3<f64>, Matrix3<f64>)) {
        let p = self.properties(consumed_kg);
        let d = self.slope(consumed_kg);
        let c = p.cg_m + offset_m;
        // dP(c) = 2(c·dc)1 − (dc·cᵀ + c·dcᵀ).
        let d_p = Matrix3::identity() * (2.0 * c.dot(&d.cg_m))
            - (d.cg_m * c.transpose() + c * d.cg_m.transpose());
        (
            MassMoments::of(&p, offset_m),
            (
                d.mass_kg,
                c * d.mass_kg + d.cg_m * p.mass_kg,
                d.inertia_kg_m2 + parallel_axis(&c) * d.mass_kg + d_p * p.mass_kg,
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> MassTable {
        let node = |m: f64, x: f64, i: f64| {
            MassProperties::new(
                m,
                Vector3::new(x, 0.1 * x, -0.2),
                Matrix3::from_diagonal(&Vector3::new(i, 3.0 * i, 3.0 * i)),
            )
        };
        MassTable {
            consumed_kg: vec![0.0, 100.0, 300.0],
            nodes: vec![
                node(500.0, 4.0, 80.0),
                node(400.0, 3.0, 60.0),
                node(200.0, 2.0, 20.0),
            ],
        }
    }

    #[test]
    fn a_mass_table_is_linear_between_its_nodes_and_held_beyond_them() {
        let t = table();
        let p = t.properties(250.0);
        // Three quarters of the way from the second node to the third.
        assert!((p.mass_kg - 250.0).abs() < 1e-12);
        assert!((p.cg_m.x - 2.25).abs() < 1e-12 && (p.cg_m.y - 0.225).abs() < 1e-12);
        assert!((p.inertia_kg_m2[(1, 1)] - 90.0).abs() < 1e-12);
        assert_eq!(t.properties(1e6), t.nodes[2]);
        assert_eq!(t.properties(-5.0), t.nodes[0]);
        assert_eq!(t.properties(100.0), t.nodes[1]);
        // The slope at a node is the next interval's (consumption only grows); none past
        // the end, where nothing is left to consume.
        assert!((t.slope(100.0).mass_kg + 1.0).abs() < 1e-15);
        assert!((t.slope(99.0).mass_kg + 1.0).abs() < 1e-15);
        assert!((t.slope(100.0).cg_m.x + 0.005).abs() < 1e-15);
        assert_eq!(t.slope(300.0), MassProperties::zero());
    }

    #[test]
    fn a_mass_tables_moment_derivatives_are_those_of_its_moments() {
        // Central differences of the moments inside an interval (where they are smooth:
        // the moments are polynomials in the consumption there) against the closed form.
        let t = table();
        let offset = Vector3::new(1.5, -0.3, 0.7);
        let x = 180.0;
        let h = 1e-3;
        let (_, (dm, df, ds)) = t.moments(x, &offset);
        let (a, _) = t.moments(x - h, &offset);
        let (b, _) = t.moments(x + h, &offset);
        assert!((dm - (b.mass_kg - a.mass_kg) / (2.0 * h)).abs() < 1e-9);
        assert!((df - (b.first_kg_m - a.first_kg_m) / (2.0 * h)).norm() < 1e-7);
        assert!((ds - (b.second_kg_m2 - a.second_kg_m2) / (2.0 * h)).norm() < 1e-5 * ds.norm());
    }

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

//! The perturbation-guidance cut-off functional J(r, v) = k · (r, v), as the vehicle declares
//! it (`computer.guidance.cutoff_gains`) and the flight software evaluates it.
//!
//! The engine is cut when J of the navigated state reaches J* = J(r*, v*), its value at the
//! nominal cut-off. To first order this puts the burnout state on the nominal target whatever
//! the thrust or Isp did on the way: a late (weak) vehicle burns longer, a strong one shorter.

use crate::na::Vector3;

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

impl CutoffGains {
    /// J(r, v) = k · (r, v), m.
    pub fn j(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let k = &self.k;
        k[0] * r.x + k[1] * r.y + k[2] * r.z + k[3] * v.x + k[4] * v.y + k[5] * v.z
    }

    /// Predicted cross-range of the impact, H = h · (r, v) (to first order about the nominal), m.
    pub fn crossrange(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let h = &self.h;
        h[0] * r.x + h[1] * r.y + h[2] * r.z + h[3] * v.x + h[4] * v.y + h[5] * v.z
    }

    /// How far J still is from J*, m: positive before the cut-off, ≤ 0 once it is due.
    pub fn to_go(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        self.j_nominal - self.j(r, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j_is_linear_and_to_go_changes_sign_at_the_nominal_state() {
        let g = CutoffGains {
            k: [1.0, 2.0, 3.0, 10.0, 20.0, 30.0],
            j_nominal: 0.0,
            t_nominal_s: 0.0,
            h: [0.0; 6],
            h_nominal: 0.0,
        };
        let (r, v) = (Vector3::new(1.0, 1.0, 1.0), Vector3::new(0.1, 0.1, 0.1));
        assert!((g.j(&r, &v) - 12.0).abs() < 1e-12);
        let g = CutoffGains {
            j_nominal: 12.0,
            ..g
        };
        assert!(g.to_go(&r, &v).abs() < 1e-12);
        assert!(g.to_go(&(r * 0.9), &(v * 0.9)) > 0.0);
    }
}

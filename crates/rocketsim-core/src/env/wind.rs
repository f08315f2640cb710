//! Horizontal wind, relative to the rotating Earth, in local north-east-down components.

use super::EnvError;
use crate::na::Vector3;

/// The wind the air moves with (on top of the Earth's rotation).
///
/// Velocities are where the air goes TO (north and east components, m/s); the vertical
/// component is always zero.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Wind {
    /// Still air.
    #[default]
    None,
    /// The same wind at every altitude.
    Constant {
        /// Northward component, m/s.
        north_m_s: f64,
        /// Eastward component, m/s.
        east_m_s: f64,
    },
    /// A table against geometric altitude, interpolated linearly and held beyond its ends.
    /// Build it with [`Wind::profile`] to have it checked.
    Profile {
        /// Altitudes, m, strictly increasing.
        alt_m: Vec<f64>,
        /// Northward components at those altitudes, m/s.
        north_m_s: Vec<f64>,
        /// Eastward components at those altitudes, m/s.
        east_m_s: Vec<f64>,
    },
}

impl Wind {
    /// A constant wind of `speed_m_s` (m/s) blowing FROM the direction `from_deg` (degrees
    /// clockwise from north), the meteorological convention: from 0° blows toward the south.
    pub fn from_speed_direction(speed_m_s: f64, from_deg: f64) -> Wind {
        let (s, c) = from_deg.to_radians().sin_cos();
        Wind::Constant {
            north_m_s: -speed_m_s * c,
            east_m_s: -speed_m_s * s,
        }
    }

    /// A checked profile: equal non-zero lengths, finite values, strictly increasing altitudes.
    pub fn profile(
        alt_m: Vec<f64>,
        north_m_s: Vec<f64>,
        east_m_s: Vec<f64>,
    ) -> Result<Wind, EnvError> {
        let w = Wind::Profile {
            alt_m,
            north_m_s,
            east_m_s,
        };
        w.validate()?;
        Ok(w)
    }

    /// Checks a profile the way [`Wind::profile`] does; the other variants are always valid.
    pub fn validate(&self) -> Result<(), EnvError> {
        let Wind::Profile {
            alt_m,
            north_m_s,
            east_m_s,
        } = self
        else {
            return Ok(());
        };
        let bad = |m: String| Err(EnvError::InvalidWindProfile(m));
        if alt_m.is_empty() {
            return bad("no rows".into());
        }
        if north_m_s.len() != alt_m.len() || east_m_s.len() != alt_m.len() {
            return bad(format!(
                "{} altitudes but {} north and {} east values",
                alt_m.len(),
                north_m_s.len(),
                east_m_s.len()
            ));
        }
        for (i, ((h, n), e)) in alt_m.iter().zip(north_m_s).zip(east_m_s).enumerate() {
            if !(h.is_finite() && n.is_finite() && e.is_finite()) {
                return bad(format!("row {} is not finite", i + 1));
            }
            if i > 0 && *h <= alt_m[i - 1] {
                return bad(format!(
                    "altitude {h} m in row {} does not increase (previous {} m)",
                    i + 1,
                    alt_m[i - 1]
                ));
            }
        }
        Ok(())
    }

    /// Wind velocity at geometric altitude `alt_m` (m): (north, east, down = 0), m/s.
    ///
    /// An unchecked profile never panics: its rows are read up to the shortest column, an
    /// empty one is still air; a NaN altitude gives NaN components.
    pub fn at(&self, alt_m: f64) -> Vector3<f64> {
        match self {
            Wind::None => Vector3::zeros(),
            Wind::Constant {
                north_m_s,
                east_m_s,
            } => Vector3::new(*north_m_s, *east_m_s, 0.0),
            Wind::Profile {
                alt_m: h,
                north_m_s: n,
                east_m_s: e,
            } => {
                let len = h.len().min(n.len()).min(e.len());
                if len == 0 {
                    return Vector3::zeros();
                }
                if alt_m.is_nan() {
                    return Vector3::new(f64::NAN, f64::NAN, 0.0);
                }
                let (h, n, e) = (&h[..len], &n[..len], &e[..len]);
                if alt_m <= h[0] {
                    return Vector3::new(n[0], e[0], 0.0);
                }
                if alt_m >= h[len - 1] {
                    return Vector3::new(n[len - 1], e[len - 1], 0.0);
                }
                // h[0] < alt < h[len−1] here, so 1 ≤ i ≤ len − 1.
                let i = h.partition_point(|&x| x <= alt_m).clamp(1, len - 1);
                let span = h[i] - h[i - 1];
                let f = if span > 0.0 {
                    (alt_m - h[i - 1]) / span
                } else {
                    0.0
                };
                Vector3::new(
                    n[i - 1] + f * (n[i] - n[i - 1]),
                    e[i - 1] + f * (e[i] - e[i - 1]),
                    0.0,
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meteorological_direction_is_where_the_wind_comes_from() {
        // From the north: blows toward the south.
        let w = Wind::from_speed_direction(10.0, 0.0).at(0.0);
        assert!((w - Vector3::new(-10.0, 0.0, 0.0)).norm() < 1e-12);
        // From the west (270°): blows toward the east.
        let w = Wind::from_speed_direction(5.0, 270.0).at(1234.0);
        assert!((w - Vector3::new(0.0, 5.0, 0.0)).norm() < 1e-12);
        // From the south-east (135°): toward the north-west, equal parts.
        let w = Wind::from_speed_direction(2f64.sqrt(), 135.0).at(0.0);
        assert!((w - Vector3::new(1.0, -1.0, 0.0)).norm() < 1e-12);
        assert_eq!(Wind::None.at(5000.0), Vector3::zeros());
    }

    #[test]
    fn profile_interpolates_linearly_and_holds_at_the_ends() {
        let w = Wind::profile(
            vec![0.0, 1000.0, 11_000.0],
            vec![0.0, 10.0, 30.0],
            vec![-5.0, 5.0, 5.0],
        )
        .unwrap();
        assert_eq!(w.at(-100.0), Vector3::new(0.0, -5.0, 0.0));
        assert_eq!(w.at(0.0), Vector3::new(0.0, -5.0, 0.0));
        assert!((w.at(250.0) - Vector3::new(2.5, -2.5, 0.0)).norm() < 1e-12);
        assert_eq!(w.at(1000.0), Vector3::new(10.0, 5.0, 0.0));
        assert!((w.at(6000.0) - Vector3::new(20.0, 5.0, 0.0)).norm() < 1e-12);
        assert_eq!(w.at(50_000.0), Vector3::new(30.0, 5.0, 0.0));
        assert!(w.at(f64::NAN).x.is_nan());
    }

    #[test]
    fn bad_profiles_are_rejected_and_never_panic() {
        assert!(Wind::profile(vec![], vec![], vec![]).is_err());
        assert!(Wind::profile(vec![0.0, 1.0], vec![1.0], vec![1.0, 2.0]).is_err());
        assert!(Wind::profile(vec![0.0, 0.0], vec![1.0, 2.0], vec![1.0, 2.0]).is_err());
        assert!(Wind::profile(vec![0.0, f64::NAN], vec![1.0, 2.0], vec![1.0, 2.0]).is_err());
        assert!(Wind::profile(vec![0.0], vec![3.0], vec![4.0]).is_ok());
        // Hand-built broken profiles still answer.
        let w = Wind::Profile {
            alt_m: vec![0.0, 100.0, 50.0],
            north_m_s: vec![1.0, 2.0],
            east_m_s: vec![],
        };
        assert_eq!(w.at(10.0), Vector3::zeros());
        let w = Wind::Profile {
            alt_m: vec![0.0, 100.0, 50.0],
            north_m_s: vec![1.0, 2.0, 3.0],
            east_m_s: vec![0.0, 0.0, 0.0],
        };
        for h in [-1.0, 10.0, 60.0, 75.0, 200.0] {
            assert!(w.at(h).x.is_finite());
        }
    }
}

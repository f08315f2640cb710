//! A built vehicle in a compact binary form, read back without parsing or validating again.
//!
//! A program that flies the same vehicle at every start (the CLI's embedded paper vehicle)
//! builds it once when it is compiled and reads the bytes at start-up: the TOML, the tables
//! and the checks were four fifths of a start-up's instructions. The bytes are not a file
//! format: they are read by the build of rocketsim that wrote them, and refused (not
//! misread) by any other.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::Vehicle;

/// What the bytes begin with: the library's version, so that bytes from another build are
/// refused. The fields of the vehicle's types are not described in the bytes (postcard), so
/// a build whose types differ could otherwise read them as something else.
const STAMP: &str = concat!("rocketsim-vehicle-snapshot ", env!("CARGO_PKG_VERSION"));

/// Why snapshot bytes were refused.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// Written by another build of rocketsim (or not a snapshot at all).
    #[error(
        "not a vehicle snapshot of this build of rocketsim (stamp `{found}`, expected `{STAMP}`)"
    )]
    OtherBuild {
        /// The stamp the bytes carry, or a description of what they start with.
        found: String,
    },
    /// The bytes end early or do not decode as a vehicle.
    #[error("malformed vehicle snapshot: {0}")]
    Malformed(String),
}

/// Which engine's data each engine shares: engines of one declared type share their curve
/// and throttle (compared by identity, [`crate::parts::Engine::same_curve_as`]), which the
/// bytes would otherwise lose.
#[derive(Serialize, Deserialize)]
struct Sharing {
    /// For each engine, the first engine with its curve.
    curve: Vec<usize>,
    /// For each engine with a throttle, the first engine with it.
    throttle: Vec<Option<usize>>,
}

impl Sharing {
    fn of(v: &Vehicle) -> Sharing {
        let e = &v.engines;
        let first = |i: usize, same: &dyn Fn(usize) -> bool| (0..=i).find(|&j| same(j));
        Sharing {
            curve: (0..e.len())
                .map(|i| first(i, &|j| Arc::ptr_eq(&e[j].curve, &e[i].curve)).unwrap_or(i))
                .collect(),
            throttle: (0..e.len())
                .map(|i| {
                    let t = e[i].throttle.as_ref()?;
                    first(i, &|j| {
                        e[j].throttle.as_ref().is_some_and(|u| Arc::ptr_eq(u, t))
                    })
                })
                .collect(),
        }
    }

    fn restore(&self, v: &mut Vehicle) -> Result<(), SnapshotError> {
        let n = v.engines.len();
        let bad = || SnapshotError::Malformed("the engines' shared data do not match".into());
        if self.curve.len() != n || self.throttle.len() != n {
            return Err(bad());
        }
        for i in 0..n {
            let j = self.curve[i];
            if j > i {
                return Err(bad());
            }
            let curve = v.engines[j].curve.clone();
            v.engines[i].curve = curve;
            match self.throttle[i] {
                Some(j) if j <= i && v.engines[j].throttle.is_some() => {
                    let throttle = v.engines[j].throttle.clone();
                    v.engines[i].throttle = throttle;
                }
                None if v.engines[i].throttle.is_none() => {}
                _ => return Err(bad()),
            }
        }
        Ok(())
    }
}

impl Vehicle {
    /// The vehicle as bytes that [`Vehicle::from_snapshot`] of the same build of rocketsim
    /// reads back to the same vehicle: every field to the bit, and the engines that share a
    /// declared type still sharing it. The files it was read from are not in them: a
    /// vehicle read back reads them again if [`Vehicle::with_overrides`] asks.
    pub fn to_snapshot(&self) -> Vec<u8> {
        postcard::to_stdvec(&(STAMP, self, Sharing::of(self)))
            .expect("a vehicle's fields all serialise")
    }

    /// The vehicle [`Vehicle::to_snapshot`] wrote. Bytes from another build (their stamp
    /// differs), cut short or otherwise not decoding are refused with the reason. The bytes
    /// are trusted: the vehicle they hold is not validated again, as a vehicle file is.
    pub fn from_snapshot(bytes: &[u8]) -> Result<Vehicle, SnapshotError> {
        let (stamp, rest) =
            postcard::take_from_bytes::<&str>(bytes).map_err(|_| SnapshotError::OtherBuild {
                found: "no stamp".into(),
            })?;
        if stamp != STAMP {
            return Err(SnapshotError::OtherBuild {
                found: stamp.into(),
            });
        }
        let (mut v, sharing): (Vehicle, Sharing) =
            postcard::from_bytes(rest).map_err(|e| SnapshotError::Malformed(e.to_string()))?;
        sharing.restore(&mut v)?;
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vehicle_read_back_writes_the_same_bytes_and_shares_as_built() {
        let v = Vehicle::paper().unwrap();
        let bytes = v.to_snapshot();
        let w = Vehicle::from_snapshot(&bytes).unwrap();
        assert_eq!(w.to_snapshot(), bytes);
        assert_eq!(w.engines.len(), 10);
        for i in 0..v.engines.len() {
            for j in 0..v.engines.len() {
                assert_eq!(
                    w.engines[i].same_output_as(&w.engines[j]),
                    v.engines[i].same_output_as(&v.engines[j]),
                    "engines {i} and {j}"
                );
            }
        }
        // Engines of one declared type share their curve: the paper's core engines, boosters
        // and stage-2 engines are three types among ten engines.
        let twins = |v: &Vehicle| {
            let e = &v.engines;
            (0..e.len())
                .filter(|&i| (0..i).any(|j| e[i].same_curve_as(&e[j])))
                .count()
        };
        assert!(twins(&v) >= 7, "{}", twins(&v));
        assert_eq!(twins(&w), twins(&v));
    }

    /// What the bytes leave out (a table's last bracket, the files read) changes nothing a
    /// flight records, at each granularity, through the boosters' and stage 1's separations.
    #[test]
    fn a_vehicle_read_back_flies_as_built_to_the_bit() {
        use crate::{Fidelity, RunOptions, simulate};
        let v = Vehicle::paper().unwrap();
        let w = Vehicle::from_snapshot(&v.to_snapshot()).unwrap();
        for (fidelity, until_s) in [
            (Fidelity::PointMass, None),
            (Fidelity::RigidBody, Some(70.0)),
            (Fidelity::Multibody, Some(66.0)),
        ] {
            let opts = RunOptions {
                fidelity,
                until_s,
                ..RunOptions::default()
            };
            let a = simulate(&v, &opts).unwrap();
            let b = simulate(&w, &opts).unwrap();
            assert!(a.events.len() >= 3, "{fidelity:?}: {:?}", a.events);
            assert!(a.to_bytes() == b.to_bytes(), "{fidelity:?}");
        }
    }

    #[test]
    fn bytes_of_another_build_or_damaged_bytes_are_refused() {
        let bytes = Vehicle::paper().unwrap().to_snapshot();
        let mut other = postcard::to_stdvec(&"rocketsim-vehicle-snapshot 0.0.0-other").unwrap();
        other.extend_from_slice(&bytes[STAMP.len() + 1..]);
        let e = Vehicle::from_snapshot(&other).unwrap_err();
        assert!(matches!(e, SnapshotError::OtherBuild { .. }), "{e}");
        assert!(e.to_string().contains("0.0.0-other"), "{e}");
        assert!(matches!(
            Vehicle::from_snapshot(&[]),
            Err(SnapshotError::OtherBuild { .. })
        ));
        for cut in [STAMP.len() + 1, bytes.len() / 2, bytes.len() - 1] {
            let e = Vehicle::from_snapshot(&bytes[..cut]).unwrap_err();
            assert!(
                matches!(e, SnapshotError::Malformed(_)),
                "cut at {cut}: {e}"
            );
        }
    }
}

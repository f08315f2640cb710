//! Environment: WGS84 Earth, frames, gravity, atmosphere, wind.
//!
//! Everything here is pure functions of position, time and the site: no state, no
//! allocation on the hot paths, so every granularity of the simulator can call it per step.
//! Conventions are those of `DESIGN.md` §3–4: SI units, radians, f64.

pub mod atmosphere;
pub mod attitude;
pub mod constants;
pub mod environment;
pub mod frames;
pub mod gravity;
pub mod launch_rail;
pub mod orbit;
pub mod pad;
pub mod wgs84;
pub mod wind;

pub use atmosphere::{Atmosphere, AtmosphereState};
pub use environment::{EarthShape, Environment};
pub use frames::{Epoch, LaunchFrame};
pub use gravity::GravityModel;
pub use orbit::OrbitalElements;
pub use wgs84::Geodetic;
pub use wind::Wind;

/// Errors from building environment inputs (epochs, wind profiles) out of user data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// A calendar field is out of its range (e.g. month 13, 30 February, second 75).
    #[error("invalid epoch: {0}")]
    InvalidEpoch(String),
    /// A text timestamp could not be read.
    #[error(
        "cannot parse epoch {input:?}: {reason} (expected e.g. \"2008-06-01T12:00:00Z\" or \"2008-06-01 12:00:00\")"
    )]
    EpochParse {
        /// The text as given.
        input: String,
        /// What was wrong with it.
        reason: String,
    },
    /// A wind profile table is unusable (lengths differ, empty, altitudes not increasing, NaN).
    #[error("invalid wind profile: {0}")]
    InvalidWindProfile(String),
}

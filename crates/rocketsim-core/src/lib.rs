//! rocketsim-core: the physics and logic of rocketsim.
//!
//! See `DESIGN.md` §2 for the rooms of this crate.

pub use rapier3d_f64::na;

pub mod env;

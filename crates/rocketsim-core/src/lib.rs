//! rocketsim-core: the physics and logic of rocketsim.
//!
//! See `DESIGN.md` §2 for the rooms of this crate.

pub use rapier3d_f64::na;

pub mod env;
pub mod dynamics;
pub mod error;
pub mod model;
pub mod parts;
pub mod record;
pub mod sim;
pub mod table;

pub use dynamics::Fidelity;
pub use error::{Error, InputError, InputErrors};
pub use model::{Override, Source, Vehicle};
pub use record::Flight;
pub use sim::{RunOptions, Simulation, simulate};

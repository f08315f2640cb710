//! rocketsim-core: the physics and logic of rocketsim.
//!
//! See `DESIGN.md` §2 for the rooms of this crate.

// `!(x > 0.0)` is the idiom that refuses NaN together with the values out of range; the
// `partial_cmp` spelling clippy suggests hides that intent.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub use rapier3d_f64::na;

pub mod bus;
pub mod campaign;
pub mod cosim;
pub mod dynamics;
pub mod env;
pub mod error;
pub mod forces;
pub mod fsw;
pub mod model;
pub mod network;
pub mod parts;
pub mod record;
pub mod sim;
pub mod table;
pub mod targeting;
pub mod units;

pub use error::{Error, InputError, InputErrors};
pub use model::{Override, Source, Vehicle};
pub use record::Flight;
pub use sim::{Fidelity, RunOptions, Simulation, simulate};

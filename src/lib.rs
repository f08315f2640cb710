pub use rocketsim_core::*;

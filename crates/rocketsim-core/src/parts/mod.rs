//! The rocket library: mass properties, tanks and level sensors, engines, aerodynamics.
//!
//! Parts never know which dynamics granularity flies them: each one turns a small state
//! (propellant left, burn time, Mach) into forces, mass flows and mass properties.

pub mod aero;
pub mod engine;
pub mod imu;
pub mod mass;
pub mod servo;
pub mod tank;

pub use aero::{AeroCoefficients, AeroModel};
pub use engine::{CurveSample, Engine, EngineOutput, ThrustCurve};
pub use mass::{MassMoments, MassProperties, MassTable};
pub use tank::{SlugMoments, Tank};

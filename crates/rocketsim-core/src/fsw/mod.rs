//! The flight computer: navigation, guidance, attitude control and allocation, phase manager.

pub mod computer;
pub mod control;
pub mod guidance;
pub mod navigation;

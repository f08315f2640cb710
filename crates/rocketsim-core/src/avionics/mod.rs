//! The flight computer: navigation, guidance, attitude control and allocation, phase manager.

pub mod control;
pub mod navigation;

//! rocketsim as an FMI 2.0 co-simulation slave: the variables an importer sees
//! ([`variables`]), the model description and resources that declare them ([`description`]),
//! and an instance stepped from communication point to communication point
//! ([`CoSimulation`]). The C functions of the standard, and nothing else, are in the
//! `rocketsim-fmu` crate; `rocketsim fmu` packs the FMU.
//!
//! Time is the vehicle's own (`start_s` at the start, −1 s for the paper's vehicle).
//! Communication points may lie anywhere: the run steps on its own fixed grid whatever the
//! master's step, and outputs between the grid's instants are interpolated (see
//! [`CoSimulation`]), so an FMU flight is the CLI's flight, step for step, whenever its
//! inputs are left alone.

pub mod description;
mod instance;
pub mod variables;

pub use description::{
    MODEL_IDENTIFIER, SETTINGS_FILE, VEHICLE_FILE, guid, model_description, parse_settings,
    resource_files,
};
pub use instance::{CoSimulation, Phase, StepEnd};
pub use variables::{Causality, Role, VarType, Variable, variables};

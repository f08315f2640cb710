//! The declared vehicle: the file's serde types, loading TOML plus the CSV tables it names,
//! validation with file:line errors, and the resolved [`Vehicle`] the simulation flies.

mod build;
pub mod load;
pub mod schema;
pub mod source;
pub mod spans;
mod vehicle;

pub use load::{Override, ParsedFile};
pub use source::Source;
pub use vehicle::*;

use crate::error::InputErrors;

impl Vehicle {
    /// The embedded paper vehicle (compiled into the library).
    pub fn paper() -> Result<Vehicle, InputErrors> {
        Self::from_source(&Source::Embedded, &[])
    }

    /// A vehicle file on disk; its tables are read relative to it.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Vehicle, InputErrors> {
        Self::from_source(&Source::file(path), &[])
    }

    /// Reads, overrides, validates and resolves a vehicle. Every problem found is returned.
    pub fn from_source(source: &Source, overrides: &[Override]) -> Result<Vehicle, InputErrors> {
        let parsed = load::parse(source, overrides)?;
        build::build(source, parsed, overrides.to_vec())
    }

    /// The same vehicle with declared values changed by dotted key.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Vehicle, InputErrors> {
        let mut all = self.overrides.clone();
        all.extend_from_slice(overrides);
        Self::from_source(&self.source, &all)
    }
}

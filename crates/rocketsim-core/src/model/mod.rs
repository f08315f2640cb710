//! The declared vehicle: the file's serde types, loading TOML plus the CSV tables it names,
//! validation with file:line errors, and the resolved [`Vehicle`] the simulation flies.

mod build;
pub mod control;
mod cutoff;
mod geometry;
mod keys;
pub mod load;
pub mod network;
mod no_ops;
#[cfg(feature = "schema")]
pub mod reference;
pub mod run;
pub mod schema;
mod snapshot;
pub mod source;
pub mod spans;
mod vehicle;
mod warnings;

pub use cutoff::CutoffGains;
pub use geometry::StackInstant;
pub use keys::DeclaredKey;
pub use load::{Override, ParsedFile};
pub use snapshot::SnapshotError;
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

    /// Loads and validates a vehicle from the text of a vehicle file (named `<string>` in
    /// messages); the tables it names are read relative to `base_dir`.
    pub fn from_toml(
        text: &str,
        base_dir: impl AsRef<std::path::Path>,
    ) -> Result<Vehicle, InputErrors> {
        Self::from_source(&Source::text(text, base_dir), &[])
    }

    /// Reads, overrides, validates and resolves a vehicle. Every problem found is returned.
    pub fn from_source(source: &Source, overrides: &[Override]) -> Result<Vehicle, InputErrors> {
        Self::from_source_read(source, overrides, Default::default())
    }

    /// [`Vehicle::from_source`] with what `read` already holds of the source's files.
    fn from_source_read(
        source: &Source,
        overrides: &[Override],
        read: std::sync::Arc<load::ReadOnce>,
    ) -> Result<Vehicle, InputErrors> {
        let parsed = load::parse_read_once(source, overrides, &read)?;
        build::build(source, parsed, overrides.to_vec(), read)
    }

    /// The vehicle as it flies without perturbation guidance: every `guidance_cutoff` event
    /// becomes a timed event at the nominal cut-off `computer.guidance.nominal_cutoff_s`, and
    /// the cut-off gains are not read (they may not exist yet). This is the nominal trajectory
    /// `rocketsim guidance design` works on.
    pub fn nominal_without_cutoff_guidance(
        source: &Source,
        overrides: &[Override],
    ) -> Result<Vehicle, InputErrors> {
        let mut parsed = load::parse(source, overrides)?;
        let t = parsed
            .file
            .computer
            .as_ref()
            .and_then(|c| c.guidance.nominal_cutoff_s);
        let Some(t) = t else {
            let e = parsed.error_at(
                "computer.guidance.nominal_cutoff_s",
                "the nominal cut-off time is needed to design the cut-off gains",
            );
            return Err(InputErrors(vec![e]));
        };
        if let Some(c) = parsed.file.computer.as_mut() {
            c.guidance.cutoff_gains = None;
            c.guidance.lateral_gains = None;
            c.guidance.lateral_nominal = None;
        }
        for ev in &mut parsed.file.sequence {
            if ev
                .when
                .as_ref()
                .is_some_and(|w| w.guidance_cutoff.is_some())
            {
                ev.when = None;
                ev.at_s = Some(t);
            }
        }
        build::build(source, parsed, overrides.to_vec(), Default::default())
    }

    /// The same vehicle with declared values changed by dotted key: its declaration and tables
    /// as they were read for it (no file is read again), the overrides applied.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Vehicle, InputErrors> {
        let mut all = self.overrides.clone();
        all.extend_from_slice(overrides);
        Self::from_source_read(&self.source, &all, self.read.clone())
    }
}

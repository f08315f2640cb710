//! What a run is asked to do: the granularity it flies at and the options of one run.

use crate::model::network::FaultDecl;
use crate::model::run::Fidelity;

/// Options of one run (all optional but the fidelity).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Granularity.
    pub fidelity: Fidelity,
    /// Physics step, s (default: the vehicle's).
    pub dt_s: Option<f64>,
    /// Stop at this time at the latest, s (default: the vehicle's end or its `end` event).
    pub until_s: Option<f64>,
    /// Master seed of every random stream.
    pub seed: u64,
    /// Times at which a sample must exist exactly (the characterized points), s.
    pub sample_at_s: Vec<f64>,
    /// Faults injected into the avionics, on top of the vehicle's own `[[faults]]`.
    pub faults: Vec<FaultDecl>,
    /// Keep every bus transfer in the record (`Flight::bus`); a campaign, and the CLI's `run`
    /// without `--out`, turn it off (the buses fly the same; only their statistics are kept).
    pub record_bus: bool,
    /// Place every recorded sample on the ground track (its ground range and cross range
    /// from the launch site, a geodesic each); a campaign's rows and the CLI's `run`
    /// without `--out`, which do not read them, turn it off, and the samples' two columns
    /// are then NaN (a condition on them still places the samples it asks about).
    pub ground_track: bool,
    /// Fly a run of more than [`MAX_STEPS`] physics steps (refused otherwise: a mistyped
    /// `dt` of 1e-9 s would run for hours without a word).
    pub allow_long_run: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            fidelity: Fidelity::PointMass,
            dt_s: None,
            until_s: None,
            seed: 0,
            sample_at_s: Vec::new(),
            faults: Vec::new(),
            record_bus: true,
            ground_track: true,
            allow_long_run: false,
        }
    }
}

//! What a run is asked to do: the granularity it flies at and the options of one run.

use crate::avionics::bus::network::FaultDecl;

/// A dynamics granularity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Fidelity {
    /// One point; attitude is the guidance command.
    PointMass,
    /// One rigid body with closed-loop attitude control.
    RigidBody,
    /// Every segment a rapier body, joints removed at separation.
    Multibody,
}

impl Fidelity {
    /// All granularities, by name.
    pub const NAMES: [&'static str; 3] = ["point-mass", "rigid-body", "multibody"];

    /// Its name on the command line and in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Fidelity::PointMass => "point-mass",
            Fidelity::RigidBody => "rigid-body",
            Fidelity::Multibody => "multibody",
        }
    }

    /// Parses a name of [`Fidelity::NAMES`].
    pub fn parse(name: &str) -> Option<Fidelity> {
        match name {
            "point-mass" => Some(Fidelity::PointMass),
            "rigid-body" => Some(Fidelity::RigidBody),
            "multibody" => Some(Fidelity::Multibody),
            _ => None,
        }
    }

    /// Whether this build can fly it yet.
    pub fn is_available(&self) -> bool {
        true
    }
}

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

/// The most physics steps a run takes without [`RunOptions::allow_long_run`]: 20 million,
/// minutes of a rigid-body flight (the paper's 901 s at 10 ms are 90 100 steps).
pub const MAX_STEPS: u64 = 20_000_000;

/// Physics steps of `dt_s` from `start_s` to `end_s` (rounded up; `u64::MAX` for a step that
/// is not a positive finite number).
pub fn step_count(start_s: f64, end_s: f64, dt_s: f64) -> u64 {
    let n = ((end_s - start_s) / dt_s).ceil();
    if n.is_finite() && n >= 0.0 {
        n as u64
    } else {
        u64::MAX
    }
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

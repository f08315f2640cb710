//! Monte Carlo campaigns: dispersed flights of one vehicle, each run drawn from the master
//! seed and its own index alone (so run 17 is reproducible by itself), flown at one
//! granularity, and reduced to one row of results; and the statistics of the rows.
//!
//! This room knows nothing of threads or files: [`Campaign::run`] flies one run and
//! [`Row::csv_line`] formats it; the CLI (rayon, a progress bar, `runs.csv`) and the Python
//! module (any executor) decide how runs are spread and where rows go.

mod dispersion;
pub mod globe;
pub mod guidance_design;
mod summary;

pub use dispersion::{Dispersion, Distribution, draw, parse_dispersions, run_seed};
pub use summary::{Ellipse, Stats, Summary, impact_ellipse, stats};

use crate::forces::Config;
use crate::fsw::FlightSoftware;
use crate::fsw::guidance::ballistic_impact;
use crate::model::{Override, Vehicle};
use crate::record::{Flight, Outcome};
use crate::sim::{Fidelity, RunOptions, Simulation, simulate};

/// The paper vehicle's campaign file (`data/paper/campaign.toml`), compiled in.
pub const PAPER_CAMPAIGN: &str = include_str!("../../../../data/paper/campaign.toml");

/// Makes the flight software of one run of a vehicle (e.g. a connection to a flight software
/// that listens on a socket); its error is the run's failure.
#[derive(Clone)]
pub struct SoftwareSource(pub std::sync::Arc<MakeSoftware>);

/// What makes a run's flight software (see [`SoftwareSource`]).
pub type MakeSoftware = dyn Fn(&Vehicle) -> Result<Box<dyn FlightSoftware>, String> + Send + Sync;

impl std::fmt::Debug for SoftwareSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SoftwareSource(..)")
    }
}

/// A chosen instant of every run whose state a row holds besides the cut-off's (`mc --at T`,
/// `--at-event NAME`).
#[derive(Debug, Clone, PartialEq)]
pub enum AtPoint {
    /// A flight time, s (sampled exactly there; NaN for a run that ended before it).
    Time(f64),
    /// The first firing of the named event (the state after its actions; NaN for a run where
    /// it did not fire).
    Event(String),
}

impl AtPoint {
    /// The columns of the state at the point: its time, position and velocity (launch frame),
    /// altitude, inertial speed, latitude and longitude.
    pub const COLUMNS: [&'static str; 11] = [
        "at_time_s",
        "at_x_m",
        "at_y_m",
        "at_z_m",
        "at_vx_m_s",
        "at_vy_m_s",
        "at_vz_m_s",
        "at_alt_m",
        "at_speed_m_s",
        "at_lat_deg",
        "at_lon_deg",
    ];

    /// Checks the point against `vehicle`: a finite time within its run, or one of the
    /// events its runs fire (the declared sequence and the watched ones).
    pub fn check(&self, vehicle: &Vehicle) -> Result<(), crate::error::InputError> {
        match self {
            AtPoint::Time(t) if !(t.is_finite() && *t >= vehicle.sim.start_s) => Err(
                crate::error::InputError::new(
                    "<option>",
                    format!(
                        "the time must be a finite number of seconds from the run's start, {} s (got {t})",
                        vehicle.sim.start_s
                    ),
                )
                .with_key("--at"),
            ),
            AtPoint::Event(name) => {
                let known: Vec<String> =
                    vehicle.events_flown().into_iter().map(|e| e.name).collect();
                if known.contains(name) {
                    Ok(())
                } else {
                    Err(crate::error::InputError::new(
                        "<option>",
                        format!("unknown event `{name}` (one of: {})", known.join(", ")),
                    )
                    .with_key("--at-event"))
                }
            }
            _ => Ok(()),
        }
    }
}

/// A campaign: the vehicle, what is dispersed, how it flies.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The nominal vehicle.
    pub vehicle: Vehicle,
    /// The dispersed values.
    pub dispersions: Vec<Dispersion>,
    /// Granularity.
    pub fidelity: Fidelity,
    /// Master seed.
    pub seed: u64,
    /// The spent bodies whose impacts are columns (multibody), in order.
    pub spent_bodies: Vec<String>,
    /// Where each run's flight software comes from (None: the built-in, in process).
    pub flight_software: Option<SoftwareSource>,
    /// An instant whose state each row holds too ([`AtPoint::COLUMNS`], after the cut-off's
    /// and before the spent bodies' impacts).
    pub at: Option<AtPoint>,
}

/// One run's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run index.
    pub run: u64,
    /// The drawn values, in the campaign's order.
    pub values: Vec<f64>,
    /// The results, in [`Campaign::result_columns`] order (NaN when not reached).
    pub results: Vec<f64>,
    /// Empty for a completed run; else why it stopped or failed.
    pub failure: String,
}

impl Campaign {
    /// A campaign of `vehicle` with `dispersions`.
    pub fn new(
        vehicle: Vehicle,
        dispersions: Vec<Dispersion>,
        fidelity: Fidelity,
        seed: u64,
    ) -> Self {
        // The bodies left behind by the sequence's separations (Config names a body by its
        // root segment): their impact points are columns of a multibody campaign.
        let mut cfg = Config::initial(&vehicle);
        for ev in &vehicle.sequence {
            for &j in &ev.separate {
                cfg.joint_active[j] = false;
            }
        }
        cfg.rebuild_bodies(&vehicle);
        let spent_bodies = if fidelity == Fidelity::Multibody {
            let mut b = cfg.body_names[1..].to_vec();
            b.sort();
            b
        } else {
            Vec::new()
        };
        Campaign {
            vehicle,
            dispersions,
            fidelity,
            seed,
            spent_bodies,
            flight_software: None,
            at: None,
        }
    }

    /// The columns of the results, after `run` and the drawn values.
    pub fn result_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = [
            "cutoff_time_s",
            "cutoff_x_m",
            "cutoff_y_m",
            "cutoff_z_m",
            "cutoff_vx_m_s",
            "cutoff_vy_m_s",
            "cutoff_vz_m_s",
            "cutoff_alt_m",
            "cutoff_speed_m_s",
            "iip_lat_deg",
            "iip_lon_deg",
            "max_q_pa",
            "max_attitude_error_deg",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        if self.at.is_some() {
            c.extend(AtPoint::COLUMNS.iter().map(|s| s.to_string()));
        }
        for b in &self.spent_bodies {
            c.push(format!("{b}_impact_time_s"));
            c.push(format!("{b}_impact_lat_deg"));
            c.push(format!("{b}_impact_lon_deg"));
        }
        c
    }

    /// Every column of `runs.csv`, in order.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string()];
        h.extend(self.dispersions.iter().map(|d| d.key.clone()));
        h.extend(self.result_columns());
        h.push("failure".into());
        h
    }

    /// The impact points that have a dispersion ellipse in the summary: (name, lat column,
    /// lon column).
    pub fn impact_points(&self) -> Vec<(String, String, String)> {
        let mut p = vec![(
            "vehicle (vacuum impact point at cut-off)".to_string(),
            "iip_lat_deg".to_string(),
            "iip_lon_deg".to_string(),
        )];
        for b in &self.spent_bodies {
            p.push((
                b.clone(),
                format!("{b}_impact_lat_deg"),
                format!("{b}_impact_lon_deg"),
            ));
        }
        p
    }

    /// Flies run `run`: its values drawn, the vehicle overridden with them, its own seed.
    /// A run that cannot be built or flown is a row with its failure, not an error.
    pub fn run(&self, run: u64) -> Row {
        self.fly(run, false).0
    }

    /// Run `run` flown whole, its bus traffic recorded: its row (the same as [`Campaign::run`]'s)
    /// and, when it could be flown, its vehicle (the drawn values applied) and its flight.
    pub fn run_flight(&self, run: u64) -> (Row, Option<(Vehicle, Flight)>) {
        self.fly(run, true)
    }

    fn fly(&self, run: u64, record_bus: bool) -> (Row, Option<(Vehicle, Flight)>) {
        let values = draw(&self.dispersions, self.seed, run);
        let n = self.result_columns().len();
        let fail = |msg: String| Row {
            run,
            values: values.clone(),
            results: vec![f64::NAN; n],
            failure: msg,
        };
        let overrides: Vec<Override> = self
            .dispersions
            .iter()
            .zip(&values)
            .map(|(d, x)| Override::new(d.key.as_str(), *x))
            .collect();
        let v = if overrides.is_empty() {
            self.vehicle.clone()
        } else {
            match self.vehicle.with_overrides(&overrides) {
                Ok(v) => v,
                Err(e) => {
                    return (
                        fail(format!("the drawn values do not make a vehicle: {e}")),
                        None,
                    );
                }
            }
        };
        let opts = RunOptions {
            fidelity: self.fidelity,
            seed: run_seed(self.seed, run),
            record_bus,
            // A row reads the cut-off state, the dynamic pressure, the attitude error and
            // the impacts; a run flown whole (`--run K --out`) keeps everything.
            ground_track: record_bus,
            // A chosen time is sampled exactly.
            sample_at_s: match &self.at {
                Some(AtPoint::Time(t)) => vec![*t],
                _ => Vec::new(),
            },
            ..RunOptions::default()
        };
        let flown = match &self.flight_software {
            None => simulate(&v, &opts),
            Some(source) => match (source.0)(&v) {
                Ok(sw) => Simulation::with_flight_software(&v, &opts, sw).map(Simulation::run),
                Err(e) => return (fail(format!("no flight software for the run: {e}")), None),
            },
        };
        match flown {
            Ok(f) => {
                let results = self.results(&v, &f);
                let failure = match &f.outcome {
                    Outcome::Completed => String::new(),
                    Outcome::Stopped(m) => m.clone(),
                };
                let row = Row {
                    run,
                    values,
                    results,
                    failure,
                };
                (row, Some((v, f)))
            }
            Err(e) => (fail(e.to_string()), None),
        }
    }

    fn results(&self, v: &Vehicle, f: &Flight) -> Vec<f64> {
        let nan = f64::NAN;
        let mut r = Vec::with_capacity(self.result_columns().len());
        let cut = f.cutoff();
        match &cut {
            Some(s) => {
                r.push(s.time_s);
                r.extend([s.position_m.x, s.position_m.y, s.position_m.z]);
                r.extend([s.velocity_m_s.x, s.velocity_m_s.y, s.velocity_m_s.z]);
                r.push(s.alt_m);
                r.push(s.velocity_m_s.norm());
                let site = [v.initial.site.lat_rad, v.initial.site.lon_rad];
                match ballistic_impact(
                    &v.environment,
                    site,
                    s.position_m,
                    s.velocity_m_s,
                    s.time_s,
                    0.5,
                ) {
                    Ok(i) => {
                        r.extend([i.lat_lon_rad[0].to_degrees(), i.lat_lon_rad[1].to_degrees()])
                    }
                    Err(_) => r.extend([nan, nan]),
                }
            }
            None => r.extend([nan; 11]),
        }
        let vehicle = f.body_samples(0);
        // NaN (an empty cell) stays for a run without a computer: no attitude error applies.
        let (mut q, mut att) = (0.0f64, f64::NAN);
        for s in vehicle.filter(|s| cut.as_ref().is_none_or(|c| s.time_s <= c.time_s)) {
            q = q.max(s.dynamic_pressure_pa);
            for e in s.gnc.attitude_error_rad {
                if e.is_finite() {
                    att = att.max(e.abs().to_degrees());
                }
            }
        }
        r.push(q);
        r.push(att);
        if let Some(at) = &self.at {
            let t = match at {
                AtPoint::Time(t) => Some(*t),
                AtPoint::Event(name) => f.event(name).map(|e| e.time_s),
            };
            // Only within what the run flew: a row never extrapolates past its end.
            let end = f
                .body_samples(0)
                .last()
                .map_or(f64::NEG_INFINITY, |s| s.time_s);
            match t.filter(|t| *t <= end).and_then(|t| f.at(0, t)) {
                Some(s) => {
                    r.push(s.time_s);
                    r.extend([s.position_m.x, s.position_m.y, s.position_m.z]);
                    r.extend([s.velocity_m_s.x, s.velocity_m_s.y, s.velocity_m_s.z]);
                    r.extend([s.alt_m, s.velocity_m_s.norm()]);
                    r.extend([s.lat_rad.to_degrees(), s.lon_rad.to_degrees()]);
                }
                None => r.extend([nan; AtPoint::COLUMNS.len()]),
            }
        }
        for b in &self.spent_bodies {
            match f.impacts.iter().find(|i| &i.body == b) {
                Some(i) => r.extend([i.time_s, i.lat_deg, i.lon_deg]),
                None => r.extend([nan; 3]),
            }
        }
        r
    }
}

/// A number as `runs.csv` holds it: shortest round-trip form, empty for NaN.
fn cell(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x}")
    }
}

impl Row {
    /// The row as a line of `runs.csv` (no newline); the failure is quoted when it has one.
    pub fn csv_line(&self) -> String {
        let mut cells = vec![self.run.to_string()];
        cells.extend(self.values.iter().map(|x| cell(*x)));
        cells.extend(self.results.iter().map(|x| cell(*x)));
        cells.push(if self.failure.is_empty() {
            String::new()
        } else {
            format!(
                "\"{}\"",
                self.failure.replace('"', "\"\"").replace('\n', " ")
            )
        });
        cells.join(",")
    }
}

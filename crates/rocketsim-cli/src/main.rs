//! `rocketsim`: fly declared launch vehicles from the terminal.
//!
//! A thin layer over `rocketsim-core`: parse arguments, call the core, print.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

mod fmu;
mod mc;
mod target;
use rocketsim_core::model::network::parse_fault;
use rocketsim_core::{
    Error, Fidelity, Flight, Override, RunOptions, Source, Vehicle,
    env::{Atmosphere, Geodetic, GravityModel, environment::gravity_ned},
    record::Outcome,
};
use serde_json::json;

#[derive(Parser)]
#[command(
    name = "rocketsim",
    version,
    about = "Flight simulator for multi-stage launch vehicles whose structure changes in flight"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a vehicle (default: the embedded paper vehicle) and print how it went.
    Run {
        /// Vehicle file (TOML); without it, the paper's two-stage rocket with four boosters.
        vehicle: Option<PathBuf>,
        /// Granularity: point-mass, rigid-body or multibody.
        #[arg(long, default_value = "point-mass")]
        fidelity: String,
        /// Physics step, s (default: the vehicle's).
        #[arg(long, allow_hyphen_values = true)]
        dt: Option<f64>,
        /// Stop at this time, s.
        #[arg(long, allow_hyphen_values = true)]
        until: Option<f64>,
        /// Characterized points, s (default: the vehicle's, for the paper 30,60,90,120).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        at: Option<Vec<f64>>,
        /// Master seed of the random streams.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write trajectory.csv, events.csv (gimbals.csv, loads.csv where flown; with buses
        /// bus.csv, bus_decoded.csv and bus.ch10, IRIG 106 Chapter 10) and the globe files
        /// flight.czml (Cesium) and flight.kml (Google Earth) into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON object instead of tables.
        #[arg(long)]
        json: bool,
        /// Inject an avionics fault, TERMINAL:KIND@TIME_S (repeatable), KIND one of
        /// no-response, parity, message-error, illegal-command (terminals), lost (bus-a, bus-b),
        /// corrupt, drop, insert, framing, dead (the 458 link); e.g. imu1:no-response@40,
        /// bus-a:lost@0.
        #[arg(long = "fault", value_name = "TERMINAL:KIND@TIME_S")]
        faults: Vec<String>,
        /// Fly a run of more than 20 million physics steps (refused otherwise).
        #[arg(long)]
        allow_long_run: bool,
        /// Fly with the flight software listening at tcp://HOST:PORT (e.g. `rocketsim fsw
        /// --listen PORT`) instead of the built-in, lock-step over the socket, one exchange per
        /// computer cycle.
        #[arg(long = "flight-software", value_name = "tcp://HOST:PORT")]
        flight_software: Option<String>,
        /// How long to wait for the flight software over a socket to connect and to answer
        /// each cycle, s (wall clock).
        #[arg(long, default_value_t = 10.0, value_name = "S")]
        flight_software_timeout: f64,
        /// Change a declared value, KEY=VALUE (repeatable; the keys of campaign files,
        /// e.g. segments.payload.dry_mass_kg=1500; the value is TOML, a bare word a string).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// A Monte Carlo campaign: dispersed flights on every core, rows streamed to
    /// DIR/runs.csv in run order, a summary at the end. Ctrl-C stops it with the rows
    /// written so far; --resume continues it.
    Mc {
        /// Vehicle file (TOML); without it, the paper's vehicle and its campaign.
        vehicle: Option<PathBuf>,
        /// Campaign file with the [dispersions] (default for the paper's vehicle:
        /// data/paper/campaign.toml, compiled in).
        #[arg(long)]
        campaign: Option<PathBuf>,
        /// Number of runs.
        #[arg(long, default_value_t = 100)]
        runs: u64,
        /// Parallel runs (default: every core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Master seed: run k's values come from it and k alone.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Granularity: point-mass, rigid-body or multibody.
        #[arg(long, default_value = "rigid-body")]
        fidelity: String,
        /// Output directory (runs.csv, summary.txt).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the campaign whose runs.csv is in --out.
        #[arg(long)]
        resume: bool,
        /// Fly with the flight software listening at tcp://HOST:PORT (e.g. `rocketsim fsw
        /// --listen PORT`) instead of the built-in, lock-step over the socket, one exchange per
        /// computer cycle.
        #[arg(long = "flight-software", value_name = "tcp://HOST:PORT")]
        flight_software: Option<String>,
        /// How long to wait for the flight software over a socket to connect and to answer
        /// each cycle, s (wall clock).
        #[arg(long, default_value_t = 10.0, value_name = "S")]
        flight_software_timeout: f64,
        /// Fly run K alone and print its row (the same row the campaign writes); with --out
        /// DIR, also write its whole record (the files `run --out` writes) into DIR/run-K/.
        #[arg(long = "run", value_name = "K")]
        only: Option<u64>,
        /// Change a declared value, KEY=VALUE (repeatable; the keys of campaign files,
        /// e.g. segments.payload.dry_mass_kg=1500; the value is TOML, a bare word a string).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Also hold each run's state at this flight time, s (columns at_time_s, at_x_m, ...,
        /// at_lon_deg; empty for a run that ended before it).
        #[arg(
            long,
            value_name = "T",
            allow_hyphen_values = true,
            conflicts_with = "at_event"
        )]
        at: Option<f64>,
        /// Also hold each run's state just after this event first fires (a declared one, or
        /// a watched one: `stage1_depleted`, `stage1_burnout`, `impact`, ...; empty for a run
        /// where it did not).
        #[arg(long = "at-event", value_name = "NAME")]
        at_event: Option<String>,
    },
    /// Run the vehicle's built-in flight software as a separate process that simulations
    /// connect to (`run --flight-software tcp://HOST:PORT`): software in the loop over a
    /// socket, the ICD's words on the wire. It prints `listening on HOST:PORT`, then serves
    /// every simulation that connects (each on a thread), until stopped.
    Fsw {
        /// Vehicle file (TOML); without it, the paper's two-stage rocket with four boosters.
        vehicle: Option<PathBuf>,
        /// The TCP port to listen on (0: any free port, printed).
        #[arg(long, value_name = "PORT")]
        listen: Option<u16>,
        /// The address to listen on.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// Serve one simulation, then exit.
        #[arg(long)]
        once: bool,
        /// Print the interface (every message and field, as numbered on the wire) and its
        /// hash, instead of listening.
        #[arg(long)]
        describe: bool,
        /// Give up on a simulation that sends nothing for this long, s (default: wait).
        #[arg(long, value_name = "S")]
        timeout: Option<f64>,
        /// Change a declared value, KEY=VALUE (repeatable), as the simulation does.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Check a vehicle file: a summary and exit 0, or every error found and exit 1.
    Validate {
        /// Vehicle file (TOML).
        path: PathBuf,
        /// Change a declared value, KEY=VALUE (repeatable; the keys of campaign files,
        /// e.g. segments.payload.dry_mass_kg=1500; the value is TOML, a bare word a string).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List every declared value by the dotted key `--set`, campaign files and the FMU's
    /// `overrides` take, with its value and unit (default: the embedded paper vehicle).
    Keys {
        /// Vehicle file (TOML); without it, the paper's two-stage rocket with four boosters.
        vehicle: Option<PathBuf>,
        /// Change a declared value first, KEY=VALUE (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Print the vehicle file's reference: every key with its type, unit, default and meaning
    /// (Markdown, as docs/schema.md holds it), generated from the types the loader reads.
    Schema {
        /// Print it as a JSON Schema instead (for editors that check TOML against one).
        #[arg(long)]
        json: bool,
    },
    /// Write an FMI 2.0 co-simulation FMU of a vehicle (default: the embedded paper vehicle),
    /// for Modelica, Simulink or any FMI importer. Its library must be built beside this
    /// executable (`cargo build --release -p rocketsim-fmu`).
    Fmu {
        /// Vehicle file (TOML); without it, the paper's two-stage rocket with four boosters.
        vehicle: Option<PathBuf>,
        /// Granularity the FMU flies: point-mass, rigid-body or multibody.
        #[arg(long, default_value = "rigid-body")]
        fidelity: String,
        /// The FMU to write (FILE.fmu).
        #[arg(long)]
        out: PathBuf,
    },
    /// Design a trajectory as POST does: solve a problem file's free parameters
    /// (`[[target.free]]`) for its goals (`[[target.goal]]`), within its path limits
    /// (`[[target.constraint]]`), toward its objective (`[target.objective]`), by flying the
    /// vehicle. Exit status 4: no solution (the best point is reported).
    Target {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Granularity the flights fly (default: the problem's, else point-mass).
        #[arg(long)]
        fidelity: Option<String>,
        /// Directory for solution.toml (the `--set` list) and any shaped programme table.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Guidance tools.
    Guidance {
        #[command(subcommand)]
        command: GuidanceCommand,
    },
    /// Atmosphere (US Standard Atmosphere 1976) and J2 gravitation at a point.
    Env {
        /// Geodetic latitude, degrees.
        #[arg(long, allow_hyphen_values = true)]
        lat: f64,
        /// Longitude, degrees east.
        #[arg(long, allow_hyphen_values = true)]
        lon: f64,
        /// Height above the WGS84 ellipsoid, m.
        #[arg(long, allow_hyphen_values = true)]
        alt: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum GuidanceCommand {
    /// Design the perturbation-guidance cut-off gains: fly the nominal trajectory (point mass,
    /// cut-off at `computer.guidance.nominal_cutoff_s`), differentiate the ballistic impact
    /// range of its burnout state, and write the gains table the vehicle names.
    Design {
        /// Vehicle file (TOML); without it, the embedded paper vehicle.
        vehicle: Option<PathBuf>,
        /// Where to write the table (default: the file `computer.guidance.cutoff_gains` names,
        /// beside the vehicle; for the embedded vehicle, standard output).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing to a reader that has gone (`| head`) would panic;
    // with the default disposition the process ends quietly as other Unix tools do. Files
    // are written whole before any output (write_atomic), so nothing is left half-written.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL at start-up, before any thread runs.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    // Ctrl-C asks the run or the campaign to stop; what it has is written before it exits.
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let result = match cli.command {
        Command::Run {
            vehicle,
            fidelity,
            dt,
            until,
            at,
            seed,
            out,
            json,
            faults,
            allow_long_run,
            flight_software,
            flight_software_timeout,
            set,
        } => parse_sets(&set).and_then(|set| {
            let v = load(vehicle, &set)?;
            let software = remote_software(flight_software.as_deref(), flight_software_timeout)?;
            run(
                v,
                software,
                &fidelity,
                dt,
                until,
                at,
                seed,
                out,
                json,
                &faults,
                allow_long_run,
                &interrupted,
            )
        }),
        Command::Mc {
            vehicle,
            campaign,
            runs,
            jobs,
            seed,
            fidelity,
            out,
            resume,
            only,
            flight_software,
            flight_software_timeout,
            set,
            at,
            at_event,
        } => parse_sets(&set).and_then(|set| {
            mc::mc(
                mc::McArgs {
                    at: match (at, at_event) {
                        (Some(t), _) => Some(rocketsim_core::campaign::AtPoint::Time(t)),
                        (None, Some(e)) => Some(rocketsim_core::campaign::AtPoint::Event(e)),
                        (None, None) => None,
                    },
                    flight_software: remote_software(
                        flight_software.as_deref(),
                        flight_software_timeout,
                    )?,
                    vehicle,
                    campaign,
                    runs,
                    jobs,
                    seed,
                    fidelity,
                    out,
                    resume,
                    only,
                    set,
                },
                interrupted.clone(),
            )
        }),
        Command::Fsw {
            vehicle,
            listen,
            host,
            once,
            describe,
            timeout,
            set,
        } => parse_sets(&set).and_then(|set| {
            let v = load(vehicle, &set)?;
            fsw(&v, listen, &host, once, describe, timeout)
        }),
        Command::Validate { path, set } => parse_sets(&set).and_then(|set| validate(&path, &set)),
        Command::Keys { vehicle, set } => parse_sets(&set).and_then(|set| {
            let v = load(vehicle, &set)?;
            for k in v.keys()? {
                match k.unit {
                    Some(u) => println!("{} = {}  # {u}", k.key, k.value),
                    None => println!("{} = {}", k.key, k.value),
                }
            }
            Ok(ExitCode::SUCCESS)
        }),
        Command::Schema { json } => {
            if json {
                let schema = rocketsim_core::model::reference::json_schema();
                println!(
                    "{}",
                    serde_json::to_string_pretty(&schema).unwrap_or_default()
                );
            } else {
                print!("{}", rocketsim_core::model::reference::markdown());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Fmu {
            vehicle,
            fidelity,
            out,
        } => parse_fidelity(&fidelity).and_then(|f| {
            let v = load(vehicle, &[])?;
            println!("{}", fmu::write_fmu(&v, f, &out)?);
            Ok(ExitCode::SUCCESS)
        }),
        Command::Guidance {
            command: GuidanceCommand::Design { vehicle, out },
        } => guidance_design(vehicle, out),
        Command::Target {
            problem,
            fidelity,
            out,
        } => target::target(problem, fidelity, out),
        Command::Env {
            lat,
            lon,
            alt,
            json,
        } => env(lat, lon, alt, json),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", e.to_string().replace('\n', "\nerror: "));
            ExitCode::from(1)
        }
    }
}

/// The vehicle of `--vehicle` (the embedded paper vehicle without it), overridden.
pub(crate) fn load(vehicle: Option<PathBuf>, overrides: &[Override]) -> Result<Vehicle, Error> {
    match vehicle {
        Some(p) => Ok(Vehicle::from_source(&Source::file(p), overrides)?),
        None if overrides.is_empty() => Ok(paper()?),
        None => Ok(Vehicle::from_source(&Source::Embedded, overrides)?),
    }
}

/// The embedded paper vehicle as this program's build built it (`build.rs`).
static PAPER_SNAPSHOT: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/paper.snapshot"));

/// The embedded paper vehicle, read from the snapshot its build wrote: parsing and checking
/// its files again was most of a start-up. Built from its files if the snapshot is refused
/// (a test holds that it is not, and that it is the vehicle built anew).
pub(crate) fn paper() -> Result<Vehicle, rocketsim_core::InputErrors> {
    Vehicle::from_snapshot(PAPER_SNAPSHOT).or_else(|_| Vehicle::paper())
}

/// The `--set KEY=VALUE` options, by the parser campaign files and the FMU use.
fn parse_sets(set: &[String]) -> Result<Vec<Override>, Error> {
    set.iter()
        .map(|a| {
            Override::parse(a).map_err(|e| {
                rocketsim_core::InputError::new("<option>", e)
                    .with_key("--set")
                    .into()
            })
        })
        .collect()
}

/// A progress bar on a terminal for a run that takes more than a second (simulated seconds
/// against the end time), checked every few hundred steps so it costs nothing.
struct Progress {
    start: std::time::Instant,
    t0: f64,
    t_end: f64,
    bar: std::cell::OnceCell<indicatif::ProgressBar>,
    calls: std::cell::Cell<u32>,
}

impl Progress {
    fn new(t0: f64, t_end: f64) -> Self {
        Self {
            start: std::time::Instant::now(),
            t0,
            t_end,
            bar: std::cell::OnceCell::new(),
            calls: std::cell::Cell::new(0),
        }
    }

    fn tick(&self, t: f64) {
        let n = self.calls.get().wrapping_add(1);
        self.calls.set(n);
        if !n.is_multiple_of(256) {
            return;
        }
        if self.bar.get().is_none() {
            use std::io::IsTerminal;
            if self.start.elapsed().as_secs_f64() < 1.0 || !std::io::stderr().is_terminal() {
                return;
            }
            let bar = indicatif::ProgressBar::new(((self.t_end - self.t0) * 1e3) as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] t = {msg} s (ETA {eta})",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            let _ = self.bar.set(bar);
        }
        if let Some(bar) = self.bar.get() {
            bar.set_position(((t - self.t0) * 1e3).max(0.0) as u64);
            bar.set_message(format!("{t:.1}"));
        }
    }

    fn done(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}

pub(crate) fn parse_fidelity(fidelity: &str) -> Result<Fidelity, Error> {
    Ok(Fidelity::parse(fidelity).ok_or_else(|| {
        rocketsim_core::InputError::new(
            "<option>",
            format!(
                "unknown fidelity `{fidelity}` (one of: {})",
                Fidelity::NAMES.join(", ")
            ),
        )
        .with_key("--fidelity")
    })?)
}

/// A connection to a flight software over a socket, made for each run of a vehicle.
pub(crate) type Remote = Option<rocketsim_core::campaign::SoftwareSource>;

/// `--flight-software tcp://HOST:PORT` as a maker of connections (checked now, connected per
/// run), with `timeout_s` for the connection and every answer.
fn remote_software(url: Option<&str>, timeout_s: f64) -> Result<Remote, Error> {
    let Some(url) = url else { return Ok(None) };
    let address = rocketsim_core::fsw::socket::parse_address(url).map_err(|e| {
        rocketsim_core::InputError::new("<option>", e).with_key("--flight-software")
    })?;
    if !(timeout_s.is_finite() && timeout_s > 0.0) {
        return Err(rocketsim_core::InputError::new(
            "<option>",
            format!("must be a positive number of seconds (got {timeout_s})"),
        )
        .with_key("--flight-software-timeout")
        .into());
    }
    let timeout = std::time::Duration::from_secs_f64(timeout_s);
    Ok(Some(rocketsim_core::campaign::SoftwareSource(Arc::new(
        move |v: &Vehicle| -> Result<Box<dyn rocketsim_core::fsw::FlightSoftware>, String> {
            rocketsim_core::fsw::socket::RemoteFlightSoftware::connect(v, &address, timeout)
                .map(|r| Box::new(r) as Box<dyn rocketsim_core::fsw::FlightSoftware>)
                .map_err(|e| e.message)
        },
    ))))
}

/// `rocketsim fsw`: the built-in flight software of `v` served on a socket, or its interface.
fn fsw(
    v: &Vehicle,
    listen: Option<u16>,
    host: &str,
    once: bool,
    describe: bool,
    timeout_s: Option<f64>,
) -> Result<ExitCode, Error> {
    let iface = rocketsim_core::fsw::Interface::of(v);
    if v.computer.is_none() {
        return Err(rocketsim_core::InputError::new(
            v.source.vehicle_name(),
            "the vehicle declares no [computer]: it has no flight software to serve",
        )
        .with_key("computer")
        .into());
    }
    if describe {
        print!("{}", iface.describe(v));
        println!("hash {:016x}", iface.fingerprint(v));
        return Ok(ExitCode::SUCCESS);
    }
    let Some(port) = listen else {
        return Err(rocketsim_core::InputError::new(
            "<option>",
            "give the port to listen on (--listen PORT, 0 for any free one) or ask for --describe",
        )
        .with_key("--listen")
        .into());
    };
    let timeout = match timeout_s {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            return Err(rocketsim_core::InputError::new(
                "<option>",
                format!("must be a positive number of seconds (got {t})"),
            )
            .with_key("--timeout")
            .into());
        }
        t => t.map(std::time::Duration::from_secs_f64),
    };
    let io = |e: std::io::Error| Error::Io {
        path: format!("{host}:{port}"),
        source: e,
    };
    let listener = std::net::TcpListener::bind((host, port)).map_err(io)?;
    let at = listener.local_addr().map_err(io)?;
    println!("listening on {at}");
    use std::io::Write;
    let _ = std::io::stdout().flush();
    rocketsim_core::fsw::socket::listen(v, listener, timeout, once, &|m| eprintln!("{m}"))
        .map_err(io)?;
    Ok(ExitCode::SUCCESS)
}

#[allow(clippy::too_many_arguments)]
fn run(
    v: Vehicle,
    software: Remote,
    fidelity: &str,
    dt: Option<f64>,
    until: Option<f64>,
    at: Option<Vec<f64>>,
    seed: u64,
    out: Option<PathBuf>,
    as_json: bool,
    faults: &[String],
    allow_long_run: bool,
    interrupted: &AtomicBool,
) -> Result<ExitCode, Error> {
    let fidelity = parse_fidelity(fidelity)?;
    let at = at.unwrap_or_else(|| v.sim.characterized_s.clone());
    let faults = faults
        .iter()
        .map(|f| {
            parse_fault(f)
                .map_err(|e| rocketsim_core::InputError::new("<option>", e).with_key("--fault"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let opts = RunOptions {
        fidelity,
        dt_s: dt,
        until_s: until,
        seed,
        sample_at_s: at.clone(),
        faults,
        allow_long_run,
        // The transfers' record goes only to the files of `--out`: without it, the buses fly
        // as declared and only their statistics are kept.
        record_bus: out.is_some(),
        // Likewise the ground track (a geodesic per sample, a tenth of a point-mass flight):
        // only trajectory.csv and the globe files read it; the printed report does not.
        ground_track: out.is_some(),
    };
    // The output directory is checked before the flight, so that a finished flight is not
    // lost to a path that cannot take it.
    if let Some(dir) = &out {
        if dir.exists() && !dir.is_dir() {
            return Err(rocketsim_core::InputError::new(
                "<option>",
                format!("{} exists and is not a directory", dir.display()),
            )
            .with_key("--out")
            .into());
        }
        std::fs::create_dir_all(dir).map_err(|e| Error::Io {
            path: dir.display().to_string(),
            source: e,
        })?;
    }
    let mut sim = match software {
        None => rocketsim_core::Simulation::new(&v, &opts)?,
        Some(source) => {
            let sw = (source.0)(&v).map_err(Error::Run)?;
            rocketsim_core::Simulation::with_flight_software(&v, &opts, sw)?
        }
    };
    for w in sim.warnings() {
        eprintln!("warning: {w}");
    }
    let progress = Progress::new(sim.time(), sim.end_time());
    while sim.step_span() {
        if interrupted.load(Ordering::SeqCst) {
            break;
        }
        progress.tick(sim.time());
    }
    progress.done();
    let stopped_by_user = !sim.is_finished();
    let mut flight = sim.finish();
    if stopped_by_user {
        let t = flight.samples.last().map_or(f64::NAN, |s| s.time_s);
        flight.outcome = Outcome::Stopped(format!("interrupted by the user at {t:.3} s"));
    }
    let written = match &out {
        Some(dir) => Some((dir, flight.write_outputs(dir, &v)?)),
        None => None,
    };
    if as_json {
        println!(
            "{}",
            serde_json::to_string(&flight.to_json(&at)).unwrap_or_default()
        );
    } else {
        print_report(&v, &flight, &at);
        if let Some((dir, files)) = written {
            println!("\nwrote {} in {}", files.join(", "), dir.display());
        }
    }
    Ok(match flight.outcome {
        Outcome::Completed => ExitCode::SUCCESS,
        Outcome::Stopped(m) if stopped_by_user => {
            eprintln!("{m}: the record up to then is written");
            ExitCode::from(130)
        }
        Outcome::Stopped(m) => {
            eprintln!("error: the flight stopped: {m}");
            ExitCode::from(3)
        }
    })
}

fn guidance_design(vehicle: Option<PathBuf>, out: Option<PathBuf>) -> Result<ExitCode, Error> {
    let source = match &vehicle {
        Some(p) => Source::file(p),
        None => Source::Embedded,
    };
    let d = rocketsim_core::campaign::guidance_design::design(&source, &[])?;
    let v = Vehicle::nominal_without_cutoff_guidance(&source, &[])?;
    let csv = d.to_csv(&v.name);
    // The table's name as the file declares it (the nominal vehicle no longer reads it).
    let declared = rocketsim_core::model::load::parse(&source, &[])?;
    let target = out.or_else(|| {
        let name = declared
            .file
            .computer
            .as_ref()?
            .guidance
            .cutoff_gains
            .clone()?;
        let dir = vehicle.as_ref()?.parent()?.to_path_buf();
        Some(dir.join(name))
    });
    let g = &d.gains;
    eprintln!(
        "nominal cut-off at {} s: impact range {:.1} m, J* = {:.6e} m",
        g.t_nominal_s, d.impact.range_m, g.j_nominal
    );
    eprintln!(
        "k = ({:.6e}, {:.6e}, {:.6e}) m/m, ({:.6e}, {:.6e}, {:.6e}) s",
        g.k[0], g.k[1], g.k[2], g.k[3], g.k[4], g.k[5]
    );
    let lateral = d.lateral_csv(&v.name);
    let lateral_target = declared
        .file
        .computer
        .as_ref()
        .and_then(|c| c.guidance.lateral_nominal.clone())
        .and_then(|name| Some(target.as_ref()?.with_file_name(name)));
    match target {
        Some(path) => {
            rocketsim_core::record::write_atomic(&path, csv.as_bytes())?;
            eprintln!("wrote {}", path.display());
            if let Some(lp) = lateral_target {
                rocketsim_core::record::write_atomic(&lp, lateral.as_bytes())?;
                eprintln!("wrote {}", lp.display());
            }
        }
        None => print!("{csv}"),
    }
    Ok(ExitCode::SUCCESS)
}

fn print_report(v: &Vehicle, f: &Flight, at: &[f64]) {
    println!(
        "{} — {} flight, dt {} s, seed {}",
        v.name,
        f.fidelity.name(),
        f.dt_s,
        f.seed
    );
    let reference = v.reference.as_ref();
    let labels = ["X/m", "Y/m", "Z/m", "Vx/(m/s)", "Vy/(m/s)", "Vz/(m/s)"];
    for &t in at {
        let Some(s) = f.at(0, t) else {
            println!(
                "\n{t} s: not reached (the run ended at {:.3} s)",
                f.samples.last().map_or(0.0, |s| s.time_s)
            );
            continue;
        };
        let sim = [
            s.position_m.x,
            s.position_m.y,
            s.position_m.z,
            s.velocity_m_s.x,
            s.velocity_m_s.y,
            s.velocity_m_s.z,
        ];
        let std = reference
            .and_then(|r| r.points.iter().find(|p| (p.time_s - t).abs() < 1e-9))
            .map(|p| {
                [
                    p.position_m.x,
                    p.position_m.y,
                    p.position_m.z,
                    p.velocity_m_s.x,
                    p.velocity_m_s.y,
                    p.velocity_m_s.z,
                ]
            });
        println!();
        match (&std, reference) {
            (Some(_), Some(r)) => println!(
                "{:>10}  {:>14} {:>14} {:>12} {:>9}   t = {t} s",
                "", "rocketsim", r.source, "difference", "%"
            ),
            _ => println!("{:>10}  {:>14}   t = {t} s", "", "rocketsim"),
        }
        for k in 0..6 {
            match std {
                Some(p) => {
                    let d = sim[k] - p[k];
                    println!(
                        "{:>10}  {:>14.3} {:>14.3} {:>+12.3} {:>+9.4}",
                        labels[k],
                        sim[k],
                        p[k],
                        d,
                        100.0 * d / p[k]
                    );
                }
                None => println!("{:>10}  {:>14.3}", labels[k], sim[k]),
            }
        }
    }
    if let Some(note) = reference.and_then(|r| r.note.as_ref()) {
        println!("\nnote: {note}");
    }
    println!("\nevents");
    for e in &f.events {
        println!("  {:>10.4} s  {:<20} {}", e.time_s, e.name, e.cause);
    }
    if let Some(c) = f.cutoff() {
        println!("\ncut-off point at {:.4} s", c.time_s);
        println!(
            "  position  ({:.2}, {:.2}, {:.2}) m",
            c.position_m.x, c.position_m.y, c.position_m.z
        );
        println!(
            "  velocity  ({:.3}, {:.3}, {:.3}) m/s",
            c.velocity_m_s.x, c.velocity_m_s.y, c.velocity_m_s.z
        );
        println!("  mass      {:.2} kg, altitude {:.1} m", c.mass_kg, c.alt_m);
        if let Some(p) =
            reference.and_then(|r| r.points.iter().find(|p| (p.time_s - c.time_s).abs() < 1e-6))
        {
            let dp = c.position_m - p.position_m;
            let dv = c.velocity_m_s - p.velocity_m_s;
            println!(
                "  minus the reference's cut-off row: ({:+.2}, {:+.2}, {:+.2}) m, ({:+.3}, {:+.3}, {:+.3}) m/s",
                dp.x, dp.y, dp.z, dv.x, dv.y, dv.z
            );
        }
    }
    if !f.gimbals.is_empty() {
        print_gnc(f);
    }
    print_summary(f);
    if !f.impacts.is_empty() {
        println!("\nimpacts");
        for i in &f.impacts {
            println!(
                "  {:>10.2} s  {:<12} {:>10.5}° N {:>11.5}° E  {:.1} m/s",
                i.time_s, i.body, i.lat_deg, i.lon_deg, i.speed_m_s
            );
        }
    }
    for (name, value) in &f.diagnostics {
        println!("{name} = {value:.3e}");
    }
    if !f.bus_stats.is_empty() {
        println!(
            "\nbuses (load: share of each minor frame on the wire; the controller: on either bus)"
        );
        for b in &f.bus_stats {
            if b.transfers == 0 {
                continue;
            }
            println!(
                "  {:<10} {:>7} transfers  {:>5} errors  {:>5} retries  load mean {:5.1} %  peak {:5.1} %",
                b.bus,
                b.transfers,
                b.errors,
                b.retries,
                100.0 * b.mean_load,
                100.0 * b.peak_load
            );
        }
    }
    if let Outcome::Stopped(m) = &f.outcome {
        println!("\nstopped: {m}");
    }
}

/// The flight's summary: apogee (or the highest point of a vehicle still climbing), the
/// largest dynamic pressure, Mach number and axial load, and how it ended.
fn print_summary(f: &Flight) {
    let sm = f.summary();
    let at = |e: &rocketsim_core::record::Extreme, unit: &str, digits: usize| {
        if e.value.is_finite() {
            format!("{:.digits$}{unit} at {:.2} s", e.value, e.time_s)
        } else {
            "—".to_string()
        }
    };
    println!(
        "
summary (the vehicle proper)"
    );
    match &sm.apogee_m {
        Some(a) => println!("  apogee            {}", at(a, " m", 1)),
        None => println!(
            "  highest point     {} (still climbing at the end)",
            at(&sm.max_altitude_m, " m", 1)
        ),
    }
    println!(
        "  max q             {}",
        at(&sm.max_dynamic_pressure_pa, " Pa", 0)
    );
    println!("  max Mach          {}", at(&sm.max_mach, "", 3));
    println!("  max axial load    {}", at(&sm.max_axial_load_g, " g0", 3));
    if let Some(r) = &sm.rail_exit_speed_m_s {
        println!("  off the rail      {}", at(r, " m/s", 2));
    }
    println!(
        "  outcome           {}{}",
        match &sm.outcome {
            Outcome::Completed => "completed".to_string(),
            Outcome::Stopped(m) => format!("stopped: {m}"),
        },
        sm.stopped_by.as_ref().map_or(String::new(), |e| format!(
            " (by {e}, at {:.4} s)",
            sm.end_time_s
        ))
    );
}

/// What the flight computer did: the largest attitude errors in flight, the navigation error
/// at the end, the largest gimbal angle.
fn print_gnc(f: &Flight) {
    let end = f.cutoff().map_or(f64::INFINITY, |c| c.time_s);
    println!("\nflight computer (navigated minus program attitude, lift-off to cut-off)");
    for (k, name) in ["pitch", "yaw", "roll"].iter().enumerate() {
        let worst = f
            .body_samples(0)
            .filter(|s| s.time_s > 0.0 && s.time_s <= end)
            .map(|s| (s.gnc.attitude_error_rad[k].abs().to_degrees(), s.time_s))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        println!("  max |{name} error|  {:.3}° at {:.2} s", worst.0, worst.1);
    }
    if let Some(last) = f.body_samples(0).filter(|s| s.time_s <= end).last() {
        let n = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        println!(
            "  navigation error at {:.2} s: {:.3} m, {:.4} m/s",
            last.time_s,
            n(last.gnc.nav_error_m),
            n(last.gnc.nav_error_m_s)
        );
    }
    let (mut worst, mut at, mut who) = (0.0f64, 0.0, String::new());
    for g in &f.gimbals {
        for (i, a) in g.actual_rad.iter().enumerate() {
            let d = a[0].abs().max(a[1].abs()).to_degrees();
            if d > worst {
                (worst, at, who) = (d, g.time_s, f.engines[i].clone());
            }
        }
    }
    println!("  largest swing angle {worst:.3}° ({who} at {at:.2} s)");
}

fn validate(path: &std::path::Path, overrides: &[Override]) -> Result<ExitCode, Error> {
    match Vehicle::from_source(&Source::file(path), overrides) {
        Ok(v) => {
            println!("{}", v.summary());
            let margins = v.static_margins();
            if !margins.is_empty() {
                let list: Vec<String> = margins
                    .iter()
                    .map(|(m, x)| format!("{x:+.2} m at Mach {m}"))
                    .collect();
                println!(
                    "static margin at lift-off (centre of pressure behind the centre of mass: +) {}",
                    list.join(", ")
                );
            }
            for w in v.warnings() {
                println!("warning: {w}");
            }
            println!("ok");
            Ok(ExitCode::SUCCESS)
        }
        Err(errors) => {
            for e in &errors.0 {
                eprintln!("error: {e}");
            }
            eprintln!(
                "{} error{} in {}",
                errors.0.len(),
                if errors.0.len() == 1 { "" } else { "s" },
                path.display()
            );
            Ok(ExitCode::from(1))
        }
    }
}

fn env(lat: f64, lon: f64, alt: f64, as_json: bool) -> Result<ExitCode, Error> {
    let bad = |k: &str, m: String| -> Error {
        rocketsim_core::InputError::new("<option>", m)
            .with_key(k)
            .into()
    };
    if !(-90.0..=90.0).contains(&lat) {
        return Err(bad(
            "--lat",
            format!("latitude must be within [-90, 90] degrees (got {lat})"),
        ));
    }
    if !lon.is_finite() {
        return Err(bad(
            "--lon",
            format!("longitude must be a finite number of degrees (got {lon})"),
        ));
    }
    if !(alt.is_finite() && alt >= -5000.0) {
        return Err(bad(
            "--alt",
            format!(
                "altitude must be a finite height above the ellipsoid, at least −5000 m where US76 begins (got {alt})"
            ),
        ));
    }
    let air = Atmosphere::Us76.at(alt);
    let g = gravity_ned(
        &GravityModel::wgs84_j2(),
        &Geodetic::from_deg(lat, lon, alt),
    );
    if as_json {
        let v = json!({
            "temperature_k": air.temperature_k,
            "pressure_pa": air.pressure_pa,
            "density_kg_m3": air.density_kg_m3,
            "speed_of_sound_m_s": air.speed_of_sound_m_s,
            "gravity_ned_m_s2": [g.x, g.y, g.z],
            "gravity_m_s2": g.norm(),
        });
        println!("{v}");
    } else {
        println!(
            "at {lat}° N, {lon}° E, {alt} m (US Standard Atmosphere 1976, WGS84 J2 gravitation)"
        );
        println!("  temperature      {:.3} K", air.temperature_k);
        println!("  pressure         {:.6e} Pa", air.pressure_pa);
        println!("  density          {:.6e} kg/m³", air.density_kg_m3);
        println!("  speed of sound   {:.3} m/s", air.speed_of_sound_m_s);
        println!(
            "  gravity (NED)    ({:.6}, {:.6}, {:.6}) m/s²",
            g.x, g.y, g.z
        );
        println!("  gravity          {:.6} m/s²", g.norm());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vehicle the build wrote (its build script runs on the build machine, unoptimised)
    /// is the one the library builds here, to the bit.
    #[test]
    fn the_embedded_snapshot_is_the_paper_vehicle_built_anew() {
        let read = Vehicle::from_snapshot(PAPER_SNAPSHOT).expect("the build's snapshot is read");
        let built = Vehicle::paper().unwrap();
        assert!(read.to_snapshot() == built.to_snapshot());
        assert!(PAPER_SNAPSHOT == built.to_snapshot().as_slice());
    }
}

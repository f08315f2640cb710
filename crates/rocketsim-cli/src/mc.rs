//! `rocketsim mc`: a Monte Carlo campaign on every core, its rows streamed to `runs.csv` in
//! run order as they finish, resumable, with a progress bar and a summary.

use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rocketsim_core::campaign::{
    Campaign, PAPER_CAMPAIGN, Row, Summary, globe, impact_ellipse, parse_dispersions, stats,
};
use rocketsim_core::{Error, Fidelity, InputError};

/// What `rocketsim mc` was asked.
pub struct McArgs {
    pub vehicle: Option<PathBuf>,
    pub campaign: Option<PathBuf>,
    pub runs: u64,
    pub jobs: Option<usize>,
    pub seed: u64,
    pub fidelity: String,
    pub out: Option<PathBuf>,
    pub resume: bool,
    pub only: Option<u64>,
    /// `--set` overrides, applied before the dispersions.
    pub set: Vec<rocketsim_core::Override>,
    /// `--flight-software`: each run's flight software over a socket.
    pub flight_software: crate::Remote,
    /// `--at T` / `--at-event NAME`: an instant whose state each row holds too.
    pub at: Option<rocketsim_core::campaign::AtPoint>,
}

fn option_err(key: &str, msg: impl Into<String>) -> Error {
    InputError::new("<option>", msg).with_key(key).into()
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// The campaign the arguments describe.
fn campaign(a: &McArgs) -> Result<Campaign, Error> {
    let fidelity = Fidelity::parse(&a.fidelity).ok_or_else(|| {
        option_err(
            "--fidelity",
            format!(
                "unknown fidelity `{}` (one of: {})",
                a.fidelity,
                Fidelity::NAMES.join(", ")
            ),
        )
    })?;
    let v = crate::load(a.vehicle.clone(), &a.set)?;
    let (name, text) = match (&a.campaign, &a.vehicle) {
        (Some(p), _) => (
            p.display().to_string(),
            rocketsim_core::model::source::read_text_file(p, &p.display().to_string())?,
        ),
        (None, None) => (
            "<embedded>/paper/campaign.toml".to_string(),
            PAPER_CAMPAIGN.to_string(),
        ),
        (None, Some(_)) => {
            return Err(option_err(
                "--campaign",
                "a vehicle file needs its campaign file (--campaign FILE with its [dispersions])",
            ));
        }
    };
    let d = parse_dispersions(&name, &text, &v)?;
    let mut c = Campaign::new(v, d, fidelity, a.seed);
    c.flight_software = a.flight_software.clone();
    if let Some(at) = &a.at {
        at.check(&c.vehicle)?;
    }
    c.at = a.at.clone();
    Ok(c)
}

/// The rows already in `runs.csv` (complete lines only; a line cut by an interruption is
/// dropped and the file truncated to the last complete row).
fn resume_from(path: &Path, header: &str) -> Result<u64, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut lines = complete.lines();
    if lines.next() != Some(header) {
        return Err(option_err(
            "--resume",
            format!(
                "{} was written by another campaign (its header differs): resume it with the same vehicle, campaign, fidelity and --at or --at-event, or choose another --out",
                path.display()
            ),
        ));
    }
    let mut n = 0u64;
    for l in lines {
        let idx: Option<u64> = l.split(',').next().and_then(|c| c.parse().ok());
        if idx != Some(n) {
            return Err(option_err(
                "--resume",
                format!("{}: row {} is not run {n}", path.display(), n + 2),
            ));
        }
        n += 1;
    }
    if complete.len() != text.len() {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| io_err(path, e))?;
        f.set_len(complete.len() as u64)
            .map_err(|e| io_err(path, e))?;
    }
    Ok(n)
}

/// Runs the campaign; returns the exit code.
pub fn mc(a: McArgs, interrupted: Arc<AtomicBool>) -> Result<std::process::ExitCode, Error> {
    let c = campaign(&a)?;
    let header = c.header().join(",");
    if let Some(k) = a.only {
        // One run alone: the same row the campaign writes for it, and with --out its whole
        // record (the files `run --out` writes) in DIR/run-K/.
        println!("{header}");
        let Some(dir) = &a.out else {
            println!("{}", c.run(k).csv_line());
            return Ok(std::process::ExitCode::SUCCESS);
        };
        let (row, flown) = c.run_flight(k);
        println!("{}", row.csv_line());
        if let Some((v, f)) = flown {
            let d = dir.join(format!("run-{k}"));
            f.write_outputs(&d, &v)?;
            eprintln!("wrote run {k}'s record in {}", d.display());
        }
        return Ok(std::process::ExitCode::SUCCESS);
    }
    let Some(dir) = a.out.clone() else {
        return Err(option_err(
            "--out",
            "a campaign needs --out DIR (runs.csv goes there)",
        ));
    };
    if a.runs == 0 {
        return Err(option_err("--runs", "must be at least 1"));
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(option_err("--jobs", "must be at least 1"));
    }
    if dir.exists() && !dir.is_dir() {
        return Err(option_err(
            "--out",
            format!("{} exists and is not a directory", dir.display()),
        ));
    }
    std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
    let path = dir.join("runs.csv");
    let start = if path.exists() {
        if !a.resume {
            return Err(option_err(
                "--out",
                format!(
                    "{} exists: --resume continues it, or choose another --out",
                    path.display()
                ),
            ));
        }
        resume_from(&path, &header)?
    } else {
        let mut f = std::fs::File::create(&path).map_err(|e| io_err(&path, e))?;
        writeln!(f, "{header}").map_err(|e| io_err(&path, e))?;
        0
    };
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(|e| io_err(&path, e))?;
    let todo = a.runs.saturating_sub(start);
    let progress = Progress::new(a.runs, start);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| option_err("--jobs", e.to_string()))?;
    let (tx, rx) = std::sync::mpsc::channel::<Row>();
    let mut written = start;
    let mut pending: BTreeMap<u64, Row> = BTreeMap::new();
    let mut write_err = None;
    std::thread::scope(|s| {
        let c = &c;
        let stop = interrupted.clone();
        s.spawn(move || {
            use rayon::prelude::*;
            pool.install(|| {
                (start..start + todo)
                    .into_par_iter()
                    .for_each_with(tx, |tx, k| {
                        if stop.load(Ordering::SeqCst) {
                            return;
                        }
                        let _ = tx.send(c.run(k));
                    })
            });
        });
        // Rows arrive in the order they finish; runs.csv takes them in run order, each line
        // flushed as soon as the runs before it are in.
        for row in rx {
            pending.insert(row.run, row);
            while let Some(r) = pending.remove(&written) {
                if write_err.is_none()
                    && let Err(e) = writeln!(file, "{}", r.csv_line()).and_then(|_| file.flush())
                {
                    write_err = Some(io_err(&path, e));
                    interrupted.store(true, Ordering::SeqCst);
                }
                written += 1;
                progress.set(written, !r.failure.is_empty());
            }
        }
    });
    progress.finish();
    if let Some(e) = write_err {
        return Err(e);
    }
    let (summary, impacts) = summarise(&c, &path)?;
    let text = format_summary(&summary);
    print!("{text}");
    rocketsim_core::record::write_atomic(&dir.join("summary.txt"), text.as_bytes())?;
    let ground = c.vehicle.initial.ground_alt_m;
    let name = format!("{} campaign", c.vehicle.name);
    rocketsim_core::record::write_atomic(
        &dir.join("impacts.kml"),
        globe::impacts_kml(&name, &impacts, ground).as_bytes(),
    )?;
    rocketsim_core::record::write_atomic(
        &dir.join("impacts.czml"),
        globe::impacts_czml(&name, &impacts, ground).as_bytes(),
    )?;
    if written < a.runs {
        eprintln!(
            "interrupted after {written} of {} runs: runs.csv holds runs 0..{written}; `--resume` continues the campaign",
            a.runs
        );
        return Ok(std::process::ExitCode::from(130));
    }
    println!(
        "\nwrote runs.csv, summary.txt, impacts.kml and impacts.czml in {}",
        dir.display()
    );
    Ok(std::process::ExitCode::SUCCESS)
}

/// The statistics of every numeric column of `runs.csv` and the impact ellipses, and each
/// kind of impact point with every run's point.
fn summarise(c: &Campaign, path: &Path) -> Result<(Summary, Vec<globe::ImpactSet>), Error> {
    // Read a line at a time: the file is the campaign's largest thing (~0.6 KB a run).
    let file = std::fs::File::open(path).map_err(|e| io_err(path, e))?;
    let header = c.header();
    let numeric = header.len() - 1;
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); numeric];
    let mut failed = 0;
    let mut runs = 0;
    for line in std::io::BufRead::lines(std::io::BufReader::new(file)).skip(1) {
        let line = line.map_err(|e| io_err(path, e))?;
        runs += 1;
        let cells: Vec<&str> = line.splitn(numeric + 1, ',').collect();
        if cells.get(numeric).is_some_and(|f| !f.is_empty()) {
            failed += 1;
        }
        for (k, col) in cols.iter_mut().enumerate() {
            col.push(
                cells
                    .get(k)
                    .and_then(|x| x.parse().ok())
                    .unwrap_or(f64::NAN),
            );
        }
    }
    let columns = header[1..numeric]
        .iter()
        .zip(&cols[1..])
        .map(|(h, x)| (h.clone(), stats(x)))
        .collect();
    let at = |name: &str| header.iter().position(|h| h == name);
    let impacts: Vec<globe::ImpactSet> = c
        .impact_points()
        .into_iter()
        .filter_map(|(name, la, lo)| {
            let (i, j) = (at(&la)?, at(&lo)?);
            let points = cols[0]
                .iter()
                .zip(cols[i].iter().zip(&cols[j]))
                .filter(|(_, (la, lo))| la.is_finite() && lo.is_finite())
                .map(|(run, (la, lo))| (*run as u64, *la, *lo))
                .collect();
            Some(globe::ImpactSet {
                name,
                points,
                ellipse: impact_ellipse(&cols[i], &cols[j]),
            })
        })
        .collect();
    let ellipses = impacts
        .iter()
        .filter_map(|s| s.ellipse.map(|e| (s.name.clone(), e)))
        .collect();
    Ok((
        Summary {
            runs,
            failed,
            columns,
            ellipses,
        },
        impacts,
    ))
}

fn format_summary(s: &Summary) -> String {
    let mut out = format!(
        "campaign: {} runs, {} stopped or failed\n\n",
        s.runs, s.failed
    );
    out.push_str(&format!(
        "{:<44} {:>6} {:>16} {:>14} {:>16} {:>16} {:>16}\n",
        "column", "n", "mean", "std", "p01", "p50", "p99"
    ));
    for (name, st) in &s.columns {
        out.push_str(&format!(
            "{:<44} {:>6} {:>16.8e} {:>14.6e} {:>16.8e} {:>16.8e} {:>16.8e}\n",
            name, st.n, st.mean, st.std, st.p01, st.p50, st.p99
        ));
    }
    if !s.ellipses.is_empty() {
        out.push_str("\n3-sigma impact dispersion ellipses\n");
        for (name, e) in &s.ellipses {
            out.push_str(&format!(
                "  {:<42} mean {:.5}° N {:.5}° E, semi-axes {:.0} m × {:.0} m, major axis at {:.1}° (n = {})\n",
                name, e.mean_lat_deg, e.mean_lon_deg, e.semi_major_m, e.semi_minor_m, e.major_bearing_deg, e.n
            ));
        }
    }
    out
}

/// A progress bar with runs/s and ETA on a terminal, plain lines otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    start: u64,
    t0: Instant,
    failed: std::cell::Cell<u64>,
    last_line: std::cell::Cell<u64>,
}

impl Progress {
    fn new(total: u64, start: u64) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}  {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_position(start);
            b
        });
        Progress {
            bar,
            total,
            start,
            t0: Instant::now(),
            failed: std::cell::Cell::new(0),
            last_line: std::cell::Cell::new(start),
        }
    }

    fn set(&self, done: u64, failed: bool) {
        if failed {
            self.failed.set(self.failed.get() + 1);
        }
        match &self.bar {
            Some(b) => {
                b.set_position(done);
                if self.failed.get() > 0 {
                    b.set_message(format!("{} failed", self.failed.get()));
                }
            }
            None => {
                // A line every tenth of the campaign (and at the end).
                let step = (self.total / 10).max(1);
                if done - self.last_line.get() >= step || done == self.total {
                    self.last_line.set(done);
                    let dt = self.t0.elapsed().as_secs_f64();
                    let rate = (done - self.start) as f64 / dt.max(1e-9);
                    let eta = (self.total - done) as f64 / rate.max(1e-9);
                    eprintln!(
                        "mc: {done}/{} runs, {rate:.1} runs/s, ETA {eta:.0} s, {} failed",
                        self.total,
                        self.failed.get()
                    );
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}

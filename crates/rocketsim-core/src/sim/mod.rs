//! The fixed-step scheduler: an exact integer clock, sub-steps split at timed events and at
//! the crossing times of state-dependent events (located inside the step), event actions
//! applied where they happen, and the recorder fed at its interval and at every event.

mod avionics;
mod events;
mod flight_software;
mod options;

use flight_software::FlightWare;

pub use crate::model::run::{Fidelity, IMPACT_EVENT, MAX_STEPS, RAIL_EXIT_EVENT, step_count};
pub use options::RunOptions;

use crate::dynamics::{Dynamics, Multibody, PointMass, RigidBody};
use crate::error::{Error, InputError};
use crate::forces::Config;
use crate::fsw::{BuiltinFlightSoftware, FlightSoftware, Interface};
use crate::model::Vehicle;
use crate::model::network::{FaultDecl, check_fault};
use crate::na::Vector3;
use crate::network::Network;
use crate::record::{EventRecord, Flight, GimbalSample, GncSample, Outcome, Sample};

use events::EventEngine;

const NS: f64 = 1e9;

fn to_ns(name: &str, t: f64) -> Result<i64, InputError> {
    let ns = (t * NS).round();
    if !t.is_finite() || (t * NS - ns).abs() > 1e-3 || ns.abs() > 9e18 {
        return Err(InputError::new(
            "<option>",
            format!("{t} s is not a whole number of nanoseconds"),
        )
        .with_key(name));
    }
    Ok(ns as i64)
}

/// A run in progress, stepped by the caller or run to its end.
pub struct Simulation {
    vehicle: Vehicle,
    dynamics: Box<dyn Dynamics>,
    /// The flight software of the vehicle's flight computer (a granularity with attitude
    /// dynamics and a declared `[computer]`), with the avionics it flies on the plant side.
    fsw: Option<FlightWare>,
    /// Physics steps per computer cycle.
    cycle_ticks: i64,
    cfg: Config,
    events: EventEngine,
    flight: Flight,
    start_ns: i64,
    dt_ns: i64,
    tick: i64,
    /// What the run's options leave without effect (said before it flies).
    warnings: Vec<String>,
    /// Samples below this index are never replaced: the rows of the state just before an
    /// event, taken at the instant the state after it is recorded too.
    protected: usize,
    /// The instant whose state before its events is recorded.
    before_at: Option<f64>,
    end_s: f64,
    record_every: i64,
    stops: Vec<f64>,
    finished: bool,
    /// An `end` event fired while separated bodies were still flying: the run goes on until
    /// they have landed (multibody).
    ending: bool,
    /// The buses every avionics signal crosses.
    network: Network,
    /// The run ended inside a step (`until` off the step grid), the state at this time, s.
    ended_off_grid: Option<f64>,
    /// An envelope guard tripped on the last recorded sample.
    guard_tripped: Option<(&'static str, String)>,
    /// Where the vehicle proper reached the ground (the granularity records the spent bodies').
    proper_impact: Option<crate::record::Impact>,
    /// The flight software's navigated minus the true state at its last cycle (see
    /// [`Simulation::nav_offset`]).
    nav_offset: Option<[Vector3<f64>; 2]>,
    /// The event conditions at a step's start and end, kept so that a step allocates nothing.
    conditions: [Vec<(usize, f64)>; 2],
    /// The time at which `conditions[1]` holds every unfired condition's value for the present
    /// state, configuration and flight-software outputs (the end of the last step, which the
    /// next one starts from); None once anything they read may have changed since.
    conditions_at: Option<f64>,
    /// Whether the recorded samples are placed on the ground track ([`RunOptions::ground_track`]).
    ground_track: bool,
}

impl Simulation {
    /// Prepares a run of `vehicle` (fires the events due at the start time), its flight
    /// computer (at a granularity with attitude dynamics, where `[computer]` is declared)
    /// flown by the built-in flight software.
    pub fn new(vehicle: &Vehicle, opts: &RunOptions) -> Result<Simulation, Error> {
        Self::build(vehicle, opts, None)
    }

    /// Prepares a run of `vehicle` whose flight computer runs `software` instead of the
    /// built-in flight software. An error at the point mass (no attitude dynamics to fly) or
    /// for a vehicle without `[computer]`.
    pub fn with_flight_software(
        vehicle: &Vehicle,
        opts: &RunOptions,
        software: Box<dyn FlightSoftware>,
    ) -> Result<Simulation, Error> {
        Self::build(vehicle, opts, Some(software))
    }

    fn build(
        vehicle: &Vehicle,
        opts: &RunOptions,
        software: Option<Box<dyn FlightSoftware>>,
    ) -> Result<Simulation, Error> {
        if !opts.fidelity.is_available() {
            let ok: Vec<&str> = Fidelity::NAMES
                .iter()
                .copied()
                .filter(|n| Fidelity::parse(n).is_some_and(|f| f.is_available()))
                .collect();
            return Err(InputError::new(
                "<option>",
                format!(
                    "the `{}` granularity is not built yet; available: {}",
                    opts.fidelity.name(),
                    ok.join(", ")
                ),
            )
            .with_key("fidelity")
            .into());
        }
        let mut v = vehicle.clone();
        let dt = opts.dt_s.unwrap_or(v.sim.dt_s);
        // The run's step is the vehicle's for everything that flies it (the multibody world
        // takes its integration step and its sliver threshold from it: left at the declared
        // 10 ms under `--dt 0.002`, every step counted as a sliver and the joints were never
        // solved, measured).
        v.sim.dt_s = dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(InputError::new(
                "<option>",
                format!("dt must be a positive number of seconds (got {dt})"),
            )
            .with_key("dt")
            .into());
        }
        let dt_ns = to_ns("dt", dt)?;
        if dt_ns <= 0 {
            return Err(InputError::new(
                "<option>",
                format!("dt must be at least 1 ns (got {dt})"),
            )
            .with_key("dt")
            .into());
        }
        let rec_ns = to_ns("record_interval_s", v.sim.record_interval_s)?;
        if rec_ns % dt_ns != 0 {
            return Err(InputError::new(
                "<option>",
                format!(
                    "dt = {dt} s does not divide the record interval {} s",
                    v.sim.record_interval_s
                ),
            )
            .with_key("dt")
            .into());
        }
        let end_s = match opts.until_s {
            Some(u) if !(u.is_finite()) => {
                return Err(InputError::new(
                    "<option>",
                    format!("until must be a finite time (got {u})"),
                )
                .with_key("until")
                .into());
            }
            Some(u) if u <= v.sim.start_s => {
                return Err(InputError::new(
                    "<option>",
                    format!("until = {u} s is not after the start, {} s", v.sim.start_s),
                )
                .with_key("until")
                .into());
            }
            Some(u) => u.min(v.sim.end_s),
            None => v.sim.end_s,
        };
        let steps = step_count(v.sim.start_s, end_s, dt);
        if steps > MAX_STEPS && !opts.allow_long_run {
            return Err(InputError::new(
                "<option>",
                format!(
                    "{steps} physics steps (dt = {dt} s from {} s to {end_s} s): more than the {MAX_STEPS} a run takes unless asked (--allow-long-run; allow_long_run=True in Python)",
                    v.sim.start_s
                ),
            )
            .with_key("dt")
            .into());
        }
        if let Some(t) = opts.sample_at_s.iter().find(|t| !t.is_finite()) {
            return Err(
                InputError::new("<option>", format!("sample time {t} is not finite"))
                    .with_key("at")
                    .into(),
            );
        }
        let start_ns = to_ns("start_s", v.sim.start_s)?;
        let mut stops: Vec<f64> = opts
            .sample_at_s
            .iter()
            .chain(v.sim.characterized_s.iter())
            .copied()
            .chain([end_s])
            .collect();
        stops.sort_by(f64::total_cmp);
        stops.dedup();
        let cfg = Config::initial(&v);
        let events = EventEngine::new(&v)?;
        let dynamics: Box<dyn Dynamics> = match opts.fidelity {
            Fidelity::RigidBody => Box::new(RigidBody::new(&v, &cfg, v.sim.start_s)),
            Fidelity::Multibody => Box::new(Multibody::new(&v, &cfg, v.sim.start_s)),
            _ => Box::new(PointMass::new(&v, v.sim.start_s)),
        };
        let truth = dynamics.sensed(&v, &cfg, v.sim.start_s);
        let software = match (software, &truth) {
            (Some(s), Some(_)) => {
                if v.computer.is_none() {
                    return Err(InputError::new(
                        v.source.vehicle_name(),
                        "a flight software needs the vehicle's flight computer: declare `[computer]` (its cycle_s) and its IMUs",
                    )
                    .with_key("computer")
                    .into());
                }
                Some(s)
            }
            (Some(_), None) => {
                return Err(InputError::new(
                    "<option>",
                    format!(
                        "a flight software flies a granularity with attitude dynamics (rigid-body or multibody), not the {}",
                        opts.fidelity.name()
                    ),
                )
                .with_key("fidelity")
                .into());
            }
            (None, Some(_)) => None,
            (None, None) => None,
        };
        let computer = match truth {
            Some(truth) if v.computer.is_some() => {
                let interface = Interface::of(&v);
                let gaps = v.programme_gaps();
                if software.is_none() && !gaps.is_empty() {
                    // A programme the built-in cannot fly would be silently ignored (the body
                    // flies free, its attitude errors read 0): refused, saying what it needs.
                    return Err(InputError::new(
                        v.source.vehicle_name(),
                        format!(
                            "a {} run flies the attitude programme of [computer.guidance] through the built-in flight software, which lacks {}: declare them, fly its own flight software, or fly the point mass (its attitude is the programme); without [computer] the body flies free (unguided)",
                            opts.fidelity.name(),
                            gaps.join(", ")
                        ),
                    )
                    .with_key("computer")
                    .into());
                }
                let software: Box<dyn FlightSoftware> = match software {
                    Some(s) => s,
                    None => Box::new(
                        BuiltinFlightSoftware::new(&v, &interface)
                            .expect("a vehicle with a computer has its built-in flight software"),
                    ),
                };
                Some(FlightWare::start(
                    &v, opts.seed, interface, software, &truth,
                )?)
            }
            _ => None,
        };
        let cycle_ns = to_ns(
            "computer.cycle_s",
            v.computer.as_ref().map_or(dt, |c| c.cycle_s),
        )?;
        if computer.is_some() && cycle_ns % dt_ns != 0 {
            return Err(InputError::new(
                "<option>",
                format!(
                    "dt = {dt} s does not divide the computer cycle {} s",
                    cycle_ns as f64 / NS
                ),
            )
            .with_key("dt")
            .into());
        }
        let cycle_ticks = (cycle_ns / dt_ns).max(1);
        for f in &opts.faults {
            if let Err(e) = check_fault(v.network.as_ref(), f) {
                return Err(InputError::new("<option>", e).with_key("fault").into());
            }
        }
        let faults: Vec<FaultDecl> = v.faults.iter().chain(&opts.faults).cloned().collect();
        let mut warnings = Vec::new();
        if !faults.is_empty() && computer.is_none() {
            warnings.push(format!(
                "{} fault{} given, but a {} run has no flight computer for them to act on: they change nothing (a rigid-body or multibody run of a vehicle with [computer] flies them)",
                faults.len(),
                if faults.len() == 1 { "" } else { "s" },
                opts.fidelity.name()
            ));
        }
        warnings.extend(v.run_no_op_warnings(opts.fidelity));
        let mut network = Network::new(v.network.as_ref(), &faults, v.imus.len(), v.engines.len());
        network.set_recording(opts.record_bus);
        let flight = Flight {
            vehicle: v.name.clone(),
            fidelity: opts.fidelity,
            dt_s: dt,
            seed: opts.seed,
            bodies: cfg.body_names.clone(),
            samples: Vec::new(),
            events: Vec::new(),
            impacts: Vec::new(),
            outcome: Outcome::Completed,
            stopped_by: None,
            engines: v.engines.iter().map(|e| e.name.clone()).collect(),
            gimbals: Vec::new(),
            diagnostics: Vec::new(),
            joints: v.joints.iter().map(|j| j.name.clone()).collect(),
            loads: Vec::new(),
            load_owners: Vec::new(),
            bus: Vec::new(),
            bus_stats: Vec::new(),
        };
        let mut sim = Simulation {
            record_every: rec_ns / dt_ns,
            vehicle: v,
            dynamics,
            cfg,
            fsw: computer,
            cycle_ticks,
            events,
            flight,
            start_ns,
            dt_ns,
            tick: 0,
            warnings,
            protected: 0,
            before_at: None,
            end_s,
            stops,
            finished: false,
            ending: false,
            network,
            ended_off_grid: None,
            guard_tripped: None,
            proper_impact: None,
            conditions: Default::default(),
            conditions_at: None,
            nav_offset: None,
            ground_track: opts.ground_track,
        };
        // Where the flight software starts, from the ground's alignment.
        if let Some(fw) = &sim.fsw
            && let Some(s) = sim
                .dynamics
                .sensed(&sim.vehicle, &sim.cfg, sim.vehicle.sim.start_s)
        {
            sim.nav_offset = fw.telemetry.navigation.map(|n| {
                let (r_true, v_true) = s.point(&sim.vehicle.imu_mount_m(n.imu));
                [n.r_m - r_true, n.v_m_s - v_true]
            });
        }
        sim.events.set_nav_offset(sim.nav_offset());
        sim.events.set_telemetry(sim.telemetry());
        let t0 = sim.time();
        sim.fire_due(t0);
        sim.record(t0);
        Ok(sim)
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.ended_off_grid
            .unwrap_or(((self.start_ns + self.tick * self.dt_ns) as f64) / NS)
    }

    fn tick_time(&self, tick: i64) -> f64 {
        ((self.start_ns + tick * self.dt_ns) as f64) / NS
    }

    /// Whether the run has ended.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The vehicle being flown.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The structure and commands of the moment.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Replaces the attitude command (pitch, yaw, roll in rad) until cleared with `None`: the
    /// point mass takes it as its attitude, a flight software steers to it from its next cycle
    /// (an error if it takes no such command).
    pub fn set_attitude_override(&mut self, attitude: Option<[f64; 3]>) -> Result<(), String> {
        let t = self.time();
        let free = self.dynamics.sensed(&self.vehicle, &self.cfg, t).is_some();
        match self.fsw.as_mut() {
            Some(fw) => fw.software.command_attitude(attitude)?,
            // A body with attitude dynamics and no flight computer flies free: nothing would
            // steer it to the command.
            None if attitude.is_some() && free => {
                return Err(format!(
                    "no flight computer steers this {} run (the vehicle declares no [computer]): an attitude command would do nothing; declare [computer] with its guidance, control, allocation and an IMU, or fly the point mass, whose attitude it sets",
                    self.flight.fidelity.name()
                ));
            }
            None => {}
        }
        self.cfg.attitude_override = attitude;
        self.reconfigured();
        Ok(())
    }

    /// Adds a horizontal wind (north, east, m/s: where the air goes) to the declared wind at
    /// every altitude, from now on, until set again (0, 0 removes it). An error if a component
    /// is not finite.
    pub fn set_added_wind(&mut self, north_m_s: f64, east_m_s: f64) -> Result<(), String> {
        if !(north_m_s.is_finite() && east_m_s.is_finite()) {
            return Err(format!(
                "the added wind must be finite (got north {north_m_s} m/s, east {east_m_s} m/s)"
            ));
        }
        self.vehicle.environment.set_added_wind(north_m_s, east_m_s);
        // The kept force sum is the next step's first RK stage: it must see the new air.
        self.reconfigured();
        Ok(())
    }

    /// When the run ends at the latest (its end time, or `until`), s.
    pub fn end_time(&self) -> f64 {
        self.end_s
    }

    /// The step grid in nanoseconds: (its origin, the vehicle's start; the physics step).
    /// Every step ends at `start + k·step`, and [`Simulation::time`] is such a time in seconds.
    pub fn step_grid_ns(&self) -> (i64, i64) {
        (self.start_ns, self.dt_ns)
    }

    /// Replaces the flight computer's swing-angle command (δy, δz, rad) of the engine named
    /// `engine` until cleared with `None`. An error if the engine is unknown or this run has
    /// no flight computer (the point mass, or a vehicle without `[computer]`).
    pub fn set_gimbal_override(
        &mut self,
        engine: &str,
        command: Option<[f64; 2]>,
    ) -> Result<(), String> {
        let names: Vec<&str> = self
            .vehicle
            .engines
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        let Some(e) = names.iter().position(|n| *n == engine) else {
            return Err(format!(
                "no engine `{engine}`: the vehicle's engines are {}",
                names.join(", ")
            ));
        };
        if command.is_some_and(|c| !c.iter().all(|x| x.is_finite())) {
            return Err(format!("the swing angles of `{engine}` must be finite"));
        }
        match self.fsw.as_mut() {
            Some(fw) => {
                fw.gimbal_override[e] = command;
                Ok(())
            }
            None => Err(
                "this run has no flight computer (point mass, or no `[computer]`): its engines do not swing"
                    .into(),
            ),
        }
    }

    /// The latest sample of each body.
    pub fn current_samples(&self) -> Vec<Sample> {
        let mut out = Vec::new();
        self.dynamics
            .samples(&self.vehicle, &self.cfg, self.time(), &mut out);
        if let Some(s) = out.first_mut() {
            s.gnc = self.gnc_sample();
        }
        for s in &mut out {
            s.place_on_ground_track(&self.vehicle.environment);
        }
        out
    }

    /// Whether a flight computer flies this run (rigid body or multibody with `[computer]`).
    pub fn has_computer(&self) -> bool {
        self.fsw.is_some()
    }

    /// Every bus transfer so far.
    pub fn bus_records(&self) -> &[crate::model::network::BusRecord] {
        self.network.records()
    }

    /// Propellant left per tank, kg.
    pub fn propellant(&self) -> &[f64] {
        self.dynamics.propellant()
    }

    /// The record so far.
    pub fn flight(&self) -> &Flight {
        &self.flight
    }

    /// Ends the run and returns its record.
    pub fn finish(mut self) -> Flight {
        if !self.finished {
            // Stopped from outside before its end: what is kept to the end goes in now.
            self.close();
        }
        self.flight
    }

    /// Runs to the end.
    pub fn run(mut self) -> Flight {
        while self.step_span() {}
        self.flight
    }

    /// Runs until time `t` (or the end of the run): the state is then at the last instant of
    /// the step grid at or before `t`.
    pub fn run_until(&mut self, t: f64) {
        while self.step_span_until(t) {}
    }

    /// What the run's options leave without effect (faults where no computer flies), for the
    /// caller to tell the user before flying.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// When the next step ends on the grid (the end time may cut it shorter), s.
    pub fn next_step_time(&self) -> f64 {
        self.tick_time(self.tick + 1)
    }

    /// Advances one step of the grid, dt (splitting it at events); returns false once the run
    /// has ended.
    pub fn step(&mut self) -> bool {
        self.step_ticks(1)
    }

    /// Advances to the next instant of the grid where something is due: a record, a computer
    /// cycle, a characterized time, the end. Where a computer flies, or the granularity steps
    /// at the grid (rigid body, multibody), that is one step of the grid; the point mass,
    /// which controls its own error, spans up to a record interval in one go (its events
    /// still split it, and are located inside it as at every step; its sub-steps may run
    /// past the span's end, which is read from their continuous extension). Returns false
    /// once the run has ended.
    pub fn step_span(&mut self) -> bool {
        self.step_ticks(self.span_ticks(i64::MAX))
    }

    /// As [`Simulation::step_span`], but ending no later than the last instant of the grid at
    /// or before `t`; returns false (and does nothing) once that instant is reached or the
    /// run has ended.
    pub fn step_span_until(&mut self, t: f64) -> bool {
        if self.finished || self.next_step_time() > t + 1e-12 {
            return false;
        }
        if t >= self.end_s {
            // To the end (an infinite `t` too): the span stops there by itself.
            return self.step_span();
        }
        let mut limit = self.tick + 1;
        // The ticks to `t` counted, then moved to the last whose time (as `tick_time` rounds
        // it) is not after `t`: the same instant the tick-by-tick loop stopped at.
        let ahead = ((t - self.tick_time(self.tick)) * NS / self.dt_ns as f64).floor();
        if ahead.is_finite() && ahead > 1.0 {
            limit = self.tick + (ahead.min(1e15) as i64);
        }
        while self.tick_time(limit + 1) <= t + 1e-12 {
            limit += 1;
        }
        while limit > self.tick + 1 && self.tick_time(limit) > t + 1e-12 {
            limit -= 1;
        }
        self.step_ticks(self.span_ticks(limit))
    }

    /// The ticks of the next span that ends no later than tick `limit`.
    fn span_ticks(&self, limit: i64) -> i64 {
        if self.fsw.is_some() || !self.dynamics.controls_its_error() {
            return 1;
        }
        let to_record = self.record_every - self.tick.rem_euclid(self.record_every);
        // The end's tick (the first at or after it): a span never passes over the end.
        let end_ticks = ((self.end_s - self.tick_time(self.tick)) * NS / self.dt_ns as f64)
            .ceil()
            .clamp(1.0, 1e15) as i64;
        to_record
            .min(limit.saturating_sub(self.tick))
            .min(end_ticks)
            .max(1)
    }

    /// Advances `k` ticks of the grid in one step of the dynamics (splitting it at events).
    fn step_ticks(&mut self, k: i64) -> bool {
        if self.finished {
            return false;
        }
        let t0 = self.time();
        let t1 = self.tick_time(self.tick + k).min(self.end_s.max(t0));
        if let Err(msg) = self.advance(t0, t1) {
            let t = self.time();
            self.flight.events.push(EventRecord {
                time_s: t,
                name: "error".into(),
                cause: msg.clone(),
                cuts_off: false,
            });
            self.flight.outcome = Outcome::Stopped(msg);
            self.flight.stopped_by = Some("error".into());
            self.finished = true;
            self.close();
            return false;
        }
        if t1 < self.tick_time(self.tick + k) {
            // The run ends inside this step (`until` off the step grid): the state is at t1.
            if !self.finished {
                self.record(t1);
                self.ended_off_grid = Some(t1);
            }
            self.finished = true;
            self.close();
            return false;
        }
        self.tick += k;
        let t = self.time();
        if self.tick % self.cycle_ticks == 0 {
            self.computer_cycle(t);
        }
        if !self.finished
            && let Some((name, msg)) = self.guards(t)
        {
            self.stop(t, name, msg);
        }
        if !self.finished && (self.tick % self.record_every == 0 || self.stops.contains(&t)) {
            self.record(t);
        }
        if !self.finished
            && let Some((name, msg)) = self.guard_tripped.take()
        {
            self.stop(t, name, msg);
        }
        for (tn, name, cause) in self.dynamics.take_notices() {
            self.flight.events.push(EventRecord {
                time_s: tn,
                name,
                cause,
                cuts_off: false,
            });
        }
        let known = self.dynamics.impacts().len() + usize::from(self.proper_impact.is_some());
        if self.flight.impacts.len() != known {
            self.sync_impacts();
        }
        if self.ending && !self.finished && !self.dynamics.spent_bodies_flying(&self.cfg) {
            self.record(t);
            self.finished = true;
        }
        if t >= self.end_s && !self.finished {
            self.record(t);
            self.finished = true;
        }
        if self.finished {
            self.close();
        }
        !self.finished
    }

    /// The guards checked at the end of every step or span, at `t`: a tank below empty (a
    /// segment below its dry mass) and the vehicle proper below the ground. (The envelope's limits are checked on
    /// the recorded samples, [`Simulation::envelope`]; a non-finite state is refused by each
    /// granularity's step.)
    fn guards(&self, t: f64) -> Option<(&'static str, String)> {
        let v = &self.vehicle;
        for (i, p) in self.dynamics.propellant().iter().enumerate() {
            if !(*p >= -1e-6) {
                let seg = v.tanks[i].segment;
                let body = self
                    .cfg
                    .bodies
                    .iter()
                    .position(|b| b.contains(&seg))
                    .map_or("?", |b| self.cfg.body_names[b].as_str());
                return Some((
                    "guard_mass",
                    format!(
                        "body `{body}` at t = {t:.3} s: tank `{}` holds {p:.3} kg, below empty (segment `{}` below its dry mass)",
                        v.tanks[i].name, v.segments[seg].name
                    ),
                ));
            }
        }
        if self.cfg.held_down || self.proper_impact.is_some() {
            return None;
        }
        // A descent through the ground is the `impact` event, located inside its step; this
        // catches a vehicle that was never above it (it starts below, or sinks off the pad).
        // A metre of slack, because the reference point may start on the ground.
        let ground = v.initial.ground_alt_m;
        let (r, _) = self.dynamics.position_velocity();
        // Well above the ellipsoid the bound settles it without the foot point (this runs
        // every step).
        if v.environment.altitude_lower_bound(&r, t) >= ground - 1.0 {
            return None;
        }
        let alt = v.environment.altitude(&r, t);
        if alt < ground - 1.0 {
            return Some((
                "guard_ground",
                format!(
                    "body `vehicle` at t = {t:.3} s: altitude {alt:.2} m, below the ground ({ground:.1} m)"
                ),
            ));
        }
        None
    }

    /// The envelope guards on a recorded sample of the vehicle proper (so they cost nothing
    /// between samples: they are checked at the record interval and at every event).
    fn envelope(&self, s: &Sample) -> Option<(&'static str, String)> {
        let v = &self.vehicle;
        if self.cfg.held_down {
            return None;
        }
        let t = s.time_s;
        if let Some((limit, above_q)) = v.sim.max_alpha {
            let total = s.alpha_rad.hypot(s.beta_rad);
            if s.dynamic_pressure_pa > above_q && total > limit {
                return Some((
                    "guard_alpha",
                    format!(
                        "body `vehicle` at t = {t:.3} s: angle of attack {:.2}° beyond the limit {:.2}° (dynamic pressure {:.0} Pa)",
                        total.to_degrees(),
                        limit.to_degrees(),
                        s.dynamic_pressure_pa
                    ),
                ));
            }
        }
        if let Some(limit) = v.sim.max_rate_rad_s {
            let w = s.body_rates_rad_s.norm();
            if w > limit {
                return Some((
                    "guard_rate",
                    format!(
                        "body `vehicle` at t = {t:.3} s: body rate {:.2}°/s beyond the limit {:.2}°/s",
                        w.to_degrees(),
                        limit.to_degrees()
                    ),
                ));
            }
        }
        None
    }

    /// The run has ended: what is kept to the end goes into the record.
    fn close(&mut self) {
        self.sync_impacts();
        self.flight.diagnostics = self.dynamics.diagnostics();
        self.flight.bus = self.network.records().to_vec();
        self.flight.bus_stats = if self.network.is_ideal() {
            Vec::new()
        } else {
            self.network.stats()
        };
    }

    /// The impacts so far, in time order: the spent bodies' and the vehicle proper's.
    fn sync_impacts(&mut self) {
        let mut all = self.dynamics.impacts().to_vec();
        all.extend(self.proper_impact.clone());
        all.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        self.flight.impacts = all;
    }

    /// Stops the run at `t` with `msg` as the cause (an error event).
    fn stop(&mut self, t: f64, name: &str, msg: String) {
        self.flight.events.push(EventRecord {
            time_s: t,
            name: name.into(),
            cause: msg.clone(),
            cuts_off: false,
        });
        self.flight.outcome = Outcome::Stopped(msg);
        self.flight.stopped_by = Some(name.into());
        self.record(t);
        self.finished = true;
    }

    /// The network's notices become events.
    fn network_notices(&mut self) {
        for n in self.network.take_notices() {
            self.flight.events.push(EventRecord {
                time_s: n.time_s,
                name: n.name,
                cause: n.cause,
                cuts_off: false,
            });
        }
    }

    fn advance(&mut self, t0: f64, t1: f64) -> Result<(), String> {
        let [mut g0, mut g1] = std::mem::take(&mut self.conditions);
        let flown = self.advance_with(t0, t1, &mut g0, &mut g1);
        self.conditions = [g0, g1];
        flown
    }

    /// [`Simulation::advance`] with the buffers of the conditions at each step's two ends.
    fn advance_with(
        &mut self,
        t0: f64,
        t1: f64,
        g0: &mut Vec<(usize, f64)>,
        g1: &mut Vec<(usize, f64)>,
    ) -> Result<(), String> {
        let mut tc = t0;
        while tc < t1 && !self.finished {
            let next_timed = self.events.next_timed_after(tc).filter(|t| *t <= t1);
            let next_stop = self.stops.iter().copied().find(|s| *s > tc && *s < t1);
            let tn = [next_timed, next_stop]
                .into_iter()
                .flatten()
                .fold(t1, f64::min);
            if let Some(fw) = self.fsw.as_mut() {
                // The actuators first: the sensing at the start must see the forces of the step.
                if fw.avionics.apply(&mut self.cfg) {
                    self.dynamics.actuators_moved();
                    if self.events.reads_actuators() {
                        self.conditions_at = None;
                    }
                }
                if let Some(s0) = self.dynamics.sensed(&self.vehicle, &self.cfg, tc) {
                    fw.avionics.begin_step(s0);
                }
            }
            self.dynamics.checkpoint();
            if self.conditions_at == Some(tc) {
                // The last step's end, untouched since: its conditions are this step's start.
                std::mem::swap(g0, g1);
            } else {
                self.events
                    .conditions(&self.vehicle, &self.cfg, &*self.dynamics, tc, g0);
            }
            self.conditions_at = None;
            self.dynamics.step(&self.vehicle, &self.cfg, tc, tn - tc)?;
            self.events
                .conditions(&self.vehicle, &self.cfg, &*self.dynamics, tn, g1);
            let crossed: Vec<(usize, f64, f64)> = g0
                .iter()
                .zip(g1.iter())
                .filter(|((_, a), (_, b))| *a > 0.0 && *b <= 0.0)
                .map(|((i, a), (_, b))| (*i, *a, *b))
                .collect();
            if crossed.is_empty() {
                self.end_substep(tn - tc, tn);
                tc = tn;
                self.conditions_at = Some(tc);
                self.fire_due(tc);
                if self.stops.contains(&tc) && tc < t1 {
                    self.record(tc);
                }
                continue;
            }
            // Locate each crossing inside [tc, tn] and take the earliest.
            let mut first: Option<(f64, usize)> = None;
            for (idx, ga, gb) in crossed {
                let t_star = self.locate(idx, tc, tn, ga, gb)?;
                if first.is_none_or(|(t, _)| t_star < t) {
                    first = Some((t_star, idx));
                }
            }
            let (t_star, _) = first.unwrap_or((tn, 0));
            self.dynamics.rollback();
            self.dynamics
                .step(&self.vehicle, &self.cfg, tc, t_star - tc)?;
            self.end_substep(t_star - tc, t_star);
            self.events
                .conditions(&self.vehicle, &self.cfg, &*self.dynamics, t_star, g1);
            // Conditions are edges (false → true, as Modelica's `when`): one that was already
            // true at the start of the step does not fire here just because another did.
            let due: Vec<usize> = g1
                .iter()
                .zip(g0.iter())
                .filter(|((_, v), (_, before))| *v <= 0.0 && *before > 0.0)
                .map(|((i, _), _)| *i)
                .collect();
            tc = t_star;
            for i in due {
                self.fire(i, tc);
            }
            self.fire_due(tc);
        }
        Ok(())
    }

    /// The computer's view of the vehicle proper now, for the recorder.
    fn gnc_sample(&self) -> GncSample {
        let (r, v) = self.dynamics.position_velocity();
        events::gnc_at(&self.vehicle, self.telemetry(), self.nav_offset(), &r, &v)
    }

    /// The flight software's last attitude errors (rad) and lateral yaw (rad), held between
    /// its cycles; None where none flies.
    fn telemetry(&self) -> Option<([f64; 3], f64)> {
        self.fsw.as_ref().map(|fw| {
            (
                fw.telemetry.attitude_error_rad,
                fw.telemetry.lateral_yaw_rad,
            )
        })
    }

    /// The navigated minus the true state of the vehicle proper's reference point (position
    /// m, velocity m/s): zero where no flight software flies (the point mass navigates on the
    /// truth); where one does, its last navigated state less the truth at the mounting point
    /// of the IMU it navigates on, at its last cycle, held between its cycles (None while it
    /// reports no navigation).
    fn nav_offset(&self) -> Option<[Vector3<f64>; 2]> {
        match &self.fsw {
            None => Some([Vector3::zeros(); 2]),
            Some(_) => self.nav_offset,
        }
    }

    /// A committed sub-step of `h` seconds ended at `t`: the avionics sample it.
    fn end_substep(&mut self, h: f64, t: f64) {
        if let Some(fw) = self.fsw.as_mut()
            && let Some(s) = self.dynamics.sensed(&self.vehicle, &self.cfg, t)
        {
            fw.avionics.end_step(&self.vehicle, &self.cfg, t, h, &s);
        }
    }

    /// The configuration changed outside a step: the kept force sums and the conditions
    /// carried from the last step's end no longer hold.
    fn reconfigured(&mut self) {
        self.dynamics.reconfigured();
        self.conditions_at = None;
    }

    /// One flight-computer cycle at `t`.
    ///
    /// The cycle is one minor frame of the bus schedule: the IMUs on the vehicle proper are
    /// polled, the flight software works on what arrived, and its commands go out to the
    /// servo controllers and the 458 link; the servos take what those received, from when
    /// its last word arrived.
    fn computer_cycle(&mut self, t: f64) {
        self.network.begin_frame(t);
        if self.fsw.is_none() {
            return;
        }
        // The conditions on what the cycle changes (the computer's columns, the navigated
        // state of the guidance cut-off) before it, to fire those it makes true.
        let before = if self.conditions_at == Some(t) {
            self.conditions[1].clone()
        } else {
            self.conditions_now(t)
        };
        self.conditions_at = None;
        self.cycle(t);
        if !self.finished {
            let after = self.conditions_now(t);
            let due = self.made_true_of(&before, &after);
            if due.is_empty() {
                // Nothing fired: the conditions after the cycle are the next step's start.
                self.conditions[1] = after;
                self.conditions_at = Some(t);
            }
            for k in due {
                if self.finished {
                    break;
                }
                self.fire(k, t);
            }
        }
    }

    /// The flight computer's cycle proper (see [`Simulation::computer_cycle`]).
    fn cycle(&mut self, t: f64) {
        let Some(fw) = self.fsw.as_mut() else {
            return;
        };
        let Some(s) = self.dynamics.sensed(&self.vehicle, &self.cfg, t) else {
            return;
        };
        fw.receive(&self.vehicle, &self.cfg, t, &mut self.network);
        if let Err(e) = fw.run(t) {
            let msg = format!("the flight software failed at t = {t:.3} s: {e}");
            self.stop(t, e.outcome, msg);
            return;
        }
        let v = &self.vehicle;
        self.nav_offset = fw.telemetry.navigation.map(|n| {
            let (r_true, v_true) = s.point(&v.imu_mount_m(n.imu));
            [n.r_m - r_true, n.v_m_s - v_true]
        });
        self.events.set_nav_offset(self.nav_offset);
        let telemetry = Some((
            fw.telemetry.attitude_error_rad,
            fw.telemetry.lateral_yaw_rad,
        ));
        self.events.set_telemetry(telemetry);
        let notices = std::mem::take(&mut fw.out.telemetry.notices);
        let stop = fw.out.telemetry.stop.take();
        for (name, cause) in notices {
            self.flight.events.push(EventRecord {
                time_s: t,
                name,
                cause,
                cuts_off: false,
            });
        }
        let proper = &self.cfg.bodies[0];
        let on_vehicle = |e: usize| proper.contains(&v.engines[e].segment);
        fw.send(v, t, &mut self.network, &on_vehicle);
        if fw.avionics.apply(&mut self.cfg) {
            self.dynamics.actuators_moved();
        }
        self.network_notices();
        if let Some((name, msg)) = stop {
            self.stop(t, &name, msg);
            return;
        }
        // The events it commands: each at its time, at once if that is not later than now.
        let commands: Vec<(usize, f64)> = self
            .fsw
            .as_ref()
            .map(|fw| fw.commanded_events().collect())
            .unwrap_or_default();
        for (i, at) in commands {
            self.events.command(i, at.max(t));
        }
        self.fire_due(t);
    }

    /// Finds where event `idx`'s condition crosses zero between ta (g > 0) and tb (g ≤ 0) by
    /// Illinois regula falsi with trial steps from the checkpoint; returns a time at which the
    /// condition is true, within 1e-9 s of the crossing.
    fn locate(&mut self, idx: usize, t0: f64, tb0: f64, ga0: f64, gb0: f64) -> Result<f64, String> {
        let (mut a, mut b, mut ga, mut gb) = (t0, tb0, ga0, gb0);
        let mut side = 0i8;
        for _ in 0..100 {
            if b - a < events::LOCATE_TOLERANCE_S {
                break;
            }
            let mut tm = b - gb * (b - a) / (gb - ga);
            if !(tm > a && tm < b) {
                tm = 0.5 * (a + b);
            }
            self.dynamics.rollback();
            self.dynamics.step(&self.vehicle, &self.cfg, t0, tm - t0)?;
            let gm = self
                .events
                .condition(idx, &self.vehicle, &self.cfg, &*self.dynamics, tm);
            if gm > 0.0 {
                a = tm;
                ga = gm;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            } else {
                b = tm;
                gb = gm;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
        }
        Ok(b)
    }

    /// Fires every timed event due at `t` (and the chains that follow them with no delay).
    fn fire_due(&mut self, t: f64) {
        while let Some(i) = self.events.due_at(t) {
            self.fire(i, t);
        }
    }

    fn fire(&mut self, i: usize, t: f64) {
        if self.events.has_fired(i) {
            return;
        }
        self.conditions_at = None;
        // The state just before the first event of this instant gets a row of its own, kept
        // beside the one after: two rows at the event's time, a discontinuity the record (and
        // `Flight::at`) does not interpolate across.
        if self.before_at != Some(t) {
            self.record(t);
            self.protected = self.flight.samples.len();
            self.before_at = Some(t);
        }
        self.events.mark_fired(i, t);
        let ev = self.events.event(i).clone();
        // The sequence's commands reach the engines, the hold-down and the separation devices
        // as the sequencer's discretes on the bus.
        let actions = u16::from(!ev.ignite.is_empty())
            | u16::from(!ev.cutoff.is_empty()) << 1
            | u16::from(ev.release) << 2
            | u16::from(!ev.separate.is_empty()) << 3;
        // Only the declared sequence's commands are the sequencer's: a tank that runs dry or an
        // engine that burns out stops its engines of itself, whatever the buses do.
        let declared = i < self.vehicle.sequence.len();
        if declared && actions != 0 && !self.network.sequencer(t, i, actions) {
            self.network_notices();
            let msg = format!(
                "the sequencer did not receive the commands of `{}` on either bus",
                ev.name
            );
            self.stop(t, "sequencer_no_response", msg);
            return;
        }
        // The conditions before the event's actions, to see which of them the actions make
        // true (a cut-off drops `thrust_n`): those fire at this instant too.
        let before = self.conditions_now(t);
        let separated = self.cfg.apply_event(&self.vehicle, &ev, t);
        self.reconfigured();
        if separated {
            self.dynamics.restructure(&self.vehicle, &self.cfg, t);
            for name in &self.cfg.body_names {
                if !self.flight.bodies.contains(name) {
                    self.flight.bodies.push(name.clone());
                }
            }
        }
        let made_true = self.made_true(&before, t);
        // The flight software hears of it in its next cycle, as the sequence's discretes.
        if let Some(fw) = self.fsw.as_mut() {
            fw.heard.push((i, t));
        }
        self.flight.events.push(EventRecord {
            time_s: t,
            name: ev.name.clone(),
            cause: ev.cause.clone(),
            cuts_off: !ev.cutoff.is_empty(),
        });
        self.record(t);
        if ev.name == IMPACT_EVENT && self.proper_impact.is_none() {
            let (r, vel) = self.dynamics.position_velocity();
            let env = &self.vehicle.environment;
            let g = env.geodetic(&r, t);
            self.proper_impact = Some(crate::record::Impact {
                body: self.cfg.body_names[0].clone(),
                time_s: t,
                lat_deg: g.lat_rad.to_degrees(),
                lon_deg: g.lon_rad.to_degrees(),
                speed_m_s: env.earth_relative_velocity(&r, &vel).norm(),
            });
            self.sync_impacts();
        }
        if ev.end {
            self.flight.stopped_by = Some(ev.name.clone());
            if self.dynamics.spent_bodies_flying(&self.cfg) {
                self.ending = true;
            } else {
                self.finished = true;
            }
        }
        for k in made_true {
            if self.finished {
                break;
            }
            self.fire(k, t);
        }
    }

    /// The value of every unfired condition at `t`, as [`EventEngine::conditions`] gives them.
    fn conditions_now(&self, t: f64) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(self.events.len());
        self.events
            .conditions(&self.vehicle, &self.cfg, &*self.dynamics, t, &mut out);
        out
    }

    /// The unfired conditions that were not true in `before` (their values at `t` before
    /// something changed at that instant: an event's actions, a flight-computer cycle) and
    /// are true now: they fire at `t` too, as a crossing inside a step would (a cut-off drops
    /// `thrust_n` to zero; a cycle moves the computer's held columns).
    fn made_true(&self, before: &[(usize, f64)], t: f64) -> Vec<usize> {
        self.made_true_of(before, &self.conditions_now(t))
    }

    /// [`Simulation::made_true`] with the conditions `after` already evaluated at `t`.
    fn made_true_of(&self, before: &[(usize, f64)], after: &[(usize, f64)]) -> Vec<usize> {
        after
            .iter()
            .filter(|(k, g1)| {
                *g1 <= 0.0
                    && before.iter().find(|(i, _)| i == k).is_some_and(|(_, g0)| {
                        g0.is_finite() && *g0 > 0.0 || self.events.wakes_true(*k, *g0)
                    })
            })
            .map(|(k, _)| *k)
            .collect()
    }

    /// Records a sample of every body at `t`, replacing samples already taken at `t` but not
    /// the rows before an event (so at an event's time the first rows are the state before
    /// it, the last the state after).
    fn record(&mut self, t: f64) {
        while self.flight.samples.len() > self.protected
            && self.flight.samples.last().is_some_and(|s| s.time_s == t)
        {
            self.flight.samples.pop();
        }
        let mut out = Vec::new();
        self.dynamics.samples(&self.vehicle, &self.cfg, t, &mut out);
        if let Some(s) = out.first_mut() {
            s.gnc = self.gnc_sample();
        }
        if self.ground_track {
            for s in &mut out {
                s.place_on_ground_track(&self.vehicle.environment);
            }
        }
        if self.guard_tripped.is_none()
            && let Some(s) = out.first()
        {
            self.guard_tripped = self.envelope(s);
        }
        let loads = self.dynamics.joint_loads();
        if !loads.is_empty() {
            while self.flight.loads.last().is_some_and(|l| l.0 == t) {
                self.flight.loads.pop();
            }
            self.flight.loads.push((t, loads));
            let owners: Vec<Option<usize>> = self
                .vehicle
                .joints
                .iter()
                .zip(&self.cfg.joint_active)
                .map(|(j, &holds)| {
                    let set = self.cfg.bodies.iter().position(|b| b.contains(&j.parent))?;
                    let name = &self.cfg.body_names[set];
                    holds
                        .then(|| self.flight.bodies.iter().position(|b| b == name))
                        .flatten()
                })
                .collect();
            if self
                .flight
                .load_owners
                .last()
                .is_none_or(|(_, o)| *o != owners)
            {
                self.flight.load_owners.push((t, owners));
            }
        }
        if let Some(fw) = &self.fsw {
            while self.flight.gimbals.last().is_some_and(|g| g.time_s == t) {
                self.flight.gimbals.pop();
            }
            let tq = fw.avionics.rcs_torque_n_m();
            self.flight.gimbals.push(GimbalSample {
                time_s: t,
                commanded_rad: fw.commanded(&self.vehicle),
                actual_rad: self.cfg.gimbal_rad.clone(),
                rcs_torque_n_m: [tq.x, tq.y, tq.z],
            });
        }
        for mut s in out {
            let name = &self.cfg.body_names[s.body];
            s.body = self
                .flight
                .bodies
                .iter()
                .position(|b| b == name)
                .unwrap_or(0);
            self.flight.samples.push(s);
        }
    }
}

/// Flies `vehicle` to the end of its run.
///
/// A run that a guard stops is still `Ok`: its [`Flight::outcome`] says why, and everything
/// recorded up to then is kept.
pub fn simulate(vehicle: &Vehicle, opts: &RunOptions) -> Result<Flight, Error> {
    Ok(Simulation::new(vehicle, opts)?.run())
}

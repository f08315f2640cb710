//! One FMU instance: the values of its variables, the run they drive, and the FMI 2.0
//! co-simulation states (instantiated → initialisation → stepping → ended or terminated).
//!
//! Communication points may lie anywhere in time; the run itself steps on its fixed grid,
//! untouched. A step that ends between two instants of the grid flies on to the next one
//! (one physics step of look-ahead) and the outputs at the communication point are
//! interpolated between the states that bracket it: the grid instants and, between them,
//! the recorded states just before and after every event (so a staging or a cut-off inside
//! the interval is not smeared across it). Inputs are sampled at the grid: each physics step
//! flies the inputs the importer held at its start. So the flight on the grid is the CLI's,
//! whatever the master's step, and an importer on the grid sees exactly the CLI's numbers.

use super::variables::{Causality, Role, VarType, Variable, has_computer, variables};
use crate::model::{Override, Vehicle};
use crate::record::{Outcome, Sample};
use crate::sim::{Fidelity, RunOptions, Simulation};

/// Where an instance is in the FMI state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    Stepping,
    /// The run ended inside a communication step (`fmi2DoStep` returned fmi2Discard and
    /// `fmi2Terminated` reads true): FMI 2.0's stepFailed state, in which the outputs and the
    /// status may be read and the instance terminated, reset or freed, but not stepped.
    Ended,
    /// After `fmi2Terminate`.
    Terminated,
}

/// Two communication times within this are the same instant, s: an importer's sums of steps
/// carry round-off, and the grid is whole nanoseconds.
const TIME_EPS_S: f64 = 1e-9;

/// What the importer commands, as set through the inputs.
#[derive(Debug, Clone, PartialEq)]
struct Inputs {
    attitude_deg: [f64; 3],
    use_attitude: bool,
    gimbals_deg: Vec<[f64; 2]>,
    use_gimbals: bool,
    wind_m_s: [f64; 2],
}

/// How a communication step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepEnd {
    /// The run reached the communication point.
    Done,
    /// The run ended at `at_s`, before the communication point (or at the step's start: a
    /// step after the end), so only part of the step was computed (fmi2Discard): `why` says
    /// what ended it (a guard's message, the `end` event, the end time).
    Ended {
        /// When the run ended, s (`fmi2LastSuccessfulTime`).
        at_s: f64,
        /// What ended it.
        why: String,
    },
}

/// A co-simulation instance of a vehicle at one granularity. A method's `Err` is the
/// fmi2Error of its FMI call: the C layer (`rocketsim-fmu`) then lets the instance take
/// nothing but the getters, a reset and a free, as FMI 2.0 has it.
pub struct CoSimulation {
    vehicle: Vehicle,
    fidelity: Fidelity,
    vars: Vec<Variable>,
    phase: Phase,
    seed: i32,
    overrides: String,
    inputs: Inputs,
    /// The inputs the run was last given (`None`: none yet).
    applied: Option<Inputs>,
    start_s: Option<f64>,
    sim: Option<Simulation>,
    /// Real outputs, by value reference (NaN for other variables).
    reals: Vec<f64>,
    /// Boolean outputs, by value reference.
    booleans: Vec<bool>,
    /// The communication time, s.
    time_s: f64,
    /// The run's step grid in ns: origin, step.
    grid_ns: (i64, i64),
    /// The vehicle proper's states the outputs are read from, in time order: the run's
    /// present state alone when the communication time is on the grid; else the state at the
    /// last instant of the grid before it, the recorded states around the events up to the
    /// next one, and the state there (or at the run's end).
    knots: Vec<Sample>,
    /// When the run ended, s, once it has.
    end_s: Option<f64>,
}

impl CoSimulation {
    /// An instance of `vehicle` (as packed in the FMU) flown at `fidelity`.
    pub fn new(vehicle: Vehicle, fidelity: Fidelity) -> CoSimulation {
        let vars = variables(&vehicle, fidelity);
        let n = vars.len();
        let inputs = Inputs {
            attitude_deg: [0.0; 3],
            use_attitude: false,
            gimbals_deg: vec![[0.0; 2]; vehicle.engines.len()],
            use_gimbals: false,
            wind_m_s: [0.0; 2],
        };
        CoSimulation {
            time_s: vehicle.sim.start_s,
            vehicle,
            fidelity,
            vars,
            phase: Phase::Instantiated,
            seed: 0,
            overrides: String::new(),
            inputs,
            applied: None,
            start_s: None,
            sim: None,
            reals: vec![f64::NAN; n],
            booleans: vec![false; n],
            grid_ns: (0, 1),
            knots: Vec::new(),
            end_s: None,
        }
    }

    /// The variables, in value-reference order.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    /// The instance's phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The communication time, s (the vehicle's own time: `start_s` at the start).
    pub fn time(&self) -> f64 {
        self.time_s
    }

    /// Whether the run has ended at or before the communication time (`fmi2Terminated`: the
    /// instance asks to be terminated; no step can go further).
    pub fn finished(&self) -> bool {
        self.end_s.is_some_and(|e| e <= self.time_s + TIME_EPS_S)
    }

    /// Back to the state after instantiation: no run, every variable at its start value.
    pub fn reset(&mut self) {
        *self = CoSimulation::new(self.vehicle.clone(), self.fidelity);
    }

    /// `fmi2SetupExperiment`: the start time, s (the vehicle's `start_s` if `None`). The
    /// run starts at the vehicle's own start; a later start time is flown to at
    /// initialisation, an earlier one refused.
    pub fn setup_experiment(&mut self, start_s: Option<f64>) -> Result<(), String> {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        let own = self.vehicle.sim.start_s;
        if let Some(t) = start_s
            && !(t.is_finite() && t >= own - 1e-9)
        {
            return Err(format!(
                "start time {t} s is before the vehicle's start, {own} s: this FMU's time is the vehicle's own (ignition at {own} s)"
            ));
        }
        self.start_s = start_s;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the run is prepared with the parameters (overrides,
    /// seed), flown to the start time if it is later than the vehicle's, and given the inputs.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.expect(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        if self.sim.is_none() {
            self.prepare()?;
        }
        let start = self.start_s.unwrap_or(self.vehicle.sim.start_s);
        if start > self.time_s {
            let target = self.communication_time(start);
            self.apply_inputs()?;
            self.advance_to(target);
            if let Some(end) = self.end_s
                && end < target - TIME_EPS_S
            {
                return Err(format!(
                    "the start time {start} s is after the run's end at {end} s: {}",
                    self.why_ended()
                ));
            }
            self.time_s = target;
        }
        self.apply_inputs()?;
        self.resample();
        self.refresh();
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), String> {
        self.expect(
            &[Phase::Stepping, Phase::Ended, Phase::Initialization],
            "fmi2Terminate",
        )?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    fn expect(&self, allowed: &[Phase], call: &str) -> Result<(), String> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(format!(
                "{call} is not allowed in the {:?} state (allowed in: {})",
                self.phase,
                allowed
                    .iter()
                    .map(|p| format!("{p:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        }
    }

    /// The run, built from the parameters.
    fn prepare(&mut self) -> Result<(), String> {
        let overrides =
            Override::parse_list(&self.overrides).map_err(|e| format!("overrides: {e}"))?;
        let vehicle = if overrides.is_empty() {
            self.vehicle.clone()
        } else {
            self.vehicle
                .with_overrides(&overrides)
                .map_err(|e| e.to_string())?
        };
        if has_computer(&vehicle, self.fidelity) != has_computer(&self.vehicle, self.fidelity)
            || vehicle.engines.len() != self.vehicle.engines.len()
            || vehicle.sequence.len() != self.vehicle.sequence.len()
        {
            return Err(
                "overrides: they change which engines, events or flight computer the vehicle has, and so the FMU's variables: build another FMU from the changed vehicle file instead"
                    .into(),
            );
        }
        let opts = RunOptions {
            fidelity: self.fidelity,
            seed: self.seed as u64,
            ..RunOptions::default()
        };
        let sim = Simulation::new(&vehicle, &opts).map_err(|e| e.to_string())?;
        if sim.has_computer() != has_computer(&vehicle, self.fidelity) {
            return Err("the run's flight computer is not the one the FMU declares".into());
        }
        self.grid_ns = sim.step_grid_ns();
        self.time_s = sim.time();
        self.applied = None;
        self.knots = sim.current_samples().into_iter().take(1).collect();
        self.end_s = None;
        let ended = sim.is_finished();
        self.sim = Some(sim);
        if ended {
            self.note_end();
        }
        Ok(())
    }

    /// `t` as a communication time: the instant of the step grid when it is within 1 ns of
    /// one (an importer's sum of steps carries round-off), else `t` itself.
    fn communication_time(&self, t: f64) -> f64 {
        let (origin, step) = self.grid_ns;
        let ns = t * 1e9;
        let k = ((ns - origin as f64) / step as f64).round();
        let on_grid = origin as f64 + k * step as f64;
        if ns.is_finite() && (ns - on_grid).abs() <= 1.0 && k.abs() < 9e15 {
            (origin + k as i64 * step) as f64 / 1e9
        } else {
            t
        }
    }

    /// `fmi2DoStep` from `current_s` over `h_s` seconds: any step, on the grid or off it.
    pub fn do_step(&mut self, current_s: f64, h_s: f64) -> Result<StepEnd, String> {
        self.expect(&[Phase::Stepping], "fmi2DoStep")?;
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(format!(
                "the communication step must be a positive time (got {h_s} s)"
            ));
        }
        if (current_s - self.time_s).abs() > TIME_EPS_S {
            return Err(format!(
                "the communication point {current_s} s is not where the last step ended, {} s",
                self.time_s
            ));
        }
        if self.sim.is_none() {
            return Err("no run: initialise first".into());
        }
        // The run ended at the last communication point: nothing of this step can be flown.
        if let Some(end) = self.end_s
            && end <= self.time_s + TIME_EPS_S
        {
            self.phase = Phase::Ended;
            return Ok(StepEnd::Ended {
                at_s: end,
                why: self.why_ended(),
            });
        }
        let target = self.communication_time(current_s + h_s);
        self.apply_inputs()?;
        self.advance_to(target);
        if let Some(end) = self.end_s
            && end < target - TIME_EPS_S
        {
            self.time_s = end;
            self.refresh();
            self.phase = Phase::Ended;
            return Ok(StepEnd::Ended {
                at_s: end,
                why: self.why_ended(),
            });
        }
        self.time_s = target;
        self.refresh();
        Ok(StepEnd::Done)
    }

    /// Flies the run to `target` (or to its end): to the last instant of the grid at or before
    /// it, and when `target` lies beyond that, one step further, keeping the states that
    /// bracket `target` in `knots`. A run already past `target` (the last step's look-ahead)
    /// is not touched.
    fn advance_to(&mut self, target: f64) {
        let Some(sim) = self.sim.as_mut() else {
            return;
        };
        if sim.is_finished() || sim.time() >= target - 1e-12 {
            // At `target` or past it (the last step's look-ahead): the knots bracket it.
            return;
        }
        sim.run_until(target);
        let proper = |sim: &Simulation| sim.current_samples().into_iter().next();
        self.knots.clear();
        self.knots.extend(proper(sim));
        if sim.is_finished() {
            self.note_end();
            return;
        }
        if sim.time() >= target - 1e-12 {
            return;
        }
        // Off the grid: one step of look-ahead, and the recorded states inside it.
        let from = sim.time();
        sim.step();
        let after = proper(sim);
        let inside: Vec<Sample> = {
            let samples = &sim.flight().samples;
            let mut rows: Vec<Sample> = samples
                .iter()
                .rev()
                .take_while(|s| s.time_s > from)
                .filter(|s| s.body == 0)
                .copied()
                .collect();
            rows.reverse();
            rows
        };
        self.knots.extend(inside);
        self.knots.extend(after);
        if sim.is_finished() {
            self.note_end();
        }
    }

    /// The run has just ended: when, and its last state stamped with that time (a run that an
    /// `end` event stops inside a step holds the state of that instant, not of the step's end).
    fn note_end(&mut self) {
        let Some(sim) = self.sim.as_ref() else {
            return;
        };
        let f = sim.flight();
        let failed_at = (f.stopped_by.as_deref() == Some("error"))
            .then(|| f.events.iter().rev().find(|e| e.name == "error"))
            .flatten()
            .map(|e| e.time_s);
        let last_row = f
            .samples
            .iter()
            .rev()
            .find(|s| s.body == 0)
            .map(|s| s.time_s);
        let end = failed_at.or(last_row).unwrap_or_else(|| sim.time());
        if let Some(k) = self.knots.last_mut() {
            k.time_s = end;
        }
        self.end_s = Some(end);
    }

    /// What ended the run, in words.
    fn why_ended(&self) -> String {
        let Some(sim) = self.sim.as_ref() else {
            return "no run".into();
        };
        let f = sim.flight();
        match (&f.outcome, &f.stopped_by) {
            (Outcome::Stopped(why), _) => why.clone(),
            (Outcome::Completed, Some(event)) => format!("its `{event}` event ended the run"),
            (Outcome::Completed, None) => {
                format!("the run reached its end time, {} s", sim.end_time())
            }
        }
    }

    /// Gives the run the inputs that changed since it last saw them.
    fn apply_inputs(&mut self) -> Result<(), String> {
        let Some(sim) = self.sim.as_mut() else {
            return Ok(());
        };
        if sim.is_finished() {
            return Ok(());
        }
        let now = &self.inputs;
        let before = self.applied.as_ref();
        let rad = |d: [f64; 3]| d.map(f64::to_radians);
        if before.is_none_or(|b| {
            b.use_attitude != now.use_attitude || b.attitude_deg != now.attitude_deg
        }) && (before.is_some() || now.use_attitude)
        {
            if now.use_attitude && !now.attitude_deg.iter().all(|x| x.is_finite()) {
                return Err(format!(
                    "the attitude commands must be finite (got {:?} deg)",
                    now.attitude_deg
                ));
            }
            sim.set_attitude_override(now.use_attitude.then(|| rad(now.attitude_deg)))?;
        }
        if sim.has_computer() {
            for (e, engine) in self.vehicle.engines.iter().enumerate() {
                let changed = before.is_none_or(|b| {
                    b.use_gimbals != now.use_gimbals || b.gimbals_deg[e] != now.gimbals_deg[e]
                });
                if changed && (before.is_some() || now.use_gimbals) {
                    let cmd = now
                        .use_gimbals
                        .then(|| now.gimbals_deg[e].map(f64::to_radians));
                    sim.set_gimbal_override(&engine.name, cmd)?;
                }
            }
        }
        if before.is_none_or(|b| b.wind_m_s != now.wind_m_s)
            && (before.is_some() || now.wind_m_s != [0.0; 2])
        {
            sim.set_added_wind(now.wind_m_s[0], now.wind_m_s[1])?;
        }
        self.applied = Some(now.clone());
        Ok(())
    }

    /// Takes the run's present state again when the communication time is its time: inputs
    /// given at initialisation show in it (the attitude command in the programme's columns).
    fn resample(&mut self) {
        if let Some(sim) = self.sim.as_ref()
            && !sim.is_finished()
            && sim.time() == self.time_s
        {
            self.knots = sim.current_samples().into_iter().take(1).collect();
        }
    }

    /// The vehicle proper's state at `t`: a knot's where `t` is one (at an event's time, the
    /// state after it), else interpolated between the two that bracket it.
    fn state_at(&self, t: f64) -> Option<Sample> {
        let mut before: Option<&Sample> = None;
        for k in &self.knots {
            if k.time_s <= t {
                before = Some(k);
                continue;
            }
            return Some(match before {
                Some(b) if b.time_s == t => *b,
                Some(b) => b.lerp(k, (t - b.time_s) / (k.time_s - b.time_s)),
                None => *k,
            });
        }
        before.copied()
    }

    /// The outputs at the communication time.
    fn refresh(&mut self) {
        let t = self.time_s;
        let Some(s) = self.state_at(t) else {
            return;
        };
        let Some(sim) = self.sim.as_ref() else {
            return;
        };
        let values = s.values();
        // Without a computer nothing is navigated (the errors are NaN): the truth stands in.
        let err = |e: f64| if e.is_nan() { 0.0 } else { e };
        let (em, ev) = (s.gnc.nav_error_m, s.gnc.nav_error_m_s);
        let nav = [
            s.position_m.x + err(em[0]),
            s.position_m.y + err(em[1]),
            s.position_m.z + err(em[2]),
            s.velocity_m_s.x + err(ev[0]),
            s.velocity_m_s.y + err(ev[1]),
            s.velocity_m_s.z + err(ev[2]),
        ];
        // The look-ahead may have flown past `t`: what fired after it has not yet.
        let fired: Vec<&str> = sim
            .flight()
            .events
            .iter()
            .filter(|e| e.time_s <= t + TIME_EPS_S)
            .map(|e| e.name.as_str())
            .collect();
        let finished = self.end_s.is_some_and(|e| e <= t + TIME_EPS_S);
        for (i, v) in self.vars.iter().enumerate() {
            match v.role {
                Role::Column(c) => self.reals[i] = values[c],
                Role::Navigated(k) => self.reals[i] = nav[k],
                Role::Finished => self.booleans[i] = finished,
                Role::Event(e) => {
                    self.booleans[i] = fired.contains(&self.vehicle.sequence[e].name.as_str())
                }
                Role::BuiltIn(name) => self.booleans[i] = fired.contains(&name),
                _ => {}
            }
        }
    }

    fn var(&self, vr: u32, ty: VarType) -> Result<&Variable, String> {
        let v = self
            .vars
            .get(vr as usize)
            .ok_or_else(|| format!("no variable has value reference {vr}"))?;
        if v.ty != ty {
            return Err(format!(
                "`{}` (value reference {vr}) is {}, not {}",
                v.name,
                v.ty.xml_name(),
                ty.xml_name()
            ));
        }
        Ok(v)
    }

    /// Outputs are computed once there is a run: in initialisation mode it is prepared now.
    fn ensure_outputs(&mut self, v: &Variable) -> Result<(), String> {
        if v.causality == Causality::Output && self.sim.is_none() {
            if self.phase != Phase::Initialization {
                return Err(format!(
                    "`{}` is computed from initialisation on (fmi2EnterInitializationMode)",
                    v.name
                ));
            }
            self.prepare()?;
            self.apply_inputs()?;
            self.resample();
            self.refresh();
        }
        Ok(())
    }

    /// The value of a Real variable.
    pub fn get_real(&mut self, vr: u32) -> Result<f64, String> {
        let v = self.var(vr, VarType::Real)?.clone();
        self.ensure_outputs(&v)?;
        Ok(match v.role {
            Role::AttitudeCommand(k) => self.inputs.attitude_deg[k],
            Role::Gimbal { engine, axis } => self.inputs.gimbals_deg[engine][axis],
            Role::Wind(k) => self.inputs.wind_m_s[k],
            _ => self.reals[vr as usize],
        })
    }

    /// The value of a Boolean variable.
    pub fn get_boolean(&mut self, vr: u32) -> Result<bool, String> {
        let v = self.var(vr, VarType::Boolean)?.clone();
        self.ensure_outputs(&v)?;
        Ok(match v.role {
            Role::UseExternalAttitude => self.inputs.use_attitude,
            Role::UseExternalGimbals => self.inputs.use_gimbals,
            _ => self.booleans[vr as usize],
        })
    }

    /// The value of an Integer variable.
    pub fn get_integer(&mut self, vr: u32) -> Result<i32, String> {
        self.var(vr, VarType::Integer)?;
        Ok(self.seed)
    }

    /// The value of a String variable.
    pub fn get_string(&mut self, vr: u32) -> Result<String, String> {
        self.var(vr, VarType::String)?;
        Ok(self.overrides.clone())
    }

    fn settable(&self, v: &Variable) -> Result<(), String> {
        match v.causality {
            Causality::Output => Err(format!("`{}` is an output: it cannot be set", v.name)),
            Causality::Parameter
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
            {
                Err(format!(
                    "`{}` is a fixed parameter: set it before fmi2ExitInitializationMode",
                    v.name
                ))
            }
            Causality::Parameter => Ok(()),
            Causality::Input if self.phase == Phase::Terminated => {
                Err(format!("`{}`: the instance is terminated", v.name))
            }
            Causality::Input if self.phase == Phase::Ended => Err(format!(
                "`{}`: the run has ended (fmi2Terminated): nothing more flies",
                v.name
            )),
            Causality::Input => Ok(()),
        }
    }

    /// Sets a Real input.
    pub fn set_real(&mut self, vr: u32, x: f64) -> Result<(), String> {
        let v = self.var(vr, VarType::Real)?;
        self.settable(v)?;
        if !x.is_finite() {
            return Err(format!("`{}` must be finite (got {x})", v.name));
        }
        match v.role {
            Role::AttitudeCommand(k) => self.inputs.attitude_deg[k] = x,
            Role::Gimbal { engine, axis } => self.inputs.gimbals_deg[engine][axis] = x,
            Role::Wind(k) => self.inputs.wind_m_s[k] = x,
            _ => return Err(format!("`{}` is not a Real input", v.name)),
        }
        Ok(())
    }

    /// Sets a Boolean input.
    pub fn set_boolean(&mut self, vr: u32, x: bool) -> Result<(), String> {
        let v = self.var(vr, VarType::Boolean)?;
        self.settable(v)?;
        match v.role {
            Role::UseExternalAttitude => self.inputs.use_attitude = x,
            Role::UseExternalGimbals => self.inputs.use_gimbals = x,
            _ => return Err(format!("`{}` is not a Boolean input", v.name)),
        }
        Ok(())
    }

    /// Sets the seed.
    pub fn set_integer(&mut self, vr: u32, x: i32) -> Result<(), String> {
        let v = self.var(vr, VarType::Integer)?;
        self.settable(v)?;
        if x < 0 {
            return Err(format!("`seed` must be zero or positive (got {x})"));
        }
        if x != self.seed {
            self.sim = None;
        }
        self.seed = x;
        Ok(())
    }

    /// Sets the overrides.
    pub fn set_string(&mut self, vr: u32, x: &str) -> Result<(), String> {
        let v = self.var(vr, VarType::String)?;
        self.settable(v)?;
        Override::parse_list(x).map_err(|e| format!("overrides: {e}"))?;
        if x != self.overrides {
            self.sim = None;
        }
        self.overrides = x.to_string();
        Ok(())
    }
}

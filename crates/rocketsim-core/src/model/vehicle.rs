//! The resolved vehicle: names turned into indices, tables loaded, units made SI.

use crate::env::{Environment, Epoch, Geodetic};
use crate::na::{Matrix3, Vector3};
use crate::parts::{AeroModel, Engine, MassMoments, MassProperties, MassTable, SlugMoments, Tank};
use crate::table::Table1;

use super::load::Override;
use super::schema::{DeviceKind, InitialKind, VehicleFile};
use super::source::Source;

/// A structural segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// Name.
    pub name: String,
    /// Index of the parent segment.
    pub parent: Option<usize>,
    /// Origin in the parent's frame, m.
    pub origin_m: Vector3<f64>,
    /// Origin in the root segment's frame (the stack frame), m.
    pub origin_in_stack_m: Vector3<f64>,
    /// Dry mass properties in the segment frame (zero for a segment whose mass properties
    /// are tabulated).
    pub dry: MassProperties,
    /// Its mass properties tabulated against the propellant its tanks have given up (the
    /// mass interpolating block), instead of its dry mass and its tanks' geometry.
    pub mass_table: Option<SegmentMassTable>,
    /// Length, m (0 when not declared).
    pub length_m: f64,
    /// Diameter, m (0 when not declared).
    pub diameter_m: f64,
}

/// A segment's tabulated mass properties and the tanks whose consumption they follow.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SegmentMassTable {
    /// The table, segment frame.
    pub table: std::sync::Arc<MassTable>,
    /// The tanks (indices) whose propellant consumed is the table's abscissa.
    pub tanks: Vec<usize>,
    /// Their propellant at the start, kg (the table's abscissa is what they have given up).
    pub initial_kg: Vec<f64>,
}

impl SegmentMassTable {
    /// The propellant its tanks have given up when they hold `propellant_kg` (per tank of the
    /// vehicle; a negative amount counts as empty), kg.
    pub fn consumed_kg(&self, propellant_kg: &[f64]) -> f64 {
        self.tanks
            .iter()
            .zip(&self.initial_kg)
            .map(|(&i, full)| full - propellant_kg[i].max(0.0))
            .sum()
    }

    /// How fast its tanks give up propellant at `flows_kg_s` (per tank, negative: draining),
    /// kg/s (a tank already empty gives nothing).
    pub fn consumption_kg_s(&self, propellant_kg: &[f64], flows_kg_s: &[f64]) -> f64 {
        self.tanks
            .iter()
            .filter(|&&i| propellant_kg[i] > 0.0)
            .map(|&i| -flows_kg_s.get(i).copied().unwrap_or(0.0))
            .sum()
    }
}

/// A set of segments' mass as a body flown over many steps needs it: the segments' dry
/// moments about the stack origin, summed, and each tank's slug as polynomials in its
/// propellant ([`SlugMoments`]), gathered once ([`Vehicle::stack_mass`]), so that a step's
/// every evaluation adds only a polynomial per tank to them. A body keeps one per
/// configuration (the set changes only at a separation).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StackMass {
    segments: Vec<usize>,
    /// The set's dry moments about the stack origin.
    dry: MassMoments,
    /// Each tank of the set (its index), segment by segment, with its slug's moments about
    /// the stack origin (the tanks of a segment with a mass table are not here).
    tanks: Vec<(usize, SlugMoments)>,
    /// The set's segments whose mass properties are tabulated, each with its origin in the
    /// stack frame.
    tables: Vec<(SegmentMassTable, Vector3<f64>)>,
}

impl StackMass {
    /// Whether it is the mass of exactly the set `segments` (in that order).
    pub fn describes(&self, segments: &[usize]) -> bool {
        self.segments == segments
    }

    /// Mass properties of its set (in the stack frame) with `propellant_kg` per tank (a
    /// negative amount counts as empty).
    pub fn properties(&self, propellant_kg: &[f64]) -> MassProperties {
        let mut total = self.dry;
        for (i, slug) in &self.tanks {
            total.add(&slug.moments(propellant_kg[*i]));
        }
        for (t, origin) in &self.tables {
            let p = t.table.properties(t.consumed_kg(propellant_kg));
            total.add(&MassMoments::of(&p, origin));
        }
        total.properties()
    }

    /// [`Vehicle::stack_mass_rates`] of its set, from its kept polynomials.
    pub fn rates(
        &self,
        propellant_kg: &[f64],
        flows_kg_s: &[f64],
        mass_kg: f64,
        cg_m: &Vector3<f64>,
    ) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        let mut dot = MomentRates::default();
        for (i, slug) in &self.tanks {
            dot.add(
                slug,
                propellant_kg[*i],
                flows_kg_s.get(*i).copied().unwrap_or(0.0),
            );
        }
        for (t, origin) in &self.tables {
            dot.add_table(t, origin, propellant_kg, flows_kg_s);
        }
        dot.about_centre(mass_kg, cg_m)
    }
}

/// The rates of a stack's moments (Ṁ, Ḟ, Ṡ) from its flowing tanks.
#[derive(Default)]
struct MomentRates {
    mass: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl MomentRates {
    /// A tank holding `propellant_kg` with the slug `slug` flowing at `flow_kg_s`.
    fn add(&mut self, slug: &SlugMoments, propellant_kg: f64, flow_kg_s: f64) {
        if flow_kg_s == 0.0 || !(propellant_kg > 0.0) {
            return;
        }
        let (d_first, d_second) = slug.derivatives(propellant_kg);
        self.mass += flow_kg_s;
        self.first += d_first * flow_kg_s;
        self.second += d_second * flow_kg_s;
    }

    /// A tabulated segment at `origin` (stack frame) whose tanks hold `propellant_kg` and
    /// flow at `flows_kg_s`: its moments change along the table's slope times the
    /// consumption.
    fn add_table(
        &mut self,
        t: &SegmentMassTable,
        origin: &Vector3<f64>,
        propellant_kg: &[f64],
        flows_kg_s: &[f64],
    ) {
        let rate = t.consumption_kg_s(propellant_kg, flows_kg_s);
        if rate == 0.0 {
            return;
        }
        let (_, (dm, df, ds)) = t.table.moments(t.consumed_kg(propellant_kg), origin);
        self.mass += dm * rate;
        self.first += df * rate;
        self.second += ds * rate;
    }

    /// İ about the centre of mass and ċ of a stack of mass `mass_kg` centred at `cg_m`
    /// ([`Vehicle::stack_mass_rates`] has the equations); `None` without mass.
    fn about_centre(&self, mass_kg: f64, c: &Vector3<f64>) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        if !(mass_kg > 0.0) {
            return None;
        }
        let p = crate::parts::mass::parallel_axis(c);
        let d_pf = Matrix3::identity() * (2.0 * c.dot(&self.first))
            - (self.first * c.transpose() + c * self.first.transpose());
        Some((
            self.second - d_pf + p * self.mass,
            (self.first - c * self.mass) / mass_kg,
        ))
    }
}

/// A joint between a segment and its parent.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Parent segment.
    pub parent: usize,
    /// Child (departing) segment.
    pub child: usize,
    /// Separation device.
    pub device: DeviceKind,
    /// Joint point in the parent's frame, m.
    pub at_m: Vector3<f64>,
    /// Guide rail (unit axis in the parent's frame, length m): after the command the child
    /// slides along it for its length before it is free.
    pub rail: Option<(Vector3<f64>, f64)>,
    /// Separation rockets, fired at the command, on segment `rockets_on`.
    pub rockets: Vec<SeparationRocket>,
    /// The segment that carries the rockets (the child or the parent).
    pub rockets_on: usize,
    /// Clearance check after the separation: (envelope m, window s). Once the interfaces
    /// have moved the envelope apart, coming back inside it is a re-contact.
    pub clearance: Option<(f64, f64)>,
}

/// A small motor on the departing segment of a joint.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeparationRocket {
    /// Where it pushes, in the frame of the segment that carries it, m.
    pub at_m: Vector3<f64>,
    /// Unit thrust direction in the carrying segment's frame (the declared direction tilted
    /// by the cant angle toward its +x axis).
    pub direction: Vector3<f64>,
    /// Thrust against time since the command, N.
    pub thrust: Table1,
}

/// A quantity a condition can watch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Quantity {
    /// Geodetic altitude, m.
    AltitudeM,
    /// Inertial speed, m/s.
    SpeedMS,
    /// Air-relative speed, m/s.
    AirspeedMS,
    /// Mach number.
    Mach,
    /// Dynamic pressure, Pa.
    DynamicPressurePa,
    /// Column `i` of [`Sample::COLUMNS`](crate::model::run::TRAJECTORY_COLUMNS) of the vehicle
    /// proper (its units; the flight computer's columns are NaN there and never cross).
    Column(usize),
}

impl Quantity {
    /// Names accepted in the vehicle file.
    pub const NAMES: [&'static str; 5] = [
        "altitude_m",
        "speed_m_s",
        "airspeed_m_s",
        "mach",
        "dynamic_pressure_pa",
    ];

    /// Parses a name of [`Quantity::NAMES`] or of a recorded column.
    pub fn parse(name: &str) -> Option<Quantity> {
        if let Some(i) = crate::model::run::TRAJECTORY_COLUMNS
            .iter()
            .position(|c| *c == name && *c != "time_s")
        {
            return Some(Quantity::Column(i));
        }
        Some(match name {
            "altitude_m" => Quantity::AltitudeM,
            "speed_m_s" => Quantity::SpeedMS,
            "airspeed_m_s" => Quantity::AirspeedMS,
            "mach" => Quantity::Mach,
            "dynamic_pressure_pa" => Quantity::DynamicPressurePa,
            _ => return None,
        })
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::AltitudeM => "altitude_m",
            Quantity::SpeedMS => "speed_m_s",
            Quantity::AirspeedMS => "airspeed_m_s",
            Quantity::Mach => "mach",
            Quantity::DynamicPressurePa => "dynamic_pressure_pa",
            Quantity::Column(i) => crate::model::run::TRAJECTORY_COLUMNS[*i],
        }
    }
}

/// A state-dependent condition.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Condition {
    /// Any of these tanks (indices) has fallen to its level sensor.
    LevelSensor(Vec<usize>),
    /// The quantity rises above the threshold.
    Above(Quantity, f64),
    /// The quantity falls below the threshold.
    Below(Quantity, f64),
    /// The perturbation-guidance cut-off function reaches its target.
    GuidanceCutoff,
    /// A tank (index) has run dry while an engine it feeds burns (watched by the simulation for
    /// every fed tank; not declared in files).
    Depleted(usize),
    /// An engine (index) that burns has stopped thrusting of itself: its tank has run dry, or
    /// its thrust table has come to its end at zero thrust (watched by the simulation for every
    /// engine; not declared in files).
    Burnout(usize),
    /// The vehicle proper descends through the ground at this height above the ellipsoid, m
    /// (watched by the simulation for every run once it is off the pad; not declared in files).
    Ground(f64),
    /// The vehicle has travelled the launch rail's length (watched by the simulation when the
    /// site has a rail; not declared in files).
    RailExit,
}

/// What makes an event fire.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Trigger {
    /// At a time, s.
    At(f64),
    /// A delay after another event (index), s.
    After {
        /// The event it follows.
        event: usize,
        /// Delay, s.
        delay_s: f64,
    },
    /// When a condition becomes true.
    When(Condition),
}

/// An event of the sequence.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Event {
    /// Name.
    pub name: String,
    /// Trigger.
    pub trigger: Trigger,
    /// The cause reported with the event.
    pub cause: String,
    /// Engines ignited.
    pub ignite: Vec<usize>,
    /// Engines cut off.
    pub cutoff: Vec<usize>,
    /// Joints separated.
    pub separate: Vec<usize>,
    /// Releases the hold-down.
    pub release: bool,
    /// Index (into [`Vehicle::imus`]) of the IMU the computer switches to.
    pub switch_imu: Option<usize>,
    /// Switches the reaction-control hold on or off.
    pub rcs: Option<bool>,
    /// Ends the run.
    pub end: bool,
}

/// The name of the event a run fires when tank `tank` runs dry while it feeds a burning engine.
pub fn depleted_event(tank: &str) -> String {
    format!("{tank}_depleted")
}

/// The name of the event a run fires when engine `engine` stops thrusting of itself (its tank
/// dry, or its thrust table ended at zero thrust).
pub fn burnout_event(engine: &str) -> String {
    format!("{engine}_burnout")
}

/// The names of the events a run watches for itself, in [`Vehicle::watched_events`]'s order:
/// `<tank>_depleted` for each tank in `tanks` (by name) that feeds one of `engines` (by name and
/// tank index), `<engine>_burnout` for each engine, `rail_exit` with a launch rail, `impact`.
pub fn watched_event_names(tanks: &[&str], engines: &[(&str, usize)], rail: bool) -> Vec<String> {
    let mut names: Vec<String> = (tanks.iter().enumerate())
        .filter(|(ti, _)| engines.iter().any(|(_, t)| t == ti))
        .map(|(_, t)| depleted_event(t))
        .collect();
    names.extend(engines.iter().map(|(e, _)| burnout_event(e)));
    if rail {
        names.push(crate::model::run::RAIL_EXIT_EVENT.into());
    }
    names.push(crate::model::run::IMPACT_EVENT.into());
    names
}

impl Vehicle {
    /// The events a run watches for itself, after the declared sequence (their indices follow
    /// it, in [`watched_event_names`]'s order): each fed tank's depletion (its engines flame
    /// out), each engine's burnout, the end of the launch rail, and the impact on the ground
    /// (which ends the run).
    pub fn watched_events(&self) -> Vec<Event> {
        let v = self;
        let mut events = Vec::new();
        // Every fed tank can run dry: its engines then flame out, located like any condition.
        let fed: Vec<Vec<usize>> = (0..v.tanks.len())
            .map(|ti| {
                (0..v.engines.len())
                    .filter(|&e| v.engines[e].tank == ti)
                    .collect()
            })
            .collect();
        for (ti, tank) in v.tanks.iter().enumerate() {
            if !fed[ti].is_empty() {
                events.push(Event {
                    cutoff: fed[ti].clone(),
                    ..watched(
                        depleted_event(&tank.name),
                        Condition::Depleted(ti),
                        format!("tank `{}` ran dry: its engines flame out", tank.name),
                    )
                });
            }
        }
        // Every engine's own end of thrust, at its tank's depletion or its table's end.
        for (e, engine) in v.engines.iter().enumerate() {
            events.push(Event {
                cutoff: vec![e],
                ..watched(
                    burnout_event(&engine.name),
                    Condition::Burnout(e),
                    format!(
                        "engine `{}` stopped thrusting: {}",
                        engine.name,
                        if engine.thrust_end_s().is_finite() {
                            "its tank ran dry or its thrust table ended"
                        } else {
                            "its tank ran dry"
                        }
                    ),
                )
            });
        }
        // A vehicle on a launch rail flies free once it has travelled the rail's length.
        if let Some(rail) = &v.initial.rail {
            events.push(watched(
                crate::model::run::RAIL_EXIT_EVENT.into(),
                Condition::RailExit,
                format!(
                    "the vehicle has travelled the launch rail's {} m: it flies free",
                    rail.length_m
                ),
            ));
        }
        // Every run watches the ground: reaching it is an impact, and the run's end.
        let ground = v.initial.ground_alt_m;
        events.push(Event {
            end: true,
            ..watched(
                crate::model::run::IMPACT_EVENT.into(),
                Condition::Ground(ground),
                format!("the vehicle proper reached the ground ({ground} m above the ellipsoid)"),
            )
        });
        events
    }

    /// The names of [`Vehicle::watched_events`], in their order.
    pub fn watched_names(&self) -> Vec<String> {
        let tanks: Vec<&str> = self.tanks.iter().map(|t| t.name.as_str()).collect();
        let engines: Vec<(&str, usize)> = (self.engines.iter())
            .map(|e| (e.name.as_str(), e.tank))
            .collect();
        watched_event_names(&tanks, &engines, self.initial.rail.is_some())
    }

    /// Every event of a run, in the order the event engine numbers them: the declared sequence,
    /// then [`Vehicle::watched_events`].
    pub fn events_flown(&self) -> Vec<Event> {
        let mut all = self.sequence.clone();
        all.extend(self.watched_events());
        all
    }
}

/// An event the simulation watches for itself (not declared in the file): fired by
/// `condition`, with no action of its own unless the caller adds one.
fn watched(name: String, condition: Condition, cause: String) -> Event {
    Event {
        name,
        trigger: Trigger::When(condition),
        cause,
        ignite: vec![],
        cutoff: vec![],
        separate: vec![],
        release: false,
        switch_imu: None,
        rcs: None,
        end: false,
    }
}

/// An inertial measurement unit fixed to a segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuDecl {
    /// Name (also seeds its noise streams).
    pub name: String,
    /// Segment it is fixed to.
    pub segment: usize,
    /// Mounting point in the segment frame, m.
    pub at_m: Vector3<f64>,
    /// Its error model.
    pub errors: crate::parts::imu::ImuErrors,
    /// Initial alignment error (small rotation, body axes), rad.
    pub alignment_error_rad: Vector3<f64>,
}

/// A control allocation: channel commands to the swing angles of some engines.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AllocationDecl {
    /// Name (the phase).
    pub name: String,
    /// Engine indices.
    pub engines: Vec<usize>,
    /// Two rows per engine (δy, δz), columns (pitch, yaw, roll).
    pub matrix: Vec<[f64; 3]>,
    /// The least-squares inverse of `matrix` (its Moore–Penrose pseudo-inverse, transposed):
    /// row r is what swing angle r contributes to the (pitch, yaw, roll) channels.
    recovery: Vec<[f64; 3]>,
}

impl AllocationDecl {
    /// An allocation of `engines` by `matrix` (2 rows per engine, finite).
    pub fn new(name: String, engines: Vec<usize>, matrix: Vec<[f64; 3]>) -> AllocationDecl {
        let m = crate::na::DMatrix::from_fn(matrix.len(), 3, |r, c| matrix[r][c]);
        // A channel no engine serves (a zero column) gets a zero row in the inverse.
        let pinv = m
            .pseudo_inverse(1e-12)
            .unwrap_or_else(|_| crate::na::DMatrix::zeros(3, matrix.len()));
        let recovery = (0..matrix.len())
            .map(|r| [pinv[(0, r)], pinv[(1, r)], pinv[(2, r)]])
            .collect();
        AllocationDecl {
            name,
            engines,
            matrix,
            recovery,
        }
    }

    /// The channel deflections (pitch, yaw, roll), rad, that best explain the actual swing
    /// angles `gimbal_rad` (δy, δz per engine of the vehicle) of this allocation's engines: the
    /// command that would have produced them, where the allocation can produce them.
    pub fn channels_of(&self, gimbal_rad: &[[f64; 2]]) -> [f64; 3] {
        let mut u = [0.0; 3];
        for (k, &e) in self.engines.iter().enumerate() {
            let Some(angles) = gimbal_rad.get(e) else {
                continue;
            };
            for (axis, angle) in angles.iter().enumerate() {
                if let Some(row) = self.recovery.get(2 * k + axis) {
                    for (uc, rc) in u.iter_mut().zip(row) {
                        *uc += rc * angle;
                    }
                }
            }
        }
        u
    }
}

/// Reaction-control attitude hold.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RcsDecl {
    /// Proportional gains about body x, y, z, N·m/rad.
    pub kp: Vector3<f64>,
    /// Rate gains about body x, y, z, N·m·s/rad.
    pub kd: Vector3<f64>,
    /// Torque limits about body x, y, z, N·m.
    pub max_torque: Vector3<f64>,
}

/// The flight computer as declared.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComputerDecl {
    /// Cycle, s.
    pub cycle_s: f64,
    /// IMU read first (index into [`Vehicle::imus`]).
    pub imu: Option<usize>,
    /// Attitude-control gains (pitch, yaw, roll), if declared.
    pub gains: Option<[crate::model::control::ChannelGains; 3]>,
    /// Output filter time constant, s.
    pub filter_tau_s: f64,
    /// Control allocations.
    pub allocations: Vec<AllocationDecl>,
    /// Reaction control.
    pub rcs: Option<RcsDecl>,
    /// Perturbation-guidance cut-off gains.
    pub cutoff: Option<super::CutoffGains>,
    /// Nominal cut-off time (for `guidance design`), s.
    pub nominal_cutoff_s: Option<f64>,
    /// Lateral guidance.
    pub lateral: Option<LateralDecl>,
}

/// Lateral guidance: the yaw program is steered by Δψ = k_h·ΔH + k_ḣ·ΔḢ, with ΔH the
/// predicted impact cross-range of the navigated state less its nominal value at that time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LateralDecl {
    /// (k_h in rad/m, k_ḣ in rad per m/s).
    pub gains: [f64; 2],
    /// It steers from this time on, s.
    pub from_s: f64,
    /// Largest yaw correction, rad.
    pub limit_rad: f64,
    /// Predicted cross-range along the nominal trajectory, m against flight time.
    pub nominal: crate::table::Table1,
}

/// Guidance programs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guidance {
    /// Pitch program against flight time, rad.
    pub pitch: Table1,
    /// Yaw program, rad.
    pub yaw: Option<Table1>,
    /// Roll program, rad.
    pub roll: Option<Table1>,
}

impl Guidance {
    /// Program angles (pitch, yaw, roll) at flight time `t`, rad.
    pub fn program(&self, t: f64) -> [f64; 3] {
        let f = |p: &Option<Table1>| p.as_ref().map_or(0.0, |p| p.eval_clamped(t));
        [self.pitch.eval_clamped(t), f(&self.yaw), f(&self.roll)]
    }
}

/// The initial state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Initial {
    /// Launch site or free state.
    pub kind: InitialKind,
    /// Geodetic position of the launch point (origin of the launch frame).
    pub site: Geodetic,
    /// Launch azimuth, rad.
    pub azimuth_rad: f64,
    /// Lift-off instant.
    pub epoch: Epoch,
    /// Held on the pad until a `release` action.
    pub hold_down: bool,
    /// Earth-relative velocity, north-east-down, m/s.
    pub velocity_ned_m_s: Vector3<f64>,
    /// Yaw, pitch, roll from north-east-down, rad (free state).
    pub attitude_ned_rad: Option<[f64; 3]>,
    /// Body rates relative to inertial space, rad/s.
    pub body_rates_rad_s: Vector3<f64>,
    /// Height of the ground above the ellipsoid, m: a body descending through it impacts.
    pub ground_alt_m: f64,
    /// The launch rail, if the site has one.
    pub rail: Option<crate::env::launch_rail::LaunchRail>,
}

/// Step and recording settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimSettings {
    /// Physics step, s.
    pub dt_s: f64,
    /// Start time, s.
    pub start_s: f64,
    /// End time unless an `end` action comes first, s.
    pub end_s: f64,
    /// Recording interval, s.
    pub record_interval_s: f64,
    /// Characterized points, s.
    pub characterized_s: Vec<f64>,
    /// Computer cycle, s.
    pub computer_cycle_s: f64,
    /// Largest total angle of attack, rad, where the dynamic pressure is above the second
    /// value (Pa).
    pub max_alpha: Option<(f64, f64)>,
    /// Largest body rate magnitude, rad/s.
    pub max_rate_rad_s: Option<f64>,
}

/// One point of a published trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferencePoint {
    /// Time, s.
    pub time_s: f64,
    /// Position in the launch frame, m.
    pub position_m: Vector3<f64>,
    /// Velocity in the launch frame, m/s.
    pub velocity_m_s: Vector3<f64>,
}

/// A published trajectory to compare with.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceTrajectory {
    /// Rows selected by `source`.
    pub points: Vec<ReferencePoint>,
    /// Which rows (`paper Std`).
    pub source: String,
    /// Why components differ.
    pub note: Option<String>,
}

/// A validated vehicle, ready to fly.
///
/// Its serde form is what [`Vehicle::to_snapshot`] writes: a vehicle read back from it is not
/// validated again. Vehicles come from their files ([`Vehicle::load`], [`Vehicle::from_toml`],
/// [`Vehicle::from_source`]), which check everything.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Vehicle {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Where it was read from.
    pub source: Source,
    /// Every file the vehicle file names and was read for it (tables, the reference),
    /// relative to the vehicle file as written there, sorted.
    pub files: Vec<String>,
    /// Overrides applied.
    #[serde(with = "overrides_as_toml")]
    pub overrides: Vec<Override>,
    /// The declaration as read (after overrides).
    pub spec: VehicleFile,
    /// Earth, frames, gravity, air.
    pub environment: Environment,
    /// Initial state.
    pub initial: Initial,
    /// Steps and recording.
    pub sim: SimSettings,
    /// Segments, the root first.
    pub segments: Vec<Segment>,
    /// Tanks.
    pub tanks: Vec<Tank>,
    /// Engines.
    pub engines: Vec<Engine>,
    /// Aerodynamic configurations.
    pub aero: Vec<AeroModel>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// Guidance programs.
    pub guidance: Option<Guidance>,
    /// IMUs.
    pub imus: Vec<ImuDecl>,
    /// Servo parameters, by index (an engine with a servo has one per gimbal axis).
    pub servos: Vec<crate::parts::servo::ServoParams>,
    /// The flight computer.
    pub computer: Option<ComputerDecl>,
    /// The avionics buses (None: ideal wiring, nothing on a wire).
    pub network: Option<crate::model::network::NetworkDecl>,
    /// Faults injected into the avionics.
    pub faults: Vec<crate::model::network::FaultDecl>,
    /// Event sequence.
    pub sequence: Vec<Event>,
    /// Segment that marks the vehicle proper.
    pub payload_segment: usize,
    /// Published trajectory.
    pub reference: Option<ReferenceTrajectory>,
    /// The files as read for it, shared with the vehicles made from it by
    /// [`Vehicle::with_overrides`] (none of them reads a file again).
    #[serde(skip)]
    pub(crate) read: std::sync::Arc<super::load::ReadOnce>,
}

/// A vehicle's overrides as (key, TOML text) in its serialised form: a TOML value is read
/// back by asking the bytes what it is, which a snapshot's form (postcard) cannot answer.
mod overrides_as_toml {
    use super::Override;
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error};

    pub fn serialize<S: Serializer>(overrides: &[Override], s: S) -> Result<S::Ok, S::Error> {
        let pairs: Result<Vec<(&str, String)>, _> = overrides
            .iter()
            .map(|o| {
                let mut t = toml::Table::new();
                t.insert("v".into(), o.value.clone());
                toml::to_string(&t).map(|text| (o.key.as_str(), text))
            })
            .collect();
        pairs.map_err(serde::ser::Error::custom)?.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Override>, D::Error> {
        Vec::<(String, String)>::deserialize(d)?
            .into_iter()
            .map(|(key, text)| {
                let mut t: toml::Table = toml::from_str(&text).map_err(D::Error::custom)?;
                let value = t
                    .remove("v")
                    .ok_or_else(|| D::Error::custom("an override without its value"))?;
                Ok(Override { key, value })
            })
            .collect()
    }
}

impl Vehicle {
    /// IMU `k`'s mounting point in the stack frame, m.
    pub fn imu_mount_m(&self, k: usize) -> Vector3<f64> {
        let d = &self.imus[k];
        self.segments[d.segment].origin_in_stack_m + d.at_m
    }

    /// Index of a segment by name.
    pub fn segment_index(&self, name: &str) -> Option<usize> {
        self.segments.iter().position(|s| s.name == name)
    }

    /// The segment of `set` that carries the others: the one whose parent is outside the set.
    pub fn root_of(&self, set: &[usize]) -> usize {
        set.iter()
            .copied()
            .find(|&k| self.segments[k].parent.is_none_or(|p| !set.contains(&p)))
            .unwrap_or(set[0])
    }

    /// Total mass at the start of the run, kg.
    pub fn initial_mass_kg(&self) -> f64 {
        let full: Vec<f64> = self.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        (0..self.segments.len())
            .map(|s| self.segment_mass_properties(s, &full).mass_kg)
            .sum()
    }

    /// Mass properties of segment `s` alone, in its own frame, with `propellant_kg` per tank:
    /// its table's (the mass interpolating block), or its dry mass with the slugs of its
    /// tanks.
    pub fn segment_mass_properties(&self, s: usize, propellant_kg: &[f64]) -> MassProperties {
        let seg = &self.segments[s];
        if let Some(t) = &seg.mass_table {
            return t.table.properties(t.consumed_kg(propellant_kg));
        }
        let mut m = seg.dry;
        for (i, t) in self.tanks.iter().enumerate() {
            if t.segment == s {
                m = m.combine(&t.mass_properties(propellant_kg[i].max(0.0)));
            }
        }
        m
    }

    /// Mass properties of a set of segments in the stack frame with the given propellant per
    /// tank (a negative amount counts as empty).
    ///
    /// Summed as moments about the stack origin ([`MassMoments`]), which add without
    /// re-centring, and moved to the centre of mass once: [`StackMass::properties`] of the
    /// set gathered for this one call. A body flown over many steps keeps its [`StackMass`].
    pub fn stack_mass_properties(
        &self,
        segments: &[usize],
        propellant_kg: &[f64],
    ) -> MassProperties {
        self.stack_mass(segments).properties(propellant_kg)
    }

    /// The parts of the set `segments` whose mass does not change in flight, gathered once:
    /// see [`StackMass`].
    pub fn stack_mass(&self, segments: &[usize]) -> StackMass {
        let mut dry = MassMoments::zero();
        let mut tanks = Vec::new();
        let mut tables = Vec::new();
        for &s in segments {
            let origin = self.segments[s].origin_in_stack_m;
            if let Some(t) = &self.segments[s].mass_table {
                tables.push((t.clone(), origin));
                continue;
            }
            dry.add(&MassMoments::of(&self.segments[s].dry, &origin));
            tanks.extend(
                (self.tanks.iter().enumerate())
                    .filter(|(_, t)| t.segment == s)
                    .map(|(i, t)| (i, t.slug_moments(&origin))),
            );
        }
        StackMass {
            segments: segments.to_vec(),
            dry,
            tanks,
            tables,
        }
    }

    /// How fast the inertia about the centre of mass (body axes, kg·m²/s) and the centre of
    /// mass itself (stack frame, m/s) of a set of segments of mass `mass_kg` with its centre of
    /// mass at `cg_m` change as its tanks drain at `flows_kg_s` (per tank, negative: draining),
    /// in closed form: with M, F = Σm·c and S = Σ[I + m·P(c)] the stack's moments
    /// (P(c) = |c|²1 − c·cᵀ), I_cg = S − P(F)/M, so İ_cg = Ṡ − [2(c·Ḟ)1 − (Ḟ·cᵀ + c·Ḟᵀ)] + P(c)·Ṁ
    /// and ċ = (Ḟ − c·Ṁ)/M, c = F/M. Only the tanks that flow enter; the rest of the stack is
    /// in M and c. `None` for a set without mass.
    pub fn stack_mass_rates(
        &self,
        segments: &[usize],
        propellant_kg: &[f64],
        flows_kg_s: &[f64],
        mass_kg: f64,
        cg_m: &Vector3<f64>,
    ) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        let mut dot = MomentRates::default();
        for (i, tank) in self.tanks.iter().enumerate() {
            let f = flows_kg_s.get(i).copied().unwrap_or(0.0);
            if f == 0.0
                || !(propellant_kg[i] > 0.0)
                || !segments.contains(&tank.segment)
                || self.segments[tank.segment].mass_table.is_some()
            {
                continue;
            }
            let origin = self.segments[tank.segment].origin_in_stack_m;
            dot.add(&tank.slug_moments(&origin), propellant_kg[i], f);
        }
        for &s in segments {
            if let Some(t) = &self.segments[s].mass_table {
                dot.add_table(
                    t,
                    &self.segments[s].origin_in_stack_m,
                    propellant_kg,
                    flows_kg_s,
                );
            }
        }
        dot.about_centre(mass_kg, cg_m)
    }

    /// Mass (kg) and centre of mass (stack frame, m) of a set of segments with the given
    /// propellant per tank: [`Vehicle::stack_mass_properties`] without the inertia.
    pub fn stack_mass_center(
        &self,
        segments: &[usize],
        propellant_kg: &[f64],
    ) -> (f64, Vector3<f64>) {
        let (mut m, mut first) = (0.0, Vector3::zeros());
        for &s in segments {
            let seg = &self.segments[s];
            let own = match &seg.mass_table {
                Some(t) => t.table.properties(t.consumed_kg(propellant_kg)),
                None => seg.dry,
            };
            m += own.mass_kg;
            first += (own.cg_m + seg.origin_in_stack_m) * own.mass_kg;
        }
        for (i, tank) in self.tanks.iter().enumerate() {
            if segments.contains(&tank.segment) && self.segments[tank.segment].mass_table.is_none()
            {
                let p = propellant_kg[i].max(0.0);
                // As `stack_mass_properties` places it: the slug in its segment, then the
                // segment in the stack.
                let c = tank.slug_cg_m(p) + self.segments[tank.segment].origin_in_stack_m;
                m += p;
                first += c * p;
            }
        }
        if m > 0.0 {
            (m, first / m)
        } else {
            (0.0, Vector3::zeros())
        }
    }

    /// A one-paragraph summary for `rocketsim validate`.
    pub fn summary(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        match self.description.trim() {
            "" => writeln!(s, "vehicle   {}", self.name),
            d => writeln!(s, "vehicle   {} — {d}", self.name),
        }
        .ok();
        let _ = writeln!(s, "source    {}", self.source.vehicle_name());
        let _ = writeln!(
            s,
            "initial   {:?} at {:.4}° N {:.4}° E, {:.1} m, azimuth {:.6}°{}{}{}",
            self.initial.kind,
            self.initial.site.lat_rad.to_degrees(),
            self.initial.site.lon_rad.to_degrees(),
            self.initial.site.alt_m,
            self.initial.azimuth_rad.to_degrees(),
            match (self.spec.initial.azimuth_deg, self.initial.kind) {
                (Some(_), _) => "",
                (None, InitialKind::Free) => " (the free start's heading)",
                (None, InitialKind::LaunchSite) => " (not declared: north)",
            },
            if self.initial.hold_down {
                ", held down until release"
            } else {
                ""
            },
            self.initial.rail.map_or(String::new(), |r| format!(
                ", on a {} m rail at {:.2}° elevation, heading {:.3}°",
                r.length_m,
                r.elevation_rad.to_degrees(),
                r.heading_rad.to_degrees()
            ))
        );
        let _ = writeln!(
            s,
            "mass      {:.1} kg at the start of the run",
            self.initial_mass_kg()
        );
        let names = |v: Vec<&str>| v.join(", ");
        let _ = writeln!(s, "{}", self.stack_report());
        let _ = writeln!(
            s,
            "segments  {} ({})",
            self.segments.len(),
            names(self.segments.iter().map(|x| x.name.as_str()).collect())
        );
        let _ = writeln!(s, "tanks     {}", self.tanks.len());
        for seg in &self.segments {
            let Some(t) = &seg.mass_table else { continue };
            let tab = &t.table;
            let (first, last) = (tab.nodes[0], tab.nodes[tab.nodes.len() - 1]);
            let _ = writeln!(
                s,
                "  {} mass table: {} rows against the propellant of {} consumed, 0 → {:.1} kg: mass {:.1} → {:.1} kg, cg x {:.4} → {:.4} m, I (xx, yy, zz) ({:.4e}, {:.4e}, {:.4e}) → ({:.4e}, {:.4e}, {:.4e}) kg·m²",
                seg.name,
                tab.nodes.len(),
                names(
                    t.tanks
                        .iter()
                        .map(|&i| self.tanks[i].name.as_str())
                        .collect()
                ),
                tab.consumed_kg[tab.consumed_kg.len() - 1],
                first.mass_kg,
                last.mass_kg,
                first.cg_m.x,
                last.cg_m.x,
                first.inertia_kg_m2[(0, 0)],
                first.inertia_kg_m2[(1, 1)],
                first.inertia_kg_m2[(2, 2)],
                last.inertia_kg_m2[(0, 0)],
                last.inertia_kg_m2[(1, 1)],
                last.inertia_kg_m2[(2, 2)],
            );
        }
        let _ = writeln!(
            s,
            "engines   {} ({})",
            self.engines.len(),
            names(self.engines.iter().map(|x| x.name.as_str()).collect())
        );
        let _ = writeln!(
            s,
            "aero      {} ({})",
            self.aero.len(),
            names(self.aero.iter().map(|x| x.name.as_str()).collect())
        );
        let _ = writeln!(s, "joints    {}", self.joints.len());
        if let Some(net) = &self.network {
            let mut buses = Vec::new();
            if let Some(m) = &net.mil1553 {
                buses.push(format!(
                    "{} (MIL-STD-1553B, {} terminals, {} messages: {})",
                    m.name,
                    m.terminals.len(),
                    m.messages.len(),
                    names(m.messages.iter().map(|x| x.name.as_str()).collect())
                ));
            }
            if let Some(l) = &net.link458 {
                buses.push(format!(
                    "{} (458, {} bit/s, message {} of {} words)",
                    l.name, l.framing.baud, l.message.name, l.message.words
                ));
            }
            let _ = writeln!(s, "buses     {}", buses.join("; "));
        }
        let _ = writeln!(
            s,
            "sequence  {} events ({})",
            self.sequence.len(),
            names(self.sequence.iter().map(|x| x.name.as_str()).collect())
        );
        let steps = self.run_steps();
        let _ = write!(
            s,
            "steps     dt {} s, record every {} s, from {} s to {} s: {} steps{}",
            self.sim.dt_s,
            self.sim.record_interval_s,
            self.sim.start_s,
            self.sim.end_s,
            steps,
            if steps > crate::model::run::MAX_STEPS {
                format!(
                    " — more than the {} a run takes unless asked (--allow-long-run)",
                    crate::model::run::MAX_STEPS
                )
            } else {
                String::new()
            }
        );
        s
    }

    /// Physics steps from the start to the end time at the declared step (at most: an `end`
    /// event may come first).
    pub fn run_steps(&self) -> u64 {
        crate::model::run::step_count(self.sim.start_s, self.sim.end_s, self.sim.dt_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stack's inertia and centre of mass along the flows by a central difference of
    /// `stack_mass_properties` over ±eps seconds of draining: an independent route to the rates.
    fn differenced(
        v: &Vehicle,
        segments: &[usize],
        p: &[f64],
        flows: &[f64],
        eps: f64,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let at = |sign: f64| {
            let q: Vec<f64> = p
                .iter()
                .zip(flows)
                .map(|(p, f)| p + sign * f * eps)
                .collect();
            v.stack_mass_properties(segments, &q)
        };
        let (a, b) = (at(1.0), at(-1.0));
        (
            (a.inertia_kg_m2 - b.inertia_kg_m2) / (2.0 * eps),
            (a.cg_m - b.cg_m) / (2.0 * eps),
        )
    }

    #[test]
    fn closed_form_mass_rates_are_the_differenced_stack() {
        // The paper's stack on the pad, every tank draining at its own rate, and the upper
        // stack alone with one tank half full: the slug's moments are polynomials of degree 3
        // in its mass, so a central difference over ±1 ms errs by ε²·f'''/6 ≈ 1e-10 relative,
        // far below the 1e-7 asked; round-off of the difference is ~1e-16·|I|/ε.
        let v = Vehicle::paper().unwrap();
        let all: Vec<usize> = (0..v.segments.len()).collect();
        let p: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let flows: Vec<f64> = (0..v.tanks.len())
            .map(|i| -300.0 - 70.0 * i as f64)
            .collect();
        let upper: Vec<usize> = ["stage2", "payload"]
            .iter()
            .map(|n| v.segments.iter().position(|s| s.name == *n).unwrap())
            .collect();
        let half: Vec<f64> = p.iter().map(|p| p * 0.5).collect();
        for (segments, p) in [(&all[..], &p), (&upper[..], &half)] {
            let mp = v.stack_mass_properties(segments, p);
            let (m, c) = v.stack_mass_center(segments, p);
            assert!((m - mp.mass_kg).abs() < 1e-9 * m && (c - mp.cg_m).norm() < 1e-12);
            let (i_dot, c_dot) = v
                .stack_mass_rates(segments, p, &flows, mp.mass_kg, &mp.cg_m)
                .unwrap();
            let (i_ref, c_ref) = differenced(&v, segments, p, &flows, 1e-3);
            let scale = i_ref.norm();
            assert!(scale > 1e3, "{i_ref}");
            assert!((i_dot - i_ref).norm() < 1e-7 * scale, "{i_dot} vs {i_ref}");
            assert!(
                (c_dot - c_ref).norm() < 1e-7 * c_ref.norm() + 1e-12,
                "{c_dot} vs {c_ref}"
            );
        }
    }

    #[test]
    fn a_kept_stack_mass_is_the_stack_summed_again_and_the_parts_combined() {
        // A `StackMass` gathered once serves every load as one gathered for each (no load
        // leaves anything behind in it), and both agree with the parts combined pairwise
        // about their common centre of mass (`MassProperties::combine`), an independent
        // route, to rounding (1e-9 of the inertia's scale).
        let v = Vehicle::paper().unwrap();
        let n = v.segments.len();
        let mut sets: Vec<Vec<usize>> = vec![(0..n).collect(), vec![], vec![n - 2, n - 1]];
        sets.extend((0..n).map(|s| vec![s]));
        let full: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let loads = [
            full.clone(),
            full.iter().map(|p| p * 0.37).collect(),
            full.iter().map(|_| -5.0).collect(),
        ];
        for set in &sets {
            let kept = v.stack_mass(set);
            assert!(kept.describes(set) && (set.is_empty() || !kept.describes(&set[1..])));
            for p in &loads {
                let a = v.stack_mass_properties(set, p);
                let b = kept.properties(p);
                assert_eq!(a, b, "{set:?}");
                let mut parts = MassProperties::zero();
                for &s in set {
                    let origin = v.segments[s].origin_in_stack_m;
                    parts = parts.combine(&v.segments[s].dry.translated(&origin));
                    for t in v.tanks.iter().filter(|t| t.segment == s) {
                        let i = v.tanks.iter().position(|u| std::ptr::eq(u, t)).unwrap();
                        let slug = t.mass_properties(p[i].max(0.0)).translated(&origin);
                        parts = parts.combine(&slug);
                    }
                }
                let scale = 1.0 + parts.inertia_kg_m2.norm();
                assert!((a.mass_kg - parts.mass_kg).abs() <= 1e-9 * (1.0 + parts.mass_kg));
                assert!((a.cg_m - parts.cg_m).norm() < 1e-9, "{set:?}");
                assert!(
                    (a.inertia_kg_m2 - parts.inertia_kg_m2).norm() < 1e-9 * scale,
                    "{set:?}: {} vs {}",
                    a.inertia_kg_m2,
                    parts.inertia_kg_m2
                );
            }
        }
    }
}

//! The flight software: what runs in the vehicle's flight computer, in a room of its own.
//!
//! It sees the vehicle only through the messages of its interface ([`Interface`]): the decoded
//! payloads of the declared ICD messages it receives (IMU increments, the servos' measured
//! angles), the sequence's discretes (which events fired, and when), and its own clock. It
//! returns the messages it sends (swing-angle commands, the 458 frame's height, the RCS torque,
//! commands to fire declared events) and its telemetry (its navigated state, its attitude
//! errors), which the recorder and the event engine read. It never sees the truth.
//!
//! [`FlightSoftware`] is the shape every flight software meets: the built-in
//! ([`builtin::BuiltinFlightSoftware`]: navigation, guidance, control, allocation and its part
//! of the phase manager), one written in Python (the `rocketsim` module), or one in another
//! process over a socket ([`socket`]). The simulation runs one of them per computer cycle.
//!
//! - [`interface`]: the messages of a vehicle's flight software, by name and field, in their
//!   declared units.
//! - [`builtin`]: the built-in flight software.
//! - [`navigation`], [`guidance`], [`control`]: the laws it flies.

pub mod builtin;
pub mod control;
pub mod guidance;
pub mod interface;
pub mod navigation;
pub mod socket;

pub use builtin::BuiltinFlightSoftware;
pub use interface::{Direction, Field, Interface, Messages, Port, PortKind};

use crate::na::{UnitQuaternion, Vector3};

/// The navigated state a flight software reports: where it believes the mounting point of
/// the IMU it navigates on is, how fast it moves and how the body is turned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigatedState {
    /// The IMU (index into the vehicle's IMUs) whose mounting point the state is of.
    pub imu: usize,
    /// Position in L, m.
    pub r_m: Vector3<f64>,
    /// Inertial velocity in L, m/s.
    pub v_m_s: Vector3<f64>,
    /// Attitude: maps body components to L components.
    pub q: UnitQuaternion<f64>,
}

/// What a flight software reports of itself each cycle, for the recorder and the event
/// engine (a flight software that reports nothing leaves its columns NaN).
#[derive(Debug, Clone, PartialEq)]
pub struct Telemetry {
    /// Its navigated state, if it navigates.
    pub navigation: Option<NavigatedState>,
    /// Navigated minus commanded attitude (pitch, yaw, roll), rad.
    pub attitude_error_rad: [f64; 3],
    /// The yaw its lateral guidance adds to the programme, rad.
    pub lateral_yaw_rad: f64,
    /// Things it wants in the event log this cycle: (name, cause).
    pub notices: Vec<(String, String)>,
    /// It cannot go on: the run stops with this (name, cause), e.g. its navigation is lost.
    pub stop: Option<(String, String)>,
}

impl Default for Telemetry {
    fn default() -> Self {
        Telemetry {
            navigation: None,
            attitude_error_rad: [f64::NAN; 3],
            lateral_yaw_rad: f64::NAN,
            notices: Vec::new(),
            stop: None,
        }
    }
}

/// The ground's alignment of one IMU before lift-off, handed to the flight software at the
/// start of the run: the state of the IMU's mounting point as the ground knows it (the truth,
/// turned by the IMU's declared alignment error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    /// The IMU, index into the vehicle's IMUs.
    pub imu: usize,
    /// Position of its mounting point in L, m.
    pub r_m: Vector3<f64>,
    /// Its inertial velocity in L, m/s.
    pub v_m_s: Vector3<f64>,
    /// The body's attitude as aligned (body → L).
    pub q: UnitQuaternion<f64>,
}

/// Why a flight software could not go on: the run stops with `outcome` as its `stopped_by`
/// and the message as its cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct FswError {
    /// The named outcome: `flight_software_error`, or a socket's `flight_software_timeout`,
    /// `flight_software_closed`, `flight_software_protocol`.
    pub outcome: &'static str,
    /// What happened, for the user.
    pub message: String,
}

impl FswError {
    /// An error of the flight software itself (an exception, a bad message it sent).
    pub fn software(message: impl Into<String>) -> FswError {
        FswError {
            outcome: "flight_software_error",
            message: message.into(),
        }
    }
}

/// One flight software, run once per computer cycle by the simulation.
pub trait FlightSoftware: Send {
    /// Before the first cycle, at the run's start time `t_s`: the ground's alignment of each
    /// IMU on the vehicle in, what it reports of itself at the start into `telemetry`.
    fn start(
        &mut self,
        _t_s: f64,
        _alignment: &[Alignment],
        _telemetry: &mut Telemetry,
    ) -> Result<(), FswError> {
        Ok(())
    }

    /// One computer cycle at `t_s`: the messages `received` (the ports of the interface
    /// directed to the flight software that arrived this cycle) in, the messages to send and
    /// the telemetry into `out` (cleared before the call: a port left absent is not sent).
    fn cycle(&mut self, t_s: f64, received: &Messages, out: &mut Outbox) -> Result<(), FswError>;

    /// An attitude command from outside (pitch, yaw, roll in the launch frame, rad) that
    /// replaces the guidance programme until cleared with `None`, for a flight software that
    /// takes one; the error says why not.
    fn command_attitude(&mut self, _attitude_rad: Option<[f64; 3]>) -> Result<(), String> {
        Err("this flight software takes no attitude command from outside".into())
    }
}

/// What a flight software returns from a cycle: its messages and its telemetry.
#[derive(Debug, Clone, PartialEq)]
pub struct Outbox {
    /// The messages it sends (ports directed from the flight software).
    pub messages: Messages,
    /// Its telemetry.
    pub telemetry: Telemetry,
}

impl Outbox {
    /// An empty outbox for `interface`.
    pub fn new(interface: &Interface) -> Outbox {
        Outbox {
            messages: Messages::new(interface),
            telemetry: Telemetry::default(),
        }
    }

    /// Empties it for the next cycle (its buffers are kept).
    pub fn clear(&mut self) {
        self.messages.clear();
        self.telemetry.navigation = None;
        self.telemetry.attitude_error_rad = [f64::NAN; 3];
        self.telemetry.lateral_yaw_rad = f64::NAN;
        self.telemetry.notices.clear();
        self.telemetry.stop = None;
    }
}

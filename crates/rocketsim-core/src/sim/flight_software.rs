//! The flight software at work in a run: what reaches it each cycle (the IMUs' messages as
//! the bus delivered them, the servos' angles read back, the sequence's discretes), what it
//! sends (encoded into the ICD's words where a bus carries it), and what the run keeps of
//! its reports.

use super::avionics::Avionics;
use crate::error::Error;
use crate::forces::Config;
use crate::fsw::navigation::Strapdown;
use crate::fsw::{
    Alignment, Direction, FlightSoftware, FswError, Interface, Messages, Outbox, PortKind,
    Telemetry,
};
use crate::model::Vehicle;
use crate::model::network::MessageRef;
use crate::na::Vector3;
use crate::network::{ImuDelivery, Network};
use crate::parts::imu::Sensed;

/// A flight software at work: it, its interface, its messages of the cycle, the avionics
/// hardware it hears and drives, and what the run keeps of its reports.
pub(super) struct FlightWare {
    pub(super) software: Box<dyn FlightSoftware>,
    pub(super) interface: Interface,
    pub(super) avionics: Avionics,
    received: Messages,
    pub(super) out: Outbox,
    /// The events fired since its last cycle: (event index, time s).
    pub(super) heard: Vec<(usize, f64)>,
    /// Its last telemetry (notices and stop requests taken out).
    pub(super) telemetry: Telemetry,
    /// Per port, the words of its last message sent (the ICD's messages); per engine, the
    /// last command of an engine no bus carries (δy, δz, rad): what [`FlightWare::commanded`]
    /// reads.
    sent_words: Vec<Vec<u16>>,
    sent_direct: Vec<[f64; 2]>,
    /// Per engine, a command set from outside that replaces its own (δy, δz, rad).
    pub(super) gimbal_override: Vec<Option<[f64; 2]>>,
    /// Buffers a cycle reuses: the engines no bus carries and their commands, the servos'
    /// angles.
    direct: Vec<(usize, [f64; 2])>,
    measured: Vec<[f64; 2]>,
    /// The ports by role: each IMU's, the sequence's, the commands to fire events.
    imu_ports: Vec<usize>,
    sequence_port: usize,
    command_port: usize,
}

impl FlightWare {
    /// The flight software `software` of `v`, aligned by the ground on the true motion
    /// `truth` at the start (each IMU's mounting point, its attitude turned by the IMU's
    /// declared alignment error).
    pub(super) fn start(
        v: &Vehicle,
        seed: u64,
        interface: Interface,
        mut software: Box<dyn FlightSoftware>,
        truth: &Sensed,
    ) -> Result<FlightWare, Error> {
        let alignment: Vec<Alignment> = (0..v.imus.len())
            .map(|k| {
                let (r_m, v_m_s) = truth.point(&v.imu_mount_m(k));
                let q = Strapdown::aligned(
                    truth.t_s,
                    r_m,
                    v_m_s,
                    truth.q,
                    &v.imus[k].alignment_error_rad,
                )
                .q;
                Alignment {
                    imu: k,
                    r_m,
                    v_m_s,
                    q,
                }
            })
            .collect();
        let mut telemetry = Telemetry::default();
        software
            .start(truth.t_s, &alignment, &mut telemetry)
            .map_err(|e| Error::Run(format!("the flight software did not start: {e}")))?;
        Ok(FlightWare {
            received: Messages::new(&interface),
            out: Outbox::new(&interface),
            avionics: Avionics::new(v, seed),
            software,
            heard: Vec::new(),
            telemetry,
            sent_words: vec![Vec::new(); interface.ports.len()],
            sent_direct: vec![[0.0; 2]; v.engines.len()],
            gimbal_override: vec![None; v.engines.len()],
            direct: Vec::new(),
            measured: Vec::with_capacity(v.engines.len()),
            imu_ports: (0..v.imus.len())
                .map(|k| {
                    interface
                        .port_of(&PortKind::ImuIncrements(k))
                        .expect("every IMU has its port")
                })
                .collect(),
            sequence_port: interface
                .port_of(&PortKind::Sequence)
                .expect("every interface has its sequence"),
            command_port: interface
                .port_of(&PortKind::SequenceCommand)
                .expect("every interface has its sequence commands"),
            interface,
        })
    }

    /// What reaches the flight software at the cycle at `t`: the IMUs on the vehicle proper
    /// polled over the bus (in the schedule's order), the measured angles the last frame read
    /// back, and the events fired since its last cycle.
    pub(super) fn receive(&mut self, v: &Vehicle, cfg: &Config, t: f64, network: &mut Network) {
        let rx = &mut self.received;
        rx.clear();
        for k in 0..v.imus.len() {
            if !cfg.bodies[0].contains(&v.imus[k].segment) {
                continue;
            }
            let port = self.imu_ports[k];
            match network.imu(t, k, &mut self.avionics.imus[k]) {
                Some(ImuDelivery::Words(words)) => {
                    rx.words[port].clear();
                    rx.words[port].extend_from_slice(words);
                    decode(v, &self.interface, port, &mut *rx);
                }
                Some(ImuDelivery::Direct(inc)) => {
                    let values = rx.set(port);
                    values.clear();
                    values.extend(
                        [inc.dv_m_s, inc.dtheta_rad]
                            .iter()
                            .flat_map(|x| [x.x, x.y, x.z]),
                    );
                }
                None => {}
            }
        }
        for port in 0..self.interface.ports.len() {
            let p = &self.interface.ports[port];
            let PortKind::ServoMeasured(engines) = &p.kind else {
                continue;
            };
            match p.message {
                Some(MessageRef::Mil1553(i)) => {
                    if let Some(words) = network.take_read_back(i) {
                        rx.words[port].clear();
                        rx.words[port].extend_from_slice(words);
                        decode(v, &self.interface, port, &mut *rx);
                    }
                }
                Some(MessageRef::Link458) => {}
                // Read back without a bus: the angles as the servos hold them now.
                None => {
                    self.avionics.measured_into(&mut self.measured);
                    let values = rx.set(port);
                    values.clear();
                    values.extend(engines.iter().flat_map(|&e| self.measured[e]));
                }
            }
        }
        if !self.heard.is_empty() {
            let values = rx.set(self.sequence_port);
            for &(i, at) in &self.heard {
                if let Some(x) = values.get_mut(i) {
                    *x = at;
                }
            }
            self.heard.clear();
        }
    }

    /// The flight software's cycle at `t` on what reached it; its messages are checked
    /// against its interface (a message it cannot send, a field missing or not finite is its
    /// error).
    pub(super) fn run(&mut self, t: f64) -> Result<(), FswError> {
        self.out.clear();
        self.software.cycle(t, &self.received, &mut self.out)?;
        for (port, p) in self.interface.ports.iter().enumerate() {
            let Some(values) = self.out.messages.get(port) else {
                continue;
            };
            if p.direction == Direction::ToSoftware {
                return Err(FswError::software(format!(
                    "it sent `{}`, a message it receives, not one it sends",
                    p.name
                )));
            }
            if values.len() != p.fields.len() {
                return Err(FswError::software(format!(
                    "it sent `{}` with {} values; its fields are {} ({})",
                    p.name,
                    values.len(),
                    p.fields.len(),
                    field_names(&p.fields)
                )));
            }
            // A command to fire an event is a time, or NaN for none; every other value a
            // finite number.
            if p.kind != PortKind::SequenceCommand
                && let Some(k) = values.iter().position(|x| !x.is_finite())
            {
                return Err(FswError::software(format!(
                    "it sent `{}` with `{}` = {}: every value must be a finite number",
                    p.name, p.fields[k].name, values[k]
                )));
            }
        }
        let tel = &mut self.out.telemetry;
        if let Some(n) = &tel.navigation
            && !(n.r_m.iter().chain(n.v_m_s.iter()).all(|x| x.is_finite())
                && n.q.coords.iter().all(|x| x.is_finite()))
        {
            return Err(FswError::software(format!(
                "its navigated state is not finite: position {:?} m, velocity {:?} m/s",
                n.r_m.as_slice(),
                n.v_m_s.as_slice()
            )));
        }
        self.telemetry.navigation = tel.navigation;
        self.telemetry.attitude_error_rad = tel.attitude_error_rad;
        self.telemetry.lateral_yaw_rad = tel.lateral_yaw_rad;
        Ok(())
    }

    /// The events the flight software commanded this cycle: (event index, time to fire, s).
    pub(super) fn commanded_events(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.out
            .messages
            .get(self.command_port)
            .into_iter()
            .flat_map(|values| {
                values
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| !x.is_nan())
                    .map(|(i, x)| (i, *x))
            })
    }

    /// Its commands of the cycle at `t` go out: the swing angles (each engine's replaced by
    /// a command set from outside) encoded into the ICD's words where a bus carries them and
    /// sent by the bus controller, the others straight to their nozzles; the RCS torque to
    /// the thrusters. `on_vehicle` tells the engines still on the vehicle proper.
    pub(super) fn send(
        &mut self,
        v: &Vehicle,
        t: f64,
        network: &mut Network,
        on_vehicle: &dyn Fn(usize) -> bool,
    ) {
        self.direct.clear();
        let mut rcs = Vector3::zeros();
        for port in 0..self.interface.ports.len() {
            let p = &self.interface.ports[port];
            if !self.out.messages.present[port] {
                continue;
            }
            match &p.kind {
                PortKind::ServoCommands(engines) | PortKind::BoosterCommands(engines) => {
                    let first = usize::from(matches!(p.kind, PortKind::BoosterCommands(_)));
                    let values = &mut self.out.messages.values[port];
                    for (f, x) in p.fields.iter().zip(values.iter_mut()) {
                        if let Some((e, axis)) = angle_of(f.slot, first, engines)
                            && let Some(o) = self.gimbal_override[e]
                        {
                            *x = o[axis] / f.unit_si;
                        }
                    }
                    let decl = p
                        .message
                        .and_then(|m| v.network.as_ref()?.message(m))
                        .expect("an ICD port has its message");
                    let words = &mut self.out.messages.words[port];
                    decl.encode_field_values(values, words);
                    self.sent_words[port].clone_from(words);
                }
                PortKind::GimbalCommands(engines) => {
                    let values = &self.out.messages.values[port];
                    for (k, &e) in engines.iter().enumerate() {
                        let c =
                            self.gimbal_override[e].unwrap_or([values[2 * k], values[2 * k + 1]]);
                        self.sent_direct[e] = c;
                        self.direct.push((e, c));
                    }
                }
                PortKind::Rcs => {
                    let values = &self.out.messages.values[port];
                    rcs = Vector3::new(values[0], values[1], values[2]);
                }
                _ => {}
            }
        }
        self.avionics.command_rcs(rcs);
        let interface = &self.interface;
        let out = &self.out.messages;
        let sent = |m: MessageRef| -> Option<&[u16]> {
            let port = interface.ports.iter().position(|p| p.message == Some(m))?;
            out.present[port].then(|| out.words[port].as_slice())
        };
        self.avionics.measured_into(&mut self.measured);
        network.servo_commands(t, &sent, &self.direct, &self.measured, on_vehicle);
        self.avionics
            .receive_servo_commands(t, network.deliveries());
    }
}

impl FlightWare {
    /// Per engine, the swing angles (δy, δz, rad) its last messages commanded, as the words
    /// carried them (decoded only when asked: the recorder asks at its samples, not every
    /// cycle).
    pub(super) fn commanded(&self, v: &Vehicle) -> Vec<[f64; 2]> {
        let mut out = self.sent_direct.clone();
        let mut values = Vec::new();
        for (port, p) in self.interface.ports.iter().enumerate() {
            let (PortKind::ServoCommands(engines) | PortKind::BoosterCommands(engines)) = &p.kind
            else {
                continue;
            };
            let Some(decl) = p.message.and_then(|m| v.network.as_ref()?.message(m)) else {
                continue;
            };
            if self.sent_words[port].is_empty() {
                continue;
            }
            let first = usize::from(matches!(p.kind, PortKind::BoosterCommands(_)));
            decl.decode_field_values(&self.sent_words[port], &mut values);
            for (f, x) in p.fields.iter().zip(&values) {
                if let Some((e, axis)) = angle_of(f.slot, first, engines) {
                    out[e][axis] = x * f.unit_si;
                }
            }
        }
        out
    }
}

/// Decodes port `port`'s words into its values (declared units) and marks it there.
fn decode(v: &Vehicle, interface: &Interface, port: usize, rx: &mut Messages) {
    let Some(decl) = interface.ports[port]
        .message
        .and_then(|m| v.network.as_ref()?.message(m))
    else {
        return;
    };
    let words = std::mem::take(&mut rx.words[port]);
    decl.decode_field_values(&words, rx.set(port));
    rx.words[port] = words;
}

/// The engine and axis (0: δy, 1: δz) of payload slot `slot` of a swing-angle message whose
/// angles start at slot `first` (the 458 frame's height is its slot 0).
fn angle_of(slot: usize, first: usize, engines: &[usize]) -> Option<(usize, usize)> {
    let s = slot.checked_sub(first)?;
    engines.get(s / 2).map(|&e| (e, s % 2))
}

fn field_names(fields: &[crate::fsw::Field]) -> String {
    fields
        .iter()
        .map(|f| f.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

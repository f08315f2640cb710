//! The avionics network of a flight: the bus controller (the flight computer) running its
//! schedule on a dual-redundant MIL-STD-1553B bus, the remote terminals on it (IMUs, servo
//! controllers, the sequencer), the "458" link to the boosters' servo controllers, the faults
//! injected into them, and the record of every transfer.
//!
//! Every signal between the computer and the parts goes through [`Network`]: the IMU
//! increments, the swing-angle commands (and the measured angles read back), the sequencer's
//! discretes, the boosters' swing angles and the height. Values cross as the raw words of
//! their declared [`FixedPoint`] scaling, so the control loop feels a word's resolution and
//! saturation; a transfer takes its wire time and its outcome follows from the faults.
//!
//! A vehicle that declares no `[buses]` gets an *ideal* network: the same path, with no
//! quantisation, no wire time and nothing recorded.

use crate::bus::icd::{MessageDecl, PayloadKind};
use crate::bus::link458::{Frame, FrameReader};
use crate::bus::mil1553::{CommandWord, ModeCode, StatusWord, Timing, TransferFormat, Word};
use crate::bus::wire_time;
use crate::model::network::{
    BusRecord, BusStats, FaultDecl, FaultKind, LOST_AFTER_CYCLES, Link458Decl, MessageRef,
    Mil1553Decl, NetworkDecl, Role, TerminalDecl,
};
use crate::na::Vector3;
use crate::parts::imu::{Imu, ImuIncrements};

/// A swing-angle command as a servo controller received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoDelivery {
    /// When its last word or character arrived, s.
    pub time_s: f64,
    /// The engine.
    pub engine: usize,
    /// The commanded swing angles (δy, δz), rad, as the words carried them.
    pub angles_rad: [f64; 2],
}

/// What the computer receives of an IMU's poll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImuDelivery<'a> {
    /// The words of its declared message, as they crossed the bus.
    Words(&'a [u16]),
    /// The increments of an IMU on no bus, as they are.
    Direct(ImuIncrements),
}

/// What happened on the network that the flight must hear of.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkNotice {
    /// When, s.
    pub time_s: f64,
    /// Event name.
    pub name: String,
    /// Why.
    pub cause: String,
}

/// The network's running state.
#[derive(Debug, Clone)]
pub struct Network {
    /// Shared, so that a transfer can hold the declaration while it updates the state (a
    /// deep copy per transfer was a string-cloning allocation in every minor frame).
    decl: Option<std::sync::Arc<NetworkDecl>>,
    faults: Vec<(FaultDecl, bool)>,
    /// Minor frames started.
    frame: u64,
    /// Start of the current minor frame, s, and the bus time used in it, µs per bus.
    frame_start: f64,
    used_us: [f64; 3],
    /// The bus controller's time used in the current minor frame, µs: one controller, one
    /// timeline, whichever bus a transfer goes on (a retry on B waits for A's timeout).
    controller_us: f64,
    /// The controller's load summed over the finished minor frames, and its busiest frame.
    controller_load_sum: f64,
    controller_peak: f64,
    load_sum: [f64; 3],
    stats: [BusStats; 3],
    records: Vec<BusRecord>,
    /// Per terminal: consecutive cycles without a good transfer, and whether it is lost.
    failures: Vec<u32>,
    lost: Vec<bool>,
    /// Per IMU: counts not yet sent (the residue below one LSB and what saturation held back).
    residue: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Per 1553B message: the words of its last read-back of measured angles, and whether
    /// they have not been taken yet.
    read_back: Vec<Vec<u16>>,
    read_back_fresh: Vec<bool>,
    /// Per engine: the swing angles its servo controller last received, rad.
    servo_input: Vec<[f64; 2]>,
    /// The commands received and not yet taken by the servos.
    deliveries: Vec<ServoDelivery>,
    sequence_458: u8,
    /// The boosters' end of the 458 line: the byte stream resynchronised into frames (theirs
    /// alone, of the ICD's length), the sequence number of the last frame it took, and when
    /// the last character arrived.
    reader_458: FrameReader,
    last_sequence_458: Option<u8>,
    line_end_458: Option<f64>,
    notices: Vec<NetworkNotice>,
    recording: bool,
    /// Buffers every cycle reuses (a message allocates nothing): the values a message
    /// carries, its data words, what a receiver decoded from them, and which engines a bus
    /// carries.
    scratch: Scratch,
}

/// See [`Network`]'s `scratch`.
#[derive(Debug, Clone, Default)]
struct Scratch {
    values: Vec<f64>,
    words: Vec<u16>,
    decoded: Vec<f64>,
}

impl Network {
    /// The network of a vehicle (`decl` None: ideal) with its faults.
    pub fn new(
        decl: Option<&NetworkDecl>,
        faults: &[FaultDecl],
        n_imus: usize,
        n_engines: usize,
    ) -> Network {
        let nt = decl
            .and_then(|d| d.mil1553.as_ref())
            .map_or(0, |m| m.terminals.len());
        let n_messages = decl
            .and_then(|d| d.mil1553.as_ref())
            .map_or(0, |m| m.messages.len());
        let link = decl
            .and_then(|d| d.link458.as_ref())
            .map_or("458".to_string(), |l| l.name.clone());
        Network {
            decl: decl.cloned().map(std::sync::Arc::new),
            faults: faults.iter().map(|f| (f.clone(), false)).collect(),
            frame: 0,
            frame_start: f64::NAN,
            used_us: [0.0; 3],
            controller_us: 0.0,
            controller_load_sum: 0.0,
            controller_peak: 0.0,
            load_sum: [0.0; 3],
            stats: [
                BusStats {
                    bus: "A".into(),
                    ..BusStats::default()
                },
                BusStats {
                    bus: "B".into(),
                    ..BusStats::default()
                },
                BusStats {
                    bus: link,
                    ..BusStats::default()
                },
            ],
            records: Vec::new(),
            failures: vec![0; nt],
            lost: vec![false; nt],
            residue: vec![(Vector3::zeros(), Vector3::zeros()); n_imus],
            read_back: vec![Vec::new(); n_messages],
            read_back_fresh: vec![false; n_messages],
            servo_input: vec![[0.0; 2]; n_engines],
            deliveries: Vec::with_capacity(2 * n_engines),
            sequence_458: 0,
            reader_458: decl
                .and_then(|d| d.link458.as_ref())
                .map_or_else(FrameReader::new, |l| {
                    FrameReader::for_node(l.receiver(), l.framing.resync_idle_s())
                }),
            last_sequence_458: None,
            line_end_458: None,
            notices: Vec::new(),
            recording: true,
            scratch: Scratch::default(),
        }
    }

    /// Keep every transfer (`records`) or only the statistics.
    pub fn set_recording(&mut self, on: bool) {
        self.recording = on;
    }

    /// Keeps a transfer in time order (a 458 frame starts with the minor frame, while the
    /// 1553B traffic of that frame is already recorded; equal times keep their order).
    fn record(&mut self, r: BusRecord) {
        let at = self.records.partition_point(|x| x.time_s <= r.time_s);
        self.records.insert(at, r);
    }

    /// Whether a real bus is declared (else the network is ideal).
    pub fn is_ideal(&self) -> bool {
        self.decl.as_ref().is_none_or(|d| d.mil1553.is_none())
    }

    /// Every transfer so far.
    pub fn records(&self) -> &[BusRecord] {
        &self.records
    }

    /// Per bus (A, B, 458): transfers, errors, retries and load; then the bus controller's
    /// (`controller`): both 1553B buses' transfers, and its load, the share of each minor
    /// frame it is busy on either bus (one controller runs one message at a time).
    pub fn stats(&self) -> Vec<BusStats> {
        let mut s = self.stats.to_vec();
        let frames = self.frame.max(1) as f64;
        for (b, st) in s.iter_mut().enumerate() {
            st.mean_load = (self.load_sum[b] + self.current_load(b)) / frames;
            st.peak_load = st.peak_load.max(self.current_load(b));
        }
        let now = self.current_controller_load();
        s.push(BusStats {
            bus: "controller".into(),
            transfers: s[0].transfers + s[1].transfers,
            errors: s[0].errors + s[1].errors,
            retries: s[1].retries,
            peak_load: self.controller_peak.max(now),
            mean_load: (self.controller_load_sum + now) / frames,
        });
        s
    }

    fn current_controller_load(&self) -> f64 {
        self.mil()
            .map_or(0.0, |m| self.controller_us / (m.minor_frame_s * 1e6))
    }

    /// What the network has to report (lost terminals, failed commands), taken.
    pub fn take_notices(&mut self) -> Vec<NetworkNotice> {
        std::mem::take(&mut self.notices)
    }

    /// The swing angles each engine's servo controller last received, rad.
    pub fn servo_inputs(&self) -> &[[f64; 2]] {
        &self.servo_input
    }

    /// A swing-angle command reaches engine `e`'s servo controller at `time_s`.
    fn deliver(&mut self, time_s: f64, e: usize, angles_rad: [f64; 2]) {
        self.servo_input[e] = angles_rad;
        self.deliveries.push(ServoDelivery {
            time_s,
            engine: e,
            angles_rad,
        });
    }

    /// The commands the servo controllers received since the last call, in the order they
    /// arrived, each with its time: the servos take each from then (the wire's latency).
    pub fn deliveries(&mut self) -> std::vec::Drain<'_, ServoDelivery> {
        self.deliveries.drain(..)
    }

    /// Whether terminal `name` has been declared lost.
    pub fn terminal_lost(&self, name: &str) -> bool {
        self.terminal(name).is_some_and(|i| self.lost[i])
    }

    /// The terminal that carries IMU `k`, if any.
    pub fn imu_terminal(&self, k: usize) -> Option<&TerminalDecl> {
        self.mil()?
            .terminals
            .iter()
            .find(|t| t.role == Role::Imu(k))
    }

    fn mil(&self) -> Option<&Mil1553Decl> {
        self.decl.as_ref()?.mil1553.as_ref()
    }

    fn terminal(&self, name: &str) -> Option<usize> {
        self.mil()?.terminals.iter().position(|t| t.name == name)
    }

    fn current_load(&self, b: usize) -> f64 {
        match self.mil() {
            Some(m) => self.used_us[b] / (m.minor_frame_s * 1e6),
            None => 0.0,
        }
    }

    /// Starts the minor frame of the computer cycle at `t`.
    pub fn begin_frame(&mut self, t: f64) {
        if self.frame_start == t {
            return;
        }
        if self.frame_start.is_finite() {
            for b in 0..3 {
                let l = self.current_load(b);
                self.load_sum[b] += l;
                self.stats[b].peak_load = self.stats[b].peak_load.max(l);
            }
            let l = self.current_controller_load();
            self.controller_load_sum += l;
            self.controller_peak = self.controller_peak.max(l);
        }
        self.frame_start = t;
        self.used_us = [0.0; 3];
        self.controller_us = 0.0;
        self.frame += 1;
    }

    /// Whether message `msg` is due in the current minor frame.
    fn due(&self, msg: &MessageDecl) -> bool {
        let Some(m) = self.mil() else { return false };
        let n = (self.frame.saturating_sub(1) as usize) % m.minor_frames.max(1);
        msg.due_in(n)
    }

    /// An active fault of `kind` on `target` at `t`; one-shot kinds are consumed.
    fn fault(&mut self, target: &str, kind: FaultKind, t: f64) -> bool {
        let one_shot = !matches!(
            kind,
            FaultKind::NoResponse | FaultKind::Lost | FaultKind::Dead | FaultKind::IllegalCommand
        );
        for (f, used) in self.faults.iter_mut() {
            if f.target == target && f.kind == kind && t >= f.at_s && !*used {
                if one_shot {
                    *used = true;
                }
                return true;
            }
        }
        false
    }

    /// One 1553B message with terminal `i`, on bus A and, if it fails, retried on bus B:
    /// `data_out` the words the BC sends (BC→RT) or the words `rt_words` the RT sends
    /// (RT→BC). Returns, when a bus carried it, when its last data word ended, s (the
    /// receiver has the data from then: the words as they were sent, as only a clean transfer
    /// delivers); None when neither bus did.
    fn transfer(
        &mut self,
        t: f64,
        i: usize,
        subaddress: u8,
        data_out: Option<&[u16]>,
        rt_words: &[u16],
    ) -> Option<f64> {
        let decl = self.decl.clone()?;
        let m = decl.mil1553.as_ref()?;
        let term = &m.terminals[i];
        let name = term.name.as_str();
        let n = data_out.map_or(rt_words.len(), |d| d.len()).clamp(1, 32) as u8;
        let command = match data_out {
            Some(_) => CommandWord::new_receive(term.rt, subaddress, n),
            None => CommandWord::new_transmit(term.rt, subaddress, n),
        }
        .ok()?;
        // The format once per message (the standard's rules on the command); a message whose
        // words do not match its command's count is not sent.
        let format = TransferFormat::of(&command, None).ok()?;
        let words = data_out.unwrap_or(rt_words);
        if words.len() != usize::from(n) {
            return None;
        }
        let mut first = true;
        // A message of the schedule goes where the controller's traffic in the frame has got
        // to; one the sequence asks for outside the computer's cycle goes when it is asked
        // for. Either way its retry follows its first try on the same timeline.
        let in_frame = self.frame_start.is_finite() && t == self.frame_start;
        let mut elapsed_us = if in_frame { self.controller_us } else { 0.0 };
        // A status word with message error in answer to a command is the answer to an illegal
        // command, and the same command is as illegal on the other bus: decided once for the
        // message, so its retry on B is refused too.
        let illegal = self.fault(name, FaultKind::IllegalCommand, t)
            || self.fault(name, FaultKind::MessageError, t);
        for b in 0..2 {
            let bus_name = if b == 0 { "bus-a" } else { "bus-b" };
            let start = wire_time(t, elapsed_us);
            let mut status = StatusWord::clear(term.rt);
            let outcome = if self.fault(bus_name, FaultKind::Lost, t) {
                "bus-lost"
            } else if self.fault(name, FaultKind::NoResponse, t) {
                "no-response"
            } else if illegal {
                status.message_error = true;
                "message-error"
            } else if self.fault(name, FaultKind::Parity, t) {
                "parity-error"
            } else {
                "ok"
            };
            let receive = data_out.is_some();
            // What an RT does by the standard: a data word it receives with a parity error
            // makes it suppress its status word, so the controller hears nothing; asked to
            // transmit after a message error, it sends its status word alone, without data.
            let silent = matches!(outcome, "bus-lost" | "no-response")
                || (outcome == "parity-error" && receive);
            let status_only = outcome == "message-error" && !receive;
            // The wire: a silence costs what the controller sent (the command, and its data)
            // plus the timeout, on a lost bus too; a status alone its command, the response
            // and the status word.
            let timing = &m.timing;
            let us = if silent {
                timing.no_response_us(if receive { 1 + words.len() } else { 1 })
            } else if status_only {
                timing.status_only_us()
            } else {
                format.duration_us(words.len(), timing)
            };
            // (An aperiodic message takes the slot the schedule check reserves for it; only
            // the schedule's traffic counts in the frame's load.)
            elapsed_us += us;
            if in_frame {
                self.used_us[b] += us;
                self.controller_us = elapsed_us;
            }
            self.stats[b].transfers += 1;
            if !first {
                self.stats[b].retries += 1;
            }
            first = false;
            let status_word = if silent {
                None
            } else {
                status.encode().ok().map(|w| w.bits)
            };
            if self.recording {
                // The data words that crossed: the controller's always (it sent them); the
                // RT's only when it answered with them. As they arrived: a parity error is a
                // bit flipped on the wire (one flipped bit is what odd parity catches), here
                // the lowest of the middle word.
                let mut crossed = if receive || !(silent || status_only) {
                    words.to_vec()
                } else {
                    Vec::new()
                };
                if outcome == "parity-error" {
                    let k = crossed.len() / 2;
                    if let Some(w) = crossed.get_mut(k) {
                        *w ^= 1;
                    }
                }
                self.record(BusRecord {
                    time_s: start,
                    bus: if b == 0 { "A".into() } else { "B".into() },
                    command_word: command.encode().map_or(0, |w| w.bits),
                    status_word,
                    data_words: crossed,
                    outcome,
                });
            }
            // Only a clean transfer delivers: a parity error in a word the RT sent fails the
            // controller's check of that word (and one in a word it received, the RT's), and
            // a status word with message error says the RT refused the message.
            let good = outcome == "ok"
                && status_word
                    .and_then(|s| StatusWord::decode(Word::command_status(s)).ok())
                    .is_some_and(|s| !s.message_error && s.rt == term.rt);
            if good {
                self.failures[i] = 0;
                return Some(wire_time(
                    start,
                    m.timing.data_end_us(!receive, words.len()),
                ));
            }
            self.stats[b].errors += 1;
            if silent && receive {
                elapsed_us =
                    self.status_inquiry(t, b, term.rt, outcome, elapsed_us, in_frame, &m.timing);
            }
        }
        self.failures[i] += 1;
        if self.failures[i] >= LOST_AFTER_CYCLES && !self.lost[i] {
            self.lost[i] = true;
            self.notices.push(NetworkNotice {
                time_s: t,
                name: format!("{name}_lost"),
                cause: format!(
                    "remote terminal {name} (RT {}) failed on both buses for {LOST_AFTER_CYCLES} cycles: the computer flags it",
                    term.rt
                ),
            });
        }
        None
    }

    /// After a silent BC→RT message on bus `b`, the controller asks the RT for its status
    /// word (mode code 2, transmit status word), on the same bus, before it retries on the
    /// other: an RT that refused a data word suppressed its status, and answers now with its
    /// message-error bit set; a silent RT or a lost bus stays silent (`outcome` of the
    /// message). Returns the controller's time used in the frame, µs.
    #[allow(clippy::too_many_arguments)]
    fn status_inquiry(
        &mut self,
        t: f64,
        b: usize,
        rt: u8,
        outcome: &'static str,
        mut elapsed_us: f64,
        in_frame: bool,
        timing: &Timing,
    ) -> f64 {
        let Ok(command) = CommandWord::mode(rt, true, ModeCode::TransmitStatusWord) else {
            return elapsed_us;
        };
        let start = wire_time(t, elapsed_us);
        let answered = outcome == "parity-error";
        let us = if answered {
            timing.status_only_us()
        } else {
            timing.no_response_us(1)
        };
        elapsed_us += us;
        if in_frame {
            self.used_us[b] += us;
            self.controller_us = elapsed_us;
        }
        self.stats[b].transfers += 1;
        if self.recording {
            let mut status = StatusWord::clear(rt);
            status.message_error = true;
            self.record(BusRecord {
                time_s: start,
                bus: if b == 0 { "A".into() } else { "B".into() },
                command_word: command.encode().map_or(0, |w| w.bits),
                status_word: answered
                    .then(|| status.encode().ok().map(|w| w.bits))
                    .flatten(),
                data_words: Vec::new(),
                outcome: if answered { "message-error" } else { outcome },
            });
        }
        elapsed_us
    }

    /// The bus controller polls IMU `k` (if it is due): its increments are taken from the
    /// IMU's accumulators only when a transfer carries them (a failed poll leaves them to the
    /// next). Returns what the computer receives: the message's words as they crossed, or,
    /// for an IMU on no bus, its increments themselves.
    pub fn imu(&mut self, t: f64, k: usize, imu: &mut Imu) -> Option<ImuDelivery<'_>> {
        let Some(decl) = self.decl.clone() else {
            return Some(ImuDelivery::Direct(imu.read()));
        };
        let Some(i) = decl
            .mil1553
            .as_ref()
            .and_then(|m| m.terminals.iter().position(|t| t.role == Role::Imu(k)))
        else {
            return Some(ImuDelivery::Direct(imu.read()));
        };
        let Some(msg) = decl
            .mil1553
            .as_ref()
            .and_then(|m| m.message(i, PayloadKind::ImuIncrements))
        else {
            return Some(ImuDelivery::Direct(imu.read()));
        };
        if !self.due(msg) {
            return None;
        }
        // The RT accumulates: what it could not send (below one count, held back by
        // saturation, or on a failed poll) goes out with the next poll.
        let inc = imu.read();
        let (mut dv, mut dth) = self.residue[k];
        dv += inc.dv_m_s;
        dth += inc.dtheta_rad;
        let values = [dv.x, dv.y, dv.z, dth.x, dth.y, dth.z];
        let mut sc = std::mem::take(&mut self.scratch);
        msg.encode_into(&values, &mut sc.words);
        // What the words carry is what the computer receives, when they cross.
        msg.decode_into(&sc.words, values.len(), &mut sc.decoded);
        let delivered = self
            .transfer(t, i, msg.subaddress, None, &sc.words)
            .is_some();
        if delivered {
            let got = &sc.decoded;
            self.residue[k] = (dv - vec3(&got[0..3]), dth - vec3(&got[3..6]));
        } else {
            self.residue[k] = (dv, dth);
        }
        self.scratch = sc;
        delivered.then_some(ImuDelivery::Words(&self.scratch.words))
    }

    /// The words of the last frame's read-back of the servo controllers' measured angles
    /// (the 1553B message of index `message`), if a transfer carried them since they were
    /// last taken.
    pub fn take_read_back(&mut self, message: usize) -> Option<&[u16]> {
        let fresh = self.read_back_fresh.get_mut(message)?;
        std::mem::take(fresh).then(|| self.read_back[message].as_slice())
    }

    /// The bus controller sends the flight software's swing-angle commands: `sent` gives the
    /// words the flight software sent of each declared message (servo controllers' commands,
    /// the 458 frame), `direct` the commands (engine, δy, δz in rad) of engines no bus
    /// carries, which their nozzles take at once. It reads back the measured angles
    /// (`measured`, per engine) for the flight software's next cycle. An engine's servo input
    /// changes only when a message carried its command; nothing goes on the 458 link once
    /// none of its engines is on the vehicle (`on_vehicle` of an engine's index).
    pub fn servo_commands<'s>(
        &mut self,
        t: f64,
        sent: &'s dyn Fn(MessageRef) -> Option<&'s [u16]>,
        direct: &[(usize, [f64; 2])],
        measured: &[[f64; 2]],
        on_vehicle: &dyn Fn(usize) -> bool,
    ) {
        for &(e, c) in direct {
            self.deliver(t, e, c);
        }
        let Some(decl) = self.decl.clone() else {
            return;
        };
        let mut sc = std::mem::take(&mut self.scratch);
        if let Some(m) = &decl.mil1553 {
            for (i, term) in m.terminals.iter().enumerate() {
                let Role::Servo(engines) = &term.role else {
                    continue;
                };
                if let Some(k) = m.message_index(i, PayloadKind::ServoCommands)
                    && self.due(&m.messages[k])
                    && let Some(words) = sent(MessageRef::Mil1553(k))
                {
                    let msg = &m.messages[k];
                    if let Some(at_s) = self.transfer(t, i, msg.subaddress, Some(words), &[]) {
                        msg.decode_into(words, 2 * engines.len(), &mut sc.decoded);
                        for (&e, w) in engines.iter().zip(sc.decoded.chunks(2)) {
                            self.deliver(at_s, e, [w[0], w[1]]);
                        }
                    }
                }
                if let Some(k) = m.message_index(i, PayloadKind::ServoMeasured)
                    && self.due(&m.messages[k])
                {
                    let msg = &m.messages[k];
                    sc.values.clear();
                    sc.values.extend(engines.iter().flat_map(|&e| measured[e]));
                    msg.encode_into(&sc.values, &mut sc.words);
                    if self
                        .transfer(t, i, msg.subaddress, None, &sc.words)
                        .is_some()
                    {
                        self.read_back[k].clone_from(&sc.words);
                        self.read_back_fresh[k] = true;
                    }
                }
            }
        }
        if let Some(l) = &decl.link458
            && let Some(words) = sent(MessageRef::Link458)
        {
            // Separated, the boosters are no longer at the line's end: nothing is sent.
            if l.engines.iter().any(|&e| on_vehicle(e)) {
                self.link458(t, l, words, &mut sc);
            }
        }
        self.scratch = sc;
    }

    /// One 458 frame of the words `words` the flight software sent: the height (unsigned)
    /// and each carried engine's two swing angles.
    fn link458(&mut self, t: f64, l: &Link458Decl, words: &[u16], sc: &mut Scratch) {
        let msg = &l.message;
        let n_slots = 1 + 2 * l.engines.len();
        sc.words.clear();
        sc.words.extend_from_slice(words);
        let payload: Vec<u8> = sc.words.iter().flat_map(|w| w.to_be_bytes()).collect();
        let frame = Frame {
            source: l.source,
            destination: l.destination,
            id: msg.subaddress,
            sequence: self.sequence_458,
            payload,
        };
        self.sequence_458 = self.sequence_458.wrapping_add(1);
        let Ok(mut bytes) = frame.encode() else {
            return;
        };
        // A flipped bit on a line with parity: the receiving UART's parity check flags that
        // character, and the boosters refuse the frame for it (its CRC would too).
        let mut parity_error = false;
        if self.fault(&l.name, FaultKind::Corrupt, t) {
            // One flipped bit in the middle of the payload.
            let k = bytes.len() / 2;
            bytes[k] ^= 0x10;
            parity_error = l.framing.parity != crate::bus::Parity::None;
        }
        if self.fault(&l.name, FaultKind::Drop, t) {
            // One character lost on the line, in the middle of the frame.
            bytes.remove(bytes.len() / 2);
        }
        if self.fault(&l.name, FaultKind::Insert, t) {
            // One spurious character in the middle of the frame.
            bytes.insert(bytes.len() / 2, 0x5A);
        }
        // A character with a framing error crossed the line (the record and the wire time
        // have it); the receiver discards it.
        let mut received = None;
        if self.fault(&l.name, FaultKind::Framing, t) {
            let mut r = bytes.clone();
            r.remove(r.len() / 2);
            received = Some(r);
        }
        let dead = self.fault(&l.name, FaultKind::Dead, t);
        self.stats[2].transfers += 1;
        // The link's latency: every character with its start, parity and stop bits.
        self.used_us[2] += l.framing.transmit_time_s(bytes.len()) * 1e6;
        // The boosters' end reads the line as a byte stream and resynchronises on it: it takes
        // only frames to its address, of the ICD's length, and a frame cut short is dropped
        // when the line goes idle after it, so a lost or corrupted byte costs its frame alone.
        // The boosters have a frame when its last character has arrived.
        let arrived_s = wire_time(t, l.framing.transmit_time_s(bytes.len()) * 1e6);
        let mut outcome = if dead { "line-dead" } else { "incomplete" };
        let mut refused = false;
        if !dead {
            // The line idle since the last frame's last character: the receiver drops what it
            // still holds (not whole) and takes this frame's first bytes as a fresh start.
            if let Some(end) = self.line_end_458.replace(arrived_s) {
                let _ = self.reader_458.idle(wire_time(t, 0.0) - end);
            }
            self.reader_458.push(received.as_deref().unwrap_or(&bytes));
            while let Some(read) = self.reader_458.next_frame() {
                match read {
                    Ok(rx)
                        if rx.id == msg.subaddress && rx.payload.len() == frame.payload.len() =>
                    {
                        sc.words.clear();
                        sc.words.extend(
                            rx.payload.chunks(2).map(|b| {
                                u16::from_be_bytes([b[0], b.get(1).copied().unwrap_or(0)])
                            }),
                        );
                        msg.decode_into(&sc.words, n_slots, &mut sc.decoded);
                        let got = &sc.decoded;
                        for (n, &e) in l.engines.iter().enumerate() {
                            self.deliver(arrived_s, e, [got[1 + 2 * n], got[2 + 2 * n]]);
                        }
                        if rx.sequence == frame.sequence {
                            outcome = "ok";
                        }
                        // Frames are numbered: a jump says how many never arrived (a frame
                        // older than the last, a jump of more than half the count, is late,
                        // not a gap).
                        if let Some(last) = self.last_sequence_458 {
                            let missing = rx.sequence.wrapping_sub(last).wrapping_sub(1);
                            if missing != 0 && missing < 128 {
                                self.notices.push(NetworkNotice {
                                    time_s: t,
                                    name: format!("{}_sequence_gap", l.name),
                                    cause: format!(
                                        "the boosters took frame {} after frame {last}: {missing} frame(s) never arrived",
                                        rx.sequence
                                    ),
                                });
                            }
                        }
                        self.last_sequence_458 = Some(rx.sequence);
                    }
                    // Another node's message.
                    Ok(_) => {}
                    Err(_) => refused = true,
                }
            }
        }
        // Not decoded: refused by its CRC, or still held as not whole.
        if outcome == "incomplete" && refused {
            outcome = if parity_error {
                "parity-error"
            } else {
                "crc-error"
            };
        }
        if outcome == "incomplete" && received.is_some() {
            outcome = "framing-error";
        }
        if outcome != "ok" {
            self.stats[2].errors += 1;
        }
        if !self.recording {
            return;
        }
        self.record(BusRecord {
            time_s: wire_time(t, 0.0),
            bus: l.name.clone(),
            command_word: u16::from(l.source) << 8 | u16::from(l.destination),
            status_word: None,
            data_words: bytes.iter().map(|&b| u16::from(b)).collect(),
            outcome,
        });
    }

    /// The sequencer's discretes for event number `event` with `actions` bits (1 ignite,
    /// 2 cut-off, 4 release, 8 separate): true when a bus delivered them (always, without a
    /// sequencer terminal).
    pub fn sequencer(&mut self, t: f64, event: usize, actions: u16) -> bool {
        let Some((i, msg)) = self.mil().and_then(|m| {
            let i = m
                .terminals
                .iter()
                .position(|term| term.role == Role::Sequencer)?;
            Some((i, m.message(i, PayloadKind::Sequencer)?.clone()))
        }) else {
            return true;
        };
        let words = msg.encode(&[event as f64, f64::from(actions)]);
        self.transfer(t, i, msg.subaddress, Some(&words), &[])
            .is_some()
    }
}

fn vec3(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

//! The declared avionics network: the 1553B bus, its terminals and their messages, the 458
//! link, the faults injected into them, and what a transfer leaves in the record. The running
//! bus controller is `crate::network`; the codecs are `crate::bus`.

use crate::bus::icd::{MessageDecl, PayloadKind};
use crate::bus::link458::LinkFraming;
use crate::bus::mil1553::{CommandWord, Timing, TransferFormat};
use crate::bus::scaling::FixedPoint;

/// Subaddress of the IMU increments (RT→BC) when no message is declared.
pub const SA_IMU: u8 = 1;
/// Subaddress of the swing-angle commands (BC→RT) when no message is declared.
pub const SA_SERVO_COMMAND: u8 = 2;
/// Subaddress of the measured swing angles (RT→BC) when no message is declared.
pub const SA_SERVO_MEASURED: u8 = 3;
/// Subaddress of the sequencer's discretes (BC→RT) when no message is declared.
pub const SA_SEQUENCER: u8 = 4;
/// 458 message id of the boosters' swing angles and the height when no message is declared.
pub const ID_BOOSTER_COMMAND: u8 = 1;
/// Consecutive failed cycles after which the computer declares a terminal lost.
pub const LOST_AFTER_CYCLES: u32 = 3;

/// The declared network (resolved from `[buses]`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NetworkDecl {
    /// The 1553B bus, if declared.
    pub mil1553: Option<Mil1553Decl>,
    /// The 458 link, if declared.
    pub link458: Option<Link458Decl>,
}

/// One declared message of the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum MessageRef {
    /// The 1553B bus's message of this index ([`Mil1553Decl::messages`]).
    Mil1553(usize),
    /// The 458 link's message.
    Link458,
}

impl NetworkDecl {
    /// The declaration of message `m`.
    pub fn message(&self, m: MessageRef) -> Option<&MessageDecl> {
        match m {
            MessageRef::Mil1553(i) => self.mil1553.as_ref()?.messages.get(i),
            MessageRef::Link458 => self.link458.as_ref().map(|l| &l.message),
        }
    }
}

/// The 1553B bus: its timing and its terminals; the schedule is one slot per terminal
/// message in each minor frame the terminal is due (a minor frame is one computer cycle).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mil1553Decl {
    /// Its name in `[buses]` (the recorder's channel name).
    pub name: String,
    /// Wire timing, µs.
    pub timing: Timing,
    /// Minor frames in a major frame.
    pub minor_frames: usize,
    /// Minor frame, s (the computer cycle).
    pub minor_frame_s: f64,
    /// The remote terminals, in schedule order.
    pub terminals: Vec<TerminalDecl>,
    /// The messages: per terminal in schedule order, what its role exchanges (an IMU its
    /// increments; a servo controller its commands then its measured angles; the sequencer
    /// its discretes).
    pub messages: Vec<MessageDecl>,
}

impl Mil1553Decl {
    /// Terminal `terminal`'s message of `kind`.
    pub fn message(&self, terminal: usize, kind: PayloadKind) -> Option<&MessageDecl> {
        self.messages
            .iter()
            .find(|m| m.terminal == terminal && m.kind == kind)
    }

    /// The index of terminal `terminal`'s message of `kind`.
    pub fn message_index(&self, terminal: usize, kind: PayloadKind) -> Option<usize> {
        self.messages
            .iter()
            .position(|m| m.terminal == terminal && m.kind == kind)
    }

    /// The message a command word addresses: its RT, subaddress and direction.
    pub fn message_of_command(&self, command: u16) -> Option<&MessageDecl> {
        let rt = (command >> 11) as u8;
        let transmit = command & 0x0400 != 0;
        let sa = ((command >> 5) & 0x1F) as u8;
        self.messages.iter().find(|m| {
            self.terminals.get(m.terminal).is_some_and(|t| t.rt == rt)
                && m.subaddress == sa
                && m.kind.rt_transmits() == transmit
        })
    }
}

/// A remote terminal and when the bus controller polls it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TerminalDecl {
    /// Name (what `--fault NAME:KIND@T` names).
    pub name: String,
    /// RT address, 0..=30.
    pub rt: u8,
    /// What it is.
    pub role: Role,
    /// Polled every `every` minor frames...
    pub every: usize,
    /// ...starting with minor frame `offset`.
    pub offset: usize,
}

impl TerminalDecl {
    /// Whether the bus controller polls it in minor frame `n` of the major frame.
    pub fn due_in(&self, n: usize) -> bool {
        n >= self.offset && (n - self.offset).is_multiple_of(self.every.max(1))
    }
}

/// What a terminal carries.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Role {
    /// IMU `k`: its Δv and Δθ counts (six data words).
    Imu(usize),
    /// A servo controller of these engines: two command words per engine in, two measured
    /// words per engine out.
    Servo(Vec<usize>),
    /// The sequencer (and the engine controllers behind it): ignition, cut-off, release and
    /// separation commands as discretes, sent when the sequence commands them.
    Sequencer,
}

/// The 458 link from the computer to the boosters' servo controllers.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Link458Decl {
    /// Name (what `--fault NAME:corrupt@T` names).
    pub name: String,
    /// Asynchronous framing and bit rate.
    pub framing: LinkFraming,
    /// Node addresses.
    pub source: u8,
    /// Node addresses.
    pub destination: u8,
    /// The engines whose swing angles it carries.
    pub engines: Vec<usize>,
    /// The frame's payload: the height and the carried engines' swing angles.
    pub message: MessageDecl,
}

impl Link458Decl {
    /// The payload length of its frames, bytes: the message's words, big-endian.
    pub fn payload_len(&self) -> usize {
        2 * self.message.words
    }

    /// What the boosters' receiver takes: frames to its address, of the message's length.
    pub fn receiver(&self) -> crate::bus::link458::NodeFilter {
        crate::bus::link458::NodeFilter {
            destination: self.destination,
            payload_len: self.payload_len(),
        }
    }
}

/// The fixed-point scaling of every quantity on the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaling {
    /// Velocity increment, m/s per count.
    pub delta_v: FixedPoint,
    /// Angle increment, rad per count.
    pub delta_theta: FixedPoint,
    /// Swing angle, rad per count.
    pub gimbal: FixedPoint,
    /// Height above the ellipsoid, m per count.
    pub height: FixedPoint,
}

/// A fault injected from a time on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FaultDecl {
    /// A terminal's name, `bus-a`/`bus-b`, or the 458 link's name.
    pub target: String,
    /// What goes wrong.
    pub kind: FaultKind,
    /// From when, s.
    pub at_s: f64,
}

/// The kinds of fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FaultKind {
    /// The terminal stops answering (for good).
    NoResponse,
    /// One word of the terminal's next transfer arrives with a parity error.
    Parity,
    /// The terminal's next message is one it holds illegal: it answers with its status word,
    /// message-error bit set, on whichever bus the command comes (the retry on the other bus
    /// too), and takes no data / sends none.
    MessageError,
    /// The whole bus is lost (for good).
    Lost,
    /// The next 458 frame has a flipped bit (caught by the character's parity check where
    /// the line has parity, else by the frame's CRC).
    Corrupt,
    /// One byte of the next 458 frame is lost on the line.
    Drop,
    /// A spurious byte appears in the middle of the next 458 frame (a glitch read as a
    /// character).
    Insert,
    /// The 458 line is dead (for good): nothing reaches the boosters.
    Dead,
    /// One character of the next 458 frame arrives with a framing error (no stop bit where
    /// one is due): it crossed the line, and the boosters' receiver discards it.
    Framing,
    /// The terminal holds every command illegal from then on (for good, as an RT whose
    /// illegal-command table went wrong): each message is answered with message error on
    /// both buses, and after three cycles the computer flags the terminal lost.
    IllegalCommand,
}

impl FaultKind {
    /// The names `--fault` and the vehicle file use, in the order of the variants (`kind as
    /// usize` indexes it).
    pub const NAMES: [&'static str; 10] = [
        "no-response",
        "parity",
        "message-error",
        "lost",
        "corrupt",
        "drop",
        "insert",
        "dead",
        "framing",
        "illegal-command",
    ];

    /// From its name.
    pub fn parse(s: &str) -> Option<FaultKind> {
        Some(match s {
            "no-response" => FaultKind::NoResponse,
            "parity" => FaultKind::Parity,
            "message-error" => FaultKind::MessageError,
            "lost" => FaultKind::Lost,
            "corrupt" => FaultKind::Corrupt,
            "drop" => FaultKind::Drop,
            "dead" => FaultKind::Dead,
            "insert" => FaultKind::Insert,
            "framing" => FaultKind::Framing,
            "illegal-command" => FaultKind::IllegalCommand,
            _ => return None,
        })
    }
}

/// Parses `TERMINAL:KIND@TIME_S` (the CLI's `--fault`).
pub fn parse_fault(s: &str) -> Result<FaultDecl, String> {
    let bad = || {
        format!(
            "`{s}`: a fault is TERMINAL:KIND@TIME_S, KIND one of {} (e.g. imu1:no-response@40)",
            FaultKind::NAMES.join(", ")
        )
    };
    let (target, rest) = s.split_once(':').ok_or_else(bad)?;
    let (kind, at) = rest.split_once('@').ok_or_else(bad)?;
    let kind = FaultKind::parse(kind).ok_or_else(bad)?;
    let at_s: f64 = at.parse().map_err(|_| bad())?;
    if target.is_empty() || !at_s.is_finite() {
        return Err(bad());
    }
    Ok(FaultDecl {
        target: target.to_string(),
        kind,
        at_s,
    })
}

/// One transfer as the recorder keeps it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BusRecord {
    /// Start of the transfer on the wire, s.
    pub time_s: f64,
    /// `A`, `B`, or the 458 link's name.
    pub bus: String,
    /// The command word (1553B), or source << 8 | destination (458).
    pub command_word: u16,
    /// The status word received, if any.
    pub status_word: Option<u16>,
    /// Data words (1553B) or payload bytes (458).
    pub data_words: Vec<u16>,
    /// `ok`, `no-response`, `parity-error`, `message-error`, `bus-lost` (1553B);
    /// `parity-error` (a character failed its parity check: the boosters refused the frame),
    /// `crc-error` (the boosters refused the frame), `incomplete` (bytes lost on the line: the
    /// frame is not whole), `framing-error` (a character discarded by the receiver for its
    /// framing: the frame is not whole), `line-dead` (458).
    pub outcome: &'static str,
}

/// Every [`BusRecord::outcome`].
pub const BUS_OUTCOMES: [&str; 9] = [
    "ok",
    "no-response",
    "parity-error",
    "message-error",
    "bus-lost",
    "crc-error",
    "incomplete",
    "framing-error",
    "line-dead",
];

/// A [`BusRecord`] as stored: its outcome a string, read back as the one of
/// [`BUS_OUTCOMES`] it names.
#[derive(serde::Deserialize)]
struct StoredBusRecord {
    time_s: f64,
    bus: String,
    command_word: u16,
    status_word: Option<u16>,
    data_words: Vec<u16>,
    outcome: String,
}

// By hand: a derived impl would borrow the `&'static str` from the input.
impl<'de> serde::Deserialize<'de> for BusRecord {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        StoredBusRecord::deserialize(d)?
            .try_into()
            .map_err(serde::de::Error::custom)
    }
}

impl TryFrom<StoredBusRecord> for BusRecord {
    type Error = String;
    fn try_from(r: StoredBusRecord) -> Result<Self, String> {
        let outcome = BUS_OUTCOMES
            .iter()
            .find(|o| **o == r.outcome)
            .copied()
            .ok_or_else(|| format!("unknown bus outcome `{}`", r.outcome))?;
        Ok(BusRecord {
            time_s: r.time_s,
            bus: r.bus,
            command_word: r.command_word,
            status_word: r.status_word,
            data_words: r.data_words,
            outcome,
        })
    }
}

/// Per bus, what the summary reports.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BusStats {
    /// Bus name.
    pub bus: String,
    /// Transfers tried.
    pub transfers: u64,
    /// Transfers that failed.
    pub errors: u64,
    /// Retries on the other bus (counted on the bus retried on).
    pub retries: u64,
    /// Busiest minor frame, fraction of its length.
    pub peak_load: f64,
    /// Mean over the minor frames, fraction.
    pub mean_load: f64,
}

impl Mil1553Decl {
    /// Wire time of one minor frame's scheduled messages without faults, µs, per minor frame
    /// (for the schedule check), and the first terminal whose slot ends past the frame.
    pub fn schedule_check(&self) -> Result<Vec<f64>, (String, f64)> {
        let m = self;
        let mut out = Vec::new();
        for n in 0..m.minor_frames.max(1) {
            let mut used = 0.0;
            // The schedule's polls in order, then the slot reserved for the sequence's
            // commands.
            let order = m
                .terminals
                .iter()
                .filter(|t| t.role != Role::Sequencer)
                .chain(m.terminals.iter().filter(|t| t.role == Role::Sequencer));
            for t in order {
                let i = m
                    .terminals
                    .iter()
                    .position(|x| x.name == t.name)
                    .unwrap_or(0);
                for msg in m.messages.iter().filter(|msg| msg.terminal == i) {
                    // Reserve one message in every frame for the sequence's commands.
                    if msg.kind != PayloadKind::Sequencer && !msg.due_in(n) {
                        continue;
                    }
                    let n_words = msg.words.clamp(1, 32) as u8;
                    let c = if msg.kind.rt_transmits() {
                        CommandWord::new_transmit(t.rt, msg.subaddress, n_words)
                    } else {
                        CommandWord::new_receive(t.rt, msg.subaddress, n_words)
                    };
                    let Ok(format) = c
                        .map_err(|_| ())
                        .and_then(|c| TransferFormat::of(&c, None).map_err(|_| ()))
                    else {
                        continue;
                    };
                    debug_assert!(matches!(
                        format,
                        TransferFormat::BcToRt | TransferFormat::RtToBc
                    ));
                    used += format.duration_us(n_words.into(), &m.timing);
                }
                if used > m.minor_frame_s * 1e6 {
                    return Err((t.name.clone(), used));
                }
            }
            out.push(used);
        }
        Ok(out)
    }
}

/// Whether `fault` names something of this network (its 1553B bus and 458 link) that can
/// have it; the message says what would be valid.
pub fn check_fault_parts(
    fault: &FaultDecl,
    mil: Option<&Mil1553Decl>,
    link: Option<&Link458Decl>,
) -> Result<(), String> {
    let mut names = vec!["bus-a".to_string(), "bus-b".to_string()];
    if let Some(m) = mil {
        names.extend(m.terminals.iter().map(|t| t.name.clone()));
    }
    if let Some(l) = link {
        names.push(l.name.clone());
    }
    let t = fault.target.as_str();
    if mil.is_none() && link.is_none() {
        return Err("this vehicle declares no `[buses]`: there is nothing to fault".into());
    }
    if !names.iter().any(|n| n == t) {
        return Err(format!(
            "unknown fault target `{t}` (known: {})",
            names.join(", ")
        ));
    }
    let is_bus = t == "bus-a" || t == "bus-b";
    let is_link = link.is_some_and(|l| l.name == t);
    let ok = match fault.kind {
        FaultKind::Lost => is_bus,
        FaultKind::Corrupt
        | FaultKind::Drop
        | FaultKind::Insert
        | FaultKind::Dead
        | FaultKind::Framing => is_link,
        _ => !is_bus && !is_link,
    };
    if !ok {
        return Err(format!(
            "`{t}` cannot have a `{}` fault: `lost` is for bus-a/bus-b, `corrupt`, `drop`, `insert`, `framing` and `dead` for the 458 link, the others for a terminal",
            FaultKind::NAMES[fault.kind as usize]
        ));
    }
    Ok(())
}

/// Whether `fault` names something of the network `decl` (None: no buses) that can have it.
pub fn check_fault(decl: Option<&NetworkDecl>, fault: &FaultDecl) -> Result<(), String> {
    check_fault_parts(
        fault,
        decl.and_then(|d| d.mil1553.as_ref()),
        decl.and_then(|d| d.link458.as_ref()),
    )
}

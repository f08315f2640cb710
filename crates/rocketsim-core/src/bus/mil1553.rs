//! MIL-STD-1553B (GJB 289A) words and transfers (DESIGN.md §8).
//!
//! A word is 20 bit times of 1 µs at 1 Mbit/s: 3 bit times of sync, 16 data bits (most
//! significant first) and one odd-parity bit. The sync is not a Manchester symbol (it holds
//! one level for 1.5 bit times), which is how a receiver tells a word's start and its kind
//! (command/status or data) without any other framing. So a word on the wire is modelled
//! here at half-bit resolution, as 40 levels ([`Word::manchester`]).
//!
//! On top of the word sit the command word ([`CommandWord`]), the status word
//! ([`StatusWord`]), the mode codes ([`ModeCode`]), the ten transfer formats
//! ([`TransferFormat`]) and one message with its wire time ([`Transfer`], [`Timing`]).
//!
//! Every decoder returns a typed error ([`WordError`], [`TransferError`]) on a word that a
//! real terminal would reject; none of them panics on any input.

use std::fmt;

/// Shift of the RT address field (bits 15–11 of command and status words).
const RT_SHIFT: u16 = 11;
/// The T/R bit of a command word (1 = the RT transmits).
const TR_BIT: u16 = 1 << 10;
/// Shift of the subaddress / mode field of a command word (bits 9–5).
const SA_SHIFT: u16 = 5;
/// A 5-bit field mask.
const FIVE: u16 = 0x1F;
/// The reserved bits 7–5 of a status word.
const STATUS_RESERVED: u16 = 0b111 << 5;

/// The largest RT address; 31 is the broadcast address.
pub const BROADCAST_RT: u8 = 31;

/// The kind of a word, which its sync pattern carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WordKind {
    /// Command or status word: sync high for 1.5 bit times, then low for 1.5 bit times.
    CommandStatus,
    /// Data word: sync low for 1.5 bit times, then high for 1.5 bit times.
    Data,
}

impl WordKind {
    /// The six sync half-bit levels, first on the wire in bit 5 (1 = high).
    fn sync_half_bits(self) -> u64 {
        match self {
            WordKind::CommandStatus => 0b111_000,
            WordKind::Data => 0b000_111,
        }
    }
}

impl fmt::Display for WordKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            WordKind::CommandStatus => "command/status",
            WordKind::Data => "data",
        })
    }
}

/// Why a word, or a field destined for one, was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WordError {
    /// The six sync half-bits (1.5 bit times high then low, or the inverse) were neither
    /// pattern. `found` holds them, first on the wire in bit 5.
    #[error(
        "invalid sync: half-bits {found:06b} are neither command/status (111000) nor data (000111)"
    )]
    InvalidSync {
        /// The six sync half-bit levels as received.
        found: u8,
    },
    /// The two halves of a bit time had the same level, which Manchester II never sends.
    #[error("Manchester violation in bit time {bit_time} (3..=18 data, 19 parity)")]
    ManchesterViolation {
        /// The bit time, 0 = the first sync bit time; 3..=18 are the data bits (MSB first),
        /// 19 the parity bit.
        bit_time: u8,
    },
    /// The parity bit did not make the number of ones (16 data bits + parity) odd.
    #[error(
        "parity error: data {bits:#06x} with parity bit {parity_bit} has an even number of ones"
    )]
    Parity {
        /// The 16 data bits as received.
        bits: u16,
        /// The parity bit as received.
        parity_bit: bool,
    },
    /// Levels were set above the 40 half-bits a word occupies.
    #[error("half-bits above bit 39 are set ({raw:#x}): a word is 40 half-bits")]
    BeyondWord {
        /// The value given.
        raw: u64,
    },
    /// A field does not fit the word.
    #[error("{field} = {value} is out of range: valid is {min}..={max}")]
    FieldOutOfRange {
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: u32,
        /// The smallest valid value.
        min: u32,
        /// The largest valid value.
        max: u32,
    },
    /// A word of the wrong kind was given to a decoder (a data word as a command, say).
    #[error("expected a {expected} word, got a {found} word")]
    WrongKind {
        /// The kind the decoder needs.
        expected: WordKind,
        /// The kind given.
        found: WordKind,
    },
}

fn check_field(field: &'static str, value: u8, min: u8, max: u8) -> Result<(), WordError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(WordError::FieldOutOfRange {
            field,
            value: value.into(),
            min: min.into(),
            max: max.into(),
        })
    }
}

/// One 1553 word: its kind (the sync) and its 16 data bits. The parity bit is not stored:
/// it follows from the bits, and a word with a wrong one cannot be built
/// ([`Word::from_parts`], [`Word::from_manchester`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Word {
    /// Command/status or data, i.e. which sync the word is sent with.
    pub kind: WordKind,
    /// The 16 data bits; bit 15 is sent first.
    pub bits: u16,
}

impl Word {
    /// Number of half-bit levels in one word (20 bit times).
    pub const HALF_BITS: u32 = 40;

    /// A command/status word with these bits.
    pub fn command_status(bits: u16) -> Self {
        Self {
            kind: WordKind::CommandStatus,
            bits,
        }
    }

    /// A data word with these bits.
    pub fn data(bits: u16) -> Self {
        Self {
            kind: WordKind::Data,
            bits,
        }
    }

    /// The odd-parity bit: true when the 16 data bits hold an even number of ones, so that
    /// data + parity always hold an odd number (an all-zero word still has a transition).
    pub fn parity_bit(&self) -> bool {
        self.bits.count_ones().is_multiple_of(2)
    }

    /// A word from its kind, 16 data bits and the parity bit as received (what a receiver
    /// that has already stripped the Manchester code has). Refuses a parity error.
    pub fn from_parts(kind: WordKind, bits: u16, parity_bit: bool) -> Result<Self, WordError> {
        let word = Self { kind, bits };
        if word.parity_bit() == parity_bit {
            Ok(word)
        } else {
            Err(WordError::Parity { bits, parity_bit })
        }
    }

    /// The word on the wire as 40 half-bit levels (1 = high), the first on the wire in bit 39:
    /// 6 sync half-bits (`111000` command/status, `000111` data), then each of the 16 data
    /// bits MSB first and the parity bit as two halves, 1 = high→low (`10`), 0 = low→high
    /// (`01`). Bits 63–40 are zero.
    pub fn manchester(&self) -> u64 {
        let mut levels = self.kind.sync_half_bits();
        let nrz = (u32::from(self.bits) << 1) | u32::from(self.parity_bit());
        for i in (0..17).rev() {
            let symbol = if (nrz >> i) & 1 == 1 { 0b10 } else { 0b01 };
            levels = (levels << 2) | symbol;
        }
        levels
    }

    /// Decodes 40 half-bit levels as [`Word::manchester`] lays them out. Refuses, in this
    /// order (the order a receiver meets them in): levels above bit 39, an invalid sync, a bit
    /// time whose halves are equal, a parity error.
    pub fn from_manchester(levels: u64) -> Result<Self, WordError> {
        if levels >> Self::HALF_BITS != 0 {
            return Err(WordError::BeyondWord { raw: levels });
        }
        let sync = ((levels >> 34) & 0x3F) as u8;
        let kind = if u64::from(sync) == WordKind::CommandStatus.sync_half_bits() {
            WordKind::CommandStatus
        } else if u64::from(sync) == WordKind::Data.sync_half_bits() {
            WordKind::Data
        } else {
            return Err(WordError::InvalidSync { found: sync });
        };
        let mut nrz: u32 = 0;
        for bit_time in 3u8..20 {
            let shift = 38 - 2 * u32::from(bit_time);
            match (levels >> shift) & 0b11 {
                0b10 => nrz = (nrz << 1) | 1,
                0b01 => nrz <<= 1,
                _ => return Err(WordError::ManchesterViolation { bit_time }),
            }
        }
        Self::from_parts(kind, (nrz >> 1) as u16, nrz & 1 == 1)
    }
}

/// Which way a mode code's data word goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DataDirection {
    /// From the RT to the BC (T/R bit 1).
    Transmit,
    /// From the BC to the RT (T/R bit 0).
    Receive,
}

/// A mode code: the 5-bit word count / mode code field of a command word whose subaddress is
/// 0 or 31. The named variants are those rocketsim uses (DESIGN.md §8) and a few common ones;
/// every other code is [`ModeCode::Other`] (6, 7 inhibit / override inhibit terminal flag,
/// 20, 21 selected transmitter shutdown / override, and the reserved 9–15 and 22–31).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeCode {
    /// 0: dynamic bus control.
    DynamicBusControl,
    /// 1: synchronize (without data word).
    Synchronize,
    /// 2: transmit status word.
    TransmitStatusWord,
    /// 3: initiate self test.
    InitiateSelfTest,
    /// 4: transmitter shutdown (the other bus).
    TransmitterShutdown,
    /// 5: override transmitter shutdown.
    OverrideTransmitterShutdown,
    /// 8: reset remote terminal.
    ResetRemoteTerminal,
    /// 16: transmit vector word.
    TransmitVectorWord,
    /// 17: synchronize with data word.
    SynchronizeWithData,
    /// 18: transmit last command.
    TransmitLastCommand,
    /// 19: transmit built-in-test word.
    TransmitBitWord,
    /// Any other code, 0..=31. Build it with [`ModeCode::from_code`] so that a named code is
    /// never held as `Other`.
    Other(u8),
}

impl ModeCode {
    /// The 5-bit code (an `Other` built by hand may hold more; encoding refuses it).
    pub fn code(self) -> u8 {
        match self {
            ModeCode::DynamicBusControl => 0,
            ModeCode::Synchronize => 1,
            ModeCode::TransmitStatusWord => 2,
            ModeCode::InitiateSelfTest => 3,
            ModeCode::TransmitterShutdown => 4,
            ModeCode::OverrideTransmitterShutdown => 5,
            ModeCode::ResetRemoteTerminal => 8,
            ModeCode::TransmitVectorWord => 16,
            ModeCode::SynchronizeWithData => 17,
            ModeCode::TransmitLastCommand => 18,
            ModeCode::TransmitBitWord => 19,
            ModeCode::Other(code) => code,
        }
    }

    /// The mode code for a 5-bit code; refuses a code above 31.
    pub fn from_code(code: u8) -> Result<Self, WordError> {
        check_field("mode code", code, 0, 31)?;
        Ok(match code {
            0 => ModeCode::DynamicBusControl,
            1 => ModeCode::Synchronize,
            2 => ModeCode::TransmitStatusWord,
            3 => ModeCode::InitiateSelfTest,
            4 => ModeCode::TransmitterShutdown,
            5 => ModeCode::OverrideTransmitterShutdown,
            8 => ModeCode::ResetRemoteTerminal,
            16 => ModeCode::TransmitVectorWord,
            17 => ModeCode::SynchronizeWithData,
            18 => ModeCode::TransmitLastCommand,
            19 => ModeCode::TransmitBitWord,
            other => ModeCode::Other(other),
        })
    }

    /// Whether the standard reserves this code for future use (9–15, 22–31, and anything
    /// above 31); rocketsim's bus controller never sends one.
    pub fn is_reserved(self) -> bool {
        matches!(self.code(), 9..=15 | 22..)
    }

    /// The direction of the one data word the code carries, fixed by the standard: 16, 18, 19
    /// from the RT; 17, 20, 21 to the RT. `None` for the codes 0–15, which carry no data word,
    /// and for the reserved 22–31, whose direction the standard leaves open.
    pub fn data_word(self) -> Option<DataDirection> {
        match self.code() {
            16 | 18 | 19 => Some(DataDirection::Transmit),
            17 | 20 | 21 => Some(DataDirection::Receive),
            _ => None,
        }
    }

    /// Whether the code may be sent to the broadcast address. The standard forbids it for
    /// the codes whose answer only one RT can give: 0 dynamic bus control, 2 transmit status
    /// word, 16 transmit vector word, 18 transmit last command, 19 transmit BIT word; the
    /// reserved codes are refused too.
    pub fn may_broadcast(self) -> bool {
        !self.is_reserved() && !matches!(self.code(), 0 | 2 | 16 | 18 | 19)
    }

    /// The T/R bit the standard gives this code: 1 (transmit) for 0–15 and for the data
    /// codes the RT answers; 0 for the data codes sent to the RT. `None` for reserved codes.
    pub fn standard_transmit_bit(self) -> Option<bool> {
        if self.is_reserved() {
            return None;
        }
        Some(self.data_word() != Some(DataDirection::Receive))
    }
}

/// A command word: what the bus controller tells one RT (or all, at address 31) to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CommandWord {
    /// RT address, 0..=31 (bits 15–11); 31 = broadcast.
    pub rt: u8,
    /// T/R bit (bit 10): true = the RT transmits.
    pub transmit: bool,
    /// Subaddress, 0..=31 (bits 9–5); 0 and 31 mean a mode code.
    pub subaddress: u8,
    /// The raw 5-bit word count / mode code field, 0..=31 (bits 4–0); a word count of 0
    /// means 32 words.
    pub count: u8,
}

impl CommandWord {
    fn data_command(
        rt: u8,
        transmit: bool,
        subaddress: u8,
        n_words: u8,
    ) -> Result<Self, WordError> {
        check_field("RT address", rt, 0, 31)?;
        // 0 and 31 would turn the command into a mode code.
        check_field("subaddress", subaddress, 1, 30)?;
        check_field("word count", n_words, 1, 32)?;
        Ok(Self {
            rt,
            transmit,
            subaddress,
            count: n_words % 32,
        })
    }

    /// The BC sends `n_words` (1..=32) data words to subaddress `subaddress` (1..=30) of RT
    /// `rt` (0..=31; 31 broadcasts).
    pub fn new_receive(rt: u8, subaddress: u8, n_words: u8) -> Result<Self, WordError> {
        Self::data_command(rt, false, subaddress, n_words)
    }

    /// RT `rt` (0..=30 for a legal transfer) sends `n_words` (1..=32) data words from
    /// subaddress `subaddress` (1..=30).
    pub fn new_transmit(rt: u8, subaddress: u8, n_words: u8) -> Result<Self, WordError> {
        Self::data_command(rt, true, subaddress, n_words)
    }

    /// A mode command to RT `rt` (0..=31), with subaddress 0. `transmit` is the T/R bit;
    /// [`ModeCode::standard_transmit_bit`] gives the one the standard asks for.
    pub fn mode(rt: u8, transmit: bool, code: ModeCode) -> Result<Self, WordError> {
        check_field("RT address", rt, 0, 31)?;
        check_field("mode code", code.code(), 0, 31)?;
        Ok(Self {
            rt,
            transmit,
            subaddress: 0,
            count: code.code(),
        })
    }

    /// Whether the subaddress field (0 or 31) makes this a mode command.
    pub fn is_mode_code(&self) -> bool {
        self.subaddress == 0 || self.subaddress == 31
    }

    /// The number of data words, 1..=32 (the field's 0 is 32); `None` for a mode command.
    pub fn word_count(&self) -> Option<usize> {
        if self.is_mode_code() {
            None
        } else if self.count == 0 {
            Some(32)
        } else {
            Some(self.count.into())
        }
    }

    /// The mode code, for a mode command (`None` otherwise, or if the field is above 31).
    pub fn mode_code(&self) -> Option<ModeCode> {
        if self.is_mode_code() {
            ModeCode::from_code(self.count).ok()
        } else {
            None
        }
    }

    /// Whether the command goes to the broadcast address 31.
    pub fn is_broadcast(&self) -> bool {
        self.rt == BROADCAST_RT
    }

    /// The command/status word; refuses a field out of range, naming it.
    pub fn encode(&self) -> Result<Word, WordError> {
        check_field("RT address", self.rt, 0, 31)?;
        check_field("subaddress", self.subaddress, 0, 31)?;
        check_field("word count / mode code", self.count, 0, 31)?;
        let tr = if self.transmit { TR_BIT } else { 0 };
        Ok(Word::command_status(
            u16::from(self.rt) << RT_SHIFT
                | tr
                | u16::from(self.subaddress) << SA_SHIFT
                | u16::from(self.count),
        ))
    }

    /// The command in a word; refuses a data word (every 16-bit pattern is some command).
    pub fn decode(word: Word) -> Result<Self, WordError> {
        if word.kind != WordKind::CommandStatus {
            return Err(WordError::WrongKind {
                expected: WordKind::CommandStatus,
                found: word.kind,
            });
        }
        let b = word.bits;
        Ok(Self {
            rt: ((b >> RT_SHIFT) & FIVE) as u8,
            transmit: b & TR_BIT != 0,
            subaddress: ((b >> SA_SHIFT) & FIVE) as u8,
            count: (b & FIVE) as u8,
        })
    }
}

/// A status word: an RT's answer to a command, sent before (transmit) or after (receive) the
/// data. Bits 7–5 are reserved and always zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StatusWord {
    /// The answering RT's address, 0..=31 (bits 15–11).
    pub rt: u8,
    /// Bit 10: the RT found an error in the message it received.
    pub message_error: bool,
    /// Bit 9: instrumentation. Always 0 in a status word an RT sends: MIL-STD-1553B keeps the
    /// bit so that a system may set the same bit in its command words to tell the two apart
    /// (they share the sync); a monitor reads what arrives.
    pub instrumentation: bool,
    /// Bit 8: the RT asks the BC for service.
    pub service_request: bool,
    /// Bit 4: the previous message was a valid broadcast.
    pub broadcast_received: bool,
    /// Bit 3: the RT cannot move data now.
    pub busy: bool,
    /// Bit 2: a subsystem behind the RT has a fault.
    pub subsystem_flag: bool,
    /// Bit 1: the RT accepts bus control.
    pub dynamic_bus_control: bool,
    /// Bit 0: the RT itself has a fault.
    pub terminal_flag: bool,
    /// Bits 7–5, reserved: an RT sends them 0, but a monitor reads what arrives (a value
    /// 0..=7, bit 7 its most significant).
    pub reserved: u8,
}

impl StatusWord {
    /// A status word from RT `rt` with every flag clear (the answer to a good message).
    pub fn clear(rt: u8) -> Self {
        Self {
            rt,
            ..Self::default()
        }
    }

    /// Whether it is a status word an RT may send (its instrumentation and reserved bits
    /// clear).
    pub fn is_standard(&self) -> bool {
        self.reserved == 0 && !self.instrumentation
    }

    /// The command/status word; refuses an RT address above 31 and reserved bits above 7.
    pub fn encode(&self) -> Result<Word, WordError> {
        check_field("RT address", self.rt, 0, 31)?;
        check_field("reserved bits", self.reserved, 0, 7)?;
        let flag = |set: bool, bit: u16| if set { 1u16 << bit } else { 0 };
        Ok(Word::command_status(
            u16::from(self.rt) << RT_SHIFT
                | flag(self.message_error, 10)
                | flag(self.instrumentation, 9)
                | flag(self.service_request, 8)
                | flag(self.broadcast_received, 4)
                | flag(self.busy, 3)
                | flag(self.subsystem_flag, 2)
                | flag(self.dynamic_bus_control, 1)
                | flag(self.terminal_flag, 0)
                | u16::from(self.reserved) << 5,
        ))
    }

    /// The status in a word, reserved bits 7–5 kept as they arrived ([`StatusWord::is_standard`]
    /// tells whether they are clear); refuses a data word.
    pub fn decode(word: Word) -> Result<Self, WordError> {
        if word.kind != WordKind::CommandStatus {
            return Err(WordError::WrongKind {
                expected: WordKind::CommandStatus,
                found: word.kind,
            });
        }
        let b = word.bits;
        let bit = |n: u16| (b >> n) & 1 == 1;
        Ok(Self {
            rt: ((b >> RT_SHIFT) & FIVE) as u8,
            message_error: bit(10),
            instrumentation: bit(9),
            service_request: bit(8),
            broadcast_received: bit(4),
            busy: bit(3),
            subsystem_flag: bit(2),
            dynamic_bus_control: bit(1),
            terminal_flag: bit(0),
            reserved: ((b & STATUS_RESERVED) >> 5) as u8,
        })
    }
}

/// The ten information transfer formats of MIL-STD-1553B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TransferFormat {
    /// BC → RT: receive command, data, (response) status.
    BcToRt,
    /// RT → BC: transmit command, (response) status, data.
    RtToBc,
    /// RT → RT: receive command, transmit command, (response) transmitter's status, data,
    /// (response) receiver's status.
    RtToRt,
    /// Mode command without data word: command, (response) status.
    ModeNoData,
    /// Mode command with a data word from the RT: command, (response) status, data.
    ModeDataTransmit,
    /// Mode command with a data word to the RT: command, data, (response) status.
    ModeDataReceive,
    /// Broadcast BC → RTs: receive command to 31, data; no status.
    BroadcastBcToRt,
    /// Broadcast RT → RTs: receive command to 31, transmit command, (response) transmitter's
    /// status, data; the receivers send no status.
    BroadcastRtToRt,
    /// Broadcast mode command without data word; no status.
    BroadcastModeNoData,
    /// Broadcast mode command with a data word to the RTs; no status.
    BroadcastModeDataReceive,
}

/// Why a command (pair) or a transfer is not a legal 1553 message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TransferError {
    /// A field of a command or status word is out of range.
    #[error(transparent)]
    Word(#[from] WordError),
    /// A transmit command to the broadcast address: every RT would answer at once.
    #[error("a transmit command to the broadcast address 31 is illegal")]
    BroadcastTransmit,
    /// A mode code the standard forbids to broadcast.
    #[error("mode code {code} may not be broadcast")]
    ModeNotBroadcastable {
        /// The mode code.
        code: u8,
    },
    /// A mode code the standard reserves.
    #[error("mode code {code} is reserved by the standard")]
    ReservedModeCode {
        /// The mode code.
        code: u8,
    },
    /// A mode command whose T/R bit is not the one the standard gives its code.
    #[error("mode code {code} must be sent with the T/R bit transmit = {transmit_required}")]
    ModeDirection {
        /// The mode code.
        code: u8,
        /// The T/R bit the standard requires (true = transmit).
        transmit_required: bool,
    },
    /// In an RT→RT transfer the first command must be the receive command.
    #[error("RT-to-RT: the first command must be a receive command")]
    RtToRtFirstNotReceive,
    /// In an RT→RT transfer the second command must be a transmit command to a real RT.
    #[error("RT-to-RT: the second command must be a transmit command to an RT 0..=30")]
    RtToRtSecondNotTransmit,
    /// In an RT→RT transfer neither command may be a mode command.
    #[error("RT-to-RT: neither command may be a mode command")]
    RtToRtModeCode,
    /// The two commands of an RT→RT transfer disagree on the word count.
    #[error("RT-to-RT: receive command counts {receive} words, transmit command {transmit}")]
    RtToRtCountMismatch {
        /// Words the receiver expects.
        receive: usize,
        /// Words the transmitter will send.
        transmit: usize,
    },
    /// An RT→RT transfer from an RT to itself.
    #[error("RT-to-RT: RT {rt} cannot send to itself")]
    RtToRtSameTerminal {
        /// The RT address.
        rt: u8,
    },
    /// A transfer was given the wrong number of data words for its command.
    #[error("{format:?} needs {expected} data words, got {got}")]
    DataWordCount {
        /// The format.
        format: TransferFormat,
        /// Words the command calls for.
        expected: usize,
        /// Words given.
        got: usize,
    },
    /// A transfer was given the wrong number of status words for its format.
    #[error("{format:?} has {expected} status words, got {got}")]
    StatusCount {
        /// The format.
        format: TransferFormat,
        /// Status words the format has.
        expected: usize,
        /// Status words given.
        got: usize,
    },
    /// A status word names another RT than the one that answers at that place.
    #[error("status word from RT {got} where RT {expected} answers")]
    StatusAddress {
        /// The RT that answers there.
        expected: u8,
        /// The RT the status word names.
        got: u8,
    },
}

impl TransferFormat {
    /// Classifies a command, or the receive + transmit command pair of an RT→RT transfer
    /// (receive command first, as on the wire), and refuses what the standard forbids: a
    /// broadcast transmit, a broadcast of a mode code that may not be broadcast, a reserved
    /// mode code, a mode code with the wrong T/R bit, and an ill-formed RT→RT pair.
    pub fn of(
        command: &CommandWord,
        second_command: Option<&CommandWord>,
    ) -> Result<TransferFormat, TransferError> {
        command.encode()?;
        if let Some(second) = second_command {
            second.encode()?;
            return Self::rt_to_rt(command, second);
        }
        if let Some(code) = command.mode_code() {
            if code.is_reserved() {
                return Err(TransferError::ReservedModeCode { code: code.code() });
            }
            if let Some(required) = code.standard_transmit_bit()
                && required != command.transmit
            {
                return Err(TransferError::ModeDirection {
                    code: code.code(),
                    transmit_required: required,
                });
            }
            if command.is_broadcast() && !code.may_broadcast() {
                return Err(TransferError::ModeNotBroadcastable { code: code.code() });
            }
            return Ok(match (code.data_word(), command.is_broadcast()) {
                (None, false) => TransferFormat::ModeNoData,
                (None, true) => TransferFormat::BroadcastModeNoData,
                (Some(DataDirection::Receive), false) => TransferFormat::ModeDataReceive,
                (Some(DataDirection::Receive), true) => TransferFormat::BroadcastModeDataReceive,
                // may_broadcast has refused the broadcast of every code with data from the RT.
                (Some(DataDirection::Transmit), _) => TransferFormat::ModeDataTransmit,
            });
        }
        match (command.transmit, command.is_broadcast()) {
            (true, true) => Err(TransferError::BroadcastTransmit),
            (true, false) => Ok(TransferFormat::RtToBc),
            (false, false) => Ok(TransferFormat::BcToRt),
            (false, true) => Ok(TransferFormat::BroadcastBcToRt),
        }
    }

    fn rt_to_rt(receive: &CommandWord, transmit: &CommandWord) -> Result<Self, TransferError> {
        let (Some(n_receive), Some(n_transmit)) = (receive.word_count(), transmit.word_count())
        else {
            return Err(TransferError::RtToRtModeCode);
        };
        if receive.transmit {
            return Err(TransferError::RtToRtFirstNotReceive);
        }
        if !transmit.transmit || transmit.is_broadcast() {
            return Err(TransferError::RtToRtSecondNotTransmit);
        }
        if receive.rt == transmit.rt {
            return Err(TransferError::RtToRtSameTerminal { rt: receive.rt });
        }
        if n_receive != n_transmit {
            return Err(TransferError::RtToRtCountMismatch {
                receive: n_receive,
                transmit: n_transmit,
            });
        }
        Ok(if receive.is_broadcast() {
            TransferFormat::BroadcastRtToRt
        } else {
            TransferFormat::RtToRt
        })
    }

    /// Whether the format goes to the broadcast address.
    pub fn is_broadcast(self) -> bool {
        matches!(
            self,
            TransferFormat::BroadcastBcToRt
                | TransferFormat::BroadcastRtToRt
                | TransferFormat::BroadcastModeNoData
                | TransferFormat::BroadcastModeDataReceive
        )
    }

    /// The number of command words the controller sends (two for RT→RT).
    pub fn command_count(self) -> usize {
        match self {
            TransferFormat::RtToRt | TransferFormat::BroadcastRtToRt => 2,
            _ => 1,
        }
    }

    /// Wire time of a whole transfer of this format with `n_data` data words, µs: every
    /// word, one response time per status word, and the intermessage gap (see
    /// [`Transfer::duration_us`]).
    pub fn duration_us(self, n_data: usize, timing: &Timing) -> f64 {
        (self.command_count() + n_data + self.status_count()) as f64 * timing.word_us
            + self.status_count() as f64 * timing.response_us
            + timing.intermessage_gap_us
    }

    /// The number of status words (each after one RT response time) in the format.
    pub fn status_count(self) -> usize {
        match self {
            TransferFormat::RtToRt => 2,
            TransferFormat::BcToRt
            | TransferFormat::RtToBc
            | TransferFormat::ModeNoData
            | TransferFormat::ModeDataTransmit
            | TransferFormat::ModeDataReceive
            | TransferFormat::BroadcastRtToRt => 1,
            TransferFormat::BroadcastBcToRt
            | TransferFormat::BroadcastModeNoData
            | TransferFormat::BroadcastModeDataReceive => 0,
        }
    }
}

/// The bus's timing, µs. The intervals are dead times: the idle line from the end of one
/// word to the start of the next, what the wire time adds up. MIL-STD-1553B measures the same
/// intervals (its intermessage gap, response time and minimum no-response time-out) from the
/// middle of the last word's parity bit to the middle of the next word's sync, which is the
/// dead time plus 2 µs (half a bit time before the end, one and a half into the 3 µs sync);
/// [`Timing::validate`] holds them to the standard that way.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// RT response dead time, µs: the standard's 4..=12 µs response time is 2..=10 of dead
    /// time.
    pub response_us: f64,
    /// Dead time the BC leaves after a message before the next command, µs: the standard's
    /// minimum gap of 4 µs is 2 of dead time.
    pub intermessage_gap_us: f64,
    /// One word on the wire, µs: 20 bit times at 1 Mbit/s = 20.
    pub word_us: f64,
    /// Dead time after which the BC declares a no-response, µs (14 in rocketsim): the
    /// standard's minimum no-response timeout of 14 µs is 12 of dead time.
    pub no_response_timeout_us: f64,
}

impl Timing {
    /// Wire time of a message the RT does not answer, µs: the `words_sent` words the
    /// controller sent (its command, and its data on a receive), the no-response timeout and
    /// the gap.
    pub fn no_response_us(&self, words_sent: usize) -> f64 {
        words_sent as f64 * self.word_us + self.no_response_timeout_us + self.intermessage_gap_us
    }

    /// Wire time of a command answered by the status word alone (a mode code without data,
    /// or a transmit command refused with message error), µs.
    pub fn status_only_us(&self) -> f64 {
        TransferFormat::ModeNoData.duration_us(0, self)
    }

    /// From a transfer's start to the end of its last data word, µs: BC→RT after the command
    /// and the data; RT→BC after the command, the response, the status and the data.
    pub fn data_end_us(&self, rt_transmits: bool, n_data: usize) -> f64 {
        if rt_transmits {
            (2 + n_data) as f64 * self.word_us + self.response_us
        } else {
            (1 + n_data) as f64 * self.word_us
        }
    }
}

/// From a dead time to the interval the standard measures (mid-parity to mid-sync), µs.
pub const MID_PARITY_TO_MID_SYNC_US: f64 = 2.0;

impl Default for Timing {
    /// Response 8 µs (mid-range), gap 4 µs, word 20 µs, no-response timeout 14 µs.
    fn default() -> Self {
        Self {
            response_us: 8.0,
            intermessage_gap_us: 4.0,
            word_us: 20.0,
            no_response_timeout_us: 14.0,
        }
    }
}

impl Timing {
    /// Checks the timing against the standard (each dead time plus
    /// [`MID_PARITY_TO_MID_SYNC_US`] is the interval it measures); the message says what would
    /// be valid.
    pub fn validate(&self) -> Result<(), String> {
        let d = MID_PARITY_TO_MID_SYNC_US;
        if !(4.0 - d..=12.0 - d).contains(&self.response_us) {
            return Err(format!(
                "response_us = {} µs of dead time: a response time of {} µs mid-parity to mid-sync; the standard allows 4..=12 µs, i.e. {}..={} µs of dead time",
                self.response_us,
                self.response_us + d,
                4.0 - d,
                12.0 - d
            ));
        }
        if !(self.intermessage_gap_us >= 4.0 - d && self.intermessage_gap_us.is_finite()) {
            return Err(format!(
                "intermessage_gap_us = {} µs of dead time: the standard's minimum gap is 4 µs mid-parity to mid-sync, i.e. at least {} µs of dead time",
                self.intermessage_gap_us,
                4.0 - d
            ));
        }
        if !(self.word_us > 0.0 && self.word_us.is_finite()) {
            return Err(format!(
                "word_us = {} µs: must be finite and > 0 (20 at 1 Mbit/s)",
                self.word_us
            ));
        }
        if !(self.no_response_timeout_us >= 14.0 - d
            && self.no_response_timeout_us > self.response_us
            && self.no_response_timeout_us.is_finite())
        {
            return Err(format!(
                "no_response_timeout_us = {} µs of dead time: the standard's minimum no-response timeout is 14 µs mid-parity to mid-sync, i.e. at least {} µs of dead time, and it must be longer than the response ({} µs)",
                self.no_response_timeout_us,
                14.0 - d,
                self.response_us
            ));
        }
        Ok(())
    }
}

/// One message on the wire: its command word(s), data words and the status word(s) the BC
/// expects, checked against each other on construction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Transfer {
    format: TransferFormat,
    command: CommandWord,
    second_command: Option<CommandWord>,
    data: Vec<u16>,
    statuses: Vec<StatusWord>,
    wire: Vec<Word>,
}

impl Transfer {
    /// A transfer from its command (the receive command for RT→RT), the RT→RT transmit
    /// command, the data words (whoever sends them) and the status words in wire order (for
    /// RT→RT: the transmitter's, then the receiver's). Refuses an illegal format, a data word
    /// count other than the command's (1 for a mode code with data, 0 without), a status
    /// count other than the format's, and a status word from the wrong RT.
    pub fn new(
        command: CommandWord,
        second_command: Option<CommandWord>,
        data: Vec<u16>,
        statuses: Vec<StatusWord>,
    ) -> Result<Self, TransferError> {
        let format = TransferFormat::of(&command, second_command.as_ref())?;
        let expected_data = match command.mode_code() {
            Some(code) => usize::from(code.data_word().is_some()),
            None => command.word_count().unwrap_or(0),
        };
        if data.len() != expected_data {
            return Err(TransferError::DataWordCount {
                format,
                expected: expected_data,
                got: data.len(),
            });
        }
        if statuses.len() != format.status_count() {
            return Err(TransferError::StatusCount {
                format,
                expected: format.status_count(),
                got: statuses.len(),
            });
        }
        // Who answers where: RT→RT forms answer first from the transmitter (second command).
        let answering: Vec<u8> = match second_command {
            Some(t) if format == TransferFormat::RtToRt => vec![t.rt, command.rt],
            Some(t) => vec![t.rt],
            None => vec![command.rt],
        };
        for (status, &rt) in statuses.iter().zip(&answering) {
            if status.rt != rt {
                return Err(TransferError::StatusAddress {
                    expected: rt,
                    got: status.rt,
                });
            }
        }

        let cmd = command.encode()?;
        let status_words = statuses
            .iter()
            .map(StatusWord::encode)
            .collect::<Result<Vec<_>, _>>()?;
        let data_words = data.iter().map(|&d| Word::data(d));
        let mut wire = vec![cmd];
        match format {
            TransferFormat::BcToRt | TransferFormat::ModeDataReceive => {
                wire.extend(data_words);
                wire.extend(&status_words);
            }
            TransferFormat::RtToBc | TransferFormat::ModeDataTransmit => {
                wire.extend(&status_words);
                wire.extend(data_words);
            }
            TransferFormat::ModeNoData => wire.extend(&status_words),
            TransferFormat::RtToRt | TransferFormat::BroadcastRtToRt => {
                if let Some(t) = second_command {
                    wire.push(t.encode()?);
                }
                wire.extend(status_words.first());
                wire.extend(data_words);
                wire.extend(status_words.get(1));
            }
            TransferFormat::BroadcastBcToRt | TransferFormat::BroadcastModeDataReceive => {
                wire.extend(data_words);
            }
            TransferFormat::BroadcastModeNoData => {}
        }
        Ok(Self {
            format,
            command,
            second_command,
            data,
            statuses,
            wire,
        })
    }

    /// The transfer format.
    pub fn format(&self) -> TransferFormat {
        self.format
    }

    /// The (receive, for RT→RT) command word.
    pub fn command(&self) -> &CommandWord {
        &self.command
    }

    /// The transmit command of an RT→RT transfer.
    pub fn second_command(&self) -> Option<&CommandWord> {
        self.second_command.as_ref()
    }

    /// The data words' 16 bits.
    pub fn data(&self) -> &[u16] {
        &self.data
    }

    /// The expected status words, in wire order.
    pub fn statuses(&self) -> &[StatusWord] {
        &self.statuses
    }

    /// Every word in the order the BC and the RTs put it on the wire.
    pub fn words_on_wire(&self) -> &[Word] {
        &self.wire
    }

    /// Wire time of the message including the gap after it, µs:
    ///
    /// ```text
    /// duration = words_on_wire · word_us + status_count · response_us + intermessage_gap_us
    /// ```
    ///
    /// Each status word is preceded by one response time (the RT's dead time after the last
    /// word it heard, counted here from the end of that word to the start of the status
    /// word's sync); a broadcast has no status from the receivers, so no response time for
    /// them. Example: BC→RT with 2 data words, response 8 µs, gap 4 µs: 3 · 20 + 8 + 20 + 4 =
    /// 92 µs.
    pub fn duration_us(&self, timing: &Timing) -> f64 {
        debug_assert_eq!(
            self.wire.len(),
            self.format.command_count() + self.data.len() + self.format.status_count()
        );
        self.format.duration_us(self.data.len(), timing)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cmd_strategy() -> impl Strategy<Value = CommandWord> {
        (0u8..32, any::<bool>(), 0u8..32, 0u8..32).prop_map(|(rt, transmit, subaddress, count)| {
            CommandWord {
                rt,
                transmit,
                subaddress,
                count,
            }
        })
    }

    fn status_strategy() -> impl Strategy<Value = StatusWord> {
        (0u8..32, any::<[bool; 8]>(), 0u8..8).prop_map(|(rt, f, reserved)| StatusWord {
            rt,
            message_error: f[0],
            instrumentation: f[1],
            service_request: f[2],
            broadcast_received: f[3],
            busy: f[4],
            subsystem_flag: f[5],
            dynamic_bus_control: f[6],
            terminal_flag: f[7],
            reserved,
        })
    }

    fn word_strategy() -> impl Strategy<Value = Word> {
        (any::<bool>(), any::<u16>()).prop_map(|(data, bits)| {
            if data {
                Word::data(bits)
            } else {
                Word::command_status(bits)
            }
        })
    }

    #[test]
    fn worked_receive_command() {
        let word = CommandWord::new_receive(5, 1, 2).unwrap().encode().unwrap();
        assert_eq!(word.bits, 0x2822);
        assert_eq!(word.kind, WordKind::CommandStatus);
        // 0x2822 has four ones: the odd-parity bit is 1.
        assert!(word.parity_bit());
    }

    #[test]
    fn worked_mode_command() {
        let c = CommandWord::mode(5, true, ModeCode::TransmitStatusWord).unwrap();
        assert_eq!(c.encode().unwrap().bits, 0x2C02);
        assert_eq!(c.mode_code(), Some(ModeCode::TransmitStatusWord));
        assert_eq!(c.word_count(), None);
        assert_eq!(TransferFormat::of(&c, None), Ok(TransferFormat::ModeNoData));
    }

    #[test]
    fn thirty_two_words_is_count_zero() {
        let c = CommandWord::new_transmit(3, 7, 32).unwrap();
        assert_eq!(c.count, 0);
        assert_eq!(c.encode().unwrap().bits & 0x1F, 0);
        assert_eq!(c.word_count(), Some(32));
        let back = CommandWord::decode(c.encode().unwrap()).unwrap();
        assert_eq!(back.word_count(), Some(32));
    }

    #[test]
    fn manchester_layout() {
        // Data word 0x8000: sync 000111, then 10 (the 1), fifteen 01, parity: one 1 → 0 → 01.
        let m = Word::data(0x8000).manchester();
        let mut expected: u64 = (0b000111 << 2) | 0b10;
        for _ in 0..15 {
            expected = expected << 2 | 0b01;
        }
        expected = expected << 2 | 0b01;
        assert_eq!(m, expected);
        assert_eq!(m >> 34, 0b000111);
        let c = Word::command_status(0).manchester();
        assert_eq!(c >> 34, 0b111000);
        // All-zero data: parity bit 1, so the last bit time is high→low.
        assert_eq!(c & 0b11, 0b10);
    }

    #[test]
    fn out_of_range_fields_are_refused() {
        let field = |e: WordError| match e {
            WordError::FieldOutOfRange { field, .. } => field,
            other => panic!("unexpected {other:?}"),
        };
        assert_eq!(
            field(CommandWord::new_receive(32, 1, 1).unwrap_err()),
            "RT address"
        );
        assert_eq!(
            field(CommandWord::new_receive(1, 0, 1).unwrap_err()),
            "subaddress"
        );
        assert_eq!(
            field(CommandWord::new_receive(1, 31, 1).unwrap_err()),
            "subaddress"
        );
        assert_eq!(
            field(CommandWord::new_transmit(1, 2, 0).unwrap_err()),
            "word count"
        );
        assert_eq!(
            field(CommandWord::new_transmit(1, 2, 33).unwrap_err()),
            "word count"
        );
        assert_eq!(
            field(CommandWord::mode(1, true, ModeCode::Other(32)).unwrap_err()),
            "mode code"
        );
        assert_eq!(field(ModeCode::from_code(32).unwrap_err()), "mode code");
        let bad = |rt, subaddress, count| CommandWord {
            rt,
            transmit: false,
            subaddress,
            count,
        };
        assert_eq!(field(bad(40, 1, 1).encode().unwrap_err()), "RT address");
        assert_eq!(field(bad(1, 32, 1).encode().unwrap_err()), "subaddress");
        assert_eq!(
            field(bad(1, 1, 32).encode().unwrap_err()),
            "word count / mode code"
        );
        assert_eq!(
            field(StatusWord::clear(32).encode().unwrap_err()),
            "RT address"
        );
        let msg = bad(40, 1, 1).encode().unwrap_err().to_string();
        assert!(
            msg.contains("RT address = 40") && msg.contains("0..=31"),
            "{msg}"
        );
    }

    #[test]
    fn decoders_refuse_the_wrong_kind_and_keep_reserved_bits_for_a_monitor() {
        let d = Word::data(0x2822);
        assert!(matches!(
            CommandWord::decode(d),
            Err(WordError::WrongKind { .. })
        ));
        assert!(matches!(
            StatusWord::decode(d),
            Err(WordError::WrongKind { .. })
        ));
        // An RT sends its reserved bits 7–5 clear (MIL-STD-1553B); a monitor still reads a word
        // that has them set, and says it is not one an RT may send.
        for bit in 5..8 {
            let w = Word::command_status(0x2800 | 1 << bit);
            let s = StatusWord::decode(w).unwrap();
            assert_eq!((s.rt, s.reserved), (5, 1 << (bit - 5)));
            assert!(!s.is_standard() && s.encode() == Ok(w));
        }
        assert!(
            StatusWord::decode(Word::command_status(0x2800))
                .unwrap()
                .is_standard()
        );
        // The instrumentation bit too: 0 in every status word an RT sends.
        let s = StatusWord::decode(Word::command_status(0x2800 | 1 << 9)).unwrap();
        assert!(s.instrumentation && !s.is_standard());
        assert!(matches!(
            Word::from_manchester(1 << 40 | Word::data(0).manchester()),
            Err(WordError::BeyondWord { .. })
        ));
    }

    #[test]
    fn mode_code_table() {
        for code in 0..32u8 {
            let m = ModeCode::from_code(code).unwrap();
            assert_eq!(m.code(), code);
            assert_eq!(m.data_word().is_some(), matches!(code, 16..=21), "{code}");
        }
        assert_eq!(
            ModeCode::TransmitVectorWord.data_word(),
            Some(DataDirection::Transmit)
        );
        assert_eq!(
            ModeCode::TransmitLastCommand.data_word(),
            Some(DataDirection::Transmit)
        );
        assert_eq!(
            ModeCode::TransmitBitWord.data_word(),
            Some(DataDirection::Transmit)
        );
        assert_eq!(
            ModeCode::SynchronizeWithData.data_word(),
            Some(DataDirection::Receive)
        );
        let not_broadcast: Vec<u8> = (0..32)
            .filter(|&c| !ModeCode::from_code(c).unwrap().may_broadcast())
            .filter(|&c| !ModeCode::from_code(c).unwrap().is_reserved())
            .collect();
        assert_eq!(not_broadcast, vec![0, 2, 16, 18, 19]);
        assert_eq!(ModeCode::Other(1).code(), ModeCode::Synchronize.code());
    }

    #[test]
    fn formats_are_classified() {
        let rx = |rt, n| CommandWord::new_receive(rt, 1, n).unwrap();
        let tx = |rt, n| CommandWord::new_transmit(rt, 2, n).unwrap();
        let mode = |rt, code: u8| {
            let m = ModeCode::from_code(code).unwrap();
            CommandWord::mode(rt, m.standard_transmit_bit().unwrap_or(true), m).unwrap()
        };
        use TransferFormat as F;
        assert_eq!(F::of(&rx(1, 2), None), Ok(F::BcToRt));
        assert_eq!(F::of(&tx(1, 2), None), Ok(F::RtToBc));
        assert_eq!(F::of(&rx(1, 2), Some(&tx(2, 2))), Ok(F::RtToRt));
        assert_eq!(F::of(&mode(1, 1), None), Ok(F::ModeNoData));
        assert_eq!(F::of(&mode(1, 16), None), Ok(F::ModeDataTransmit));
        assert_eq!(F::of(&mode(1, 17), None), Ok(F::ModeDataReceive));
        assert_eq!(F::of(&rx(31, 2), None), Ok(F::BroadcastBcToRt));
        assert_eq!(F::of(&rx(31, 2), Some(&tx(2, 2))), Ok(F::BroadcastRtToRt));
        assert_eq!(F::of(&mode(31, 1), None), Ok(F::BroadcastModeNoData));
        assert_eq!(F::of(&mode(31, 17), None), Ok(F::BroadcastModeDataReceive));

        assert_eq!(
            F::of(&tx(31, 2), None),
            Err(TransferError::BroadcastTransmit)
        );
        for code in [0, 2, 16, 18, 19] {
            assert_eq!(
                F::of(&mode(31, code), None),
                Err(TransferError::ModeNotBroadcastable { code })
            );
        }
        assert_eq!(
            F::of(&mode(1, 9), None),
            Err(TransferError::ReservedModeCode { code: 9 })
        );
        let wrong_tr = CommandWord::mode(1, true, ModeCode::SynchronizeWithData).unwrap();
        assert!(matches!(
            F::of(&wrong_tr, None),
            Err(TransferError::ModeDirection { .. })
        ));
        // Subaddress 31 is a mode code too.
        let sa31 = CommandWord {
            rt: 1,
            transmit: true,
            subaddress: 31,
            count: 2,
        };
        assert_eq!(F::of(&sa31, None), Ok(F::ModeNoData));

        assert_eq!(
            F::of(&tx(1, 2), Some(&tx(2, 2))),
            Err(TransferError::RtToRtFirstNotReceive)
        );
        assert_eq!(
            F::of(&rx(1, 2), Some(&rx(2, 2))),
            Err(TransferError::RtToRtSecondNotTransmit)
        );
        assert_eq!(
            F::of(&rx(1, 2), Some(&tx(31, 2))),
            Err(TransferError::RtToRtSecondNotTransmit)
        );
        assert_eq!(
            F::of(&rx(1, 2), Some(&tx(1, 2))),
            Err(TransferError::RtToRtSameTerminal { rt: 1 })
        );
        assert_eq!(
            F::of(&rx(1, 2), Some(&tx(2, 3))),
            Err(TransferError::RtToRtCountMismatch {
                receive: 2,
                transmit: 3
            })
        );
        assert_eq!(
            F::of(&mode(1, 1), Some(&tx(2, 3))),
            Err(TransferError::RtToRtModeCode)
        );
    }

    #[test]
    fn durations_match_hand_counts() {
        let t = Timing::default();
        assert!(t.validate().is_ok());
        let s = StatusWord::clear;

        // BC→RT, 2 words: 3 words + response + status + gap = 60 + 8 + 20 + 4.
        let bc_rt = Transfer::new(
            CommandWord::new_receive(5, 1, 2).unwrap(),
            None,
            vec![1, 2],
            vec![s(5)],
        )
        .unwrap();
        assert_eq!(bc_rt.words_on_wire().len(), 4);
        assert_eq!(bc_rt.words_on_wire()[1], Word::data(1));
        assert_eq!(bc_rt.words_on_wire()[3], s(5).encode().unwrap());
        assert_eq!(bc_rt.duration_us(&t), 92.0);

        // RT→BC, 3 words: command, response, status, 3 data, gap.
        let rt_bc = Transfer::new(
            CommandWord::new_transmit(4, 3, 3).unwrap(),
            None,
            vec![7, 8, 9],
            vec![s(4)],
        )
        .unwrap();
        assert_eq!(rt_bc.words_on_wire()[1], s(4).encode().unwrap());
        assert_eq!(rt_bc.words_on_wire()[4], Word::data(9));
        assert_eq!(rt_bc.duration_us(&t), 20.0 + 8.0 + 20.0 + 60.0 + 4.0);

        // RT→RT, 2 words: rx cmd, tx cmd, response, tx status, 2 data, response, rx status, gap.
        let rt_rt = Transfer::new(
            CommandWord::new_receive(1, 1, 2).unwrap(),
            Some(CommandWord::new_transmit(2, 2, 2).unwrap()),
            vec![10, 11],
            vec![s(2), s(1)],
        )
        .unwrap();
        let w = rt_rt.words_on_wire();
        assert_eq!(w.len(), 6);
        assert_eq!(
            w[1],
            CommandWord::new_transmit(2, 2, 2)
                .unwrap()
                .encode()
                .unwrap()
        );
        assert_eq!(w[2], s(2).encode().unwrap());
        assert_eq!(w[3], Word::data(10));
        assert_eq!(w[5], s(1).encode().unwrap());
        assert_eq!(
            rt_rt.duration_us(&t),
            40.0 + 8.0 + 20.0 + 40.0 + 8.0 + 20.0 + 4.0
        );

        // Broadcast BC→RT, 2 words: no status, no response.
        let bcast = Transfer::new(
            CommandWord::new_receive(31, 1, 2).unwrap(),
            None,
            vec![1, 2],
            vec![],
        )
        .unwrap();
        assert_eq!(bcast.duration_us(&t), 64.0);

        // Broadcast RT→RT: only the transmitter answers.
        let bcast_rt = Transfer::new(
            CommandWord::new_receive(31, 1, 1).unwrap(),
            Some(CommandWord::new_transmit(2, 2, 1).unwrap()),
            vec![3],
            vec![s(2)],
        )
        .unwrap();
        assert_eq!(bcast_rt.duration_us(&t), 40.0 + 8.0 + 20.0 + 20.0 + 4.0);

        // Mode codes: no data 2 words + response; with data 3 words + response; broadcast.
        let m = |rt, code, data: Vec<u16>, st: Vec<StatusWord>| {
            let c = ModeCode::from_code(code).unwrap();
            Transfer::new(
                CommandWord::mode(rt, c.standard_transmit_bit().unwrap(), c).unwrap(),
                None,
                data,
                st,
            )
        };
        assert_eq!(m(3, 2, vec![], vec![s(3)]).unwrap().duration_us(&t), 52.0);
        let vector = m(3, 16, vec![0xBEEF], vec![s(3)]).unwrap();
        assert_eq!(vector.words_on_wire()[2], Word::data(0xBEEF));
        assert_eq!(vector.duration_us(&t), 72.0);
        let sync = m(3, 17, vec![0x1234], vec![s(3)]).unwrap();
        assert_eq!(sync.words_on_wire()[1], Word::data(0x1234));
        assert_eq!(sync.duration_us(&t), 72.0);
        assert_eq!(m(31, 1, vec![], vec![]).unwrap().duration_us(&t), 24.0);
        assert_eq!(m(31, 17, vec![5], vec![]).unwrap().duration_us(&t), 44.0);
    }

    #[test]
    fn transfers_check_their_words() {
        let c = CommandWord::new_receive(5, 1, 2).unwrap();
        assert!(matches!(
            Transfer::new(c, None, vec![1], vec![StatusWord::clear(5)]),
            Err(TransferError::DataWordCount {
                expected: 2,
                got: 1,
                ..
            })
        ));
        assert!(matches!(
            Transfer::new(c, None, vec![1, 2], vec![]),
            Err(TransferError::StatusCount {
                expected: 1,
                got: 0,
                ..
            })
        ));
        assert_eq!(
            Transfer::new(c, None, vec![1, 2], vec![StatusWord::clear(6)]),
            Err(TransferError::StatusAddress {
                expected: 5,
                got: 6
            })
        );
    }

    #[test]
    fn timing_validation() {
        // MIL-STD-1553B, measured mid-parity to mid-sync (dead time + 2 µs): the intermessage
        // gap at least 4 µs, the response time 4..=12 µs, the minimum no-response time-out
        // 14 µs.
        let ok = Timing::default();
        assert!(ok.validate().is_ok());
        for legal in [
            Timing {
                response_us: 2.0,
                ..ok
            },
            Timing {
                response_us: 10.0,
                ..ok
            },
            Timing {
                intermessage_gap_us: 2.0,
                ..ok
            },
            Timing {
                no_response_timeout_us: 12.0,
                ..ok
            },
        ] {
            assert!(legal.validate().is_ok(), "{legal:?}");
        }
        for bad in [
            // A 12 µs dead time is a 14 µs response, beyond the standard's 12.
            Timing {
                response_us: 12.0,
                ..ok
            },
            Timing {
                response_us: 1.9,
                ..ok
            },
            // No gap at all, or less than 4 µs mid-parity to mid-sync.
            Timing {
                intermessage_gap_us: 0.0,
                ..ok
            },
            Timing {
                intermessage_gap_us: 1.5,
                ..ok
            },
            // A timeout shorter than the standard's 14 µs.
            Timing {
                no_response_timeout_us: 11.0,
                ..ok
            },
            Timing {
                response_us: 3.0 - 1.5,
                ..ok
            },
            Timing {
                response_us: f64::NAN,
                ..ok
            },
            Timing {
                intermessage_gap_us: -1.0,
                ..ok
            },
            Timing { word_us: 0.0, ..ok },
            Timing {
                no_response_timeout_us: 8.0,
                ..ok
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    proptest! {
        #[test]
        fn command_round_trip(c in cmd_strategy()) {
            prop_assert_eq!(CommandWord::decode(c.encode().unwrap()), Ok(c));
        }

        #[test]
        fn status_round_trip(s in status_strategy()) {
            prop_assert_eq!(StatusWord::decode(s.encode().unwrap()), Ok(s));
        }

        #[test]
        fn manchester_round_trip(w in word_strategy()) {
            prop_assert_eq!(Word::from_manchester(w.manchester()), Ok(w));
            prop_assert_eq!(Word::from_parts(w.kind, w.bits, w.parity_bit()), Ok(w));
        }

        #[test]
        fn any_flipped_half_bit_is_refused(w in word_strategy(), half in 0u32..40) {
            let flipped = w.manchester() ^ (1u64 << half);
            let err = Word::from_manchester(flipped).unwrap_err();
            if half >= 34 {
                prop_assert!(matches!(err, WordError::InvalidSync { .. }), "{:?}", err);
            } else {
                let bit_time = (19 - half / 2) as u8;
                prop_assert_eq!(err, WordError::ManchesterViolation { bit_time });
            }
        }

        #[test]
        fn any_flipped_data_bit_is_a_parity_error(w in word_strategy(), bit in 0u32..16) {
            let bits = w.bits ^ (1 << bit);
            prop_assert_eq!(
                Word::from_parts(w.kind, bits, w.parity_bit()),
                Err(WordError::Parity { bits, parity_bit: w.parity_bit() })
            );
            // The same on the wire: both halves of that bit time inverted.
            let shift = 2 * (bit + 1);
            let on_wire = w.manchester() ^ (0b11u64 << shift);
            let decoded = Word::from_manchester(on_wire);
            prop_assert!(matches!(decoded, Err(WordError::Parity { .. })), "{:?}", decoded);
        }

        #[test]
        fn decoders_never_panic(raw in any::<u64>(), bits in any::<u16>(), p in any::<bool>()) {
            let _ = Word::from_manchester(raw);
            for kind in [WordKind::CommandStatus, WordKind::Data] {
                let _ = Word::from_parts(kind, bits, p);
                let _ = CommandWord::decode(Word { kind, bits });
                let _ = StatusWord::decode(Word { kind, bits });
            }
        }

        #[test]
        fn transfers_never_panic(
            a in (any::<u8>(), any::<bool>(), any::<u8>(), any::<u8>()),
            b in proptest::option::of((any::<u8>(), any::<bool>(), any::<u8>(), any::<u8>())),
            data in proptest::collection::vec(any::<u16>(), 0..34),
            st in proptest::collection::vec(status_strategy(), 0..3),
        ) {
            let mk = |(rt, transmit, subaddress, count)| CommandWord { rt, transmit, subaddress, count };
            let c = mk(a);
            let second = b.map(mk);
            let _ = TransferFormat::of(&c, second.as_ref());
            if let Ok(t) = Transfer::new(c, second, data, st) {
                prop_assert_eq!(
                    t.words_on_wire().len(),
                    1 + usize::from(second.is_some()) + t.data().len() + t.statuses().len()
                );
            }
        }
    }
}

//! Avionics buses (DESIGN.md §8): the words and frames that carry every message between the
//! flight computer and the parts, and the time they take on the wire.
//!
//! - [`mil1553`]: MIL-STD-1553B (GJB 289A) words in Manchester II, command and status words,
//!   mode codes, the ten transfer formats and their wire time in µs.
//! - [`link458`]: the "458" serial link frame (sync, length, addresses, id, sequence,
//!   payload, CRC-16/CCITT-FALSE), a streaming reader that resynchronises after a bad frame,
//!   and the asynchronous framing that turns bytes into seconds.
//! - [`icd`]: the messages as an interface control document declares them, the one typed
//!   codec of every payload.
//! - [`scaling`]: fixed-point scaling of a physical quantity into a raw field, declared once
//!   so that the encoder and the decoder cannot disagree.
//!
//! This module knows nothing of the simulation's clock or of which message goes where: it
//! is the codec and timing layer that a bus controller and the recorder are built on.

pub mod icd;
pub mod link458;
pub mod mil1553;
pub mod scaling;

pub use link458::{
    Frame, FrameError, FrameReader, LinkFraming, NodeFilter, Parity, crc16_ccitt_false,
};
pub use mil1553::{
    CommandWord, DataDirection, ModeCode, StatusWord, Timing, Transfer, TransferError,
    TransferFormat, Word, WordError, WordKind,
};
pub use scaling::{Encoded, FixedPoint, ScalingError};

use scaling::round_half_away;

/// The time `us` microseconds after `t_s`, s, counted on a 0.1 µs integer clock (the
/// resolution of every wire time of the standard's words, gaps and responses), so that the
/// record's times are exact decimals and a sum of wire times carries no float noise.
pub fn wire_time(t_s: f64, us: f64) -> f64 {
    let ticks = wire_ticks(t_s) + round_half_away(us * 10.0) as i64;
    // One division of two integers exact in f64: the nearest double to the decimal.
    ticks as f64 / 1e7
}

/// A time on the 0.1 µs wire clock, ticks (10 MHz) from t = 0: exact for every time
/// [`wire_time`] gives.
pub fn wire_ticks(t_s: f64) -> i64 {
    round_half_away(t_s * 1e7) as i64
}

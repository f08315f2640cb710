//! The "458" serial link (DESIGN.md §8): a point-to-point / multidrop RS-422/485-style link
//! that carries the boosters' swing angles and the rocket's height.
//!
//! The paper does not define it, so this is rocketsim's frame, big-endian:
//!
//! ```text
//! offset  0    1    2..4     4       5      6    7    8..8+n   8+n..10+n
//!         EB   90   length   source  dest   id   seq  payload  CRC
//! ```
//!
//! - `length` (u16) counts the payload bytes only (`n`), so a frame is `n + 10` bytes
//!   ([`FRAME_OVERHEAD`]); at most [`MAX_PAYLOAD`] bytes.
//! - The CRC is CRC-16/CCITT-FALSE ([`crc16_ccitt_false`]) over every byte after the sync and
//!   before the CRC (length, source, destination, id, sequence, payload), sent big-endian.
//!
//! [`Frame::decode`] takes exactly one frame; [`FrameReader`] finds frames in a byte stream
//! and resynchronises after garbage or a corrupted frame; configured as a node's receiver
//! ([`FrameReader::for_node`]) it takes only the frames addressed to it, of its interface
//! control document's length, and drops what it holds when the line has been idle between
//! frames ([`FrameReader::idle`]). [`LinkFraming`] is the declared asynchronous framing
//! (start, data, parity, stop bits) that turns bytes into seconds.

use serde::{Deserialize, Serialize};

/// The two sync bytes that start every frame.
pub const SYNC: [u8; 2] = [0xEB, 0x90];
/// Bytes before the payload: sync 2, length 2, source, destination, id, sequence.
pub const HEADER_LEN: usize = 8;
/// Bytes of a frame besides its payload: the header and the 2-byte CRC.
pub const FRAME_OVERHEAD: usize = HEADER_LEN + 2;
/// The largest payload, bytes. Small on purpose: the link carries a few scaled angles and a
/// height, and a small bound means a corrupted length field is mostly caught at once (and
/// otherwise stalls a [`FrameReader`] for at most this many bytes before the CRC refuses it).
pub const MAX_PAYLOAD: usize = 255;

/// CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor
/// (check value 0x29B1 for `b"123456789"`). Bitwise: the frames are short and the link slow,
/// so a table would buy nothing.
pub fn crc16_ccitt_false(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &byte in bytes {
        crc ^= u16::from(byte) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// Why bytes are not a frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The first two bytes are not the sync `EB 90`.
    #[error("bad sync {:02X} {:02X}: a frame starts with EB 90", .found[0], .found[1])]
    BadSync {
        /// The two bytes found.
        found: [u8; 2],
    },
    /// Fewer bytes than the frame needs (the header, or the whole frame its length gives).
    #[error("truncated frame: needs {needed} bytes, got {got}")]
    Truncated {
        /// Bytes needed: the header + CRC while the length is unknown, else the whole frame.
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// Bytes after the end of the one frame (its length field says where it ends).
    #[error("{extra} bytes after the end of the frame")]
    TrailingBytes {
        /// Bytes beyond the frame.
        extra: usize,
    },
    /// The length field is not the one the receiving node's interface control document
    /// gives its frames (a corrupted length byte, or a false sync inside a payload).
    #[error("payload length {length} bytes is not the {expected} bytes this node's frames have")]
    WrongLength {
        /// The length found, bytes.
        length: usize,
        /// The length of this node's frames, bytes.
        expected: usize,
    },
    /// The length field (or a payload to encode) is above [`MAX_PAYLOAD`].
    #[error("payload length {length} bytes is above the maximum {max}")]
    LengthTooLarge {
        /// The length found or asked for, bytes.
        length: usize,
        /// [`MAX_PAYLOAD`].
        max: usize,
    },
    /// The CRC over length..payload does not match the one received.
    #[error("CRC mismatch: computed {computed:#06X}, received {received:#06X}")]
    Crc {
        /// CRC of the bytes received.
        computed: u16,
        /// CRC field received.
        received: u16,
    },
}

/// One frame: addresses, message id, sequence number and payload.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Frame {
    /// Sending node's address.
    pub source: u8,
    /// Receiving node's address.
    pub destination: u8,
    /// Message id (which message type the payload is).
    pub id: u8,
    /// Sequence number, wrapping; lets the receiver count lost frames.
    pub sequence: u8,
    /// The message's bytes, at most [`MAX_PAYLOAD`].
    pub payload: Vec<u8>,
}

impl Frame {
    /// The frame's length on the wire, bytes: payload + [`FRAME_OVERHEAD`].
    pub fn wire_len(&self) -> usize {
        self.payload.len() + FRAME_OVERHEAD
    }

    /// The frame's bytes; refuses a payload above [`MAX_PAYLOAD`].
    pub fn encode(&self) -> Result<Vec<u8>, FrameError> {
        let n = self.payload.len();
        if n > MAX_PAYLOAD {
            return Err(FrameError::LengthTooLarge {
                length: n,
                max: MAX_PAYLOAD,
            });
        }
        let mut out = Vec::with_capacity(self.wire_len());
        out.extend_from_slice(&SYNC);
        // n <= MAX_PAYLOAD < 65536.
        out.extend_from_slice(&(n as u16).to_be_bytes());
        out.extend_from_slice(&[self.source, self.destination, self.id, self.sequence]);
        out.extend_from_slice(&self.payload);
        let crc = crc16_ccitt_false(&out[SYNC.len()..]);
        out.extend_from_slice(&crc.to_be_bytes());
        Ok(out)
    }

    /// Exactly one whole frame from `bytes`. Checks in wire order: the sync, the header, the
    /// length, the whole frame's presence, no trailing bytes, then the CRC.
    pub fn decode(bytes: &[u8]) -> Result<Frame, FrameError> {
        let total = check_header(bytes)?;
        if bytes.len() < total {
            return Err(FrameError::Truncated {
                needed: total,
                got: bytes.len(),
            });
        }
        if bytes.len() > total {
            return Err(FrameError::TrailingBytes {
                extra: bytes.len() - total,
            });
        }
        check_crc_and_build(bytes)
    }
}

/// Checks the sync, the header's presence and the length; gives the whole frame's length.
fn check_header(bytes: &[u8]) -> Result<usize, FrameError> {
    if bytes.len() < SYNC.len() {
        return Err(FrameError::Truncated {
            needed: FRAME_OVERHEAD,
            got: bytes.len(),
        });
    }
    if bytes[..2] != SYNC {
        return Err(FrameError::BadSync {
            found: [bytes[0], bytes[1]],
        });
    }
    if bytes.len() < HEADER_LEN {
        return Err(FrameError::Truncated {
            needed: FRAME_OVERHEAD,
            got: bytes.len(),
        });
    }
    let length = usize::from(u16::from_be_bytes([bytes[2], bytes[3]]));
    if length > MAX_PAYLOAD {
        return Err(FrameError::LengthTooLarge {
            length,
            max: MAX_PAYLOAD,
        });
    }
    Ok(length + FRAME_OVERHEAD)
}

/// The frame in `bytes`, which [`check_header`] has passed and which is exactly one frame long.
fn check_crc_and_build(bytes: &[u8]) -> Result<Frame, FrameError> {
    let crc_at = bytes.len() - 2;
    let computed = crc16_ccitt_false(&bytes[SYNC.len()..crc_at]);
    let received = u16::from_be_bytes([bytes[crc_at], bytes[crc_at + 1]]);
    if computed != received {
        return Err(FrameError::Crc { computed, received });
    }
    Ok(Frame {
        source: bytes[4],
        destination: bytes[5],
        id: bytes[6],
        sequence: bytes[7],
        payload: bytes[HEADER_LEN..crc_at].to_vec(),
    })
}

/// What a receiving node takes: the frames addressed to it, of the length its interface
/// control document gives them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeFilter {
    /// The node's address: frames to any other destination are passed over.
    pub destination: u8,
    /// The payload length of its frames, bytes: a header with any other is refused at once.
    pub payload_len: usize,
}

/// Finds frames in a byte stream that may hold garbage, lost bytes and corrupted frames.
///
/// Bytes before a sync pair are dropped (and counted in [`FrameReader::discarded`]). A
/// candidate frame whose length is too large or whose CRC is wrong is reported once as an
/// error, and the search resumes just after its sync — not after its claimed end — so a
/// corrupted frame, even one whose length field was hit, costs only itself: the frames that
/// follow are still found.
///
/// Left at that ([`FrameReader::new`]), a frame whose corrupted length claims more bytes
/// than have arrived is held until they do: up to [`MAX_PAYLOAD`] + [`FRAME_OVERHEAD`]
/// bytes, the frames in them delivered late. A node's receiver ([`FrameReader::for_node`])
/// does not wait: it passes over a header addressed elsewhere, refuses at once one whose
/// length is not its frames' (a corrupted length byte, a false sync inside a payload), and
/// told that the line has been idle between frames ([`FrameReader::idle`]) drops whatever
/// candidate it still holds. One corrupted byte then costs the frame it is in, and nothing
/// waits past the next idle line.
#[derive(Debug, Clone, Default)]
pub struct FrameReader {
    buffer: Vec<u8>,
    discarded: usize,
    filter: Option<NodeFilter>,
    /// An idle line this long ends the frame held, s.
    resync_idle_s: Option<f64>,
    passed_over: usize,
}

impl FrameReader {
    /// An empty reader that takes every well-formed frame.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty reader for the node `filter` describes, that drops what it holds when the
    /// line has been idle for `resync_idle_s` seconds or more (see
    /// [`LinkFraming::resync_idle_s`]).
    pub fn for_node(filter: NodeFilter, resync_idle_s: f64) -> Self {
        Self {
            filter: Some(filter),
            resync_idle_s: Some(resync_idle_s),
            ..Self::default()
        }
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buffer.extend_from_slice(bytes);
    }

    /// The line has been idle for `gap_s` seconds since the last byte pushed. If that is the
    /// resynchronising idle time or more, whatever is held is dropped: a candidate frame's
    /// start (its bytes will not come now) is returned as the error it was, garbage silently.
    /// The next byte is looked at as the start of a frame.
    pub fn idle(&mut self, gap_s: f64) -> Option<FrameError> {
        let limit = self.resync_idle_s?;
        if !(gap_s >= limit) || self.buffer.is_empty() {
            return None;
        }
        let held = self.buffer.len();
        let cut = (held >= SYNC.len() && self.buffer[..2] == SYNC).then(|| {
            let needed = check_header(&self.buffer).unwrap_or(FRAME_OVERHEAD);
            FrameError::Truncated { needed, got: held }
        });
        self.drop_front(held);
        cut
    }

    /// Bytes held, waiting for the rest of a frame (or for the byte after a lone `EB`).
    pub fn buffered(&self) -> usize {
        self.buffer.len()
    }

    /// Bytes dropped so far: garbage before a sync, the sync of every refused or passed-over
    /// candidate, and what an idle line ended.
    pub fn discarded(&self) -> usize {
        self.discarded
    }

    /// Headers addressed to another node, passed over.
    pub fn passed_over(&self) -> usize {
        self.passed_over
    }

    fn drop_front(&mut self, n: usize) {
        self.buffer.drain(..n);
        self.discarded += n;
    }

    /// The next frame, or the error of the next refused candidate; `None` when more bytes
    /// are needed. Call it until it returns `None` after each [`FrameReader::push`].
    pub fn next_frame(&mut self) -> Option<Result<Frame, FrameError>> {
        loop {
            // Skip to the first sync pair; keep a trailing EB, whose 90 may be on its way.
            let start = self.buffer.windows(2).position(|w| w == SYNC);
            match start {
                Some(at) => self.drop_front(at),
                None => {
                    let keep = usize::from(self.buffer.last() == Some(&SYNC[0]));
                    self.drop_front(self.buffer.len() - keep);
                    return None;
                }
            }
            let total = match check_header(&self.buffer) {
                Ok(total) => total,
                Err(FrameError::Truncated { .. }) => return None,
                Err(e) => {
                    self.drop_front(SYNC.len());
                    return Some(Err(e));
                }
            };
            if let Some(f) = self.filter {
                // The header is whole: its address and length are known before the payload.
                if self.buffer[5] != f.destination {
                    self.drop_front(SYNC.len());
                    self.passed_over += 1;
                    continue;
                }
                let length = total - FRAME_OVERHEAD;
                if length != f.payload_len {
                    self.drop_front(SYNC.len());
                    return Some(Err(FrameError::WrongLength {
                        length,
                        expected: f.payload_len,
                    }));
                }
            }
            if self.buffer.len() < total {
                return None;
            }
            return match check_crc_and_build(&self.buffer[..total]) {
                Ok(frame) => {
                    self.buffer.drain(..total);
                    Some(Ok(frame))
                }
                Err(e) => {
                    self.drop_front(SYNC.len());
                    Some(Err(e))
                }
            };
        }
    }
}

/// Character times of idle line after which a receiver takes the frame it holds as ended. A
/// sender puts a frame's characters back to back ([`LinkFraming::transmit_time_s`]), so inside
/// a frame the line is never idle for even one; between frames it is idle for most of a
/// computer cycle. 3.5 is the silence the Modbus serial line puts between its frames.
pub const RESYNC_IDLE_CHARACTERS: f64 = 3.5;

/// Parity bit of the asynchronous framing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Parity {
    /// No parity bit.
    None,
    /// Even parity bit.
    Even,
    /// Odd parity bit.
    Odd,
}

/// The link's declared asynchronous framing: each byte goes as a start bit, the data bits,
/// an optional parity bit and the stop bits, back to back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFraming {
    /// Bit rate, bit/s.
    pub baud: f64,
    /// Data bits per character, 5..=8 (the 458 frame needs 8: its bytes are arbitrary).
    pub data_bits: u8,
    /// Parity bit.
    pub parity: Parity,
    /// Stop bits, 1 or 2.
    pub stop_bits: u8,
}

impl LinkFraming {
    /// Checks the framing; the message says what would be valid.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.baud > 0.0 && self.baud.is_finite()) {
            return Err(format!(
                "baud = {}: the bit rate must be finite and > 0 bit/s",
                self.baud
            ));
        }
        if !(5..=8).contains(&self.data_bits) {
            return Err(format!(
                "data_bits = {}: valid is 5..=8 (8 to carry the 458 frame)",
                self.data_bits
            ));
        }
        if !(1..=2).contains(&self.stop_bits) {
            return Err(format!("stop_bits = {}: valid is 1 or 2", self.stop_bits));
        }
        Ok(())
    }

    /// Bits on the wire per byte: 1 start + data + parity (0 or 1) + stop.
    pub fn bits_per_byte(&self) -> u32 {
        1 + u32::from(self.data_bits)
            + u32::from(self.parity != Parity::None)
            + u32::from(self.stop_bits)
    }

    /// Time to send `n_bytes` back to back, s: `n_bytes · bits_per_byte / baud` (no idle time
    /// between bytes). Meaningful only for a framing that passes [`LinkFraming::validate`].
    pub fn transmit_time_s(&self, n_bytes: usize) -> f64 {
        n_bytes as f64 * f64::from(self.bits_per_byte()) / self.baud
    }

    /// The idle line after which a receiver drops the frame it holds, s:
    /// [`RESYNC_IDLE_CHARACTERS`] character times.
    pub fn resync_idle_s(&self) -> f64 {
        RESYNC_IDLE_CHARACTERS * f64::from(self.bits_per_byte()) / self.baud
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn frame_strategy() -> impl Strategy<Value = Frame> {
        (
            any::<[u8; 4]>(),
            proptest::collection::vec(any::<u8>(), 0..=MAX_PAYLOAD),
        )
            .prop_map(|(h, payload)| Frame {
                source: h[0],
                destination: h[1],
                id: h[2],
                sequence: h[3],
                payload,
            })
    }

    fn sample(sequence: u8, n: usize) -> Frame {
        // Payload bytes below 0x80 hold no EB 90, so the stream tests know every sync.
        Frame {
            source: 0x11,
            destination: 0x22,
            id: 0x05,
            sequence,
            payload: (0..n).map(|i| (i * 7 % 128) as u8).collect(),
        }
    }

    fn drain(reader: &mut FrameReader) -> Vec<Result<Frame, FrameError>> {
        std::iter::from_fn(|| reader.next_frame()).collect()
    }

    #[test]
    fn crc_check_value() {
        assert_eq!(crc16_ccitt_false(b"123456789"), 0x29B1);
        assert_eq!(crc16_ccitt_false(b""), 0xFFFF);
    }

    #[test]
    fn layout() {
        let f = Frame {
            source: 1,
            destination: 2,
            id: 3,
            sequence: 4,
            payload: vec![0xAA, 0xBB],
        };
        let bytes = f.encode().unwrap();
        assert_eq!(&bytes[..8], &[0xEB, 0x90, 0x00, 0x02, 1, 2, 3, 4]);
        assert_eq!(&bytes[8..10], &[0xAA, 0xBB]);
        let crc = crc16_ccitt_false(&bytes[2..10]);
        assert_eq!(&bytes[10..], &crc.to_be_bytes());
        assert_eq!(bytes.len(), f.wire_len());
        assert_eq!(Frame::decode(&bytes), Ok(f));
    }

    #[test]
    fn payload_limit() {
        let mut f = sample(0, MAX_PAYLOAD);
        assert!(f.encode().is_ok());
        f.payload.push(0);
        assert_eq!(
            f.encode(),
            Err(FrameError::LengthTooLarge {
                length: MAX_PAYLOAD + 1,
                max: MAX_PAYLOAD
            })
        );
        let mut bytes = sample(0, 3).encode().unwrap();
        bytes[2] = 0x01;
        assert!(matches!(
            Frame::decode(&bytes),
            Err(FrameError::LengthTooLarge { length: 259, .. })
        ));
    }

    #[test]
    fn decode_errors() {
        let bytes = sample(9, 4).encode().unwrap();
        assert_eq!(
            Frame::decode(&bytes[..1]),
            Err(FrameError::Truncated { needed: 10, got: 1 })
        );
        assert_eq!(
            Frame::decode(&bytes[..5]),
            Err(FrameError::Truncated { needed: 10, got: 5 })
        );
        assert_eq!(
            Frame::decode(&bytes[..13]),
            Err(FrameError::Truncated {
                needed: 14,
                got: 13
            })
        );
        let mut long = bytes.clone();
        long.push(0);
        assert_eq!(
            Frame::decode(&long),
            Err(FrameError::TrailingBytes { extra: 1 })
        );
        let mut bad_sync = bytes.clone();
        bad_sync[1] = 0x91;
        assert_eq!(
            Frame::decode(&bad_sync),
            Err(FrameError::BadSync {
                found: [0xEB, 0x91]
            })
        );
        let mut bad_crc = bytes.clone();
        bad_crc[13] ^= 1;
        assert!(matches!(
            Frame::decode(&bad_crc),
            Err(FrameError::Crc { .. })
        ));
    }

    #[test]
    fn every_lost_byte_and_flipped_bit_is_refused() {
        for n in [0, 1, 12, 40] {
            let bytes = sample(3, n).encode().unwrap();
            for at in 0..bytes.len() {
                let mut lost = bytes.clone();
                lost.remove(at);
                assert!(Frame::decode(&lost).is_err(), "n {n}, byte {at} lost");
                for bit in 0..8 {
                    let mut flipped = bytes.clone();
                    flipped[at] ^= 1 << bit;
                    assert!(
                        Frame::decode(&flipped).is_err(),
                        "n {n}, byte {at} bit {bit}"
                    );
                }
            }
        }
    }

    #[test]
    fn reader_skips_garbage_and_recovers_after_a_corrupted_frame() {
        let (a, b, c) = (sample(1, 12), sample(2, 5), sample(3, 0));
        let mut stream = vec![0x00, 0xEB, 0x13, 0x90, 0xEB];
        stream.extend(a.encode().unwrap());
        let mut corrupted = b.encode().unwrap();
        corrupted[9] ^= 0x40;
        stream.extend(corrupted);
        stream.extend(c.encode().unwrap());

        let mut reader = FrameReader::new();
        reader.push(&stream);
        let got = drain(&mut reader);
        assert_eq!(got.len(), 3, "{got:?}");
        assert_eq!(got[0], Ok(a.clone()));
        assert!(matches!(got[1], Err(FrameError::Crc { .. })));
        assert_eq!(got[2], Ok(c.clone()));
        assert_eq!(reader.buffered(), 0);
        assert_eq!(reader.discarded(), 5 + 2 + (b.wire_len() - 2));

        // The same stream one byte at a time.
        let mut reader = FrameReader::new();
        let mut got = Vec::new();
        for byte in &stream {
            reader.push(std::slice::from_ref(byte));
            got.extend(drain(&mut reader));
        }
        assert_eq!(got.len(), 3);
        assert_eq!(got[0], Ok(a));
        assert_eq!(got[2], Ok(c));
    }

    #[test]
    fn reader_recovers_after_a_corrupted_length() {
        let (a, b) = (sample(1, 12), sample(2, 3));
        let mut stream = a.encode().unwrap();
        stream[3] = 40; // claims 40 payload bytes: swallows b while waiting for them.
        stream.extend(b.encode().unwrap());
        stream.extend(vec![0u8; 64]);
        let mut reader = FrameReader::new();
        reader.push(&stream);
        let got = drain(&mut reader);
        assert!(matches!(got[0], Err(FrameError::Crc { .. })), "{got:?}");
        assert_eq!(got[1], Ok(b));
        assert_eq!(got.len(), 2);
    }

    /// Frames as the computer sends them to the boosters: from node 1 to node 2, message 1,
    /// numbered, 18 payload bytes (the height and four engines' two angles, one word each).
    fn to_boosters(n: usize) -> Vec<Vec<u8>> {
        (0..n)
            .map(|k| {
                Frame {
                    source: 1,
                    destination: 2,
                    id: 1,
                    sequence: k as u8,
                    payload: (0..18).map(|i| ((i * 13 + k * 5) % 128) as u8).collect(),
                }
                .encode()
                .unwrap()
            })
            .collect()
    }

    /// The boosters' receiver on a 115 200 bit/s 8E1 line.
    fn boosters() -> FrameReader {
        let line = LinkFraming {
            baud: 115_200.0,
            data_bits: 8,
            parity: Parity::Even,
            stop_bits: 1,
        };
        FrameReader::for_node(
            NodeFilter {
                destination: 2,
                payload_len: 18,
            },
            line.resync_idle_s(),
        )
    }

    /// Each frame's bytes pushed as the burst they are on the line, a computer cycle (20 ms)
    /// of idle line between bursts: the sequence number of every frame taken, with the burst
    /// after which it came out.
    fn deliveries(reader: &mut FrameReader, bursts: &[Vec<u8>]) -> Vec<(u8, usize)> {
        let mut out = Vec::new();
        for (k, burst) in bursts.iter().enumerate() {
            if k > 0 {
                reader.idle(0.02);
            }
            reader.push(burst);
            out.extend(
                drain(reader)
                    .into_iter()
                    .filter_map(Result::ok)
                    .map(|f| (f.sequence, k)),
            );
        }
        out
    }

    /// Every frame but `lost`, each out of the reader with its own burst.
    fn on_time(n: usize, lost: usize) -> Vec<(u8, usize)> {
        (0..n)
            .filter(|&k| k != lost)
            .map(|k| (k as u8, k))
            .collect()
    }

    #[test]
    fn one_corrupted_length_byte_costs_the_frame_it_is_in_and_no_other() {
        // Every value either length byte of frame 4 can take but its own (510 corruptions):
        // the boosters' receiver refuses the header at once (the length is not the ICD's),
        // and every other frame comes out with its own burst.
        let frames = to_boosters(16);
        for byte in [2, 3] {
            for value in 0..=255u8 {
                let mut bursts = frames.clone();
                if bursts[4][byte] == value {
                    continue;
                }
                bursts[4][byte] = value;
                assert_eq!(
                    deliveries(&mut boosters(), &bursts),
                    on_time(16, 4),
                    "byte {byte} = {value:#04X}"
                );
            }
        }
        // A reader without the ICD's length and the idle line waits for the 265 bytes a
        // length of 255 claims: frame 4's 28 and eight and a half frames after it, so frames
        // 5 to 12 come out together with burst 13, up to 8 cycles (160 ms) late.
        let mut bursts = frames.clone();
        bursts[4][3] = 0xFF;
        let got = deliveries(&mut FrameReader::new(), &bursts);
        let late: Vec<(u8, usize)> = got
            .iter()
            .copied()
            .filter(|&(s, k)| k != usize::from(s))
            .collect();
        assert_eq!(
            late,
            (5..=12).map(|s| (s, 13)).collect::<Vec<_>>(),
            "{got:?}"
        );
    }

    #[test]
    fn a_false_sync_inside_a_payload_does_not_hold_the_next_frame() {
        // Frame 3's payload holds `EB 90`, then what reads as a header to node 2: claiming the
        // most bytes (255), or exactly a frame's (18). Its own CRC is hit, so the reader
        // resumes after its sync and finds the false one: refused at once for its length, or
        // held only until the line goes idle. The frames after it come out on time.
        for claim in [255u8, 18] {
            let mut frames = to_boosters(8);
            let payload = 8;
            frames[3][payload..payload + 8].copy_from_slice(&[0xEB, 0x90, 0, claim, 1, 2, 1, 9]);
            let crc = frames[3].len() - 1;
            frames[3][crc] ^= 0x01;
            assert_eq!(
                deliveries(&mut boosters(), &frames),
                on_time(8, 3),
                "{claim}"
            );
            if claim == 255 {
                // Without those checks the false header holds 265 bytes: all four frames
                // after it are still waiting when the eighth burst is in.
                let got = deliveries(&mut FrameReader::new(), &frames);
                assert_eq!(got, on_time(3, 3), "{got:?}");
            }
        }
    }

    #[test]
    fn frames_to_another_node_are_passed_over_and_a_frame_cut_short_ends_with_the_idle_line() {
        // Node 3's frames (another length) between the boosters': passed over, no error.
        let ours = to_boosters(6);
        let mut bursts = Vec::new();
        for (k, f) in ours.iter().enumerate() {
            bursts.push(f.clone());
            let mut other = sample(k as u8, 40);
            other.destination = 3;
            bursts.push(other.encode().unwrap());
        }
        let mut r = boosters();
        let mut errors = 0;
        let mut taken = Vec::new();
        for (k, b) in bursts.iter().enumerate() {
            if k > 0 {
                r.idle(0.02);
            }
            r.push(b);
            for got in drain(&mut r) {
                match got {
                    Ok(f) => taken.push(f.sequence),
                    Err(_) => errors += 1,
                }
            }
        }
        assert_eq!((taken, errors, r.passed_over()), ((0..6).collect(), 0, 6));
        // A frame one byte short: held until the line goes idle, then dropped as the truncated
        // frame it is (27 of 28 bytes); the next frame's sync starts afresh.
        let mut frames = to_boosters(3);
        frames[1].remove(12);
        let mut r = boosters();
        r.push(&frames[0]);
        assert_eq!(drain(&mut r).len(), 1);
        r.push(&frames[1]);
        assert!(drain(&mut r).is_empty());
        assert_eq!(r.buffered(), 27);
        // An idle line shorter than 3.5 character times is not a frame's end.
        assert_eq!(r.idle(3.0 * 11.0 / 115_200.0), None);
        assert_eq!(
            r.idle(0.02),
            Some(FrameError::Truncated {
                needed: 28,
                got: 27
            })
        );
        assert_eq!(r.buffered(), 0);
        r.push(&frames[2]);
        assert_eq!(drain(&mut r), vec![Frame::decode(&frames[2])]);
    }

    #[test]
    fn framing_115200_8e1() {
        let link = LinkFraming {
            baud: 115_200.0,
            data_bits: 8,
            parity: Parity::Even,
            stop_bits: 1,
        };
        assert_eq!(link.validate(), Ok(()));
        assert_eq!(link.bits_per_byte(), 11);
        let frame = sample(0, 12);
        assert_eq!(frame.wire_len(), 22);
        let t = link.transmit_time_s(frame.wire_len());
        assert!((t - 242.0 / 115_200.0).abs() < 1e-15);
        assert!((t * 1e3 - 2.1007).abs() < 5e-5, "{t}");
        let n81 = LinkFraming {
            parity: Parity::None,
            ..link
        };
        assert_eq!(n81.bits_per_byte(), 10);
        for bad in [
            LinkFraming { baud: 0.0, ..link },
            LinkFraming {
                baud: f64::NAN,
                ..link
            },
            LinkFraming {
                data_bits: 9,
                ..link
            },
            LinkFraming {
                data_bits: 4,
                ..link
            },
            LinkFraming {
                stop_bits: 0,
                ..link
            },
            LinkFraming {
                stop_bits: 3,
                ..link
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn framing_from_toml() {
        let link: LinkFraming =
            toml::from_str("baud = 115200.0\ndata_bits = 8\nparity = \"odd\"\nstop_bits = 2\n")
                .unwrap();
        assert_eq!(link.parity, Parity::Odd);
        assert_eq!(link.bits_per_byte(), 12);
        assert!(
            toml::from_str::<LinkFraming>(
                "baud = 1.0\ndata_bits = 8\nparity = \"none\"\nstop_bits = 1\nflow = 1\n"
            )
            .is_err()
        );
    }

    proptest! {
        #[test]
        fn round_trip(f in frame_strategy()) {
            let bytes = f.encode().unwrap();
            prop_assert_eq!(bytes.len(), f.wire_len());
            prop_assert_eq!(Frame::decode(&bytes), Ok(f));
        }

        #[test]
        fn a_flipped_bit_is_refused(f in frame_strategy(), at in any::<prop::sample::Index>(), bit in 0u8..8) {
            let mut bytes = f.encode().unwrap();
            let i = at.index(bytes.len());
            bytes[i] ^= 1 << bit;
            prop_assert!(Frame::decode(&bytes).is_err());
        }

        #[test]
        fn a_lost_byte_is_refused(f in frame_strategy(), at in any::<prop::sample::Index>()) {
            let mut bytes = f.encode().unwrap();
            bytes.remove(at.index(bytes.len()));
            prop_assert!(Frame::decode(&bytes).is_err());
        }

        #[test]
        fn reader_finds_every_good_frame(
            frames in proptest::collection::vec(frame_strategy(), 1..5),
            garbage in proptest::collection::vec(any::<u8>(), 0..20),
            chunk in 1usize..64,
        ) {
            // Garbage without EB holds no sync: a false sync there could claim bytes past the
            // end of this short stream and hold the frames behind it (see FrameReader).
            let mut stream: Vec<u8> = garbage.into_iter().filter(|&b| b != SYNC[0]).collect();
            for f in &frames {
                stream.extend(f.encode().unwrap());
            }
            let mut reader = FrameReader::new();
            let mut got = Vec::new();
            for piece in stream.chunks(chunk) {
                reader.push(piece);
                got.extend(std::iter::from_fn(|| reader.next_frame()));
            }
            let frames: Vec<_> = frames.into_iter().map(Ok).collect();
            prop_assert_eq!(got, frames);
        }

        #[test]
        fn reader_loses_only_the_corrupted_frame(
            frames in proptest::collection::vec(frame_strategy(), 2..5),
            which in any::<prop::sample::Index>(),
            at in any::<prop::sample::Index>(),
            bit in 0u8..8,
        ) {
            let bad = which.index(frames.len());
            let mut stream = Vec::new();
            for (k, f) in frames.iter().enumerate() {
                let mut bytes = f.encode().unwrap();
                if k == bad {
                    let i = at.index(bytes.len());
                    bytes[i] ^= 1 << bit;
                }
                stream.extend(bytes);
            }
            // Padding lets every candidate the corruption creates complete and fail its CRC.
            stream.extend(vec![0u8; MAX_PAYLOAD + FRAME_OVERHEAD]);
            let mut reader = FrameReader::new();
            reader.push(&stream);
            let good: Vec<Frame> =
                std::iter::from_fn(|| reader.next_frame()).filter_map(Result::ok).collect();
            let expected: Vec<Frame> = frames
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != bad)
                .map(|(_, f)| f.clone())
                .collect();
            prop_assert_eq!(good, expected);
        }

        #[test]
        fn one_corrupted_byte_costs_the_boosters_the_frame_it_is_in_alone(
            which in 0usize..10,
            at in 0usize..28,
            value in any::<u8>(),
        ) {
            // Any byte of any frame, any value: that frame is lost (unless the value is the
            // byte's own), every other comes out with its own burst.
            let mut bursts = to_boosters(10);
            let unchanged = bursts[which][at] == value;
            bursts[which][at] = value;
            let got = deliveries(&mut boosters(), &bursts);
            if unchanged {
                prop_assert_eq!(got, (0..10).map(|k| (k as u8, k)).collect::<Vec<_>>());
            } else {
                prop_assert_eq!(got, on_time(10, which));
            }
        }

        #[test]
        fn decoders_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let _ = Frame::decode(&bytes);
            let mut with_sync = SYNC.to_vec();
            with_sync.extend(&bytes);
            let _ = Frame::decode(&with_sync);
            let mut reader = FrameReader::new();
            reader.push(&bytes);
            reader.push(&with_sync);
            let mut n = 0;
            while reader.next_frame().is_some() {
                n += 1;
                prop_assert!(n <= bytes.len() + with_sync.len());
            }
            prop_assert!(reader.buffered() <= MAX_PAYLOAD + FRAME_OVERHEAD);
        }
    }
}

//! The flight's buses as a flight-test recorder writes them: IRIG 106 Chapter 10 (the 106-07
//! packet format, data type version 0x03), the file range tools read.
//!
//! The file is a sequence of packets, each a 24-byte header (sync 0xEB25, channel id, packet
//! and data lengths, data type version, a sequence number per channel, flags, data type, the
//! 48-bit relative time counter, a header checksum), its body and filler to 32 bits. Every
//! field is little-endian. In order:
//! - channel 0, the setup record (TMATS, data type 0x01): the recorder's channels by name;
//! - channel 1, time (data format 1, 0x11): UTC (`initial.epoch` plus the flight time) at
//!   the start and every second after, at the instants the 10 ms resolution of the format
//!   states exactly;
//! - channel 2, the MIL-STD-1553B network (format 1, 0x19): every transfer of both buses,
//!   packets of at most 100 ms;
//! - channel 3, the 458 link (UART format 0, 0x50): every frame's bytes as sent.
//!
//! The relative time counter counts 10 MHz ticks from the run's start (the first record, `start_s`),
//! an integer: the bus's wire times are on the same 0.1 µs grid, so every time stamp is exact.

use super::Flight;
use super::globe::epoch_minute;
use crate::bus::mil1553::MID_PARITY_TO_MID_SYNC_US;
use crate::bus::wire_ticks;
use crate::env::Epoch;
use crate::model::Vehicle;
use crate::model::network::BusRecord;

/// Chapter 10 data types this writer uses.
pub mod data_type {
    /// Computer-generated data format 1: the setup record (TMATS).
    pub const TMATS: u8 = 0x01;
    /// Time data format 1.
    pub const TIME_F1: u8 = 0x11;
    /// MIL-STD-1553 data format 1.
    pub const MIL1553_F1: u8 = 0x19;
    /// UART data format 0.
    pub const UART_F0: u8 = 0x50;
}

/// Bits of a 1553 message's block status word (its intra-packet data header).
pub mod block_status {
    /// The message was on bus B (else bus A).
    pub const BUS_B: u16 = 1 << 13;
    /// The recorder saw an error in the message (the bits below say which).
    pub const MESSAGE_ERROR: u16 = 1 << 12;
    /// An RT-to-RT transfer.
    pub const RT_TO_RT: u16 = 1 << 11;
    /// The terminal did not answer within the no-response timeout.
    pub const TIMEOUT: u16 = 1 << 9;
    /// Fewer (or more) data words than the command word asked for.
    pub const WORD_COUNT_ERROR: u16 = 1 << 5;
    /// A word failed its Manchester or parity check.
    pub const WORD_ERROR: u16 = 1 << 3;
}

/// Packet sync pattern.
pub const SYNC: u16 = 0xEB25;
/// Data type version of every packet: IRIG 106-07.
pub const DATA_TYPE_VERSION: u8 = 0x03;
/// The TMATS channel-specific word's IRIG 106 release: 106-07.
pub const TMATS_RELEASE: u8 = 0x07;
/// Channel of the setup record.
pub const TMATS_CHANNEL: u16 = 0;
/// Channel of the time packets.
pub const TIME_CHANNEL: u16 = 1;
/// Relative time counter ticks per second (10 MHz).
pub const TICKS_PER_S: i64 = 10_000_000;
/// Longest span of one 1553 or UART packet, ticks (100 ms).
pub const MAX_PACKET_SPAN_TICKS: i64 = TICKS_PER_S / 10;
/// Time packet resolution: data format 1 counts tens of milliseconds, ticks.
const TIME_RESOLUTION_TICKS: i64 = TICKS_PER_S / 100;
/// Longest packet body the standard allows (512 KiB less the header).
const MAX_BODY_BYTES: usize = 524_288 - 24;
/// The 1553B time-tag bits (31–30 of the channel-specific word): 01, the time stamp is the
/// start of the command word (a transfer's recorded time).
const TIME_TAG_FIRST_BIT: u32 = 0b01 << 30;
/// The UART channel-specific word's bit 31: each character group carries its time stamp.
const UART_IPTS: u32 = 1 << 31;

/// The channels of a flight's recording, in channel-id order after the time channel.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    /// The 1553B network: its declared name and the response time the recorder measures
    /// (mid-parity to mid-sync), 0.1 µs.
    Mil1553 { name: String, gap_ticks: u16 },
    /// A 458 link by name.
    Uart { name: String },
}

/// One packet before its sequence number is given.
struct Packet {
    rtc: i64,
    channel: u16,
    data_type: u8,
    body: Vec<u8>,
}

/// The 24-byte packet header.
fn header(channel: u16, sequence: u8, data_type: u8, rtc: i64, data_len: usize) -> [u8; 24] {
    let packet_len = 24 + data_len.div_ceil(4) * 4;
    let mut h = [0u8; 24];
    h[0..2].copy_from_slice(&SYNC.to_le_bytes());
    h[2..4].copy_from_slice(&channel.to_le_bytes());
    h[4..8].copy_from_slice(&(packet_len as u32).to_le_bytes());
    h[8..12].copy_from_slice(&(data_len as u32).to_le_bytes());
    h[12] = DATA_TYPE_VERSION;
    h[13] = sequence;
    // Flags 0: no secondary header, time stamps from the relative time counter, no data
    // checksum.
    h[14] = 0;
    h[15] = data_type;
    h[16..22].copy_from_slice(&rtc_bytes(rtc)[..6]);
    let sum = h[..22].chunks(2).fold(0u16, |s, w| {
        s.wrapping_add(u16::from_le_bytes([w[0], w[1]]))
    });
    h[22..24].copy_from_slice(&sum.to_le_bytes());
    h
}

/// A relative time counter value as the 8-byte intra-packet time stamp (48 bits, the upper
/// two bytes zero).
fn rtc_bytes(rtc: i64) -> [u8; 8] {
    ((rtc.max(0) as u64) & 0xFFFF_FFFF_FFFF).to_le_bytes()
}

/// A time on the flight's 0.1 µs wire clock, ticks from the start.
fn ticks(t_s: f64, start_ticks: i64) -> i64 {
    wire_ticks(t_s) - start_ticks
}

/// The block status word of a transfer from its outcome, the bus it was on and whether the
/// RT was to send data words (a transmit command that is not a mode code without data).
pub fn block_status_of(bus: &str, outcome: &str, rt_sends_data: bool) -> u16 {
    use block_status::*;
    let bus_bit = if bus == "B" { BUS_B } else { 0 };
    bus_bit
        | match outcome {
            "ok" => 0,
            // Nothing answered the command.
            "no-response" | "bus-lost" => MESSAGE_ERROR | TIMEOUT,
            // A received data word failed its parity check: the RT suppressed its status word.
            "parity-error" if !rt_sends_data => MESSAGE_ERROR | WORD_ERROR | TIMEOUT,
            "parity-error" => MESSAGE_ERROR | WORD_ERROR,
            // Asked to transmit, the RT sent its status alone: no data words.
            "message-error" if rt_sends_data => MESSAGE_ERROR | WORD_COUNT_ERROR,
            // A receive command (or a mode code without data) answered with message error is
            // a well-formed message: the recorder sees the status word's bit, not an error of
            // its own.
            "message-error" => 0,
            _ => MESSAGE_ERROR,
        }
}

/// One 1553 message: time stamp, block status, gap, length, then the words in bus order.
fn mil1553_message(r: &BusRecord, rtc: i64, gap_ticks: u16, out: &mut Vec<u8>) {
    let transmit = r.command_word & 0x0400 != 0;
    // Subaddress 0 or 31: a mode code, whose transmit form without data is the status alone.
    let sa = (r.command_word >> 5) & 0x1F;
    let mode_code = sa == 0 || sa == 31;
    // Mode codes 16..=31 carry a data word; the others none.
    let rt_sends_data = transmit && (!mode_code || r.command_word & 0x1F >= 16);
    let mut words = Vec::with_capacity(2 + r.data_words.len());
    words.push(r.command_word);
    // BC→RT: command, data, status; RT→BC: command, status, data; a silent RT: what the
    // controller sent.
    if transmit {
        words.extend(r.status_word);
        words.extend(&r.data_words);
    } else {
        words.extend(&r.data_words);
        words.extend(r.status_word);
    }
    out.extend_from_slice(&rtc_bytes(rtc));
    out.extend_from_slice(&block_status_of(&r.bus, r.outcome, rt_sends_data).to_le_bytes());
    let gap = if r.status_word.is_some() {
        gap_ticks
    } else {
        0
    };
    out.extend_from_slice(&gap.to_le_bytes());
    out.extend_from_slice(&((2 * words.len()) as u16).to_le_bytes());
    for w in words {
        out.extend_from_slice(&w.to_le_bytes());
    }
}

/// One 458 frame as a UART character group: time stamp, data header (bit 31 a character
/// failed its parity check; subchannel 0; the length), the bytes, a filler byte to 16 bits.
fn uart_message(r: &BusRecord, rtc: i64, out: &mut Vec<u8>) {
    out.extend_from_slice(&rtc_bytes(rtc));
    let n = r.data_words.len() as u32 & 0xFFFF;
    let parity = u32::from(r.outcome == "parity-error") << 31;
    out.extend_from_slice(&(parity | n).to_le_bytes());
    out.extend(r.data_words.iter().map(|&b| b as u8));
    if n % 2 == 1 {
        out.push(0);
    }
}

/// The messages of one channel in packets of at most 100 ms, each packet's time its first
/// message's.
fn data_packets(
    channel: u16,
    data_type: u8,
    csdw: impl Fn(u32) -> u32,
    messages: &[(i64, Vec<u8>)],
) -> Vec<Packet> {
    let mut packets = Vec::new();
    let mut i = 0;
    while i < messages.len() {
        let first = messages[i].0;
        let mut body = Vec::new();
        let mut count = 0u32;
        while i < messages.len()
            && messages[i].0 - first < MAX_PACKET_SPAN_TICKS
            && (count == 0 || 4 + body.len() + messages[i].1.len() <= MAX_BODY_BYTES)
        {
            body.extend_from_slice(&messages[i].1);
            count += 1;
            i += 1;
        }
        let mut full = csdw(count).to_le_bytes().to_vec();
        full.extend(body);
        packets.push(Packet {
            rtc: first,
            channel,
            data_type,
            body: full,
        });
    }
    packets
}

/// A time packet: UTC of the minute `minute` plus `centis` hundredths of a second, in data
/// format 1's month-and-year form (BCD).
fn time_body(minute: chrono::NaiveDateTime, centis: i64) -> Option<Vec<u8>> {
    use chrono::{Datelike, Timelike};
    let t = minute.checked_add_signed(chrono::TimeDelta::milliseconds(centis * 10))?;
    let bcd =
        |v: u32, shift: u32| -> u16 { ((v / 10 % 10) << (shift + 4) | (v % 10) << shift) as u16 };
    let centi = t.nanosecond() / 10_000_000 % 100;
    // Word 0: seconds and tens/hundreds of milliseconds.
    let w0 = bcd(t.second(), 8) | bcd(centi, 0);
    let w1 = bcd(t.hour(), 8) | bcd(t.minute(), 0);
    let w2 = bcd(t.month(), 8) | bcd(t.day(), 0);
    let y = t.year().clamp(0, 9999) as u32;
    let w3 = bcd(y / 100, 8) | bcd(y % 100, 0);
    let leap = chrono::NaiveDate::from_ymd_opt(t.year(), 2, 29).is_some();
    // Channel-specific word: bit 9 month-and-year format, bit 8 leap year, format 0 (IRIG-B),
    // source 0 (the recorder's internal clock).
    let csdw: u32 = 1 << 9 | u32::from(leap) << 8;
    let mut body = csdw.to_le_bytes().to_vec();
    for w in [w0, w1, w2, w3] {
        body.extend_from_slice(&w.to_le_bytes());
    }
    Some(body)
}

/// The setup record: the recorder's channels by name (TMATS attributes, ASCII).
fn tmats(v: &Vehicle, sources: &[Source], start_s: f64) -> Vec<u8> {
    let (y, mo, d, _, _, _) = v.initial.epoch.calendar();
    let mut t = String::new();
    let mut line = |s: String| {
        t.push_str(&s);
        t.push_str(";\r\n");
    };
    line("G\\106:07".into());
    line(format!("G\\PN:{}", v.name));
    line(format!("G\\OD:{mo:02}-{d:02}-{y:04}"));
    line("G\\DSI\\N:1".into());
    line(format!("G\\DSI-1:{}", v.name));
    line("G\\DST-1:STO".into());
    line(format!(
        "G\\COM:simulated by rocketsim {}; relative time counter 0 at flight time {start_s} s",
        env!("CARGO_PKG_VERSION")
    ));
    line(format!("R-1\\ID:{}", v.name));
    line(format!("R-1\\N:{}", 1 + sources.len()));
    let mut channel = |n: usize, id: u16, name: &str, kind: &str| {
        line(format!("R-1\\TK1-{n}:{id}"));
        line(format!("R-1\\CHE-{n}:T"));
        line(format!("R-1\\DSI-{n}:{name}"));
        line(format!("R-1\\CDT-{n}:{kind}"));
        line(format!("R-1\\CDLN-{n}:{name}"));
    };
    channel(1, TIME_CHANNEL, "TIME", "TIMEIN");
    for (k, s) in sources.iter().enumerate() {
        let id = TIME_CHANNEL + 1 + k as u16;
        match s {
            Source::Mil1553 { name, .. } => channel(k + 2, id, name, "1553IN"),
            Source::Uart { name } => channel(k + 2, id, name, "UARTIN"),
        }
    }
    let mut body = u32::from(TMATS_RELEASE).to_le_bytes().to_vec();
    body.extend(t.into_bytes());
    body
}

/// Time packets every second from the start to `end_ticks`, each at the first instant on
/// or after its second whose UTC data format 1 states exactly (a multiple of 10 ms).
fn time_packets(epoch: &Epoch, start_s: f64, end_ticks: i64) -> Vec<Packet> {
    let Some(minute) = epoch_minute(epoch) else {
        return Vec::new();
    };
    let (.., sec) = epoch.calendar();
    // UTC at counter 0, ticks after the epoch's minute.
    let utc0 = wire_ticks(sec) + wire_ticks(start_s);
    let first = (-utc0).rem_euclid(TIME_RESOLUTION_TICKS);
    let mut out = Vec::new();
    let mut rtc = first;
    while rtc <= end_ticks.max(first) {
        let centis = (utc0 + rtc).div_euclid(TIME_RESOLUTION_TICKS);
        if let Some(body) = time_body(minute, centis) {
            out.push(Packet {
                rtc,
                channel: TIME_CHANNEL,
                data_type: data_type::TIME_F1,
                body,
            });
        }
        rtc += TICKS_PER_S;
    }
    out
}

impl Flight {
    /// The buses' traffic as an IRIG 106 Chapter 10 file (see the module's notes): `None`
    /// when the vehicle `v` declares no buses or nothing was recorded on them.
    pub fn ch10(&self, v: &Vehicle) -> Option<Vec<u8>> {
        let net = v.network.as_ref()?;
        if self.bus.is_empty() {
            return None;
        }
        let mut sources = Vec::new();
        if let Some(m) = &net.mil1553 {
            let us = m.timing.response_us + MID_PARITY_TO_MID_SYNC_US;
            sources.push(Source::Mil1553 {
                name: m.name.clone(),
                gap_ticks: (us * 10.0).round().clamp(0.0, 255.0) as u16,
            });
        }
        if let Some(l) = &net.link458 {
            sources.push(Source::Uart {
                name: l.name.clone(),
            });
        }
        let start_s = self.samples.first().map_or(v.sim.start_s, |s| s.time_s);
        let start_ticks = wire_ticks(start_s);
        let mut end_ticks = self
            .samples
            .iter()
            .map(|s| ticks(s.time_s, start_ticks))
            .max()
            .unwrap_or(0);
        let mut packets = Vec::new();
        for (k, s) in sources.iter().enumerate() {
            let channel = TIME_CHANNEL + 1 + k as u16;
            let mut messages = Vec::new();
            for r in &self.bus {
                let rtc = ticks(r.time_s, start_ticks);
                let mut m = Vec::new();
                match s {
                    Source::Mil1553 { gap_ticks, .. } if r.bus == "A" || r.bus == "B" => {
                        mil1553_message(r, rtc, *gap_ticks, &mut m)
                    }
                    Source::Uart { name } if &r.bus == name => uart_message(r, rtc, &mut m),
                    _ => continue,
                }
                end_ticks = end_ticks.max(rtc);
                messages.push((rtc, m));
            }
            packets.extend(match s {
                Source::Mil1553 { .. } => data_packets(
                    channel,
                    data_type::MIL1553_F1,
                    |n| TIME_TAG_FIRST_BIT | (n & 0x00FF_FFFF),
                    &messages,
                ),
                Source::Uart { .. } => {
                    data_packets(channel, data_type::UART_F0, |_| UART_IPTS, &messages)
                }
            });
        }
        packets.extend(time_packets(&v.initial.epoch, start_s, end_ticks));
        // In time; at one time, a time packet before the data it dates.
        packets.sort_by_key(|p| (p.rtc, p.channel != TIME_CHANNEL, p.channel));
        let mut out = Vec::new();
        let mut sequence = vec![0u8; 2 + sources.len()];
        let setup = tmats(v, &sources, start_s);
        for p in std::iter::once(Packet {
            rtc: 0,
            channel: TMATS_CHANNEL,
            data_type: data_type::TMATS,
            body: setup,
        })
        .chain(packets)
        {
            let seq = &mut sequence[p.channel as usize];
            out.extend_from_slice(&header(p.channel, *seq, p.data_type, p.rtc, p.body.len()));
            *seq = seq.wrapping_add(1);
            let filler = p.body.len().div_ceil(4) * 4 - p.body.len();
            out.extend(p.body);
            out.extend(std::iter::repeat_n(0u8, filler));
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_checksum_is_the_sum_of_the_other_eleven_words() {
        let h = header(2, 7, data_type::MIL1553_F1, 0x0123_4567_89AB, 30);
        let words: Vec<u16> = h
            .chunks(2)
            .map(|w| u16::from_le_bytes([w[0], w[1]]))
            .collect();
        let sum = words[..11].iter().fold(0u16, |s, w| s.wrapping_add(*w));
        assert_eq!(words[11], sum);
        assert_eq!(words[0], 0xEB25);
        // Packet length: header, 30 bytes, 2 filler to 32 bits.
        assert_eq!(u32::from_le_bytes([h[4], h[5], h[6], h[7]]), 56);
        assert_eq!(u32::from_le_bytes([h[8], h[9], h[10], h[11]]), 30);
        // The 48-bit counter, little-endian, in bytes 16–21.
        assert_eq!(&h[16..22], &[0xAB, 0x89, 0x67, 0x45, 0x23, 0x01]);
    }

    #[test]
    fn a_time_packet_states_the_date_and_time_in_bcd() {
        let minute = chrono::NaiveDate::from_ymd_opt(2008, 6, 1)
            .and_then(|d| d.and_hms_opt(12, 34, 0))
            .unwrap_or_default();
        // 12:34:56.78 on 1 June 2008, a leap year.
        let b = time_body(minute, 5678).unwrap_or_default();
        let w = |k: usize| u16::from_le_bytes([b[4 + 2 * k], b[5 + 2 * k]]);
        assert_eq!(u32::from_le_bytes([b[0], b[1], b[2], b[3]]), 0x300);
        assert_eq!(w(0), 0x5678);
        assert_eq!(w(1), 0x1234);
        assert_eq!(w(2), 0x0601);
        assert_eq!(w(3), 0x2008);
    }

    #[test]
    fn each_failure_sets_the_block_status_bits_a_recorder_sees() {
        use block_status::*;
        assert_eq!(block_status_of("A", "ok", true), 0);
        assert_eq!(block_status_of("B", "ok", false), BUS_B);
        assert_eq!(
            block_status_of("B", "no-response", true),
            BUS_B | MESSAGE_ERROR | TIMEOUT
        );
        assert_eq!(
            block_status_of("A", "parity-error", false),
            MESSAGE_ERROR | WORD_ERROR | TIMEOUT
        );
        assert_eq!(
            block_status_of("A", "message-error", true),
            MESSAGE_ERROR | WORD_COUNT_ERROR
        );
        assert_eq!(block_status_of("A", "message-error", false), 0);
    }
}

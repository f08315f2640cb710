//! The flight's buses as a flight-test recorder writes them: IRIG 106 Chapter 10 (the 106-07
//! packet format, data type version 0x03), the file range tools read.
//!
//! The file is a sequence of packets, each a 24-byte header (sync 0xEB25, channel id, packet
//! and data lengths, data type version, a sequence number per channel, flags, data type, the
//! 48-bit relative time counter, a header checksum), its body and filler to 32 bits. Every
//! field is little-endian. In order:
//! - channel 0, the setup record (TMATS, data type 0x01): the recorder's channels by name,
//!   their formats, and the 1553B data link's bus and messages (its B group);
//! - channel 1, time (data format 1, 0x11, from the recorder's real-time clock): UTC
//!   (`initial.epoch` plus the flight time) at the relative time counter's zero — before any
//!   data — and every second after;
//! - channel 2, the MIL-STD-1553B network (format 1, 0x19): every transfer of both buses,
//!   packets of at most 100 ms;
//! - channel 3, the 458 link (UART format 0, 0x50): every frame's bytes as sent.
//!
//! The relative time counter counts 10 MHz ticks, an integer: the bus's wire times are on
//! the same 0.1 µs grid, so every time stamp is exact. Its zero is the last instant at or
//! before the run's start (the first record, `start_s`) that data format 1's 10 ms
//! resolution states exactly, so the first time packet dates the counter's zero and comes
//! before every data packet (the paper's epoch and start: the start itself).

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
/// Time data format 1's time format code of an internal real-time clock (the codes 0–2 are
/// IRIG-B, -A and -G time codes, 4 and 5 GPS).
pub const TIME_FORMAT_RTC: u32 = 0x3;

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
    // Channel-specific word: bit 9 month-and-year format, bit 8 leap year, time format
    // (bits 7–4) 3, the recorder's real-time clock (a simulated clock has no IRIG time code
    // to come from), time source (bits 3–0) 0, internal.
    let csdw: u32 = 1 << 9 | u32::from(leap) << 8 | TIME_FORMAT_RTC << 4;
    let mut body = csdw.to_le_bytes().to_vec();
    for w in [w0, w1, w2, w3] {
        body.extend_from_slice(&w.to_le_bytes());
    }
    Some(body)
}

/// The setup record: the recorder's channels by name (TMATS attributes, ASCII), the 1553B
/// channel's format, and its data link's B group: the bus and each declared message (its
/// RT, subaddress, direction and word count, binary as TMATS writes them). `origin_s` is the
/// flight time of the relative time counter's zero.
fn tmats(v: &Vehicle, sources: &[Source], origin_s: f64) -> Vec<u8> {
    let (y, mo, d, _, _, _) = v.initial.epoch.calendar();
    let mut t = String::new();
    let line = &mut |s: String| {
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
        "G\\COM:simulated by rocketsim {}; relative time counter 0 at flight time {origin_s} s",
        env!("CARGO_PKG_VERSION")
    ));
    line(format!("R-1\\ID:{}", v.name));
    line(format!("R-1\\N:{}", 1 + sources.len()));
    let channel = |line: &mut dyn FnMut(String), n: usize, id: u16, name: &str, kind: &str| {
        line(format!("R-1\\TK1-{n}:{id}"));
        line(format!("R-1\\CHE-{n}:T"));
        line(format!("R-1\\DSI-{n}:{name}"));
        line(format!("R-1\\CDT-{n}:{kind}"));
        line(format!("R-1\\CDLN-{n}:{name}"));
    };
    channel(line, 1, TIME_CHANNEL, "TIME", "TIMEIN");
    for (k, s) in sources.iter().enumerate() {
        let id = TIME_CHANNEL + 1 + k as u16;
        match s {
            Source::Mil1553 { name, .. } => {
                channel(line, k + 2, id, name, "1553IN");
                // Its packets are MIL-STD-1553 data format 1.
                line(format!("R-1\\BTF-{}:1", k + 2));
            }
            Source::Uart { name } => channel(line, k + 2, id, name, "UARTIN"),
        }
    }
    // The 1553B data link R-1\CDLN names: one dual-redundant bus (A and B are its two
    // channels, told apart in each message's block status) and every message on it: the
    // declared ones, and the status inquiry (mode code 2, transmit status word) the
    // controller sends a terminal that was silent to a receive command.
    if let Some(m) = v.network.as_ref().and_then(|n| n.mil1553.as_ref()) {
        let b = "B-1\\";
        // (name, terminal, subaddress or 0 for a mode code, transmit, word count or code)
        let mut messages: Vec<(String, usize, u8, bool, usize)> = m
            .messages
            .iter()
            .map(|msg| {
                let t = msg.kind.rt_transmits();
                (msg.name.clone(), msg.terminal, msg.subaddress, t, msg.words)
            })
            .collect();
        for (i, term) in m.terminals.iter().enumerate() {
            if m.messages
                .iter()
                .any(|msg| msg.terminal == i && !msg.kind.rt_transmits())
            {
                messages.push((format!("{}_transmit_status", term.name), i, 0, true, 2));
            }
        }
        line(format!("{b}DLN:{}", m.name));
        line(format!("{b}NBS\\N:1"));
        line(format!("{b}BID-1:0000"));
        line(format!("{b}BNA-1:{}", m.name));
        line(format!("{b}BT-1:1553"));
        line(format!("{b}NMS\\N-1:{}", messages.len()));
        for (j, (name, terminal, sa, transmit, count)) in messages.iter().enumerate() {
            let j = j + 1;
            let Some(term) = m.terminals.get(*terminal) else {
                continue;
            };
            line(format!("{b}MID-1-{j}:{j}"));
            line(format!("{b}MNA-1-{j}:{name}"));
            line(format!("{b}TRN-1-{j}:{}", term.name));
            line(format!("{b}TRA-1-{j}:{:05b}", term.rt));
            line(format!("{b}STA-1-{j}:{sa:05b}"));
            line(format!("{b}TRM-1-{j}:{}", u8::from(*transmit)));
            // The command word's last field: a word count (32 written 0) or the mode code.
            line(format!("{b}DWC-1-{j}:{:05b}", count % 32));
        }
    }
    let mut body = u32::from(TMATS_RELEASE).to_le_bytes().to_vec();
    body.extend(t.into_bytes());
    body
}

/// The relative time counter's zero on the flight's wire clock, ticks: the last instant at
/// or before `start_s` whose UTC (`epoch` plus the flight time) is a whole number of the
/// time format's 10 ms.
fn counter_origin(epoch: &Epoch, start_s: f64) -> i64 {
    let (.., sec) = epoch.calendar();
    let start = wire_ticks(start_s);
    start - (wire_ticks(sec) + start).rem_euclid(TIME_RESOLUTION_TICKS)
}

/// Time packets every second from the counter's zero (flight time `origin_ticks` on the wire
/// clock) to `end_ticks`, each at the first instant on or after its second whose UTC data
/// format 1 states exactly (a multiple of 10 ms: at the zero, the zero itself).
fn time_packets(epoch: &Epoch, origin_ticks: i64, end_ticks: i64) -> Vec<Packet> {
    let Some(minute) = epoch_minute(epoch) else {
        return Vec::new();
    };
    let (.., sec) = epoch.calendar();
    // UTC at counter 0, ticks after the epoch's minute.
    let utc0 = wire_ticks(sec) + origin_ticks;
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
        let start_ticks = counter_origin(&v.initial.epoch, start_s);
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
        packets.extend(time_packets(&v.initial.epoch, start_ticks, end_ticks));
        // In time; at one time, a time packet before the data it dates.
        packets.sort_by_key(|p| (p.rtc, p.channel != TIME_CHANNEL, p.channel));
        let mut out = Vec::new();
        let mut sequence = vec![0u8; 2 + sources.len()];
        let setup = tmats(v, &sources, start_ticks as f64 / TICKS_PER_S as f64);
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
        // Month-and-year form, leap year, the real-time clock's format code, source internal.
        assert_eq!(
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            0x300 | TIME_FORMAT_RTC << 4
        );
        assert_eq!(w(0), 0x5678);
        assert_eq!(w(1), 0x1234);
        assert_eq!(w(2), 0x0601);
        assert_eq!(w(3), 0x2008);
    }

    /// Every packet of a file by its own header: (channel, data type, rtc, body).
    fn walk(raw: &[u8]) -> Vec<(u16, u8, i64, &[u8])> {
        let mut out = Vec::new();
        let mut at = 0;
        let u32_at = |k: usize| u32::from_le_bytes([raw[k], raw[k + 1], raw[k + 2], raw[k + 3]]);
        while at < raw.len() {
            assert_eq!(u16::from_le_bytes([raw[at], raw[at + 1]]), SYNC);
            let channel = u16::from_le_bytes([raw[at + 2], raw[at + 3]]);
            let (plen, dlen) = (u32_at(at + 4) as usize, u32_at(at + 8) as usize);
            let mut rtc = [0u8; 8];
            rtc[..6].copy_from_slice(&raw[at + 16..at + 22]);
            let body = &raw[at + 24..at + 24 + dlen];
            out.push((channel, raw[at + 15], i64::from_le_bytes(rtc), body));
            at += plen;
        }
        assert_eq!(at, raw.len());
        out
    }

    /// The 1553 messages of a packet's body: (time stamp, words).
    fn messages_of(body: &[u8]) -> Vec<(i64, Vec<u16>)> {
        let mut out = Vec::new();
        let mut at = 4;
        while at < body.len() {
            let ipts = i64::from_le_bytes(body[at..at + 8].try_into().unwrap());
            let len = usize::from(u16::from_le_bytes([body[at + 12], body[at + 13]]));
            let words = body[at + 14..at + 14 + len]
                .chunks(2)
                .map(|w| u16::from_le_bytes([w[0], w[1]]))
                .collect();
            out.push((ipts, words));
            at += 14 + len;
        }
        out
    }

    /// The paper's vehicle with `epoch` flown to 1.5 s with `faults`, and its Chapter 10 file.
    fn recorded(epoch: &str, faults: &[&str]) -> (Vehicle, Flight, Vec<u8>) {
        let v = Vehicle::paper()
            .unwrap()
            .with_overrides(&[crate::model::Override::new("initial.epoch", epoch)])
            .unwrap();
        let opts = crate::sim::RunOptions {
            fidelity: crate::sim::Fidelity::RigidBody,
            until_s: Some(1.5),
            faults: faults
                .iter()
                .map(|f| crate::model::network::parse_fault(f).unwrap())
                .collect(),
            ..crate::sim::RunOptions::default()
        };
        let f = crate::sim::simulate(&v, &opts).unwrap();
        let raw = f.ch10(&v).unwrap();
        (v, f, raw)
    }

    #[test]
    fn the_setup_record_describes_every_command_word_on_the_1553_link() {
        // The 1553 channel's format (R-1\BTF), and its data link's B group: the bus, and a
        // message for each command word the controller sent — the declared messages and the
        // status inquiry after a silence (a parity error on the servo controller's commands).
        let (v, f, raw) = recorded("2008-06-01 12:00:00", &["servo2:parity@0.5"]);
        let packets = walk(&raw);
        let text = std::str::from_utf8(&packets[0].3[4..]).unwrap();
        let attrs: std::collections::HashMap<&str, &str> = text
            .split(";\r\n")
            .filter_map(|l| l.split_once(':'))
            .collect();
        let mil = v.network.as_ref().unwrap().mil1553.as_ref().unwrap();
        assert_eq!(attrs["R-1\\CDT-2"], "1553IN");
        assert_eq!(attrs["R-1\\BTF-2"], "1");
        assert_eq!(attrs["R-1\\CDLN-2"], mil.name);
        assert_eq!(attrs["B-1\\DLN"], mil.name);
        assert_eq!((attrs["B-1\\NBS\\N"], attrs["B-1\\BT-1"]), ("1", "1553"));
        let n: usize = attrs["B-1\\NMS\\N-1"].parse().unwrap();
        let bin = |k: String| u16::from_str_radix(attrs[k.as_str()], 2).unwrap();
        let described: Vec<(u16, &str)> = (1..=n)
            .map(|j| {
                let field = |a: &str| bin(format!("B-1\\{a}-1-{j}"));
                let command =
                    field("TRA") << 11 | field("TRM") << 10 | field("STA") << 5 | field("DWC");
                (command, attrs[format!("B-1\\TRN-1-{j}").as_str()])
            })
            .collect();
        let mut inquiries = 0;
        for r in f.bus.iter().filter(|r| r.bus == "A" || r.bus == "B") {
            let (_, terminal) = described
                .iter()
                .find(|(c, _)| *c == r.command_word)
                .unwrap_or_else(|| panic!("{:#06X} is in no B-group message", r.command_word));
            let rt = (r.command_word >> 11) as u8;
            assert_eq!(
                mil.terminals.iter().find(|t| t.rt == rt).unwrap().name,
                *terminal
            );
            inquiries += usize::from((r.command_word >> 5) & 0x1F == 0);
        }
        assert_eq!(inquiries, 1);
    }

    #[test]
    fn a_time_packet_dates_the_counter_zero_before_any_data_whatever_the_epoch() {
        // The paper's epoch, and one 5 ms off the time format's 10 ms: the counter's zero is
        // the 10 ms instant at or before the start, the first packet after the setup record
        // is a time packet stating it, from the recorder's real-time clock, and every 1553
        // message dated from it (the time packet's UTC plus its ticks since) is the epoch
        // plus the transfer's flight time.
        for (epoch, fraction_ticks) in [
            ("2008-06-01 12:00:00", 0),
            ("2008-06-01 12:00:00.005", 50_000),
        ] {
            let (_, f, raw) = recorded(epoch, &[]);
            let packets = walk(&raw);
            let (channel, dtype, rtc, body) = packets[1];
            assert_eq!((channel, dtype, rtc), (TIME_CHANNEL, data_type::TIME_F1, 0));
            assert!(packets.windows(2).all(|w| w[0].2 <= w[1].2));
            let csdw = u32::from_le_bytes(body[..4].try_into().unwrap());
            assert_eq!(((csdw >> 4) & 0xF, csdw & 0xF), (TIME_FORMAT_RTC, 0));
            // BCD: seconds and hundredths, hours and minutes.
            let w = |k: usize| u16::from_le_bytes([body[4 + 2 * k], body[5 + 2 * k]]);
            let bcd = |x: u16, shift: u16| {
                i64::from((x >> (shift + 4)) & 0xF) * 10 + i64::from((x >> shift) & 0xF)
            };
            let of_day = |h: i64, m: i64, s: i64, c: i64| {
                ((h * 60 + m) * 60 + s) * TICKS_PER_S + c * TICKS_PER_S / 100
            };
            let zero_utc = of_day(bcd(w(1), 8), bcd(w(1), 0), bcd(w(0), 8), bcd(w(0), 0));
            // The start, −1 s after the epoch: 11:59:59, plus the epoch's fraction, which the
            // zero drops.
            assert_eq!(zero_utc, of_day(11, 59, 59, 0), "{epoch}");
            let epoch_utc = of_day(12, 0, 0, 0) + fraction_ticks;
            let mil: Vec<&BusRecord> = f.bus.iter().filter(|r| r.bus == "A").collect();
            let recorded: Vec<(i64, Vec<u16>)> = packets
                .iter()
                .filter(|p| p.1 == data_type::MIL1553_F1)
                .flat_map(|p| messages_of(p.3))
                .collect();
            assert_eq!(recorded.len(), mil.len());
            for (r, (ipts, words)) in mil.iter().zip(&recorded) {
                assert_eq!(words[0], r.command_word);
                assert_eq!(
                    zero_utc + ipts,
                    epoch_utc + wire_ticks(r.time_s),
                    "{epoch}: {r:?}"
                );
            }
        }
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

//! Software in the loop over a socket: the flight software runs in another process, lock-step
//! with the simulation, one exchange per computer cycle.
//!
//! The simulation connects ([`RemoteFlightSoftware`]) to a flight software that listens
//! ([`serve`]: `rocketsim fsw --listen PORT` runs the built-in so). On the wire are the raw
//! 16-bit data words of the declared ICD messages, so the far side decodes the ICD as real
//! flight software would; bus faults act between the plant and it. The protocol (version 1)
//! is length-prefixed frames, big-endian:
//!
//! ```text
//! frame     u32 length of what follows (≤ 1 MiB), u8 kind, body
//! string    u16 byte length, UTF-8
//! 1 HELLO   sim → fsw  u16 version, u64 interface hash, string vehicle name
//! 2 WELCOME fsw → sim  u16 version, u64 interface hash
//! 3 START   sim → fsw  f64 t_s, u16 n, n × (u16 imu, f64×3 position_m, f64×3 velocity_m_s,
//!                      f64×4 quaternion w x y z)
//! 4 CYCLE   sim → fsw  f64 t_s, messages
//! 5 REPLY   fsw → sim  messages, telemetry            (the answer to START and to CYCLE)
//! 6 ERROR   either     string reason                  (the sender stops)
//! 7 END     sim → fsw  string outcome                 (the run is over; the link closes)
//! messages  u16 n, n × (u16 port, u16 count, count × u16 word for a port that is an ICD
//!           message, or count × f64 for an implied port)
//! telemetry u8 flags (1: navigation, 2: stop), [u16 imu, f64×3 r, f64×3 v, f64×4 q],
//!           f64×3 attitude_error_rad, f64 lateral_yaw_rad, u16 n × (string name, string
//!           cause), [string name, string cause]
//! ```
//!
//! Ports are numbered as [`Interface::describe`] lists them; the interface hash is the FNV-1a
//! of that text, so two ends built from different ICDs refuse each other at the handshake.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream, ToSocketAddrs};
use std::time::Duration;

use super::interface::{Direction, Interface};
use super::{
    Alignment, BuiltinFlightSoftware, FlightSoftware, FswError, Messages, NavigatedState, Outbox,
    Telemetry,
};
use crate::model::Vehicle;
use crate::na::{Quaternion, UnitQuaternion, Vector3};

/// The protocol's version.
pub const VERSION: u16 = 1;
/// The largest frame either end accepts, bytes.
pub const MAX_FRAME: u32 = 1 << 20;

const HELLO: u8 = 1;
const WELCOME: u8 = 2;
const START: u8 = 3;
const CYCLE: u8 = 4;
const REPLY: u8 = 5;
const ERROR: u8 = 6;
const END: u8 = 7;

fn protocol(message: impl Into<String>) -> FswError {
    FswError {
        outcome: "flight_software_protocol",
        message: message.into(),
    }
}

/// A frame's body being written.
#[derive(Debug, Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u16(&mut self, x: u16) {
        self.0.extend_from_slice(&x.to_be_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_be_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_be_bytes());
    }
    fn f64s(&mut self, xs: &[f64]) {
        for x in xs {
            self.f64(*x);
        }
    }
    fn string(&mut self, s: &str) {
        let b = s.as_bytes();
        let n = b.len().min(u16::MAX as usize);
        self.u16(n as u16);
        self.0.extend_from_slice(&b[..n]);
    }
}

/// A frame's body being read; every read checks the length.
struct Reader<'a> {
    body: &'a [u8],
    at: usize,
    kind: &'static str,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], FswError> {
        let end = self.at + n;
        if end > self.body.len() {
            return Err(protocol(format!(
                "a {} frame of {} bytes ends before its contents ({} bytes wanted at byte {})",
                self.kind,
                self.body.len(),
                n,
                self.at
            )));
        }
        let s = &self.body[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, FswError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, FswError> {
        let b = self.take(2)?;
        Ok(u16::from_be_bytes([b[0], b[1]]))
    }
    fn u64(&mut self) -> Result<u64, FswError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_be_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, FswError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(f64::from_be_bytes(a))
    }
    fn f64s<const N: usize>(&mut self) -> Result<[f64; N], FswError> {
        let mut a = [0.0; N];
        for x in &mut a {
            *x = self.f64()?;
        }
        Ok(a)
    }
    fn string(&mut self) -> Result<String, FswError> {
        let n = self.u16()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| {
            protocol(format!(
                "a {} frame holds a string that is not UTF-8",
                self.kind
            ))
        })
    }
    fn done(&self) -> Result<(), FswError> {
        if self.at != self.body.len() {
            return Err(protocol(format!(
                "a {} frame of {} bytes holds {} bytes more than its contents",
                self.kind,
                self.body.len(),
                self.body.len() - self.at
            )));
        }
        Ok(())
    }
}

fn kind_name(kind: u8) -> &'static str {
    match kind {
        HELLO => "HELLO",
        WELCOME => "WELCOME",
        START => "START",
        CYCLE => "CYCLE",
        REPLY => "REPLY",
        ERROR => "ERROR",
        END => "END",
        _ => "unknown",
    }
}

/// One end of a link: its stream and what it has received.
struct Link {
    stream: TcpStream,
    buf: Vec<u8>,
}

impl Link {
    fn new(stream: TcpStream, timeout: Option<Duration>) -> Result<Link, FswError> {
        let io = |e: std::io::Error| protocol(format!("cannot set up the socket: {e}"));
        // One small frame each way per cycle: Nagle's algorithm would hold each back.
        stream.set_nodelay(true).map_err(io)?;
        stream.set_read_timeout(timeout).map_err(io)?;
        stream.set_write_timeout(timeout).map_err(io)?;
        Ok(Link {
            stream,
            buf: Vec::new(),
        })
    }

    fn send(&mut self, kind: u8, body: &Writer) -> Result<(), FswError> {
        let mut frame = Vec::with_capacity(5 + body.0.len());
        frame.extend_from_slice(&(body.0.len() as u32 + 1).to_be_bytes());
        frame.push(kind);
        frame.extend_from_slice(&body.0);
        self.stream
            .write_all(&frame)
            .map_err(|e| io_error(e, "sending"))
    }

    /// The next frame: its kind and body.
    fn receive(&mut self) -> Result<(u8, &[u8]), FswError> {
        let mut len = [0u8; 4];
        read_exact(&mut self.stream, &mut len)?;
        let n = u32::from_be_bytes(len);
        if n == 0 || n > MAX_FRAME {
            return Err(protocol(format!(
                "a frame of length {n}: a frame holds its kind and at most {MAX_FRAME} bytes"
            )));
        }
        self.buf.resize(n as usize, 0);
        read_exact(&mut self.stream, &mut self.buf)?;
        Ok((self.buf[0], &self.buf[1..]))
    }
}

fn io_error(e: std::io::Error, doing: &str) -> FswError {
    use std::io::ErrorKind as K;
    match e.kind() {
        K::WouldBlock | K::TimedOut => FswError {
            outcome: "flight_software_timeout",
            message: format!("no answer from the flight software in time ({doing})"),
        },
        K::UnexpectedEof | K::ConnectionReset | K::ConnectionAborted | K::BrokenPipe => FswError {
            outcome: "flight_software_closed",
            message: format!("the flight software closed the connection ({doing}: {e})"),
        },
        _ => FswError {
            outcome: "flight_software_closed",
            message: format!("the link to the flight software failed ({doing}: {e})"),
        },
    }
}

fn read_exact(s: &mut TcpStream, buf: &mut [u8]) -> Result<(), FswError> {
    s.read_exact(buf).map_err(|e| io_error(e, "receiving"))
}

/// The messages of `m` going `direction`, as the wire carries them.
fn write_messages(w: &mut Writer, iface: &Interface, m: &Messages, direction: Direction) {
    let ports: Vec<usize> = iface
        .ports_going(direction)
        .map(|(i, _)| i)
        .filter(|&i| m.present[i])
        .collect();
    w.u16(ports.len() as u16);
    for i in ports {
        w.u16(i as u16);
        if iface.ports[i].message.is_some() {
            w.u16(m.words[i].len() as u16);
            for &x in &m.words[i] {
                w.u16(x);
            }
        } else {
            w.u16(m.values[i].len() as u16);
            w.f64s(&m.values[i]);
        }
    }
}

/// The messages of a frame into `m` (cleared first), checked against the interface: each a
/// port going `direction`, with its words or its fields' count; ICD words are decoded into
/// the fields' values with the vehicle's ICD.
fn read_messages(
    r: &mut Reader,
    v: &Vehicle,
    iface: &Interface,
    direction: Direction,
    m: &mut Messages,
) -> Result<(), FswError> {
    m.clear();
    let n = r.u16()?;
    for _ in 0..n {
        let i = r.u16()? as usize;
        let Some(p) = iface.ports.get(i) else {
            return Err(protocol(format!(
                "message to port {i}: the interface has {} ports",
                iface.ports.len()
            )));
        };
        if p.direction != direction {
            return Err(protocol(format!(
                "message `{}` (port {i}) goes the other way",
                p.name
            )));
        }
        let count = r.u16()? as usize;
        match p.message.and_then(|msg| v.network.as_ref()?.message(msg)) {
            Some(decl) => {
                if count != decl.words {
                    return Err(protocol(format!(
                        "message `{}` with {count} words: the ICD's has {}",
                        p.name, decl.words
                    )));
                }
                let mut words = std::mem::take(&mut m.words[i]);
                words.clear();
                for _ in 0..count {
                    words.push(r.u16()?);
                }
                decl.decode_field_values(&words, m.set(i));
                m.words[i] = words;
            }
            None => {
                if count != p.fields.len() {
                    return Err(protocol(format!(
                        "message `{}` with {count} values: it has {} fields",
                        p.name,
                        p.fields.len()
                    )));
                }
                let values = m.set(i);
                values.clear();
                for _ in 0..count {
                    values.push(r.f64()?);
                }
            }
        }
    }
    Ok(())
}

/// ICD words for the ports of `m` that are ICD messages, from their fields' values.
fn encode_words(v: &Vehicle, iface: &Interface, m: &mut Messages) {
    for (i, p) in iface.ports.iter().enumerate() {
        if !m.present[i] {
            continue;
        }
        if let Some(decl) = p.message.and_then(|msg| v.network.as_ref()?.message(msg)) {
            decl.encode_field_values(&m.values[i], &mut m.words[i]);
        }
    }
}

fn write_telemetry(w: &mut Writer, t: &Telemetry) {
    w.u8(u8::from(t.navigation.is_some()) | u8::from(t.stop.is_some()) << 1);
    if let Some(n) = &t.navigation {
        w.u16(n.imu as u16);
        w.f64s(&[n.r_m.x, n.r_m.y, n.r_m.z, n.v_m_s.x, n.v_m_s.y, n.v_m_s.z]);
        w.f64s(&[n.q.w, n.q.i, n.q.j, n.q.k]);
    }
    w.f64s(&t.attitude_error_rad);
    w.f64(t.lateral_yaw_rad);
    w.u16(t.notices.len() as u16);
    for (name, cause) in &t.notices {
        w.string(name);
        w.string(cause);
    }
    if let Some((name, cause)) = &t.stop {
        w.string(name);
        w.string(cause);
    }
}

fn read_telemetry(r: &mut Reader, n_imus: usize, t: &mut Telemetry) -> Result<(), FswError> {
    let flags = r.u8()?;
    if flags & !3 != 0 {
        return Err(protocol(format!(
            "telemetry flags {flags:#04x}: only 1 and 2 are defined"
        )));
    }
    t.navigation = None;
    if flags & 1 != 0 {
        let imu = r.u16()? as usize;
        if imu >= n_imus {
            return Err(protocol(format!(
                "navigation on IMU {imu}: the vehicle has {n_imus}"
            )));
        }
        let [x, y, z, vx, vy, vz] = r.f64s::<6>()?;
        let [qw, qx, qy, qz] = r.f64s::<4>()?;
        t.navigation = Some(NavigatedState {
            imu,
            r_m: Vector3::new(x, y, z),
            v_m_s: Vector3::new(vx, vy, vz),
            q: UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz)),
        });
    }
    t.attitude_error_rad = r.f64s::<3>()?;
    t.lateral_yaw_rad = r.f64()?;
    t.notices.clear();
    for _ in 0..r.u16()? {
        t.notices.push((r.string()?, r.string()?));
    }
    t.stop = None;
    if flags & 2 != 0 {
        t.stop = Some((r.string()?, r.string()?));
    }
    Ok(())
}

/// Where a flight software listens, from `tcp://HOST:PORT`.
pub fn parse_address(url: &str) -> Result<String, String> {
    let Some(rest) = url.strip_prefix("tcp://") else {
        return Err(format!(
            "`{url}`: a flight software over a socket is tcp://HOST:PORT (e.g. tcp://127.0.0.1:5760)"
        ));
    };
    match rest.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok() => {
            Ok(rest.to_string())
        }
        _ => Err(format!(
            "`{url}`: a flight software over a socket is tcp://HOST:PORT, PORT a number 1–65535"
        )),
    }
}

/// A flight software in another process, at the far end of a TCP connection.
pub struct RemoteFlightSoftware {
    link: Link,
    v: Vehicle,
    interface: Interface,
    /// Where it is, for messages.
    address: String,
}

impl RemoteFlightSoftware {
    /// Connects to the flight software listening at `address` (`HOST:PORT`) for a run of
    /// `v`, and checks at the handshake that it flies the same interface. `timeout` bounds
    /// the connection and every answer (wall clock).
    pub fn connect(v: &Vehicle, address: &str, timeout: Duration) -> Result<Self, FswError> {
        let closed = |e: std::io::Error| FswError {
            outcome: "flight_software_closed",
            message: format!("cannot connect to the flight software at {address}: {e}"),
        };
        let addrs: Vec<_> = address.to_socket_addrs().map_err(closed)?.collect();
        let mut last = None;
        let mut stream = None;
        for a in &addrs {
            match TcpStream::connect_timeout(a, timeout) {
                Ok(s) => {
                    stream = Some(s);
                    break;
                }
                Err(e) => last = Some(e),
            }
        }
        let stream = stream
            .ok_or_else(|| closed(last.unwrap_or_else(|| std::io::Error::other("no address"))))?;
        let interface = Interface::of(v);
        let mut link = Link::new(stream, Some(timeout))?;
        let hash = interface.fingerprint(v);
        let mut w = Writer::default();
        w.u16(VERSION);
        w.u64(hash);
        w.string(&v.name);
        link.send(HELLO, &w)?;
        let (kind, body) = link.receive()?;
        let mut r = Reader {
            body,
            at: 0,
            kind: kind_name(kind),
        };
        match kind {
            WELCOME => {
                let version = r.u16()?;
                let theirs = r.u64()?;
                r.done()?;
                if version != VERSION {
                    return Err(protocol(format!(
                        "the flight software at {address} speaks protocol {version}; this is {VERSION}"
                    )));
                }
                if theirs != hash {
                    return Err(protocol(format!(
                        "the flight software at {address} flies another interface (hash {theirs:016x}; this vehicle's is {hash:016x}): it was built from another ICD (compare `rocketsim fsw VEHICLE --describe` on both sides)"
                    )));
                }
            }
            ERROR => {
                let reason = r.string()?;
                return Err(FswError::software(format!(
                    "the flight software at {address} refused the run: {reason}"
                )));
            }
            other => {
                return Err(protocol(format!(
                    "the flight software at {address} answered HELLO with a frame of kind {other} ({})",
                    kind_name(other)
                )));
            }
        }
        Ok(RemoteFlightSoftware {
            link,
            v: v.clone(),
            interface,
            address: address.to_string(),
        })
    }

    /// The answer to a START or CYCLE: REPLY, or the far side's ERROR.
    fn reply(&mut self, out: Option<&mut Outbox>, tel: &mut Telemetry) -> Result<(), FswError> {
        let (kind, body) = self.link.receive()?;
        let mut r = Reader {
            body,
            at: 0,
            kind: kind_name(kind),
        };
        match kind {
            REPLY => {
                let mut scratch;
                let messages = match out {
                    Some(o) => &mut o.messages,
                    None => {
                        scratch = Messages::new(&self.interface);
                        &mut scratch
                    }
                };
                read_messages(
                    &mut r,
                    &self.v,
                    &self.interface,
                    Direction::FromSoftware,
                    messages,
                )?;
                read_telemetry(&mut r, self.v.imus.len(), tel)?;
                r.done()
            }
            ERROR => Err(FswError::software(format!(
                "the flight software at {} stopped: {}",
                self.address,
                r.string()?
            ))),
            other => Err(protocol(format!(
                "the flight software at {} answered with a frame of kind {other} ({}), not REPLY",
                self.address,
                kind_name(other)
            ))),
        }
    }
}

impl FlightSoftware for RemoteFlightSoftware {
    fn start(
        &mut self,
        t_s: f64,
        alignment: &[Alignment],
        telemetry: &mut Telemetry,
    ) -> Result<(), FswError> {
        let mut w = Writer::default();
        w.f64(t_s);
        w.u16(alignment.len() as u16);
        for a in alignment {
            w.u16(a.imu as u16);
            w.f64s(&[a.r_m.x, a.r_m.y, a.r_m.z, a.v_m_s.x, a.v_m_s.y, a.v_m_s.z]);
            w.f64s(&[a.q.w, a.q.i, a.q.j, a.q.k]);
        }
        self.link.send(START, &w)?;
        self.reply(None, telemetry)
    }

    fn cycle(&mut self, t_s: f64, received: &Messages, out: &mut Outbox) -> Result<(), FswError> {
        let mut w = Writer::default();
        w.f64(t_s);
        write_messages(&mut w, &self.interface, received, Direction::ToSoftware);
        self.link.send(CYCLE, &w)?;
        let mut tel = std::mem::take(&mut out.telemetry);
        let got = self.reply(Some(out), &mut tel);
        out.telemetry = tel;
        got
    }
}

impl Drop for RemoteFlightSoftware {
    fn drop(&mut self) {
        let mut w = Writer::default();
        w.string("the run is over");
        let _ = self.link.send(END, &w);
    }
}

/// Serves the built-in flight software of `v` on one connection `stream`, until the
/// simulation ends the run or the link fails (the error says how). `timeout` bounds the
/// wait for each frame (None: wait for ever).
pub fn serve(v: &Vehicle, stream: TcpStream, timeout: Option<Duration>) -> Result<(), FswError> {
    let interface = Interface::of(v);
    let mut link = Link::new(stream, timeout)?;
    let mut software = BuiltinFlightSoftware::new(v, &interface).ok_or_else(|| {
        FswError::software("the vehicle declares no [computer]: it has no built-in flight software")
    })?;
    let mut received = Messages::new(&interface);
    let mut out = Outbox::new(&interface);
    let refuse = |link: &mut Link, reason: String| -> FswError {
        let mut w = Writer::default();
        w.string(&reason);
        let _ = link.send(ERROR, &w);
        protocol(reason)
    };
    // The handshake.
    {
        let (kind, body) = link.receive()?;
        let mut r = Reader {
            body,
            at: 0,
            kind: kind_name(kind),
        };
        if kind != HELLO {
            let reason = format!("the first frame must be HELLO (got kind {kind})");
            return Err(refuse(&mut link, reason));
        }
        let version = r.u16()?;
        let hash = r.u64()?;
        let name = r.string()?;
        r.done()?;
        let ours = interface.fingerprint(v);
        if version != VERSION {
            let reason = format!("protocol {version}: this flight software speaks {VERSION}");
            return Err(refuse(&mut link, reason));
        }
        if hash != ours {
            let reason = format!(
                "vehicle `{name}`'s interface has hash {hash:016x}; this flight software's (vehicle `{}`) is {ours:016x}: they were built from different ICDs",
                v.name
            );
            return Err(refuse(&mut link, reason));
        }
        let mut w = Writer::default();
        w.u16(VERSION);
        w.u64(ours);
        link.send(WELCOME, &w)?;
    }
    loop {
        let (kind, body) = link.receive()?;
        let mut r = Reader {
            body,
            at: 0,
            kind: kind_name(kind),
        };
        let step = match kind {
            START => (|| {
                let t = r.f64()?;
                let n = r.u16()?;
                let mut alignment = Vec::with_capacity(n as usize);
                for _ in 0..n {
                    let imu = r.u16()? as usize;
                    if imu >= v.imus.len() {
                        return Err(protocol(format!(
                            "alignment of IMU {imu}: the vehicle has {}",
                            v.imus.len()
                        )));
                    }
                    let [x, y, z, vx, vy, vz] = r.f64s::<6>()?;
                    let [qw, qx, qy, qz] = r.f64s::<4>()?;
                    alignment.push(Alignment {
                        imu,
                        r_m: Vector3::new(x, y, z),
                        v_m_s: Vector3::new(vx, vy, vz),
                        q: UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz)),
                    });
                }
                r.done()?;
                out.clear();
                software.start(t, &alignment, &mut out.telemetry)?;
                Ok(())
            })(),
            CYCLE => (|| {
                let t = r.f64()?;
                read_messages(&mut r, v, &interface, Direction::ToSoftware, &mut received)?;
                r.done()?;
                out.clear();
                software.cycle(t, &received, &mut out)?;
                encode_words(v, &interface, &mut out.messages);
                Ok(())
            })(),
            END => return Ok(()),
            other => Err(protocol(format!(
                "a frame of kind {other} ({}) in the run",
                kind_name(other)
            ))),
        };
        if let Err(e) = step {
            return Err(refuse(&mut link, e.message));
        }
        let mut w = Writer::default();
        write_messages(&mut w, &interface, &out.messages, Direction::FromSoftware);
        write_telemetry(&mut w, &out.telemetry);
        link.send(REPLY, &w)?;
    }
}

/// Listens on `listener` and serves the built-in flight software of `v` to every simulation
/// that connects, each on a thread of its own; `once` stops after the first connection ends.
/// `log` hears of each connection's end.
pub fn listen(
    v: &Vehicle,
    listener: TcpListener,
    timeout: Option<Duration>,
    once: bool,
    log: &(dyn Fn(String) + Sync),
) -> std::io::Result<()> {
    std::thread::scope(|scope| {
        for stream in listener.incoming() {
            let stream = stream?;
            let peer = stream
                .peer_addr()
                .map_or_else(|_| "?".to_string(), |a| a.to_string());
            let handle = scope.spawn(move || match serve(v, stream, timeout) {
                Ok(()) => log(format!("{peer}: the run ended")),
                Err(e) => log(format!("{peer}: {} ({})", e.message, e.outcome)),
            });
            if once {
                let _ = handle.join();
                return Ok(());
            }
        }
        Ok(())
    })
}

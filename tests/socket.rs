//! Software in the loop over a socket: the built-in served by `fsw::socket::serve` in another
//! thread flies, over loopback, the in-process flight to the byte at every seed; a peer that
//! goes silent, closes early, sends a malformed frame, a wrong length or message, a NaN, or
//! flies another ICD stops the run (or refuses it) with a named outcome and a clear message,
//! the record up to then whole. The misbehaving peers below write their frames by hand from
//! the protocol's description (the README's "Your own flight software"), not with the
//! crate's codec.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::Duration;

use rocketsim::fsw::socket::{RemoteFlightSoftware, serve};
use rocketsim::fsw::{Direction, Interface};
use rocketsim::{Fidelity, Flight, RunOptions, Simulation, Vehicle, simulate};

fn opts(fidelity: Fidelity, seed: u64, until: Option<f64>) -> RunOptions {
    RunOptions {
        fidelity,
        seed,
        until_s: until,
        ..RunOptions::default()
    }
}

/// Flies `v` with the flight software at the far end of a connection to a listener served
/// by `peer` on its own thread.
fn fly_remote(
    v: &Vehicle,
    o: &RunOptions,
    timeout: Duration,
    peer: impl FnOnce(TcpStream) + Send + 'static,
) -> Result<Flight, String> {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        peer(stream);
    });
    let result = RemoteFlightSoftware::connect(v, &addr, timeout)
        .map_err(|e| format!("{} ({})", e.message, e.outcome))
        .and_then(|sw| {
            Simulation::with_flight_software(v, o, Box::new(sw))
                .map_err(|e| e.to_string())
                .map(Simulation::run)
        });
    server.join().unwrap();
    result
}

fn builtin_peer(v: &Vehicle) -> impl FnOnce(TcpStream) + Send + 'static {
    let v = v.clone();
    move |s| {
        let _ = serve(&v, s, Some(Duration::from_secs(30)));
    }
}

#[test]
fn through_the_socket_the_built_in_flies_the_in_process_flight_at_every_seed() {
    let v = Vehicle::paper().unwrap();
    for (fidelity, seed, until) in [
        (Fidelity::RigidBody, 0, None),
        (Fidelity::RigidBody, 7, None),
        (Fidelity::Multibody, 3, Some(125.0)),
    ] {
        let o = RunOptions {
            faults: vec![rocketsim::model::network::parse_fault("link458:drop@20").unwrap()],
            ..opts(fidelity, seed, until)
        };
        let local = simulate(&v, &o).unwrap();
        let remote = fly_remote(&v, &o, Duration::from_secs(30), builtin_peer(&v)).unwrap();
        // As text: a spent body's flight-computer columns are NaN, which `==` never equals.
        let (a, b) = (
            format!("{:?}", local.samples),
            format!("{:?}", remote.samples),
        );
        assert!(a == b, "{fidelity:?} seed {seed}: the samples differ");
        assert_eq!(local.events, remote.events, "{fidelity:?} seed {seed}");
        assert_eq!(local.bus, remote.bus, "{fidelity:?} seed {seed}");
        assert_eq!(local.gimbals, remote.gimbals, "{fidelity:?} seed {seed}");
        assert_eq!(local.outcome, remote.outcome);
    }
}

// A peer by hand: frames as the protocol describes them.

fn frame(kind: u8, body: &[u8]) -> Vec<u8> {
    let mut f = ((body.len() + 1) as u32).to_be_bytes().to_vec();
    f.push(kind);
    f.extend_from_slice(body);
    f
}

fn read_frame(s: &mut TcpStream) -> Option<(u8, Vec<u8>)> {
    let mut len = [0u8; 4];
    s.read_exact(&mut len).ok()?;
    let mut body = vec![0u8; u32::from_be_bytes(len) as usize];
    s.read_exact(&mut body).ok()?;
    Some((body[0], body[1..].to_vec()))
}

/// Answers HELLO with WELCOME and the interface hash it was sent (so it agrees), then START
/// with an empty REPLY; hands every later frame to `then`.
fn handshaking(
    then: impl FnMut(&mut TcpStream, u8, &[u8]) -> bool + Send + 'static,
) -> impl FnOnce(TcpStream) + Send + 'static {
    let mut then = then;
    move |mut s| {
        let (kind, body) = read_frame(&mut s).unwrap();
        assert_eq!(kind, 1, "HELLO first");
        assert_eq!(u16::from_be_bytes([body[0], body[1]]), 1, "version 1");
        let mut w = vec![0, 1];
        w.extend_from_slice(&body[2..10]);
        s.write_all(&frame(2, &w)).unwrap();
        let (kind, _) = read_frame(&mut s).unwrap();
        assert_eq!(kind, 3, "START");
        s.write_all(&frame(5, &empty_reply())).unwrap();
        while let Some((kind, body)) = read_frame(&mut s) {
            if !then(&mut s, kind, &body) {
                break;
            }
        }
    }
}

/// A REPLY body with no message and no telemetry (NaN errors, no notices).
fn empty_reply() -> Vec<u8> {
    let mut b = vec![0, 0, 0];
    for _ in 0..4 {
        b.extend_from_slice(&f64::NAN.to_be_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    b
}

fn stopped(f: &Flight) -> (&str, &str) {
    match &f.outcome {
        rocketsim::record::Outcome::Stopped(m) => (f.stopped_by.as_deref().unwrap_or(""), m),
        o => panic!("{o:?}"),
    }
}

/// The run stops at the first cycle with `outcome`, its message saying `says`, and what it
/// recorded up to then writes whole.
fn stops_with(peer: impl FnOnce(TcpStream) + Send + 'static, outcome: &str, says: &str) {
    let v = Vehicle::paper().unwrap();
    let f = fly_remote(
        &v,
        &opts(Fidelity::RigidBody, 0, None),
        Duration::from_millis(300),
        peer,
    )
    .unwrap();
    let (name, msg) = stopped(&f);
    assert_eq!(name, outcome, "{msg}");
    assert!(msg.contains(says), "{msg}");
    assert!(msg.contains("t = -0.980 s"), "{msg}");
    let dir = tempfile::tempdir().unwrap();
    f.write_outputs(dir.path(), &v).unwrap();
    let events = std::fs::read_to_string(dir.path().join("events.csv")).unwrap();
    assert!(events.lines().last().unwrap().contains(outcome), "{events}");
    assert!(dir.path().join("bus.ch10").is_file());
}

#[test]
fn a_peer_that_goes_silent_stops_the_run_at_the_wall_clock_timeout() {
    stops_with(
        handshaking(|_, _, _| {
            std::thread::sleep(Duration::from_millis(600));
            false
        }),
        "flight_software_timeout",
        "no answer from the flight software in time",
    );
}

#[test]
fn a_peer_that_closes_early_stops_the_run() {
    stops_with(
        handshaking(|_, _, _| false),
        "flight_software_closed",
        "closed",
    );
}

#[test]
fn a_malformed_frame_stops_the_run() {
    // A frame of kind 9, which the protocol does not know.
    stops_with(
        handshaking(|s, _, _| {
            let _ = s.write_all(&frame(9, &[1, 2, 3]));
            false
        }),
        "flight_software_protocol",
        "kind 9",
    );
    // A length of zero, which cannot hold a kind.
    stops_with(
        handshaking(|s, _, _| {
            let _ = s.write_all(&[0, 0, 0, 0]);
            false
        }),
        "flight_software_protocol",
        "a frame of length 0",
    );
}

#[test]
fn a_wrong_length_or_message_stops_the_run() {
    let v = Vehicle::paper().unwrap();
    let iface = Interface::of(&v);
    let servo = iface.port("servo2_commands").unwrap() as u16;
    let imu = iface.port("imu1_increments").unwrap() as u16;
    let reply = move |port: u16, words: u16| {
        let mut b = vec![0, 1];
        b.extend_from_slice(&port.to_be_bytes());
        b.extend_from_slice(&words.to_be_bytes());
        b.extend(std::iter::repeat_n(0u8, 2 * words as usize));
        b.extend_from_slice(&empty_reply()[2..]);
        b
    };
    // 7 words for the 8 of the ICD's servo2_commands.
    stops_with(
        handshaking(move |s, _, _| {
            let _ = s.write_all(&frame(5, &reply(servo, 7)));
            false
        }),
        "flight_software_protocol",
        "`servo2_commands` with 7 words: the ICD's has 8",
    );
    // A message the flight software receives, sent back.
    stops_with(
        handshaking(move |s, _, _| {
            let _ = s.write_all(&frame(5, &reply(imu, 6)));
            false
        }),
        "flight_software_protocol",
        "`imu1_increments` (port 0) goes the other way",
    );
    // A frame whose length says more than its contents hold.
    stops_with(
        handshaking(move |s, _, _| {
            let mut body = reply(servo, 8);
            body.extend_from_slice(&[0xAB; 5]);
            let _ = s.write_all(&frame(5, &body));
            false
        }),
        "flight_software_protocol",
        "5 bytes more than its contents",
    );
}

#[test]
fn a_nan_from_the_peer_stops_the_run() {
    let v = Vehicle::paper().unwrap();
    let iface = Interface::of(&v);
    let rcs = iface.port("rcs_command").unwrap() as u16;
    assert!(
        iface.ports[rcs as usize].message.is_none()
            && iface.ports[rcs as usize].direction == Direction::FromSoftware
    );
    stops_with(
        handshaking(move |s, _, _| {
            let mut b = vec![0, 1];
            b.extend_from_slice(&rcs.to_be_bytes());
            b.extend_from_slice(&3u16.to_be_bytes());
            for x in [0.0, f64::NAN, 0.0] {
                b.extend_from_slice(&f64::to_be_bytes(x));
            }
            b.extend_from_slice(&empty_reply()[2..]);
            let _ = s.write_all(&frame(5, &b));
            false
        }),
        "flight_software_error",
        "`rcs_command` with `y_n_m` = NaN",
    );
}

#[test]
fn a_peer_built_from_another_icd_is_refused_at_the_handshake() {
    let v = Vehicle::paper().unwrap();
    let other = v
        .with_overrides(&[rocketsim::Override::parse(
            "buses.main.messages.imu1_increments.fields.dv_x.lsb=2.0e-4",
        )
        .unwrap()])
        .unwrap();
    let e = fly_remote(
        &v,
        &opts(Fidelity::RigidBody, 0, None),
        Duration::from_secs(5),
        builtin_peer(&other),
    )
    .unwrap_err();
    assert!(
        e.contains("refused the run") && e.contains("different ICDs"),
        "{e}"
    );
    // Nobody listening: a clear error, not a hang.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let e = RemoteFlightSoftware::connect(&v, &format!("127.0.0.1:{port}"), Duration::from_secs(2))
        .err()
        .unwrap();
    assert_eq!(e.outcome, "flight_software_closed");
    assert!(e.message.contains("cannot connect"), "{}", e.message);
}

//! The flight software's room: its interface is the vehicle's ICD, it hears exactly what the
//! buses carried and the sequence's events with their times, the built-in flies the same
//! flight behind any forwarding shell, its commands to fire events are kept to the
//! nanosecond, and a flight software that sends nonsense stops the run with a named outcome
//! and a record that is whole.

mod common;

use std::sync::{Arc, Mutex};

use rocketsim::fsw::{
    Alignment, BuiltinFlightSoftware, Direction, FlightSoftware, FswError, Interface, Messages,
    Outbox, PortKind, Telemetry,
};
use rocketsim::{Fidelity, RunOptions, Simulation, Vehicle, simulate};

fn rigid_body() -> RunOptions {
    RunOptions {
        fidelity: Fidelity::RigidBody,
        ..RunOptions::default()
    }
}

/// What a flight software was handed each cycle: the time and the messages.
type Heard = Arc<Mutex<Vec<(f64, Messages)>>>;

/// What a shell may change of what the built-in sends, at a cycle's time.
type Edit = Box<dyn FnMut(f64, &Interface, &mut Outbox) + Send>;

/// The built-in behind a shell that keeps what it received and may change what it sends.
struct Shell {
    inner: BuiltinFlightSoftware,
    heard: Heard,
    edit: Edit,
    interface: Interface,
}

impl Shell {
    fn new(v: &Vehicle, edit: Edit) -> (Shell, Heard) {
        let interface = Interface::of(v);
        let heard: Heard = Arc::default();
        let shell = Shell {
            inner: BuiltinFlightSoftware::new(v, &interface).expect("the paper has a computer"),
            heard: heard.clone(),
            edit,
            interface,
        };
        (shell, heard)
    }
}

impl FlightSoftware for Shell {
    fn start(&mut self, t: f64, a: &[Alignment], tel: &mut Telemetry) -> Result<(), FswError> {
        self.inner.start(t, a, tel)
    }

    fn cycle(&mut self, t: f64, rx: &Messages, out: &mut Outbox) -> Result<(), FswError> {
        self.heard.lock().unwrap().push((t, rx.clone()));
        self.inner.cycle(t, rx, out)?;
        (self.edit)(t, &self.interface, out);
        Ok(())
    }
}

fn fly_with(v: &Vehicle, opts: &RunOptions, sw: Shell) -> rocketsim::Flight {
    Simulation::with_flight_software(v, opts, Box::new(sw))
        .expect("the run starts")
        .run()
}

#[test]
fn the_interface_of_the_paper_vehicle_is_its_declared_icd() {
    let v = Vehicle::paper().unwrap();
    let iface = Interface::of(&v);
    // The ICD as the vehicle file declares it, read by another TOML reader.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper/vehicle.toml");
    let file: toml::Table = std::fs::read_to_string(path).unwrap().parse().unwrap();
    let buses = file["buses"].as_table().unwrap();
    let declared = buses["main"]["messages"]
        .as_array()
        .unwrap()
        .iter()
        .chain(buses["link458"]["messages"].as_array().unwrap());
    for m in declared {
        let name = m["name"].as_str().unwrap();
        let payload = m["payload"].as_str().unwrap();
        let port = iface.port(name);
        if payload == "sequencer" {
            // The sequencer's discretes are the bus controller's, sent as the sequence fires.
            assert!(port.is_none(), "{name}");
            continue;
        }
        let p = &iface.ports[port.unwrap_or_else(|| panic!("no port {name}"))];
        let want = if payload == "imu-increments" || payload == "servo-measured" {
            Direction::ToSoftware
        } else {
            Direction::FromSoftware
        };
        assert_eq!(p.direction, want, "{name}");
        assert!(p.message.is_some(), "{name} crosses as the ICD's words");
        let fields: Vec<(&str, &str)> = m["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| (f["name"].as_str().unwrap(), f["unit"].as_str().unwrap()))
            .collect();
        let ours: Vec<(&str, &str)> = p
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.unit.as_str()))
            .collect();
        assert_eq!(ours, fields, "{name}");
    }
    // What no bus carries: the two core engines' (fixed) nozzles, the RCS, and the sequence.
    let direct = &iface.ports[iface.port("gimbal_commands").unwrap()];
    let names: Vec<&str> = direct.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["core_1_dy", "core_1_dz", "core_2_dy", "core_2_dz"]);
    let rcs = &iface.ports[iface.port("rcs_command").unwrap()];
    assert_eq!(rcs.fields.len(), 3);
    let seq = &iface.ports[iface.port("sequence").unwrap()];
    let events: Vec<String> = v.events_flown().into_iter().map(|e| e.name).collect();
    let fields: Vec<String> = seq.fields.iter().map(|f| f.name.clone()).collect();
    assert_eq!(fields, events);
    assert!(
        events.contains(&"impact".to_string()) && events.contains(&"core_depleted".to_string())
    );
    // The hash both ends of a socket compare changes with any field's scaling.
    let other = v
        .with_overrides(&[rocketsim::Override::parse(
            "buses.main.messages.servo2_commands.fields.stage2_1_dy.lsb=2.0e-4",
        )
        .unwrap()])
        .unwrap();
    assert_ne!(
        iface.fingerprint(&v),
        Interface::of(&other).fingerprint(&other)
    );
    assert_eq!(iface.fingerprint(&v), Interface::of(&v).fingerprint(&v));
}

#[test]
fn without_buses_every_message_is_implied_and_crosses_as_numbers() {
    let (s, path) = common::paper_copy(&[]);
    let text = std::fs::read_to_string(&path).unwrap();
    let (a, b) = (
        text.find("[buses.main]").unwrap(),
        text.find("# Equivalent aerodynamics").unwrap(),
    );
    s.write("vehicle.toml", &format!("{}{}", &text[..a], &text[b..]));
    let v = Vehicle::load(&path).unwrap();
    let iface = Interface::of(&v);
    assert!(iface.ports.iter().all(|p| p.message.is_none()));
    for imu in &v.imus {
        let p = &iface.ports[iface.port(&format!("{}_increments", imu.name)).unwrap()];
        let units: Vec<&str> = p.fields.iter().map(|f| f.unit.as_str()).collect();
        assert_eq!(units, ["m/s", "m/s", "m/s", "rad", "rad", "rad"]);
    }
    let direct = &iface.ports[iface.port("gimbal_commands").unwrap()];
    assert_eq!(direct.fields.len(), 2 * v.engines.len());
    // And the built-in flies it, through them.
    let f = simulate(&v, &rigid_body()).unwrap();
    assert_eq!(
        f.stopped_by.as_deref(),
        Some("stage2_cutoff"),
        "{:?}",
        f.outcome
    );
}

#[test]
fn behind_a_shell_the_built_in_flies_its_own_flight_and_hears_what_the_buses_carried() {
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        faults: vec![rocketsim::model::network::parse_fault("imu1:no-response@40").unwrap()],
        ..rigid_body()
    };
    let direct = simulate(&v, &opts).unwrap();
    let (shell, heard) = Shell::new(&v, Box::new(|_, _, _| {}));
    let shelled = fly_with(&v, &opts, shell);
    assert_eq!(direct.samples, shelled.samples);
    assert_eq!(direct.events, shelled.events);
    assert_eq!(direct.bus, shelled.bus);
    assert_eq!(direct.gimbals, shelled.gimbals);
    assert!(direct.events.iter().any(|e| e.name == "imu_failover"));

    let iface = Interface::of(&v);
    let heard = heard.lock().unwrap();
    // Every IMU message it received is the words of a transfer that crossed the bus in that
    // cycle, and every such transfer reached it.
    for (k, imu) in v.imus.iter().enumerate() {
        let port = iface.port_of(&PortKind::ImuIncrements(k)).unwrap();
        let name = &iface.ports[port].name;
        let terminal = if imu.name == "imu_stage1" { 1 } else { 2 };
        let polled: Vec<(f64, &Vec<u16>)> = direct
            .bus
            .iter()
            .filter(|r| {
                r.outcome == "ok"
                    && r.command_word >> 11 == terminal
                    && r.command_word & 0x0400 != 0
            })
            .map(|r| (r.time_s, &r.data_words))
            .collect();
        let got: Vec<(f64, &Vec<u16>)> = heard
            .iter()
            .filter(|(_, m)| m.present[port])
            .map(|(t, m)| (*t, &m.words[port]))
            .collect();
        assert!(got.len() > 1000, "{name}: {}", got.len());
        assert_eq!(got.len(), polled.len(), "{name}");
        for ((t, w), (tb, wb)) in got.iter().zip(&polled) {
            // The poll starts within the frame the cycle opens, and carries the same words.
            assert!(*tb >= *t && *tb < t + 0.02, "{name} at {t}: poll at {tb}");
            assert_eq!(w, wb, "{name} at {t}");
        }
    }
    // The sequence: each event heard once, with its time, in the cycle that followed it.
    let seq = iface.port_of(&PortKind::Sequence).unwrap();
    for (i, e) in direct.events.iter().enumerate() {
        let Some(k) = iface.events.iter().position(|n| *n == e.name) else {
            continue; // the network's and the flight software's own notices
        };
        let when: Vec<(f64, f64)> = heard
            .iter()
            .filter_map(|(t, m)| m.get(seq).map(|x| (*t, x[k])))
            .filter(|(_, x)| !x.is_nan())
            .collect();
        if e.time_s >= direct.events.last().unwrap().time_s {
            continue; // the run ended before another cycle
        }
        assert_eq!(when.len(), 1, "event {i} `{}` heard {when:?}", e.name);
        let (t_cycle, t_event) = when[0];
        assert_eq!(t_event, e.time_s, "{}", e.name);
        assert!(
            t_cycle >= t_event && t_cycle < t_event + 0.02 + 1e-9,
            "{}",
            e.name
        );
    }
}

#[test]
fn an_event_the_flight_software_commands_fires_at_the_time_it_gives() {
    let v = Vehicle::paper().unwrap();
    // Cut stage 2 off 13.7 ms after the first cycle past 100 s, whatever guidance would do.
    let t_cut = std::sync::Arc::new(std::sync::Mutex::new(None::<f64>));
    let keep = t_cut.clone();
    let edit = move |t: f64, iface: &Interface, out: &mut Outbox| {
        if t > 100.0 {
            let port = iface.port("sequence_command").unwrap();
            let k = iface
                .events
                .iter()
                .position(|e| e == "stage2_cutoff")
                .unwrap();
            let mut slot = keep.lock().unwrap();
            let at = *slot.get_or_insert(t + 0.0137);
            out.messages.set(port)[k] = at;
        }
    };
    let (shell, _) = Shell::new(&v, Box::new(edit));
    let f = fly_with(&v, &rigid_body(), shell);
    let at = t_cut.lock().unwrap().expect("commanded");
    let cut = f.events.iter().find(|e| e.name == "stage2_cutoff").unwrap();
    assert_eq!(
        cut.time_s, at,
        "fired at the commanded instant, inside its step"
    );
    assert!((at * 1e9).round() % 1e7 != 0.0, "off the 10 ms grid");
    assert_eq!(f.stopped_by.as_deref(), Some("stage2_cutoff"));
    // The engines stopped there: no thrust after the cut-off's own row.
    let after = f
        .samples
        .iter()
        .filter(|s| s.body == 0 && s.time_s > at + 1e-9)
        .map(|s| s.thrust_n)
        .fold(0.0, f64::max);
    assert_eq!(after, 0.0);
}

#[test]
fn a_flight_software_that_sends_nonsense_stops_the_run_with_a_named_outcome() {
    let v = Vehicle::paper().unwrap();
    let edit = |t: f64, iface: &Interface, out: &mut Outbox| {
        if t >= 30.0 {
            let port = iface.port("servo2_commands").unwrap();
            out.messages.set(port)[1] = f64::NAN;
        }
    };
    let (shell, _) = Shell::new(&v, Box::new(edit));
    let f = fly_with(&v, &rigid_body(), shell);
    assert_eq!(f.stopped_by.as_deref(), Some("flight_software_error"));
    let msg = match &f.outcome {
        rocketsim::record::Outcome::Stopped(m) => m.clone(),
        o => panic!("{o:?}"),
    };
    assert!(
        msg.contains("servo2_commands")
            && msg.contains("stage2_1_dz")
            && msg.contains("t = 30.000"),
        "{msg}"
    );
    // Everything up to then is recorded and written whole.
    let last = f.samples.last().unwrap().time_s;
    assert_eq!(last, 30.0);
    let dir = tempfile::tempdir().unwrap();
    f.write_outputs(dir.path(), &v).unwrap();
    let events = std::fs::read_to_string(dir.path().join("events.csv")).unwrap();
    assert!(
        events
            .lines()
            .last()
            .unwrap()
            .contains("flight_software_error"),
        "{events}"
    );
    let rows = csv::Reader::from_path(dir.path().join("trajectory.csv"))
        .unwrap()
        .records()
        .count();
    assert!(rows > 300, "{rows}");
}

#[test]
fn a_flight_software_needs_attitude_dynamics_and_a_computer() {
    let v = Vehicle::paper().unwrap();
    let iface = Interface::of(&v);
    let sw = BuiltinFlightSoftware::new(&v, &iface).unwrap();
    let pm = RunOptions::default();
    let e = Simulation::with_flight_software(&v, &pm, Box::new(sw))
        .err()
        .expect("refused at the point mass")
        .to_string();
    assert!(e.contains("rigid-body or multibody"), "{e}");
}

#[test]
fn a_cycle_the_imu_in_use_misses_is_navigated_once() {
    // One message error on imu1 at 30 s (refused on both buses): that cycle navigates on
    // imu2's increments, and imu1's next message holds the missed cycle too (its terminal
    // keeps what it could not send). Navigated once, the navigation error is what it is
    // without the fault, to the rotational terms over the IMUs' lever arm for one cycle
    // (ω²·d·h ≈ (0.01 rad/s)²·20 m·0.02 s = 4e-5 m/s); counted twice it was off by 0.41 m/s.
    let v = Vehicle::paper().unwrap();
    let fly = |faults: &[&str]| {
        let o = RunOptions {
            until_s: Some(60.0),
            faults: faults
                .iter()
                .map(|f| rocketsim::model::network::parse_fault(f).unwrap())
                .collect(),
            ..rigid_body()
        };
        let f = simulate(&v, &o).unwrap();
        let s = f.samples.iter().rev().find(|s| s.body == 0).unwrap().gnc;
        let dv = s.nav_error_m_s;
        (dv[0].hypot(dv[1]).hypot(dv[2]), f)
    };
    let (clean, _) = fly(&[]);
    let (faulted, f) = fly(&["imu1:message-error@30"]);
    assert!(
        f.bus
            .iter()
            .any(|r| r.outcome == "message-error" && r.time_s >= 30.0)
    );
    assert!((faulted - clean).abs() < 1e-4, "{faulted} vs {clean} m/s");
}

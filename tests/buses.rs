//! The paper vehicle's avionics buses: the schedule's wire times against the hand count of
//! MIL-STD-1553B words, the 458 frames against an independent decode, the resolution the words
//! impose, and each fault against the behaviour the standard prescribes (retry on the other
//! bus, flag the terminal, fall back to the other IMU, or end the flight with the cause).

mod common;

use rocketsim::bus::{Frame, StatusWord, Word};
use rocketsim::model::network::{BusRecord, FaultDecl, FaultKind, parse_fault};
use rocketsim::record::Outcome;
use rocketsim::{Fidelity, Flight, RunOptions, Vehicle, simulate};

fn fly(faults: &[&str], until: Option<f64>) -> Flight {
    fly_vehicle(&Vehicle::paper().unwrap(), faults, until)
}

fn fly_vehicle(v: &Vehicle, faults: &[&str], until: Option<f64>) -> Flight {
    let faults: Vec<FaultDecl> = faults.iter().map(|f| parse_fault(f).unwrap()).collect();
    let opts = RunOptions {
        fidelity: Fidelity::RigidBody,
        until_s: until,
        faults,
        ..RunOptions::default()
    };
    simulate(v, &opts).unwrap()
}

fn same_trajectory(a: &Flight, b: &Flight) -> bool {
    a.samples.len() == b.samples.len()
        && a.samples.iter().zip(&b.samples).all(|(x, y)| {
            x.time_s == y.time_s && x.position_m == y.position_m && x.velocity_m_s == y.velocity_m_s
        })
}

fn rows_at<'a>(f: &'a Flight, t: f64, bus: &str) -> Vec<&'a BusRecord> {
    f.bus
        .iter()
        .filter(|r| r.bus == bus && r.time_s >= t - 1e-12 && r.time_s < t + 0.02 - 1e-9)
        .collect()
}

#[test]
fn the_schedule_takes_the_wire_time_of_its_words() {
    let f = fly(&[], Some(30.0));
    // One minor frame (20 ms) before separation: both IMUs (RT→BC, 6 data words), then the
    // stage-2 servo controller's commands (BC→RT, 8 words) and measured angles (RT→BC, 8).
    // Each is command + data + status words at 20 µs, one 8 µs response and a 4 µs gap:
    // 6 words: 20 + 8 + 20 + 120 + 4 = 172 µs; 8 words: 20 + 160 + 8 + 20 + 4 = 212 µs.
    let frame = rows_at(&f, 10.0, "A");
    assert_eq!(frame.len(), 4, "{frame:?}");
    let gaps: Vec<f64> = frame
        .windows(2)
        .map(|w| (w[1].time_s - w[0].time_s) * 1e6)
        .collect();
    for (got, want) in gaps.iter().zip([172.0, 172.0, 212.0]) {
        assert!((got - want).abs() < 1e-6, "{gaps:?}");
    }
    // The command words from the standard's bit layout: RT 1 transmit, subaddress 1, 6 words
    // = 00001 1 00001 00110 = 0x0C26; RT 3 receive, subaddress 2, 8 words = 0x1848.
    assert_eq!(frame[0].command_word, 0x0C26);
    assert_eq!(frame[2].command_word, 0x1848);
    // Every status word is a clear answer from the addressed RT.
    for r in &frame {
        let s = StatusWord::decode(Word::command_status(r.status_word.unwrap())).unwrap();
        assert_eq!(u16::from(s.rt), r.command_word >> 11);
        assert!(!s.message_error && !s.busy && !s.terminal_flag);
    }
    // The load of a frame without events is those 768 µs of 20 000.
    let a = &f.bus_stats[0];
    assert!((a.mean_load - 768.0 / 20000.0).abs() < 1e-9, "{a:?}");
}

#[test]
fn the_458_frames_carry_the_height_and_the_boosters_swing_angles() {
    let f = fly(&[], Some(30.0));
    let frames: Vec<&BusRecord> = f.bus.iter().filter(|r| r.bus == "link458").collect();
    // One frame per 20 ms cycle from the first cycle at −0.98 s.
    assert_eq!(frames.len(), 1550);
    for r in &frames {
        let bytes: Vec<u8> = r.data_words.iter().map(|&w| w as u8).collect();
        let frame = Frame::decode(&bytes).expect("a clean frame decodes with its CRC");
        // Height (4 m a count) and four engines' (δy, δz) at 1e-4 rad a count.
        assert_eq!(frame.payload.len(), 2 + 4 * 4);
        let height = u16::from_be_bytes([frame.payload[0], frame.payload[1]]) as f64 * 4.0;
        // The height is the navigated one of the IMU in use, against the recorded height of
        // the reference point: half a count (2 m) plus their lever arm (under 10 m on this
        // stack) plus the navigation error (under a metre to 30 s).
        let s = f.at(0, r.time_s).unwrap();
        assert!(
            (height - s.alt_m).abs() <= 2.0 + 10.0 + 1.0,
            "{height} vs {}",
            s.alt_m
        );
    }
    // 28 bytes of 11 bits (start, 8 data, odd parity, stop) at 115 200 bit/s: 2.674 ms of
    // each 20 ms cycle.
    let link = f.bus_stats.iter().find(|b| b.bus == "link458").unwrap();
    assert!(
        (link.mean_load - 28.0 * 11.0 / 115200.0 / 0.02).abs() < 1e-9,
        "{link:?}"
    );
}

#[test]
fn a_swing_angle_command_arrives_at_the_resolution_of_its_word() {
    let f = fly(&[], Some(90.0));
    let e = f.engines.iter().position(|n| n == "stage2_1").unwrap();
    let mut checked = 0;
    for r in f
        .bus
        .iter()
        .filter(|r| r.command_word == 0x1848 && r.time_s > 70.0)
    {
        let sent = r.data_words[0] as i16 as f64 * 1e-4;
        let g = f
            .gimbals
            .iter()
            .find(|g| (g.time_s - r.time_s).abs() < 1e-3)
            .map(|g| g.commanded_rad[e][0]);
        if let Some(cmd) = g {
            assert!((sent - cmd).abs() <= 0.5e-4 + 1e-12, "{sent} vs {cmd}");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn with_bus_a_lost_everything_goes_on_bus_b_and_the_flight_differs_by_the_latency_alone() {
    let nominal = fly(&[], None);
    let f = fly(&["bus-a:lost@0"], None);
    // Each message first fails on A (its words, the timeout and the gap), so every frame's
    // servo commands arrive 312 µs later (two IMU polls of 38 µs, the command's 198 µs and
    // its status inquiry's 38 µs): the wire's latency is flown, and it is all that changes.
    // Measured: 0.27 m and 0.024 m/s at the cut-off. The bound, 1 m and 0.1 m/s (a tenth of
    // [D]'s 10 m and half its 0.2 m/s between granularities), is what 0.3 ms more latency
    // may do; anything else would show as more.
    assert!(!same_trajectory(&nominal, &f));
    let (ca, cb) = (nominal.cutoff().unwrap(), f.cutoff().unwrap());
    assert!((ca.position_m - cb.position_m).norm() < 1.0);
    assert!((ca.velocity_m_s - cb.velocity_m_s).norm() < 0.1);
    let (a, b) = (&f.bus_stats[0], &f.bus_stats[1]);
    // The one controller is busy on either bus: its load is the two buses' together, and its
    // busiest frame at least as busy as either's.
    let c = f.bus_stats.iter().find(|s| s.bus == "controller").unwrap();
    assert!((c.mean_load - (a.mean_load + b.mean_load)).abs() < 1e-12);
    assert!(
        c.peak_load >= a.peak_load.max(b.peak_load) && c.peak_load <= a.peak_load + b.peak_load
    );
    assert_eq!(c.transfers, a.transfers + b.transfers);
    // From t = 0 every message fails on A and is retried, successfully, on B.
    assert_eq!(a.errors, b.transfers);
    assert_eq!(b.retries, b.transfers);
    assert_eq!(b.errors, 0);
    assert!(
        f.bus
            .iter()
            .filter(|r| r.bus == "A" && r.time_s >= 0.0)
            .all(|r| r.outcome == "bus-lost")
    );
}

#[test]
fn a_parity_error_is_retried_on_the_other_bus_and_the_word_as_it_arrived_is_recorded() {
    let nominal = fly(&[], Some(60.0));
    let f = fly(&["imu1:parity@30"], Some(60.0));
    // One bad transfer, retried on B with the same command word, and nothing lost.
    let bad: Vec<&BusRecord> = f.bus.iter().filter(|r| r.outcome != "ok").collect();
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert_eq!(bad[0].outcome, "parity-error");
    let retry = f.bus.iter().find(|r| r.bus == "B").unwrap();
    assert_eq!(retry.command_word, bad[0].command_word);
    assert_eq!(retry.outcome, "ok");
    // The RT sent the same six words both times; the ones recorded on A are the ones that
    // arrived: exactly one bit differs (what odd parity catches), in one word.
    assert_eq!(bad[0].data_words.len(), 6);
    let flipped: Vec<(usize, u16)> = bad[0]
        .data_words
        .iter()
        .zip(&retry.data_words)
        .map(|(a, b)| a ^ b)
        .enumerate()
        .filter(|(_, x)| *x != 0)
        .collect();
    assert_eq!(flipped.len(), 1, "{flipped:?}");
    assert_eq!(flipped[0].1.count_ones(), 1);
    // The retry delays that frame's servo commands by the failed try (38 µs): the stage-2
    // servos, at rest on a zero command before stage-2 ignition, do not feel it.
    let (a, b) = (nominal.samples.last().unwrap(), f.samples.last().unwrap());
    assert!((a.position_m - b.position_m).norm() < 1e-6);
    assert!((a.velocity_m_s - b.velocity_m_s).norm() < 1e-6);
}

/// The six Δv/Δθ counts of an IMU message as signed numbers.
fn counts(r: &BusRecord) -> Vec<f64> {
    r.data_words.iter().map(|&w| f64::from(w as i16)).collect()
}

#[test]
fn a_message_error_is_an_illegal_command_refused_on_both_buses() {
    // A status word with message error in answer to a command is the answer to an illegal
    // command: a compliant RT gives it on whichever bus the command comes. The IMU's poll at
    // 30 s is refused on A and on its retry on B (the status word alone, no data), the
    // computer navigates that cycle on the other IMU, and the counts the RT could not send
    // go out with its next poll: twice a cycle's increments.
    let f = fly(&["imu1:message-error@30"], None);
    let bad: Vec<&BusRecord> = f.bus.iter().filter(|r| r.outcome != "ok").collect();
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert_eq!((bad[0].bus.as_str(), bad[1].bus.as_str()), ("A", "B"));
    assert_eq!(bad[0].command_word, bad[1].command_word);
    for r in &bad {
        assert_eq!(r.outcome, "message-error");
        let s = StatusWord::decode(Word::command_status(r.status_word.unwrap())).unwrap();
        assert!(s.message_error && s.is_standard());
        assert!(r.data_words.is_empty());
    }
    let polls: Vec<&BusRecord> = f
        .bus
        .iter()
        .filter(|r| r.bus == "A" && r.command_word == bad[0].command_word)
        .collect();
    let i = polls
        .iter()
        .position(|r| r.outcome != "ok")
        .expect("the refused poll");
    let (before, after) = (counts(polls[i - 1]), counts(polls[i + 1]));
    // The velocity increments over 40 ms against 20 ms, as the thrust and the attitude
    // change in 60 ms (under 1 % in a quiet phase of the climb): twice, within 2 %.
    let norm = |c: &[f64]| c[..3].iter().map(|x| x * x).sum::<f64>().sqrt();
    let ratio = norm(&after) / norm(&before);
    assert!((ratio - 2.0).abs() < 0.04, "{ratio}: {before:?} {after:?}");
    // One refused cycle is not three: the IMU is not flagged, the flight goes on to its
    // cut-off.
    assert!(f.event("imu1_lost").is_none());
    assert!(f.event("stage2_cutoff").is_some());
    assert_eq!(f.outcome, Outcome::Completed);
}

#[test]
fn an_illegal_command_fault_is_refused_on_both_buses_until_the_terminal_is_flagged() {
    // From 40 s the IMU holds its command illegal for good: every poll refused with message
    // error on A and B, flagged lost after the third cycle (40.04 s) as a silent one would
    // be, and navigation carries on with the other IMU.
    let f = fly(&["imu1:illegal-command@40"], Some(41.0));
    let imu1 = 0x0C26;
    let refused: Vec<&BusRecord> = f
        .bus
        .iter()
        .filter(|r| r.command_word == imu1 && r.time_s >= 40.0)
        .collect();
    assert!(refused.len() >= 2 * 50, "{}", refused.len());
    assert!(refused.iter().all(|r| r.outcome == "message-error"));
    assert_eq!(
        refused.iter().filter(|r| r.bus == "B").count(),
        refused.len() / 2
    );
    let lost = f.event("imu1_lost").expect("flagged");
    assert!((lost.time_s - 40.04).abs() < 1e-9, "{}", lost.time_s);
    assert!(f.event("imu_failover").is_some());
    assert!(
        f.bus
            .iter()
            .filter(|r| r.command_word == imu1 && r.time_s < 40.0)
            .all(|r| r.outcome == "ok")
    );
}

#[test]
fn a_silent_imu_is_flagged_and_navigation_goes_on_with_the_other() {
    let nominal = fly(&[], None);
    let f = fly(&["imu1:no-response@40"], None);
    // No answer at 40.00, 40.02, 40.04 s: flagged after the third cycle.
    let lost = f.event("imu1_lost").expect("flagged");
    assert!((lost.time_s - 40.04).abs() < 1e-9, "{}", lost.time_s);
    assert!(f.event("imu_failover").is_some());
    assert_eq!(f.outcome, Outcome::Completed);
    // Navigation on the stage-2 IMU from then on: the cut-off is where the nominal one is
    // (the navigation error at cut-off stays at metres, as in the nominal flight).
    let (a, b) = (
        f.event("stage2_cutoff").unwrap().time_s,
        nominal.event("stage2_cutoff").unwrap().time_s,
    );
    assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    let c = f.cutoff().unwrap();
    let n = c.gnc.nav_error_m;
    assert!(n.iter().map(|x| x * x).sum::<f64>().sqrt() < 10.0, "{n:?}");
}

#[test]
fn a_flight_that_loses_what_it_cannot_do_without_stops_with_the_cause() {
    // The stage-2 IMU is the only one left after separation.
    let f = fly(&["imu2:no-response@70"], None);
    let e = f.event("navigation_lost").expect("stopped");
    assert!((e.time_s - 70.04).abs() < 1e-9);
    assert!(matches!(f.outcome, Outcome::Stopped(_)));
    assert!(f.samples.last().unwrap().time_s >= 70.04 - 1e-9);
    // The sequencer silent: the stage-1 cut-off command cannot reach the engines.
    let f = fly(&["sequencer:no-response@60"], None);
    let e = f.event("sequencer_no_response").expect("stopped");
    assert!((e.time_s - 62.73).abs() < 1e-3, "{}", e.time_s);
    assert!(matches!(&f.outcome, Outcome::Stopped(m) if m.contains("stage1_cutoff")));
}

#[test]
fn a_corrupted_458_frame_is_refused_by_its_parity_or_its_crc_and_only_that_frame_is_lost() {
    // Without parity on the line, the frame's CRC catches the flipped bit.
    let (_s, p) = common::paper_copy(&[("vehicle.toml", "parity = \"odd\"", "parity = \"none\"")]);
    let plain = Vehicle::load(&p).unwrap();
    let g = fly_vehicle(&plain, &["link458:corrupt@10"], Some(12.0));
    let bad: Vec<&BusRecord> = g.bus.iter().filter(|r| r.outcome != "ok").collect();
    assert_eq!(bad.len(), 1);
    assert_eq!(bad[0].outcome, "crc-error");
    // The paper's line has odd parity: the receiving UART's check flags the character first.
    let f = fly(&["link458:corrupt@10"], Some(30.0));
    let bad: Vec<&BusRecord> = f.bus.iter().filter(|r| r.outcome != "ok").collect();
    assert_eq!(bad.len(), 1);
    assert_eq!(bad[0].outcome, "parity-error");
    assert!((bad[0].time_s - 10.0).abs() < 1e-9);
    let bytes: Vec<u8> = bad[0].data_words.iter().map(|&w| w as u8).collect();
    assert!(Frame::decode(&bytes).is_err());
    assert_eq!(f.outcome, Outcome::Completed);
}

#[test]
fn bad_faults_are_refused_with_what_would_be_valid() {
    for (s, says) in [
        ("imu1", "TERMINAL:KIND@TIME_S"),
        ("imu1:melted@3", "no-response, parity"),
        ("imu1:parity@soon", "TERMINAL:KIND@TIME_S"),
    ] {
        let e = parse_fault(s).unwrap_err();
        assert!(e.contains(says), "{s}: {e}");
    }
    // Each name parses to the kind whose messages it names.
    for (i, name) in FaultKind::NAMES.iter().enumerate() {
        assert_eq!(
            FaultKind::parse(name).map(|k| k as usize),
            Some(i),
            "{name}"
        );
    }
    let v = Vehicle::paper().unwrap();
    for (s, says) in [
        ("imu9:parity@3", "known: bus-a, bus-b, imu1"),
        ("bus-a:parity@3", "`lost` is for bus-a/bus-b"),
        (
            "imu1:corrupt@3",
            "`corrupt`, `drop`, `insert`, `framing` and `dead` for the 458 link",
        ),
        (
            "bus-b:drop@3",
            "`corrupt`, `drop`, `insert`, `framing` and `dead` for the 458 link",
        ),
    ] {
        let opts = RunOptions {
            fidelity: Fidelity::RigidBody,
            faults: vec![parse_fault(s).unwrap()],
            ..RunOptions::default()
        };
        let e = simulate(&v, &opts).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("fault"), "{s}: {e}");
    }
}

#[test]
fn a_retry_on_bus_b_follows_its_failed_try_on_the_one_controllers_timeline() {
    // MIL-STD-1553B: one bus controller runs the traffic of both buses, one message at a
    // time; it retries a message on the other bus only once the first try has failed, i.e.
    // after the words it sent and its no-response time-out (the standard's minimum
    // no-response time-out, 14 µs mid-parity to mid-sync). A lost bus
    // costs the same: the controller sends and hears nothing back.
    let v = Vehicle::paper().unwrap();
    let timing = v.network.as_ref().unwrap().mil1553.as_ref().unwrap().timing;
    let failed_us = timing.word_us + timing.no_response_timeout_us + timing.intermessage_gap_us;
    for fault in ["imu1:no-response@10", "bus-a:lost@10"] {
        let f = fly(&[fault], Some(10.1));
        let frame: Vec<&BusRecord> = f
            .bus
            .iter()
            .filter(|r| r.bus != "link458" && r.time_s >= 10.0 && r.time_s < 10.02 - 1e-9)
            .collect();
        // IMU 1 on A (failed), IMU 1 again on B, then the frame's traffic goes on after it.
        let (a, b, next) = (frame[0], frame[1], frame[2]);
        assert_eq!(
            (a.bus.as_str(), b.bus.as_str()),
            ("A", "B"),
            "{fault}: {frame:?}"
        );
        assert_eq!(a.command_word, b.command_word);
        assert_eq!(a.time_s, 10.0);
        assert!(
            ((b.time_s - a.time_s) * 1e6 - failed_us).abs() < 1e-6,
            "{fault}: the retry {} µs after the try, not {failed_us}",
            (b.time_s - a.time_s) * 1e6
        );
        // The retry takes its whole time before the next message starts: 172 µs answered on B
        // (bus A lost), the same failed try's time again (the IMU silent on both buses).
        let after = if b.outcome == "ok" { 172.0 } else { failed_us };
        assert!(
            ((next.time_s - b.time_s) * 1e6 - after).abs() < 1e-6,
            "{fault}: {frame:?}"
        );
        // Every row is in time order, its time an exact decimal of the 0.1 µs clock.
        let csv = f.bus_csv().unwrap();
        let times: Vec<&str> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        for t in &times {
            let decimals = t.split_once('.').map_or(0, |(_, d)| d.len());
            assert!(decimals <= 7, "{fault}: {t}");
        }
        let parsed: Vec<f64> = times.iter().map(|t| t.parse().unwrap()).collect();
        assert!(parsed.windows(2).all(|w| w[0] <= w[1]), "{fault}");
    }
}

#[test]
fn a_failed_transfer_holds_only_the_words_that_crossed_and_takes_their_time() {
    // By MIL-STD-1553B an RT that receives a data word with a parity error suppresses its
    // status word (the controller times out); an RT answering a transmit command with its
    // message-error bit set sends the status word alone; an RT that does not answer sends
    // nothing. The controller's own words always crossed.
    let v = Vehicle::paper().unwrap();
    let timing = v.network.as_ref().unwrap().mil1553.as_ref().unwrap().timing;
    let word = timing.word_us;
    for (fault, outcome, status, data, wire_us) in [
        // The servo controller's commands: BC→RT, 8 data words, no answer.
        (
            "servo2:parity@10",
            "parity-error",
            false,
            8,
            9.0 * word + timing.no_response_timeout_us + timing.intermessage_gap_us,
        ),
        // The IMU's increments: RT→BC; its status word alone.
        (
            "imu1:message-error@10",
            "message-error",
            true,
            0,
            2.0 * word + timing.response_us + timing.intermessage_gap_us,
        ),
        // The IMU silent: only the command crossed.
        (
            "imu1:no-response@10",
            "no-response",
            false,
            0,
            word + timing.no_response_timeout_us + timing.intermessage_gap_us,
        ),
    ] {
        let f = fly(&[fault], Some(10.1));
        let i = f
            .bus
            .iter()
            .position(|r| r.outcome == outcome)
            .unwrap_or_else(|| panic!("{fault}: no {outcome}"));
        let bad = &f.bus[i];
        let mut rest = f.bus[i + 1..].iter().filter(|r| r.bus != "link458");
        let mut retry = rest.next().unwrap();
        let mut wire_us = wire_us;
        if !status && bad.command_word & 0x0400 == 0 {
            // Silence after a BC→RT message: before the retry the controller asks the RT
            // for its status word on the same bus (mode code 2: RT 3, transmit, subaddress
            // 0, code 2 = 0x1C02), and the RT that refused a word says so with its
            // message-error bit: command, response, status, gap = 52 µs.
            let inquiry = retry;
            assert_eq!((inquiry.bus.as_str(), inquiry.command_word), ("A", 0x1C02));
            assert!(((inquiry.time_s - bad.time_s) * 1e6 - wire_us).abs() < 1e-6);
            let s = StatusWord::decode(Word::command_status(inquiry.status_word.unwrap())).unwrap();
            assert!(s.message_error && s.rt == 3 && inquiry.data_words.is_empty());
            wire_us += 2.0 * word + timing.response_us + timing.intermessage_gap_us;
            retry = rest.next().unwrap();
        }
        assert_eq!(bad.status_word.is_some(), status, "{fault}: {bad:?}");
        assert_eq!(bad.data_words.len(), data, "{fault}: {bad:?}");
        if status {
            let s = StatusWord::decode(Word::command_status(bad.status_word.unwrap())).unwrap();
            assert!(s.message_error, "{fault}");
        }
        // The retry on B starts when the failed try's words and silences are over.
        assert_eq!(
            (retry.bus.as_str(), retry.command_word),
            ("B", bad.command_word)
        );
        assert!(
            ((retry.time_s - bad.time_s) * 1e6 - wire_us).abs() < 1e-6,
            "{fault}: {} µs, want {wire_us}",
            (retry.time_s - bad.time_s) * 1e6
        );
    }
}

/// A flight to 12 s with `fault`, and its 458 frames that did not arrive whole.
fn failed_frames(fault: &str) -> (Flight, Vec<BusRecord>) {
    let f = fly(&[fault], Some(12.0));
    let bad = f
        .bus
        .iter()
        .filter(|r| r.bus == "link458" && r.outcome != "ok")
        .cloned()
        .collect();
    (f, bad)
}

#[test]
fn the_458_line_read_as_a_stream_loses_one_frame_to_a_lost_byte_and_stops_with_the_boosters() {
    // The boosters' end resynchronises on the byte stream: a character lost mid-frame leaves
    // that frame not whole, the next frame's bytes show it, and reading resumes at their
    // sync: one frame lost, not the link.
    let f = fly(&["link458:drop@10"], Some(12.0));
    let link: Vec<&BusRecord> = f.bus.iter().filter(|r| r.bus == "link458").collect();
    let bad: Vec<&&BusRecord> = link.iter().filter(|r| r.outcome != "ok").collect();
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert_eq!((bad[0].time_s, bad[0].outcome), (10.0, "incomplete"));
    // 22 bytes a frame, one fewer on the wire for the one that lost its byte.
    assert_eq!(bad[0].data_words.len(), link[0].data_words.len() - 1);
    assert_eq!(f.bus_stats[2].errors, 1);
    // The boosters see the gap in the frames' sequence numbers at the next frame.
    let gaps: Vec<_> = f
        .events
        .iter()
        .filter(|e| e.name == "link458_sequence_gap")
        .collect();
    assert_eq!(gaps.len(), 1, "{gaps:?}");
    assert!((gaps[0].time_s - 10.02).abs() < 1e-9 && gaps[0].cause.contains("1 frame(s)"));
    assert!(
        !fly(&[], Some(12.0))
            .events
            .iter()
            .any(|e| e.name.ends_with("sequence_gap"))
    );
    // A spurious character: the frame fails its CRC, the reader skips its tail to the next
    // sync, and the next frame decodes.
    let (_, bad) = failed_frames("link458:insert@10");
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert_eq!((bad[0].time_s, bad[0].outcome), (10.0, "crc-error"));
    assert_eq!(bad[0].data_words.len(), link[0].data_words.len() + 1);
    // A character with a framing error: it was on the line (the frame keeps its 28 bytes),
    // the receiver discards it, and that frame alone is lost.
    let (f, bad) = failed_frames("link458:framing@10");
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert_eq!((bad[0].time_s, bad[0].outcome), (10.0, "framing-error"));
    assert_eq!(bad[0].data_words.len(), link[0].data_words.len());
    assert!(
        f.events
            .iter()
            .any(|e| e.name == "link458_sequence_gap" && (e.time_s - 10.02).abs() < 1e-9)
    );
    // A dead line: nothing arrives from then on, and the boosters hold their last angles.
    let g = fly(&["link458:dead@10"], Some(12.0));
    for r in g.bus.iter().filter(|r| r.bus == "link458") {
        let want = if r.time_s < 10.0 { "ok" } else { "line-dead" };
        assert_eq!(r.outcome, want, "{r:?}");
    }
    // Separated at 64.1 s, the boosters are no longer at the line's end: no frame after.
    let h = fly(&[], Some(70.0));
    let last = h.bus.iter().rev().find(|r| r.bus == "link458").unwrap();
    assert!(last.time_s <= 64.1, "{last:?}");
    assert!(h.bus.iter().any(|r| r.bus == "A" && r.time_s > 65.0));
}

/// The paper's vehicle file with each of its `[[buses.*.messages]]` blocks (a block runs to the
/// next table that is not one) replaced by `replace(block)`.
fn paper_with_messages(replace: impl Fn(&str) -> String) -> (common::Scratch, Vehicle) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/paper/vehicle.toml"
    ))
    .unwrap();
    let mut edits = Vec::new();
    let mut at = 0;
    while let Some(k) = text[at..].find("[[buses.") {
        let start = at + k;
        let end = text[start + 1..]
            .find("\n[")
            .map_or(text.len(), |e| start + 1 + e + 1);
        edits.push(text[start..end].to_string());
        at = end;
    }
    assert_eq!(edits.len(), 6, "the paper declares six messages");
    let edits: Vec<(String, String)> = edits.iter().map(|b| (b.clone(), replace(b))).collect();
    let refs: Vec<(&str, &str, &str)> = edits
        .iter()
        .map(|(f, r)| ("vehicle.toml", f.as_str(), r.as_str()))
        .collect();
    let (s, p) = common::paper_copy(&refs);
    let v = Vehicle::load(&p).unwrap_or_else(|e| panic!("{e}"));
    (s, v)
}

#[test]
fn the_paper_icd_flies_bit_identically_with_the_default_layout() {
    // The declared messages against none declared (the default layout, `[scaling]`'s defaults
    // being the paper's values), with a fault of each kind on the way.
    let (_s, plain) = paper_with_messages(|_| String::new());
    let declared = Vehicle::paper().unwrap();
    let faults = [
        "servo2:parity@10",
        "imu2:message-error@15",
        "link458:corrupt@11",
        "imu1:no-response@40",
    ];
    let a = fly_vehicle(&declared, &faults, Some(70.0));
    let b = fly_vehicle(&plain, &faults, Some(70.0));
    assert!(same_trajectory(&a, &b));
    assert_eq!(a.bus, b.bus);
    assert_eq!(a.gimbals, b.gimbals);
    assert!(a.bus.len() > 10_000);
}

#[test]
fn a_declared_icd_packs_its_fields_and_the_servos_feel_their_resolution() {
    // The stage-2 servo commands re-declared in degrees, 0.01° per count in 14 bits (13..0) of
    // each word: a 14-bit signed field spans ±81.91°.
    let (_s, v) = paper_with_messages(|block| {
        if !block.contains("\"servo2_commands\"") {
            return block.to_string();
        }
        block
            .lines()
            .map(|l| {
                if l.contains("lsb = 1.0e-4") {
                    l.replace("lsb = 1.0e-4", "bits = [13, 0], lsb = 0.01")
                        .replace("\"rad\"", "\"deg\"")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    });
    let f = fly_vehicle(&v, &[], Some(90.0));
    let e = f.engines.iter().position(|n| n == "stage2_1").unwrap();
    let mut checked = 0;
    for r in f.bus.iter().filter(|r| r.command_word == 0x1848) {
        // The two bits above each field are never set.
        assert!(r.data_words.iter().all(|w| w & 0xC000 == 0), "{r:?}");
        let raw = r.data_words[0];
        let counts = if raw & 0x2000 != 0 {
            i32::from(raw) - 0x4000
        } else {
            i32::from(raw)
        };
        let sent_deg = f64::from(counts) * 0.01;
        if let Some(g) = f
            .gimbals
            .iter()
            .find(|g| (g.time_s - r.time_s).abs() < 1e-3)
        {
            let cmd_deg = g.commanded_rad[e][0].to_degrees();
            assert!(
                (sent_deg - cmd_deg).abs() <= 0.005 + 1e-9,
                "{sent_deg} vs {cmd_deg}"
            );
            checked += 1;
        }
    }
    assert!(checked > 500, "{checked}");
    // The decoded view states each field in its declared unit, to its LSB's places.
    let csv = f.bus_decoded_csv(&v).unwrap();
    assert!(csv.starts_with("time_s,bus,message,field,value,unit\n"));
    let row = csv
        .lines()
        .find(|l| l.contains(",servo2_commands,stage2_1_dy,") && !l.contains(",0.00,"))
        .unwrap();
    let cells: Vec<&str> = row.split(',').collect();
    assert_eq!(cells[5], "deg");
    let decimals = cells[4].split('.').nth(1).unwrap();
    assert_eq!(decimals.len(), 2, "{row}");
}

#[test]
fn the_decoded_view_has_every_field_of_every_transfer_whose_words_crossed() {
    let v = Vehicle::paper().unwrap();
    let f = fly_vehicle(&v, &["imu1:no-response@30"], Some(31.0));
    let csv = f.bus_decoded_csv(&v).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // Fields per message: IMU 6, servo 8 each way, sequencer 2, the 458 frame 9.
    let expected: usize = f
        .bus
        .iter()
        .map(|r| match r.command_word {
            _ if r.bus == "link458" => 9,
            _ if r.data_words.is_empty() => 0,
            0x0C26 | 0x1426 => 6,
            0x1848 | 0x1C68 => 8,
            _ => 2,
        })
        .sum();
    assert_eq!(rows.len(), expected);
    // imu1's silent polls have no rows; its last decoded increments are from before 30 s.
    let last_imu1 = rows
        .iter()
        .filter(|r| r[2] == "imu1_increments")
        .map(|r| r[0].parse::<f64>().unwrap())
        .fold(f64::MIN, f64::max);
    assert!(last_imu1 < 30.0, "{last_imu1}");
    // Each servo command value is the word's count times 1e-4 rad, to four places.
    let cmd: Vec<&BusRecord> = f.bus.iter().filter(|r| r.command_word == 0x1848).collect();
    let first = rows
        .iter()
        .find(|r| r[2] == "servo2_commands" && r[0] == format!("{}", cmd[500].time_s))
        .unwrap();
    assert_eq!(first[3], "stage2_1_dy");
    assert_eq!(
        first[4],
        format!("{:.4}", f64::from(cmd[500].data_words[0] as i16) * 1e-4)
    );
}

#[test]
fn a_swing_angle_command_reaches_its_servo_when_its_last_word_has_crossed() {
    use rocketsim::bus::wire_time;
    use rocketsim::model::network::MessageRef;
    use rocketsim::na::Vector3;
    use rocketsim::network::Network;
    use rocketsim::parts::imu::{Imu, ImuErrors};
    let v = Vehicle::paper().unwrap();
    let decl = v.network.as_ref().unwrap();
    let stage2: Vec<usize> = (0..v.engines.len())
        .filter(|&e| v.engines[e].name.starts_with("stage2"))
        .collect();
    let boosters: Vec<usize> = (0..v.engines.len())
        .filter(|&e| v.engines[e].name.starts_with("booster"))
        .collect();
    // The words of each swing-angle message, every angle (0.01, -0.02) rad, the height 1 km.
    let words_of = |m: MessageRef| -> Vec<u16> {
        let msg = decl.message(m).unwrap();
        let values: Vec<f64> = msg
            .fields
            .iter()
            .map(|f| match f.name.as_str() {
                "height" => 1000.0,
                n if n.ends_with("_dy") => 0.01,
                _ => -0.02,
            })
            .collect();
        let mut words = Vec::new();
        msg.encode_field_values(&values, &mut words);
        words
    };
    let mil = decl.mil1553.as_ref().unwrap();
    let servo = mil
        .messages
        .iter()
        .position(|m| m.name == "servo2_commands")
        .unwrap();
    let servo_words = words_of(MessageRef::Mil1553(servo));
    let link_words = words_of(MessageRef::Link458);
    let sent = |m: MessageRef| -> Option<&[u16]> {
        match m {
            MessageRef::Mil1553(i) if i == servo => Some(servo_words.as_slice()),
            MessageRef::Link458 => Some(link_words.as_slice()),
            _ => None,
        }
    };
    let direct: Vec<(usize, [f64; 2])> = (0..v.engines.len())
        .filter(|e| !stage2.contains(e) && !boosters.contains(e))
        .map(|e| (e, [0.01, -0.02]))
        .collect();
    // By hand: two IMU polls of 172 µs, then the servo command's command word and 8 data
    // words, 9 × 20 µs: the servo controller has its data 524 µs into the frame. Retried
    // after a parity error (its try on A: 9 words, the 14 µs timeout, the 4 µs gap = 198 µs;
    // the status inquiry by mode code 2: 52 µs), 774 µs. The 458 frame of 28 characters of 11 bits (start, 8 data, odd parity, stop) at
    // 115 200 bit/s: 2673.6 µs.
    for (faults, servo_us) in [(vec![], 524.0), (vec!["servo2:parity@0"], 774.0)] {
        let faults: Vec<FaultDecl> = faults.iter().map(|f| parse_fault(f).unwrap()).collect();
        let mut n = Network::new(Some(decl), &faults, v.imus.len(), v.engines.len());
        let t = 10.0;
        n.begin_frame(t);
        for k in 0..v.imus.len() {
            let mut imu = Imu::new(&v.imus[k].name, ImuErrors::default(), 0);
            imu.sample(0.02, &Vector3::new(10.0, 0.0, 0.0), &Vector3::zeros());
            let _ = n.imu(t, k, &mut imu);
        }
        let measured = vec![[0.0; 2]; v.engines.len()];
        n.servo_commands(t, &sent, &direct, &measured, &|_| true);
        let got: Vec<_> = n.deliveries().collect();
        assert_eq!(got.len(), v.engines.len());
        for d in &got {
            let want = if stage2.contains(&d.engine) {
                wire_time(t, servo_us)
            } else if boosters.contains(&d.engine) {
                wire_time(t, 2673.6)
            } else {
                // An engine no bus carries (the core's, fixed) takes its command at once.
                t
            };
            assert_eq!(d.time_s, want, "engine {}", v.engines[d.engine].name);
            // The words' resolution, 1e-4 rad.
            assert!((d.angles_rad[0] - 0.01).abs() < 0.5e-4);
            assert!((d.angles_rad[1] + 0.02).abs() < 0.5e-4);
        }
    }
}

//! Resolution and validation of the avionics network: the buses, their terminals and
//! schedule, the fixed-point scaling of the quantities on them, and the declared faults.

use super::Ctx;
use crate::bus::mil1553::Timing;
use crate::bus::{FixedPoint, LinkFraming, Parity};
use crate::model::network::{
    FaultDecl, FaultKind, Link458Decl, Mil1553Decl, NetworkDecl, Role, Scaling, TerminalDecl,
    check_fault_parts,
};
use crate::model::schema::{BusKind, VehicleFile};
use crate::model::vehicle::ImuDecl;
use crate::parts::Engine;

fn fixed(cx: &mut Ctx, key: &str, given: Option<FixedPoint>, lsb: f64, signed: bool) -> FixedPoint {
    let q = given.unwrap_or(FixedPoint {
        lsb,
        signed,
        bits: 16,
    });
    if let Err(e) = q.validate() {
        cx.err(key, format!("{e}"));
    }
    q
}

/// The network (None without `[buses]`) and the faults.
pub(super) fn network(
    cx: &mut Ctx,
    f: &VehicleFile,
    engines: &[Engine],
    imus: &[ImuDecl],
    minor_frame_s: f64,
) -> (Option<NetworkDecl>, Vec<FaultDecl>) {
    let engine_names: Vec<String> = engines.iter().map(|e| e.name.clone()).collect();
    let imu_names: Vec<String> = imus.iter().map(|i| i.name.clone()).collect();
    let sc = f.scaling.clone().unwrap_or_default();
    let scaling = Scaling {
        delta_v: fixed(cx, "scaling.delta_v", sc.delta_v, 1e-4, true),
        delta_theta: fixed(cx, "scaling.delta_theta", sc.delta_theta, 1e-7, true),
        gimbal: fixed(cx, "scaling.gimbal", sc.gimbal, 1e-4, true),
        height: fixed(cx, "scaling.height", sc.height, 4.0, false),
    };
    let mut mil1553: Option<Mil1553Decl> = None;
    let mut link458: Option<Link458Decl> = None;
    // Which bus carries each engine's commands, for the duplicates check.
    let mut carried: Vec<Option<String>> = vec![None; engines.len()];
    let mut imu_on: Vec<bool> = vec![false; imus.len()];
    for (bus_name, b) in &f.buses {
        let key = format!("buses.{bus_name}");
        let mut carry = |cx: &mut Ctx, k: &str, e: usize, by: &str| {
            if let Some(other) = &carried[e] {
                cx.err(
                    k,
                    format!(
                        "engine `{}` is already carried by `{other}`: one bus drives an engine",
                        engine_names[e]
                    ),
                );
            }
            carried[e] = Some(by.to_string());
        };
        match b.kind {
            BusKind::MilStd1553b => {
                if mil1553.is_some() {
                    cx.err(
                        &key,
                        "a second MIL-STD-1553B bus: one (dual-redundant, A and B) is modelled",
                    );
                    continue;
                }
                for (k, v) in [
                    ("baud", b.baud.is_some()),
                    ("engines", !b.engines.is_empty()),
                ] {
                    if v {
                        cx.err(&format!("{key}.{k}"), "belongs to a `serial-458` bus");
                    }
                }
                let timing = Timing {
                    response_us: b.response_us.unwrap_or(8.0),
                    intermessage_gap_us: b.intermessage_gap_us.unwrap_or(4.0),
                    ..Timing::default()
                };
                if let Err(e) = timing.validate() {
                    cx.err(&key, e);
                }
                let minor_frames = b.minor_frames.unwrap_or(1);
                if minor_frames == 0 {
                    cx.err(&format!("{key}.minor_frames"), "must be at least 1");
                }
                let mut terminals = Vec::new();
                let mut addresses: Vec<(u8, String)> = Vec::new();
                let mut sequencers = 0;
                for (tn, t) in &b.terminals {
                    let tkey = format!("{key}.terminals.{tn}");
                    if t.rt > 30 {
                        cx.err(
                            &format!("{tkey}.rt"),
                            format!(
                                "RT address {} is out of range: valid is 0..=30 (31 is broadcast)",
                                t.rt
                            ),
                        );
                    }
                    if let Some((_, other)) = addresses.iter().find(|(a, _)| *a == t.rt) {
                        cx.err(
                            &format!("{tkey}.rt"),
                            format!("RT address {} is already `{other}`'s", t.rt),
                        );
                    }
                    addresses.push((t.rt, tn.clone()));
                    let forms =
                        t.imu.is_some() as u8 + (!t.engines.is_empty()) as u8 + t.sequencer as u8;
                    if forms != 1 {
                        cx.err(
                            &tkey,
                            "a terminal is exactly one of: `imu = NAME`, `engines = [...]` (a servo controller), `sequencer = true`",
                        );
                        continue;
                    }
                    let role = if let Some(imu) = &t.imu {
                        let Some(k) = cx.lookup(&format!("{tkey}.imu"), imu, "IMU", &imu_names)
                        else {
                            continue;
                        };
                        if imu_on[k] {
                            cx.err(
                                &format!("{tkey}.imu"),
                                format!("IMU `{imu}` already has a terminal"),
                            );
                        }
                        imu_on[k] = true;
                        Role::Imu(k)
                    } else if t.sequencer {
                        sequencers += 1;
                        if sequencers > 1 {
                            cx.err(&tkey, "a second sequencer terminal: there is one sequencer");
                        }
                        Role::Sequencer
                    } else {
                        let mut es = Vec::new();
                        for (i, e) in t.engines.iter().enumerate() {
                            let ek = format!("{tkey}.engines[{i}]");
                            if let Some(k) = cx.lookup(&ek, e, "engine", &engine_names) {
                                carry(cx, &ek, k, tn);
                                es.push(k);
                            }
                        }
                        if es.len() > 16 {
                            cx.err(
                                &format!("{tkey}.engines"),
                                "at most 16 engines per servo controller (two 16-bit words each in a 32-word message)",
                            );
                        }
                        Role::Servo(es)
                    };
                    let every = t.every.unwrap_or(1);
                    let offset = t.offset.unwrap_or(0);
                    if every == 0 || every > minor_frames.max(1) || minor_frames % every != 0 {
                        cx.err(
                            &format!("{tkey}.every"),
                            format!(
                                "must divide the major frame of {minor_frames} minor frames (got {every})"
                            ),
                        );
                    }
                    if offset >= every.max(1) {
                        cx.err(
                            &format!("{tkey}.offset"),
                            format!("must be below `every` = {every} (got {offset})"),
                        );
                    }
                    terminals.push(TerminalDecl {
                        name: tn.clone(),
                        rt: t.rt,
                        role,
                        every,
                        offset,
                    });
                }
                let messages = super::icd::mil1553_messages(
                    cx,
                    &key,
                    &b.messages,
                    &terminals,
                    &engine_names,
                    &scaling,
                    minor_frames.max(1),
                    minor_frame_s,
                );
                let m = Mil1553Decl {
                    name: bus_name.clone(),
                    timing,
                    minor_frames: minor_frames.max(1),
                    minor_frame_s,
                    terminals,
                    messages,
                };
                if let Err((slot, used)) = m.schedule_check() {
                    cx.err(
                        &format!("{key}.terminals.{slot}"),
                        format!(
                            "this terminal's slot ends {used:.0} µs into the minor frame, past its {:.0} µs (the computer cycle): poll less often (`every`) or move it (`offset`)",
                            minor_frame_s * 1e6
                        ),
                    );
                }
                mil1553 = Some(m);
            }
            BusKind::Serial458 => {
                if link458.is_some() {
                    cx.err(&key, "a second 458 link: one is modelled");
                    continue;
                }
                if !b.terminals.is_empty() {
                    cx.err(
                        &format!("{key}.terminals"),
                        "belong to a `mil-std-1553b` bus",
                    );
                }
                let framing = LinkFraming {
                    baud: b.baud.unwrap_or(f64::NAN),
                    data_bits: b.data_bits.unwrap_or(8),
                    parity: b.parity.unwrap_or(Parity::None),
                    stop_bits: b.stop_bits.unwrap_or(1),
                };
                if b.baud.is_none() {
                    cx.err(
                        &format!("{key}.baud"),
                        "a 458 link needs its bit rate, bit/s",
                    );
                } else if let Err(e) = framing.validate() {
                    cx.err(&key, e);
                }
                if framing.data_bits != 8 {
                    cx.err(
                        &format!("{key}.data_bits"),
                        "must be 8: a 458 frame carries arbitrary bytes",
                    );
                }
                let mut es = Vec::new();
                for (i, e) in b.engines.iter().enumerate() {
                    let ek = format!("{key}.engines[{i}]");
                    if let Some(k) = cx.lookup(&ek, e, "engine", &engine_names) {
                        carry(cx, &ek, k, bus_name);
                        es.push(k);
                    }
                }
                let carried_names: Vec<String> =
                    es.iter().map(|&e| engine_names[e].clone()).collect();
                let message =
                    super::icd::link458_message(cx, &key, &b.messages, &carried_names, &scaling);
                let payload = 2 * message.words;
                if payload > crate::bus::link458::MAX_PAYLOAD {
                    cx.err(
                        &format!("{key}.engines"),
                        "too many engines for one 458 frame",
                    );
                }
                if b.baud.is_some() && framing.validate().is_ok() {
                    let t = framing.transmit_time_s(payload + crate::bus::link458::FRAME_OVERHEAD);
                    if t > minor_frame_s {
                        cx.err(
                            &format!("{key}.baud"),
                            format!(
                                "a frame takes {:.2} ms at this rate, longer than the {:.2} ms computer cycle",
                                t * 1e3,
                                minor_frame_s * 1e3
                            ),
                        );
                    }
                }
                link458 = Some(Link458Decl {
                    name: bus_name.clone(),
                    framing,
                    source: b.source.unwrap_or(1),
                    destination: b.destination.unwrap_or(2),
                    engines: es,
                    message,
                });
            }
        }
    }
    let declared = mil1553.is_some() || link458.is_some();
    if declared {
        if mil1553.is_none() {
            cx.err("buses", "a 458 link needs the MIL-STD-1553B bus too (the computer's IMUs and sequencer are on it)");
        }
        for (e, eng) in engines.iter().enumerate() {
            if eng.servo.is_some() && carried[e].is_none() {
                cx.err(
                    "buses",
                    format!(
                        "engine `{}` has a servo but no bus carries its commands: name it in a servo terminal's `engines` or the 458 link's",
                        eng.name
                    ),
                );
            }
        }
        for (k, on) in imu_on.iter().enumerate() {
            if !on && mil1553.is_some() {
                cx.err(
                    "buses",
                    format!("IMU `{}` has no terminal on the 1553B bus", imus[k].name),
                );
            }
        }
    }
    let mut targets: Vec<String> = vec!["bus-a".into(), "bus-b".into()];
    if let Some(m) = &mil1553 {
        targets.extend(m.terminals.iter().map(|t| t.name.clone()));
    }
    if let Some(l) = &link458 {
        targets.push(l.name.clone());
    }
    let mut faults = Vec::new();
    for (i, fs) in f.faults.iter().enumerate() {
        let key = format!("faults[{i}]");
        let Some(kind) = FaultKind::parse(&fs.kind) else {
            cx.err(
                &format!("{key}.kind"),
                format!(
                    "unknown fault `{}`: one of {}",
                    fs.kind,
                    FaultKind::NAMES.join(", ")
                ),
            );
            continue;
        };
        if !fs.at_s.is_finite() {
            cx.err(&format!("{key}.at_s"), "must be a finite time, s");
        }
        let fault = FaultDecl {
            target: fs.target.clone(),
            kind,
            at_s: fs.at_s,
        };
        if let Err(e) = check_fault_parts(&fault, mil1553.as_ref(), link458.as_ref()) {
            cx.err(&format!("{key}.target"), e);
        }
        faults.push(fault);
    }
    let decl = declared.then_some(NetworkDecl { mil1553, link458 });
    (decl, faults)
}

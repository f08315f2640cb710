//! The paper's vehicle with its buses on: whole flights to the stage-2 cut-off and single
//! physics steps at each granularity, a MIL-STD-1553B and a 458 encode/decode round, one
//! environment evaluation (US76 + J2). Figures and the machine are in BENCHMARKS.md.

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rocketsim::bus::{CommandWord, Frame, StatusWord, Word};
use rocketsim::env::{Atmosphere, GravityModel};
use rocketsim::na::Vector3;
use rocketsim::{Fidelity, RunOptions, Simulation, Vehicle, simulate};

/// The cut-off is at 120.04 s; every granularity stops just after it (the multibody run
/// would otherwise fly its spent segments on to ~542 s).
const UNTIL_S: f64 = 120.1;

fn options(fidelity: Fidelity, dt_s: Option<f64>) -> RunOptions {
    RunOptions {
        fidelity,
        dt_s,
        until_s: Some(UNTIL_S),
        ..RunOptions::default()
    }
}

fn flights(c: &mut Criterion) {
    let v = Vehicle::paper().expect("the embedded vehicle loads");
    let mut g = c.benchmark_group("paper flight to stage-2 cut-off");
    g.sample_size(10);
    for (name, fidelity, dt) in [
        ("point-mass", Fidelity::PointMass, None),
        // The point mass needs no 10 ms step: at 0.1 s its Table 2 agrees to a centimetre.
        ("point-mass dt 0.1 s", Fidelity::PointMass, Some(0.1)),
        ("rigid-body", Fidelity::RigidBody, None),
        // The computer's 20 ms cycle is the longest step the rigid body can take.
        ("rigid-body dt 20 ms", Fidelity::RigidBody, Some(0.02)),
        ("multibody", Fidelity::Multibody, None),
    ] {
        let opts = options(fidelity, dt);
        g.bench_function(name, |b| b.iter(|| simulate(&v, &opts).expect("flies")));
    }
    g.finish();
}

/// One physics step in the middle of the flight (from 10 s on), at each granularity: the
/// steps of one run are timed in turn, a new run started when one ends.
fn steps(c: &mut Criterion) {
    let v = Vehicle::paper().expect("the embedded vehicle loads");
    let mut g = c.benchmark_group("one physics step");
    for fidelity in [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ] {
        let opts = options(fidelity, None);
        let fresh = || {
            let mut s = Simulation::new(&v, &opts).expect("starts");
            s.run_until(10.0);
            s
        };
        g.bench_function(fidelity.name(), |b| {
            let mut sim = fresh();
            b.iter_custom(|n| {
                let mut total = Duration::ZERO;
                for _ in 0..n {
                    if sim.is_finished() {
                        sim = fresh();
                    }
                    let t0 = Instant::now();
                    std::hint::black_box(sim.step());
                    total += t0.elapsed();
                }
                total
            })
        });
    }
    g.finish();
}

fn buses(c: &mut Criterion) {
    c.bench_function(
        "1553B command + status + 6 data words, encode and decode",
        |b| {
            b.iter(|| {
                let cmd = CommandWord::new_transmit(std::hint::black_box(1), 1, 6).expect("valid");
                let w = cmd.encode().expect("in range");
                let back =
                    CommandWord::decode(Word::from_manchester(w.manchester()).expect("clean"))
                        .expect("a command");
                let st = StatusWord::clear(back.rt).encode().expect("in range");
                let mut sum = u32::from(StatusWord::decode(st).expect("a status").rt);
                for k in 0..6u16 {
                    let d = Word::data(std::hint::black_box(k * 977));
                    let r = Word::from_manchester(d.manchester()).expect("clean");
                    sum += u32::from(r.bits);
                }
                sum
            })
        },
    );
    let frame = Frame {
        source: 1,
        destination: 2,
        id: 1,
        sequence: 7,
        payload: (0..18).collect(),
    };
    c.bench_function("458 frame of 18 payload bytes, encode and decode", |b| {
        b.iter(|| {
            let bytes = std::hint::black_box(&frame).encode().expect("fits");
            Frame::decode(&bytes).expect("clean").payload.len()
        })
    });
}

fn environment(c: &mut Criterion) {
    let j2 = GravityModel::wgs84_j2();
    let r = Vector3::new(1.2e5, 6.5e6, 3.0e4);
    let (pole, up) = (Vector3::new(0.1, 0.8, 0.59).normalize(), Vector3::y());
    c.bench_function("US76 + J2 at one point", |b| {
        b.iter(|| {
            let air = Atmosphere::Us76.at(std::hint::black_box(35_000.0));
            let g = j2.acceleration(std::hint::black_box(&r), &pole, &up);
            air.density_kg_m3 + g.x
        })
    });
}

criterion_group!(benches, flights, steps, buses, environment);
criterion_main!(benches);

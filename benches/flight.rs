//! Whole flights of the paper's vehicle at each granularity, one physics step's environment
//! (US76 + J2), in criterion. Figures and the machine are in BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use rocketsim::env::{Atmosphere, GravityModel};
use rocketsim::na::Vector3;
use rocketsim::{Fidelity, RunOptions, Vehicle, simulate};

fn flights(c: &mut Criterion) {
    let v = Vehicle::paper().expect("the embedded vehicle loads");
    let mut g = c.benchmark_group("paper flight to stage-2 cut-off");
    g.sample_size(10);
    for fidelity in [Fidelity::PointMass, Fidelity::RigidBody] {
        let opts = RunOptions {
            fidelity,
            ..RunOptions::default()
        };
        g.bench_function(fidelity.name(), |b| {
            b.iter(|| simulate(&v, &opts).expect("flies"))
        });
    }
    // The multibody run goes on until the spent segments land; bound it at the cut-off.
    let opts = RunOptions {
        fidelity: Fidelity::Multibody,
        until_s: Some(120.1),
        ..RunOptions::default()
    };
    g.bench_function("multibody", |b| {
        b.iter(|| simulate(&v, &opts).expect("flies"))
    });
    g.finish();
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

criterion_group!(benches, flights, environment);
criterion_main!(benches);

//! The paper's vehicle at point-mass granularity against the paper's Table 2 ("Std" column,
//! read from data/paper/paper_table2.csv) and its stage-1 cut-off at 62.73 s.

mod common;

use rocketsim::Vehicle;

struct Row {
    t: f64,
    values: [f64; 6],
}

fn paper_std() -> Vec<Row> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/paper/paper_table2.csv");
    let mut r = csv::Reader::from_path(path).expect("paper_table2.csv");
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.unwrap();
        if &rec[7] == "paper Std" {
            let v: Vec<f64> = (0..7).map(|i| rec[i].parse().unwrap()).collect();
            rows.push(Row {
                t: v[0],
                values: [v[1], v[2], v[3], v[4], v[5], v[6]],
            });
        }
    }
    rows
}

const NAMES: [&str; 6] = ["X", "Y", "Z", "Vx", "Vy", "Vz"];
/// X, Y, Vx, Vy: 0.05 %; Z 5 % and Vz 10 % (the published out-of-plane motion that an
/// in-plane flight does not have, shared/reference/README.md §5).
const TOLERANCE: [f64; 6] = [5e-4, 5e-4, 5e-2, 5e-4, 5e-4, 1e-1];

#[test]
fn the_point_mass_flight_reproduces_table_2() {
    let v = Vehicle::paper().unwrap();
    let rows = paper_std();
    assert_eq!(
        rows.iter().map(|r| r.t).collect::<Vec<_>>(),
        [30.0, 60.0, 90.0, 120.0]
    );
    let f = common::fly(&v, None, &[]);
    for row in &rows {
        let s = f.at(0, row.t).expect("sample at a characterized time");
        let got = [
            s.position_m.x,
            s.position_m.y,
            s.position_m.z,
            s.velocity_m_s.x,
            s.velocity_m_s.y,
            s.velocity_m_s.z,
        ];
        for k in 0..6 {
            let rel = (got[k] - row.values[k]) / row.values[k];
            println!(
                "t {:5.1} s {:>2}: {:14.3} vs {:14.3}  {:+.5} %",
                row.t,
                NAMES[k],
                got[k],
                row.values[k],
                100.0 * rel
            );
            assert!(
                rel.abs() < TOLERANCE[k],
                "{} at {} s: {} vs {} ({:+.4} %)",
                NAMES[k],
                row.t,
                got[k],
                row.values[k],
                100.0 * rel
            );
        }
    }
}

#[test]
fn stage_1_ends_by_exhausted_cutoff_at_62_73_s() {
    let f = common::fly(&Vehicle::paper().unwrap(), None, &[]);
    let e = f.event("stage1_cutoff").expect("stage-1 cut-off");
    assert!((e.time_s - 62.73).abs() < 0.01, "{}", e.time_s);
    assert!(e.cause.contains("sensor"), "{}", e.cause);
    // The sequence of Table 1, in order.
    let names: Vec<&str> = f.events.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "stage1_ignition",
            "liftoff",
            "stage1_cutoff",
            "stage1_separation",
            "stage2_ignition",
            "stage2_tvc_authority",
            "stage2_cutoff"
        ]
    );
}

#[test]
fn the_point_mass_spanning_its_record_interval_flies_as_it_does_tick_by_tick() {
    // `run` hands the point mass a record interval (0.1 s, ten ticks) at a time; `step` one
    // tick (10 ms). Off the pad its sub-steps are those its error control asks for either
    // way (a state inside one is read from its continuous extension); on the pad they end at
    // each span's end, where the state is put back on the pad, so the two lift off with
    // propellant that differs in its last digits, and a sub-step whose acceptance is marginal
    // may then go either way (and the events' crossings are located to 1e-9 s). The records,
    // the events and the states must agree to the error control's scale (1e-5 m and 1e-7 m/s
    // a sub-step, some hundreds of them): under 1 mm and 1e-5 m/s (measured 9.0e-5 m,
    // 9.5e-7 m/s).
    use rocketsim::{RunOptions, Simulation};
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        until_s: Some(121.0),
        ..RunOptions::default()
    };
    let spans = Simulation::new(&v, &opts).unwrap().run();
    let mut sim = Simulation::new(&v, &opts).unwrap();
    while sim.step() {}
    let ticks = sim.finish();
    assert_eq!(spans.samples.len(), ticks.samples.len());
    assert_eq!(spans.events.len(), ticks.events.len());
    for (a, b) in spans.events.iter().zip(&ticks.events) {
        assert_eq!(a.name, b.name);
        assert!(
            (a.time_s - b.time_s).abs() < 1e-6,
            "{} {} {}",
            a.name,
            a.time_s,
            b.time_s
        );
    }
    let (mut dr, mut dv) = (0.0f64, 0.0f64);
    for (a, b) in spans.samples.iter().zip(&ticks.samples) {
        // An event's instant is located to 1e-9 s, and its samples are taken there.
        assert!(a.body == b.body && (a.time_s - b.time_s).abs() < 1e-6);
        dr = dr.max((a.position_m - b.position_m).norm());
        dv = dv.max((a.velocity_m_s - b.velocity_m_s).norm());
    }
    println!("spans against ticks: |Δr| ≤ {dr:.3e} m, |Δv| ≤ {dv:.3e} m/s");
    assert!(dr < 1e-3 && dv < 1e-5, "|Δr| {dr} m, |Δv| {dv} m/s");

    // `run_until` between records stops on the last tick at or before its time.
    let mut sim = Simulation::new(&v, &opts).unwrap();
    sim.run_until(12.345);
    assert!((sim.time() - 12.34).abs() < 1e-9, "{}", sim.time());
    sim.run_until(12.345);
    assert!((sim.time() - 12.34).abs() < 1e-9, "{}", sim.time());
    // A time past the end, or infinite, runs to the end.
    sim.run_until(f64::INFINITY);
    assert!(sim.is_finished());
    assert_eq!(sim.flight().events.len(), spans.events.len());
}

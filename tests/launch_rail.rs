//! The launch rail (`[initial.rail]`): one constraint of the force layer, the same at every
//! granularity. Checked against the closed-form travel of a rocket burning along an inclined
//! rail, against the free flight of a vertical launch it must not disturb, and for its
//! declaration's errors.

mod common;

use rocketsim::{Fidelity, Vehicle};

const ALL: [Fidelity; 3] = [
    Fidelity::PointMass,
    Fidelity::RigidBody,
    Fidelity::Multibody,
];

/// The tests' free-space rocket (a 1 t body with a 9 t tank and a 200 kN, 300 s engine) on a
/// flat, airless Earth with constant gravity, standing at a launch site on the rail `rail`
/// declares (azimuth 30°), for 3 s at 0.01 s.
fn rail_rocket(rail: &str) -> String {
    let mut text = common::free_space_rocket(None, "");
    for (from, to) in [
        ("gravity = \"none\"", "gravity = \"constant\""),
        ("kind = \"free\"", "kind = \"launch-site\""),
        (
            "attitude_ned_deg = [0.0, 90.0, 0.0]",
            &format!("azimuth_deg = 30.0\n{rail}"),
        ),
        ("dt_s = 0.1", "dt_s = 0.01"),
        ("end_s = 200.0", "end_s = 3.0"),
        ("record_interval_s = 0.1", "record_interval_s = 0.01"),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    text
}

/// Travel and speed along the rail at `t` of the rocket above, closed form: the rail takes
/// every force across it, so along it m(t) ṡ̇ = T − m g sin e with m = m0 − ṁ t, i.e.
/// ṡ = c ln(m0/m) − g sin(e) t and s = c (t + (m/ṁ) ln(m/m0)) − ½ g sin(e) t², c = T/ṁ.
fn along_rail(t: f64, elevation_deg: f64) -> (f64, f64) {
    let (thrust, m0) = (200_000.0, 10_000.0);
    let c = 300.0 * common::G0;
    let mdot = thrust / c;
    let m = m0 - mdot * t;
    let g = common::G0 * elevation_deg.to_radians().sin();
    (
        c * (t + m / mdot * (m / m0).ln()) - 0.5 * g * t * t,
        c * (m0 / m).ln() - g * t,
    )
}

/// The time the closed-form travel reaches `length`, by bisection.
fn exit_time(length: f64, elevation_deg: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 3.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if along_rail(mid, elevation_deg).0 < length {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn on_an_inclined_rail_every_granularity_slides_as_the_closed_form_and_leaves_at_its_end() {
    // 10 m at 80°, heading 75° (45° to the right of the launch azimuth).
    let v = common::load(&rail_rocket(
        "[initial.rail]\nlength_m = 10.0\nelevation_deg = 80.0\nheading_deg = 75.0",
    ));
    let t_exit = exit_time(10.0, 80.0);
    let (_, speed_exit) = along_rail(t_exit, 80.0);
    // The rail direction in north-east-up.
    let (e, h) = (80f64.to_radians(), 75f64.to_radians());
    let rail_neu = [e.cos() * h.cos(), e.cos() * h.sin(), e.sin()];
    for fidelity in ALL {
        let f = common::fly_as(&v, fidelity, None, &[]);
        let exit = f
            .event("rail_exit")
            .unwrap_or_else(|| panic!("{fidelity:?}: no rail_exit event"));
        // The exit is located inside its step to the event engine's precision; the travel is
        // integrated by the granularity's own scheme with the along-rail force exact (measured:
        // 4e-9 s early at point mass and rigid body, RK4; 1.1e-7 s early at multibody,
        // rapier's corrected symplectic Euler); at 10 m/s² of acceleration that is 1e-5 m/s
        // in speed and 1e-7 m in travel, well inside the bounds below.
        let tol = 1e-6;
        assert!(
            (exit.time_s - t_exit).abs() < tol,
            "{fidelity:?}: exit at {} s, closed form {t_exit} s",
            exit.time_s
        );
        let s = f.summary();
        let r = s.rail_exit_speed_m_s.expect("a rail exit speed");
        assert_eq!(r.time_s, exit.time_s);
        assert!(
            (r.value - speed_exit).abs() < 1e-4,
            "{fidelity:?}: {} m/s off the rail, closed form {speed_exit} m/s",
            r.value
        );
        for row in f.body_samples(0).filter(|r| r.time_s < exit.time_s) {
            // On the rail: the closed-form travel, along the rail, with the rail's attitude.
            let (travel, speed) = along_rail(row.time_s.max(0.0), 80.0);
            let p = row.position_m;
            assert!(
                (p.norm() - travel).abs() < 1e-5,
                "{fidelity:?} t {}: {} m along the rail, closed form {travel} m",
                row.time_s,
                p.norm()
            );
            let vel = row.velocity_ned_m_s;
            let along = vel.x * rail_neu[0] + vel.y * rail_neu[1] - vel.z * rail_neu[2];
            assert!(
                (vel.norm() - along).abs() < 1e-9 && (along - speed).abs() < 1e-4,
                "{fidelity:?} t {}: velocity {vel:?}, {speed} m/s along the rail",
                row.time_s
            );
            // Pitch 80° from the horizon and heading 75° in north-east-down (roll of a rail
            // attitude is zero in L, which is not zero about the NED axes off the azimuth).
            let [yaw, pitch, _] = row.attitude_ned_rad;
            assert!(
                (pitch - e).abs() < 1e-9 && (yaw - h).abs() < 1e-9,
                "{fidelity:?} t {}: attitude {:?}",
                row.time_s,
                row.attitude_ned_rad
            );
        }
    }
}

#[test]
fn a_rocket_too_weak_to_climb_its_rail_rests_on_the_stop() {
    // 20 kN of thrust for a 10 t rocket on a 60° rail (85 kN of weight along it): over the 3 s
    // run it sits on the rail's stop, and never slides below it.
    let text = rail_rocket("[initial.rail]\nlength_m = 5.0\nelevation_deg = 60.0")
        .replace("thrust_vac_n = 200000.0", "thrust_vac_n = 20000.0");
    let v = common::load(&text);
    for fidelity in ALL {
        let f = common::fly_as(&v, fidelity, None, &[]);
        assert!(f.event("rail_exit").is_none(), "{fidelity:?}");
        assert!(f.event("impact").is_none(), "{fidelity:?}");
        for row in f.body_samples(0) {
            assert!(
                row.position_m.norm() < 1e-9 && row.velocity_m_s.norm() < 1e-9,
                "{fidelity:?} t {}: {:?}",
                row.time_s,
                row.position_m
            );
        }
    }
}

#[test]
fn a_vertical_rail_does_not_change_the_paper_vehicles_climb() {
    // The paper vehicle stands and climbs vertically for its first seconds under its flight
    // computer: a vertical rail only takes away the lateral motion its control lets through
    // (millimetres), so it leaves the rail 20 m up when the free flight is 20 m up.
    let (_dir, path) = common::paper_copy(&[(
        "vehicle.toml",
        "[simulation]",
        "[initial.rail]\nlength_m = 20.0\n\n[simulation]",
    )]);
    let railed = Vehicle::load(&path).unwrap();
    let free = Vehicle::paper().unwrap();
    for fidelity in ALL {
        let f = common::fly_as(&railed, fidelity, None, &[]);
        let exit = f.event("rail_exit").expect("rail_exit");
        // The free flight recorded at that instant (its records between are interpolated).
        let g = common::fly_as(&free, fidelity, None, &[exit.time_s]);
        let on = f.at(0, exit.time_s).unwrap();
        let off = g.at(0, exit.time_s).unwrap();
        println!(
            "{fidelity:?}: off the rail at {:.6} s, {:.4} m up at {:.4} m/s; free flight {:.4} m, {:.4} m/s",
            exit.time_s,
            on.alt_m - free.initial.site.alt_m,
            on.velocity_ned_m_s.norm(),
            off.alt_m - free.initial.site.alt_m,
            off.velocity_ned_m_s.norm()
        );
        assert!((on.alt_m - off.alt_m).abs() < 0.01, "{fidelity:?}");
        assert!(
            (on.velocity_ned_m_s.norm() - off.velocity_ned_m_s.norm()).abs() < 0.01,
            "{fidelity:?}"
        );
        // Vertical on the rail: no ground range, the flight-path angle 90°.
        for row in f
            .body_samples(0)
            .filter(|r| r.time_s > 0.5 && r.time_s < exit.time_s)
        {
            assert!(row.ground_range_m < 1e-6, "{fidelity:?} t {}", row.time_s);
            assert!(
                (row.flight_path_angle_rad().to_degrees() - 90.0).abs() < 1e-6,
                "{fidelity:?} t {}",
                row.time_s
            );
        }
        // Leaving is an event like any other: a row before and a row after it.
        assert_eq!(
            f.body_samples(0)
                .filter(|r| r.time_s == exit.time_s)
                .count(),
            2,
            "{fidelity:?}"
        );
        // And the flight goes on to the paper's cut-off.
        assert!(f.cutoff().is_some(), "{fidelity:?}");
    }
}

#[test]
fn a_bad_rail_is_refused_with_its_key() {
    for (rail, key, says) in [
        (
            "[initial.rail]\nlength_m = -1.0",
            "initial.rail.length_m",
            "positive length",
        ),
        (
            "[initial.rail]\nlength_m = 5.0\nelevation_deg = 95.0",
            "initial.rail.elevation_deg",
            "0 < elevation ≤ 90",
        ),
        (
            "[initial.rail]\nlength_m = 5.0\nelevation_deg = 0.0",
            "initial.rail.elevation_deg",
            "0 < elevation ≤ 90",
        ),
        (
            "[initial.rail]\nlength_m = 5.0\nlug_m = 1.0",
            "lug_m",
            "unknown field",
        ),
    ] {
        let s = common::Scratch::new();
        let p = s.write("vehicle.toml", &rail_rocket(rail));
        let e = Vehicle::load(&p).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(says), "{rail}: {e}");
        assert!(e.contains("vehicle.toml:"), "{e}");
    }
    // A free state has no rail.
    let text = common::free_space_rocket(None, "").replace(
        "attitude_ned_deg = [0.0, 90.0, 0.0]",
        "attitude_ned_deg = [0.0, 90.0, 0.0]\n[initial.rail]\nlength_m = 5.0",
    );
    let s = common::Scratch::new();
    let e = Vehicle::load(s.write("vehicle.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("initial.rail") && e.contains("launch-site"),
        "{e}"
    );
    // Its event's name is reserved.
    let text = rail_rocket("").replace("name = \"ignition\"", "name = \"rail_exit\"");
    let e = Vehicle::load(s.write("vehicle.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(e.contains("leaves its launch rail"), "{e}");
}

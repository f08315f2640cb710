//! Separation devices of the multibody granularity on a two-body craft in free space:
//! separation rockets and a guide rail, against their analytic answers.

mod common;

use common::{Scratch, fly_as};
use rocketsim::{Fidelity, Vehicle};

/// A 1000 kg bus carrying a 100 kg probe 2 m ahead, joined by `device` (extra joint keys
/// and the probe's engine, if any, in `joint_extra` / `probe_extra`), separated at 1 s.
fn craft(joint_extra: &str, probe_extra: &str, sequence_extra: &str) -> String {
    format!(
        r#"
[vehicle]
name = "craft"
payload_segment = "bus"
[environment]
earth = "flat"
rotation = false
gravity = "none"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
# Well above the (flat) ground, where a spent body would count as landed.
altitude_m = 10000.0
attitude_ned_deg = [0.0, 0.0, 0.0]
[simulation]
dt_s = 0.01
end_s = 5.0
record_interval_s = 0.01
[segments.bus]
dry_mass_kg = 1000.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 200.0, yy = 400.0, zz = 400.0 }}
[segments.probe]
parent = "bus"
origin_m = [2.0, 0.0, 0.0]
dry_mass_kg = 100.0
dry_cg_m = [0.5, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 5.0, yy = 10.0, zz = 10.0 }}
{probe_extra}
[joints.link]
between = ["bus", "probe"]
{joint_extra}
[[sequence]]
name = "separation"
at_s = 1.0
separate = ["link"]
{sequence_extra}
"#
    )
}

fn load_with(text: &str, files: &[(&str, &str)]) -> (Scratch, Vehicle) {
    let s = Scratch::new();
    for (n, t) in files {
        s.write(n, t);
    }
    let p = s.write("vehicle.toml", text);
    let v = Vehicle::load(&p).unwrap_or_else(|e| panic!("{e}"));
    (s, v)
}

#[test]
fn separation_rockets_push_the_bodies_apart_as_their_impulse_predicts() {
    let joint = r#"device = "separation-rockets"
[[joints.link.rockets]]
at_m = [0.0, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
thrust_table = "sep.csv""#;
    let sep = "burn_time_s,thrust_N\n0,1000\n0.5,1000\n";
    let (_s, v) = load_with(&craft(joint, "", ""), &[("sep.csv", sep)]);
    let f = fly_as(&v, Fidelity::Multibody, None, &[]);
    let (mb, mp) = (1000.0, 100.0);
    // The motors push the probe against their own exhaust, not against the bus: the relative
    // acceleration is F/m_probe for 0.5 s, then the two coast apart.
    let a_rel = 1000.0 / mp;
    let rel = |t: f64| {
        let tau = (t - 1.0).clamp(0.0, 0.5);
        0.5 * a_rel * tau * tau + a_rel * 0.5 * (t - 1.5).max(0.0)
    };
    let probe = f.bodies.iter().position(|b| b == "probe").unwrap();
    let d0 = {
        let (a, b) = (f.at(0, 1.0).unwrap(), f.at(probe, 1.0).unwrap());
        b.position_m.x - a.position_m.x
    };
    for t in [1.2, 1.5, 3.0, 5.0] {
        let (a, b) = (f.at(0, t).unwrap(), f.at(probe, t).unwrap());
        let opened = b.position_m.x - a.position_m.x - d0;
        println!(
            "t {t}: clearance opened {opened:.5} m (impulse predicts {:.5} m)",
            rel(t)
        );
        assert!(
            (opened - rel(t)).abs() < 1e-3 * rel(t).max(1.0),
            "{opened} vs {}",
            rel(t)
        );
        // Straight along the axis: nothing sideways (L's z is the body's y here; y is up).
        assert!((b.position_m.z - a.position_m.z).abs() < 1e-9 && a.velocity_m_s.z.abs() < 1e-9);
    }
    // The rockets' impulse is the only change of the total momentum (500 N·s along x).
    let (a, b) = (f.at(0, 5.0).unwrap(), f.at(probe, 5.0).unwrap());
    let p = a.velocity_m_s * mb + b.velocity_m_s * mp;
    assert!((p.x - 500.0).abs() < 1e-6 * 500.0, "{p:?}");
}

#[test]
fn a_guide_rail_holds_the_probe_for_exactly_its_length() {
    // The probe's own motor pushes it forward and 10° sideways; on the rail the side force
    // goes into the bus, off the rail the probe drifts sideways.
    let joint = "device = \"guide-rail\"\nrail_axis = [1.0, 0.0, 0.0]\nrail_length_m = 0.5";
    let probe = r#"
[tanks.gas]
segment = "probe"
propellant_kg = 0.001
density_kg_m3 = 1000.0
radius_m = 0.1
height_m = 0.1
bottom_m = [0.0, 0.0, 0.0]
[engine_types.pusher]
thrust_vac_n = 1000.0
isp_vac_s = 1.0e9
[engines.pusher]
type = "pusher"
segment = "probe"
tank = "gas"
gimbal_point_m = [0.5, 0.0, 0.0]
misalignment_deg = [10.0, 0.0]"#;
    let seq = "ignite = [\"pusher\"]";
    let (_s, v) = load_with(&craft(joint, probe, seq), &[]);
    let f = fly_as(&v, Fidelity::Multibody, None, &[]);
    let mp = 100.0 + 0.001;
    // Along the rail only the probe moves (the rail takes no axial force).
    let a_axial = 1000.0 * 10f64.to_radians().cos() / mp;
    let t_off = 1.0 + (2.0 * 0.5 / a_axial).sqrt();
    let got = f
        .diagnostics
        .iter()
        .find(|(n, _)| n == "link_off_rail_s")
        .expect("left the rail")
        .1;
    println!("off the rail at {got:.4} s (analytic {t_off:.4} s)");
    assert!((got - t_off).abs() <= 0.0101, "{got} vs {t_off}");
    let probe_i = f.bodies.iter().position(|b| b == "probe").unwrap();
    // Sideways from the rail: the probe's offset from the bus's reference point in the bus's
    // own axes, off the rail axis (x). The side force also turns the pair, so L axes would not
    // do.
    let lateral = |t: f64| {
        let (a, b) = (f.at(0, t).unwrap(), f.at(probe_i, t).unwrap());
        let [w, x, y, z] = a.quaternion_l_to_b;
        let q = rocketsim::na::UnitQuaternion::new_normalize(rocketsim::na::Quaternion::new(
            w, x, y, z,
        ));
        let d = q.inverse() * (b.position_m - a.position_m);
        d.y.hypot(d.z)
    };
    let y0 = lateral(1.0);
    // On the rail: no sideways motion relative to the bus.
    for t in [1.1, 1.2, 1.3] {
        assert!((lateral(t) - y0).abs() < 1e-3, "t {t}: {}", lateral(t) - y0);
    }
    // Off it, the side force moves the probe off the rail line (the pair also turns, so the
    // offset in the bus's axes is not a simple parabola: only its size is checked).
    let drift = (lateral(2.0) - y0).abs();
    println!("sideways off the rail line 0.68 s after leaving it: {drift:.4} m");
    assert!(drift > 0.05, "{drift}");
}

#[test]
fn explosive_bolts_let_go_without_a_momentum_kick() {
    // A spinning, moving craft in free space: no external force, so the total momentum of
    // its bodies must not change through the separation and after it.
    use rocketsim::dynamics::{Dynamics, Multibody};
    use rocketsim::forces::Config;
    let text = craft("device = \"explosive-bolts\"", "", "").replace(
        "attitude_ned_deg = [0.0, 0.0, 0.0]",
        "attitude_ned_deg = [0.0, 0.0, 0.0]\nvelocity_ned_m_s = [100.0, 20.0, 0.0]\nbody_rates_rad_s = [0.3, 0.1, 0.2]",
    );
    let (_s, v) = load_with(&text, &[]);
    let mut cfg = Config::initial(&v);
    let mut mb = Multibody::new(&v, &cfg, 0.0);
    let dt = 0.01;
    let mut t = 0.0;
    let p0 = mb.momentum();
    for _ in 0..100 {
        mb.step(&v, &cfg, t, dt).unwrap();
        t += dt;
    }
    let before = mb.momentum();
    cfg.joint_active[0] = false;
    cfg.rebuild_bodies(&v);
    mb.restructure(&v, &cfg, t);
    let after = mb.momentum();
    for _ in 0..100 {
        mb.step(&v, &cfg, t, dt).unwrap();
        t += dt;
    }
    let later = mb.momentum();
    let scale = p0.norm();
    println!("momentum {p0:?} → before {before:?}, after {after:?}, 1 s later {later:?}");
    assert_eq!(cfg.bodies.len(), 2);
    for p in [before, after, later] {
        assert!((p - p0).norm() < 1e-9 * scale, "{p:?} vs {p0:?}");
    }
}

#[test]
fn a_re_contact_inside_the_clearance_window_is_an_event() {
    // Rockets push the probe 1.25 m ahead in 0.5 s and away at 5 m/s; from 2 s the bus's own
    // motor (5 kN, 5 m/s²) catches it up: the interfaces close back to the 1 m envelope at
    // t = 2 + (5 + √(25 + 4·2.5·2.75)) / 5 ≈ 4.449 s.
    let joint = r#"device = "separation-rockets"
clearance_m = 1.0
clearance_window_s = 4.0
[[joints.link.rockets]]
at_m = [0.0, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
thrust_table = "sep.csv""#;
    let bus_motor = r#"
[tanks.fuel]
segment = "bus"
propellant_kg = 0.001
density_kg_m3 = 1000.0
radius_m = 0.1
height_m = 0.1
bottom_m = [-1.0, 0.0, 0.0]
[engine_types.kicker]
thrust_vac_n = 5000.0
isp_vac_s = 1.0e9
[engines.kicker]
type = "kicker"
segment = "bus"
tank = "fuel"
gimbal_point_m = [-1.0, 0.0, 0.0]"#;
    let seq = "\n[[sequence]]\nname = \"chase\"\nat_s = 2.0\nignite = [\"kicker\"]";
    let sep = "burn_time_s,thrust_N\n0,1000\n0.5,1000\n";
    let (_s, v) = load_with(&craft(joint, bus_motor, seq), &[("sep.csv", sep)]);
    let f = fly_as(&v, Fidelity::Multibody, None, &[]);
    let e = f.event("link_recontact").expect("a re-contact event");
    let want = 2.0 + (5.0 + (25.0f64 + 4.0 * 2.5 * 2.75).sqrt()) / 5.0;
    println!(
        "re-contact at {:.3} s (analytic {want:.3} s): {}",
        e.time_s, e.cause
    );
    assert!(
        e.time_s >= want - 1e-9 && e.time_s - want <= 0.011,
        "{} vs {want}",
        e.time_s
    );
    // Without the chase the probe stays clear: no event, and the smallest clearance after
    // opening is the envelope's first crossing, never below it.
    let calm = craft(joint, bus_motor, "");
    let (_s2, v2) = load_with(&calm, &[("sep.csv", sep)]);
    let f2 = fly_as(&v2, Fidelity::Multibody, None, &[]);
    assert!(f2.event("link_recontact").is_none());
    let min = f2
        .diagnostics
        .iter()
        .find(|(n, _)| n == "link_min_clearance_m")
        .unwrap()
        .1;
    assert!(min >= 1.0, "{min}");
}

#[test]
fn the_joint_carries_the_force_and_bending_moment_rigid_body_mechanics_predict() {
    // A 10 kN engine at the bus's centre of mass, canted 10°, pushes the joined pair: the
    // probe is carried only by the joint, so the joint's shear and bending moment are what
    // the probe needs to follow the stack's linear and angular acceleration.
    let bus_motor = r#"
[tanks.gas]
segment = "bus"
propellant_kg = 0.001
density_kg_m3 = 1000.0
radius_m = 0.1
height_m = 0.1
bottom_m = [-0.05, 0.0, 0.0]
[engine_types.side]
thrust_vac_n = 10000.0
isp_vac_s = 1.0e9
[engines.side]
type = "side"
segment = "bus"
tank = "gas"
gimbal_point_m = [0.0, 0.0, 0.0]
misalignment_deg = [10.0, 0.0]"#;
    let seq = "\n[[sequence]]\nname = \"burn\"\nat_s = 0.0\nignite = [\"side\"]";
    let (_s, v) = load_with(&craft("", bus_motor, seq), &[]);
    let f = fly_as(&v, Fidelity::Multibody, None, &[]);
    // The pair: bus 1000 kg at x = 0, probe 100 kg at x = 2.5 m.
    let (mb, mp, xp, xj) = (1000.0, 100.0, 2.5, 2.0);
    let (ib, ip) = (400.0, 10.0);
    let m = mb + mp;
    let xs = mp * xp / m;
    let inertia = ib + mb * xs * xs + ip + mp * (xp - xs) * (xp - xs);
    let (fa, fl) = (
        10000.0 * 10f64.to_radians().cos(),
        10000.0 * 10f64.to_radians().sin(),
    );
    let alpha = xs * fl / inertia;
    // Lateral acceleration of the probe's centre of mass (the angular term opposes the
    // translation: the push is behind the stack's centre of mass).
    let a_lat = fl / m - alpha * (xp - xs);
    let want_axial = mp * fa / m;
    let want_shear = mp * a_lat;
    let want_bending = ip * alpha - (xp - xj) * mp * a_lat;
    let joint = f.joints.iter().position(|j| j == "link").unwrap();
    for (t, loads) in f.loads.iter().filter(|(t, _)| *t > 0.02 && *t < 0.2) {
        let [axial, shear, bending] = loads[joint].expect("the joint holds");
        println!(
            "t {t:.2}: axial {axial:.2} N ({want_axial:.2}), shear {shear:.3} N ({:.3}), bending {bending:.3} N·m ({:.3})",
            want_shear.abs(),
            want_bending.abs()
        );
        // 1 %: the pair turns by up to 0.008 rad over the window, which tilts the push
        // against the probe by as much.
        assert!((axial.abs() - want_axial).abs() < 1e-2 * want_axial);
        assert!((shear - want_shear.abs()).abs() < 1e-2 * want_shear.abs());
        assert!((bending - want_bending.abs()).abs() < 1e-2 * want_bending.abs());
    }
}

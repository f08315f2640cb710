//! The rigid-body granularity against exact answers: torque-free rotation (conservation and
//! the intermediate-axis flip), constant-torque spin-up, and a pure-thrust burn that must match
//! the point-mass model.

mod common;

use common::{G0, fly_as, free_space_rocket, load};
use rocketsim::Fidelity;
use rocketsim::na::{Matrix3, UnitQuaternion, Vector3};

const INERTIA: [f64; 3] = [100.0, 200.0, 300.0];

/// A body alone in free space (no gravity, no air) spinning at `w` rad/s.
fn spinning_brick(w: [f64; 3], end_s: f64) -> String {
    format!(
        r#"
[vehicle]
name = "brick"
[environment]
earth = "flat"
rotation = false
gravity = "none"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [10.0, 20.0, 30.0]
body_rates_rad_s = [{}, {}, {}]
[simulation]
dt_s = 0.01
end_s = {end_s}
record_interval_s = 0.01
[segments.brick]
dry_mass_kg = 50.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = {}, yy = {}, zz = {} }}
"#,
        w[0], w[1], w[2], INERTIA[0], INERTIA[1], INERTIA[2]
    )
}

fn quat(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(rocketsim::na::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The largest relative drift over the recorded samples of a torque-free body's angular
/// momentum in L (|ΔH|/H) and of its rotational energy (|ΔT|/T), inertia `i` (body axes).
fn conservation_drift(f: &rocketsim::Flight, i: &Matrix3<f64>) -> (f64, f64) {
    let h = |k: usize| {
        let s = &f.samples[k];
        quat(s.quaternion_l_to_b) * (i * s.body_rates_rad_s)
    };
    let e = |k: usize| {
        let w = f.samples[k].body_rates_rad_s;
        0.5 * w.dot(&(i * w))
    };
    let (h0, e0) = (h(0), e(0));
    (0..f.samples.len()).fold((0.0f64, 0.0f64), |(dh, de), k| {
        (
            dh.max((h(k) - h0).norm() / h0.norm()),
            de.max((e(k) - e0).abs() / e0),
        )
    })
}

#[test]
fn torque_free_rotation_conserves_angular_momentum_and_energy() {
    let i = Matrix3::from_diagonal(&Vector3::from(INERTIA));
    for w0 in [
        [0.3, 0.2, -0.1],
        [1.0, 0.05, 0.05],
        [0.05, 0.05, 1.0],
        [0.6, -0.5, 0.6],
    ] {
        let f = fly_as(
            &load(&spinning_brick(w0, 100.0)),
            Fidelity::RigidBody,
            None,
            &[],
        );
        assert!(f.samples.last().unwrap().time_s >= 100.0);
        let (dh, de) = conservation_drift(&f, &i);
        println!("ω0 {w0:?}: max |ΔH|/H = {dh:.2e}, max |ΔT|/T = {de:.2e} over 100 s at 10 ms");
        assert!(dh < 1e-7 && de < 1e-7, "ω0 {w0:?}: {dh:e} {de:e}");
    }
}

/// Euler's torque-free equations by RK4 at a fine step, in body axes only (no attitude), as an
/// independent reference for the time ω_y first changes sign.
fn reference_flip_time(w0: [f64; 3]) -> f64 {
    let [a, b, c] = INERTIA;
    let f = |w: Vector3<f64>| {
        Vector3::new(
            (b - c) / a * w.y * w.z,
            (c - a) / b * w.z * w.x,
            (a - b) / c * w.x * w.y,
        )
    };
    let h = 1e-4;
    let mut w = Vector3::from(w0);
    let mut t = 0.0;
    loop {
        let k1 = f(w);
        let k2 = f(w + k1 * (h / 2.0));
        let k3 = f(w + k2 * (h / 2.0));
        let k4 = f(w + k3 * h);
        let next = w + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        if next.y <= 0.0 {
            return t + h * w.y / (w.y - next.y);
        }
        w = next;
        t += h;
        assert!(t < 100.0, "no flip");
    }
}

#[test]
fn the_intermediate_axis_flips_when_an_independent_integration_says() {
    let w0 = [1e-3, 1.0, 1e-3];
    let want = reference_flip_time(w0);
    let f = fly_as(
        &load(&spinning_brick(w0, 40.0)),
        Fidelity::RigidBody,
        None,
        &[],
    );
    let s = &f.samples;
    let k = s
        .iter()
        .position(|x| x.body_rates_rad_s.y <= 0.0)
        .expect("the spin about y flips");
    let (a, b) = (&s[k - 1], &s[k]);
    let got = a.time_s
        + (b.time_s - a.time_s) * a.body_rates_rad_s.y
            / (a.body_rates_rad_s.y - b.body_rates_rad_s.y);
    println!("intermediate-axis flip at {got:.5} s, reference {want:.5} s");
    assert!(want > 5.0, "a real flip, not the first instants: {want}");
    // Linear interpolation of ω_y between 10 ms samples near its zero: error ~ h² ω̈/8 ≪ 1 ms.
    assert!((got - want).abs() < 1e-3, "{got} vs {want}");
}

#[test]
fn a_constant_torque_spins_the_body_up_linearly() {
    // Two 1 kN engines 1 m either side of the axis, canted ±2° in opposite senses: the side
    // forces cancel and leave a roll torque of −2 F sin δ (the Isp is huge so the mass holds).
    let delta: f64 = 2.0;
    let text = format!(
        r#"
[vehicle]
name = "spinner"
[environment]
earth = "flat"
rotation = false
gravity = "none"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
attitude_ned_deg = [0.0, 0.0, 0.0]
[simulation]
dt_s = 0.01
end_s = 20.0
record_interval_s = 0.1
[segments.body]
dry_mass_kg = 500.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 50.0, yy = 400.0, zz = 400.0 }}
[tanks.gas]
segment = "body"
propellant_kg = 1.0
density_kg_m3 = 1000.0
radius_m = 0.1
height_m = 0.1
bottom_m = [0.0, 0.0, 0.0]
[engine_types.jet]
thrust_vac_n = 1000.0
isp_vac_s = 1.0e9
[engines.left]
type = "jet"
segment = "body"
tank = "gas"
gimbal_point_m = [0.0, 1.0, 0.0]
misalignment_deg = [0.0, {delta}]
[engines.right]
type = "jet"
segment = "body"
tank = "gas"
gimbal_point_m = [0.0, -1.0, 0.0]
misalignment_deg = [0.0, -{delta}]
[[sequence]]
name = "on"
at_s = 0.0
ignite = ["left", "right"]
"#
    );
    let v = load(&text);
    let f = fly_as(&v, Fidelity::RigidBody, None, &[]);
    let d = delta.to_radians();
    // I_xx of the body plus the 1 kg slug (m r²/2) on the axis.
    let ixx = 50.0 + 1.0 * 0.1 * 0.1 / 2.0;
    let m = 501.0;
    for s in f.samples.iter().filter(|s| s.time_s > 0.0) {
        let t = s.time_s;
        let want = -2.0 * 1000.0 * d.sin() * t / ixx;
        assert!(
            (s.body_rates_rad_s.x - want).abs() < 1e-9 * want.abs().max(1.0),
            "t {t}: {} vs {want}",
            s.body_rates_rad_s.x
        );
        assert!(s.body_rates_rad_s.y.abs() < 1e-9 && s.body_rates_rad_s.z.abs() < 1e-9);
        // The axial push 2 F cos δ, along the body axis, which the roll leaves in place.
        let speed = 2.0 * 1000.0 * d.cos() * t / m;
        assert!(
            (s.velocity_m_s.norm() - speed).abs() < 1e-6 * speed,
            "t {t}"
        );
    }
}

#[test]
fn a_pure_thrust_burn_matches_the_point_mass_model() {
    let v = load(&free_space_rocket(None, ""));
    let at = [25.0, 50.0, 100.0, 150.0];
    let pm = fly_as(&v, Fidelity::PointMass, None, &at);
    let rb = fly_as(&v, Fidelity::RigidBody, None, &at);
    for t in at {
        let (a, b) = (pm.at(0, t).unwrap(), rb.at(0, t).unwrap());
        let dv = (a.velocity_m_s - b.velocity_m_s).norm() / a.velocity_m_s.norm();
        let dr = (a.position_m - b.position_m).norm() / a.position_m.norm();
        assert!(dv < 1e-6 && dr < 1e-6, "t {t}: Δv {dv:e}, Δr {dr:e}");
        assert!((a.mass_kg - b.mass_kg).abs() < 1e-9 * a.mass_kg);
        assert!(b.body_rates_rad_s.norm() < 1e-12);
    }
    let (ea, eb) = (
        pm.event("fuel_depleted").unwrap(),
        rb.event("fuel_depleted").unwrap(),
    );
    assert!((ea.time_s - eb.time_s).abs() < 1e-6);
    let _ = G0;
}

#[test]
fn a_gimbal_override_replaces_the_command_and_the_servo_follows_at_its_rate() {
    use rocketsim::{RunOptions, Simulation, Vehicle};
    let v = Vehicle::paper().unwrap();
    let opts = RunOptions {
        fidelity: Fidelity::RigidBody,
        ..RunOptions::default()
    };
    let mut sim = Simulation::new(&v, &opts).unwrap();
    sim.run_until(10.0);
    let want = [2.0f64.to_radians(), -1.0f64.to_radians()];
    sim.set_gimbal_override("core_1", Some(want)).unwrap();
    sim.run_until(11.0);
    let e = v.engines.iter().position(|e| e.name == "core_1").unwrap();
    let g = sim
        .flight()
        .gimbals
        .iter()
        .filter(|g| g.time_s > 10.0)
        .collect::<Vec<_>>();
    // From the first cycle after the override, the command is the override exactly.
    assert!(g.iter().skip(3).all(|g| g.commanded_rad[e] == want));
    // The servo moves toward it no faster than its 20°/s rate limit, and gets there (ζ = 0.7,
    // ωn = 31.4 rad/s: settled well inside a second).
    for w in g.windows(2) {
        let rate = (w[1].actual_rad[e][0] - w[0].actual_rad[e][0]) / (w[1].time_s - w[0].time_s);
        assert!(rate.abs() <= 20f64.to_radians() * (1.0 + 1e-9), "{rate}");
    }
    let last = g.last().unwrap().actual_rad[e];
    assert!(
        (last[0] - want[0]).abs() < 1e-4 && (last[1] - want[1]).abs() < 1e-4,
        "{last:?}"
    );
    // Errors: an unknown engine, and the point mass (no computer).
    let err = sim.set_gimbal_override("core_9", Some(want)).unwrap_err();
    assert!(err.contains("core_1"), "{err}");
    let pm = RunOptions::default();
    let mut sim = Simulation::new(&v, &pm).unwrap();
    assert!(
        sim.set_gimbal_override("core_1", None)
            .unwrap_err()
            .contains("no flight computer")
    );
}

/// A body with no joint is not stepped by rapier in the multibody: it coasts on its own
/// (`coast_lone`), with force and angular acceleration held over each step. Torque-free, that
/// integrator is second order: its angular momentum and energy drift shrink fourfold as the
/// step halves, and stay within what the rigid body's RK4 keeps to after scaling by the order.
#[test]
fn a_lone_multibody_body_coasts_torque_free_to_second_order() {
    let i = Matrix3::from_diagonal(&Vector3::from(INERTIA));
    let w0 = [0.6, -0.5, 0.6];
    let mut drifts = Vec::new();
    for dt in [0.01, 0.005] {
        let text = spinning_brick(w0, 20.0).replace("dt_s = 0.01", &format!("dt_s = {dt}"));
        let f = fly_as(&load(&text), Fidelity::Multibody, None, &[]);
        assert!(f.samples.last().unwrap().time_s >= 20.0 - 1e-9);
        let (dh, de) = conservation_drift(&f, &i);
        println!(
            "multibody, lone body, dt {dt}: max |ΔH|/H = {dh:.2e}, max |ΔT|/T = {de:.2e} over 20 s"
        );
        drifts.push((dh, de));
    }
    let (coarse, fine) = (drifts[0], drifts[1]);
    assert!(coarse.0 < 1e-4 && coarse.1 < 1e-4, "{drifts:?}");
    // Second order: halving the step divides the drift by about four (at least three).
    assert!(
        coarse.0 / fine.0 > 3.0 && coarse.1 / fine.1 > 3.0,
        "{drifts:?}"
    );
}

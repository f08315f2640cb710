//! The force layer: one physics for every granularity. A declared body gets the same forces at
//! point mass, rigid body and multibody; the paper's aerodynamics in full (eqs 3–6) declared by
//! name flies as its shorthand does; moments are carried from their reference point to the
//! moving centre of mass; separation rockets are forces of the layer.

mod common;

use common::{Scratch, fly_as, paper_copy};
use rocketsim::dynamics::rigid_body::{RigidBody, RigidEval};
use rocketsim::env::{Geodetic, GravityModel, atmosphere::us76, environment::gravity_ned};
use rocketsim::forces::Config;
use rocketsim::forces::{self, AeroLoads, BodyState, ForceSum, Source};
use rocketsim::na::Vector3;
use rocketsim::{Fidelity, Vehicle};

/// A 14.59 kg sphere (NASA's check-case ball: 1 slug, C_D 0.1 on 0.01824 m²) released at rest
/// relative to the Earth 9144 m over the equator: rotating WGS84 Earth, J2, US76.
const SPHERE: &str = r#"
[vehicle]
name = "tumbling-sphere"

[environment]
earth = "wgs84"
rotation = true
gravity = "j2"
atmosphere = "us76"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = 9144.0
velocity_ned_m_s = [0.0, 0.0, 0.0]
attitude_ned_deg = [0.0, 0.0, 0.0]

[simulation]
dt_s = 0.01
end_s = 30.0
record_interval_s = 0.1

[segments.ball]
dry_mass_kg = 14.5939
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 0.0339, yy = 0.0339, zz = 0.0339 }

[aero.ball]
kind = "tumbling"
stacks = [["ball"]]
reference_area_m2 = 0.018241
table = "cd.csv"
"#;

#[test]
fn a_tumbling_sphere_falls_the_same_at_every_granularity() {
    let s = Scratch::new();
    s.write("cd.csv", "mach,cd\n0.0,0.1\n10.0,0.1\n");
    let v = Vehicle::load(s.write("vehicle.toml", SPHERE)).unwrap();
    let at: Vec<f64> = (1..=30).map(f64::from).collect();
    let rb = fly_as(&v, Fidelity::RigidBody, None, &at);
    let mb = fly_as(&v, Fidelity::Multibody, None, &at);
    let pm = fly_as(&v, Fidelity::PointMass, None, &at);
    let mut worst: f64 = 0.0;
    for &t in &at {
        let (a, b, c) = (
            rb.at(0, t).unwrap(),
            mb.at(0, t).unwrap(),
            pm.at(0, t).unwrap(),
        );
        worst = worst
            .max((a.position_m - b.position_m).norm())
            .max((a.position_m - c.position_m).norm());
    }
    let end = rb.at(0, 30.0).unwrap();
    println!(
        "altitude at 30 s: rigid body {:.3} m, multibody {:.3} m, point mass {:.3} m; largest difference over the fall {worst:.2e} m",
        end.alt_m,
        mb.at(0, 30.0).unwrap().alt_m,
        pm.at(0, 30.0).unwrap().alt_m
    );
    // Issue [I] asks 0.1 m over 30 s (the drag had been applied along body x at rigid body:
    // 209 m lower and 229 m south).
    assert!(worst < 0.1, "{worst} m");

    // An independent integration of the vertical fall: dv/dt = g_eff(h) − ½ρ(h)v²C_D S/m,
    // with the J2 gravity less the centrifugal acceleration of the turning Earth at the
    // equator and the US76 density; RK4 at 1 ms. It leaves out the Coriolis deflection, whose
    // effect on the altitude is of second order (a few cm here).
    let (m, cds) = (14.5939, 0.1 * 0.018241);
    let we = 7.292115e-5;
    let accel = |h: f64, w: f64| {
        let g = gravity_ned(&GravityModel::wgs84_j2(), &Geodetic::from_deg(0.0, 0.0, h)).z;
        let g_eff = g - we * we * (6378137.0 + h);
        // w is the descent speed (positive down).
        g_eff - 0.5 * us76(h).density_kg_m3 * w * w * cds / m
    };
    let (mut h, mut w, dt) = (9144.0, 0.0, 1e-3);
    for _ in 0..30000 {
        let k1 = (-w, accel(h, w));
        let k2 = (
            -(w + 0.5 * dt * k1.1),
            accel(h + 0.5 * dt * k1.0, w + 0.5 * dt * k1.1),
        );
        let k3 = (
            -(w + 0.5 * dt * k2.1),
            accel(h + 0.5 * dt * k2.0, w + 0.5 * dt * k2.1),
        );
        let k4 = (-(w + dt * k3.1), accel(h + dt * k3.0, w + dt * k3.1));
        h += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        w += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    println!("independent vertical fall: {h:.3} m at 30 s");
    assert!((end.alt_m - h).abs() < 0.5, "{} vs {h}", end.alt_m);
    // It falls straight down: no drift beyond the Coriolis deflection (eastward, ½·2ω·g·t³/3
    // ≈ 1.9 m at the equator after 30 s; the Earth turns the launch frame's axes too).
    let drift = end.lat_rad.to_degrees().abs() * 111_320.0;
    assert!(drift < 1.0, "{drift} m north-south");
}

/// A one-segment probe whose centre of mass is off its axis, with a `full` aerodynamic
/// configuration whose moment reference point is 3 m ahead of it.
fn probe(s: &Scratch) -> Vehicle {
    s.write(
        "aero.csv",
        "mach,cx0,cy0,mz0\n0.0,0.5,0.2,0.01\n10.0,0.5,0.2,0.01\n",
    );
    let text = r#"
[vehicle]
name = "probe"

[environment]
earth = "flat"
rotation = false
gravity = "constant"
atmosphere = "us76"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = 1000.0
velocity_ned_m_s = [0.0, 0.0, -250.0]
attitude_ned_deg = [0.0, 90.0, 0.0]

[simulation]
dt_s = 0.01
end_s = 1.0
record_interval_s = 0.1

[segments.probe]
dry_mass_kg = 100.0
dry_cg_m = [2.0, 0.1, 0.0]
dry_inertia_kg_m2 = { xx = 5.0, yy = 50.0, zz = 50.0 }

[aero.probe]
kind = "full"
stacks = [["probe"]]
reference_area_m2 = 0.5
reference_length_m = 2.0
moment_reference_m = [5.0, 0.0, 0.0]
table = "aero.csv"
"#;
    Vehicle::load(s.write("vehicle.toml", text)).unwrap()
}

#[test]
fn the_aerodynamic_moment_is_carried_from_its_reference_point_to_the_centre_of_mass() {
    let s = Scratch::new();
    let v = probe(&s);
    let cfg = Config::initial(&v);
    let rb = RigidBody::new(&v, &cfg, 0.0);
    let mut e = RigidEval::default();
    RigidBody::eval(&v, &cfg, 0.0, rb.state(), &mut e);
    let qs = e.sum.air.dynamic_pressure_pa * 0.5;
    assert!(qs > 1e4 && e.sum.air.alpha_rad.abs() < 1e-9);
    let (f, m) = e.sum.resultant(&e.cg_m);
    // F = q̄S (−C_x0, C_y0, 0); about the centre of mass (2, 0.1, 0) the moment is
    // q̄SL m_z0 about z plus (ref − cg) × F = (3, −0.1, 0) × q̄S (−0.5, 0.2, 0)
    // = q̄S (0, 0, 3·0.2 − 0.1·0.5): the lift's arm and the axial force's off-axis arm.
    assert!((f - Vector3::new(-0.5, 0.2, 0.0) * qs).norm() < 1e-9 * qs);
    let want = Vector3::new(0.0, 0.0, qs * (2.0 * 0.01 + 0.6 - 0.05));
    assert!((m - want).norm() < 1e-9 * qs, "{m:?} vs {want:?}");
}

/// The paper's two flying configurations written out in the `full` kind, term by term, from
/// the shorthand's tables at the same Mach nodes: C_x0 = C_A, C_y^α = C_Nα, C_z^β = −C_Nα,
/// m_z^α = m_y^β = C_Nα·x_cp/L, m_y^ω̄y = m_z^ω̄z = C_mq.
fn full_form(shorthand: &str) -> String {
    let mut out = String::from(
        "mach,cx0,cy_alpha_per_rad,cz_beta_per_rad,my_beta_per_rad,mz_alpha_per_rad,my_wy_per_rad,mz_wz_per_rad\n",
    );
    for line in shorthand.lines() {
        if line.starts_with('#') || line.starts_with("mach") {
            continue;
        }
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (m, ca, cn, x_cp, cmq) = (f[0], f[1], f[2], f[3], f[4]);
        let arm = cn * x_cp / 3.35;
        out.push_str(&format!("{m},{ca},{cn},{},{arm},{arm},{cmq},{cmq}\n", -cn));
    }
    out
}

#[test]
fn the_paper_vehicle_declared_in_full_flies_as_its_shorthand() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let read = |n: &str| std::fs::read_to_string(root.join(n)).unwrap();
    let (s, path) = paper_copy(&[
        (
            "vehicle.toml",
            "[aero.full]\n",
            "[aero.full]\nkind = \"full\"\n",
        ),
        (
            "vehicle.toml",
            "[aero.upper]\n",
            "[aero.upper]\nkind = \"full\"\n",
        ),
        (
            "vehicle.toml",
            "table = \"aero_full.csv\"",
            "table = \"full_terms.csv\"",
        ),
        (
            "vehicle.toml",
            "table = \"aero_upper.csv\"",
            "table = \"upper_terms.csv\"",
        ),
    ]);
    s.write("full_terms.csv", &full_form(&read("aero_full.csv")));
    s.write("upper_terms.csv", &full_form(&read("aero_upper.csv")));
    let full = Vehicle::load(&path).unwrap();
    let paper = Vehicle::paper().unwrap();

    // At the tables' Mach nodes the two give the same load (the products C_Nα·x_cp are
    // interpolated in the full form, taken after interpolation in the shorthand: they agree
    // at the nodes, and between them to ¼·ΔC_Nα·Δx_cp / (C_Nα·x_cp) < 1e-5 here).
    let cfg = Config::initial(&paper);
    for mach in [0.8, 1.1, 2.0, 4.0] {
        let (a, b) = (&paper.aero[0], &full.aero[0]);
        let (ca, cb) = (a.coefficients(mach, 0.0), b.coefficients(mach, 0.0));
        assert!((ca.mz_alpha - cb.mz_alpha).abs() < 1e-12 * ca.mz_alpha.abs());
        assert_eq!(
            (ca.cx0, ca.cy_alpha, ca.mz_wz),
            (cb.cx0, cb.cy_alpha, cb.mz_wz)
        );
    }
    let _ = cfg;

    let at = [30.0, 60.0, 90.0, 120.0];
    let a = fly_as(&paper, Fidelity::RigidBody, None, &at);
    let b = fly_as(&full, Fidelity::RigidBody, None, &at);
    let (ca, cb) = (
        a.event("stage2_cutoff").unwrap().time_s,
        b.event("stage2_cutoff").unwrap().time_s,
    );
    for t in at {
        let (x, y) = (a.at(0, t).unwrap(), b.at(0, t).unwrap());
        println!(
            "t {t:5.1} s: |Δr| {:.4} m, |Δv| {:.5} m/s",
            (x.position_m - y.position_m).norm(),
            (x.velocity_m_s - y.velocity_m_s).norm()
        );
    }
    let (x, y) = (a.at(0, ca).unwrap(), b.at(0, cb).unwrap());
    let (dr, dv) = (
        (x.position_m - y.position_m).norm(),
        (x.velocity_m_s - y.velocity_m_s).norm(),
    );
    println!("cut-off {ca:.5} s vs {cb:.5} s: |Δr| {dr:.4} m, |Δv| {dv:.5} m/s");
    // The bound is the flight's own sensitivity to round-off: the statically unstable stack
    // under quantised closed-loop control amplifies a 1e-16 change of any force e-fold about
    // every second until the IMU quanta flip (measured: re-ordering the same sums moved the
    // cut-off 0.13 m and 0.017 m/s).
    assert!(
        (ca - cb).abs() < 1e-3 && dr < 1.0 && dv < 0.05,
        "{dr} m, {dv} m/s"
    );
}

#[test]
fn separation_rockets_push_the_segment_that_carries_them_for_their_burn() {
    let v = Vehicle::paper().unwrap();
    let mut cfg = Config::initial(&v);
    let j = v
        .joints
        .iter()
        .position(|j| j.name == "core_booster_1")
        .unwrap();
    let booster = v.joints[j].child;
    cfg.release(&v, &[j], 64.1);
    let set = cfg
        .bodies
        .iter()
        .find(|b| b.contains(&booster))
        .unwrap()
        .clone();
    assert_eq!(set, vec![booster]);
    let prop = vec![0.0; v.tanks.len()];
    let body = BodyState {
        segments: &set,
        root: booster,
        proper: false,
        r_cg: Vector3::new(0.0, 30_000.0, 0.0),
        v_cg: Vector3::new(1500.0, 1400.0, 240.0),
        q: rocketsim::na::UnitQuaternion::identity(),
        w_b: Vector3::zeros(),
        cg_m: Vector3::zeros(),
        mass_kg: 0.0,
        propellant: &prop,
        stack: None,
    };
    let rockets = |t: f64| {
        let mut sum = ForceSum::new(v.tanks.len());
        forces::sum(&v, &cfg, &body, t, AeroLoads::Full, &mut sum);
        sum.forces
            .iter()
            .filter(|f| matches!(f.source, Source::SeparationRocket(..)))
            .map(|f| (f.at_m, f.force_b))
            .collect::<Vec<_>>()
    };
    // Two motors, 10 kN each for 0.5 s, radially out (+y of the booster) canted 15° forward,
    // at 8.5 m and 0.5 m up the booster (data/paper: booster_separation_motor.csv).
    let during = rockets(64.35);
    assert_eq!(during.len(), 2);
    let c = 15f64.to_radians();
    for (at, f) in &during {
        assert!(
            (f - Vector3::new(c.sin(), c.cos(), 0.0) * 1e4).norm() < 1e-6,
            "{f:?}"
        );
        let x = at.x;
        assert!(((x - 8.5).abs() < 1e-12 || (x - 0.5).abs() < 1e-12) && (at.y - 2.8).abs() < 1e-12);
    }
    assert!(rockets(66.0).is_empty(), "burnt out");
}

#[test]
fn identical_engines_evaluated_once_push_as_each_evaluated_alone() {
    // The engines of one type share its curve, and one evaluated output serves its twins lit
    // at the same time. Against the same vehicle whose engines each own a copy of the curve
    // (no twins: every engine evaluated on its own), the sum is the same to the bit; an engine
    // of the type with another thrust scale (a dispersed one) is no twin and pushes its own.
    let v = Vehicle::paper().unwrap();
    let mut alone = v.clone();
    for e in &mut alone.engines {
        e.curve = std::sync::Arc::new((*e.curve).clone());
        e.throttle = e
            .throttle
            .as_ref()
            .map(|t| std::sync::Arc::new((**t).clone()));
    }
    let mut cfg = Config::initial(&v);
    cfg.held_down = false;
    for e in cfg.engines.iter_mut().take(6) {
        e.ignited_at = Some(-1.0);
    }
    let t = 20.0;
    let rb = RigidBody::new(&v, &cfg, t);
    let (mut a, mut b) = (RigidEval::default(), RigidEval::default());
    RigidBody::eval(&v, &cfg, t, rb.state(), &mut a);
    RigidBody::eval(&alone, &cfg, t, rb.state(), &mut b);
    assert!(v.engines[2].same_output_as(&v.engines[3]));
    assert!(!alone.engines[2].same_output_as(&alone.engines[3]));
    assert_eq!(a.sum.forces, b.sum.forces);
    assert_eq!(a.sum.flows, b.sum.flows);

    let mut dispersed = v.clone();
    dispersed.engines[3].thrust_scale = 1.01;
    let mut c = RigidEval::default();
    RigidBody::eval(&dispersed, &cfg, t, rb.state(), &mut c);
    let thrust = |e: &RigidEval, i: usize| {
        e.sum
            .forces
            .iter()
            .find(|f| f.source == Source::Engine(i))
            .unwrap()
            .force_b
            .norm()
    };
    assert_eq!(thrust(&c, 2), thrust(&a, 2));
    assert!((thrust(&c, 3) / thrust(&a, 3) - 1.01).abs() < 1e-12);

    // Every engine of the type dispersed (a campaign's run): none is a twin, and each takes
    // its type's curve sample with its own scales; the sum is that of engines which each
    // own their curve, to the bit.
    let mut spread = v.clone();
    for (k, e) in spread.engines.iter_mut().enumerate() {
        e.thrust_scale = 1.0 + 0.003 * k as f64;
        e.isp_scale = 1.0 - 0.001 * k as f64;
    }
    let mut spread_alone = spread.clone();
    for e in &mut spread_alone.engines {
        e.curve = std::sync::Arc::new((*e.curve).clone());
    }
    assert!(spread.engines[2].same_curve_as(&spread.engines[3]));
    assert!(!spread.engines[2].same_output_as(&spread.engines[3]));
    assert!(!spread_alone.engines[2].same_curve_as(&spread_alone.engines[3]));
    let (mut d, mut e) = (RigidEval::default(), RigidEval::default());
    RigidBody::eval(&spread, &cfg, t, rb.state(), &mut d);
    RigidBody::eval(&spread_alone, &cfg, t, rb.state(), &mut e);
    assert_eq!(d.sum.forces, e.sum.forces);
    assert_eq!(d.sum.flows, e.sum.flows);
}

/// The paper's stack 20 s into a climb, in the air, turning and draining.
fn turning_draining<'a>(
    v: &Vehicle,
    segments: &'a [usize],
    q: rocketsim::na::UnitQuaternion<f64>,
    propellant: &'a [f64],
) -> BodyState<'a> {
    BodyState {
        segments,
        root: v.root_of(segments),
        proper: true,
        r_cg: Vector3::new(3000.0, 6000.0, -50.0),
        v_cg: Vector3::new(250.0, 420.0, 12.0),
        q,
        w_b: Vector3::new(0.01, -0.03, 0.02),
        cg_m: Vector3::new(14.0, 0.01, -0.02),
        mass_kg: 150_000.0,
        propellant,
        stack: None,
    }
}

#[test]
fn aerodynamics_with_control_deflections_follow_the_swing_when_listed_again() {
    // A configuration without control-deflection terms (the paper's) loads the body by its
    // state alone, and a sum listed again after the servos moved takes that load as it was.
    // One with such a term follows the engines' swing (its equivalent deflections): listed
    // again under new angles, its load is the whole sum's under them, not the one before.
    use rocketsim::parts::aero::{AeroTables, CoefficientTable, ForceAxes, TERMS};
    use rocketsim::table::Table1;
    let mut v = Vehicle::paper().unwrap();
    let mut cfg = Config::initial(&v);
    cfg.held_down = false;
    for e in cfg.engines.iter_mut().take(6) {
        e.ignited_at = Some(-1.0);
    }
    let k = v
        .aero
        .iter()
        .position(|a| a.describes(&cfg.bodies[0]))
        .unwrap();
    let term = |name: &str, value: f64| {
        let i = TERMS.iter().position(|t| t.body == name).unwrap();
        (i, CoefficientTable::Mach(Table1::constant(name, value)))
    };
    v.aero[k].force_axes = ForceAxes::Body;
    v.aero[k].tables = AeroTables::Full(vec![
        term("cx0", 0.3),
        term("cy_alpha_per_rad", 3.0),
        term("mz_alpha_per_rad", -1.0),
        term("mz_delta_z_per_rad", -2.0),
        term("cy_delta_z_per_rad", 0.5),
    ]);
    assert!(v.aero[k].uses_deflections());
    let t = 20.0;
    let rb = RigidBody::new(&v, &cfg, t);
    let prop: Vec<f64> = rb.state().propellant.iter().map(|p| p * 0.8).collect();
    let body = turning_draining(&v, &cfg.bodies[0], rb.state().q, &prop);
    let whole = |cfg: &Config| {
        let mut s = ForceSum::new(v.tanks.len());
        forces::sum(&v, cfg, &body, t, AeroLoads::Full, &mut s);
        s
    };
    let aero_of = |s: &ForceSum| {
        let f = s.forces.iter().find(|f| f.source == Source::Aero(k));
        let m = s.torques.iter().find(|m| m.source == Source::Aero(k));
        (f.unwrap().force_b, m.unwrap().torque_b)
    };
    let mut listed = whole(&cfg);
    let before = aero_of(&listed);
    let mut swung = cfg.clone();
    for (i, g) in swung.gimbal_rad.iter_mut().enumerate() {
        *g = [0.01 * (i as f64 - 2.5), -0.004 * i as f64];
    }
    forces::resum_actuated(&v, &swung, &body, t, AeroLoads::Full, &mut listed);
    assert_eq!(listed, whole(&swung));
    let after = aero_of(&listed);
    assert!((after.1 - before.1).norm() > 1e-3 * before.1.norm());
    assert!((after.0 - before.0).norm() > 0.0);
}

#[test]
fn forces_listed_again_after_the_actuators_moved_are_a_whole_sum_to_the_bit() {
    // Between one step's end and the next one's start only the servos (and the RCS) move:
    // the forces are listed again from what the state gave instead of summed anew. At a
    // turning, draining, swung state in the air (thrust, aerodynamics with the engines'
    // deflections, the inertia rate, the RCS torque all present), the re-listed sum under new
    // angles and a new RCS torque is the whole sum under them, every force and torque equal.
    let v = Vehicle::paper().unwrap();
    let mut cfg = Config::initial(&v);
    cfg.held_down = false;
    for e in cfg.engines.iter_mut().take(6) {
        e.ignited_at = Some(-1.0);
    }
    let t = 20.0;
    let mut rb = RigidBody::new(&v, &cfg, t);
    let prop: Vec<f64> = rb.state().propellant.iter().map(|p| p * 0.8).collect();
    let body = turning_draining(&v, &cfg.bodies[0], rb.state().q, &prop);
    let whole = |cfg: &Config| {
        let mut s = ForceSum::new(v.tanks.len());
        forces::sum(&v, cfg, &body, t, AeroLoads::Full, &mut s);
        s
    };
    let mut listed = whole(&cfg);
    assert!(listed.air.dynamic_pressure_pa > 1e4);
    for (i, g) in cfg.gimbal_rad.iter_mut().enumerate() {
        *g = [0.01 * (i as f64 - 2.5), -0.004 * i as f64];
    }
    cfg.rcs_torque_n_m = Vector3::new(500.0, -2000.0, 3000.0);
    forces::resum_actuated(&v, &cfg, &body, t, AeroLoads::Full, &mut listed);
    let fresh = whole(&cfg);
    assert_eq!(listed.forces, fresh.forces);
    assert_eq!(listed.torques, fresh.torques);
    assert_eq!(listed, fresh);
    assert!(listed.torques.iter().any(|q| q.source == Source::Rcs));
    assert!(
        listed
            .torques
            .iter()
            .any(|q| q.source == Source::InertiaRate)
    );
    let swung = fresh
        .forces
        .iter()
        .find(|f| f.source == Source::Engine(5))
        .unwrap();
    assert!(swung.force_b.y.abs() > 1e-3 * swung.force_b.norm());

    // The rigid body takes that path when only the actuators moved, and its kept evaluation
    // is then the one a fresh body at the same state would compute.
    use rocketsim::dynamics::Dynamics;
    let mut cfg0 = Config::initial(&v);
    cfg0.held_down = false;
    for e in cfg0.engines.iter_mut().take(6) {
        e.ignited_at = Some(-1.0);
    }
    let before = rb.sensed(&v, &cfg0, t).unwrap();
    rb.actuators_moved();
    let after = rb.sensed(&v, &cfg, t).unwrap();
    let fresh_body = RigidBody::new(&v, &cfg, t);
    let expect = fresh_body.sensed(&v, &cfg, t).unwrap();
    assert_eq!(after.specific_force_b, expect.specific_force_b);
    assert_eq!(after.rate_dot_b, expect.rate_dot_b);
    assert_ne!(after.rate_dot_b, before.rate_dot_b);
}

#[test]
fn a_tumbling_table_reads_cd_as_the_readme_names_it_or_its_synonym_ca() {
    // The paper's tumbling table is headed `cd`, README's name; `ca` (the axisymmetric
    // kind's) is read as the same coefficient: at each tabulated Mach number the spent core's
    // drag coefficient is the file's, under either header.
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper/aero_tumbling.csv");
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.lines().any(|l| l == "mach,cd"), "{text}");
    let rows: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("mach"))
        .map(|l| {
            let (m, c) = l.split_once(',').unwrap();
            (m.parse().unwrap(), c.parse().unwrap())
        })
        .collect();
    assert!(rows.len() >= 2);
    for edits in [
        vec![],
        vec![("aero_tumbling.csv", "mach,cd\n", "mach,ca\n")],
    ] {
        let (_s, p) = paper_copy(&edits);
        let v = Vehicle::load(&p).unwrap_or_else(|e| panic!("{edits:?}: {e}"));
        let core = v.aero.iter().find(|a| a.name == "tumbling_core").unwrap();
        for (mach, cd) in &rows {
            assert_eq!(
                core.zero_lift_drag_coefficient(*mach),
                *cd,
                "{edits:?} M {mach}"
            );
        }
    }
}

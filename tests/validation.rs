//! Validation of the 6-DOF at every granularity: torque-free rotation and a lone powered body
//! at multibody against the rigid body and independent integrations.

mod common;

use common::{fly_as, load};
use rocketsim::Fidelity;
use rocketsim::na::Vector3;

/// NASA's tumbling brick (check cases 02, 03: 2.268 kg, 0.1016 × 0.0508 × 0.2032 m) alone in
/// free space, spinning at (10, 20, 30) °/s relative to inertial space.
fn brick(dt: f64) -> String {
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
attitude_ned_deg = [0.0, 0.0, 0.0]
body_rates_rad_s = [{}, {}, {}]
[simulation]
dt_s = {dt}
end_s = 30.0
record_interval_s = 0.1
[segments.brick]
dry_mass_kg = 2.268
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 0.00256822, yy = 0.00842101, zz = 0.00975466 }}
"#,
        10f64.to_radians(),
        20f64.to_radians(),
        30f64.to_radians()
    )
}

/// Euler's torque-free equations for the brick by RK4 at 10 µs: the body rates at `t`.
fn euler_rates(t: f64) -> Vector3<f64> {
    let (a, b, c) = (0.00256822, 0.00842101, 0.00975466);
    let f = |w: Vector3<f64>| {
        Vector3::new(
            (b - c) / a * w.y * w.z,
            (c - a) / b * w.z * w.x,
            (a - b) / c * w.x * w.y,
        )
    };
    let h = 1e-5;
    let mut w = Vector3::new(10f64, 20.0, 30.0).map(f64::to_radians);
    for _ in 0..(t / h).round() as usize {
        let k1 = f(w);
        let k2 = f(w + k1 * (h / 2.0));
        let k3 = f(w + k2 * (h / 2.0));
        let k4 = f(w + k3 * h);
        w += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    w
}

#[test]
fn a_torque_free_brick_spins_as_euler_says_at_rigid_body_and_multibody() {
    let exact = euler_rates(30.0);
    let mut errors = Vec::new();
    for dt in [0.01, 0.005, 0.0025] {
        let v = load(&brick(dt));
        let rb = fly_as(&v, Fidelity::RigidBody, None, &[30.0]);
        let mb = fly_as(&v, Fidelity::Multibody, None, &[30.0]);
        let (wr, wm) = (
            rb.at(0, 30.0).unwrap().body_rates_rad_s,
            mb.at(0, 30.0).unwrap().body_rates_rad_s,
        );
        let rel = |w: Vector3<f64>| (w - exact).norm() / exact.norm();
        println!(
            "dt {dt}: rigid body {:.3e}, multibody {:.3e} (relative rate error at 30 s); multibody − rigid body {:.3e} °/s",
            rel(wr),
            rel(wm),
            (wm - wr).norm().to_degrees()
        );
        errors.push((dt, rel(wm), (wm - wr).norm() / wr.norm()));
    }
    // Issue [N]: within 1e-3 (relative) of the rigid body after 30 s at 10 ms.
    assert!(errors[0].2 < 1e-3, "{errors:?}");
    // Second order: halving the step quarters the error (allowing for the rigid body's own
    // RK4 error, 1e-9 here).
    for w in errors.windows(2) {
        let order = (w[0].1 / w[1].1).log2();
        println!("order between dt {} and {}: {order:.2}", w[0].0, w[1].0);
        assert!(order > 1.7, "{errors:?}");
    }
}

/// A one-segment rocket (2 t dry, 18 t of propellant, a 400 kN vacuum engine 0.002° off its axis)
/// climbing from 1 km over the rotating WGS84 Earth without air, turning at 0.1°/s to begin
/// with and then ever faster the other way under the misalignment (85° to 2° of pitch in a
/// minute): a powered flight in which the attitude, the mass and the centre of mass all move.
const LONE_ROCKET: &str = r#"
[vehicle]
name = "lone-rocket"
[environment]
earth = "wgs84"
rotation = true
gravity = "j2"
atmosphere = "none"
[initial]
kind = "free"
latitude_deg = 30.0
longitude_deg = 120.0
altitude_m = 1000.0
velocity_ned_m_s = [0.0, 0.0, -100.0]
attitude_ned_deg = [90.0, 85.0, 0.0]
body_rates_rad_s = [0.0, 0.0, 0.0017453292519943296]
[simulation]
dt_s = 0.01
end_s = 60.0
record_interval_s = 0.1
[segments.rocket]
dry_mass_kg = 2000.0
dry_cg_m = [4.0, 0.0, 0.0]
dry_inertia_kg_m2 = { xx = 800.0, yy = 30000.0, zz = 30000.0 }
[tanks.fuel]
segment = "rocket"
propellant_kg = 18000.0
density_kg_m3 = 1000.0
radius_m = 1.0
height_m = 6.0
bottom_m = [1.0, 0.0, 0.0]
[engine_types.motor]
thrust_vac_n = 400000.0
isp_vac_s = 300.0
[engines.main]
type = "motor"
segment = "rocket"
tank = "fuel"
misalignment_deg = [0.002, 0.0]
[[sequence]]
name = "ignition"
at_s = 0.0
ignite = ["main"]
"#;

#[test]
fn a_lone_powered_body_flies_the_same_at_multibody_and_rigid_body() {
    let v = load(LONE_ROCKET);
    let at: Vec<f64> = (1..=60).map(f64::from).collect();
    let rb = fly_as(&v, Fidelity::RigidBody, None, &at);
    let mb = fly_as(&v, Fidelity::Multibody, None, &at);
    let (mut dr, mut dv, mut dq): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for &t in &at {
        let (a, b) = (rb.at(0, t).unwrap(), mb.at(0, t).unwrap());
        dr = dr.max((a.position_m - b.position_m).norm());
        dv = dv.max((a.velocity_m_s - b.velocity_m_s).norm());
        dq = dq.max((a.body_rates_rad_s - b.body_rates_rad_s).norm());
    }
    let end = rb.at(0, 60.0).unwrap();
    println!(
        "over 60 s (to {:.0} m/s, pitch {:.1}°): multibody − rigid body at most {dr:.4} m, {dv:.5} m/s, {:.2e} °/s",
        end.velocity_m_s.norm(),
        end.attitude_rad[0].to_degrees(),
        dq.to_degrees()
    );
    assert!(dr < 0.2 && dv < 0.01, "{dr} m, {dv} m/s");
}

/// The navigation error (navigated − true position, m, and velocity, m/s) of a flight at its
/// guidance cut-off.
fn navigation_error_at_cutoff(f: &rocketsim::Flight) -> (f64, f64) {
    let t = f
        .event("stage2_cutoff")
        .expect("the guidance cut-off")
        .time_s;
    let g = f.at(0, t).unwrap().gnc;
    let n = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    (n(g.nav_error_m), n(g.nav_error_m_s))
}

#[test]
fn multibody_navigation_is_as_good_as_the_rigid_bodys() {
    let noiseless: Vec<rocketsim::Override> = ["imu_stage1", "imu_stage2"]
        .iter()
        .flat_map(|imu| {
            [
                "accel_noise_m_s_sqrt_s",
                "gyro_noise_rad_sqrt_s",
                "accel_bias_walk_m_s2_sqrt_s",
                "gyro_bias_walk_rad_s_sqrt_s",
                "accel_quantum_m_s",
                "gyro_quantum_rad",
            ]
            .map(|k| rocketsim::Override::new(format!("sensors.{imu}.{k}"), 0.0))
        })
        .collect();
    let paper = rocketsim::Vehicle::paper().unwrap();
    for (name, v) in [
        ("with the declared noise", paper.clone()),
        ("noiseless IMUs", paper.with_overrides(&noiseless).unwrap()),
    ] {
        let rb = fly_as(&v, Fidelity::RigidBody, None, &[]);
        let mb = fly_as(&v, Fidelity::Multibody, Some(0.01), &[]);
        let (a, b) = (
            navigation_error_at_cutoff(&rb),
            navigation_error_at_cutoff(&mb),
        );
        println!(
            "{name}: navigation error at cut-off, rigid body {:.3} m {:.4} m/s, multibody {:.3} m {:.4} m/s",
            a.0, a.1, b.0, b.1
        );
        // Issue [N]: at most 1.5 × the rigid body's + 1 m.
        assert!(b.0 <= 1.5 * a.0 + 1.0, "{name}: {b:?} vs {a:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// NASA's six-degree-of-freedom check cases (NESC, NASA/TM-2015-218675), atmospheric cases 1–10,
// against the mean of the NASA simulations (data/nesc/README.md says which and why).

const FT: f64 = 0.3048;
const SLUG: f64 = 14.5939029372;
const SLUG_FT2: f64 = 1.35581794833;

/// How a case is declared.
struct Case {
    id: u32,
    name: &'static str,
    environment: &'static str,
    /// The vehicle: its segment, aerodynamics and any table files.
    vehicle: Vehicle,
    altitude_ft: f64,
    velocity_ned_ft_s: [f64; 3],
    /// Yaw, pitch, roll from north-east-down, deg (the body axes are NASA's x forward, y right,
    /// z down).
    euler_deg: [f64; 3],
    /// Body rates relative to inertial space, x, y, z (roll, pitch, yaw), deg/s.
    rates_deg_s: [f64; 3],
    /// Whether the case moves the attitude (the brick): its angles and rates are compared at
    /// rigid body and multibody; the others are translational (also flown at point mass).
    rotational: bool,
}

#[derive(Clone, Copy, PartialEq)]
enum Vehicle {
    DraglessSphere,
    Sphere,
    Brick,
    DampedBrick,
}

/// The Earth's rotation rate NASA's cases use, rad/s.
const EARTH_RATE: f64 = 7.292115e-5;

fn cases() -> Vec<Case> {
    let wgs84 = "earth = \"wgs84\"\nrotation = true\ngravity = \"j2\"\natmosphere = \"us76\"";
    let we = EARTH_RATE.to_degrees();
    let still = [0.0; 3];
    let tumble = [10.0, 20.0, 30.0];
    let base = |id, name, environment, vehicle, rates_deg_s, rotational| Case {
        id,
        name,
        environment,
        vehicle,
        altitude_ft: 30000.0,
        velocity_ned_ft_s: [0.0; 3],
        euler_deg: [0.0; 3],
        rates_deg_s,
        rotational,
    };
    vec![
        base(
            1,
            "dragless sphere",
            wgs84,
            Vehicle::DraglessSphere,
            still,
            false,
        ),
        base(
            2,
            "tumbling brick, no damping",
            wgs84,
            Vehicle::Brick,
            tumble,
            true,
        ),
        base(
            3,
            "tumbling brick with damping",
            wgs84,
            Vehicle::DampedBrick,
            tumble,
            true,
        ),
        base(
            4,
            "sphere over a round, non-rotating Earth",
            "earth = \"spherical\"\nradius_m = 6371007.1809\nrotation = false\ngravity = \"point-mass\"\natmosphere = \"us76\"",
            Vehicle::Sphere,
            tumble,
            false,
        ),
        base(
            5,
            "sphere over a round, rotating Earth",
            "earth = \"spherical\"\nradius_m = 6371007.1809\nrotation = true\ngravity = \"point-mass\"\natmosphere = \"us76\"",
            Vehicle::Sphere,
            tumble,
            false,
        ),
        base(
            6,
            "sphere with drag over the rotating WGS84 Earth",
            wgs84,
            Vehicle::Sphere,
            still,
            false,
        ),
        base(
            7,
            "sphere in a steady wind",
            "earth = \"wgs84\"\nrotation = true\ngravity = \"j2\"\natmosphere = \"us76\"\n[environment.wind]\nspeed_m_s = 6.096\nfrom_deg = 270.0",
            Vehicle::Sphere,
            still,
            false,
        ),
        base(
            8,
            "sphere in a 2-D wind shear",
            "earth = \"wgs84\"\nrotation = true\ngravity = \"j2\"\natmosphere = \"us76\"\n[environment.wind]\nprofile = \"shear.csv\"",
            Vehicle::Sphere,
            still,
            false,
        ),
        Case {
            altitude_ft: 0.0,
            velocity_ned_ft_s: [0.0, 1000.0, -1000.0],
            euler_deg: [90.0, 0.0, 0.0],
            rates_deg_s: [0.0, -we, 0.0],
            ..base(
                9,
                "eastward cannonball",
                wgs84,
                Vehicle::Sphere,
                still,
                false,
            )
        },
        Case {
            altitude_ft: 0.0,
            velocity_ned_ft_s: [1000.0, 0.0, -1000.0],
            rates_deg_s: [we, 0.0, 0.0],
            ..base(
                10,
                "northward cannonball",
                wgs84,
                Vehicle::Sphere,
                still,
                false,
            )
        },
    ]
}

/// The vehicle file of a case, and its tables.
fn nesc_vehicle(c: &Case) -> (common::Scratch, rocketsim::Vehicle) {
    let s = common::Scratch::new();
    // NASA's 1-slug sphere, 6 in across, and its 5-lbm brick, 8 × 4 × 2.25 in, with the
    // numbers of their DAVE-ML files (S = 0.1963495 ft²; S = 0.22222 ft², span 0.33333 ft,
    // chord 0.66667 ft; inertia in slug·ft²), converted exactly; moments about the CG.
    let (segment, aero) = match c.vehicle {
        Vehicle::DraglessSphere | Vehicle::Sphere => {
            let cd = if c.vehicle == Vehicle::Sphere {
                0.1
            } else {
                0.0
            };
            s.write("cd.csv", &format!("mach,cd\n0.0,{cd}\n5.0,{cd}\n"));
            (
                "dry_mass_kg = 14.5939029372\ndry_cg_m = [0.0, 0.0, 0.0]\ndry_inertia_kg_m2 = { xx = 4.880944613988, yy = 4.880944613988, zz = 4.880944613988 }".to_string(),
                format!(
                    "[aero.ball]\nkind = \"tumbling\"\nstacks = [[\"body\"]]\nreference_area_m2 = {}\ntable = \"cd.csv\"",
                    0.1963495 * FT * FT
                ),
            )
        }
        Vehicle::Brick | Vehicle::DampedBrick => {
            // Roll, pitch and yaw damping C_lp = C_mq = C_nr = −1 (case 3; zero in case 2), in
            // the body axes x, y (right), z (down): lengths span, chord, span.
            let d = if c.vehicle == Vehicle::DampedBrick {
                -1.0
            } else {
                0.0
            };
            s.write(
                "damping.csv",
                &format!(
                    "mach,mx_wx_per_rad,my_wy_per_rad,mz_wz_per_rad\n0.0,{d},{d},{d}\n5.0,{d},{d},{d}\n"
                ),
            );
            (
                format!(
                    "dry_mass_kg = {}\ndry_cg_m = [0.0, 0.0, 0.0]\ndry_inertia_kg_m2 = {{ xx = {}, yy = {}, zz = {} }}",
                    0.155404754 * SLUG,
                    0.00189422 * SLUG_FT2,
                    0.006211019 * SLUG_FT2,
                    0.007194665 * SLUG_FT2
                ),
                format!(
                    "[aero.brick]\nkind = \"full\"\nstacks = [[\"body\"]]\nreference_area_m2 = {}\nreference_lengths_m = [{b}, {cbar}, {b}]\ntable = \"damping.csv\"",
                    0.22222 * FT * FT,
                    b = 0.33333 * FT,
                    cbar = 0.66667 * FT
                ),
            )
        }
    };
    // Case 8: the wind blows east at 0.003·h − 20 ft/s (h in ft), i.e. 0.003·h − 6.096 m/s.
    s.write(
        "shear.csv",
        "alt_m,north_m_s,east_m_s\n0.0,0.0,-6.096\n9144.0,0.0,21.336\n",
    );
    let v = c.velocity_ned_ft_s.map(|x| x * FT);
    let w = c.rates_deg_s.map(f64::to_radians);
    let text = format!(
        r#"
[vehicle]
name = "nesc-{id:02}"
[environment]
{env}
[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = {alt}
velocity_ned_m_s = [{}, {}, {}]
attitude_ned_deg = [{}, {}, {}]
body_rates_rad_s = [{}, {}, {}]
[simulation]
dt_s = 0.01
end_s = 30.0
record_interval_s = 0.1
[segments.body]
{segment}
{aero}
"#,
        v[0],
        v[1],
        v[2],
        c.euler_deg[0],
        c.euler_deg[1],
        c.euler_deg[2],
        w[0],
        w[1],
        w[2],
        id = c.id,
        env = c.environment,
        alt = c.altitude_ft * FT,
    );
    let p = s.write("vehicle.toml", &text);
    let vehicle = rocketsim::Vehicle::load(&p).unwrap_or_else(|e| panic!("case {}: {e}", c.id));
    (s, vehicle)
}

/// The quantities compared, NASA's column names and units.
const QUANTITIES: [&str; 12] = [
    "altitudeMsl_ft",
    "latitude_deg",
    "longitude_deg",
    "feVelocity_ft_s_X",
    "feVelocity_ft_s_Y",
    "feVelocity_ft_s_Z",
    "eulerAngle_deg_Yaw",
    "eulerAngle_deg_Pitch",
    "eulerAngle_deg_Roll",
    "bodyAngularRateWrtEi_deg_s_Roll",
    "bodyAngularRateWrtEi_deg_s_Pitch",
    "bodyAngularRateWrtEi_deg_s_Yaw",
];

/// What rocketsim says of each quantity of [`QUANTITIES`] at time `t`.
fn rocketsim_values(v: &rocketsim::Vehicle, f: &rocketsim::Flight, t: f64) -> [f64; 12] {
    let s = f.at(0, t).expect("a sample at the time");
    let env = &v.environment;
    let earth = s.velocity_m_s - env.earth_rate().cross(&(env.r0() + s.position_m));
    let ned = env.ned_at(&s.position_m, t).transpose() * earth;
    let [yaw, pitch, roll] = s.attitude_ned_rad.map(f64::to_degrees);
    let w = s.body_rates_rad_s.map(f64::to_degrees);
    [
        s.alt_m / FT,
        s.lat_rad.to_degrees(),
        s.lon_rad.to_degrees(),
        ned.x / FT,
        ned.y / FT,
        ned.z / FT,
        yaw,
        pitch,
        roll,
        w.x,
        w.y,
        w.z,
    ]
}

/// The floor of each quantity's tolerance (NASA's units), where the NASA simulations agree
/// closer than that: 0.3 mm of altitude, 1 mm of latitude or longitude, 0.03 mm/s, 1e-4° of
/// attitude (0.36″; they agree closer only on the spheres' pure spin and between the two
/// simulations of case 3's camp) and 1e-5 °/s.
const FLOORS: [f64; 12] = [
    1e-3, 1e-8, 1e-8, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5,
];

/// The NASA simulations compared for a case and quantity: all but those the TM and the data
/// set aside (data/nesc/README.md).
fn retained(case: u32, sim: &str, quantity: &str) -> bool {
    let attitude = quantity.starts_with("euler") || quantity.starts_with("body");
    match (case, sim) {
        // SIM 2: its Euler angles (its integration of the attitude) everywhere, and all of it
        // over the round Earth (a truncated μ and a 0.01 ft/s initial north velocity).
        (_, "02") if quantity.starts_with("euler") => false,
        (4 | 5, "02") => false,
        // Case 3: the simulations that damp the rate relative to the air, as rocketsim does.
        (3, s) if attitude => s == "05" || s == "06",
        (10, "02") => quantity != "latitude_deg",
        (8, "03") => !(quantity == "feVelocity_ft_s_Y" || quantity == "longitude_deg"),
        _ => true,
    }
}

/// The NASA data of a case: (sim, time, values by quantity).
fn nasa(case: u32) -> Vec<(String, f64, [Option<f64>; 12])> {
    let path = format!(
        "{}/data/nesc/atmos_{case:02}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut r = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let headers = r.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let values = QUANTITIES.map(|q| rec[col(q)].parse::<f64>().ok());
            (rec[0].to_string(), rec[1].parse().unwrap(), values)
        })
        .collect()
}

/// The difference of two angles, deg, wrapped to ±180°.
fn angle_difference(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

#[test]
fn nasa_check_cases_at_every_granularity() {
    let mut table = Vec::new();
    let mut failures = Vec::new();
    for c in cases() {
        let (_s, v) = nesc_vehicle(&c);
        let data = nasa(c.id);
        let times = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0];
        let mut granularities = vec![Fidelity::RigidBody, Fidelity::Multibody];
        if !c.rotational {
            granularities.push(Fidelity::PointMass);
        }
        for fidelity in granularities {
            // The multibody's rotation is second order: the tumbling brick (37°/s) ends 1.3e-3°
            // off in attitude after 30 s at 10 ms, 3.4e-4° at 5 ms (twice the NASA spread of
            // 1.7e-4°), a quarter of that at 2.5 ms (measured).
            let dt = (c.rotational && fidelity == Fidelity::Multibody).then_some(0.0025);
            let f = fly_as(&v, fidelity, dt, &times);
            // Worst deviation over tolerance per group: position, velocity, attitude, rates.
            let mut worst = [(0.0f64, ""); 4];
            for &t in &times {
                let ours = rocketsim_values(&v, &f, t);
                for (k, q) in QUANTITIES.iter().enumerate() {
                    // The point mass flies the translation only.
                    if k >= 6 && fidelity == Fidelity::PointMass {
                        continue;
                    }
                    let values: Vec<f64> = data
                        .iter()
                        .filter(|(sim, time, _)| (time - t).abs() < 1e-6 && retained(c.id, sim, q))
                        .filter_map(|(_, _, vals)| vals[k])
                        .collect();
                    if values.is_empty() {
                        continue;
                    }
                    let angle = (6..9).contains(&k) || k == 2;
                    let reference = values[0];
                    let offsets: Vec<f64> = values
                        .iter()
                        .map(|x| {
                            if angle {
                                angle_difference(*x, reference)
                            } else {
                                x - reference
                            }
                        })
                        .collect();
                    let mean = reference + offsets.iter().sum::<f64>() / offsets.len() as f64;
                    let spread = offsets.iter().cloned().fold(f64::MIN, f64::max)
                        - offsets.iter().cloned().fold(f64::MAX, f64::min);
                    let tolerance = spread.max(FLOORS[k]);
                    let deviation = if angle {
                        angle_difference(ours[k], mean).abs()
                    } else {
                        (ours[k] - mean).abs()
                    };
                    let group = match k {
                        0..=2 => 0,
                        3..=5 => 1,
                        6..=8 => 2,
                        _ => 3,
                    };
                    if deviation / tolerance > worst[group].0 {
                        worst[group] = (deviation / tolerance, q);
                    }
                    if deviation > tolerance {
                        failures.push(format!(
                            "case {:02} {} at {t} s: {q} {:.9} against NASA's {mean:.9} (spread {spread:.3e}, tolerance {tolerance:.3e})",
                            c.id,
                            fidelity.name(),
                            ours[k]
                        ));
                    }
                }
            }
            table.push(format!(
                "| {:02} {} | {} ({} ms) | {} |",
                c.id,
                c.name,
                fidelity.name(),
                dt.unwrap_or(0.01) * 1e3,
                worst
                    .iter()
                    .map(|(r, q)| if q.is_empty() {
                        "–".to_string()
                    } else {
                        format!("{r:.2} ({q})")
                    })
                    .collect::<Vec<_>>()
                    .join(" | ")
            ));
        }
    }
    println!(
        "| case | granularity | position | velocity | attitude | rates |\n|---|---|---|---|---|---|"
    );
    for row in &table {
        println!("{row}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_vehicle_with_overrides_flies_the_files_as_they_were_read() {
    // `with_overrides` (each run of a campaign) neither reads nor parses the vehicle's files
    // again: a table changed on disk after the load does not change the overridden vehicle,
    // which is the one a fresh load of the files as they were gives; a table an override
    // names anew is read then.
    use rocketsim::Override;
    let (dir, path) = common::paper_copy(&[]);
    let loaded = rocketsim::Vehicle::load(&path).unwrap();
    let stage1 = std::fs::read_to_string(dir.dir.path().join("thrust_stage1.csv")).unwrap();
    let scaled: String = stage1
        .lines()
        .map(|l| {
            // The thrust halved on each data row (the flow, and so the burn, kept); the
            // comments and the header as they are.
            let cells: Vec<&str> = l.split(',').collect();
            let number = |k: usize| cells.get(k).and_then(|c| c.trim().parse::<f64>().ok());
            match (number(0), number(1), number(2)) {
                (Some(_), Some(thrust), Some(_)) => {
                    format!("{},{},{}", cells[0], thrust * 0.5, cells[2])
                }
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.dir.path().join("thrust_stage1.csv"), &scaled).unwrap();
    std::fs::write(dir.dir.path().join("vehicle.toml"), "not a vehicle").unwrap();
    let o = [Override::new("tanks.stage2.propellant_kg", 60_000.0)];
    let overridden = loaded.with_overrides(&o).unwrap();
    let thrust = |v: &rocketsim::Vehicle| v.engines[0].output(20.0, 20.0, 0.0).thrust_n;
    assert_eq!(thrust(&overridden), thrust(&loaded));
    assert_eq!(overridden.tanks[5].initial_propellant_kg, 60_000.0);
    let nominal = rocketsim::Vehicle::paper().unwrap();
    assert_eq!(
        overridden.engines[0].output(20.0, 20.0, 0.0),
        nominal.engines[0].output(20.0, 20.0, 0.0)
    );

    // A table named by an override is a new read: the halved copy, under its own name.
    std::fs::write(dir.dir.path().join("half_stage1.csv"), &scaled).unwrap();
    let half = loaded
        .with_overrides(&[Override::new(
            "engine_types.stage1.thrust_table",
            "half_stage1.csv",
        )])
        .unwrap();
    let ratio = thrust(&half) / thrust(&loaded);
    assert!((ratio - 0.5).abs() < 1e-12, "{ratio}");
}

/// NASA's two-stage rocket to orbit (check case 17, `data/nesc/atmos_17/`), from NASA's model
/// files: (granularity, flight).
fn atmos_17_flights(
    overrides: &[rocketsim::Override],
    at: &[f64],
) -> (rocketsim::Vehicle, Vec<(Fidelity, rocketsim::Flight)>) {
    let path = format!(
        "{}/data/nesc/atmos_17/vehicle.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let v = rocketsim::Vehicle::load(std::path::Path::new(&path))
        .unwrap_or_else(|e| panic!("{e}"))
        .with_overrides(overrides)
        .unwrap_or_else(|e| panic!("{e}"));
    let flights = [
        Fidelity::PointMass,
        Fidelity::RigidBody,
        Fidelity::Multibody,
    ]
    .map(|fid| (fid, fly_as(&v, fid, None, at)));
    (v, flights.into())
}

/// The independent planar re-flight of case 17 (scripts/atmos17_reflight.py): for `variant`,
/// (time, altitude m, east and down velocity m/s, pitch from the horizontal deg).
fn atmos_17_reflight(variant: &str) -> Vec<(f64, f64, f64, f64, f64)> {
    let path = format!(
        "{}/data/nesc/atmos_17_reflight.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    r.records()
        .map(|rec| rec.unwrap())
        .filter(|rec| &rec[0] == variant)
        .map(|rec| {
            let x = |k: usize| rec[k].parse::<f64>().unwrap();
            (x(1), x(2), x(3), x(4), x(5))
        })
        .collect()
}

#[test]
fn nasa_two_stage_rocket_to_orbit_at_every_granularity() {
    // NASA's case 17 declared from its model files (twostage_*.dml): an unguided two-stage
    // rocket launched east from the equator at 55.22°, stage 1 burning to depletion, 96.79 s of
    // coast, staging and stage 2 to depletion, 200 s in all.
    use rocketsim::Override;
    let times: Vec<f64> = (1..=20).map(|k| 10.0 * f64::from(k)).collect();
    let (v, flights) = atmos_17_flights(&[], &times);

    // The mass properties of each flying set are NASA's, linear in the fuel fraction
    // (twostage_inertia.dml; stations aft of the nose, x = 35 m − vrs in the stack frame).
    // Stage 1's own table (stack − stage 2) is tabulated every 500 kg: linear interpolation of
    // its quotient and squares is within Δ²/8·f'' (0.12 mm of centre of mass, 2.4e-5 of Iyy).
    let nasa_linear = |ignite: [f64; 4], burnout: [f64; 4], f: f64| {
        std::array::from_fn::<f64, 4, _>(|k| burnout[k] + (ignite[k] - burnout[k]) * f)
    };
    let stack_ignite = [314_000.0, 16.91879, 353_250.0, 33_501_637.473461];
    let stack_burnout = [134_000.0, 9.421642, 150_750.0, 10_886_636.572139];
    let upper_ignite = [99_000.0, 4.79798, 111_375.0, 941_063.762626];
    let upper_burnout = [19_000.0, 3.947368, 21_375.0, 212_384.868421];
    for f in [1.0, 0.73, 0.5, 0.21, 0.0] {
        for (set, prop, nasa) in [
            (
                vec![0, 1],
                [180_000.0 * f, 80_000.0],
                nasa_linear(stack_ignite, stack_burnout, f),
            ),
            (
                vec![1],
                [0.0, 80_000.0 * f],
                nasa_linear(upper_ignite, upper_burnout, f),
            ),
        ] {
            let m = v.stack_mass_properties(&set, &prop);
            let what = format!("set {set:?} at fuel fraction {f}");
            assert!((m.mass_kg - nasa[0]).abs() < 1e-6, "{what}: {}", m.mass_kg);
            assert!(
                (m.cg_m.x - (35.0 - nasa[1])).abs() < 2e-4,
                "{what}: {}",
                m.cg_m.x
            );
            assert!(
                (m.inertia_kg_m2[(0, 0)] / nasa[2] - 1.0).abs() < 1e-9,
                "{what}"
            );
            for k in [1, 2] {
                let rel = m.inertia_kg_m2[(k, k)] / nasa[3] - 1.0;
                assert!(rel.abs() < 3e-5, "{what}: I{k}{k} off by {rel:e}");
            }
        }
    }

    // The events on NASA's rule at every granularity, located to 1e-9 s: depletion at
    // 180 000 kg over T/(Isp·9.8066), staging 96.79 s later, stage 2's depletion; and within
    // 6 ms of SIM 06's, which NASA sampled every 0.1 s (its times recovered from the sensed
    // acceleration: data/nesc/atmos_17_events.csv).
    let flow = |thrust: f64, isp: f64| thrust / (isp * 9.8066);
    let depleted = 180_000.0 / flow(17.0e6, 360.0);
    let staging = depleted + 96.79;
    let rule = [
        ("stage1_depleted", depleted, 37.382505897179),
        ("stage1_burnout", depleted, 37.382505897179),
        ("staging", staging, 134.17449949316),
        (
            "stage2_depleted",
            staging + 80_000.0 / flow(5.0e6, 390.0),
            195.36850930463,
        ),
    ];
    for (fid, f) in &flights {
        assert_eq!(f.outcome, rocketsim::record::Outcome::Completed, "{fid:?}");
        for (name, t, sim06) in rule {
            let e = f
                .event(name)
                .unwrap_or_else(|| panic!("{fid:?}: no {name}"));
            assert!(
                (e.time_s - t).abs() < 1e-6,
                "{fid:?} {name} {} vs {t}",
                e.time_s
            );
            assert!((e.time_s - sim06).abs() < 6e-3, "{fid:?} {name} vs SIM 06");
        }
        let end = f.at(0, 200.0).unwrap();
        assert!(
            (end.mass_kg - 19_000.0).abs() < 1e-3,
            "{fid:?} {}",
            end.mass_kg
        );
    }

    // The rigid body and the multibody against the independent planar re-flight of the same
    // model (RK4 at 5 ms). Through stage 1's burn, where the attitude follows the aerodynamic
    // moment and the mass flow: the rigid body within 0.01° of pitch and 5 m of altitude
    // (measured 0.006°, 1.0 m); the multibody, whose stages are two bodies each with its own
    // variable mass held by a joint, within 0.15° and 15 m (measured 0.076°, 7.0 m). After the
    // burn the 96.79 s coast keeps the short-period oscillation the burn-out leaves, in air too
    // thin to damp it, and the attitude at stage 2's ignition decides the 200 s altitude: the
    // multibody's pitch rate at 40 s, 1.7e-3 rad/s off the rigid body's, moves it 1.4 %. So at
    // 200 s the altitude is held to 2 % (measured +0.43 %, −0.98 %) and the speed, which the
    // burns fix but for the gravity loss of the path flown, to 5e-4 and 1.5e-3 (measured
    // −2.8e-4, +7.2e-4).
    let reflight = atmos_17_reflight("declared");
    let earth_relative = |f: &rocketsim::Flight, t: f64| {
        let q = rocketsim_values(&v, f, t);
        let pitch_ned = f.at(0, t).unwrap().attitude_ned_rad[1].to_degrees();
        (q[0] * FT, q[4] * FT, q[5] * FT, pitch_ned)
    };
    for (fid, f) in &flights[1..] {
        let (pitch_tol, alt_tol, speed_tol) = match fid {
            Fidelity::RigidBody => (0.01, 5.0, 5e-4),
            _ => (0.15, 15.0, 1.5e-3),
        };
        for &(t, alt, ve, vd, pitch) in &reflight {
            let (a, e, d, p) = earth_relative(f, t);
            if t <= 40.0 {
                println!(
                    "{fid:?} at {t} s: pitch {:.4}°, altitude {:.2} m",
                    p - pitch,
                    a - alt
                );
                assert!(
                    (p - pitch).abs() < pitch_tol,
                    "{fid:?} pitch at {t} s: {p} vs {pitch}"
                );
                assert!(
                    (a - alt).abs() < alt_tol,
                    "{fid:?} altitude at {t} s: {a} vs {alt}"
                );
            }
            if t == 200.0 {
                let speed = (ve * ve + vd * vd).sqrt();
                let s = (e * e + d * d).sqrt();
                println!(
                    "{fid:?} at 200 s: speed {:e}, altitude {:e}",
                    s / speed - 1.0,
                    a / alt - 1.0
                );
                assert!(
                    (s / speed - 1.0).abs() < speed_tol,
                    "{fid:?} speed {s} vs {speed}"
                );
                assert!(
                    (a / alt - 1.0).abs() < 0.02,
                    "{fid:?} altitude {a} vs {alt}"
                );
            }
        }
    }

    // NASA's SIM 06 flew S = π·1.5² m² (not the model's 7 m²) from 0.1 m/s straight up, and
    // added a pitching moment ½|İyy|·q_E found in no model file (data/nesc/README.md): with its
    // two inputs the rigid body's speed at 200 s is within 5e-4 of SIM 06's, its altitude 4 %
    // below (the re-flight with SIM 06's moment as well comes within 0.1 %).
    let sim06_inputs = [
        Override::new("aero.full.reference_area_m2", 7.0685834705770345),
        Override::new("aero.upper.reference_area_m2", 7.0685834705770345),
        Override::parse("initial.velocity_ned_m_s=[0.0, 0.0, -0.1]").unwrap(),
    ];
    let (v6, flights6) = atmos_17_flights(&sim06_inputs, &times);
    let sim06: Vec<_> = nasa(17);
    let mut table = vec![format!(
        "{:>6} {:>12} {:>12} {:>12} {:>10} {:>10} {:>10}",
        "t s", "SIM06 alt m", "rb alt m", "mb alt m", "SIM06 m/s", "rb m/s", "mb m/s"
    )];
    for (_, t, q) in &sim06 {
        let t = (t * 1e6).round() / 1e6;
        if t < 10.0 {
            continue;
        }
        let ned_speed = |q: &[f64]| (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]).sqrt() * FT;
        let nasa: Vec<f64> = q.iter().map(|x| x.unwrap()).collect();
        let rb = rocketsim_values(&v6, &flights6[1].1, t);
        let mb = rocketsim_values(&v6, &flights6[2].1, t);
        table.push(format!(
            "{t:>6.0} {:>12.1} {:>12.1} {:>12.1} {:>10.2} {:>10.2} {:>10.2}",
            nasa[0] * FT,
            rb[0] * FT,
            mb[0] * FT,
            ned_speed(&nasa),
            ned_speed(&rb),
            ned_speed(&mb)
        ));
        if t == 200.0 {
            let rel_speed = ned_speed(&rb) / ned_speed(&nasa) - 1.0;
            let rel_alt = rb[0] / nasa[0] - 1.0;
            assert!(rel_speed.abs() < 5e-4, "speed vs SIM 06 {rel_speed:e}");
            assert!(
                rel_alt < 0.0 && rel_alt > -0.05,
                "altitude vs SIM 06 {rel_alt:e}"
            );
        }
    }
    println!("case 17 with SIM 06's inputs\n{}", table.join("\n"));
}

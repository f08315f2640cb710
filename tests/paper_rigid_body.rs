//! The paper's vehicle at rigid-body granularity, flown by its flight computer: attitude
//! errors, the trajectory against the point-mass one, the guidance cut-off, navigation, and
//! what perturbation guidance buys.

mod common;

use common::{fly_as, paper_copy, without_normal_force};
use rocketsim::fsw::guidance::ballistic_impact;
use rocketsim::{Fidelity, Flight, Override, Vehicle};

fn rigid(v: &Vehicle, seed: u64) -> Flight {
    let opts = rocketsim::RunOptions {
        fidelity: Fidelity::RigidBody,
        seed,
        ..Default::default()
    };
    rocketsim::simulate(v, &opts).unwrap()
}

fn max_abs(f: &Flight, col: &str, from: f64) -> (f64, f64) {
    f.body_samples(0)
        .filter(|s| s.time_s >= from)
        .map(|s| (s.value(col).unwrap().abs(), s.time_s))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
fn the_computer_holds_the_attitude_within_a_degree_and_cuts_off_near_120_04_s() {
    let f = rigid(&Vehicle::paper().unwrap(), 0);
    assert_eq!(f.outcome, rocketsim::record::Outcome::Completed);
    // After the pitch-over (the program's kick ends at 12 s), through the coast and stage 2.
    for col in ["pitch_error_deg", "yaw_error_deg", "roll_error_deg"] {
        let (e, t) = max_abs(&f, col, 12.0);
        println!("max |{col}| after the pitch-over: {e:.3}° at {t:.2} s");
        assert!(e < 1.0, "{col}: {e}° at {t} s");
    }
    // The coast (stage-1 cut-off to stage-2 thrust): the RCS holds it.
    let coast = f
        .body_samples(0)
        .filter(|s| (62.73..=66.0).contains(&s.time_s))
        .map(|s| s.value("pitch_error_deg").unwrap().abs())
        .fold(0.0, f64::max);
    println!("max |pitch error| in the coast 62.73–66 s: {coast:.3}°");
    assert!(coast < 1.0);
    let cut = f.event("stage2_cutoff").unwrap().time_s;
    println!("guidance cut-off at {cut:.4} s (paper: 120.043 s)");
    assert!((cut - 120.043).abs() < 0.02, "{cut}");
}

/// |Δr|/|r| and |Δv|/|v| of two flights at time t.
fn relative(a: &Flight, b: &Flight, t: f64) -> (f64, f64) {
    let (x, y) = (a.at(0, t).unwrap(), b.at(0, t).unwrap());
    (
        (x.position_m - y.position_m).norm() / y.position_m.norm(),
        (x.velocity_m_s - y.velocity_m_s).norm() / y.velocity_m_s.norm(),
    )
}

#[test]
fn with_the_same_forces_the_rigid_body_flies_within_0_1_percent_of_the_point_mass() {
    // The point-mass model has no normal force; without it the two must agree closely (the
    // rest is the attitude control lag and the lever-arm terms).
    let edits = without_normal_force();
    let e: Vec<(&str, &str, &str)> = Vec::new();
    let (s, path) = paper_copy(&e);
    for (name, text) in &edits {
        s.write(name, text);
    }
    let v = Vehicle::load(&path).unwrap();
    let at = [30.0, 60.0, 90.0, 120.0];
    let pm = fly_as(&v, Fidelity::PointMass, None, &at);
    let rb = fly_as(&v, Fidelity::RigidBody, None, &at);
    for t in at {
        let (dr, dv) = relative(&rb, &pm, t);
        println!(
            "no normal force, t {t:5.1} s: |Δr|/r {:.4} %, |Δv|/v {:.4} %",
            100.0 * dr,
            100.0 * dv
        );
        assert!(dr < 1e-3 && dv < 1e-3, "t {t}: {dr:e} {dv:e}");
    }
    // With the paper's equivalent aerodynamics the normal force of the pitch-over (α ≈ −4.5°
    // at 12.7 kPa around 10 s) moves the trajectory further: reported, and bounded.
    let v = Vehicle::paper().unwrap();
    let pm = fly_as(&v, Fidelity::PointMass, None, &at);
    let rb = fly_as(&v, Fidelity::RigidBody, None, &at);
    for t in at {
        let (dr, dv) = relative(&rb, &pm, t);
        println!(
            "full aerodynamics, t {t:5.1} s: |Δr|/r {:.4} %, |Δv|/v {:.4} %",
            100.0 * dr,
            100.0 * dv
        );
        assert!(dr < 2.5e-3 && dv < 2.5e-3, "t {t}: {dr:e} {dv:e}");
    }
}

fn noiseless() -> Vec<Override> {
    let mut o = Vec::new();
    for imu in ["imu_stage1", "imu_stage2"] {
        for k in [
            "accel_noise_m_s_sqrt_s",
            "gyro_noise_rad_sqrt_s",
            "accel_quantum_m_s",
            "gyro_quantum_rad",
        ] {
            o.push(Override::new(format!("sensors.{imu}.{k}"), 0.0));
        }
    }
    o
}

#[test]
fn noiseless_navigation_stays_within_a_metre_to_cutoff() {
    let v = Vehicle::paper()
        .unwrap()
        .with_overrides(&noiseless())
        .unwrap();
    let f = rigid(&v, 0);
    let mut worst = (0.0f64, 0.0f64, 0.0);
    for s in f.body_samples(0) {
        let g = s.gnc;
        let dr = g.nav_error_m.iter().map(|x| x * x).sum::<f64>().sqrt();
        let dv = g.nav_error_m_s.iter().map(|x| x * x).sum::<f64>().sqrt();
        if dr > worst.0 {
            worst = (dr, dv.max(worst.1), s.time_s);
        }
        worst.1 = worst.1.max(dv);
    }
    println!(
        "noiseless navigation: max |δr| {:.3} m (at {:.1} s), max |δv| {:.4} m/s",
        worst.0, worst.2, worst.1
    );
    assert!(worst.0 < 1.0 && worst.1 < 0.05, "{worst:?}");
}

#[test]
fn accelerometer_noise_grows_the_velocity_error_as_a_random_walk() {
    // Only accelerometer white noise σ (no gyro noise, no quantisation): it does not reach the
    // attitude loop, so every seed flies the same trajectory and the navigation velocity error
    // at T after alignment is the noiseless one plus a random walk of variance σ²T per axis in
    // L (the noise is isotropic, so rotating it to L keeps the variance).
    let sigma = 1e-3;
    let mut o = noiseless();
    o.push(Override::new(
        "sensors.imu_stage1.accel_noise_m_s_sqrt_s",
        sigma,
    ));
    let clean = rigid(
        &Vehicle::paper()
            .unwrap()
            .with_overrides(&noiseless())
            .unwrap(),
        0,
    );
    let noisy_v = Vehicle::paper().unwrap().with_overrides(&o).unwrap();
    let t = 60.0;
    let base = clean.at(0, t).unwrap().gnc.nav_error_m_s;
    let seeds = 12;
    let mut sum = 0.0;
    for seed in 0..seeds {
        let f = rigid(&noisy_v, seed);
        let e = f.at(0, t).unwrap().gnc.nav_error_m_s;
        for k in 0..3 {
            sum += (e[k] - base[k]).powi(2);
        }
    }
    let n = 3.0 * seeds as f64;
    // Navigation starts at −1 s on the pad; the last cycle before 60 s is at 60 s itself.
    let expected = sigma * sigma * (t + 1.0);
    let ratio = sum / n / expected;
    // n squared standard-normal samples: the mean of χ²₁/n has standard deviation √(2/n)
    // (0.24 for n = 36); ±3 of them.
    let tol = 3.0 * (2.0 / n).sqrt();
    println!("velocity random walk: measured/predicted variance = {ratio:.3} (±{tol:.2}, n = {n})");
    assert!((ratio - 1.0).abs() < tol, "{ratio}");
}

#[test]
fn a_half_degree_thrust_misalignment_is_held_at_max_q() {
    // Both fixed core engines misaligned 0.5° in pitch: 2 × 1.07 MN × sin 0.5° × ~12 m ≈ 0.2 MN·m
    // that the boosters' gimbals must take out, worst at max q (37.5 s).
    let o = [
        Override::new("engines.core_1.misalignment_deg", vec![0.5, 0.0]),
        Override::new("engines.core_2.misalignment_deg", vec![0.5, 0.0]),
    ];
    let v = Vehicle::paper().unwrap().with_overrides(&o).unwrap();
    let f = rigid(&v, 0);
    let (e, t) = max_abs(&f, "pitch_error_deg", 12.0);
    let at_q = f
        .body_samples(0)
        .filter(|s| (30.0..=45.0).contains(&s.time_s))
        .map(|s| s.value("pitch_error_deg").unwrap().abs())
        .fold(0.0, f64::max);
    println!("0.5° misalignment: max |pitch error| {e:.3}° at {t:.1} s; around max q {at_q:.3}°");
    assert!(e < 1.0 && at_q < 0.5, "{e} at {t}, {at_q}");
    // The gimbals really did the work: the boosters' mean δz is off centre around max q.
    let g = f
        .gimbals
        .iter()
        .find(|g| (g.time_s - 37.5).abs() < 1e-9)
        .unwrap();
    let boosters: Vec<usize> = (0..f.engines.len())
        .filter(|&i| f.engines[i].starts_with("booster"))
        .collect();
    let mean_dz = boosters.iter().map(|&i| g.actual_rad[i][1]).sum::<f64>() / boosters.len() as f64;
    println!("boosters' mean δz at 37.5 s: {:.3}°", mean_dz.to_degrees());
    assert!(mean_dz.abs().to_degrees() > 0.05);
}

#[test]
fn perturbation_guidance_cuts_the_impact_error_of_a_weak_stage_2_tenfold() {
    // Stage-2 thrust 2 % low (same Isp), point mass: the guided cut-off comes later; compare
    // the impact range of the burnout state with the nominal one, guided and fixed-time.
    let weak: Vec<Override> = (1..=4)
        .map(|k| Override::new(format!("engines.stage2_{k}.thrust_scale"), 0.98))
        .collect();
    let fixed_edit = [(
        "vehicle.toml",
        "when = { guidance_cutoff = true }",
        "at_s = 120.043",
    )];
    let (_s, fixed_path) = paper_copy(&fixed_edit);
    let nominal = Vehicle::paper().unwrap();
    let guided = nominal.with_overrides(&weak).unwrap();
    let fixed = Vehicle::load(&fixed_path)
        .unwrap()
        .with_overrides(&weak)
        .unwrap();
    let range = |v: &Vehicle| {
        let f = fly_as(v, Fidelity::PointMass, None, &[]);
        let cut = f.event("stage2_cutoff").unwrap().time_s;
        let s = f.at(0, cut).unwrap();
        let site = [v.initial.site.lat_rad, v.initial.site.lon_rad];
        let imp =
            ballistic_impact(&v.environment, site, s.position_m, s.velocity_m_s, cut, 0.5).unwrap();
        (cut, imp.range_m)
    };
    let (t0, r0) = range(&nominal);
    let (tg, rg) = range(&guided);
    let (tf, rf) = range(&fixed);
    println!(
        "impact range: nominal {r0:.0} m (cut {t0:.3} s); weak stage 2, guided {:+.1} m (cut {tg:.3} s), fixed time {:+.1} m",
        rg - r0,
        rf - r0
    );
    assert!(
        tg > t0 + 0.1,
        "the weak vehicle must burn longer: {tg} vs {t0}"
    );
    assert!((tf - 120.043).abs() < 1e-9);
    assert!(
        (rf - r0).abs() > 10.0 * (rg - r0).abs(),
        "guided {} m, fixed {} m",
        rg - r0,
        rf - r0
    );
}

#[test]
fn an_imu_at_rest_on_the_pad_reads_normal_gravity_up_and_the_earth_rate() {
    use rocketsim::dynamics::{Dynamics, RigidBody};
    use rocketsim::forces::Config;
    let v = Vehicle::paper().unwrap();
    let cfg = Config::initial(&v);
    let t0 = v.sim.start_s;
    let rb = RigidBody::new(&v, &cfg, t0);
    let s = rb.sensed(&v, &cfg, t0).unwrap();
    let d = &v.imus[0];
    let f = s.specific_force_at(&(v.segments[d.segment].origin_in_stack_m + d.at_m));
    // Somigliana's normal gravity of WGS84 at 30° N (gravitation plus centrifugal): the J2
    // field with the Earth's rotation must give it to the size of the neglected zonal terms
    // (J4 and beyond, ~1e-5 relative).
    let sin2 = 30f64.to_radians().sin().powi(2);
    let gamma = 9.780_325_335_9 * (1.0 + 0.001_931_852_652_41 * sin2)
        / (1.0 - 0.006_694_379_990_13 * sin2).sqrt();
    println!(
        "pad specific force {:.6} m/s² (normal gravity {gamma:.6}); direction {:?}",
        f.norm(),
        f / f.norm()
    );
    assert!((f.norm() - gamma).abs() < 2e-4, "{} vs {gamma}", f.norm());
    // Along the body axis, which stands on the ellipsoid normal: the plumb line of the J2 field
    // leaves the normal by less than 1e-5 rad.
    assert!(f.y.hypot(f.z) / f.norm() < 1e-5, "{f:?}");
    assert!(f.x > 0.0, "the pad pushes up");
    // The gyros see the Earth's rotation, ωe (cos B, sin B, ...) in body axes.
    let w = s.rate_b;
    assert!((w.norm() - 7.292_115e-5).abs() < 1e-15);
    // Body x is up: its rate component is ωe sin B.
    assert!(
        (w.x - 7.292_115e-5 * 30f64.to_radians().sin()).abs() < 1e-12,
        "{w:?}"
    );
    // Through the IMU with its declared (uniform) noise, 1 s of increments: within the
    // uniform bound √3·σ·√T of the truth per axis.
    let mut imu = rocketsim::parts::imu::Imu::new(&d.name, d.errors.clone(), 7);
    for _ in 0..100 {
        imu.sample(0.01, &f, &w);
    }
    let inc = imu.read();
    let bound = 3f64.sqrt() * d.errors.accel_noise_m_s_sqrt_s + d.errors.accel_quantum_m_s;
    assert!(
        (inc.dv_m_s - f).amax() <= bound,
        "{:?} vs {f:?}",
        inc.dv_m_s
    );
    let bound = 3f64.sqrt() * d.errors.gyro_noise_rad_sqrt_s + d.errors.gyro_quantum_rad;
    assert!((inc.dtheta_rad - w).amax() <= bound);
}

#[test]
fn lateral_guidance_takes_out_a_yaw_program_error() {
    // A 0.3° yaw error in the program from stage-2 thrust build-up on pushes the burnout out
    // of the launch plane; lateral guidance steers the yaw on the predicted impact
    // cross-range and must take most of it out.
    let yaw = "# disturbance\ntime_s,yaw_deg\n0,0\n66,0\n66.5,0.3\n200,0.3\n";
    let edits = [(
        "vehicle.toml",
        "pitch_program = \"pitch_program.csv\"",
        "pitch_program = \"pitch_program.csv\"\nyaw_program = \"yaw_program.csv\"",
    )];
    let (s, path) = paper_copy(&edits);
    s.write("yaw_program.csv", yaw);
    let off = [Override::new(
        "computer.guidance.lateral_gains",
        vec![0.0, 0.0],
    )];
    let crossrange = |v: &Vehicle| {
        let f = rigid(v, 0);
        let cut = f.event("stage2_cutoff").unwrap().time_s;
        let s = f.at(0, cut).unwrap();
        let site = [v.initial.site.lat_rad, v.initial.site.lon_rad];
        let imp =
            ballistic_impact(&v.environment, site, s.position_m, s.velocity_m_s, cut, 0.5).unwrap();
        imp.crossrange_m(v.initial.azimuth_rad)
    };
    let nominal = crossrange(&Vehicle::paper().unwrap());
    let disturbed = Vehicle::load(&path).unwrap();
    let guided = crossrange(&disturbed) - nominal;
    let unguided = crossrange(&disturbed.with_overrides(&off).unwrap()) - nominal;
    println!(
        "impact cross-range error of a 0.3° yaw program error: {unguided:+.0} m unguided, {guided:+.0} m with lateral guidance"
    );
    assert!(
        unguided.abs() > 1000.0,
        "the disturbance is real: {unguided}"
    );
    assert!(
        guided.abs() * 5.0 < unguided.abs(),
        "{guided} vs {unguided}"
    );
}

//! The conventions that trapped a new user (issue [T], defect 5): a free start's launch azimuth
//! follows its heading when none is declared, and the incidence of a body shows in `alpha_deg`
//! or `beta_deg` by how it is rolled about its nose, as README's frames table says.

mod common;

use common::{fly, load};

/// A body moving at 100 m/s toward the east and 100 m/s up over a flat, still Earth without
/// gravity or air (a straight line), its nose `attitude` (NED yaw, pitch, roll, degrees);
/// `azimuth` appended to `[initial]` when given.
fn thrown(
    attitude: [f64; 3],
    velocity: [f64; 3],
    azimuth: Option<f64>,
    with_attitude: bool,
) -> String {
    let attitude_line = if with_attitude {
        format!(
            "attitude_ned_deg = [{:?}, {:?}, {:?}]\n",
            attitude[0], attitude[1], attitude[2]
        )
    } else {
        String::new()
    };
    let azimuth_line = azimuth.map_or(String::new(), |a| format!("azimuth_deg = {a:?}\n"));
    format!(
        r#"
[vehicle]
name = "thrown"

[environment]
earth = "flat"
rotation = false
gravity = "none"
atmosphere = "none"

[initial]
kind = "free"
latitude_deg = 0.0
longitude_deg = 0.0
altitude_m = 1000.0
velocity_ned_m_s = [{:?}, {:?}, {:?}]
{attitude_line}{azimuth_line}
[simulation]
dt_s = 0.1
end_s = 10.0

[segments.body]
dry_mass_kg = 10.0
dry_cg_m = [0.0, 0.0, 0.0]
dry_inertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}
"#,
        velocity[0], velocity[1], velocity[2]
    )
}

#[test]
fn a_free_start_without_an_azimuth_flies_downrange_along_its_heading() {
    // Heading 90° (east): the launch frame's x axis is east, so the flight is in its x-y plane,
    // 100 m/s downrange (x) and up (y), nothing across (z). Before the fix the azimuth stayed
    // 0 (north): the same flight went "downrange" along z.
    let east = [0.0, 100.0, -100.0];
    for with_attitude in [true, false] {
        // The yaw of the declared attitude, or else the heading of the velocity.
        let v = load(&thrown([90.0, 45.0, -90.0], east, None, with_attitude));
        assert!((v.initial.azimuth_rad.to_degrees() - 90.0).abs() < 1e-12);
        let f = fly(&v, None, &[10.0]);
        let s = f.at(0, 10.0).unwrap();
        assert!((s.position_m.x - 1000.0).abs() < 1e-9, "{}", s.position_m);
        assert!((s.position_m.y - 1000.0).abs() < 1e-6, "{}", s.position_m);
        assert!(s.position_m.z.abs() < 1e-9, "{}", s.position_m);
        assert!(
            v.summary()
                .contains("azimuth 90.000000° (the free start's heading)")
        );
    }
    // A declared azimuth is kept: north, and the flight goes along +z (east of north, to the
    // right of downrange).
    let v = load(&thrown([90.0, 45.0, -90.0], east, Some(0.0), true));
    let s = fly(&v, None, &[10.0]).at(0, 10.0).unwrap();
    assert!(s.position_m.x.abs() < 1e-9 && (s.position_m.z - 1000.0).abs() < 1e-9);
    // A heading toward the north-west, from the velocity alone: −45°.
    let v = load(&thrown([0.0; 3], [100.0, -100.0, 0.0], None, false));
    assert!((v.initial.azimuth_rad.to_degrees() + 45.0).abs() < 1e-12);
}

#[test]
fn the_incidence_of_a_rolled_body_shows_in_alpha_or_beta_by_its_roll() {
    // The nose 55.22° above the horizon toward the east, moving horizontally east: the
    // incidence is 55.22°, the nose above the velocity. The body axes are x the nose, y the
    // pitch plane, z across (README, "Conventions"): rolled −90° from NED (body y up, as a
    // launch site's vehicle stands) it is all α = +55.22°, β = 0, and the launch-frame roll is
    // 0; rolled 0 (body y level, to the south, as an aircraft's wing) it is all β = +55.22°,
    // α = 0, the launch-frame roll 90° (the issue's trap: `alpha_deg` read 0 at 27° of
    // incidence); rolled +90°, α = −55.22°. α = atan2(−v, u), β = asin(w/V) of the air's velocity
    // relative to the body, in body axes (u, v, w).
    let theta = 55.22;
    for (roll, alpha, beta, launch_roll) in [
        (-90.0, theta, 0.0, 0.0),
        (0.0, 0.0, theta, 90.0),
        (90.0, -theta, 0.0, 180.0),
    ] {
        let v = load(&thrown([90.0, theta, roll], [0.0, 100.0, 0.0], None, true));
        let f = fly(&v, None, &[1.0]);
        let s = f.at(0, 1.0).unwrap();
        let at = format!("roll {roll}°");
        assert!(
            (s.alpha_rad.to_degrees() - alpha).abs() < 1e-9,
            "{at}: α {}",
            s.alpha_rad.to_degrees()
        );
        assert!(
            (s.beta_rad.to_degrees() - beta).abs() < 1e-9,
            "{at}: β {}",
            s.beta_rad.to_degrees()
        );
        let r = s.attitude_rad[2].to_degrees();
        let wrapped = (r - launch_roll + 180.0).rem_euclid(360.0) - 180.0;
        assert!(wrapped.abs() < 1e-9, "{at}: launch-frame roll {r}");
        assert!(
            (s.attitude_rad[0].to_degrees() - theta).abs() < 1e-9,
            "{at}"
        );
    }
}

//! The Earth-relative columns (ground track, north-east-down velocity, vertical speed,
//! flight-path angle, heading) against the geometry they are defined by: the time derivatives
//! of the recorded geodetic position, the geodesic's own distances, and the pad at rest.

mod common;

use rocketsim::env::Geodetic;
use rocketsim::env::constants::{WGS84_A_M, WGS84_E2};
use rocketsim::{Fidelity, Vehicle};

/// Meridian and prime-vertical radii of curvature of WGS84 at latitude `lat` (rad), m.
fn radii(lat: f64) -> (f64, f64) {
    let w = (1.0 - WGS84_E2 * lat.sin().powi(2)).sqrt();
    (WGS84_A_M * (1.0 - WGS84_E2) / w.powi(3), WGS84_A_M / w)
}

#[test]
fn the_earth_relative_velocity_is_the_rate_of_the_geodetic_position() {
    // On the ellipsoid: dh/dt = −v_down, dφ/dt = v_north/(M + h), dλ/dt = v_east/((N + h) cos φ).
    // A central difference of the recorded lat/lon/alt over ±0.1 s is exact to the third
    // derivative's h²/6: below 0.02 m/s for the paper's accelerations (its thrust changes
    // smoothly between events, which are kept away from the compared rows).
    for fidelity in [Fidelity::PointMass, Fidelity::RigidBody] {
        let f = common::fly_as(&Vehicle::paper().unwrap(), fidelity, None, &[]);
        let rows: Vec<_> = f.body_samples(0).collect();
        let event_near = |t: f64| f.events.iter().any(|e| (e.time_s - t).abs() < 0.3);
        let mut compared = 0;
        for w in rows.windows(3) {
            let (a, b, c) = (w[0], w[1], w[2]);
            let h = c.time_s - a.time_s;
            if (h - 0.2).abs() > 1e-9 || event_near(b.time_s) || b.time_s < 1.0 {
                continue;
            }
            let (m, n) = radii(b.lat_rad);
            let dh = (c.alt_m - a.alt_m) / h;
            let dlat = (c.lat_rad - a.lat_rad) / h;
            let dlon = (c.lon_rad - a.lon_rad) / h;
            let v = b.velocity_ned_m_s;
            let tol = 0.02 + 1e-5 * v.norm();
            assert!(
                (dh + v.z).abs() < tol,
                "{fidelity:?} t {}: {dh} {}",
                b.time_s,
                v.z
            );
            assert!(
                (dlat * (m + b.alt_m) - v.x).abs() < tol,
                "{fidelity:?} t {}",
                b.time_s
            );
            assert!(
                (dlon * (n + b.alt_m) * b.lat_rad.cos() - v.y).abs() < tol,
                "{fidelity:?} t {}",
                b.time_s
            );
            assert_eq!(b.vertical_speed_m_s(), -v.z);
            let fpa = b.flight_path_angle_rad();
            assert!((fpa.sin() * v.norm() + v.z).abs() < 1e-9);
            let hdg = b.heading_rad();
            assert!((0.0..std::f64::consts::TAU).contains(&hdg));
            assert!((hdg.cos() * v.xy().norm() - v.x).abs() < 1e-9);
            compared += 1;
        }
        assert!(compared > 1000, "{compared}");
    }
}

#[test]
fn on_the_pad_the_vehicle_is_at_rest_relative_to_the_earth() {
    // Held down from −1 s to lift-off, the inertial velocity is the pad's (ω × R, hundreds of
    // m/s), the Earth-relative one zero, and its direction undefined.
    let f = common::fly(&Vehicle::paper().unwrap(), None, &[]);
    let s = f.body_samples(0).next().unwrap();
    assert!(s.time_s < 0.0 && s.velocity_m_s.norm() > 300.0);
    assert!(s.velocity_ned_m_s.norm() < 1e-6, "{}", s.velocity_ned_m_s);
    assert!(s.ground_range_m.abs() < 1e-3 && s.cross_range_m.abs() < 1e-3);
    let v = s.values();
    let col = |c: &str| {
        v[rocketsim::record::Sample::COLUMNS
            .iter()
            .position(|x| *x == c)
            .unwrap()]
    };
    assert!(col("heading_deg").is_nan() && col("flight_path_angle_deg").is_nan());
    assert_eq!(col("vertical_speed_m_s").to_bits(), 0.0f64.to_bits());
}

#[test]
fn ground_and_cross_range_are_the_geodesic_distance_and_the_offset_from_the_launch_azimuth() {
    use geographiclib_rs::{DirectGeodesic, Geodesic};
    let v = Vehicle::paper().unwrap();
    let env = &v.environment;
    let site = env.frame.site();
    let az = env.frame.azimuth_rad().to_degrees();
    let g = Geodesic::wgs84();
    let at = |bearing_deg: f64, d_m: f64| {
        let (lat, lon, _): (f64, f64, f64) =
            g.direct(site.lat_deg(), site.lon_deg(), bearing_deg, d_m);
        env.ground_track(&Geodetic::from_deg(lat, lon, 1e5))
    };
    for d in [1.0f64, 1e3, 1e5, 1e6, 3e6] {
        // Downrange along the azimuth: no cross range.
        let (r, x) = at(az, d);
        assert!((r - d).abs() < 1e-6 * d.max(1.0), "{d}: {r}");
        assert!(x.abs() < 1e-6 * d.max(1.0), "{d}: {x}");
        // Square to the azimuth, on the right and on the left: the whole distance is cross
        // range (a geodesic and a great circle agree to the flattening's order, 1/298).
        let (r, x) = at(az + 90.0, d);
        assert!((r - d).abs() < 1e-6 * d.max(1.0));
        assert!((x - d).abs() < 4e-3 * d, "{d}: {x}");
        let (_, x) = at(az - 90.0, d);
        assert!((x + d).abs() < 4e-3 * d, "{d}: {x}");
        // Behind the pad: the range is still a distance (positive), no cross range.
        let (r, x) = at(az + 180.0, d);
        assert!((r - d).abs() < 1e-6 * d.max(1.0) && x.abs() < 1e-6 * d.max(1.0));
    }
}

#[test]
fn the_paper_vehicle_flies_downrange_along_its_azimuth() {
    // Its guidance steers along the launch azimuth: at second-stage cut-off the ground range
    // is a hundred kilometres (104.7 km at 120.04 s), the cross range (the Earth turning under
    // the trajectory included) below 1 % of it, and the heading the azimuth's within 1°.
    let v = Vehicle::paper().unwrap();
    let az = v.environment.frame.azimuth_rad();
    let f = common::fly_as(&v, Fidelity::RigidBody, None, &[]);
    let cut = f
        .events
        .iter()
        .find(|e| e.name == "stage2_cutoff")
        .unwrap()
        .time_s;
    let s = f.at(0, cut).unwrap();
    assert!(s.ground_range_m > 9e4, "{}", s.ground_range_m);
    assert!(
        s.cross_range_m.abs() < 0.01 * s.ground_range_m,
        "{}",
        s.cross_range_m
    );
    let dh = (s.heading_rad() - az + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    assert!(dh.abs() < 1f64.to_radians(), "{}", dh.to_degrees());
}

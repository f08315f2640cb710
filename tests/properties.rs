//! Property tests: the frame transforms of `env` (WGS84 geodetic ↔ ECEF, ECEF ↔ launch frame)
//! are inverse to rounding and the launch frame's rotations are proper rotations, and
//! `CsvTable::parse` refuses or accepts any text without panicking.
//!
//! Tolerances are set well above the rounding of the arithmetic and far below anything that
//! matters physically. Positions here are up to ~1.4e7 m from the Earth's centre, where one
//! ulp is ~2e-9 m; a round trip takes a few tens of roundings, i.e. ~1e-8 m, so 1e-6 m leaves
//! a factor 100. An angle error of 1e-12 rad is 7 µm at 7e6 m, the same scale as the height
//! tolerance (an ulp of an angle near 1 rad is ~1e-16 rad). Rotation matrices have entries of
//! order 1, so their orthonormality is checked to 1e-14 (~50 ulps).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use proptest::prelude::*;
use rocketsim::env::{Epoch, Geodetic, LaunchFrame};
use rocketsim::na::{Matrix3, Vector3};
use rocketsim::table::{CsvTable, Outside};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// geodetic → ECEF → geodetic returns the point, poles and equator included.
    #[test]
    fn geodetic_ecef_geodetic_round_trip(
        lat_deg in prop_oneof![
            8 => -90.0f64..=90.0,
            1 => prop::sample::select(vec![-90.0, -89.999_999, 0.0, 89.999_999, 90.0]),
        ],
        lon_deg in prop_oneof![
            8 => -180.0f64..=180.0,
            1 => prop::sample::select(vec![-180.0, -90.0, 0.0, 90.0, 180.0]),
        ],
        alt_m in prop_oneof![
            8 => -5_000.0f64..=1_000_000.0,
            1 => prop::sample::select(vec![-5_000.0, 0.0, 1_000_000.0]),
        ],
    ) {
        let g = Geodetic::from_deg(lat_deg, lon_deg, alt_m);
        let back = Geodetic::from_ecef(&g.to_ecef());
        prop_assert!((back.lat_rad - g.lat_rad).abs() < 1e-12, "lat {} → {}", g.lat_rad, back.lat_rad);
        prop_assert!((-FRAC_PI_2..=FRAC_PI_2).contains(&back.lat_rad));
        prop_assert!(-PI <= back.lon_rad && back.lon_rad <= PI);
        // Longitude: compared modulo 2π, and weighted by cos(lat) — it is the east-west
        // distance that must be small; at a pole every longitude is the same point.
        let dlon = (back.lon_rad - g.lon_rad + PI).rem_euclid(TAU) - PI;
        prop_assert!((dlon * g.lat_rad.cos()).abs() < 1e-12, "lon {} → {}", g.lon_rad, back.lon_rad);
        prop_assert!((back.alt_m - alt_m).abs() < 1e-6, "alt {} → {}", alt_m, back.alt_m);
        // And the point itself comes back.
        prop_assert!((back.to_ecef() - g.to_ecef()).norm() < 1e-6);
    }

    /// L → ECEF → L and ECEF → L → ECEF return the position, at any site, azimuth, epoch
    /// and time, with the Earth turning or held still.
    #[test]
    fn launch_frame_position_round_trip(
        frame in launch_frame(),
        t in -1.0e5f64..1.0e6,
        r in vec3(5.0e6),
        p in vec3(1.0e7),
    ) {
        let back = frame.from_ecef(&frame.to_ecef(&r, t), t);
        prop_assert!((back - r).norm() < 1e-6, "{r} → {back}");
        let again = frame.to_ecef(&frame.from_ecef(&p, t), t);
        prop_assert!((again - p).norm() < 1e-6, "{p} → {again}");
    }

    /// Inertial velocity in L ↔ Earth-relative velocity in ECEF components: the two maps
    /// are inverse, and the ECEF velocity is the time derivative of the ECEF position of the
    /// moving point (central difference, step 0.01 s: rounding of ~1e7 m positions over
    /// 0.02 s is ~1e-7 m/s and the truncation error ~1e-10 m/s, so 1e-5 m/s is loose).
    #[test]
    fn launch_frame_velocity_round_trip(
        frame in launch_frame(),
        t in -1.0e5f64..1.0e6,
        r in vec3(5.0e6),
        v in vec3(1.0e4),
    ) {
        let c = frame.l_to_ecef(t);
        let v_ecef = c * frame.earth_relative_velocity(&r, &v);
        let back = c.transpose() * v_ecef + frame.earth_rate().cross(&(frame.r0() + r));
        prop_assert!((back - v).norm() < 1e-9, "{v} → {back}");
        let h = 0.01;
        let fd = (frame.to_ecef(&(r + v * h), t + h) - frame.to_ecef(&(r - v * h), t - h))
            / (2.0 * h);
        prop_assert!((fd - v_ecef).norm() < 1e-5, "d/dt ECEF {fd} vs {v_ecef}");
    }

    /// The launch frame's rotations (to ECEF at any time, to ECI, and the local NED axes in
    /// L) are orthonormal with determinant +1, and L's y axis is the site's geodetic up.
    #[test]
    fn launch_frame_rotations_are_proper(
        frame in launch_frame(),
        t in -1.0e5f64..1.0e6,
        r in vec3(5.0e5),
    ) {
        for (what, m) in [
            ("L→ECEF", frame.l_to_ecef(t)),
            ("L→ECI", frame.l_to_eci()),
            ("NED in L", frame.ned_in_l(&r, t)),
        ] {
            prop_assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14, "{what}: {m}");
            prop_assert!((m.determinant() - 1.0).abs() < 1e-14, "{what}: det {}", m.determinant());
        }
        let up = frame.site().enu_to_ecef().column(2).into_owned();
        prop_assert!((frame.l_to_ecef(0.0) * Vector3::y() - up).norm() < 1e-14);
        prop_assert!((frame.pole().norm() - 1.0).abs() < 1e-14);
    }

    /// Any text: parsed or refused, never a panic; what parses is a full, finite table.
    #[test]
    fn csv_parse_of_any_string_never_panics(text in any::<String>()) {
        check_csv(&text)?;
    }

    /// "Almost CSV": numbers, NaN, infinities, commas, newlines, quotes, comments, headers.
    #[test]
    fn csv_parse_of_almost_csv_never_panics(
        tokens in prop::collection::vec(
            prop::sample::select(vec![
                "0", "1", "-2.5", "1e3", "1e309", "-0", "NaN", "nan", "inf", "-inf", "0x10",
                ",", ",", ",", "\n", "\n", "\n", "\r\n", "\r", "#", "# comment\n", "\"", "\"\"",
                " ", "\t", "t_s", "v_m", "time_s", "thrust_vac_N", "t_s,v_m\n", "mach,ca\n",
                "", "é", "\u{feff}",
            ]),
            0..60,
        ),
    ) {
        check_csv(&tokens.concat())?;
    }
}

proptest! {
    /// The table reader (one csv-core parser per thread) splits records, and numbers their
    /// lines, as the csv crate's reader does: the header, every row's trimmed fields and
    /// the line of each row, and a row of the wrong length refused at the line the csv
    /// crate gives it.
    #[test]
    fn csv_tables_read_as_the_csv_crate_reads_them(
        tokens in prop::collection::vec(
            prop::sample::select(vec![
                "0", "1", "-2.5", "1e3", ",", ",", ",", "\n", "\n", "\n", "\r\n", "\r", "\n\n",
                "# comment\n", "\"1\"", "\"a,b\"", " ", "\t", "\u{feff}",
            ]),
            0..50,
        ),
    ) {
        let text = format!("t_s,v_m\n{}", tokens.concat());
        let mut reference = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .flexible(true)
            .has_headers(false)
            .from_reader(text.as_bytes());
        let rows: Vec<(usize, Vec<String>)> = reference
            .records()
            .map(|r| {
                let r = r.unwrap();
                let line = r.position().unwrap().line() as usize;
                (line, r.iter().map(|f| f.trim().to_string()).collect())
            })
            .collect();
        prop_assert_eq!(&rows[0].1, &vec!["t_s".to_string(), "v_m".to_string()]);
        let data = &rows[1..];
        match CsvTable::parse("p.csv", &text) {
            Ok(t) => {
                prop_assert_eq!(t.lines.len(), data.len());
                for (k, (line, fields)) in data.iter().enumerate() {
                    prop_assert_eq!(t.lines[k], *line);
                    for (c, f) in fields.iter().enumerate() {
                        prop_assert_eq!(t.columns[c][k], f.parse::<f64>().unwrap());
                    }
                }
            }
            Err(e) => {
                // The first row the csv crate reads that is not two numbers is the one refused.
                let bad = data.iter().find(|(_, f)| {
                    f.len() != 2 || f.iter().any(|x| x.parse::<f64>().map_or(true, |v| !v.is_finite()))
                });
                match bad {
                    Some((line, _)) => prop_assert_eq!(e.line, Some(*line), "{}", e),
                    None => prop_assert!(data.is_empty(), "refused: {}", e),
                }
            }
        }
    }
}

/// Parses `text`; if it parses, checks the table's shape and evaluates 1-D tables over its
/// first two columns with both `Outside` modes.
fn check_csv(text: &str) -> Result<(), TestCaseError> {
    let Ok(table) = CsvTable::parse("prop.csv", text) else {
        return Ok(());
    };
    prop_assert!(!table.headers.is_empty());
    prop_assert_eq!(table.columns.len(), table.headers.len());
    for c in &table.columns {
        prop_assert_eq!(c.len(), table.lines.len());
        prop_assert!(c.iter().all(|v| v.is_finite()));
    }
    let x = &table.headers[0];
    let y = table.headers.get(1).unwrap_or(x);
    for outside in [Outside::Clamp, Outside::Error] {
        if let Ok(t) = table.table1(x, y, outside) {
            let (lo, hi) = t.range();
            for at in [
                lo,
                hi,
                0.5 * (lo + hi),
                lo - 1.0,
                hi + 1.0,
                f64::NAN,
                f64::INFINITY,
            ] {
                let _ = t.eval(at);
                let _ = t.eval_clamped(at);
            }
        }
    }
    Ok(())
}

fn vec3(half: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-half..half, -half..half, -half..half).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// A launch frame at a random site (poles included), azimuth and epoch, the Earth turning
/// or still.
fn launch_frame() -> impl Strategy<Value = LaunchFrame> {
    (
        -90.0f64..=90.0,
        -180.0f64..=180.0,
        -500.0f64..5_000.0,
        0.0f64..TAU,
        (
            1990i32..2100,
            1u32..=12,
            1u32..=28,
            0u32..24,
            0u32..60,
            0.0f64..60.0,
        ),
        any::<bool>(),
    )
        .prop_map(|(lat, lon, alt, az, (y, mo, d, h, mi, s), rotates)| {
            let epoch = Epoch::from_calendar(y, mo, d, h, mi, s).expect("valid calendar fields");
            LaunchFrame::new(Geodetic::from_deg(lat, lon, alt), az, epoch, rotates)
        })
}

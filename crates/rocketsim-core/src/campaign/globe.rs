//! A campaign's impacts for the range: every run's impact points and their 3-sigma dispersion
//! ellipses, as KML (Google Earth) and CZML (Cesium).

use std::fmt::Write;

use serde_json::{Value, json};

use super::summary::Ellipse;
use crate::env::Geodetic;

/// One kind of impact point of a campaign (the vehicle's vacuum impact point, a spent body's
/// impact): each run's point and the points' ellipse.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactSet {
    /// What came down.
    pub name: String,
    /// Per run that has one: (run, latitude deg, longitude deg).
    pub points: Vec<(u64, f64, f64)>,
    /// The 3-sigma ellipse, when there are two points or more.
    pub ellipse: Option<Ellipse>,
}

/// Vertices (latitude, longitude, degrees) of an ellipse, closed (the first repeated last):
/// the points a·cos θ along the major axis and b·sin θ across it, in the north-east plane of
/// the mean sphere at its centre (the plane [`super::impact_ellipse`] measures in).
pub fn ellipse_outline(e: &Ellipse, vertices: usize) -> Vec<(f64, f64)> {
    let r = crate::fsw::guidance::MEAN_EARTH_RADIUS_M;
    let (sb, cb) = e.major_bearing_deg.to_radians().sin_cos();
    let lat0 = e.mean_lat_deg.to_radians();
    let mut out: Vec<(f64, f64)> = (0..vertices)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / vertices as f64;
            let (a, b) = (e.semi_major_m * th.cos(), e.semi_minor_m * th.sin());
            let north = a * cb - b * sb;
            let east = a * sb + b * cb;
            (
                e.mean_lat_deg + (north / r).to_degrees(),
                e.mean_lon_deg + (east / (r * lat0.cos())).to_degrees(),
            )
        })
        .collect();
    if let Some(&first) = out.first() {
        out.push(first);
    }
    out
}

const OUTLINE_VERTICES: usize = 72;

/// The impacts as KML: a folder per kind with a placemark per run and the ellipse as a
/// polygon on the ground (`ground_alt_m` above the ellipsoid, `absolute`).
pub fn impacts_kml(name: &str, sets: &[ImpactSet], ground_alt_m: f64) -> String {
    let mut k = String::new();
    let _ = writeln!(
        k,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2">
<Document>
<name>{}</name>
<description>rocketsim campaign impacts: each run's impact point and the 3-sigma dispersion ellipse of each kind. Heights are above the WGS84 ellipsoid (no geoid model).</description>
<Style id="ellipse"><LineStyle><color>ff0000ff</color><width>2</width></LineStyle><PolyStyle><color>400000ff</color></PolyStyle></Style>"#,
        crate::record::xml_text(name)
    );
    for s in sets {
        let _ = writeln!(
            k,
            "<Folder><name>{}</name>",
            crate::record::xml_text(&s.name)
        );
        for (run, lat, lon) in &s.points {
            let _ = writeln!(
                k,
                "<Placemark><name>run {run}</name><Point><altitudeMode>absolute</altitudeMode><coordinates>{lon:.9},{lat:.9},{ground_alt_m:.3}</coordinates></Point></Placemark>"
            );
        }
        if let Some(e) = &s.ellipse {
            let _ = writeln!(
                k,
                "<Placemark><name>3-sigma ellipse</name><description>{}</description><styleUrl>#ellipse</styleUrl><Polygon><altitudeMode>absolute</altitudeMode><outerBoundaryIs><LinearRing><coordinates>",
                crate::record::xml_text(&format!(
                    "n = {}, semi-axes {:.0} m x {:.0} m, major axis at {:.1} deg from north",
                    e.n, e.semi_major_m, e.semi_minor_m, e.major_bearing_deg
                ))
            );
            for (lat, lon) in ellipse_outline(e, OUTLINE_VERTICES) {
                let _ = writeln!(k, "{lon:.9},{lat:.9},{ground_alt_m:.3}");
            }
            k.push_str("</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>\n");
        }
        k.push_str("</Folder>\n");
    }
    k.push_str("</Document>\n</kml>\n");
    k
}

/// The impacts as CZML: the document packet, a point per run and kind, and each ellipse as a
/// polygon on the ground.
pub fn impacts_czml(name: &str, sets: &[ImpactSet], ground_alt_m: f64) -> String {
    // Each packet is written out as it is made: a tree of every packet at once was most of a
    // 10 000-run campaign's peak memory (about 1 KB a point).
    let mut out = String::from("[");
    let mut push = |packet: Value| {
        if out.len() > 1 {
            out.push(',');
        }
        out.push_str(&packet.to_string());
    };
    push(json!({"id": "document", "name": name, "version": "1.0"}));
    for s in sets {
        for (run, lat, lon) in &s.points {
            let p = Geodetic::from_deg(*lat, *lon, ground_alt_m).to_ecef();
            push(json!({
                "id": format!("{}/run-{run}", s.name),
                "name": format!("{}: run {run}", s.name),
                "position": {"cartesian": [p.x, p.y, p.z]},
                "point": {"pixelSize": 6, "color": {"rgba": [255, 0, 0, 255]}},
            }));
        }
        if let Some(e) = &s.ellipse {
            let positions: Vec<f64> = ellipse_outline(e, OUTLINE_VERTICES)
                .into_iter()
                .flat_map(|(lat, lon)| [lon, lat, ground_alt_m])
                .collect();
            push(json!({
                "id": format!("{}/ellipse", s.name),
                "name": format!("{}: 3-sigma ellipse", s.name),
                "description": format!(
                    "n = {}, semi-axes {:.0} m x {:.0} m, major axis at {:.1} deg from north",
                    e.n, e.semi_major_m, e.semi_minor_m, e.major_bearing_deg
                ),
                "polygon": {
                    "positions": {"cartographicDegrees": positions},
                    "material": {"solidColor": {"color": {"rgba": [255, 0, 0, 64]}}},
                    "outline": true,
                    "outlineColor": {"rgba": [255, 0, 0, 255]},
                },
            }));
        }
    }
    out.push(']');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_outline_is_the_ellipse_of_its_axes() {
        let e = Ellipse {
            n: 10,
            mean_lat_deg: 31.0,
            mean_lon_deg: 121.0,
            semi_major_m: 3000.0,
            semi_minor_m: 1000.0,
            major_bearing_deg: 60.0,
        };
        let r = crate::fsw::guidance::MEAN_EARTH_RADIUS_M;
        let pts = ellipse_outline(&e, 36);
        assert_eq!(pts.first(), pts.last());
        let (sb, cb) = 60f64.to_radians().sin_cos();
        for (lat, lon) in pts {
            let north = (lat - 31.0).to_radians() * r;
            let east = (lon - 121.0).to_radians() * r * 31f64.to_radians().cos();
            // Along and across the major axis: on (x/a)² + (y/b)² = 1.
            let along = north * cb + east * sb;
            let across = -north * sb + east * cb;
            let q = (along / 3000.0).powi(2) + (across / 1000.0).powi(2);
            assert!((q - 1.0).abs() < 1e-9, "{q}");
        }
    }
}

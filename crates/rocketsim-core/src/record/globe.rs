//! The range's view of a flight: CZML for Cesium and KML for Google Earth, each body's path
//! over the Earth with its events and impacts.
//!
//! Positions are the recorded geodetic latitude, longitude and height above the WGS84
//! ellipsoid, turned into Earth-fixed (ECEF) coordinates where a format wants them. Times are
//! UTC: the vehicle's `initial.epoch` (lift-off) plus the flight time, leap seconds not counted
//! inside a flight.

use std::fmt::Write;

use serde_json::{Value, json};

use super::{Flight, Sample};
use crate::env::{Epoch, Geodetic};
use crate::model::Vehicle;
use crate::na::{Matrix3, Rotation3, UnitQuaternion};

/// UTC `seconds` after `epoch`, ISO 8601 with microseconds (`2025-06-01T12:00:00.000000Z`).
pub fn iso8601(epoch: &Epoch, seconds: f64) -> String {
    let (y, mo, d, h, mi, s) = epoch.calendar();
    // The offset in whole microseconds: a flight's times are multiples of its nanosecond grid,
    // and a globe's clock needs no finer.
    let micros = ((s + seconds) * 1e6).round() as i64;
    let t = epoch_minute(epoch)
        .and_then(|start| start.checked_add_signed(chrono::TimeDelta::microseconds(micros)));
    match t {
        Some(t) => t.format("%Y-%m-%dT%H:%M:%S%.6fZ").to_string(),
        // Outside chrono's ±262 000 years: no flight gets there from a valid epoch.
        None => format!("{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:00Z"),
    }
}

/// The start of the epoch's minute (UTC), to which a time's seconds are added; `None` only
/// outside chrono's ±262 000 years.
pub(crate) fn epoch_minute(epoch: &Epoch) -> Option<chrono::NaiveDateTime> {
    let (y, mo, d, h, mi, _) = epoch.calendar();
    chrono::NaiveDate::from_ymd_opt(y, mo, d).and_then(|day| day.and_hms_opt(h, mi, 0))
}

/// Longitude, latitude (degrees, to 1e-9: 0.1 mm) and height above the ellipsoid (m, to
/// 1 mm), separated by `sep` (`,` in `<coordinates>`, a space in `<gx:coord>`).
fn kml_coordinates([lon_deg, lat_deg, alt_m]: [f64; 3], sep: &str) -> String {
    format!("{lon_deg:.9}{sep}{lat_deg:.9}{sep}{alt_m:.3}")
}

/// A sample's KML position: longitude, latitude (degrees), height (m).
fn kml_position(s: &Sample) -> [f64; 3] {
    [s.lon_rad.to_degrees(), s.lat_rad.to_degrees(), s.alt_m]
}

/// The ECEF position of a sample, m.
fn ecef(s: &Sample) -> crate::na::Vector3<f64> {
    Geodetic {
        lat_rad: s.lat_rad,
        lon_rad: s.lon_rad,
        alt_m: s.alt_m,
    }
    .to_ecef()
}

/// The body's attitude as a rotation from body axes to ECEF axes at the sample: body → L (the
/// recorded quaternion), L → NED at its position, NED → ECEF at its latitude and longitude.
fn orientation_ecef(v: &Vehicle, s: &Sample) -> UnitQuaternion<f64> {
    let [w, x, y, z] = s.quaternion_l_to_b;
    let q = UnitQuaternion::from_quaternion(crate::na::Quaternion::new(w, x, y, z));
    let ned_in_l = v.environment.ned_at(&s.position_m, s.time_s);
    let (sl, cl) = s.lat_rad.sin_cos();
    let (so, co) = s.lon_rad.sin_cos();
    // Columns: north, east, down in ECEF.
    let ned_in_ecef = Matrix3::new(
        -sl * co,
        -so,
        -cl * co,
        -sl * so,
        co,
        -cl * so,
        cl,
        0.0,
        -sl,
    );
    let body_to_ecef = ned_in_ecef * ned_in_l.transpose() * q.to_rotation_matrix().matrix();
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(body_to_ecef))
}

impl Flight {
    /// The flight as a CZML document (Cesium): the document packet with the flight's clock;
    /// per body its time-tagged ECEF path (`position`, `referenceFrame` FIXED) and attitude
    /// (`orientation`, the rotation from body axes, x toward the nose, to ECEF); each event as
    /// a labelled point where the vehicle proper was; each impact as a point on the ground.
    pub fn czml(&self, v: &Vehicle) -> String {
        let epoch = v.initial.epoch;
        let proper: Vec<&Sample> = self.body_samples(0).collect();
        let (Some(first), Some(last)) = (proper.first(), proper.last()) else {
            return Value::Array(vec![]).to_string();
        };
        let t0 = first.time_s;
        // The spent bodies may fly on after the vehicle proper's last record.
        let t_end = self
            .samples
            .iter()
            .map(|s| s.time_s)
            .fold(last.time_s, f64::max);
        let start = iso8601(&epoch, t0);
        let end = iso8601(&epoch, t_end);
        let mut packets = vec![json!({
            "id": "document",
            "name": self.vehicle,
            "version": "1.0",
            "clock": {
                "interval": format!("{start}/{end}"),
                "currentTime": start,
                "multiplier": 10,
                "range": "CLAMPED",
                "step": "SYSTEM_CLOCK_MULTIPLIER",
            },
        })];
        for (b, name) in self.bodies.iter().enumerate() {
            let rows: Vec<&Sample> = self.body_samples(b).collect();
            let (Some(a), Some(z)) = (rows.first(), rows.last()) else {
                continue;
            };
            let mut position = Vec::with_capacity(rows.len() * 4);
            let mut orientation = Vec::with_capacity(rows.len() * 5);
            for s in &rows {
                // At an event the record keeps the state before and after at one time: a
                // time-tagged value has one value per time, the state after.
                if position.len() >= 4 && position[position.len() - 4] == s.time_s - t0 {
                    position.truncate(position.len() - 4);
                    orientation.truncate(orientation.len() - 5);
                }
                let p = ecef(s);
                position.extend([s.time_s - t0, p.x, p.y, p.z]);
                let q = orientation_ecef(v, s);
                orientation.extend([s.time_s - t0, q.i, q.j, q.k, q.w]);
            }
            let color = if b == 0 {
                [255, 255, 255, 255]
            } else {
                [255, 165, 0, 255]
            };
            packets.push(json!({
                "id": format!("body/{name}"),
                "name": name,
                "availability": format!("{}/{}", iso8601(&epoch, a.time_s), iso8601(&epoch, z.time_s)),
                "position": {
                    "epoch": start,
                    "referenceFrame": "FIXED",
                    "interpolationAlgorithm": "LAGRANGE",
                    "interpolationDegree": 1,
                    "cartesian": position,
                },
                "orientation": {
                    "epoch": start,
                    "unitQuaternion": orientation,
                },
                "path": {
                    "material": {"solidColor": {"color": {"rgba": color}}},
                    "width": 2,
                    "leadTime": 0,
                    "trailTime": 1e9,
                    "resolution": 1,
                },
                "point": {"pixelSize": 6, "color": {"rgba": color}},
            }));
        }
        for (k, e) in self.events.iter().enumerate() {
            let Some(s) = self.at(0, e.time_s) else {
                continue;
            };
            let p = ecef(&s);
            packets.push(json!({
                "id": format!("event/{k}/{}", e.name),
                "name": e.name,
                "description": e.cause,
                "availability": format!("{}/{end}", iso8601(&epoch, e.time_s)),
                "position": {"cartesian": [p.x, p.y, p.z]},
                "point": {"pixelSize": 8, "color": {"rgba": [0, 255, 255, 255]}},
                "label": {"text": e.name, "pixelOffset": {"cartesian2": [10, 0]}},
            }));
        }
        for i in &self.impacts {
            let g = Geodetic::from_deg(i.lat_deg, i.lon_deg, v.initial.ground_alt_m).to_ecef();
            packets.push(json!({
                "id": format!("impact/{}", i.body),
                "name": format!("{} impact", i.body),
                "description": format!("{:.1} m/s at {:.3} s", i.speed_m_s, i.time_s),
                "availability": format!("{}/{end}", iso8601(&epoch, i.time_s)),
                "position": {"cartesian": [g.x, g.y, g.z]},
                "point": {"pixelSize": 10, "color": {"rgba": [255, 0, 0, 255]}},
                "label": {"text": format!("{} impact", i.body), "pixelOffset": {"cartesian2": [10, 0]}},
            }));
        }
        Value::Array(packets).to_string()
    }

    /// The flight as a KML document (Google Earth): per body a placemark with its path as a
    /// LineString and a time-tagged `gx:Track`, altitudes `absolute` (written as the height
    /// above the WGS84 ellipsoid: no geoid, as the file says); placemarks for the events
    /// (where the vehicle proper was) and the impacts.
    pub fn kml(&self, v: &Vehicle) -> String {
        let epoch = v.initial.epoch;
        let mut k = String::new();
        let _ = write!(
            k,
            r#"<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2" xmlns:gx="http://www.google.com/kml/ext/2.2">
<Document>
<name>{}</name>
<description>rocketsim {} flight. Altitudes are heights above the WGS84 ellipsoid (no geoid model): KML's "absolute" means above mean sea level, so the paths sit higher or lower than the terrain by the local geoid undulation (tens of metres).</description>
<Style id="vehicle"><LineStyle><color>ffffffff</color><width>2</width></LineStyle></Style>
<Style id="spent"><LineStyle><color>ff00a5ff</color><width>2</width></LineStyle></Style>
"#,
            xml_text(&self.vehicle),
            self.fidelity.name()
        );
        for (b, name) in self.bodies.iter().enumerate() {
            let rows: Vec<&Sample> = self.body_samples(b).collect();
            if rows.is_empty() {
                continue;
            }
            let style = if b == 0 { "vehicle" } else { "spent" };
            let _ = write!(
                k,
                "<Folder><name>{0}</name>\n<Placemark><name>{0} path</name><styleUrl>#{style}</styleUrl>\n<LineString><altitudeMode>absolute</altitudeMode><coordinates>\n",
                xml_text(name)
            );
            for s in &rows {
                let _ = writeln!(k, "{}", kml_coordinates(kml_position(s), ","));
            }
            let _ = write!(
                k,
                "</coordinates></LineString></Placemark>\n<Placemark><name>{} track</name><styleUrl>#{style}</styleUrl>\n<gx:Track><altitudeMode>absolute</altitudeMode>\n",
                xml_text(name)
            );
            for s in &rows {
                let _ = writeln!(k, "<when>{}</when>", iso8601(&epoch, s.time_s));
            }
            for s in &rows {
                let _ = writeln!(
                    k,
                    "<gx:coord>{}</gx:coord>",
                    kml_coordinates(kml_position(s), " ")
                );
            }
            k.push_str("</gx:Track></Placemark>\n</Folder>\n");
        }
        k.push_str("<Folder><name>events</name>\n");
        for e in &self.events {
            let Some(s) = self.at(0, e.time_s) else {
                continue;
            };
            point_placemark(
                &mut k,
                &e.name,
                &format!("t = {:.6} s: {}", e.time_s, e.cause),
                &iso8601(&epoch, e.time_s),
                kml_position(&s),
            );
        }
        k.push_str("</Folder>\n<Folder><name>impacts</name>\n");
        for i in &self.impacts {
            point_placemark(
                &mut k,
                &format!("{} impact", i.body),
                &format!("t = {:.6} s, {:.1} m/s", i.time_s, i.speed_m_s),
                &iso8601(&epoch, i.time_s),
                [i.lon_deg, i.lat_deg, v.initial.ground_alt_m],
            );
        }
        k.push_str("</Folder>\n</Document>\n</kml>\n");
        k
    }
}

/// A KML placemark at one point (longitude, latitude deg, height m, `absolute`) at one time.
fn point_placemark(k: &mut String, name: &str, description: &str, when: &str, at: [f64; 3]) {
    let _ = writeln!(
        k,
        "<Placemark><name>{}</name><description>{}</description><TimeStamp><when>{when}</when></TimeStamp><Point><altitudeMode>absolute</altitudeMode><coordinates>{}</coordinates></Point></Placemark>",
        xml_text(name),
        xml_text(description),
        kml_coordinates(at, ",")
    );
}

/// Text escaped for an XML element.
pub(crate) fn xml_text(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_utc_after_the_epoch_across_days_and_years() {
        let e = Epoch::parse("2024-12-31 23:59:59").unwrap();
        assert_eq!(iso8601(&e, 0.0), "2024-12-31T23:59:59.000000Z");
        assert_eq!(iso8601(&e, 1.25), "2025-01-01T00:00:00.250000Z");
        assert_eq!(iso8601(&e, -86_400.0), "2024-12-30T23:59:59.000000Z");
        // 2024 is a leap year: 60 days after 1 January is 1 March.
        let jan = Epoch::parse("2024-01-01 00:00:00").unwrap();
        assert_eq!(
            iso8601(&jan, 60.0 * 86_400.0),
            "2024-03-01T00:00:00.000000Z"
        );
    }

    #[test]
    fn on_the_pad_the_body_axis_is_the_local_vertical_in_ecef() {
        let v = Vehicle::paper().unwrap();
        let f = crate::sim::simulate(
            &v,
            &crate::sim::RunOptions {
                fidelity: crate::sim::Fidelity::RigidBody,
                until_s: Some(0.0),
                ..Default::default()
            },
        )
        .unwrap();
        let s = f.body_samples(0).next().unwrap();
        let x = orientation_ecef(&v, s) * crate::na::Vector3::x();
        let up = crate::na::Vector3::new(
            s.lat_rad.cos() * s.lon_rad.cos(),
            s.lat_rad.cos() * s.lon_rad.sin(),
            s.lat_rad.sin(),
        );
        assert!((x - up).norm() < 1e-9, "{x:?} vs {up:?}");
    }
}

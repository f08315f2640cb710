//! CSV and JSON writers. Files are written to a temporary name and renamed when complete, so a
//! reader never sees half a file.

use std::io::Write;
use std::path::Path;

use serde_json::{Value, json};

use super::{Flight, Sample};
use crate::error::Error;

/// File name of the trajectory in an output directory.
pub const TRAJECTORY_CSV: &str = "trajectory.csv";
/// File name of the event log in an output directory.
pub const EVENTS_CSV: &str = "events.csv";
/// File name of the joint-load log.
pub const LOADS_CSV: &str = "loads.csv";
/// File name of the actuator log.
pub const GIMBALS_CSV: &str = "gimbals.csv";
/// File name of the bus transfer log.
pub const BUS_CSV: &str = "bus.csv";
/// File name of the bus transfers decoded field by field.
pub const BUS_DECODED_CSV: &str = "bus_decoded.csv";
/// File name of the buses' IRIG 106 Chapter 10 recording.
pub const BUS_CH10: &str = "bus.ch10";
/// File name of the flight for Cesium.
pub const FLIGHT_CZML: &str = "flight.czml";
/// File name of the flight for Google Earth.
pub const FLIGHT_KML: &str = "flight.kml";

/// Writes `contents` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        source: e,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Writes `contents` to `path`, or, when this flight has none, removes a file an earlier run
/// left there (it would not be this flight's).
fn write_or_clear(path: &Path, contents: Option<String>) -> Result<(), Error> {
    match contents {
        Some(c) => write_atomic(path, c.as_bytes()),
        None if path.exists() => std::fs::remove_file(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        }),
        None => Ok(()),
    }
}

fn num(v: f64) -> String {
    // Shortest representation that reads back to the same f64: CSV files round-trip exactly.
    let s = format!("{v}");
    if v.is_finite() { s } else { "nan".into() }
}

impl Flight {
    /// The trajectory as CSV: one row per sample, with a `body` column.
    pub fn trajectory_csv(&self) -> String {
        let mut out = String::new();
        out.push_str(Sample::COLUMNS[0]);
        out.push_str(",body");
        for c in &Sample::COLUMNS[1..] {
            out.push(',');
            out.push_str(c);
        }
        out.push('\n');
        for s in &self.samples {
            let v = s.values();
            out.push_str(&num(v[0]));
            out.push(',');
            out.push_str(&self.bodies[s.body]);
            for x in &v[1..] {
                out.push(',');
                out.push_str(&num(*x));
            }
            out.push('\n');
        }
        out
    }

    /// The event log as CSV: `time_s,name,cause`.
    pub fn events_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let _ = w.write_record(["time_s", "name", "cause"]);
        for e in &self.events {
            let _ = w.write_record([num(e.time_s), e.name.clone(), e.cause.clone()]);
        }
        String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
    }

    /// The actuators as CSV: per engine commanded and actual δy, δz (degrees), and the
    /// reaction-control torque; `None` without a flight computer.
    pub fn gimbals_csv(&self) -> Option<String> {
        if self.gimbals.is_empty() {
            return None;
        }
        let mut out = String::from("time_s");
        for e in &self.engines {
            for c in ["dy_cmd_deg", "dy_deg", "dz_cmd_deg", "dz_deg"] {
                out.push_str(&format!(",{e}_{c}"));
            }
        }
        out.push_str(",rcs_mx_n_m,rcs_my_n_m,rcs_mz_n_m\n");
        for g in &self.gimbals {
            out.push_str(&num(g.time_s));
            for (c, a) in g.commanded_rad.iter().zip(&g.actual_rad) {
                for x in [c[0], a[0], c[1], a[1]] {
                    out.push(',');
                    out.push_str(&num(x.to_degrees()));
                }
            }
            for x in g.rcs_torque_n_m {
                out.push(',');
                out.push_str(&num(x));
            }
            out.push('\n');
        }
        Some(out)
    }

    /// The joint loads as CSV: per joint its axial force, shear force and bending moment
    /// (empty cells once it has let go); `None` when no granularity measured them.
    pub fn loads_csv(&self) -> Option<String> {
        if self.loads.is_empty() {
            return None;
        }
        let mut out = String::from("time_s");
        for j in &self.joints {
            out.push_str(&format!(",{j}_axial_n,{j}_shear_n,{j}_bending_n_m"));
        }
        out.push('\n');
        for (t, loads) in &self.loads {
            out.push_str(&num(*t));
            for l in loads {
                match l {
                    Some(v) => {
                        for x in v {
                            out.push(',');
                            out.push_str(&num(*x));
                        }
                    }
                    None => out.push_str(",,,"),
                }
            }
            out.push('\n');
        }
        Some(out)
    }

    /// Every bus transfer as CSV (`time_s,bus,command_word,status_word,data_words,outcome`,
    /// words as `0xNNNN`, data words space-separated; a 458 row has the frame's bytes as
    /// `0xNN` and source << 8 | destination as its command word); `None` without buses.
    pub fn bus_csv(&self) -> Option<String> {
        if self.bus.is_empty() {
            return None;
        }
        let mut out = String::from("time_s,bus,command_word,status_word,data_words,outcome\n");
        for r in &self.bus {
            let is_458 = r.bus != "A" && r.bus != "B";
            let data: Vec<String> = r
                .data_words
                .iter()
                .map(|w| {
                    if is_458 {
                        format!("0x{w:02X}")
                    } else {
                        format!("0x{w:04X}")
                    }
                })
                .collect();
            out.push_str(&format!(
                "{},{},0x{:04X},{},{},{}\n",
                num(r.time_s),
                r.bus,
                r.command_word,
                r.status_word
                    .map_or(String::new(), |s| format!("0x{s:04X}")),
                data.join(" "),
                r.outcome
            ));
        }
        Some(out)
    }

    /// Every bus transfer decoded field by field with the vehicle `v`'s declared messages (its
    /// ICD, or the default layout): `time_s,bus,message,field,value,unit`, one row per field,
    /// each value in its declared unit. A transfer whose data words did not cross (a silent or
    /// status-only RT) or a 458 frame that does not decode has no rows; `None` without buses.
    pub fn bus_decoded_csv(&self, v: &crate::model::Vehicle) -> Option<String> {
        let net = v.network.as_ref()?;
        if self.bus.is_empty() {
            return None;
        }
        let mut out = String::from("time_s,bus,message,field,value,unit\n");
        let mut row = |r: &crate::model::network::BusRecord,
                       m: &crate::bus::icd::MessageDecl,
                       words: &[u16]| {
            if words.len() != m.words {
                return;
            }
            for (f, value) in m.decode_fields(words) {
                out.push_str(&format!(
                    "{},{},{},{},{},{}\n",
                    num(r.time_s),
                    r.bus,
                    m.name,
                    f.name,
                    f.format(value),
                    f.unit
                ));
            }
        };
        for r in &self.bus {
            if r.bus == "A" || r.bus == "B" {
                if let Some(m) = net
                    .mil1553
                    .as_ref()
                    .and_then(|mil| mil.message_of_command(r.command_word))
                {
                    row(r, m, &r.data_words);
                }
            } else if let Some(l) = net.link458.as_ref().filter(|l| l.name == r.bus) {
                let bytes: Vec<u8> = r.data_words.iter().map(|&b| b as u8).collect();
                if let Ok(frame) = crate::bus::Frame::decode(&bytes)
                    && frame.id == l.message.subaddress
                {
                    let words: Vec<u16> = frame
                        .payload
                        .chunks(2)
                        .map(|b| u16::from_be_bytes([b[0], b.get(1).copied().unwrap_or(0)]))
                        .collect();
                    row(r, &l.message, &words);
                }
            }
        }
        Some(out)
    }

    /// Writes `trajectory.csv` and `events.csv` into `dir`, `gimbals.csv` when a flight
    /// computer flew, `loads.csv` when the joints' loads were measured (multibody) and
    /// `bus.csv` when the vehicle has buses.
    pub fn write_csv(&self, dir: &Path) -> Result<(), Error> {
        write_atomic(&dir.join(TRAJECTORY_CSV), self.trajectory_csv().as_bytes())?;
        write_or_clear(&dir.join(BUS_CSV), self.bus_csv())?;
        write_or_clear(&dir.join(GIMBALS_CSV), self.gimbals_csv())?;
        write_or_clear(&dir.join(LOADS_CSV), self.loads_csv())?;
        write_atomic(&dir.join(EVENTS_CSV), self.events_csv().as_bytes())
    }

    /// Writes `flight.czml` (Cesium) and `flight.kml` (Google Earth) into `dir`: the range's
    /// view of the flight of `v` (see [`Flight::czml`], [`Flight::kml`]).
    pub fn write_globe(&self, dir: &Path, v: &crate::model::Vehicle) -> Result<(), Error> {
        write_atomic(&dir.join(FLIGHT_CZML), self.czml(v).as_bytes())?;
        write_atomic(&dir.join(FLIGHT_KML), self.kml(v).as_bytes())
    }

    /// Writes every file of a flight of `v` into `dir` (what `run --out` writes): the CSV
    /// files ([`Flight::write_csv`]), `bus_decoded.csv` ([`Flight::bus_decoded_csv`]) and
    /// `bus.ch10` when the vehicle has buses
    /// ([`Flight::ch10`]) and the globe files ([`Flight::write_globe`]). Returns the names of
    /// the files written.
    pub fn write_outputs(
        &self,
        dir: &Path,
        v: &crate::model::Vehicle,
    ) -> Result<Vec<&'static str>, Error> {
        self.write_csv(dir)?;
        let mut files = vec![TRAJECTORY_CSV, EVENTS_CSV];
        let decoded = self.bus_decoded_csv(v);
        let has_decoded = decoded.is_some();
        write_or_clear(&dir.join(BUS_DECODED_CSV), decoded)?;
        for (name, written) in [
            (GIMBALS_CSV, !self.gimbals.is_empty()),
            (LOADS_CSV, !self.loads.is_empty()),
            (BUS_CSV, !self.bus.is_empty()),
            (BUS_DECODED_CSV, has_decoded),
        ] {
            if written {
                files.push(name);
            }
        }
        match self.ch10(v) {
            Some(bytes) => {
                write_atomic(&dir.join(BUS_CH10), &bytes)?;
                files.push(BUS_CH10);
            }
            None => write_or_clear(&dir.join(BUS_CH10), None)?,
        }
        self.write_globe(dir, v)?;
        files.extend([FLIGHT_CZML, FLIGHT_KML]);
        Ok(files)
    }

    /// One point of the `run --json` output.
    pub fn point_json(&self, s: &Sample) -> Value {
        let d = f64::to_degrees;
        json!({
            "time_s": s.time_s,
            "body": self.bodies[s.body],
            "position_m": [s.position_m.x, s.position_m.y, s.position_m.z],
            "velocity_m_s": [s.velocity_m_s.x, s.velocity_m_s.y, s.velocity_m_s.z],
            // Relative to the rotating Earth, north-east-down (the inertial one above carries
            // the Earth's rotation: 402 m/s on the paper's pad).
            "velocity_ned_m_s": [s.velocity_ned_m_s.x, s.velocity_ned_m_s.y, s.velocity_ned_m_s.z],
            "mass_kg": s.mass_kg,
            "geodetic": {"lat_deg": d(s.lat_rad), "lon_deg": d(s.lon_rad), "alt_m": s.alt_m},
            "attitude_deg": {"pitch": d(s.attitude_rad[0]), "yaw": d(s.attitude_rad[1]), "roll": d(s.attitude_rad[2])},
            "attitude_ned_deg": {"yaw": d(s.attitude_ned_rad[0]), "pitch": d(s.attitude_ned_rad[1]), "roll": d(s.attitude_ned_rad[2])},
            "quaternion_l_to_b": s.quaternion_l_to_b,
            "body_rates_rad_s": [s.body_rates_rad_s.x, s.body_rates_rad_s.y, s.body_rates_rad_s.z],
            "orbit": orbit_json(&s.orbit()),
        })
    }

    /// The `run --json` object: events, the points at the times `at_s` (the vehicle proper
    /// first, then each separated body alive then), the cut-off point and the impacts.
    pub fn to_json(&self, at_s: &[f64]) -> Value {
        let mut points = Vec::new();
        for &t in at_s {
            for b in 0..self.bodies.len() {
                if let Some(s) = self.at(b, t) {
                    points.push(self.point_json(&s));
                }
            }
        }
        json!({
            "vehicle": self.vehicle,
            "fidelity": self.fidelity.name(),
            "dt_s": self.dt_s,
            "seed": self.seed,
            "events": self.events.iter().map(|e| json!({"time_s": e.time_s, "name": e.name, "cause": e.cause})).collect::<Vec<_>>(),
            "points": points,
            "cutoff": self.cutoff().map(|s| self.point_json(&s)),
            "end": self.samples.iter().rev().find(|s| s.body == 0).map(|s| self.point_json(s)),
            "impacts": self.impacts.iter().map(|i| i.to_json()).collect::<Vec<_>>(),
            "buses": self.bus_stats.iter().map(|b| json!({
                "bus": b.bus, "transfers": b.transfers, "errors": b.errors, "retries": b.retries,
                "mean_load": b.mean_load, "peak_load": b.peak_load
            })).collect::<Vec<_>>(),
            "outcome": self.outcome.to_json(),
            "stopped_by": self.stopped_by,
            "summary": self.summary().to_json(),
        })
    }
}

/// The osculating orbit as `run --json` writes it (an element not defined is null).
fn orbit_json(o: &crate::env::OrbitalElements) -> serde_json::Value {
    let d = f64::to_degrees;
    serde_json::json!({
        "sma_m": o.sma_m,
        "ecc": o.ecc,
        "inc_deg": d(o.inc_rad),
        "raan_deg": d(o.raan_rad),
        "argp_deg": d(o.argp_rad),
        "true_anomaly_deg": d(o.true_anomaly_rad),
        "apoapsis_alt_m": o.apoapsis_alt_m,
        "periapsis_alt_m": o.periapsis_alt_m,
        "inertial_speed_m_s": o.speed_m_s,
        "inertial_fpa_deg": d(o.flight_path_angle_rad),
        "specific_energy_j_kg": o.energy_j_kg,
    })
}

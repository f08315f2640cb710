//! What an analyst reads first about a flight: its apogee, its worst air loads and
//! acceleration, where its bodies came down and how it ended.

use serde_json::{Value, json};

use super::{Flight, Impact, Outcome, Sample};

/// A largest value and when it happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The value (its unit is the field's).
    pub value: f64,
    /// When, s from lift-off.
    pub time_s: f64,
}

/// The summary of one run ([`Flight::summary`]); every extreme is of the vehicle proper.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightSummary {
    /// The highest point where the vehicle turned down (its Earth-relative vertical speed
    /// crossed zero from above), altitude m; `None` if it was still climbing at the end.
    pub apogee_m: Option<Extreme>,
    /// The highest altitude recorded, m (the apogee, or the last climbing sample).
    pub max_altitude_m: Extreme,
    /// The largest dynamic pressure, Pa.
    pub max_dynamic_pressure_pa: Extreme,
    /// The largest Mach number.
    pub max_mach: Extreme,
    /// The largest axial load factor (non-gravitational force along x_b over m·g0), g0.
    pub max_axial_load_g: Extreme,
    /// The Earth-relative speed with which the vehicle left its launch rail, m/s, and when;
    /// `None` without a rail or before it has left it.
    pub rail_exit_speed_m_s: Option<Extreme>,
    /// Every body's impact.
    pub impacts: Vec<Impact>,
    /// The time of the last record of the vehicle proper, s.
    pub end_time_s: f64,
    /// How the run ended.
    pub outcome: Outcome,
    /// The event that ended it (see [`Flight::stopped_by`]).
    pub stopped_by: Option<String>,
}

/// Where `f` is largest over the samples (the first such sample; NaN values are skipped).
fn largest(samples: &[&Sample], f: impl Fn(&Sample) -> f64) -> Extreme {
    let mut best = Extreme {
        value: f64::NAN,
        time_s: f64::NAN,
    };
    for s in samples {
        let v = f(s);
        if v > best.value || (best.value.is_nan() && !v.is_nan()) {
            best = Extreme {
                value: v,
                time_s: s.time_s,
            };
        }
    }
    best
}

/// The highest turning point of the altitude: between two samples where the vertical speed
/// goes from positive to not positive, the zero of its linear interpolation; the altitude
/// there is the trapezoid of that speed (exact for a constant acceleration).
fn apogee(samples: &[&Sample]) -> Option<Extreme> {
    let mut best: Option<Extreme> = None;
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (va, vb) = (a.vertical_speed_m_s(), b.vertical_speed_m_s());
        let dt = b.time_s - a.time_s;
        if !(va > 0.0 && vb <= 0.0 && dt > 0.0) {
            continue;
        }
        let tau = dt * va / (va - vb);
        let top = Extreme {
            value: a.alt_m + 0.5 * va * tau,
            time_s: a.time_s + tau,
        };
        if best.is_none_or(|b| top.value > b.value) {
            best = Some(top);
        }
    }
    best
}

impl Flight {
    /// The flight's summary: apogee, the largest dynamic pressure, Mach number and axial
    /// load with their times, the impacts and the outcome.
    pub fn summary(&self) -> FlightSummary {
        let proper: Vec<&Sample> = self.body_samples(0).collect();
        FlightSummary {
            apogee_m: apogee(&proper),
            max_altitude_m: largest(&proper, |s| s.alt_m),
            max_dynamic_pressure_pa: largest(&proper, |s| s.dynamic_pressure_pa),
            max_mach: largest(&proper, |s| s.mach),
            max_axial_load_g: largest(&proper, |s| s.axial_load_factor),
            rail_exit_speed_m_s: self
                .events
                .iter()
                .find(|e| e.name == crate::model::run::RAIL_EXIT_EVENT)
                .and_then(|e| {
                    // The row after the event (the last at its time).
                    proper
                        .iter()
                        .rev()
                        .find(|s| s.time_s == e.time_s)
                        .map(|s| Extreme {
                            value: s.velocity_ned_m_s.norm(),
                            time_s: e.time_s,
                        })
                }),
            impacts: self.impacts.clone(),
            end_time_s: proper.last().map_or(f64::NAN, |s| s.time_s),
            outcome: self.outcome.clone(),
            stopped_by: self.stopped_by.clone(),
        }
    }
}

impl FlightSummary {
    /// The `summary` object of `run --json` (an extreme is `{value, time_s}`, null when
    /// it did not happen).
    pub fn to_json(&self) -> Value {
        let x = |e: &Extreme| {
            if e.value.is_finite() {
                json!({"value": e.value, "time_s": e.time_s})
            } else {
                Value::Null
            }
        };
        json!({
            "apogee_m": self.apogee_m.as_ref().map(x),
            "max_altitude_m": x(&self.max_altitude_m),
            "max_dynamic_pressure_pa": x(&self.max_dynamic_pressure_pa),
            "max_mach": x(&self.max_mach),
            "max_axial_load_g": x(&self.max_axial_load_g),
            "rail_exit_speed_m_s": self.rail_exit_speed_m_s.as_ref().map(x),
            "impacts": self.impacts.iter().map(|i| i.to_json()).collect::<Vec<_>>(),
            "end_time_s": self.end_time_s,
            "outcome": self.outcome.to_json(),
            "stopped_by": self.stopped_by,
        })
    }
}

impl Impact {
    /// As `run --json` writes it.
    pub fn to_json(&self) -> Value {
        json!({
            "body": self.body, "time_s": self.time_s, "lat_deg": self.lat_deg,
            "lon_deg": self.lon_deg, "speed_m_s": self.speed_m_s
        })
    }
}

impl Outcome {
    /// `"completed"`, or `{"stopped": message}`.
    pub fn to_json(&self) -> Value {
        match self {
            Outcome::Completed => json!("completed"),
            Outcome::Stopped(m) => json!({"stopped": m}),
        }
    }
}

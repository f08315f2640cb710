//! The recorder: telemetry samples per body at a declared interval and at every event, the
//! event log, characterized points, and the CSV / JSON writers.

mod ch10;
mod globe;
mod summary;
mod writers;

pub use ch10::{block_status, data_type as ch10_data_type};
pub use globe::iso8601;
pub(crate) use globe::xml_text;
pub use summary::{Extreme, FlightSummary};
pub use writers::{
    BUS_CH10, BUS_CSV, BUS_DECODED_CSV, EVENTS_CSV, FLIGHT_CZML, FLIGHT_KML, GIMBALS_CSV,
    LOADS_CSV, TRAJECTORY_CSV, write_atomic,
};

use crate::env::attitude::{euler_from_c_bl, ned_euler};
use crate::env::constants::G0_M_S2;
use crate::env::{Environment, Geodetic, OrbitalElements};
use crate::forces::ForceSum;
use crate::model::Vehicle;
use crate::model::run::Fidelity;
use crate::na::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// One recorded state of one body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time from lift-off, s.
    pub time_s: f64,
    /// Index into [`Flight::bodies`].
    pub body: usize,
    /// Position in the launch frame, m.
    pub position_m: Vector3<f64>,
    /// Inertial velocity in the launch frame, m/s.
    pub velocity_m_s: Vector3<f64>,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Geodetic latitude, rad.
    pub lat_rad: f64,
    /// Longitude, rad.
    pub lon_rad: f64,
    /// Altitude above the ellipsoid, m.
    pub alt_m: f64,
    /// Pitch, yaw, roll in the launch frame, rad.
    pub attitude_rad: [f64; 3],
    /// Program (commanded) pitch, yaw, roll, rad.
    pub program_rad: [f64; 3],
    /// Yaw, pitch, roll from local north-east-down, rad.
    pub attitude_ned_rad: [f64; 3],
    /// Attitude quaternion (w, x, y, z) of the rotation that turns the launch frame's axes onto
    /// the body axes; as an operator on vectors it maps body components to launch-frame
    /// components (v_L = q v_b q*), its rotation matrix is C_LB = C_BLᵀ.
    pub quaternion_l_to_b: [f64; 4],
    /// Body rates relative to inertial space, body axes, rad/s.
    pub body_rates_rad_s: Vector3<f64>,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
    /// Mach number.
    pub mach: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Sensed acceleration along the body x axis, in g0: the non-gravitational force along
    /// x_b over the mass (thrust less drag; positive when it pushes the nose forward).
    pub axial_load_factor: f64,
    /// Total thrust, N.
    pub thrust_n: f64,
    /// What the flight computer saw (NaN without one).
    pub gnc: GncSample,
    /// Distance over the Earth's surface from the launch site to the point below, m
    /// ([`Environment::ground_track`](crate::env::Environment::ground_track)); NaN in a run
    /// that does not record the ground track ([`RunOptions::ground_track`](crate::RunOptions::ground_track)).
    pub ground_range_m: f64,
    /// Signed distance of the point below from the launch azimuth's path, positive to its
    /// right, m (NaN as `ground_range_m`).
    pub cross_range_m: f64,
    /// Velocity relative to the rotating Earth in local north, east, down, m/s.
    pub velocity_ned_m_s: Vector3<f64>,
    /// Position from the Earth's centre and velocity in the Earth-centred inertial frame
    /// (z along the spin axis), m and m/s: the state its orbit is of ([`Sample::orbit`]).
    pub eci_m: [f64; 6],
    /// The gravitational parameter (m³/s²) and the reference radius (m) of its orbit (NaN
    /// where there is none: [`Environment::orbit_mu`]).
    pub orbit_mu_radius: [f64; 2],
}

/// Below this Earth-relative speed, m/s, a direction of motion (heading, flight-path angle)
/// is not defined: NaN (a vehicle held on its pad moves with the Earth to round-off).
const STILL_M_S: f64 = 1e-6;

/// The flight computer's view at a sample: attitude errors, navigation errors, cut-off
/// functional. NaN where it does not apply: without a computer (the point mass, a vehicle
/// without `[computer]`) nothing is navigated or steered, and a spent body has no computer.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GncSample {
    /// Navigated minus program attitude (pitch, yaw, roll), rad.
    pub attitude_error_rad: [f64; 3],
    /// Navigated minus true position (of the IMU in use) in L, m.
    pub nav_error_m: [f64; 3],
    /// Navigated minus true velocity in L, m/s.
    pub nav_error_m_s: [f64; 3],
    /// J* − J of the navigated state (positive until the guidance cut-off is due), m.
    pub cutoff_to_go_m: f64,
    /// Yaw correction of lateral guidance, rad.
    pub lateral_yaw_rad: f64,
}

impl GncSample {
    /// Every value NaN: what a body without a flight computer records.
    pub const NOT_APPLICABLE: GncSample = GncSample {
        attitude_error_rad: [f64::NAN; 3],
        nav_error_m: [f64::NAN; 3],
        nav_error_m_s: [f64::NAN; 3],
        cutoff_to_go_m: f64::NAN,
        lateral_yaw_rad: f64::NAN,
    };
}

impl Sample {
    /// The one way a sample is made, at every granularity: body `body`'s recorded point at
    /// time `t` (position and inertial velocity in L), its attitude `q` (body → L) and body
    /// rates, its mass, and the force sum of that state (air data, thrust, the load factor).
    /// The flight computer's view is added by the scheduler, and so is the ground track
    /// ([`Sample::place_on_ground_track`]; NaN until then).
    #[allow(clippy::too_many_arguments)]
    pub fn of_body(
        v: &Vehicle,
        t: f64,
        body: usize,
        position_m: Vector3<f64>,
        velocity_m_s: Vector3<f64>,
        q: &UnitQuaternion<f64>,
        body_rates_rad_s: Vector3<f64>,
        mass_kg: f64,
        forces: &ForceSum,
    ) -> Sample {
        let env = &v.environment;
        let c_bl = q.to_rotation_matrix().into_inner().transpose();
        let attitude_rad = euler_from_c_bl(&c_bl);
        let geo = env.geodetic(&position_m, t);
        let ned = env.ned_at(&position_m, t);
        let air = &forces.air;
        Sample {
            time_s: t,
            body,
            position_m,
            velocity_m_s,
            mass_kg,
            lat_rad: geo.lat_rad,
            lon_rad: geo.lon_rad,
            alt_m: geo.alt_m,
            attitude_rad,
            // Only the vehicle proper flies a programme: a spent body's is not applicable.
            program_rad: match (&v.guidance, body) {
                (Some(g), 0) => g.program(t),
                _ => [f64::NAN; 3],
            },
            attitude_ned_rad: ned_euler(&c_bl, &ned),
            quaternion_l_to_b: [q.w, q.i, q.j, q.k],
            body_rates_rad_s,
            dynamic_pressure_pa: air.dynamic_pressure_pa,
            mach: air.mach,
            alpha_rad: air.alpha_rad,
            beta_rad: air.beta_rad,
            axial_load_factor: if mass_kg > 0.0 {
                forces.force_b().x / mass_kg / G0_M_S2
            } else {
                0.0
            },
            thrust_n: forces.thrust_n,
            gnc: GncSample::NOT_APPLICABLE,
            // Placed by the run that records it ([`Sample::place_on_ground_track`]).
            ground_range_m: f64::NAN,
            cross_range_m: f64::NAN,
            velocity_ned_m_s: ned.transpose()
                * env.earth_relative_velocity(&position_m, &velocity_m_s),
            eci_m: {
                let (r, v) = env.eci_state(&position_m, &velocity_m_s);
                [r.x, r.y, r.z, v.x, v.y, v.z]
            },
            orbit_mu_radius: [env.orbit_mu(), env.reference_radius_m()],
        }
    }

    /// Its osculating orbit: two-body elements in the Earth-centred inertial frame, computed
    /// when asked (see [`crate::env::OrbitalElements`] for the conventions, NaN where an
    /// element is not defined).
    pub fn orbit(&self) -> OrbitalElements {
        let e = &self.eci_m;
        OrbitalElements::of(
            &Vector3::new(e[0], e[1], e[2]),
            &Vector3::new(e[3], e[4], e[5]),
            self.orbit_mu_radius[0],
            self.orbit_mu_radius[1],
        )
    }

    /// Fills in the ground range and cross range of its point below (they cost a geodesic
    /// each, half of a sample: [`Sample::of_body`] leaves them to the run that records them).
    pub fn place_on_ground_track(&mut self, env: &Environment) {
        let geo = Geodetic {
            lat_rad: self.lat_rad,
            lon_rad: self.lon_rad,
            alt_m: self.alt_m,
        };
        (self.ground_range_m, self.cross_range_m) = env.ground_track(&geo);
    }

    /// Whether column `i` of [`Sample::COLUMNS`] is of the ground track.
    pub fn is_ground_track_column(i: usize) -> bool {
        matches!(
            Self::COLUMNS.get(i),
            Some(&("ground_range_m" | "cross_range_m"))
        )
    }

    /// Vertical speed relative to the Earth, positive up, m/s.
    pub fn vertical_speed_m_s(&self) -> f64 {
        // 0 − v, not −v: a vehicle at rest reads 0, not −0.
        0.0 - self.velocity_ned_m_s.z
    }

    /// Flight-path angle of the Earth-relative velocity above the local horizontal, rad
    /// (NaN while the vehicle does not move relative to the Earth).
    pub fn flight_path_angle_rad(&self) -> f64 {
        let v = self.velocity_ned_m_s;
        if v.norm() < STILL_M_S {
            return f64::NAN;
        }
        (-v.z).atan2(v.x.hypot(v.y))
    }

    /// Heading of the Earth-relative velocity, from north toward east, rad in [0, 2π) (NaN
    /// while it has no horizontal part).
    pub fn heading_rad(&self) -> f64 {
        let v = self.velocity_ned_m_s;
        if v.x.hypot(v.y) < STILL_M_S {
            return f64::NAN;
        }
        v.y.atan2(v.x).rem_euclid(std::f64::consts::TAU)
    }

    /// Column names of [`Sample::values`], with units.
    pub const COLUMNS: [&'static str; 63] = crate::model::run::TRAJECTORY_COLUMNS;

    /// The values in the order of [`Sample::COLUMNS`] (angles in degrees).
    pub fn values(&self) -> [f64; 63] {
        let d = f64::to_degrees;
        let q = self.quaternion_l_to_b;
        let o = self.orbit();
        [
            self.time_s,
            self.position_m.x,
            self.position_m.y,
            self.position_m.z,
            self.velocity_m_s.x,
            self.velocity_m_s.y,
            self.velocity_m_s.z,
            self.mass_kg,
            d(self.lat_rad),
            d(self.lon_rad),
            self.alt_m,
            d(self.attitude_rad[0]),
            d(self.attitude_rad[1]),
            d(self.attitude_rad[2]),
            d(self.program_rad[0]),
            d(self.program_rad[1]),
            d(self.program_rad[2]),
            d(self.attitude_ned_rad[0]),
            d(self.attitude_ned_rad[1]),
            d(self.attitude_ned_rad[2]),
            q[0],
            q[1],
            q[2],
            q[3],
            self.body_rates_rad_s.x,
            self.body_rates_rad_s.y,
            self.body_rates_rad_s.z,
            self.dynamic_pressure_pa,
            self.mach,
            d(self.alpha_rad),
            d(self.beta_rad),
            self.axial_load_factor,
            self.thrust_n,
            d(self.gnc.attitude_error_rad[0]),
            d(self.gnc.attitude_error_rad[1]),
            d(self.gnc.attitude_error_rad[2]),
            self.gnc.nav_error_m[0],
            self.gnc.nav_error_m[1],
            self.gnc.nav_error_m[2],
            self.gnc.nav_error_m_s[0],
            self.gnc.nav_error_m_s[1],
            self.gnc.nav_error_m_s[2],
            self.gnc.cutoff_to_go_m,
            d(self.gnc.lateral_yaw_rad),
            self.ground_range_m,
            self.cross_range_m,
            self.velocity_ned_m_s.x,
            self.velocity_ned_m_s.y,
            self.velocity_ned_m_s.z,
            self.vertical_speed_m_s(),
            d(self.flight_path_angle_rad()),
            d(self.heading_rad()),
            o.sma_m,
            o.ecc,
            d(o.inc_rad),
            d(o.raan_rad),
            d(o.argp_rad),
            d(o.true_anomaly_rad),
            o.apoapsis_alt_m,
            o.periapsis_alt_m,
            o.speed_m_s,
            d(o.flight_path_angle_rad),
            o.energy_j_kg,
        ]
    }

    /// The value of a named column of [`Sample::COLUMNS`].
    pub fn value(&self, column: &str) -> Option<f64> {
        Self::COLUMNS
            .iter()
            .position(|c| *c == column)
            .map(|i| self.values()[i])
    }

    /// Linear interpolation between two samples of the same body (`s` in [0, 1]).
    pub fn lerp(&self, other: &Sample, s: f64) -> Sample {
        let l = |a: f64, b: f64| a + s * (b - a);
        let l3 = |a: [f64; 3], b: [f64; 3]| [l(a[0], b[0]), l(a[1], b[1]), l(a[2], b[2])];
        let q = crate::na::UnitQuaternion::from_quaternion(crate::na::Quaternion::new(
            self.quaternion_l_to_b[0],
            self.quaternion_l_to_b[1],
            self.quaternion_l_to_b[2],
            self.quaternion_l_to_b[3],
        ));
        let q1 = crate::na::UnitQuaternion::from_quaternion(crate::na::Quaternion::new(
            other.quaternion_l_to_b[0],
            other.quaternion_l_to_b[1],
            other.quaternion_l_to_b[2],
            other.quaternion_l_to_b[3],
        ));
        let qs = q.try_slerp(&q1, s, 1e-12).unwrap_or(q);
        Sample {
            time_s: l(self.time_s, other.time_s),
            body: self.body,
            position_m: self.position_m.lerp(&other.position_m, s),
            velocity_m_s: self.velocity_m_s.lerp(&other.velocity_m_s, s),
            mass_kg: l(self.mass_kg, other.mass_kg),
            lat_rad: l(self.lat_rad, other.lat_rad),
            lon_rad: l(self.lon_rad, other.lon_rad),
            alt_m: l(self.alt_m, other.alt_m),
            attitude_rad: l3(self.attitude_rad, other.attitude_rad),
            program_rad: l3(self.program_rad, other.program_rad),
            attitude_ned_rad: l3(self.attitude_ned_rad, other.attitude_ned_rad),
            quaternion_l_to_b: [qs.w, qs.i, qs.j, qs.k],
            body_rates_rad_s: self.body_rates_rad_s.lerp(&other.body_rates_rad_s, s),
            dynamic_pressure_pa: l(self.dynamic_pressure_pa, other.dynamic_pressure_pa),
            mach: l(self.mach, other.mach),
            alpha_rad: l(self.alpha_rad, other.alpha_rad),
            beta_rad: l(self.beta_rad, other.beta_rad),
            axial_load_factor: l(self.axial_load_factor, other.axial_load_factor),
            thrust_n: l(self.thrust_n, other.thrust_n),
            gnc: GncSample {
                attitude_error_rad: l3(self.gnc.attitude_error_rad, other.gnc.attitude_error_rad),
                nav_error_m: l3(self.gnc.nav_error_m, other.gnc.nav_error_m),
                nav_error_m_s: l3(self.gnc.nav_error_m_s, other.gnc.nav_error_m_s),
                cutoff_to_go_m: l(self.gnc.cutoff_to_go_m, other.gnc.cutoff_to_go_m),
                lateral_yaw_rad: l(self.gnc.lateral_yaw_rad, other.gnc.lateral_yaw_rad),
            },
            ground_range_m: l(self.ground_range_m, other.ground_range_m),
            cross_range_m: l(self.cross_range_m, other.cross_range_m),
            velocity_ned_m_s: self.velocity_ned_m_s.lerp(&other.velocity_ned_m_s, s),
            eci_m: std::array::from_fn(|k| l(self.eci_m[k], other.eci_m[k])),
            orbit_mu_radius: self.orbit_mu_radius,
        }
    }
}

/// An event as it happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecord {
    /// Exact time (crossing time for state-dependent events), s.
    pub time_s: f64,
    /// Event name.
    pub name: String,
    /// Why it fired.
    pub cause: String,
    /// It cut engines off.
    pub cuts_off: bool,
}

/// Where a body reached the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Impact {
    /// Body name.
    pub body: String,
    /// Time, s.
    pub time_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Speed relative to the ground, m/s.
    pub speed_m_s: f64,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    /// An `end` action or the end time.
    Completed,
    /// A guard or a failure stopped it; the message names time, body and quantity.
    Stopped(String),
}

/// The version of [`Flight::to_bytes`]'s layout: raised whenever a recorded type changes.
const FORMAT_VERSION: u32 = 2;

/// The record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// Vehicle name.
    pub vehicle: String,
    /// Granularity flown.
    pub fidelity: Fidelity,
    /// Physics step, s.
    pub dt_s: f64,
    /// Master seed.
    pub seed: u64,
    /// Body names; body 0 is the vehicle proper.
    pub bodies: Vec<String>,
    /// Samples in time order (at equal times, body 0 first).
    pub samples: Vec<Sample>,
    /// Events in the order they fired.
    pub events: Vec<EventRecord>,
    /// Ground impacts.
    pub impacts: Vec<Impact>,
    /// How the run ended.
    pub outcome: Outcome,
    /// The event that ended the run: its `end` event, the guard's (`guard_rate`, …) or
    /// `error`; `None` while it runs and when it ended at its end time.
    pub stopped_by: Option<String>,
    /// Engine names (the columns of [`Flight::gimbals`]).
    pub engines: Vec<String>,
    /// Gimbal angles and reaction-control torque at each sample time of the vehicle proper
    /// (empty without a flight computer).
    pub gimbals: Vec<GimbalSample>,
    /// Named numbers the granularity measured about itself (multibody: `max_joint_drift_m`).
    pub diagnostics: Vec<(String, f64)>,
    /// Joint names (the columns of [`Flight::loads`]).
    pub joints: Vec<String>,
    /// Per sample time, per joint while it holds: (axial force N, shear force N, bending
    /// moment N·m) — multibody only.
    pub loads: Vec<(f64, Vec<Option<[f64; 3]>>)>,
    /// Which body (index into [`Flight::bodies`]) each joint holds together, per joint, `None`
    /// once let go: from each entry's time on, an entry at the first load record and at each
    /// change (a separation moves a spent stage's own joints to its body) — multibody only.
    pub load_owners: Vec<(f64, Vec<Option<usize>>)>,
    /// Every bus transfer (empty without declared buses).
    pub bus: Vec<crate::model::network::BusRecord>,
    /// Per bus: transfers, errors, retries, load (empty without declared buses).
    pub bus_stats: Vec<crate::model::network::BusStats>,
}

/// The actuators at one sample time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GimbalSample {
    /// Time, s.
    pub time_s: f64,
    /// Per engine, commanded swing angles (δy, δz), rad.
    pub commanded_rad: Vec<[f64; 2]>,
    /// Per engine, actual swing angles (δy, δz), rad.
    pub actual_rad: Vec<[f64; 2]>,
    /// Reaction-control torque, body axes, N·m.
    pub rcs_torque_n_m: [f64; 3],
}

impl Flight {
    /// The whole record in a compact binary form (postcard), exact to the bit (NaN
    /// included), for [`Flight::from_bytes`]: what pickling a Python `Flight` stores.
    pub fn to_bytes(&self) -> Vec<u8> {
        // Serialising plain data into a Vec cannot fail: a failure is a bug, said plainly.
        postcard::to_stdvec(&(FORMAT_VERSION, self)).expect("a Flight serialises")
    }

    /// A record written by [`Flight::to_bytes`] (of this version of rocketsim).
    pub fn from_bytes(bytes: &[u8]) -> Result<Flight, String> {
        let (version, f): (u32, Flight) = postcard::from_bytes(bytes)
            .map_err(|e| format!("not a rocketsim flight record: {e}"))?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "a flight record of format {version}; this rocketsim reads format {FORMAT_VERSION}"
            ));
        }
        Ok(f)
    }

    /// Samples of one body, in time order.
    pub fn body_samples(&self, body: usize) -> impl Iterator<Item = &Sample> + '_ {
        self.samples.iter().filter(move |s| s.body == body)
    }

    /// The state of `body` at time `t`, interpolated between the samples around it; an exact
    /// sample wins (the last one at that time, so values just after an event are reported).
    pub fn at(&self, body: usize, t: f64) -> Option<Sample> {
        let mut before: Option<&Sample> = None;
        for s in self.body_samples(body) {
            if s.time_s == t {
                before = Some(s);
                continue;
            }
            if s.time_s > t {
                if let Some(b) = before {
                    if b.time_s == t {
                        return Some(*b);
                    }
                    let f = (t - b.time_s) / (s.time_s - b.time_s);
                    return Some(b.lerp(s, f));
                }
                return None;
            }
            before = Some(s);
        }
        before.filter(|b| b.time_s == t).copied()
    }

    /// Every body's recorded state at exactly `t`: at an event's time, the state after it
    /// (the last row of each body there; the first rows are the state before).
    pub fn states_at(&self, t: f64) -> Vec<&Sample> {
        let mut out: Vec<&Sample> = Vec::new();
        for s in self.samples.iter().filter(|s| s.time_s == t) {
            match out.iter_mut().find(|o| o.body == s.body) {
                Some(o) => *o = s,
                None => out.push(s),
            }
        }
        out
    }

    /// The body whose joint `joint` is at time `t` (see [`Flight::load_owners`]).
    pub fn load_owner(&self, joint: usize, t: f64) -> Option<usize> {
        self.load_owners
            .iter()
            .rev()
            .find(|(from, _)| *from <= t)
            .and_then(|(_, owners)| owners.get(joint).copied().flatten())
    }

    /// The first event with this name.
    pub fn event(&self, name: &str) -> Option<&EventRecord> {
        self.events.iter().find(|e| e.name == name)
    }

    /// The vehicle proper at the last cut-off of its engines (the end of the powered phase).
    pub fn cutoff(&self) -> Option<Sample> {
        let ev = self.events.iter().rev().find(|e| e.cuts_off)?;
        self.at(0, ev.time_s)
    }
}

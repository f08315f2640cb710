//! What a run of a declared vehicle is, as the declaration knows it: the granularity it flies
//! at, the most steps it takes unless asked, the events every run watches for itself, and the
//! columns of its trajectory.

/// A dynamics granularity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Fidelity {
    /// One point; attitude is the guidance command.
    PointMass,
    /// One rigid body with closed-loop attitude control.
    RigidBody,
    /// Every segment a rapier body, joints removed at separation.
    Multibody,
}

impl Fidelity {
    /// All granularities, by name.
    pub const NAMES: [&'static str; 3] = ["point-mass", "rigid-body", "multibody"];

    /// Its name on the command line and in outputs.
    pub fn name(&self) -> &'static str {
        match self {
            Fidelity::PointMass => "point-mass",
            Fidelity::RigidBody => "rigid-body",
            Fidelity::Multibody => "multibody",
        }
    }

    /// Parses a name of [`Fidelity::NAMES`].
    pub fn parse(name: &str) -> Option<Fidelity> {
        match name {
            "point-mass" => Some(Fidelity::PointMass),
            "rigid-body" => Some(Fidelity::RigidBody),
            "multibody" => Some(Fidelity::Multibody),
            _ => None,
        }
    }

    /// Whether this build can fly it yet.
    pub fn is_available(&self) -> bool {
        true
    }
}

/// The most physics steps a run takes without [`RunOptions::allow_long_run`]: 20 million,
/// minutes of a rigid-body flight (the paper's 901 s at 10 ms are 90 100 steps).
pub const MAX_STEPS: u64 = 20_000_000;

/// Physics steps of `dt_s` from `start_s` to `end_s` (rounded up; `u64::MAX` for a step that
/// is not a positive finite number).
pub fn step_count(start_s: f64, end_s: f64, dt_s: f64) -> u64 {
    let n = ((end_s - start_s) / dt_s).ceil();
    if n.is_finite() && n >= 0.0 {
        n as u64
    } else {
        u64::MAX
    }
}

/// The event every run fires when the vehicle proper descends through the ground
/// (`initial.ground_altitude_m`): its impact is recorded and the run ends, completed.
pub const IMPACT_EVENT: &str = "impact";

/// The event a run fires when the vehicle has travelled the length of its launch rail
/// (`initial.rail`): from then on it flies free.
pub const RAIL_EXIT_EVENT: &str = "rail_exit";

/// The trajectory's columns, each with its unit in its name: what `trajectory.csv` holds,
/// what a condition (`when = { quantity = ... }`) may name, in the order of
/// `crate::record::Sample::values`.
pub const TRAJECTORY_COLUMNS: [&str; 63] = [
    "time_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "mass_kg",
    "lat_deg",
    "lon_deg",
    "alt_m",
    "pitch_deg",
    "yaw_deg",
    "roll_deg",
    "pitch_program_deg",
    "yaw_program_deg",
    "roll_program_deg",
    "yaw_ned_deg",
    "pitch_ned_deg",
    "roll_ned_deg",
    "q_w",
    "q_x",
    "q_y",
    "q_z",
    "p_rad_s",
    "q_rad_s",
    "r_rad_s",
    "dynamic_pressure_pa",
    "mach",
    "alpha_deg",
    "beta_deg",
    "axial_load_factor",
    "thrust_n",
    "pitch_error_deg",
    "yaw_error_deg",
    "roll_error_deg",
    "nav_dx_m",
    "nav_dy_m",
    "nav_dz_m",
    "nav_dvx_m_s",
    "nav_dvy_m_s",
    "nav_dvz_m_s",
    "cutoff_to_go_m",
    "lateral_yaw_deg",
    "ground_range_m",
    "cross_range_m",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "vertical_speed_m_s",
    "flight_path_angle_deg",
    "heading_deg",
    "sma_m",
    "ecc",
    "inc_deg",
    "raan_deg",
    "argp_deg",
    "true_anomaly_deg",
    "apoapsis_alt_m",
    "periapsis_alt_m",
    "inertial_speed_m_s",
    "inertial_fpa_deg",
    "specific_energy_j_kg",
];

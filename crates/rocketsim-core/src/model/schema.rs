//! The vehicle file as it is written: serde types for its TOML (README's "Declaring a
//! vehicle"; every key in docs/schema.md, generated from these types' doc comments and
//! defaults by `rocketsim schema`).
//!
//! These types mirror the file one to one (every struct denies unknown keys), so a typo is an
//! error that names its line. Names of parts are the keys of their tables (`[engines.core_1]`),
//! which gives every declared value a dotted key (`engines.core_1.thrust_scale`) that overrides
//! and error messages use. Behaviour lives elsewhere: [`crate::model::Vehicle`] is the resolved,
//! validated form the simulation flies.

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// A name-keyed table that keeps the file's declaration order (outputs list parts as declared).
pub type Named<T> = IndexMap<String, T>;

/// The whole vehicle file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct VehicleFile {
    /// Identity of the vehicle.
    pub vehicle: VehicleInfo,
    /// Earth, gravity, atmosphere and wind options.
    #[serde(default)]
    pub environment: EnvironmentSpec,
    /// Where and how the flight starts.
    pub initial: InitialSpec,
    /// Step sizes, start and end of the run, recording.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Structural segments of the stack.
    pub segments: Named<SegmentSpec>,
    /// Propellant tanks.
    #[serde(default)]
    pub tanks: Named<TankSpec>,
    /// Engine types (thrust data shared by several engines).
    #[serde(default)]
    pub engine_types: Named<EngineTypeSpec>,
    /// Engine instances.
    #[serde(default)]
    pub engines: Named<EngineSpec>,
    /// Aerodynamic configurations.
    #[serde(default)]
    pub aero: Named<AeroSpec>,
    /// Mechanical connections between segments and their separation devices.
    #[serde(default)]
    pub joints: Named<JointSpec>,
    /// Inertial measurement units and other sensors.
    #[serde(default)]
    pub sensors: Named<SensorSpec>,
    /// Gimbal actuators.
    #[serde(default)]
    pub servos: Named<ServoSpec>,
    /// The flight computer: guidance, navigation, control, allocation.
    #[serde(default)]
    pub computer: Option<ComputerSpec>,
    /// Avionics buses.
    #[serde(default)]
    pub buses: Named<BusSpec>,
    /// Limits of the flight: beyond them the run stops with an error event.
    #[serde(default)]
    pub limits: Option<LimitsSpec>,
    /// Fixed-point scaling of the quantities on the buses.
    #[serde(default)]
    pub scaling: Option<ScalingSpec>,
    /// Faults injected into the avionics.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
    /// The event sequence.
    #[serde(default)]
    pub sequence: Vec<EventSpec>,
    /// A published trajectory to compare the flight with (optional).
    #[serde(default)]
    pub reference: Option<ReferenceSpec>,
}

/// `[vehicle]`: identity.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct VehicleInfo {
    /// Short name used in outputs.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The segment that defines "the vehicle proper" after separations (the body that carries
    /// it is the one whose trajectory is reported first). Defaults to the first segment.
    #[serde(default)]
    pub payload_segment: Option<String>,
}

pub use crate::env::EarthShape;

/// Gravity model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum GravitySpec {
    /// Point mass plus J2 in the paper's form.
    #[default]
    J2,
    /// Point mass only.
    PointMass,
    /// Constant g0 along the local up of the launch site.
    Constant,
    /// No gravity (free space): for checks against analytic answers such as the rocket equation.
    None,
}

/// Atmosphere model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum AtmosphereSpec {
    /// US Standard Atmosphere 1976.
    #[default]
    Us76,
    /// No air.
    None,
}

/// `[environment]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// `wgs84`, `spherical` or `flat`.
    #[serde(default)]
    pub earth: EarthShape,
    /// Whether the Earth rotates (ωe = 7.292115e-5 rad/s).
    #[serde(default = "default_true")]
    pub rotation: bool,
    /// `j2`, `point-mass` or `constant`.
    #[serde(default)]
    pub gravity: GravitySpec,
    /// `us76` or `none`.
    #[serde(default)]
    pub atmosphere: AtmosphereSpec,
    /// Wind (none by default).
    #[serde(default)]
    pub wind: Option<WindSpec>,
    /// Radius of a `spherical` Earth, m (default the WGS84 equatorial radius, 6378137 m).
    #[serde(default)]
    pub radius_m: Option<f64>,
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        Self {
            earth: EarthShape::Wgs84,
            rotation: true,
            gravity: GravitySpec::J2,
            atmosphere: AtmosphereSpec::Us76,
            wind: None,
            radius_m: None,
        }
    }
}

/// `[environment.wind]`: a constant wind, or a profile table against altitude.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// Constant wind speed, m/s.
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    /// Direction the constant wind blows from, degrees clockwise from north.
    #[serde(default)]
    pub from_deg: Option<f64>,
    /// CSV profile with columns `alt_m,north_m_s,east_m_s` (velocity the air moves with).
    #[serde(default)]
    pub profile: Option<String>,
}

/// `[initial]`: a launch site, or a free state for simple cases.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// `launch-site` or `free`.
    pub kind: InitialKind,
    /// Geodetic latitude, degrees.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Height above the ellipsoid, m.
    #[serde(default)]
    pub altitude_m: f64,
    /// Launch azimuth, degrees from north toward east (defines the launch frame's x axis,
    /// downrange). Default: a free state's heading (the yaw of `attitude_ned_deg`, else the
    /// heading of `velocity_ned_m_s`, else 0); 0 (north) at a launch site.
    #[serde(default)]
    pub azimuth_deg: Option<f64>,
    /// UTC date and time of lift-off, `YYYY-MM-DD HH:MM:SS` (fixes the Earth rotation angle).
    #[serde(default = "default_epoch")]
    pub epoch: String,
    /// Launch site only: the vehicle is held on the pad until the sequence's `release` action.
    #[serde(default)]
    pub hold_down: bool,
    /// Free state: Earth-relative velocity in north-east-down, m/s.
    #[serde(default)]
    pub velocity_ned_m_s: Option<[f64; 3]>,
    /// Free state: attitude as yaw (heading), pitch, roll (about the nose) from north-east-down,
    /// degrees, in the aircraft order. At roll 0 the body's y axis is level, so its pitch plane
    /// is horizontal: a rocket pitching in the vertical plane declares roll −90 (README,
    /// "Conventions").
    #[serde(default)]
    pub attitude_ned_deg: Option<[f64; 3]>,
    /// Free state: body rates relative to inertial space, rad/s.
    #[serde(default)]
    pub body_rates_rad_s: Option<[f64; 3]>,
    /// Height of the ground above the ellipsoid, m: where a descending body impacts
    /// (default: the launch site's `altitude_m`; 0 for a free state).
    #[serde(default)]
    pub ground_altitude_m: Option<f64>,
    /// Launch site only: a launch rail the vehicle slides along before it flies free.
    #[serde(default)]
    pub rail: Option<RailSpec>,
}

/// `[initial.rail]`: a straight launch rail fixed to the Earth at the launch site.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct RailSpec {
    /// How far the vehicle travels along the rail before it is free, m (the rail's length less
    /// the distance from the aft lug to the rail's top).
    pub length_m: f64,
    /// Elevation above the local horizontal, degrees (90: vertical).
    #[serde(default = "default_rail_elevation")]
    pub elevation_deg: f64,
    /// Heading of the rail's horizontal projection, degrees from north toward east (default:
    /// the launch azimuth).
    #[serde(default)]
    pub heading_deg: Option<f64>,
}

fn default_rail_elevation() -> f64 {
    90.0
}

/// Kind of initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum InitialKind {
    /// On a launch pad, attitude vertical (pitch 90° in the launch frame).
    LaunchSite,
    /// A free state: position, velocity, attitude and rates declared.
    Free,
}

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Physics step, s.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Time the run starts (s from lift-off; negative for events on the pad).
    #[serde(default)]
    pub start_s: f64,
    /// Time the run ends unless an `end` action comes first, s.
    #[serde(default = "default_end")]
    pub end_s: f64,
    /// Interval between recorded rows, s (a multiple of dt).
    #[serde(default = "default_record")]
    pub record_interval_s: f64,
    /// Times of the characterized points, s.
    #[serde(default)]
    pub characterized_s: Vec<f64>,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            dt_s: default_dt(),
            start_s: 0.0,
            end_s: default_end(),
            record_interval_s: default_record(),
            characterized_s: Vec::new(),
        }
    }
}

/// A segment: a structural body with its dry mass properties.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// The segment this one is placed on (none for the root of the stack).
    #[serde(default)]
    pub parent: Option<String>,
    /// Origin of this segment's frame in its parent's frame, m (axes parallel).
    #[serde(default)]
    pub origin_m: [f64; 3],
    /// Dry mass, kg (or give `mass_table`).
    #[serde(default)]
    pub dry_mass_kg: Option<f64>,
    /// Dry centre of mass in the segment frame, m.
    #[serde(default)]
    pub dry_cg_m: Option<[f64; 3]>,
    /// Dry inertia about the dry centre of mass, segment axes, kg·m².
    #[serde(default)]
    pub dry_inertia_kg_m2: Option<InertiaSpec>,
    /// The segment's whole mass properties (its structure and the propellant of its tanks)
    /// tabulated against the propellant consumed, instead of `dry_*` and its tanks' geometry:
    /// the mass interpolating block.
    #[serde(default)]
    pub mass_table: Option<MassTableSpec>,
    /// Length along x, m (geometry, for clearance and tumbling drag).
    #[serde(default)]
    pub length_m: Option<f64>,
    /// Diameter, m.
    #[serde(default)]
    pub diameter_m: Option<f64>,
}

/// `[segments.NAME.mass_table]`: a segment's mass properties against the propellant consumed.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct MassTableSpec {
    /// CSV with `consumed_kg` (from 0, strictly increasing), `mass_kg`, `cg_x_m`, `cg_y_m`,
    /// `cg_z_m` (segment frame), `ixx_kg_m2`, `iyy_kg_m2`, `izz_kg_m2` and optionally
    /// `ixy_kg_m2`, `ixz_kg_m2`, `iyz_kg_m2` (about the centre of mass); linear between rows.
    pub table: String,
    /// The tanks, or engines (their tanks), whose propellant consumed is the table's abscissa.
    pub consumed: Vec<String>,
}

/// An inertia tensor's six components, kg·m².
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    /// I_xx.
    pub xx: f64,
    /// I_yy.
    pub yy: f64,
    /// I_zz.
    pub zz: f64,
    /// I_xy (tensor component, not the product of inertia with a minus sign).
    #[serde(default)]
    pub xy: f64,
    /// I_xz.
    #[serde(default)]
    pub xz: f64,
    /// I_yz.
    #[serde(default)]
    pub yz: f64,
}

/// A tank: an equivalent upright cylinder with the propellant settled at its bottom.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Segment that carries it.
    pub segment: String,
    /// Propellant in the tank at the start of the run, kg.
    pub propellant_kg: f64,
    /// Bulk density of the propellant, kg/m³ (the geometry may be left out on a segment with
    /// a `mass_table`, which holds the propellant's mass properties).
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
    /// Inner radius, m.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Height of the cylinder, m.
    #[serde(default)]
    pub height_m: Option<f64>,
    /// Centre of the tank bottom in the segment frame, m.
    #[serde(default)]
    pub bottom_m: Option<[f64; 3]>,
    /// Height of the level sensor above the bottom, m ("exhausted cut-off").
    #[serde(default)]
    pub level_sensor_m: Option<f64>,
}

/// Engine type: thrust data shared by identical engines.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct EngineTypeSpec {
    /// CSV of vacuum thrust and mass flow against burn time
    /// (`burn_time_s,thrust_vac_N,mass_flow_kg_s`); or give the rated values below.
    #[serde(default)]
    pub thrust_table: Option<String>,
    /// Rated vacuum thrust, N (with `isp_vac_s`, when there is no table).
    #[serde(default)]
    pub thrust_vac_n: Option<f64>,
    /// Vacuum specific impulse, s.
    #[serde(default)]
    pub isp_vac_s: Option<f64>,
    /// Linear start transient from ignition to full thrust, s (rated engines).
    #[serde(default)]
    pub start_transient_s: f64,
    /// Nozzle exit area, m² (altitude compensation F = F_vac − p·A_e).
    #[serde(default)]
    pub nozzle_exit_area_m2: f64,
    /// CSV of throttle against flight time (`time_s,throttle`), multiplies thrust and flow.
    #[serde(default)]
    pub throttle_table: Option<String>,
    /// Gimbal limit per axis, degrees.
    #[serde(default)]
    pub gimbal_limit_deg: f64,
}

/// An engine on a segment.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Its engine type.
    #[serde(rename = "type")]
    pub engine_type: String,
    /// Segment it is mounted on.
    pub segment: String,
    /// Tank that feeds it.
    pub tank: String,
    /// Gimbal point in the segment frame, m.
    #[serde(default)]
    pub gimbal_point_m: [f64; 3],
    /// Servo that swings it (none: fixed).
    #[serde(default)]
    pub servo: Option<String>,
    /// Thrust and mass-flow scale (1 nominal).
    #[serde(default = "one")]
    pub thrust_scale: f64,
    /// Specific impulse scale at the same mass flow (1 nominal).
    #[serde(default = "one")]
    pub isp_scale: f64,
    /// Fixed thrust misalignment (about body z, about body y), degrees.
    #[serde(default)]
    pub misalignment_deg: [f64; 2],
}

/// Kind of aerodynamic model (see `crate::parts::aero` for the equations and their signs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum AeroKind {
    /// The paper vehicle's shorthand for an axisymmetric vehicle: axial force, normal-force
    /// slope at the centre of pressure, pitch and yaw damping (columns `ca` — or its synonym
    /// `cd` —, `cn_alpha_per_rad`, `x_cp_m`, `cmq_per_rad`).
    #[default]
    Axisymmetric,
    /// A tumbling body: drag only along the air-relative velocity (column `cd`, or its synonym
    /// `ca`; not both).
    Tumbling,
    /// Every term of the paper's equations 4 and 6, by name (columns such as `cx0`,
    /// `cy_alpha_per_rad`, `mx_wx_per_rad`; `cd0`, `cl_alpha_per_rad`, ... in wind axes).
    Full,
}

/// The axes a `full` configuration's force coefficients are resolved in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum ForceAxesSpec {
    /// Body axes: C_x (resistance), C_y, C_z.
    #[default]
    Body,
    /// Wind axes: C_D (drag), C_L (lift), C_S (side force).
    Wind,
}

/// An aerodynamic configuration (the paper's equations 3–6).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Model kind.
    #[serde(default)]
    pub kind: AeroKind,
    /// Each set of segments flying together that this configuration describes.
    pub stacks: Vec<Vec<String>>,
    /// Segment the load acts on and whose frame the moment reference point (and the centre of
    /// pressure) is given in (default: the root of the set that flies).
    #[serde(default)]
    pub acts_on: Option<String>,
    /// Reference area S, m².
    pub reference_area_m2: f64,
    /// Reference length L of the moments and of the dimensionless rates ω̄ = ω L / 2V, m.
    #[serde(default)]
    pub reference_length_m: f64,
    /// One reference length per body axis (roll x, yaw y, pitch z), m, instead of the one L:
    /// e.g. the span for roll and yaw and the chord for pitch.
    #[serde(default)]
    pub reference_lengths_m: Option<[f64; 3]>,
    /// Moment reference point in the acting segment's frame, m (`full` kind; default its
    /// origin). The moments of the table are about it; they are carried to the moving centre
    /// of mass.
    #[serde(default)]
    pub moment_reference_m: Option<[f64; 3]>,
    /// The axes of the force coefficients (`full` kind): `body` (default) or `wind`.
    #[serde(default)]
    pub force_axes: Option<ForceAxesSpec>,
    /// CSV of coefficients against `mach`, or in long form against `mach` and `alpha_deg` (or
    /// `alpha_total_deg`, the total angle of attack), one row per grid point. Its columns
    /// depend on its `kind` ([`AeroKind`]).
    pub table: String,
    /// Scale of the axial-force (resistance, drag) coefficients (1 nominal; what a dispersion
    /// varies).
    #[serde(default = "one")]
    pub ca_scale: f64,
    /// Scale of the normal-force (lift and side-force) slopes and their static moments (1
    /// nominal; the centre of pressure stays).
    #[serde(default = "one")]
    pub cn_scale: f64,
}

/// Separation device of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum DeviceKind {
    /// The joint is removed at the command.
    #[default]
    ExplosiveBolts,
    /// A prismatic constraint along the rail for its length, then free.
    GuideRail,
    /// Small motors on the departing segment push it away.
    SeparationRockets,
}

/// A mechanical joint between a segment and its parent.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// The two segments: `[parent, child]`.
    pub between: [String; 2],
    /// Separation device.
    #[serde(default)]
    pub device: DeviceKind,
    /// Joint point in the parent's frame, m (default: the child's origin).
    #[serde(default)]
    pub at_m: Option<[f64; 3]>,
    /// Guide rail: direction of travel of the child in the parent frame (unit vector).
    #[serde(default)]
    pub rail_axis: Option<[f64; 3]>,
    /// Guide rail: length, m.
    #[serde(default)]
    pub rail_length_m: Option<f64>,
    /// Separation rockets on the departing segment.
    #[serde(default)]
    pub rockets: Vec<SeparationRocketSpec>,
    /// Which of `between` carries the separation rockets: the child (the default, e.g. a
    /// booster pushed away by its nose motors) or the parent (e.g. retro-rockets on a spent
    /// lower stage that back it away from the upper stage above it).
    #[serde(default)]
    pub rockets_on: Option<String>,
    /// Minimum clearance after separation before a re-contact is reported, m.
    #[serde(default)]
    pub clearance_m: Option<f64>,
    /// Window after separation over which the clearance is checked, s.
    #[serde(default)]
    pub clearance_window_s: Option<f64>,
}

/// A separation rocket motor.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SeparationRocketSpec {
    /// Mounting point on the departing segment, its frame, m.
    pub at_m: [f64; 3],
    /// Thrust direction in the departing segment's frame (unit vector before cant).
    pub direction: [f64; 3],
    /// Cant angle, degrees.
    #[serde(default)]
    pub cant_deg: f64,
    /// CSV of thrust against burn time (`burn_time_s,thrust_N`).
    pub thrust_table: String,
}

/// Noise distribution of a sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum NoiseKind {
    /// Uniform with the declared standard deviation (the paper's choice).
    #[default]
    Uniform,
    /// Gaussian.
    Gaussian,
}

/// An IMU: accelerometer and gyro triads fixed to a segment.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// `imu`.
    pub kind: SensorKind,
    /// Segment it is fixed to.
    pub segment: String,
    /// Mounting point in the segment frame, m.
    #[serde(default)]
    pub at_m: [f64; 3],
    /// Noise distribution.
    #[serde(default)]
    pub noise: NoiseKind,
    /// Accelerometer bias, m/s², per axis.
    #[serde(default)]
    pub accel_bias_m_s2: [f64; 3],
    /// Accelerometer scale-factor error, ppm.
    #[serde(default)]
    pub accel_scale_ppm: [f64; 3],
    /// Accelerometer misalignment (small angles about x, y, z), rad.
    #[serde(default)]
    pub accel_misalignment_rad: [f64; 3],
    /// Accelerometer white noise (velocity random walk), m/s/√s.
    #[serde(default)]
    pub accel_noise_m_s_sqrt_s: f64,
    /// Accelerometer bias random walk, m/s²/√s.
    #[serde(default)]
    pub accel_bias_walk_m_s2_sqrt_s: f64,
    /// Δv quantum, m/s.
    #[serde(default)]
    pub accel_quantum_m_s: f64,
    /// Gyro bias, rad/s, per axis.
    #[serde(default)]
    pub gyro_bias_rad_s: [f64; 3],
    /// Gyro scale-factor error, ppm.
    #[serde(default)]
    pub gyro_scale_ppm: [f64; 3],
    /// Gyro misalignment, rad.
    #[serde(default)]
    pub gyro_misalignment_rad: [f64; 3],
    /// Gyro white noise (angle random walk), rad/√s.
    #[serde(default)]
    pub gyro_noise_rad_sqrt_s: f64,
    /// Gyro bias random walk, rad/s/√s.
    #[serde(default)]
    pub gyro_bias_walk_rad_s_sqrt_s: f64,
    /// Δθ quantum, rad.
    #[serde(default)]
    pub gyro_quantum_rad: f64,
    /// Initial alignment error (about x, y, z), rad.
    #[serde(default)]
    pub alignment_error_rad: [f64; 3],
}

/// Sensor kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// Inertial measurement unit.
    Imu,
}

/// A second-order gimbal actuator, both axes alike.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    /// Natural frequency, rad/s.
    pub natural_frequency_rad_s: f64,
    /// Damping ratio.
    pub damping: f64,
    /// Rate limit, degrees/s.
    pub rate_limit_deg_s: f64,
    /// Position limit, degrees.
    pub limit_deg: f64,
}

/// `[computer]`: the flight computer.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ComputerSpec {
    /// Cycle, s (a multiple of dt).
    #[serde(default = "default_cycle")]
    pub cycle_s: f64,
    /// IMU read first (the phase manager may switch it).
    #[serde(default)]
    pub imu: Option<String>,
    /// Guidance.
    pub guidance: GuidanceSpec,
    /// Attitude control (none: the point-mass granularity needs none).
    #[serde(default)]
    pub control: Option<ControlSpec>,
    /// Control allocation per phase name; an allocation is active while any of its engines
    /// burns.
    #[serde(default)]
    pub allocation: Named<AllocationSpec>,
    /// Reaction control for the coasts, switched by the sequence's `rcs` actions.
    #[serde(default)]
    pub rcs: Option<RcsSpec>,
}

/// Reaction-control attitude hold: torque = −(kp·Δangle + kd·Δrate) per axis (roll about x,
/// yaw about y, pitch about z), saturated.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct RcsSpec {
    /// Proportional gains about body x, y, z, N·m/rad.
    pub kp_n_m_per_rad: [f64; 3],
    /// Rate gains about body x, y, z, N·m·s/rad.
    pub kd_n_m_s_per_rad: [f64; 3],
    /// Largest torque about body x, y, z, N·m.
    pub max_torque_n_m: [f64; 3],
}

/// Guidance: program angles and the cut-off functional.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct GuidanceSpec {
    /// CSV `time_s,pitch_deg` (linear, held outside).
    pub pitch_program: String,
    /// CSV `time_s,yaw_deg` (default zero).
    #[serde(default)]
    pub yaw_program: Option<String>,
    /// CSV `time_s,roll_deg` (default zero).
    #[serde(default)]
    pub roll_program: Option<String>,
    /// Perturbation-guidance cut-off gains: a one-row CSV `k_x,k_y,k_z,k_vx_s,k_vy_s,k_vz_s,
    /// j_nominal_m,t_nominal_s`, written by `rocketsim guidance design`.
    #[serde(default)]
    pub cutoff_gains: Option<String>,
    /// Nominal cut-off time the gains are designed at, s.
    #[serde(default)]
    pub nominal_cutoff_s: Option<f64>,
    /// Lateral guidance gains on the predicted impact cross-range error and its rate, rad per m
    /// and rad per m/s (the yaw program is steered by their sum).
    #[serde(default)]
    pub lateral_gains: Option<[f64; 2]>,
    /// CSV `time_s,crossrange_m`: the predicted cross-range H = h·(r, v) along the nominal
    /// trajectory, which lateral guidance holds (written by `rocketsim guidance design`).
    #[serde(default)]
    pub lateral_nominal: Option<String>,
    /// Lateral guidance steers from this time on, s (default: from the start).
    #[serde(default)]
    pub lateral_from_s: Option<f64>,
    /// Largest yaw correction of lateral guidance, degrees.
    #[serde(default = "default_lateral_limit")]
    pub lateral_limit_deg: f64,
}

/// Attitude control: δ = a0(t)·Δangle + a1(t)·rate, then a first-order filter.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// CSV `time_s,a0_pitch,a1_pitch_s,a0_yaw,a1_yaw_s,a0_roll,a1_roll_s`.
    pub gains: String,
    /// Time constant of the output filter, s.
    #[serde(default)]
    pub filter_tau_s: f64,
}

/// Allocation from channel commands (pitch, yaw, roll) to engine swing angles.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AllocationSpec {
    /// Engines driven in this phase.
    pub engines: Vec<String>,
    /// One row per engine and gimbal axis (δy then δz for each engine), three columns
    /// (pitch, yaw, roll).
    pub matrix: Vec<[f64; 3]>,
}

/// A bus: a dual-redundant MIL-STD-1553B bus with its terminals (polled once per computer
/// cycle, a minor frame), or the "458" serial link to the boosters.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct BusSpec {
    /// `mil-std-1553b` or `serial-458`.
    pub kind: BusKind,
    /// 1553B: remote terminals by name (the names `--fault` uses), polled in each minor
    /// frame in the order of their names.
    #[serde(default)]
    pub terminals: Named<TerminalSpec>,
    /// 1553B: minor frames in a major frame (default 1).
    #[serde(default)]
    pub minor_frames: Option<usize>,
    /// 1553B: RT response dead time (end of the last word to the status word's sync), µs
    /// (2..=10, the standard's 4..=12 µs mid-parity to mid-sync; default 8).
    #[serde(default)]
    pub response_us: Option<f64>,
    /// 1553B: intermessage gap as dead time, µs (at least 2, the standard's 4 µs mid-parity to
    /// mid-sync; default 4).
    #[serde(default)]
    pub intermessage_gap_us: Option<f64>,
    /// 458: bit rate, bit/s.
    #[serde(default)]
    pub baud: Option<f64>,
    /// 458: data bits per character (8).
    #[serde(default)]
    pub data_bits: Option<u8>,
    /// 458: `none`, `even` or `odd`.
    #[serde(default)]
    pub parity: Option<crate::bus::Parity>,
    /// 458: stop bits, 1 or 2.
    #[serde(default)]
    pub stop_bits: Option<u8>,
    /// 458: the computer's node address.
    #[serde(default)]
    pub source: Option<u8>,
    /// 458: the boosters' servo controllers' node address.
    #[serde(default)]
    pub destination: Option<u8>,
    /// 458: the engines whose swing angles it carries.
    #[serde(default)]
    pub engines: Vec<String>,
    /// The bus's interface control document: every message it carries (`[[buses.NAME.messages]]`).
    /// None declared: the default layout (one 16-bit word per value, scaled by `[scaling]`).
    #[serde(default)]
    pub messages: Vec<MessageSpec>,
}

/// `[[buses.NAME.messages]]`: one message of a bus's interface control document.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct MessageSpec {
    /// The message's name (the ICD's; `bus_decoded.csv` names it).
    pub name: String,
    /// What it carries: `imu-increments`, `servo-commands`, `servo-measured`, `sequencer`
    /// (1553B) or `booster-commands` (458).
    pub payload: String,
    /// 1553B: the terminal it goes to or comes from.
    #[serde(default)]
    pub terminal: Option<String>,
    /// 1553B: the subaddress, 1..=30.
    #[serde(default)]
    pub subaddress: Option<u8>,
    /// 1553B: `bc-to-rt` or `rt-to-bc` (what the payload is: an IMU's increments and the
    /// measured angles come from the RT).
    #[serde(default)]
    pub direction: Option<String>,
    /// 458: the frame's message id.
    #[serde(default)]
    pub id: Option<u8>,
    /// Data words (default: up to the last field's word).
    #[serde(default)]
    pub words: Option<usize>,
    /// 1553B: how often it is sent, Hz: the computer's rate over a whole number of minor
    /// frames that divides the major frame (default the terminal's `every`).
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// 1553B: the first minor frame it is sent in (default the terminal's `offset`).
    #[serde(default)]
    pub offset: Option<usize>,
    /// Its fields: every value of the payload, each once.
    pub fields: Vec<FieldSpec>,
}

/// One field of a declared message.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// The payload value it carries (`dv_x`, `ENGINE_dy`, `height`, `event`...).
    pub name: String,
    /// Its data word, 0-based (458: the payload's 16-bit big-endian words).
    pub word: usize,
    /// Its most and least significant bits in the word, `[msb, lsb]`, 15..=0 (default
    /// `[15, 0]`, the whole word).
    #[serde(default)]
    pub bits: Option<[u8; 2]>,
    /// Value of one count, in `unit`.
    pub lsb: f64,
    /// Two's complement (true) or unsigned (false).
    pub signed: bool,
    /// The value's unit: `m/s`, `ft/s`; `rad`, `mrad`, `urad`, `deg`; `m`, `km`, `ft`; `1`.
    pub unit: String,
}

/// Bus kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum BusKind {
    /// MIL-STD-1553B, dual redundant.
    #[serde(rename = "mil-std-1553b")]
    MilStd1553b,
    /// The "458" framed serial link.
    #[serde(rename = "serial-458")]
    Serial458,
}

/// A remote terminal of a 1553B bus: exactly one of `imu`, `engines`, `sequencer`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct TerminalSpec {
    /// RT address, 0..=30 (31 is broadcast).
    pub rt: u8,
    /// An IMU: its sensor name.
    #[serde(default)]
    pub imu: Option<String>,
    /// A servo controller: the engines it drives.
    #[serde(default)]
    pub engines: Vec<String>,
    /// The sequencer (ignition, cut-off, release, separation discretes).
    #[serde(default)]
    pub sequencer: bool,
    /// Polled every this many minor frames (default 1).
    #[serde(default)]
    pub every: Option<usize>,
    /// First minor frame it is polled in (default 0).
    #[serde(default)]
    pub offset: Option<usize>,
}

/// `[limits]`: the envelope of the vehicle proper; leaving it stops the run with an error
/// event naming the time, the body and the quantity. Checked on every recorded sample (at the
/// record interval and at every event).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest total angle of attack, degrees, checked where the dynamic pressure is above
    /// `alpha_above_q_pa`.
    #[serde(default)]
    pub max_alpha_deg: Option<f64>,
    /// Dynamic pressure above which the angle of attack is checked, Pa (default 1000).
    #[serde(default)]
    pub alpha_above_q_pa: Option<f64>,
    /// Largest body rate magnitude, degrees/s.
    #[serde(default)]
    pub max_rate_deg_s: Option<f64>,
}

/// `[scaling]`: the fixed-point scaling of each quantity on the buses, declared once.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ScalingSpec {
    /// Velocity increments, LSB in m/s (default 1e-4, signed 16 bits).
    #[serde(default)]
    pub delta_v: Option<crate::bus::FixedPoint>,
    /// Angle increments, LSB in rad (default 1e-7, signed 16 bits).
    #[serde(default)]
    pub delta_theta: Option<crate::bus::FixedPoint>,
    /// Swing angles, LSB in rad (default 1e-4, signed 16 bits).
    #[serde(default)]
    pub gimbal: Option<crate::bus::FixedPoint>,
    /// Height, LSB in m (default 4, unsigned 16 bits: 0..262 km).
    #[serde(default)]
    pub height: Option<crate::bus::FixedPoint>,
}

/// `[[faults]]`: a fault injected into the avionics from a time on.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// A terminal's name, `bus-a` / `bus-b`, or the 458 link's name.
    pub target: String,
    /// The fault, one of [`crate::model::network::FaultKind::NAMES`]: `no-response`, `parity`,
    /// `message-error`, `illegal-command` (terminals), `lost` (buses), `corrupt`, `drop`,
    /// `insert`, `framing`, `dead` (the 458 link).
    pub kind: String,
    /// From when, s.
    pub at_s: f64,
}

/// One event of the sequence. Exactly one trigger: `at_s`, `after`, or `when`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// Unique name.
    pub name: String,
    /// Fires at this time, s.
    #[serde(default)]
    pub at_s: Option<f64>,
    /// Fires `delay_s` after the named event.
    #[serde(default)]
    pub after: Option<String>,
    /// Delay after `after`, s.
    #[serde(default)]
    pub delay_s: f64,
    /// Fires when a condition becomes true.
    #[serde(default)]
    pub when: Option<ConditionSpec>,
    /// Why, in words (reported as the event's cause).
    #[serde(default)]
    pub note: Option<String>,
    /// Engines to ignite.
    #[serde(default)]
    pub ignite: Vec<String>,
    /// Engines to cut off.
    #[serde(default)]
    pub cutoff: Vec<String>,
    /// Joints to separate.
    #[serde(default)]
    pub separate: Vec<String>,
    /// Release the hold-down.
    #[serde(default)]
    pub release: bool,
    /// Switch the computer to this IMU.
    #[serde(default)]
    pub switch_imu: Option<String>,
    /// Switch the reaction-control attitude hold on (true) or off (false).
    #[serde(default)]
    pub rcs: Option<bool>,
    /// End the run.
    #[serde(default)]
    pub end: bool,
}

/// A state-dependent trigger. Exactly one of the forms.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    /// True when any of these tanks has fallen to its level sensor.
    #[serde(default)]
    pub level_sensor: Option<Vec<String>>,
    /// A quantity (`altitude_m`, `speed_m_s`, `airspeed_m_s`, `mach`, `dynamic_pressure_pa`,
    /// or any `trajectory.csv` column of the vehicle proper by its name: `vertical_speed_m_s`,
    /// `flight_path_angle_deg`, `thrust_n`, `mass_kg`, …) crossing `above` or `below`.
    #[serde(default)]
    pub quantity: Option<String>,
    /// Threshold the quantity rises above, in the quantity's unit.
    #[serde(default)]
    pub above: Option<f64>,
    /// Threshold the quantity falls below, in the quantity's unit.
    #[serde(default)]
    pub below: Option<f64>,
    /// The perturbation-guidance cut-off function reaching its target.
    #[serde(default)]
    pub guidance_cutoff: Option<bool>,
}

/// `[reference]`: a published trajectory to compare with.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// CSV `time_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,source`.
    pub table: String,
    /// Value of `source` that marks the rows to compare with.
    pub source: String,
    /// Why some components are expected to differ (printed under the comparison).
    #[serde(default)]
    pub note: Option<String>,
}

fn default_true() -> bool {
    true
}
fn one() -> f64 {
    1.0
}
fn default_dt() -> f64 {
    0.01
}
fn default_end() -> f64 {
    1000.0
}
fn default_record() -> f64 {
    0.1
}
fn default_lateral_limit() -> f64 {
    5.0
}

fn default_cycle() -> f64 {
    0.02
}
fn default_epoch() -> String {
    "2000-01-01 12:00:00".to_string()
}

//! The variables an importer of the FMU sees: one list, read by the model description that
//! declares them and by the instance that serves them, so the two cannot disagree.

use crate::model::Vehicle;
use crate::record::Sample;
use crate::sim::Fidelity;

/// The FMI type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
}

impl VarType {
    /// The element name in the model description.
    pub fn xml_name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// What a variable is to the importer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Computed by the FMU at every communication point.
    Output,
    /// Set by the importer, read at the start of every `fmi2DoStep`.
    Input,
    /// Set before initialisation, fixed during the run.
    Parameter,
}

/// Where a variable's value lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Column `i` of [`Sample::COLUMNS`], of the vehicle proper.
    Column(usize),
    /// The navigated position (`k` = 0..3) or velocity (3..6): truth plus the navigation error.
    Navigated(usize),
    /// The run has ended.
    Finished,
    /// Declared sequence event `i` has fired.
    Event(usize),
    /// A built-in event ([`crate::model::run::IMPACT_EVENT`], [`crate::model::run::RAIL_EXIT_EVENT`]) has fired.
    BuiltIn(&'static str),
    /// Attitude command `k` (pitch, yaw, roll), deg.
    AttitudeCommand(usize),
    /// Whether the attitude commands replace the programme's.
    UseExternalAttitude,
    /// Swing angle `axis` (0: y, 1: z) of engine `engine`, deg.
    Gimbal {
        /// Engine index.
        engine: usize,
        /// 0: about y (δy), 1: about z (δz).
        axis: usize,
    },
    /// Whether the gimbal inputs replace the flight computer's commands.
    UseExternalGimbals,
    /// Added wind, north (0) or east (1), m/s.
    Wind(usize),
    /// The run's master seed.
    Seed,
    /// `key=value; …` overrides of the vehicle file.
    Overrides,
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name (flat naming convention).
    pub name: String,
    /// Value reference: its index in [`variables`].
    pub vr: u32,
    /// FMI type.
    pub ty: VarType,
    /// Output, input or parameter.
    pub causality: Causality,
    /// Unit (one of [`UNITS`]), if it has one.
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: String,
    /// Start value of an input or parameter, as written in the model description.
    pub start: Option<String>,
    /// Where its value lives.
    pub role: Role,
}

/// The units the variables use: name and its SI base-unit exponents (kg, m, s, rad) and
/// factor, as `<BaseUnit>` writes them.
pub const UNITS: &[(&str, [i32; 4], f64)] = &[
    ("m", [0, 1, 0, 0], 1.0),
    ("m/s", [0, 1, -1, 0], 1.0),
    ("kg", [1, 0, 0, 0], 1.0),
    ("deg", [0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ("rad/s", [0, 0, -1, 1], 1.0),
    ("Pa", [1, -1, -2, 0], 1.0),
    ("N", [1, 1, -2, 0], 1.0),
    ("J/kg", [0, 2, -2, 0], 1.0),
];

/// The unit of a `trajectory.csv` column, from its name's suffix.
fn column_unit(name: &str) -> Option<&'static str> {
    crate::units::unit_of(name)
}

/// Whether a run of `vehicle` at `fidelity` has a flight computer whose swing-angle commands
/// an importer can replace.
pub fn has_computer(vehicle: &Vehicle, fidelity: Fidelity) -> bool {
    fidelity != Fidelity::PointMass && vehicle.computer.is_some() && !vehicle.imus.is_empty()
}

/// The variables of an FMU of `vehicle` flown at `fidelity`, in value-reference order.
pub fn variables(vehicle: &Vehicle, fidelity: Fidelity) -> Vec<Variable> {
    let mut out: Vec<Variable> = Vec::new();
    let mut push = |name: String,
                    ty: VarType,
                    causality: Causality,
                    unit: Option<&'static str>,
                    description: String,
                    start: Option<String>,
                    role: Role| {
        let vr = out.len() as u32;
        out.push(Variable {
            name,
            vr,
            ty,
            causality,
            unit,
            description,
            start,
            role,
        });
    };
    use Causality::{Input, Output, Parameter};
    use VarType::{Boolean, Integer, Real, String as Str};
    for (i, c) in Sample::COLUMNS.iter().enumerate().skip(1) {
        push(
            c.to_string(),
            Real,
            Output,
            column_unit(c),
            format!("`{c}` of the vehicle proper, as in trajectory.csv"),
            None,
            Role::Column(i),
        );
    }
    for (k, (c, what)) in [
        ("nav_x_m", "position x"),
        ("nav_y_m", "position y"),
        ("nav_z_m", "position z"),
        ("nav_vx_m_s", "velocity x"),
        ("nav_vy_m_s", "velocity y"),
        ("nav_vz_m_s", "velocity z"),
    ]
    .iter()
    .enumerate()
    {
        push(
            c.to_string(),
            Real,
            Output,
            column_unit(c),
            format!(
                "navigated {what} in the launch frame (truth plus the navigation error; truth without a computer)"
            ),
            None,
            Role::Navigated(k),
        );
    }
    push(
        "finished".into(),
        Boolean,
        Output,
        None,
        "the run has ended (its `end` event, its end time or a guard): outputs are held".into(),
        None,
        Role::Finished,
    );
    for (i, e) in vehicle.sequence.iter().enumerate() {
        push(
            format!("event_{}", e.name),
            Boolean,
            Output,
            None,
            format!("the sequence event `{}` has fired", e.name),
            None,
            Role::Event(i),
        );
    }
    if vehicle.initial.rail.is_some() {
        push(
            format!("event_{}", crate::model::run::RAIL_EXIT_EVENT),
            Boolean,
            Output,
            None,
            "the vehicle has left its launch rail".into(),
            None,
            Role::BuiltIn(crate::model::run::RAIL_EXIT_EVENT),
        );
    }
    push(
        format!("event_{}", crate::model::run::IMPACT_EVENT),
        Boolean,
        Output,
        None,
        "the vehicle proper has reached the ground (the run's end)".into(),
        None,
        Role::BuiltIn(crate::model::run::IMPACT_EVENT),
    );
    for (k, c) in ["pitch_cmd_deg", "yaw_cmd_deg", "roll_cmd_deg"]
        .iter()
        .enumerate()
    {
        push(
            c.to_string(),
            Real,
            Input,
            Some("deg"),
            format!(
                "{} command in the launch frame (as `{}_program_deg`), flown when use_external_attitude",
                ["pitch", "yaw", "roll"][k],
                ["pitch", "yaw", "roll"][k]
            ),
            Some("0".into()),
            Role::AttitudeCommand(k),
        );
    }
    push(
        "use_external_attitude".into(),
        Boolean,
        Input,
        None,
        "the attitude commands replace the programme's angles; the vehicle's own control loop flies them".into(),
        Some("false".into()),
        Role::UseExternalAttitude,
    );
    if has_computer(vehicle, fidelity) {
        for (e, engine) in vehicle.engines.iter().enumerate() {
            for (axis, a) in ["y", "z"].iter().enumerate() {
                push(
                    format!("gimbal_{}_{a}_deg", engine.name),
                    Real,
                    Input,
                    Some("deg"),
                    format!(
                        "swing angle δ{a} of `{}`, flown by its servo when use_external_gimbals",
                        engine.name
                    ),
                    Some("0".into()),
                    Role::Gimbal { engine: e, axis },
                );
            }
        }
        push(
            "use_external_gimbals".into(),
            Boolean,
            Input,
            None,
            "the gimbal inputs replace the flight computer's swing-angle commands".into(),
            Some("false".into()),
            Role::UseExternalGimbals,
        );
    }
    for (k, d) in ["north", "east"].iter().enumerate() {
        push(
            format!("wind_{d}_m_s"),
            Real,
            Input,
            Some("m/s"),
            format!(
                "{d}ward velocity the air moves with, added to the declared wind at every altitude"
            ),
            Some("0".into()),
            Role::Wind(k),
        );
    }
    push(
        "seed".into(),
        Integer,
        Parameter,
        None,
        "master seed of every random stream (sensor noise), ≥ 0".into(),
        Some("0".into()),
        Role::Seed,
    );
    push(
        "overrides".into(),
        Str,
        Parameter,
        None,
        "changes to the vehicle file, `key=value; key=value` (the keys of campaign files)".into(),
        Some(String::new()),
        Role::Overrides,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_has_the_unit_its_name_says_and_names_are_unique() {
        let v = Vehicle::paper().expect("paper vehicle");
        let vars = variables(&v, Fidelity::RigidBody);
        let unit = |n: &str| vars.iter().find(|x| x.name == n).and_then(|x| x.unit);
        assert_eq!(unit("vx_m_s"), Some("m/s"));
        assert_eq!(unit("x_m"), Some("m"));
        assert_eq!(unit("p_rad_s"), Some("rad/s"));
        assert_eq!(unit("dynamic_pressure_pa"), Some("Pa"));
        assert_eq!(unit("thrust_n"), Some("N"));
        assert_eq!(unit("mach"), None);
        assert_eq!(unit("q_w"), None);
        let mut names: Vec<&str> = vars.iter().map(|x| x.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), vars.len());
        for (i, x) in vars.iter().enumerate() {
            assert_eq!(x.vr as usize, i);
            assert!(x.unit.is_none_or(|u| UNITS.iter().any(|(n, ..)| *n == u)));
        }
        // Two inputs per engine with a computer to command; none at the point mass.
        let gimbals = |f| {
            variables(&v, f)
                .iter()
                .filter(|x| matches!(x.role, Role::Gimbal { .. }))
                .count()
        };
        assert_eq!(gimbals(Fidelity::RigidBody), 2 * v.engines.len());
        assert_eq!(gimbals(Fidelity::PointMass), 0);
    }
}

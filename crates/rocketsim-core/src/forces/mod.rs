//! One sum of forces and moments for every granularity (DESIGN.md §2): the pattern of
//! Basilisk's effector list summed for both its point-mass and 6-DOF hubs, of JSBSim's single
//! summation in FGAircraft.
//!
//! A granularity describes each flying body by its kinematic state ([`BodyState`]); [`sum`]
//! returns every force on it as a force at a point of one of its segments, or a torque on a
//! segment ([`ForceSum`]), with the air data and the propellant flows that come with them.
//! The granularities only assemble:
//!
//! * the rigid body takes the resultant about its centre of mass ([`ForceSum::resultant`]);
//! * the multibody applies each force at its point of its segment's rapier body, each torque
//!   to its segment;
//! * the point mass takes the resultant force with the programme attitude, and by an explicit
//!   convention of that granularity only the drag of the aerodynamics, along −v_rel (wind
//!   axes): the paper's standard trajectory ([`AeroLoads::DragOnly`]).
//!
//! Gravity is not in the sum: it is a field, [`gravity`], which each granularity samples at
//! every centre of mass it integrates (the multibody's segments each at their own).
//!
//! What is summed, in order: propulsion (thrust with altitude compensation, gimbal and
//! misalignment, [`propulsion`]); the configuration's aerodynamics (eqs 3–6, [`aero`]); the
//! separation rockets of the joints let go ([`separation`]); the reaction-control torque on
//! the vehicle proper; and −İ·ω, the rate of the inertia as the tanks drain (Euler's equation
//! for a body of changing mass; jet damping is not modelled).
//!
//! The launch rail is a constraint, not a term of the sum: [`launch_rail`] projects each
//! granularity's free step onto the rail, the same function for all three.

pub mod aero;
pub mod air;
pub mod configuration;
pub mod launch_rail;
pub mod propulsion;
pub mod separation;

pub use air::AirData;
pub use configuration::{Config, EngineState};

use crate::env::Environment;
use crate::model::{StackMass, Vehicle};
use crate::na::{UnitQuaternion, Vector3};

/// Where a force or torque comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Engine (index into the vehicle's engines).
    Engine(usize),
    /// Aerodynamic configuration (index into the vehicle's aero models).
    Aero(usize),
    /// A separation rocket: (joint, rocket of that joint).
    SeparationRocket(usize, usize),
    /// The reaction-control hold.
    Rcs,
    /// −İ·ω: the rate of the inertia tensor as the tanks drain.
    InertiaRate,
}

/// A force applied at a point of a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// What pushes.
    pub source: Source,
    /// The segment it acts on.
    pub segment: usize,
    /// The point of application in the stack frame, m (segment frames are parallel to it).
    pub at_m: Vector3<f64>,
    /// The force in body axes, N.
    pub force_b: Vector3<f64>,
}

/// A pure torque on a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torque {
    /// What turns.
    pub source: Source,
    /// The segment it acts on.
    pub segment: usize,
    /// The torque in body axes, N·m.
    pub torque_b: Vector3<f64>,
}

/// The kinematic state of one flying body (a set of segments held together) as the force
/// models see it.
#[derive(Debug, Clone, Copy)]
pub struct BodyState<'a> {
    /// Its segments (sorted indices).
    pub segments: &'a [usize],
    /// The segment that carries the others (its parent is outside the set).
    pub root: usize,
    /// Whether this body is the vehicle proper (the flight computer's RCS acts on it).
    pub proper: bool,
    /// Centre of mass in L, m.
    pub r_cg: Vector3<f64>,
    /// Inertial velocity of the centre of mass in L, m/s.
    pub v_cg: Vector3<f64>,
    /// Attitude: maps body-axis components to launch-frame components (v_L = q v_b q*).
    pub q: UnitQuaternion<f64>,
    /// Inertial angular velocity, body axes, rad/s.
    pub w_b: Vector3<f64>,
    /// Centre of mass in the stack frame, m (where the drag of a tumbling body acts; a
    /// granularity without rotation, which takes only the resultant force, may give any point).
    pub cg_m: Vector3<f64>,
    /// Mass, kg (for the inertia rate, with `cg_m`; a granularity without rotation may give 0).
    pub mass_kg: f64,
    /// Propellant per tank, kg (for the inertia rate).
    pub propellant: &'a [f64],
    /// The body's mass as it keeps it for its set of segments, if it does (the inertia rate
    /// then comes from its polynomials; otherwise from the vehicle's tanks).
    pub stack: Option<&'a StackMass>,
}

/// How much of the aerodynamics a granularity takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AeroLoads {
    /// Every term of eqs 3–6 (rigid body, multibody).
    Full,
    /// The drag at zero incidence along −v_rel, nothing else: the point mass's convention (the
    /// paper's standard trajectory, `shared/reference/README.md` §2), a trimmed vehicle whose
    /// lift and moments it does not model.
    DragOnly,
}

/// Every force and torque on one body at one instant, with what came with them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForceSum {
    /// Air data at the body's centre of mass.
    pub air: AirData,
    /// Forces at points.
    pub forces: Vec<PointForce>,
    /// Pure torques.
    pub torques: Vec<Torque>,
    /// Total thrust of the engines (magnitudes), N.
    pub thrust_n: f64,
    /// Propellant flow per tank, kg/s (negative: draining).
    pub flows: Vec<f64>,
    /// How fast the centre of mass moves through the structure as the tanks drain, stack
    /// frame, m/s (found with the inertia rate; zero when the body does not turn, where no
    /// granularity needs it).
    pub cg_rate_m_s: Vector3<f64>,
    /// The engines' last thrust directions (not part of the sum's value).
    directions: propulsion::DirectionCache,
    /// The engines' last curve samples (not part of the sum's value).
    curves: propulsion::CurveCache,
    /// What the state alone gave, kept for [`resum_actuated`]: each burning engine's index
    /// and thrust, N, in the order their forces are listed.
    engines: Vec<(usize, f64)>,
    /// The same: −İ·ω, body axes, N·m (when the body turns while its tanks drain).
    inertia_torque_b: Option<Vector3<f64>>,
    /// The same: the aerodynamics, once listed, when they do not depend on the actuators.
    aero_of_state: Option<aero::Loads>,
}

impl ForceSum {
    /// An empty sum for a vehicle with `tanks` tanks.
    pub fn new(tanks: usize) -> ForceSum {
        ForceSum {
            flows: vec![0.0; tanks],
            ..ForceSum::default()
        }
    }

    fn clear(&mut self, tanks: usize) {
        self.forces.clear();
        self.torques.clear();
        self.engines.clear();
        self.inertia_torque_b = None;
        self.aero_of_state = None;
        self.thrust_n = 0.0;
        self.cg_rate_m_s = Vector3::zeros();
        self.flows.clear();
        self.flows.resize(tanks, 0.0);
    }

    /// Takes `other`'s kept thrust directions (a cache: the sum's value does not change).
    /// An integrator whose stages sum into another buffer than the kept sum of the step's
    /// start, under the same swing angles, then finds there the directions that sum just
    /// computed instead of computing the same trigonometry again (the servos move every
    /// step, so each of the swung engines' directions was computed twice a step).
    pub fn share_directions(&mut self, other: &ForceSum) {
        self.directions.clone_from(&other.directions);
    }

    /// Takes `other`'s kept curve samples (a cache, as [`ForceSum::share_directions`]): a
    /// sum at the time of `other`'s, in another buffer, finds the engines' curves there.
    pub fn share_curves(&mut self, other: &ForceSum) {
        self.curves.clone_from(&other.curves);
    }

    /// The resultant force, body axes, N.
    pub fn force_b(&self) -> Vector3<f64> {
        self.forces.iter().map(|f| f.force_b).sum()
    }

    /// The resultant force and its moment about the point `about_m` of the stack frame, body
    /// axes (N, N·m).
    pub fn resultant(&self, about_m: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for f in &self.forces {
            force += f.force_b;
            moment += (f.at_m - about_m).cross(&f.force_b);
        }
        for t in &self.torques {
            moment += t.torque_b;
        }
        (force, moment)
    }

    /// The resultant of the forces of one source kind alone and its moment about `about_m`
    /// (for tests and diagnostics).
    pub fn resultant_of(
        &self,
        about_m: &Vector3<f64>,
        of: impl Fn(&Source) -> bool,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for f in self.forces.iter().filter(|f| of(&f.source)) {
            force += f.force_b;
            moment += (f.at_m - about_m).cross(&f.force_b);
        }
        for t in self.torques.iter().filter(|t| of(&t.source)) {
            moment += t.torque_b;
        }
        (force, moment)
    }
}

/// Gravity at `r` (L, m): the acceleration field every granularity samples at each centre of
/// mass it integrates, m/s².
pub fn gravity(env: &Environment, r: &Vector3<f64>) -> Vector3<f64> {
    env.gravity_at(r)
}

/// Sums every force and torque on `body` at time `t` under the configuration `cfg` into `out`
/// (its buffers are reused: no allocation once they have grown).
pub fn sum(
    v: &Vehicle,
    cfg: &Config,
    body: &BodyState,
    t: f64,
    aero_loads: AeroLoads,
    out: &mut ForceSum,
) {
    out.clear(v.tanks.len());
    out.air = AirData::at(&v.environment, &body.r_cg, &body.v_cg, &body.q, t);
    propulsion::outputs(v, cfg, body, t, out);
    if let Some((torque_b, cg_rate)) = inertia_rate(v, body, &out.flows) {
        out.inertia_torque_b = Some(torque_b);
        out.cg_rate_m_s = cg_rate;
    }
    resum_actuated(v, cfg, body, t, aero_loads, out);
}

/// The sum again after only the actuators moved (the engines' swing angles, the RCS torque in
/// `cfg`), `out` holding [`sum`]'s result for the same `body` at the same `t` under the same
/// configuration otherwise. What the state alone gives (the air data, the engines' thrust and
/// flows, the inertia rate, the aerodynamics of a configuration without control deflections)
/// is taken from `out`; the forces and torques are listed again, in
/// the same order and from the same values as [`sum`] would, so the result is [`sum`]'s to
/// the bit (it is how [`sum`] ends). A granularity whose servos move between the end of a
/// step and the start of the next spends this instead of a whole sum.
pub fn resum_actuated(
    v: &Vehicle,
    cfg: &Config,
    body: &BodyState,
    t: f64,
    aero_loads: AeroLoads,
    out: &mut ForceSum,
) {
    out.forces.clear();
    out.torques.clear();
    propulsion::add(v, cfg, out);
    let aero = match out.aero_of_state {
        Some(kept) => kept,
        None => {
            let computed = aero::loads(v, cfg, body, t, aero_loads, &out.air);
            if computed.of_state_alone() {
                out.aero_of_state = Some(computed);
            }
            computed
        }
    };
    aero.push_into(out);
    separation::add(v, cfg, body, t, out);
    if body.proper && cfg.rcs_torque_n_m != Vector3::zeros() {
        out.torques.push(Torque {
            source: Source::Rcs,
            segment: body.root,
            torque_b: cfg.rcs_torque_n_m,
        });
    }
    if let Some(torque_b) = out.inertia_torque_b {
        out.torques.push(Torque {
            source: Source::InertiaRate,
            segment: body.root,
            torque_b,
        });
    }
}

/// −İ·ω about the body's centre of mass, body axes, N·m, and the rate of the centre of mass
/// in the stack frame, m/s, along the current flows, in closed form
/// ([`Vehicle::stack_mass_rates`]; the parallel-axis part of İ, as the centre of mass moves
/// through the stack, is in it; [`StackMass::rates`] where the body keeps its mass). `None`
/// when nothing drains or nothing turns.
fn inertia_rate(
    v: &Vehicle,
    body: &BodyState,
    flows: &[f64],
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    if body.w_b == Vector3::zeros()
        || !v
            .tanks
            .iter()
            .zip(flows)
            .any(|(tank, f)| *f != 0.0 && body.segments.contains(&tank.segment))
    {
        return None;
    }
    let (i_dot, cg_rate) = match body.stack {
        Some(stack) if stack.describes(body.segments) => {
            stack.rates(body.propellant, flows, body.mass_kg, &body.cg_m)
        }
        _ => v.stack_mass_rates(
            body.segments,
            body.propellant,
            flows,
            body.mass_kg,
            &body.cg_m,
        ),
    }?;
    Some((-(i_dot * body.w_b), cg_rate))
}

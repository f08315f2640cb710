//! rapier alone on the paper's stack: the floor under the multibody's cost (issue [R]).
//!
//! The same seven bodies (each segment's mass properties at lift-off, from the paper
//! vehicle), the same fixed impulse joints at the same anchors and softness, the same
//! integration parameters (`Multibody::parameters`), no colliders, one step of 10 ms at a
//! time; per step, forces of the kind rocketsim applies, each evaluated once and held over the
//! step: gravity on every body, thrust with a swinging nozzle on the burning segments, drag at
//! the core's nose, and the burning segments' mass taken off (mass properties given anew). At
//! 64.1 s the five joints of stage 1 are removed, as the separation does; the spent bodies stay
//! in the world and fall. None of rocketsim's force layer, avionics, events or records runs:
//! this is what the rapier part of a multibody flight costs at the least.
//!
//! `cargo run --release -p rocketsim-core --example rapier_floor -- [UNTIL_S] [REPEAT]`
//! prints the wall time per simulated second (the median of REPEAT runs; the vehicle's
//! reading is outside the timing). `scripts/bench-vs-jsbsim` runs it in the same rounds as
//! the multibody.

use std::time::Instant;

use rapier3d_f64::math::{Pose, Rotation, Vector as RVec};
use rapier3d_f64::prelude::{
    FixedJointBuilder, ImpulseJointHandle, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
    SpringCoefficients,
};
use rocketsim_core::Vehicle;
use rocketsim_core::dynamics::Multibody;
use rocketsim_core::dynamics::multibody::JOINT_NATURAL_FREQUENCY_RAD_S;
use rocketsim_core::na::Vector3;

const DT_S: f64 = 0.01;
const SEPARATION_S: f64 = 64.1;
const STAGE1_BURNOUT_S: f64 = 62.7;
const STAGE2_START_S: f64 = 65.0;
const STAGE2_BURNOUT_S: f64 = 120.0;
/// Exhaust velocity that turns a mass flow into thrust, m/s.
const EXHAUST_M_S: f64 = 2900.0;

fn r(v: &Vector3<f64>) -> RVec {
    RVec::new(v.x, v.y, v.z)
}

struct Floor {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<Option<ImpulseJointHandle>>,
    propellant: Vec<f64>,
}

impl Floor {
    /// The stack standing on its axis (the stack frame's x) along the world's x, at rest.
    fn new(v: &Vehicle) -> Floor {
        let mut world = PhysicsWorld::new();
        world.gravity = RVec::ZERO;
        world.integration_parameters = Multibody::parameters(DT_S);
        let propellant: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        let bodies = (0..v.segments.len())
            .map(|k| {
                let seg = &v.segments[k];
                let body = RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(
                        r(&seg.origin_in_stack_m),
                        Rotation::IDENTITY,
                    ))
                    .can_sleep(false)
                    .gyroscopic_forces_enabled(false)
                    .additional_mass_properties(Multibody::rapier_mass(
                        &v.segment_mass_properties(k, &propellant),
                    ))
                    .build();
                world.bodies.insert(body)
            })
            .collect::<Vec<_>>();
        let joints = v
            .joints
            .iter()
            .map(|j| {
                let (p, c) = (&v.segments[j.parent], &v.segments[j.child]);
                let joint = FixedJointBuilder::new()
                    .local_anchor1(r(&j.at_m))
                    .local_anchor2(r(&(j.at_m - (c.origin_in_stack_m - p.origin_in_stack_m))))
                    .softness(SpringCoefficients::new(JOINT_NATURAL_FREQUENCY_RAD_S, 1.0))
                    .build();
                Some(
                    world
                        .impulse_joints
                        .insert(bodies[j.parent], bodies[j.child], joint, true),
                )
            })
            .collect();
        Floor {
            world,
            bodies,
            joints,
            propellant,
        }
    }

    /// The segments burning at `t` and the rate each loses mass, kg/s.
    fn burning(&self, v: &Vehicle, t: f64) -> Vec<(usize, f64)> {
        let stage2 = v.segments.iter().position(|s| s.name == "stage2");
        v.tanks
            .iter()
            .enumerate()
            .filter_map(|(i, tank)| {
                let (start, end) = if Some(tank.segment) == stage2 {
                    (STAGE2_START_S, STAGE2_BURNOUT_S)
                } else {
                    (0.0, STAGE1_BURNOUT_S)
                };
                (t >= start && t < end && self.propellant[i] > 0.0)
                    .then(|| (i, tank.initial_propellant_kg / (end - start)))
            })
            .collect()
    }

    fn step(&mut self, v: &Vehicle, t: f64) {
        if t >= SEPARATION_S {
            for (j, jd) in v.joints.iter().enumerate() {
                if jd.name != "stage2_payload"
                    && let Some(h) = self.joints[j].take()
                {
                    self.world.impulse_joints.remove(h, true);
                }
            }
        }
        let burning = self.burning(v, t);
        for (i, rate) in &burning {
            self.propellant[*i] = (self.propellant[*i] - rate * DT_S).max(0.0);
        }
        for &(i, _) in &burning {
            let k = v.tanks[i].segment;
            let mp = v.segment_mass_properties(k, &self.propellant);
            let colliders = &self.world.colliders;
            let b = &mut self.world.bodies[self.bodies[k]];
            b.set_additional_mass_properties(Multibody::rapier_mass(&mp), true);
            b.recompute_mass_properties_from_colliders(colliders);
        }
        for (k, &h) in self.bodies.iter().enumerate() {
            let b = &mut self.world.bodies[h];
            b.reset_forces(false);
            b.reset_torques(false);
            let com = b.center_of_mass();
            // Inverse-square gravity from the Earth's centre below the pad.
            let g_vec = com + RVec::new(6.371e6, 0.0, 0.0);
            let g = -g_vec * (3.986_004_418e14 / g_vec.length().powi(3));
            b.add_force(g * b.mass(), true);
            let rot = b.position().rotation;
            if let Some(&(_, rate)) = burning.iter().find(|(i, _)| v.tanks[*i].segment == k) {
                // Thrust along the body's axis through a nozzle swinging 0.5° at 0.2 Hz,
                // applied at the segment's base.
                let swing = 0.5f64.to_radians() * (std::f64::consts::TAU * 0.2 * t).sin();
                let dir = rot * RVec::new(swing.cos(), swing.sin(), 0.0);
                let base = b.position().translation;
                b.add_force_at_point(dir * (rate * EXHAUST_M_S), base, true);
            }
            if v.segments[k].name == "core" {
                // Drag at the nose, ½·ρ·|v|·v·S·Cd in an exponential atmosphere.
                let vel = b.linvel();
                let rho = 1.225 * (-com.x.max(0.0) / 7200.0).exp();
                let drag = -vel * (0.5 * rho * vel.length() * 10.0 * 0.5);
                let nose = b.position() * RVec::new(v.segments[k].length_m, 0.0, 0.0);
                b.add_force_at_point(drag, nose, true);
            }
        }
        self.world.integration_parameters.dt = DT_S;
        self.world.step();
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let until: f64 = args
        .next()
        .map_or(121.0, |a| a.parse().expect("UNTIL_S: seconds"));
    let repeat: usize = args
        .next()
        .map_or(1, |a| a.parse().expect("REPEAT: a count"));
    let v = Vehicle::paper().expect("the embedded paper vehicle");
    let steps = (until / DT_S).round() as usize;
    let mut per_s = Vec::new();
    let mut check = 0.0;
    for _ in 0..repeat {
        let mut floor = Floor::new(&v);
        let t0 = Instant::now();
        for n in 0..steps {
            floor.step(&v, n as f64 * DT_S);
        }
        per_s.push(t0.elapsed().as_secs_f64() / until);
        check = floor.world.bodies[floor.bodies[0]].translation().x;
    }
    per_s.sort_by(f64::total_cmp);
    let median = per_s[per_s.len() / 2];
    println!(
        "rapier alone, {} bodies, {} joints, {steps} steps of {DT_S} s: {:.4} ms per simulated second \
         ({:.2} µs a step; first body at x = {check:.1} m)",
        v.segments.len(),
        v.joints.len(),
        median * 1e3,
        median * until / steps as f64 * 1e6
    );
}

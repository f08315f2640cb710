//! Aerodynamics of a flying body: the configuration that describes its set of segments, at the
//! flight condition of its air data, its rates relative to the air and its equivalent control
//! deflections, placed on the segment it acts on.

use super::{AeroLoads, AirData, BodyState, ForceSum, PointForce, Source, Torque};
use crate::forces::Config;
use crate::model::Vehicle;
use crate::na::Vector3;
use crate::parts::aero::{AeroModel, FlightCondition};

/// The aerodynamic force and moment of one body at one instant, as they go into its sum.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Loads {
    force: Option<PointForce>,
    torque: Option<Torque>,
    /// Whether they depend on the actuators (the configuration's control deflections are the
    /// engines' swing angles), not on the state alone.
    actuated: bool,
}

impl Loads {
    /// Whether a sum listed again after only the actuators moved may take them as they are.
    pub(super) fn of_state_alone(&self) -> bool {
        !self.actuated
    }

    /// Lists them in `out`.
    pub(super) fn push_into(&self, out: &mut ForceSum) {
        out.forces.extend(self.force);
        out.torques.extend(self.torque);
    }
}

/// The aerodynamic configuration describing the body of `segments` (sorted indices), if any,
/// with its index among the vehicle's.
pub(crate) fn model_of<'a>(v: &'a Vehicle, segments: &[usize]) -> Option<(usize, &'a AeroModel)> {
    v.aero
        .iter()
        .enumerate()
        .find(|(_, a)| a.describes(segments))
}

/// The aerodynamic force (and moment) of the configuration describing `body`, if any, in the
/// air data `air`.
pub(super) fn loads(
    v: &Vehicle,
    cfg: &Config,
    body: &BodyState,
    t: f64,
    loads: AeroLoads,
    air: &AirData,
) -> Loads {
    let none = Loads::default();
    if !(air.dynamic_pressure_pa > 0.0 && air.airspeed_m_s > 0.0) {
        return none;
    }
    let Some((k, model)) = model_of(v, body.segments) else {
        return none;
    };
    let on = model.acts_on.unwrap_or(body.root);
    if loads == AeroLoads::DragOnly {
        let drag = air.dynamic_pressure_pa
            * model.reference_area_m2
            * model.zero_lift_drag_coefficient(air.mach);
        return Loads {
            force: Some(PointForce {
                source: Source::Aero(k),
                segment: on,
                at_m: body.cg_m,
                force_b: -air.v_rel_b * (drag / air.airspeed_m_s),
            }),
            ..none
        };
    }
    let earth_rate_b = body.q.inverse_transform_vector(&v.environment.earth_rate());
    let actuated = model.uses_deflections();
    let fc = FlightCondition {
        dynamic_pressure_pa: air.dynamic_pressure_pa,
        density_kg_m3: air.density_kg_m3,
        mach: air.mach,
        v_rel_b: air.v_rel_b,
        alpha_rad: air.alpha_rad,
        beta_rad: air.beta_rad,
        rates_b: body.w_b - earth_rate_b,
        deflection_rad: if actuated {
            equivalent_deflections(v, cfg, body, t)
        } else {
            [0.0; 3]
        },
    };
    let load = model.load(&fc);
    let at_m = v.aero_moment_point(model, on, &body.cg_m);
    Loads {
        force: Some(PointForce {
            source: Source::Aero(k),
            segment: on,
            at_m,
            force_b: load.force_b,
        }),
        torque: (load.moment_b != Vector3::zeros()).then_some(Torque {
            source: Source::Aero(k),
            segment: on,
            torque_b: load.moment_b,
        }),
        actuated,
    }
}

/// The equivalent channel deflections (δx roll, δy yaw, δz pitch), rad, of the actual swing
/// angles of the engines of `body`: each control allocation whose engines burn on it maps its
/// engines' angles back to channels by the least-squares inverse of its matrix; several such
/// allocations at once are averaged.
pub fn equivalent_deflections(v: &Vehicle, cfg: &Config, body: &BodyState, t: f64) -> [f64; 3] {
    let Some(computer) = &v.computer else {
        return [0.0; 3];
    };
    let mut channels = [0.0; 3];
    let mut n = 0.0;
    for a in &computer.allocations {
        let on_body = a
            .engines
            .iter()
            .all(|&e| body.segments.contains(&v.engines[e].segment));
        if !on_body || !a.engines.iter().any(|&e| cfg.burn_time(e, t).is_some()) {
            continue;
        }
        let [pitch, yaw, roll] = a.channels_of(&cfg.gimbal_rad);
        channels[0] += roll;
        channels[1] += yaw;
        channels[2] += pitch;
        n += 1.0;
    }
    if n > 0.0 {
        channels.map(|c| c / n)
    } else {
        channels
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::na::{UnitQuaternion, Vector3};

    #[test]
    fn the_equivalent_deflections_are_the_command_that_swung_the_burning_engines() {
        // The paper's stage-2 allocation (rank 3: pitch, yaw and roll each have authority):
        // swing the engines as a channel command u would, and the channels recovered from the
        // actual angles are u; the stage-1 allocation, whose engines are not on the upper
        // stack, takes no part.
        let v = Vehicle::paper().unwrap();
        let mut cfg = Config::initial(&v);
        let split: Vec<usize> = v
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.name.starts_with("core_"))
            .map(|(i, _)| i)
            .collect();
        cfg.release(&v, &split, 64.1);
        let decl = v.computer.as_ref().unwrap();
        let stage2 = decl
            .allocations
            .iter()
            .find(|a| a.name == "stage2")
            .unwrap();
        let u = [0.012, -0.007, 0.003];
        for (k, &e) in stage2.engines.iter().enumerate() {
            let row = |r: usize| {
                let m = stage2.matrix[r];
                m[0] * u[0] + m[1] * u[1] + m[2] * u[2]
            };
            cfg.gimbal_rad[e] = [row(2 * k), row(2 * k + 1)];
            cfg.engines[e].ignited_at = Some(65.0);
        }
        // The boosters' gimbals are off somewhere: they are not on this body.
        for e in 2..6 {
            cfg.gimbal_rad[e] = [0.05, -0.05];
        }
        let set = cfg.bodies[0].clone();
        let body = BodyState {
            segments: &set,
            root: v.root_of(&set),
            proper: true,
            r_cg: Vector3::zeros(),
            v_cg: Vector3::zeros(),
            q: UnitQuaternion::identity(),
            w_b: Vector3::zeros(),
            cg_m: Vector3::zeros(),
            mass_kg: 0.0,
            propellant: &[],
            stack: None,
        };
        let [dx, dy, dz] = equivalent_deflections(&v, &cfg, &body, 70.0);
        // δx is roll, δy yaw, δz pitch.
        assert!(
            (dz - u[0]).abs() < 1e-15 && (dy - u[1]).abs() < 1e-15 && (dx - u[2]).abs() < 1e-15
        );
        // Before ignition no allocation steers the body: no deflection.
        assert_eq!(equivalent_deflections(&v, &cfg, &body, 64.5), [0.0; 3]);
    }
}

//! The avionics hardware on the plant side, driven by the simulation: the IMUs sampling the
//! true motion over every committed sub-step, the gimbal servos moving toward the commands
//! their controllers received over the buses (each from the instant its last word arrived),
//! and the reaction-control torque the flight software last commanded. The flight software
//! sees none of this but through its messages.

use crate::forces::Config;
use crate::model::Vehicle;
use crate::na::Vector3;
use crate::network::ServoDelivery;
use crate::parts::imu::{Imu, Sensed};
use crate::parts::servo::Servo;

/// The vehicle's IMUs, servos and RCS as the plant flies them.
pub(super) struct Avionics {
    /// Per IMU (the vehicle's order).
    pub(super) imus: Vec<Imu>,
    /// Per engine, its two servos (δy, δz), when it has one.
    servos: Vec<Option<[Servo; 2]>>,
    /// Per engine, the command its servo controller last received, rad.
    servo_input: Vec<[f64; 2]>,
    /// Commands on their way: received by a servo controller at a time after the present.
    servo_pending: Vec<ServoDelivery>,
    /// The reaction-control torque commanded, body axes, N·m (held until the next command).
    rcs_torque_n_m: Vector3<f64>,
    /// Sensing at the start of the current sub-step (for the trapezoid of the increments).
    start: Option<Sensed>,
}

impl Avionics {
    /// The avionics of `v` at the start of a run, their noise streams from `seed`.
    pub(super) fn new(v: &Vehicle, seed: u64) -> Avionics {
        Avionics {
            imus: v
                .imus
                .iter()
                .map(|d| Imu::new(&d.name, d.errors.clone(), seed))
                .collect(),
            servos: v
                .engines
                .iter()
                .map(|e| {
                    e.servo
                        .map(|s| [Servo::new(v.servos[s]), Servo::new(v.servos[s])])
                })
                .collect(),
            servo_input: vec![[0.0; 2]; v.engines.len()],
            servo_pending: Vec::with_capacity(2 * v.engines.len()),
            rcs_torque_n_m: Vector3::zeros(),
            start: None,
        }
    }

    /// The actual swing angles the servos hold, into `cfg` for the next step, with the RCS
    /// torque; whether anything changed (the forces of the present state then change too).
    pub(super) fn apply(&self, cfg: &mut Config) -> bool {
        let mut changed = false;
        for (i, g) in cfg.gimbal_rad.iter_mut().enumerate() {
            let now = match &self.servos[i] {
                Some([sy, sz]) => [sy.position_rad(), sz.position_rad()],
                None => self.servo_input[i],
            };
            changed |= *g != now;
            *g = now;
        }
        changed |= cfg.rcs_torque_n_m != self.rcs_torque_n_m;
        cfg.rcs_torque_n_m = self.rcs_torque_n_m;
        changed
    }

    /// The RCS torque the flight software commands, body axes, N·m.
    pub(super) fn command_rcs(&mut self, torque_n_m: Vector3<f64>) {
        self.rcs_torque_n_m = torque_n_m;
    }

    /// The RCS torque commanded, body axes, N·m.
    pub(super) fn rcs_torque_n_m(&self) -> Vector3<f64> {
        self.rcs_torque_n_m
    }

    /// The sensing at the start of a committed sub-step.
    pub(super) fn begin_step(&mut self, s: Sensed) {
        self.start = Some(s);
    }

    /// A committed sub-step of `h` seconds ended at `t` with the sensing `end`: the IMUs on the
    /// vehicle proper accumulate their increments and the servos move toward their commands,
    /// each command from when its servo controller received it.
    pub(super) fn end_step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64, end: &Sensed) {
        if let Some(start) = self.start.take() {
            for (k, imu) in self.imus.iter_mut().enumerate() {
                if !cfg.bodies[0].contains(&v.imus[k].segment) {
                    continue;
                }
                let at = v.imu_mount_m(k);
                let f_mid = match end.step_specific_force_b {
                    Some(f_cg) => {
                        f_cg + (start.rotational_specific_force_at(&at)
                            + end.rotational_specific_force_at(&at))
                            * 0.5
                    }
                    None => (start.specific_force_at(&at) + end.specific_force_at(&at)) * 0.5,
                };
                let w_mid = match end.step_rotation_b {
                    Some(dtheta) => dtheta / h,
                    None => (start.rate_b + end.rate_b) * 0.5,
                };
                imu.sample(h, &f_mid, &w_mid);
            }
        }
        let taken = step_servos(
            &mut self.servos,
            &mut self.servo_input,
            &self.servo_pending,
            t,
            h,
        );
        self.servo_pending.drain(..taken);
    }

    /// The commands the servo controllers received over the buses at `now`: each holds from
    /// the time its words arrived (at once for one already there).
    pub(super) fn receive_servo_commands(
        &mut self,
        now: f64,
        received: impl Iterator<Item = ServoDelivery>,
    ) {
        for d in received {
            if d.time_s <= now {
                self.servo_input[d.engine] = d.angles_rad;
            } else {
                let at = self.servo_pending.partition_point(|p| p.time_s <= d.time_s);
                self.servo_pending.insert(at, d);
            }
        }
    }

    /// The swing angles the servos hold now (rad, per engine; the received command for an
    /// engine without a servo), into `out`.
    pub(super) fn measured_into(&self, out: &mut Vec<[f64; 2]>) {
        out.clear();
        out.extend(
            self.servos
                .iter()
                .zip(&self.servo_input)
                .map(|(s, c)| match s {
                    Some([sy, sz]) => [sy.position_rad(), sz.position_rad()],
                    None => *c,
                }),
        );
    }
}

/// Moves the servos over the step [t − h, t] in pieces: each engine's input switches to a
/// command of `pending` (in time order) at the time it arrived. Returns how many of `pending`
/// arrived inside the step (taken; one arriving at `t` waits for the next step).
fn step_servos(
    servos: &mut [Option<[Servo; 2]>],
    input: &mut [[f64; 2]],
    pending: &[ServoDelivery],
    t: f64,
    h: f64,
) -> usize {
    let due = pending.partition_point(|d| d.time_s < t);
    let mut at = t - h;
    for k in 0..=due {
        let until = if k < due { pending[k].time_s } else { t };
        let piece = until - at;
        if piece > 0.0 {
            // Every servo is stepped over the same piece: each hands its e^{Aτ} to the next.
            // One at rest on what it is commanded stays so, and is passed over (half of them,
            // the engines that do not burn).
            let mut last: Option<&Servo> = None;
            for (i, s) in servos.iter_mut().enumerate() {
                let Some([sy, sz]) = s else { continue };
                for (servo, command) in [(sy, input[i][0]), (sz, input[i][1])] {
                    if servo.rests_under(command) {
                        continue;
                    }
                    if let Some(prev) = last {
                        servo.share_transition(prev);
                    }
                    servo.step(command, piece);
                    last = Some(servo);
                }
            }
            at = until;
        }
        if k < due {
            input[pending[k].engine] = pending[k].angles_rad;
        }
    }
    due
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parts::servo::ServoParams;

    fn servo() -> Servo {
        Servo::new(ServoParams {
            natural_frequency_rad_s: 50.0,
            damping: 0.7,
            rate_limit_rad_s: f64::INFINITY,
            limit_rad: 0.2,
        })
    }

    #[test]
    fn a_command_arriving_inside_a_step_moves_the_servo_from_its_arrival_on() {
        let h = 1e-3;
        let t = 10.0;
        let mut servos = vec![Some([servo(), servo()])];
        let mut input = vec![[0.0, 0.0]];
        // δy's command arrives 0.4 ms into the step: before it the servo rests on zero.
        let pending = [ServoDelivery {
            time_s: t - h + 0.4e-3,
            engine: 0,
            angles_rad: [0.1, 0.0],
        }];
        assert_eq!(step_servos(&mut servos, &mut input, &pending, t, h), 1);
        let mut late = servo();
        late.step(0.1, h - 0.4e-3);
        let mut whole = servo();
        whole.step(0.1, h);
        let got = servos[0].as_ref().map_or(f64::NAN, |s| s[0].position_rad());
        assert!((got - late.position_rad()).abs() < 1e-15, "{got}");
        assert!(whole.position_rad() > got * 1.5, "the latency is felt");
        assert_eq!(input[0], [0.1, 0.0]);
        // One arriving at the step's end waits for the next step.
        let at_end = [ServoDelivery {
            time_s: t + h,
            engine: 0,
            angles_rad: [0.0, 0.0],
        }];
        assert_eq!(step_servos(&mut servos, &mut input, &at_end, t + h, h), 0);
    }
}

//! The flight computer of the rigid-body granularity: it hears the IMUs, navigates, compares
//! the navigated attitude with the guidance program, runs the attitude control laws, allocates
//! the channel commands to the engines' swing angles, drives the servos and, in the coasts,
//! the reaction-control hold. The phase manager's part (which IMU, RCS on or off) arrives from
//! the sequence through [`FlightComputer::switch_imu`] and [`FlightComputer::set_rcs`].
//!
//! It sees the vehicle only through the IMU increments; the truth it is handed each step is
//! what the sensors sample, and the navigation error is reported for the recorder and for the
//! cut-off functional (which the event engine evaluates on the navigated state).

use crate::env::attitude::{c_bl, rates_between};
use crate::forces::Config;
use crate::fsw::control::{Allocation, AttitudeController};
use crate::fsw::navigation::Strapdown;
use crate::model::Vehicle;
use crate::na::{UnitQuaternion, Vector3};
use crate::network::ServoDelivery;
use crate::parts::imu::Sensed;
use crate::parts::imu::{Imu, ImuIncrements};
use crate::parts::servo::Servo;

/// What the computer reports for the recorder, at its last cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ComputerStatus {
    /// Navigated minus program attitude (pitch, yaw, roll), rad.
    pub attitude_error_rad: [f64; 3],
    /// Channel commands after the filter (pitch, yaw, roll), rad.
    pub channels_rad: [f64; 3],
    /// Navigated minus true position of the IMU in use, m.
    pub nav_error_m: Vector3<f64>,
    /// Navigated minus true velocity of the IMU in use, m/s.
    pub nav_error_m_s: Vector3<f64>,
    /// Reaction-control torque, body axes, N·m.
    pub rcs_torque_n_m: Vector3<f64>,
    /// Yaw correction of lateral guidance added to the program, rad.
    pub lateral_yaw_rad: f64,
}

/// The flight computer and the avionics it drives (IMUs and servos).
pub struct FlightComputer {
    imus: Vec<Imu>,
    active: Option<usize>,
    nav: Option<Strapdown>,
    controller: Option<AttitudeController>,
    allocations: Vec<Allocation>,
    /// Per engine, its two servos (δy, δz), when it has one.
    servos: Vec<Option<[Servo; 2]>>,
    /// Per engine, the commanded swing angles (δy, δz), rad.
    command: Vec<[f64; 2]>,
    /// Per engine, a swing-angle command set from outside that replaces the allocation's.
    command_override: Vec<Option<[f64; 2]>>,
    /// Per engine, the command its servo controller last received over the buses, rad.
    servo_input: Vec<[f64; 2]>,
    /// Commands on their way: received by a servo controller at a time after the present.
    servo_pending: Vec<ServoDelivery>,
    rcs_on: bool,
    cycle_s: f64,
    status: ComputerStatus,
    /// Sensing at the start of the current sub-step (for the trapezoid of the increments).
    start: Option<Sensed>,
    /// Predicted cross-range error at the previous cycle, m (for its rate).
    crossrange_prev: Option<f64>,
    /// Body rates measured at the last cycle that had increments, rad/s.
    last_rate: Vector3<f64>,
}

impl FlightComputer {
    /// The computer of `v` at the start of a run, aligned on the true state `truth`.
    pub fn new(v: &Vehicle, seed: u64, truth: &Sensed) -> Option<FlightComputer> {
        let decl = v.computer.as_ref()?;
        let imus: Vec<Imu> = v
            .imus
            .iter()
            .map(|d| Imu::new(&d.name, d.errors.clone(), seed))
            .collect();
        let controller = decl
            .gains
            .clone()
            .map(|g| AttitudeController::new(g, decl.filter_tau_s));
        let allocations = decl
            .allocations
            .iter()
            .filter_map(|a| {
                let limits = a
                    .engines
                    .iter()
                    .map(|&e| v.engines[e].gimbal_limit_rad)
                    .collect();
                Allocation::new(a.engines.clone(), a.matrix.clone(), limits).ok()
            })
            .collect();
        let servos = v
            .engines
            .iter()
            .map(|e| {
                e.servo
                    .map(|s| [Servo::new(v.servos[s]), Servo::new(v.servos[s])])
            })
            .collect();
        let mut fc = FlightComputer {
            imus,
            active: decl.imu,
            nav: None,
            controller,
            allocations,
            servos,
            command: vec![[0.0; 2]; v.engines.len()],
            command_override: vec![None; v.engines.len()],
            servo_input: vec![[0.0; 2]; v.engines.len()],
            servo_pending: Vec::with_capacity(2 * v.engines.len()),
            rcs_on: false,
            cycle_s: decl.cycle_s,
            status: ComputerStatus::default(),
            start: None,
            crossrange_prev: None,
            last_rate: Vector3::zeros(),
        };
        if let Some(k) = fc.active {
            let (r, vel) = Self::imu_point(v, k, truth);
            let align = v.imus[k].alignment_error_rad;
            fc.nav = Some(Strapdown::aligned(truth.t_s, r, vel, truth.q, &align));
        }
        Some(fc)
    }

    /// Position and velocity in L of IMU `k`'s mounting point.
    fn imu_point(v: &Vehicle, k: usize, s: &Sensed) -> (Vector3<f64>, Vector3<f64>) {
        s.point(&Self::mount(v, k))
    }

    /// IMU `k`'s mounting point in the stack frame, m.
    fn mount(v: &Vehicle, k: usize) -> Vector3<f64> {
        let d = &v.imus[k];
        v.segments[d.segment].origin_in_stack_m + d.at_m
    }

    /// The actual swing angles the servos hold, into `cfg` for the next step, with the RCS
    /// torque; whether anything changed (the forces of the present state then change too).
    pub fn apply(&self, cfg: &mut Config) -> bool {
        let mut changed = false;
        for (i, g) in cfg.gimbal_rad.iter_mut().enumerate() {
            let now = match &self.servos[i] {
                Some([sy, sz]) => [sy.position_rad(), sz.position_rad()],
                None => self.servo_input[i],
            };
            changed |= *g != now;
            *g = now;
        }
        changed |= cfg.rcs_torque_n_m != self.status.rcs_torque_n_m;
        cfg.rcs_torque_n_m = self.status.rcs_torque_n_m;
        changed
    }

    /// The sensing at the start of a committed sub-step.
    pub fn begin_step(&mut self, s: Sensed) {
        self.start = Some(s);
    }

    /// A committed sub-step of `h` seconds ended at `t` with the sensing `end`: the IMUs on the
    /// vehicle proper accumulate their increments and the servos move toward their commands,
    /// each command from when its servo controller received it.
    pub fn end_step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64, end: &Sensed) {
        if let Some(start) = self.start.take() {
            for (k, imu) in self.imus.iter_mut().enumerate() {
                if !cfg.bodies[0].contains(&v.imus[k].segment) {
                    continue;
                }
                let at = Self::mount(v, k);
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

    /// The phase manager switches navigation to IMU `k`: the old IMU's increments since the
    /// last cycle are navigated first, then the solution carries over to the new mounting
    /// point (a transfer alignment), and the new IMU's pending increments are dropped.
    ///
    /// `last` is the old IMU's final increments as the bus delivered them (None when it
    /// could not: a lost IMU).
    pub fn switch_imu(
        &mut self,
        v: &Vehicle,
        k: usize,
        truth: &Sensed,
        last: Option<ImuIncrements>,
    ) {
        if self.active == Some(k) || k >= self.imus.len() {
            return;
        }
        let _ = self.imus[k].read();
        if let (Some(nav), Some(old)) = (self.nav.as_mut(), self.active) {
            if let Some(inc) = last.filter(|i| i.dt_s > 0.0) {
                let env = &v.environment;
                nav.update(&inc, &|r: &Vector3<f64>| env.gravity_at(r));
            }
            let d = Self::mount(v, k) - Self::mount(v, old);
            nav.r_m += nav.q * d;
            nav.v_m_s += nav.q * truth.rate_b.cross(&d);
            // The coning and sculling terms must not mix the old IMU's last increments in.
            nav.reset_history();
        }
        self.active = Some(k);
    }

    /// Switches the reaction-control hold.
    pub fn set_rcs(&mut self, on: bool) {
        self.rcs_on = on;
        if !on {
            self.status.rcs_torque_n_m = Vector3::zeros();
        }
    }

    /// One computer cycle at time `t`: navigation, attitude errors, control, allocation.
    ///
    /// `delivered` is what the bus brought from the IMU in use this cycle (None: nothing
    /// arrived; the navigation coasts on the last rates until it does).
    pub fn cycle(
        &mut self,
        v: &Vehicle,
        cfg: &Config,
        t: f64,
        truth: &Sensed,
        delivered: Option<ImuIncrements>,
    ) {
        let (Some(k), Some(nav)) = (self.active, self.nav.as_mut()) else {
            return;
        };
        let inc = delivered.unwrap_or(ImuIncrements {
            dv_m_s: Vector3::zeros(),
            dtheta_rad: Vector3::zeros(),
            dt_s: 0.0,
        });
        if inc.dt_s > 0.0 {
            let env = &v.environment;
            nav.update(&inc, &|r: &Vector3<f64>| env.gravity_at(r));
        }
        let (r_true, v_true) = Self::imu_point(v, k, truth);
        self.status.nav_error_m = nav.r_m - r_true;
        self.status.nav_error_m_s = nav.v_m_s - v_true;
        let mut program = cfg
            .attitude_override
            .or_else(|| v.guidance.as_ref().map(|g| g.program(t)))
            .unwrap_or([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        // Lateral guidance: steer the yaw program against the predicted impact cross-range of
        // the navigated reference point (truth plus the navigation error just found).
        let decl = v.computer.as_ref();
        let mut dpsi = 0.0;
        if let (Some(lat), Some(g)) = (
            decl.and_then(|c| c.lateral.as_ref()),
            decl.and_then(|c| c.cutoff),
        ) && t >= lat.from_s
            && !cfg.held_down
            && cfg.attitude_override.is_none()
        {
            let r_hat = truth.r + self.status.nav_error_m;
            let v_hat = truth.v + self.status.nav_error_m_s;
            let h = g.crossrange(&r_hat, &v_hat) - lat.nominal.eval_clamped(t);
            let h_dot = self.crossrange_prev.map_or(0.0, |p| (h - p) / self.cycle_s);
            self.crossrange_prev = Some(h);
            dpsi = (lat.gains[0] * h + lat.gains[1] * h_dot).clamp(-lat.limit_rad, lat.limit_rad);
            program[1] += dpsi;
        }
        self.status.lateral_yaw_rad = dpsi;
        let att = nav.euler_launch();
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        let err = [
            wrap(att[0] - program[0]),
            wrap(att[1] - program[1]),
            wrap(att[2] - program[2]),
        ];
        // Rates measured by the gyros over the cycle, less the program's own rate.
        // (A cycle right after an IMU switch has no increments yet: keep the last rates.)
        let w_meas = if inc.dt_s > 0.0 {
            inc.dtheta_rad / inc.dt_s
        } else {
            self.last_rate
        };
        self.last_rate = w_meas;
        let eps = 1e-3;
        let mut next = cfg
            .attitude_override
            .or_else(|| v.guidance.as_ref().map(|g| g.program(t + eps)))
            .unwrap_or(program);
        next[1] += dpsi;
        let c0 = c_bl(program[0], program[1], program[2]);
        let w_prog = rates_between(&c0, &c_bl(next[0], next[1], next[2]), eps);
        let dw = w_meas - w_prog;
        // Channels: pitch about body z, yaw about body y, roll about body x.
        let rates = [dw.z, dw.y, dw.x];
        self.status.attitude_error_rad = err;
        let held_down = cfg.held_down;
        if let Some(ctl) = self.controller.as_mut() {
            let u = if held_down {
                [0.0; 3]
            } else {
                ctl.update(t, self.cycle_s, err, rates)
            };
            if held_down {
                ctl.reset();
            }
            self.status.channels_rad = u;
            for c in self.command.iter_mut() {
                *c = [0.0; 2];
            }
            for a in &self.allocations {
                if a.engines().iter().any(|&e| cfg.burn_time(e, t).is_some()) {
                    for (e, dy, dz) in a.allocate(u) {
                        self.command[e] = [dy, dz];
                    }
                }
            }
        }
        for (c, o) in self.command.iter_mut().zip(&self.command_override) {
            if let Some(o) = o {
                *c = *o;
            }
        }
        if let Some(rcs) = v.computer.as_ref().and_then(|c| c.rcs)
            && self.rcs_on
            && !held_down
        {
            // Body axes x, y, z carry roll, yaw, pitch.
            let e_b = Vector3::new(err[2], err[1], err[0]);
            let mut tq = -(rcs.kp.component_mul(&e_b) + rcs.kd.component_mul(&dw));
            for i in 0..3 {
                tq[i] = tq[i].clamp(-rcs.max_torque[i], rcs.max_torque[i]);
            }
            self.status.rcs_torque_n_m = tq;
        } else {
            self.status.rcs_torque_n_m = Vector3::zeros();
        }
    }

    /// Replaces engine `e`'s swing-angle command (δy, δz, rad) from the next cycle on, until
    /// cleared with `None`; the servos still move toward it at their own rate.
    pub fn set_gimbal_override(&mut self, e: usize, command: Option<[f64; 2]>) {
        if let Some(o) = self.command_override.get_mut(e) {
            *o = command;
        }
    }

    /// IMU `k`'s increments since its last read: the IMU's side of its bus terminal.
    pub fn read_imu(&mut self, k: usize) -> ImuIncrements {
        self.imus[k].read()
    }

    /// The IMU navigation uses.
    pub fn active_imu(&self) -> Option<usize> {
        self.active
    }

    /// The commands the servo controllers received over the buses at `now`: each holds from
    /// the time its words arrived (at once for one already there).
    pub fn receive_servo_commands(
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
    /// engine without a servo).
    pub fn measured(&self) -> Vec<[f64; 2]> {
        self.servos
            .iter()
            .zip(&self.servo_input)
            .map(|(s, c)| match s {
                Some([sy, sz]) => [sy.position_rad(), sz.position_rad()],
                None => *c,
            })
            .collect()
    }

    /// What the computer reports.
    pub fn status(&self) -> &ComputerStatus {
        &self.status
    }

    /// The commanded swing angles (δy, δz) per engine, rad.
    pub fn commands(&self) -> &[[f64; 2]] {
        &self.command
    }

    /// The navigation solution, if an IMU is in use.
    pub fn navigation(&self) -> Option<&Strapdown> {
        self.nav.as_ref()
    }

    /// Whether the reaction-control hold is on.
    pub fn rcs_on(&self) -> bool {
        self.rcs_on
    }

    /// The attitude quaternion the navigation holds (body → L), if any.
    pub fn navigated_attitude(&self) -> Option<UnitQuaternion<f64>> {
        self.nav.as_ref().map(|n| n.q)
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

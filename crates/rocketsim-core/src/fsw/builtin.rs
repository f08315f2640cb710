//! The built-in flight software: it hears the IMUs' increments and the sequence's discretes,
//! navigates, compares the navigated attitude with the guidance programme, runs the attitude
//! control laws, allocates the channel commands to the engines' swing angles and, in the
//! coasts, the reaction-control hold; and it does its part of the phase manager: which IMU it
//! navigates on (the declared switches, and a failover when the one in use is lost on the
//! bus), and RCS on or off.
//!
//! It is configured from the vehicle's declaration (its mission data: gains, programme,
//! allocation, where its IMUs sit, the sequence) and sees the flight only through its
//! messages ([`super::Interface`]). What it knows of the vehicle's structure (which engines
//! burn, whether it is still held down, which IMUs are still aboard) it keeps from the events
//! the sequence reports.

use super::control::{Allocation, AttitudeController};
use super::interface::{Interface, PortKind};
use super::navigation::Strapdown;
use super::{Alignment, FlightSoftware, FswError, Messages, NavigatedState, Outbox, Telemetry};
use crate::env::attitude::{c_bl, rates_between};
use crate::forces::Config;
use crate::model::Vehicle;
use crate::model::network::LOST_AFTER_CYCLES;
use crate::na::Vector3;
use crate::parts::imu::ImuIncrements;

/// Where each command the built-in sends goes in a port: the engine and axis of each field,
/// or the 458 frame's height.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    /// Engine `e`'s swing angle about axis 0 (δy) or 1 (δz).
    Angle(usize, usize),
    /// The height above the ellipsoid of the navigated position.
    Height,
    /// The RCS torque about body axis 0, 1 or 2.
    Torque(usize),
}

/// The field of a port that carries a value, and the size of its unit in SI.
type FieldOf = Option<(usize, f64)>;

/// The built-in flight software of a vehicle with a `[computer]`.
#[derive(Debug, Clone)]
pub struct BuiltinFlightSoftware {
    v: Vehicle,
    /// Per IMU: its port and, per slot (Δv x, y, z, Δθ x, y, z), the field that carries it
    /// and the size of that field's unit in SI.
    imu_ports: Vec<(usize, [FieldOf; 6])>,
    /// The ports it sends, each with where its fields' values come from and the size of
    /// each field's unit in SI.
    out_ports: Vec<(usize, Vec<(Slot, f64)>)>,
    /// The `sequence` port.
    sequence_port: usize,
    /// Per IMU, its declared message, whose schedule says in which minor frames it is due
    /// (`None`: on no bus, due in every frame).
    schedules: Vec<Option<crate::bus::icd::MessageDecl>>,
    /// The events of the run, in the sequence port's order.
    events: Vec<crate::model::Event>,
    minor_frames: usize,
    /// Cycles run so far (the start is cycle 0).
    cycles: u64,
    active: Option<usize>,
    nav: Option<Strapdown>,
    controller: Option<AttitudeController>,
    allocations: Vec<Allocation>,
    /// Per engine, the commanded swing angles (δy, δz), rad.
    command: Vec<[f64; 2]>,
    rcs_on: bool,
    rcs_torque_n_m: Vector3<f64>,
    attitude_error_rad: [f64; 3],
    lateral_yaw_rad: f64,
    /// Predicted cross-range error at the previous cycle, m (for its rate).
    crossrange_prev: Option<f64>,
    /// Body rates measured at the last cycle that had increments, rad/s.
    last_rate: Vector3<f64>,
    /// The point whose state guidance flies on, stack frame, m: the lift-off centre of mass
    /// of the vehicle proper, from its mass data (the point the trajectory, and so the
    /// guidance's gains and nominal cross-range, were designed for).
    guidance_point_m: Vector3<f64>,
    /// What it knows of the structure: from the events the sequence reported.
    structure: Config,
    attitude_override: Option<[f64; 3]>,
    /// Per IMU: consecutive due cycles without its message, whether it is lost, and the
    /// cycle of its last message.
    failures: Vec<u32>,
    lost: Vec<bool>,
    last_heard: Vec<u64>,
    /// What another IMU's increments gave in the cycles the IMU in use missed, to be taken
    /// back out of its own when they arrive holding those cycles.
    stand_in: Option<ImuIncrements>,
    /// Buffers a cycle reuses.
    heard: Vec<(f64, usize)>,
    delivered: Vec<Option<ImuIncrements>>,
}

impl BuiltinFlightSoftware {
    /// The built-in flight software of `v` on `interface`; `None` without a `[computer]`.
    pub fn new(v: &Vehicle, interface: &Interface) -> Option<BuiltinFlightSoftware> {
        let decl = v.computer.as_ref()?;
        let imu_ports = (0..v.imus.len())
            .map(|k| {
                let p = interface
                    .port_of(&PortKind::ImuIncrements(k))
                    .expect("every IMU has its port");
                let mut by_slot = [None; 6];
                for (i, f) in interface.ports[p].fields.iter().enumerate() {
                    if let Some(s) = by_slot.get_mut(f.slot) {
                        *s = Some((i, f.unit_si));
                    }
                }
                (p, by_slot)
            })
            .collect();
        let mut out_ports = Vec::new();
        for (i, p) in interface.ports.iter().enumerate() {
            let angles = |engines: &[usize], first: usize| -> Vec<(Slot, f64)> {
                p.fields
                    .iter()
                    .map(|f| {
                        let slot = match f.slot.checked_sub(first) {
                            Some(s) if s / 2 < engines.len() => Slot::Angle(engines[s / 2], s % 2),
                            _ => Slot::Height,
                        };
                        (slot, f.unit_si)
                    })
                    .collect()
            };
            match &p.kind {
                PortKind::ServoCommands(e) | PortKind::GimbalCommands(e) => {
                    out_ports.push((i, angles(e, 0)));
                }
                PortKind::BoosterCommands(e) => out_ports.push((i, angles(e, 1))),
                PortKind::Rcs => out_ports.push((
                    i,
                    p.fields
                        .iter()
                        .map(|f| (Slot::Torque(f.slot.min(2)), f.unit_si))
                        .collect(),
                )),
                _ => {}
            }
        }
        let mil = v.network.as_ref().and_then(|n| n.mil1553.as_ref());
        let schedules = (0..v.imus.len())
            .map(|k| {
                let port = &interface.ports[interface.port_of(&PortKind::ImuIncrements(k))?];
                v.network.as_ref()?.message(port.message?).cloned()
            })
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
        Some(BuiltinFlightSoftware {
            imu_ports,
            out_ports,
            sequence_port: interface
                .port_of(&PortKind::Sequence)
                .expect("every interface has its sequence"),
            schedules,
            minor_frames: mil.map_or(1, |m| m.minor_frames.max(1)),
            events: v.events_flown(),
            cycles: 0,
            active: decl.imu,
            nav: None,
            controller,
            allocations,
            command: vec![[0.0; 2]; v.engines.len()],
            rcs_on: false,
            rcs_torque_n_m: Vector3::zeros(),
            attitude_error_rad: [0.0; 3],
            lateral_yaw_rad: 0.0,
            crossrange_prev: None,
            last_rate: Vector3::zeros(),
            guidance_point_m: {
                let full: Vec<f64> = v.tanks.iter().map(|t| t.initial_propellant_kg).collect();
                v.stack_mass_properties(&Config::initial(v).bodies[0], &full)
                    .cg_m
            },
            structure: Config::initial(v),
            attitude_override: None,
            failures: vec![0; v.imus.len()],
            lost: vec![false; v.imus.len()],
            last_heard: vec![0; v.imus.len()],
            stand_in: None,
            heard: Vec::new(),
            delivered: vec![None; v.imus.len()],
            v: v.clone(),
        })
    }

    /// Whether IMU `k` is still on the vehicle proper, as the sequence told it.
    fn aboard(&self, k: usize) -> bool {
        self.structure.bodies[0].contains(&self.v.imus[k].segment)
    }

    /// Switches navigation to IMU `k`: the solution carries over to the new mounting point (a
    /// transfer alignment, on the rates its gyros last measured), and the coning and sculling
    /// terms forget the old IMU's increments.
    fn switch_imu(&mut self, k: usize) {
        if self.active == Some(k) || k >= self.v.imus.len() {
            return;
        }
        // The old IMU's missed cycles will not come: what stood in for them stands.
        self.stand_in = None;
        if let (Some(nav), Some(old)) = (self.nav.as_mut(), self.active) {
            let d = self.v.imu_mount_m(k) - self.v.imu_mount_m(old);
            nav.r_m += nav.q * d;
            nav.v_m_s += nav.q * self.last_rate.cross(&d);
            nav.reset_history();
        }
        self.active = Some(k);
    }

    /// The events the sequence reported this cycle, in the order they fired: the structure
    /// follows them, and the phase manager's part of each (RCS on or off, an IMU switch).
    fn hear_sequence(&mut self, received: &Messages) {
        self.heard.clear();
        if let Some(times) = received.get(self.sequence_port) {
            self.heard.extend(
                times
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| t.is_finite())
                    .map(|(i, t)| (*t, i)),
            );
        }
        self.heard
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for k in 0..self.heard.len() {
            let (t, i) = self.heard[k];
            let Some(ev) = self.events.get(i) else {
                continue;
            };
            self.structure.apply_event(&self.v, ev, t);
            if let Some(on) = ev.rcs {
                self.rcs_on = on;
            }
            if let Some(imu) = ev.switch_imu {
                self.switch_imu(imu);
            }
        }
    }

    /// The IMUs' messages of this cycle, decoded into increments; each covers the cycles since
    /// that IMU's last message. An IMU whose due message has not come for
    /// [`LOST_AFTER_CYCLES`] cycles in a row is lost.
    fn hear_imus(&mut self, received: &Messages) {
        let n = ((self.cycles - 1) % self.minor_frames as u64) as usize;
        let cycle_s = self.cycle_s();
        for k in 0..self.v.imus.len() {
            self.delivered[k] = None;
            if !self.aboard(k) {
                continue;
            }
            let (port, by_slot) = self.imu_ports[k];
            let due = self.schedules[k].as_ref().is_none_or(|m| m.due_in(n));
            match received.get(port) {
                Some(values) => {
                    let value =
                        |s: usize| by_slot[s].map_or(0.0, |(i, unit_si)| values[i] * unit_si);
                    let dt_s = (self.cycles - self.last_heard[k]) as f64 * cycle_s;
                    self.last_heard[k] = self.cycles;
                    self.failures[k] = 0;
                    self.delivered[k] = Some(ImuIncrements {
                        dv_m_s: Vector3::new(value(0), value(1), value(2)),
                        dtheta_rad: Vector3::new(value(3), value(4), value(5)),
                        dt_s,
                    });
                }
                None if due => {
                    self.failures[k] += 1;
                    if self.failures[k] >= LOST_AFTER_CYCLES {
                        self.lost[k] = true;
                    }
                }
                None => {}
            }
        }
    }

    fn cycle_s(&self) -> f64 {
        self.v.computer.as_ref().map_or(0.0, |c| c.cycle_s)
    }

    /// Navigation, guidance, control and allocation at `t` on the increments `inc`.
    fn fly(&mut self, t: f64, inc: Option<ImuIncrements>) {
        let v = &self.v;
        let Some(nav) = self.nav.as_mut() else {
            return;
        };
        let inc = inc.unwrap_or(ImuIncrements {
            dv_m_s: Vector3::zeros(),
            dtheta_rad: Vector3::zeros(),
            dt_s: 0.0,
        });
        if inc.dt_s > 0.0 {
            let env = &v.environment;
            nav.update(&inc, &|r: &Vector3<f64>| env.gravity_at(r));
        }
        let held_down = self.structure.held_down;
        let mut program = self
            .attitude_override
            .or_else(|| v.guidance.as_ref().map(|g| g.program(t)))
            .unwrap_or([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        // Lateral guidance: steer the yaw programme against the predicted impact cross-range
        // of the navigated state.
        let decl = v.computer.as_ref();
        let mut dpsi = 0.0;
        if let (Some(lat), Some(g)) = (
            decl.and_then(|c| c.lateral.as_ref()),
            decl.and_then(|c| c.cutoff),
        ) && t >= lat.from_s
            && !held_down
            && self.attitude_override.is_none()
        {
            // The navigated state moved from the IMU's mounting point to the guidance point.
            let d = self.guidance_point_m - v.imu_mount_m(self.active.unwrap_or(0));
            let r_g = nav.r_m + nav.q * d;
            let v_g = nav.v_m_s + nav.q * self.last_rate.cross(&d);
            let h = g.crossrange(&r_g, &v_g) - lat.nominal.eval_clamped(t);
            let cycle_s = decl.map_or(0.0, |c| c.cycle_s);
            let h_dot = self.crossrange_prev.map_or(0.0, |p| (h - p) / cycle_s);
            self.crossrange_prev = Some(h);
            dpsi = (lat.gains[0] * h + lat.gains[1] * h_dot).clamp(-lat.limit_rad, lat.limit_rad);
            program[1] += dpsi;
        }
        self.lateral_yaw_rad = dpsi;
        let att = nav.euler_launch();
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        let err = [
            wrap(att[0] - program[0]),
            wrap(att[1] - program[1]),
            wrap(att[2] - program[2]),
        ];
        // Rates measured by the gyros over the cycle, less the programme's own rate (a cycle
        // without increments keeps the last rates).
        let w_meas = if inc.dt_s > 0.0 {
            inc.dtheta_rad / inc.dt_s
        } else {
            self.last_rate
        };
        self.last_rate = w_meas;
        let eps = 1e-3;
        let mut next = self
            .attitude_override
            .or_else(|| v.guidance.as_ref().map(|g| g.program(t + eps)))
            .unwrap_or(program);
        next[1] += dpsi;
        let c0 = c_bl(program[0], program[1], program[2]);
        let w_prog = rates_between(&c0, &c_bl(next[0], next[1], next[2]), eps);
        let dw = w_meas - w_prog;
        // Channels: pitch about body z, yaw about body y, roll about body x.
        let rates = [dw.z, dw.y, dw.x];
        self.attitude_error_rad = err;
        if let Some(ctl) = self.controller.as_mut() {
            let cycle_s = decl.map_or(0.0, |c| c.cycle_s);
            let u = if held_down {
                [0.0; 3]
            } else {
                ctl.update(t, cycle_s, err, rates)
            };
            if held_down {
                ctl.reset();
            }
            for c in self.command.iter_mut() {
                *c = [0.0; 2];
            }
            for a in &self.allocations {
                if a.engines()
                    .iter()
                    .any(|&e| self.structure.burn_time(e, t).is_some())
                {
                    for (e, dy, dz) in a.allocate(u) {
                        self.command[e] = [dy, dz];
                    }
                }
            }
        }
        if let Some(rcs) = decl.and_then(|c| c.rcs)
            && self.rcs_on
            && !held_down
        {
            // Body axes x, y, z carry roll, yaw, pitch.
            let e_b = Vector3::new(err[2], err[1], err[0]);
            let mut tq = -(rcs.kp.component_mul(&e_b) + rcs.kd.component_mul(&dw));
            for i in 0..3 {
                tq[i] = tq[i].clamp(-rcs.max_torque[i], rcs.max_torque[i]);
            }
            self.rcs_torque_n_m = tq;
        } else {
            self.rcs_torque_n_m = Vector3::zeros();
        }
    }

    /// Its messages and telemetry of the cycle at `t`.
    fn send(&self, t: f64, out: &mut Outbox) {
        let height = self
            .nav
            .as_ref()
            .map_or(0.0, |n| self.v.environment.altitude(&n.r_m, t));
        for (port, slots) in &self.out_ports {
            let values = out.messages.set(*port);
            values.clear();
            values.extend(slots.iter().map(|(s, u)| {
                let si = match *s {
                    Slot::Angle(e, axis) => self.command[e][axis],
                    Slot::Height => height,
                    Slot::Torque(i) => self.rcs_torque_n_m[i],
                };
                si / u
            }));
        }
        self.report(&mut out.telemetry);
    }

    /// What it reports of itself: its navigated state, attitude errors and lateral yaw.
    fn report(&self, telemetry: &mut Telemetry) {
        telemetry.navigation = self
            .nav
            .as_ref()
            .zip(self.active)
            .map(|(n, imu)| NavigatedState {
                imu,
                r_m: n.r_m,
                v_m_s: n.v_m_s,
                q: n.q,
            });
        telemetry.attitude_error_rad = self.attitude_error_rad;
        telemetry.lateral_yaw_rad = self.lateral_yaw_rad;
    }
}

impl FlightSoftware for BuiltinFlightSoftware {
    fn start(
        &mut self,
        t_s: f64,
        alignment: &[Alignment],
        telemetry: &mut Telemetry,
    ) -> Result<(), FswError> {
        if let Some(k) = self.active {
            let a = alignment.iter().find(|a| a.imu == k).ok_or_else(|| {
                FswError::software(format!(
                    "no ground alignment for IMU `{}`, the one the flight software starts on",
                    self.v.imus[k].name
                ))
            })?;
            self.nav = Some(Strapdown::new(t_s, a.r_m, a.v_m_s, a.q));
        }
        self.report(telemetry);
        Ok(())
    }

    fn cycle(&mut self, t_s: f64, received: &Messages, out: &mut Outbox) -> Result<(), FswError> {
        self.cycles += 1;
        self.hear_sequence(received);
        self.hear_imus(received);
        // The IMU in use lost on the bus: navigation falls back on another still aboard.
        if let Some(k) = self.active
            && self.lost[k]
        {
            let other = (0..self.v.imus.len()).find(|&j| j != k && self.aboard(j) && !self.lost[j]);
            match other {
                Some(j) => {
                    self.switch_imu(j);
                    out.telemetry.notices.push((
                        "imu_failover".into(),
                        format!(
                            "IMU `{}` lost on the bus: navigation continues on `{}`",
                            self.v.imus[k].name, self.v.imus[j].name
                        ),
                    ));
                }
                None => {
                    out.telemetry.stop = Some((
                        "navigation_lost".into(),
                        format!(
                            "IMU `{}` lost on the bus and no other IMU on the vehicle proper answers: navigation is lost",
                            self.v.imus[k].name
                        ),
                    ));
                }
            }
        }
        // A cycle in which the IMU in use did not answer navigates on another IMU's
        // increments (the same rotation; its specific force differs by the rotational terms
        // over the lever arm, millimetres per second squared here), so that a failing IMU
        // costs the navigation nothing while the computer decides it is lost. When it answers
        // again, its increments hold the cycles it missed too (its terminal keeps what it could
        // not send): what the stand-in gave for them is taken back out, so that no cycle is
        // navigated twice.
        let inc = self.active.and_then(|k| match self.delivered[k].take() {
            Some(mut own) => {
                if let Some(given) = self.stand_in.take() {
                    own.dv_m_s -= given.dv_m_s;
                    own.dtheta_rad -= given.dtheta_rad;
                    own.dt_s -= given.dt_s;
                }
                Some(own)
            }
            None => {
                let other = self.delivered.iter_mut().find_map(|d| d.take())?;
                let given = self.stand_in.get_or_insert(ImuIncrements {
                    dv_m_s: Vector3::zeros(),
                    dtheta_rad: Vector3::zeros(),
                    dt_s: 0.0,
                });
                given.dv_m_s += other.dv_m_s;
                given.dtheta_rad += other.dtheta_rad;
                given.dt_s += other.dt_s;
                Some(other)
            }
        });
        self.fly(t_s, inc);
        self.send(t_s, out);
        Ok(())
    }

    fn command_attitude(&mut self, attitude_rad: Option<[f64; 3]>) -> Result<(), String> {
        self.attitude_override = attitude_rad;
        Ok(())
    }
}

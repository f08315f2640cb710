//! The point-mass granularity (3-DOF): position, velocity and each tank's propellant, with the
//! attitude taken from the guidance command. Its step controls its own error: Dormand–Prince
//! 5(4) sub-steps, each sized so that its local error stays under 1e-5 m, 1e-7 m/s and 1e-5 kg
//! a tank, which lets the scheduler hand it a whole record interval where nothing else is due
//! (it has no computer). Off the pad and the rail a sub-step is not cut short at the end of
//! what it was handed: it runs its own length, and the states inside it (the records, the
//! events' trial times) come from its continuous extension (Shampine's, of order 4), so the
//! sub-steps are those the error asks for, not those the record interval leaves. A sub-step
//! ends at the next kink of the tables it flies through, where a linear interpolant's slope
//! turns and an order-5 step straddling it would be cut down by its error estimate: the
//! attitude programme's nodes and the burning engines' curves and throttles, known ahead; the
//! drag table's Mach nodes and the atmosphere's layer bases, predicted from the last
//! sub-steps' ends. Thrust, mass flow and
//! the attitude programme are evaluated at each stage's own time, so they stay consistent
//! inside the step.
//!
//! The forces are the force layer's sum for the vehicle proper with the programme attitude,
//! of which the point mass takes the resultant force (no moments), and of the aerodynamics only
//! the drag at zero incidence along −v_rel ([`AeroLoads::DragOnly`]): the paper's standard
//! trajectory, a trimmed vehicle whose lift it does not model. A choice of this granularity,
//! not of the physics.

use super::{Dynamics, Kept, Observation};
use crate::env::attitude::{
    c_bl, c_bl_from_ned, euler_from_c_bl, quaternion_from_euler, quaternion_l_to_b, rates_between,
};
use crate::forces::Config;
use crate::forces::{self, AeroLoads, BodyState, ForceSum};
use crate::model::Vehicle;
use crate::na::{UnitQuaternion, Vector3};
use crate::record::Sample;

/// The integrated state.
#[derive(Debug, PartialEq)]
pub struct PointMassState {
    /// Position in L, m.
    pub r: Vector3<f64>,
    /// Inertial velocity in L, m/s.
    pub v: Vector3<f64>,
    /// Propellant per tank, kg.
    pub propellant: Vec<f64>,
}

impl Clone for PointMassState {
    fn clone(&self) -> Self {
        PointMassState {
            r: self.r,
            v: self.v,
            propellant: self.propellant.clone(),
        }
    }

    // Field by field, so that a checkpoint reuses the propellant's buffer.
    fn clone_from(&mut self, source: &Self) {
        self.r = source.r;
        self.v = source.v;
        self.propellant.clone_from(&source.propellant);
    }
}

/// The forces at one instant and what they give.
#[derive(Debug, Clone, Default)]
struct Eval {
    sum: ForceSum,
    accel: Vector3<f64>,
    mass_kg: f64,
}

/// Point-mass dynamics of the vehicle proper. Separated segments are dropped (their mass
/// leaves the state); they fly on only in the multibody granularity.
#[derive(Debug, Clone)]
pub struct PointMass {
    state: PointMassState,
    saved: Option<PointMassState>,
    /// The forces of the present state.
    kept: Kept<Eval>,
    /// Scratch for the integration stages.
    scratch: Eval,
    /// The sub-steps' stages, kept so that a step allocates nothing.
    stages: Stages,
    /// The stages' propellant.
    stage_propellant: Vec<f64>,
    /// The sub-step the controller asks for next, s (saved with the state, so that a trial
    /// step from the checkpoint is the same function of its length every time).
    hint: f64,
    saved_hint: f64,
    /// The last sub-step taken, which the present state lies on.
    segment: Segment,
    saved_segment: Option<Segment>,
}

/// An accepted sub-step from t0 to t1, kept for its continuous extension: the present
/// state is read from it anywhere inside, and the next sub-step starts at its end.
#[derive(Debug, Default)]
struct Segment {
    /// Whether the present state lies on it (off it after a change of configuration, on the
    /// pad and on the rail, where the state is constrained at each sub-step's end).
    live: bool,
    /// Start, s.
    t0: f64,
    /// End, s: the instant the next sub-step starts from, kept as it was reached rather
    /// than as t0 + (t1 − t0), which may round to another.
    t1: f64,
    r0: Vector3<f64>,
    v0: Vector3<f64>,
    p0: Vec<f64>,
    r1: Vector3<f64>,
    v1: Vector3<f64>,
    p1: Vec<f64>,
    kr: [Vector3<f64>; 7],
    kv: [Vector3<f64>; 7],
    flows: [Vec<f64>; 7],
    /// The Mach number and the altitude (m) at the ends of the last three segments, oldest
    /// first, and their instants, s (its own end last; NaN where the flight before was not
    /// on segments): the parabolas through them predict where the air's tables turn,
    /// [`PointMass::next_air_kinks`].
    air: [[f64; 2]; 3],
    air_t: [f64; 3],
}

impl Segment {
    /// Its end, s.
    fn end(&self) -> f64 {
        self.t1
    }

    /// The state at `t` (inside the segment, or a nanosecond past either end) into `s`.
    fn state_at(&self, t: f64, s: &mut PointMassState) {
        let h = self.t1 - self.t0;
        let theta = (t - self.t0) / h;
        s.r = continuous_extension(self.r0, self.r1, |i| self.kr[i], h, theta);
        s.v = continuous_extension(self.v0, self.v1, |i| self.kv[i], h, theta);
        for (i, p) in s.propellant.iter_mut().enumerate() {
            *p = continuous_extension(self.p0[i], self.p1[i], |j| self.flows[j][i], h, theta);
        }
    }
}

impl Clone for Segment {
    fn clone(&self) -> Self {
        Segment {
            live: self.live,
            t0: self.t0,
            t1: self.t1,
            r0: self.r0,
            v0: self.v0,
            p0: self.p0.clone(),
            r1: self.r1,
            v1: self.v1,
            p1: self.p1.clone(),
            kr: self.kr,
            kv: self.kv,
            flows: self.flows.clone(),
            air: self.air,
            air_t: self.air_t,
        }
    }

    // Field by field, so that a checkpoint reuses the buffers.
    fn clone_from(&mut self, o: &Self) {
        self.live = o.live;
        self.t0 = o.t0;
        self.t1 = o.t1;
        self.r0 = o.r0;
        self.v0 = o.v0;
        self.p0.clone_from(&o.p0);
        self.r1 = o.r1;
        self.v1 = o.v1;
        self.p1.clone_from(&o.p1);
        self.kr = o.kr;
        self.kv = o.kv;
        self.flows.clone_from(&o.flows);
        self.air = o.air;
        self.air_t = o.air_t;
    }
}

/// The first kink after `tc` of a source whose next kink after a time is `node_after`, if a
/// sub-step from `tc` to `t_stop` would pass it and no other kink of that source (one within
/// a nanosecond of `t_stop` is not passed: the sub-step ends there).
fn alone(node_after: &dyn Fn(f64) -> f64, tc: f64, t_stop: f64) -> Option<f64> {
    let first = node_after(tc);
    (first <= t_stop + 1e-9 && node_after(first) > t_stop - 1e-9).then_some(first)
}

/// Shampine's continuous extension of a Dormand–Prince 5(4) step (Hairer, Nørsett & Wanner,
/// *Solving ODEs I*, §II.6, the dense output of DOPRI5): the state at t0 + θh from the step's
/// two ends y0, y1 and its seven stage derivatives `k`, of order 4 (exact where the solution
/// is a polynomial of degree 4), equal to y0 at θ = 0 and to y1 at θ = 1.
fn continuous_extension<T>(y0: T, y1: T, k: impl Fn(usize) -> T, h: f64, theta: f64) -> T
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let rise = y1 - y0;
    let first = k(0) * h - rise;
    let second = rise - k(6) * h - first;
    let fifth = (k(0) * DENSE_D[0]
        + k(2) * DENSE_D[2]
        + k(3) * DENSE_D[3]
        + k(4) * DENSE_D[4]
        + k(5) * DENSE_D[5]
        + k(6) * DENSE_D[6])
        * h;
    let rest = 1.0 - theta;
    y0 + (rise + (first + (second + fifth * rest) * theta) * rest) * theta
}

/// The seven stages of a Dormand–Prince sub-step: the derivatives of r (the velocity), of v
/// (the acceleration) and of the propellant (the flows); the last stage's forces, which are
/// those of the solution and become the next present state's (first same as last).
#[derive(Debug, Clone, Default)]
struct Stages {
    kr: [Vector3<f64>; 7],
    kv: [Vector3<f64>; 7],
    flows: [Vec<f64>; 7],
    last: Eval,
    r5: Vector3<f64>,
    v5: Vector3<f64>,
}

/// Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, *Solving ODEs I*, table II.5.2): the nodes.
const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Its coefficients, row `i` for stage `i + 1`; the last row is the fifth-order solution.
const DP_A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// The fifth-order solution less the embedded fourth-order one, per stage.
const DP_E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// The weights of the continuous extension's last term (Shampine 1986, as in DOPRI5's
/// CONTD5), per stage (the second has none).
const DENSE_D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];
/// The local error a sub-step may leave in position, m.
const ATOL_R_M: f64 = 1e-5;
/// The local error a sub-step may leave in velocity, m/s.
const ATOL_V_M_S: f64 = 1e-7;
/// The local error a sub-step may leave in a tank's propellant, kg.
const ATOL_PROPELLANT_KG: f64 = 1e-5;
/// The longest sub-step, s (a coast's error would allow longer; the events' conditions are
/// looked for at the ends of what the scheduler hands, not of the sub-steps, so this only
/// bounds how far a sub-step runs past a change of configuration it is then cut back from).
const MAX_SUBSTEP_S: f64 = 1.0;
/// The shortest sub-step, s, taken whatever its error estimate.
const MIN_SUBSTEP_S: f64 = 1e-4;
/// The most a sub-step grows over the one before.
const MAX_GROWTH: f64 = 5.0;

impl PointMass {
    /// The state at the start of a run.
    pub fn new(v: &Vehicle, t0: f64) -> PointMass {
        let env = &v.environment;
        let (r, vel) = match v.initial.kind {
            crate::model::schema::InitialKind::LaunchSite => env.pad_state(t0),
            crate::model::schema::InitialKind::Free => {
                let r = Vector3::zeros();
                (
                    r,
                    env.velocity_from_ned(&r, t0, &v.initial.velocity_ned_m_s),
                )
            }
        };
        PointMass {
            state: PointMassState {
                r,
                v: vel,
                propellant: v.tanks.iter().map(|t| t.initial_propellant_kg).collect(),
            },
            saved: None,
            kept: Kept::default(),
            scratch: Eval::default(),
            stages: Stages::default(),
            stage_propellant: Vec::new(),
            hint: MAX_SUBSTEP_S,
            saved_hint: MAX_SUBSTEP_S,
            segment: Segment::default(),
            saved_segment: None,
        }
    }

    /// The current state.
    pub fn state(&self) -> &PointMassState {
        &self.state
    }

    fn attitude(v: &Vehicle, cfg: &Config, t: f64) -> [f64; 3] {
        if let Some(rail) = cfg.rail(v) {
            // The rail holds the attitude: along it, turning with the Earth.
            let turn =
                crate::env::pad::earth_turn(&v.environment.earth_rate(), t) * rail.attitude();
            return euler_from_c_bl(&turn.to_rotation_matrix().matrix().transpose());
        }
        if let Some(a) = cfg.attitude_override {
            return a;
        }
        match (&v.guidance, v.initial.attitude_ned_rad) {
            (Some(g), _) => g.program(t),
            (None, Some([yaw, pitch, roll])) => {
                let c = c_bl_from_ned(
                    yaw,
                    pitch,
                    roll,
                    &v.environment.ned_at(&Vector3::zeros(), 0.0),
                );
                euler_from_c_bl(&c)
            }
            // Unguided, the point keeps the attitude it stood with: along its rail, or up.
            (None, None) => v
                .initial
                .rail
                .map_or([std::f64::consts::FRAC_PI_2, 0.0, 0.0], |r| r.euler_rad()),
        }
    }

    /// The first instant more than a nanosecond after `t` at which one of the flight's
    /// programmed inputs changes slope: a node of the attitude programme it flies, or of a
    /// burning engine's curve or throttle. A sub-step ends there rather than straddle it: the
    /// tables interpolate linearly, and a kink inside a sub-step is a first-order error its
    /// estimate shrinks it for (the paper's pitch programme has one every second).
    #[cfg(test)]
    fn next_kink(v: &Vehicle, cfg: &Config, t: f64) -> f64 {
        let mut next = f64::INFINITY;
        Self::for_each_input(v, cfg, |node_after| next = next.min(node_after(t)));
        next
    }

    /// Where a sub-step from `tc` to `t_stop` ends for the programmed inputs: at the first
    /// kink of one input (a table of the programme, or a burning engine's curve and throttle)
    /// that it would pass alone, or infinity. An input with two or more kinks inside the
    /// sub-step is fine at its scale (a programme tabulated at 100 Hz): each kink is then
    /// small, and the error control weighs them rather than a sub-step per node. Each input
    /// on its own, because a strong kink (the stage-2 throttle's end of ramp) falls in
    /// sub-steps that also hold a node of the programme. A kink counts as passed only
    /// strictly inside: one at the end is where the sub-step ends anyway.
    fn input_cut(v: &Vehicle, cfg: &Config, tc: f64, t_stop: f64) -> f64 {
        let mut cut = f64::INFINITY;
        Self::for_each_input(v, cfg, |node_after| {
            cut = cut.min(alone(node_after, tc, t_stop).unwrap_or(cut));
        });
        cut
    }

    /// Calls `visit` with each programmed input's next kink after a time (infinity past its
    /// last): the tables of the attitude programme the point flies, and each burning engine
    /// of the vehicle proper (its curve in burn time and its throttle in flight time).
    fn for_each_input(v: &Vehicle, cfg: &Config, mut visit: impl FnMut(&dyn Fn(f64) -> f64)) {
        const MARGIN_S: f64 = 1e-9;
        if cfg.rail(v).is_none()
            && cfg.attitude_override.is_none()
            && let Some(g) = &v.guidance
        {
            for table in [Some(&g.pitch), g.yaw.as_ref(), g.roll.as_ref()]
                .into_iter()
                .flatten()
            {
                visit(&|t| table.node_after(t, MARGIN_S).unwrap_or(f64::INFINITY));
            }
        }
        let body = &cfg.bodies[0];
        for (i, e) in v.engines.iter().enumerate() {
            if let (Some(lit), None) = (cfg.engines[i].ignited_at, cfg.engines[i].cut_at)
                && body.contains(&e.segment)
            {
                visit(&|t| e.next_node_after(lit, t, MARGIN_S));
            }
        }
    }

    /// The next two instants after the segment's end at which the Mach number reaches a kink
    /// of the drag coefficient the point mass flies, and the next two at which the altitude
    /// reaches a base of the atmosphere's layers: the state's own kinks, which the sub-steps
    /// cannot know ahead as they know the programme's. Each quantity runs on along the
    /// parabola through the last three segments' ends (a line through the last two when
    /// there are not three). A sub-step then ends at a kink rather than straddle it: a node
    /// of the transonic table inside a 1 s sub-step had the error control reject it down to
    /// a few hundredths, 8 to 15 sub-steps a node (the paper flight's nodes 0.8–1.3 at
    /// 16–26 s), the tropopause 7. The tolerances want a kink hit to about a millisecond,
    /// which a line's 20 ms misses and the parabola meets. A kink nearer than a hundredth of
    /// the sub-step `hs` is left to the error control (that near the start it costs little).
    fn next_air_kinks(v: &Vehicle, cfg: &Config, seg: &Segment, hs: f64) -> [[f64; 2]; 2] {
        let none = [f64::INFINITY; 2];
        let ahead = |q: usize, kink: &dyn Fn(f64, bool, f64) -> Option<f64>| -> [f64; 2] {
            let [ta, tb, tc] = seg.air_t;
            let [ya, yb, yc] = seg.air.map(|a| a[q]);
            // Newton's divided differences: y(tc + τ) = yc + τ·(f1 + f2·(τ + tc − tb)).
            let f1 = (yc - yb) / (tc - tb);
            let f2 = if ta.is_finite() {
                (f1 - (yb - ya) / (tb - ta)) / (tc - ta)
            } else {
                0.0
            };
            let rate = f1 + f2 * (tc - tb);
            if !(rate.is_finite() && rate != 0.0 && f2.is_finite() && yc.is_finite()) {
                return none;
            }
            let at = |y: f64| {
                let mut tau = (y - yc) / rate;
                for _ in 0..4 {
                    let slope = f1 + f2 * (2.0 * tau + tc - tb);
                    if !(slope * rate > 0.0) {
                        break;
                    }
                    tau -= (yc + tau * (f1 + f2 * (tau + tc - tb)) - y) / slope;
                }
                if tau > 0.0 { tc + tau } else { f64::INFINITY }
            };
            let rising = rate > 0.0;
            let Some(first) = kink(yc, rising, (rate * hs).abs() * 0.01) else {
                return none;
            };
            let second = kink(first, rising, 0.0).map_or(f64::INFINITY, at);
            [at(first), second]
        };
        let mach = match forces::aero::model_of(v, &cfg.bodies[0]) {
            Some((_, model)) => ahead(0, &|m, rising, margin| {
                model.zero_lift_drag_kink(m, rising, margin)
            }),
            None => none,
        };
        let atmosphere = &v.environment.atmosphere;
        let altitude = ahead(1, &|h, rising, margin| {
            atmosphere.kink_altitude_toward(h, rising, margin)
        });
        [mach, altitude]
    }

    /// The attitude (body → L) the point flies with at `t`.
    fn orientation(v: &Vehicle, cfg: &Config, t: f64) -> UnitQuaternion<f64> {
        let [pitch, yaw, roll] = Self::attitude(v, cfg, t);
        quaternion_from_euler(pitch, yaw, roll)
    }

    fn mass(v: &Vehicle, cfg: &Config, propellant: &[f64]) -> f64 {
        let body = &cfg.bodies[0];
        let dry: f64 = body
            .iter()
            .map(|&s| match &v.segments[s].mass_table {
                Some(t) => t.table.properties(t.consumed_kg(propellant)).mass_kg,
                None => v.segments[s].dry.mass_kg,
            })
            .sum();
        // The propellant of a tabulated segment's tanks is in its table's mass.
        let wet: f64 = v
            .tanks
            .iter()
            .zip(propellant)
            .filter(|(t, _)| {
                body.contains(&t.segment) && v.segments[t.segment].mass_table.is_none()
            })
            .map(|(_, p)| p.max(0.0))
            .sum();
        dry + wet
    }

    /// The forces and the acceleration at (t, r, v, propellant).
    fn eval(
        v: &Vehicle,
        cfg: &Config,
        t: f64,
        r: &Vector3<f64>,
        vel: &Vector3<f64>,
        prop: &[f64],
        out: &mut Eval,
    ) {
        let q = Self::orientation(v, cfg, t);
        let segments = &cfg.bodies[0];
        let body = BodyState {
            segments,
            root: v.root_of(segments),
            proper: true,
            r_cg: *r,
            v_cg: *vel,
            q,
            // No rotation: the −İω term is zero, and moments are not taken.
            w_b: Vector3::zeros(),
            cg_m: Vector3::zeros(),
            mass_kg: 0.0,
            propellant: prop,
            stack: None,
        };
        forces::sum(v, cfg, &body, t, AeroLoads::DragOnly, &mut out.sum);
        out.mass_kg = Self::mass(v, cfg, prop);
        out.accel = forces::gravity(&v.environment, r) + q * out.sum.force_b() / out.mass_kg;
    }

    fn kept(&self, v: &Vehicle, cfg: &Config, t: f64) -> std::cell::Ref<'_, Eval> {
        let s = &self.state;
        self.kept
            .get(t, |e| Self::eval(v, cfg, t, &s.r, &s.v, &s.propellant, e))
    }
}

impl Dynamics for PointMass {
    fn checkpoint(&mut self) {
        super::save(&mut self.saved, &self.state);
        self.saved_hint = self.hint;
        super::save(&mut self.saved_segment, &self.segment);
    }

    fn rollback(&mut self) {
        if let Some(s) = &self.saved {
            self.state.clone_from(s);
        }
        self.hint = self.saved_hint;
        if let Some(s) = &self.saved_segment {
            self.segment.clone_from(s);
        }
        self.kept.invalidate();
    }

    fn reconfigured(&mut self) {
        // The segment ahead was flown with the configuration before: from here the next
        // sub-step starts at the present state.
        self.segment.live = false;
        self.kept.invalidate();
    }

    fn controls_its_error(&self) -> bool {
        true
    }

    fn step(&mut self, v: &Vehicle, cfg: &Config, t: f64, h: f64) -> Result<(), String> {
        let PointMass {
            state: s,
            kept,
            scratch,
            stages,
            stage_propellant: p,
            hint,
            segment: seg,
            ..
        } = self;
        let n = s.propellant.len();
        let t_end = t + h;
        // On the pad and the rail each sub-step's end is put back on the constraint, so the
        // sub-steps there end where they were asked to (the last one cut short).
        let constrained = cfg.held_down || cfg.rail(v).is_some();
        if constrained {
            seg.live = false;
        }
        // Inside the segment the present state runs on: read from it, no force evaluated (a
        // nanosecond past its end is the grid's rounding, not a new sub-step).
        if seg.live && t_end <= seg.end() + 1e-9 {
            seg.state_at(t_end, s);
            kept.invalidate();
            return Ok(());
        }
        for f in stages.flows.iter_mut() {
            f.resize(n, 0.0);
        }
        p.resize(n, 0.0);
        let mut tc;
        // The Mach number and the altitude at tc, for the segment that starts there.
        let mut air_tc;
        // The first stage of the first sub-step is the kept sum of the present state, or
        // where the present state lies on the segment, the segment's end's (first same as
        // last); the first of each later sub-step is the last stage of the one before, unless
        // the rail or the pad moved the state.
        if seg.live {
            tc = seg.end();
            s.r = seg.r1;
            s.v = seg.v1;
            s.propellant.copy_from_slice(&seg.p1);
            stages.kv[0] = seg.kv[6];
            stages.flows[0].copy_from_slice(&seg.flows[6]);
            air_tc = seg.air[2];
        } else {
            tc = t;
            let e = kept.get(t, |e| Self::eval(v, cfg, t, &s.r, &s.v, &s.propellant, e));
            stages.kv[0] = e.accel;
            stages.flows[0].copy_from_slice(&e.sum.flows);
            air_tc = [e.sum.air.mach, e.sum.air.altitude_m];
        }
        // The controller's size whatever was handed, so that the sub-steps do not depend on
        // how the flight is cut into spans (after a change of configuration the hint is of
        // the flight before it, and a first trial too long costs one rejected sub-step).
        let mut hs = *hint;
        let last_valid = loop {
            hs = hs.min(MAX_SUBSTEP_S);
            let mut t_stop = tc + hs;
            let mut cut_short = false;
            // The sub-step ends at the first kink it would pass alone in its source (`alone`):
            // each programmed input (`input_cut`), the drag table where the Mach number
            // reaches its nodes and the atmosphere where the altitude reaches its layers'
            // bases (`next_air_kinks`). Where it would pass two or more of one source, that
            // table is fine at its scale (a programme tabulated at 100 Hz) and the error
            // control weighs them rather than a sub-step per node.
            let mut cut = Self::input_cut(v, cfg, tc, t_stop);
            if seg.live && seg.t1 == tc {
                for [first, second] in Self::next_air_kinks(v, cfg, seg, hs) {
                    let pair = |t: f64| if t < first { first } else { second };
                    cut = cut.min(alone(&pair, tc, t_stop).unwrap_or(cut));
                }
            }
            if cut.is_finite() {
                cut_short = cut < t_stop;
                t_stop = cut;
            }
            // On the constraints a sub-step that would pass the end (or end within 1 ns of
            // it, the grid's own rounding) is cut short to it. Off them it runs its length,
            // wherever the end falls: the sub-steps are then the same however the flight is
            // cut into spans, and the state at the end is read from the last one.
            let closing = constrained && t_stop >= t_end - 1e-9;
            if closing {
                cut_short |= t_end < t_stop;
                t_stop = t_end;
            }
            let hh = t_stop - tc;
            let (r0, v0) = (s.r, s.v);
            stages.kr[0] = v0;
            for stage in 1..7 {
                let (mut dr, mut dv) = (Vector3::zeros(), Vector3::zeros());
                for (j, a) in DP_A[stage - 1].iter().enumerate().take(stage) {
                    if *a != 0.0 {
                        dr += stages.kr[j] * *a;
                        dv += stages.kv[j] * *a;
                    }
                }
                for (i, pi) in p.iter_mut().enumerate() {
                    let mut dp = 0.0;
                    for (j, a) in DP_A[stage - 1].iter().enumerate().take(stage) {
                        dp += stages.flows[j][i] * *a;
                    }
                    *pi = s.propellant[i] + hh * dp;
                }
                let (r, vel) = (r0 + dr * hh, v0 + dv * hh);
                let ts = match stage {
                    6 => t_stop,
                    _ => tc + DP_C[stage] * hh,
                };
                let out = if stage == 6 {
                    &mut stages.last
                } else {
                    &mut *scratch
                };
                Self::eval(v, cfg, ts, &r, &vel, p, out);
                stages.kr[stage] = vel;
                stages.kv[stage] = out.accel;
                stages.flows[stage].copy_from_slice(&out.sum.flows);
                if stage == 6 {
                    // The seventh stage is at the fifth-order solution itself.
                    stages.r5 = r;
                    stages.v5 = vel;
                }
            }
            // The embedded fourth-order solution's difference, scaled per component.
            let (mut er, mut ev) = (Vector3::zeros(), Vector3::zeros());
            for (j, e) in DP_E.iter().enumerate() {
                er += stages.kr[j] * *e;
                ev += stages.kv[j] * *e;
            }
            // The differences times the sub-step's length (a test takes them larger).
            #[cfg(not(test))]
            let scale = hh;
            #[cfg(test)]
            let scale = hh * tests::TIGHTER.get();
            let mut ratio: f64 = 0.0;
            if !cfg.held_down {
                ratio = ratio
                    .max((er * scale).amax() / ATOL_R_M)
                    .max((ev * scale).amax() / ATOL_V_M_S);
            }
            for i in 0..n {
                let e: f64 = DP_E.iter().zip(&stages.flows).map(|(c, f)| f[i] * c).sum();
                ratio = ratio.max((e * scale).abs() / ATOL_PROPELLANT_KG);
            }
            if !ratio.is_finite() {
                return Err(format!(
                    "body `vehicle`: non-finite position or velocity at t = {:.6} s",
                    tc + hh
                ));
            }
            // The usual step-size controller of an order-5 pair, with a safety factor and
            // bounded growth; a step that failed shrinks at most tenfold.
            let wish = if ratio == 0.0 {
                f64::INFINITY
            } else {
                0.9 * ratio.powf(-0.2)
            };
            let grow = wish.clamp(0.1, MAX_GROWTH);
            if ratio > 1.0 && hh > MIN_SUBSTEP_S {
                hs = (hh * grow).max(MIN_SUBSTEP_S);
                continue;
            }
            let t_next = t_stop;
            let (r, vel) = if cfg.held_down {
                // On the pad the vehicle moves with the Earth; only its propellant is
                // integrated.
                v.environment.pad_state(t_next)
            } else {
                match cfg.rail(v) {
                    Some(rail) => {
                        let on = rail.constrain(&v.environment, t_next, &stages.r5, &stages.v5);
                        (on.r, on.v)
                    }
                    None => (stages.r5, stages.v5),
                }
            };
            if !(r.iter().chain(vel.iter()).all(|x| x.is_finite())
                && p.iter().all(|x| x.is_finite()))
            {
                return Err(format!(
                    "body `vehicle`: non-finite position or velocity at t = {t_next:.6} s"
                ));
            }
            let valid = r == stages.r5 && vel == stages.v5;
            if !constrained {
                let end = &stages.last.sum.air;
                let air_end = [end.mach, end.altitude_m];
                (seg.air, seg.air_t) = if seg.live && seg.t1 == tc {
                    (
                        [seg.air[1], seg.air[2], air_end],
                        [seg.air_t[1], seg.air_t[2], t_stop],
                    )
                } else {
                    ([[f64::NAN; 2], air_tc, air_end], [f64::NAN, tc, t_stop])
                };
                air_tc = air_end;
                // The accepted sub-step becomes the segment the state runs on.
                seg.live = true;
                seg.t0 = tc;
                seg.t1 = t_next;
                seg.r0 = r0;
                seg.v0 = v0;
                seg.p0.clone_from(&s.propellant);
                seg.r1 = r;
                seg.v1 = vel;
                seg.p1.clone_from(p);
                seg.kr = stages.kr;
                seg.kv = stages.kv;
                std::mem::swap(&mut seg.flows, &mut stages.flows);
                for f in stages.flows.iter_mut() {
                    f.resize(n, 0.0);
                }
            }
            s.r = r;
            s.v = vel;
            s.propellant.copy_from_slice(p);
            tc = t_next;
            // A sub-step grows from itself as its error allows; one cut short (at a kink, at
            // the end) keeps at least the size asked for unless its own error says that was
            // too long.
            hs = if cut_short {
                (hh * grow).max(hs.min(hh * wish))
            } else {
                hh * grow
            };
            if closing || tc >= t_end - 1e-9 {
                break valid;
            }
            if !constrained {
                stages.kv[0] = seg.kv[6];
                stages.flows[0].copy_from_slice(&seg.flows[6]);
            } else if valid {
                stages.kv[0] = stages.kv[6];
                let (first, rest) = stages.flows.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
            } else {
                Self::eval(v, cfg, tc, &s.r, &s.v, &s.propellant, scratch);
                stages.kv[0] = scratch.accel;
                stages.flows[0].copy_from_slice(&scratch.sum.flows);
            }
        };
        *hint = hs.min(MAX_SUBSTEP_S);
        if tc != t_end {
            // The last sub-step ended off the end (past it, or within 1 ns short of it): the
            // present state is read from it.
            seg.state_at(t_end, s);
            kept.invalidate();
        } else if last_valid {
            kept.set(t_end, |e| std::mem::swap(e, &mut stages.last));
        } else {
            kept.invalidate();
        }
        Ok(())
    }

    fn observe(&self, v: &Vehicle, cfg: &Config, t: f64) -> Observation {
        let e = self.kept(v, cfg, t);
        Observation {
            altitude_m: e.sum.air.altitude_m,
            speed_m_s: self.state.v.norm(),
            airspeed_m_s: e.sum.air.airspeed_m_s,
            mach: e.sum.air.mach,
            dynamic_pressure_pa: e.sum.air.dynamic_pressure_pa,
        }
    }

    fn propellant(&self) -> &[f64] {
        &self.state.propellant
    }

    fn restructure(&mut self, _v: &Vehicle, _cfg: &Config, _t: f64) {
        // The mass follows `cfg.bodies[0]`; nothing else of a point changes at a separation.
        self.segment.live = false;
        self.kept.invalidate();
    }

    fn position_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.state.r, self.state.v)
    }

    fn samples(&self, v: &Vehicle, cfg: &Config, t: f64, out: &mut Vec<Sample>) {
        let s = &self.state;
        let e = self.kept(v, cfg, t);
        let att = Self::attitude(v, cfg, t);
        let c = c_bl(att[0], att[1], att[2]);
        // Point-mass rates are those of the commanded attitude (its right derivative).
        let eps = 1e-4;
        let a1 = Self::attitude(v, cfg, t + eps);
        let rates = rates_between(&c, &c_bl(a1[0], a1[1], a1[2]), eps);
        out.push(Sample::of_body(
            v,
            t,
            0,
            s.r,
            s.v,
            &quaternion_l_to_b(&c),
            rates,
            e.mass_kg,
            &e.sum,
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::rigid_body::{RigidBody, RigidEval};
    use crate::model::schema::InitialKind;

    thread_local! {
        /// How many times larger than itself a sub-step's error is taken (1: as flown), for
        /// the convergence check below; per thread, as the tests run side by side.
        pub(super) static TIGHTER: std::cell::Cell<f64> = const { std::cell::Cell::new(1.0) };
    }

    /// One Dormand–Prince step of y' = f(t, y) (scalar) from (t0, y0) over h: its end and
    /// its seven stage derivatives.
    fn dp_step(f: impl Fn(f64, f64) -> f64, t0: f64, y0: f64, h: f64) -> (f64, [f64; 7]) {
        let mut k = [0.0; 7];
        k[0] = f(t0, y0);
        let mut y1 = y0;
        for stage in 1..7 {
            let y = y0 + h * (0..stage).map(|j| DP_A[stage - 1][j] * k[j]).sum::<f64>();
            k[stage] = f(t0 + DP_C[stage] * h, y);
            y1 = y;
        }
        (y1, k)
    }

    #[test]
    fn the_continuous_extension_meets_both_ends_is_exact_for_a_quartic_and_of_order_four() {
        // y' = 1 + 2t − 3t² + 4t³: y = t + t² − t³ + t⁴ is a quartic, which an order-4
        // extension reproduces to round-off anywhere inside the step.
        let f = |t: f64, _y: f64| 1.0 + 2.0 * t - 3.0 * t * t + 4.0 * t * t * t;
        let exact = |t: f64| t + t * t - t.powi(3) + t.powi(4);
        let (t0, h) = (0.3, 0.7);
        let (y1, k) = dp_step(f, t0, exact(t0), h);
        for theta in [0.0, 0.1, 0.25, 0.5, 0.8, 1.0] {
            let y = continuous_extension(exact(t0), y1, |i| k[i], h, theta);
            let want = exact(t0 + theta * h);
            // A few ulps of values near 1.
            assert!((y - want).abs() < 1e-13, "θ = {theta}: {y} against {want}");
        }
        let y0 = exact(t0);
        assert_eq!(continuous_extension(y0, y1, |i| k[i], h, 0.0), y0);
        assert_eq!(continuous_extension(y0, y1, |i| k[i], h, 1.0), y1);
        // y' = y: the error at mid-step falls as h⁵ (local error of an order-4 extension),
        // 32 times per halving; a lower order would fall 16 times or less.
        let err = |h: f64| {
            let (y1, k) = dp_step(|_, y| y, 0.0, 1.0, h);
            (continuous_extension(1.0, y1, |i| k[i], h, 0.5) - (0.5 * h).exp()).abs()
        };
        let (e1, e2) = (err(0.1), err(0.05));
        println!(
            "mid-step errors {e1:.3e} (h 0.1) and {e2:.3e} (h 0.05): ratio {}",
            e1 / e2
        );
        assert!(e1 / e2 > 24.0 && e1 / e2 < 40.0, "{e1} {e2}");
    }

    /// The paper vehicle's upper stage flying alone, off the pad, its engines (returned) lit
    /// at 65 s.
    fn upper_stage_lit_at_65_s(v: &Vehicle) -> (Config, Vec<usize>) {
        let mut cfg = Config::initial(v);
        cfg.held_down = false;
        let stage2 = v.engines[v.engines.len() - 1].segment;
        cfg.bodies[0] = vec![stage2];
        let lit: Vec<usize> = (0..v.engines.len())
            .filter(|&i| v.engines[i].segment == stage2)
            .collect();
        for &i in &lit {
            cfg.engines[i].ignited_at = Some(65.0);
        }
        (cfg, lit)
    }

    #[test]
    fn the_next_kink_is_the_first_node_ahead_of_the_programme_or_a_burning_engine() {
        // The paper vehicle's upper stage flying alone, its engines lit at 65 s: the next
        // kink is the nearest of the pitch programme's (each second) and of the engines'
        // (their start transient's end, and the throttle table's nodes at 79.67 s, 100.96 s
        // and 120.04 s of flight time).
        let v = Vehicle::paper().unwrap();
        let (mut cfg, lit) = upper_stage_lit_at_65_s(&v);
        let pitch = &v.guidance.as_ref().unwrap().pitch;
        let mut from_engines = 0;
        for t in [65.5, 70.5, 79.3, 100.5, 119.9, 120.02] {
            let mut want = pitch.node_after(t, 1e-9).unwrap_or(f64::INFINITY);
            for &i in &lit {
                let n = v.engines[i].next_node_after(65.0, t, 1e-9);
                from_engines += usize::from(n < want);
                want = want.min(n);
            }
            let got = PointMass::next_kink(&v, &cfg, t);
            assert!((got - want).abs() < 1e-12, "t = {t}: {got} against {want}");
            assert!(got > t, "t = {t}: {got}");
        }
        assert!(from_engines > 0, "the engines' nodes never came first");
        // Flown with a fixed attitude, the programme's nodes are not kinks of this flight.
        cfg.attitude_override = Some([1.0, 0.0, 0.0]);
        for &i in &lit {
            cfg.engines[i].cut_at = Some(0.0);
        }
        assert_eq!(PointMass::next_kink(&v, &cfg, 7.3), f64::INFINITY);
    }

    #[test]
    fn a_sub_step_ends_at_the_first_kink_it_would_pass_alone_in_its_input() {
        // The upper stage lit at 65 s, as above: its throttle's end of ramp at 79.666 s.
        let v = Vehicle::paper().unwrap();
        let (cfg, _) = upper_stage_lit_at_65_s(&v);
        let throttle = 79.666299;
        // The sub-step also holds the programme's node at 80 s: the throttle's kink is still
        // alone in its own table, and the sub-step ends there.
        let cut = PointMass::input_cut(&v, &cfg, 79.12, 80.12);
        assert!((cut - throttle).abs() < 1e-6, "{cut}");
        // A programme node at the sub-step's very end is not passed.
        let cut = PointMass::input_cut(&v, &cfg, 79.12, 80.0);
        assert!((cut - throttle).abs() < 1e-6, "{cut}");
        // Two of the programme's nodes inside (71 and 72 s) and none of the engines': the
        // programme is fine at this scale, nothing cuts.
        assert_eq!(PointMass::input_cut(&v, &cfg, 70.5, 72.4), f64::INFINITY);
        // One node inside: it ends there.
        assert_eq!(PointMass::input_cut(&v, &cfg, 70.5, 71.4), 71.0);
    }

    #[test]
    fn the_airs_kinks_are_predicted_where_the_parabola_of_the_last_segments_reaches_them() {
        // Mach and altitude at three segment ends along exact parabolas: the predicted
        // instants are where the parabolas reach the drag table's kink at Mach 0.8 (the
        // paper's full stack) and the tropopause.
        let v = Vehicle::paper().unwrap();
        let mut cfg = Config::initial(&v);
        cfg.held_down = false;
        let mach = |t: f64| 0.7 + 0.05 * (t - 15.0) + 0.0003 * (t - 15.0).powi(2);
        let alt = |t: f64| 9_000.0 + 280.0 * (t - 15.0) + 2.0 * (t - 15.0).powi(2);
        let ts = [14.2, 15.0, 16.0];
        let seg = Segment {
            live: true,
            t0: 15.0,
            t1: 16.0,
            air: ts.map(|t| [mach(t), alt(t)]),
            air_t: ts,
            ..Segment::default()
        };
        let [m, h] = PointMass::next_air_kinks(&v, &cfg, &seg, 1.0);
        let root = |f: &dyn Fn(f64) -> f64, y: f64| {
            let (mut a, mut b) = (16.0, 200.0);
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if f(c) < y { a = c } else { b = c }
            }
            a
        };
        let tropopause = 6_356_766.0 * 11_000.0 / (6_356_766.0 - 11_000.0);
        assert!((m[0] - root(&mach, 0.8)).abs() < 1e-9, "{m:?}");
        assert!((m[1] - root(&mach, 0.9)).abs() < 1e-9, "{m:?}");
        assert!((h[0] - root(&alt, tropopause)).abs() < 1e-9, "{h:?}");
        assert!(h[1] > h[0], "{h:?}");
        // Without three ends, the line through the last two.
        let seg = Segment {
            air: [
                [f64::NAN; 2],
                [mach(15.0), alt(15.0)],
                [mach(16.0), alt(16.0)],
            ],
            air_t: [f64::NAN, 15.0, 16.0],
            ..seg
        };
        let [m, _] = PointMass::next_air_kinks(&v, &cfg, &seg, 1.0);
        let rate = mach(16.0) - mach(15.0);
        assert!(
            (m[0] - (16.0 + (0.8 - mach(16.0)) / rate)).abs() < 1e-9,
            "{m:?}"
        );
        // A Mach number that does not change predicts nothing.
        let seg = Segment {
            air: [[0.5, 1000.0]; 3],
            air_t: [14.0, 15.0, 16.0],
            ..seg
        };
        assert_eq!(
            PointMass::next_air_kinks(&v, &cfg, &seg, 1.0),
            [[f64::INFINITY; 2]; 2]
        );
    }

    #[test]
    fn the_paper_flight_at_tolerances_a_thousand_times_tighter_ends_where_it_did() {
        // The error control's tolerances (1e-5 m, 1e-7 m/s, 1e-5 kg a sub-step) against the
        // same flight with each sub-step's error taken a thousand times larger (sub-steps
        // about a quarter as long): the cut-off state must agree within [J]'s bounds on it
        // (0.5 m, 0.01 m/s), and the cut-off instant to the microsecond.
        let v = Vehicle::paper().unwrap();
        let opts = crate::RunOptions {
            until_s: Some(121.0),
            ..crate::RunOptions::default()
        };
        let cutoff = |tighter: f64| {
            TIGHTER.set(tighter);
            let f = crate::simulate(&v, &opts).unwrap();
            TIGHTER.set(1.0);
            let t = f
                .events
                .iter()
                .find(|e| e.name == "stage2_cutoff")
                .unwrap()
                .time_s;
            (t, f.at(0, t).unwrap())
        };
        let (ta, a) = cutoff(1.0);
        let (tb, b) = cutoff(1e3);
        let dr = (a.position_m - b.position_m).norm();
        let dv = (a.velocity_m_s - b.velocity_m_s).norm();
        println!(
            "against tolerances 1000× tighter: Δt {:.3e} s, |Δr| {dr:.3e} m, |Δv| {dv:.3e} m/s",
            ta - tb
        );
        assert!((ta - tb).abs() < 1e-6, "{ta} {tb}");
        assert!(dr < 0.5 && dv < 0.01, "|Δr| {dr} m, |Δv| {dv} m/s");
    }

    #[test]
    fn at_zero_incidence_and_gimbal_the_point_mass_force_is_the_rigid_bodys() {
        // The paper vehicle climbing straight up at 300 m/s at sea level, its axis along the
        // air-relative velocity (α = β = 0), not turning, every stage-1 engine burning
        // unswung: the point mass's drag-only convention loses nothing here.
        let mut v = Vehicle::paper().unwrap();
        v.initial.kind = InitialKind::Free;
        v.initial.hold_down = false;
        v.initial.velocity_ned_m_s = Vector3::new(0.0, 0.0, -300.0);
        v.initial.attitude_ned_rad = Some([0.7, std::f64::consts::FRAC_PI_2, 0.0]);
        v.initial.body_rates_rad_s = Vector3::zeros();
        let mut cfg = Config::initial(&v);
        cfg.held_down = false;
        for e in cfg.engines.iter_mut().take(6) {
            e.ignited_at = Some(-1.0);
        }
        let t = 10.0;
        let rb = RigidBody::new(&v, &cfg, t);
        let s = rb.state();
        let mut e = RigidEval::default();
        RigidBody::eval(&v, &cfg, t, s, &mut e);
        assert!(e.sum.air.alpha_rad.abs() < 1e-9 && e.sum.air.beta_rad.abs() < 1e-9);
        assert!(e.sum.air.dynamic_pressure_pa > 5e4);
        let rigid = s.q * e.sum.resultant(&e.cg_m).0;

        let c = s.q.to_rotation_matrix().into_inner().transpose();
        cfg.attitude_override = Some(euler_from_c_bl(&c));
        let mut p = Eval::default();
        PointMass::eval(&v, &cfg, t, &s.r, &s.v, &s.propellant, &mut p);
        let point = PointMass::orientation(&v, &cfg, t) * p.sum.force_b();
        println!("rigid body {rigid:?}\npoint mass {point:?}");
        assert!(
            (point - rigid).norm() < 1e-9 * rigid.norm(),
            "{point:?} vs {rigid:?}"
        );
        // And the accelerations agree but for the rigid body's lever-arm terms (none here).
        let accel_rb = e.accel;
        assert!((p.accel - accel_rb).norm() < 1e-9 * accel_rb.norm());
    }
}

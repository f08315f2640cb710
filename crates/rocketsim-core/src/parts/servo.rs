//! Gimbal servo actuators: one second-order actuator per gimbal axis, with position and rate
//! limits (DESIGN.md §7).
//!
//! The model is
//!
//! ```text
//! ẍ = ωn²·(sat(c) − x) − 2ζωn·ẋ,   |ẋ| ≤ rate_limit,   |x| ≤ limit
//! ```
//!
//! where `sat` clips the command at ±limit. It is integrated as a hybrid system with three modes:
//!
//! * **linear**: the second-order system above, integrated *exactly* over each interval (the
//!   command is constant over a step, so the zero-order-hold transition matrix e^{Aτ} is the
//!   exact solution, for any ζ ≥ 0: under-, critically and over-damped);
//! * **rate-saturated**: when |ẋ| has reached the rate limit and the linear acceleration still
//!   pushes it further, ẋ is held at ±rate_limit and x ramps linearly. The mode ends exactly
//!   when the linear acceleration changes sign, at x = c − 2ζ·ẋ/ωn (a closed-form time);
//! * **at the stop**: reaching ±limit zeroes the rate. Because the command is clipped at
//!   ±limit the acceleration at the stop never points outward, so the linear mode resumes from
//!   there by itself.
//!
//! Mode changes are located inside the step: the ramp's end and the stop in closed form, the
//! start of rate saturation (or a stop reached in the linear mode) by bisection on the exact
//! solution. Each step is also cut into sub-steps with |p|·h_sub ≤ 0.1 (|p| the fastest pole)
//! so that a short excursion beyond a limit cannot fall between two checks. With no limit
//! active the result is the exact solution up to rounding, whatever the step.

/// Parameters of one servo axis (SI units: rad, rad/s).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ServoParams {
    /// Natural frequency ωn, rad/s (finite, > 0).
    pub natural_frequency_rad_s: f64,
    /// Damping ratio ζ (finite, ≥ 0).
    pub damping: f64,
    /// Rate limit, rad/s (> 0; `f64::INFINITY` for none).
    pub rate_limit_rad_s: f64,
    /// Position limit ±limit, rad (> 0; `f64::INFINITY` for none). The command is clipped at
    /// the same value.
    pub limit_rad: f64,
}

impl ServoParams {
    /// Checks the parameters; the message names the faulty one. A servo built from parameters
    /// that fail this check never moves (its `step` does nothing), so the vehicle loader should
    /// call this and refuse the file.
    pub fn validate(&self) -> Result<(), String> {
        let w = self.natural_frequency_rad_s;
        if !(w > 0.0) || !w.is_finite() {
            return Err(format!(
                "servo natural frequency must be finite and > 0 rad/s (got {w})"
            ));
        }
        let z = self.damping;
        if !(z >= 0.0) || !z.is_finite() {
            return Err(format!(
                "servo damping ratio must be finite and >= 0 (got {z})"
            ));
        }
        if !(self.rate_limit_rad_s > 0.0) {
            return Err(format!(
                "servo rate limit must be > 0 rad/s (got {})",
                self.rate_limit_rad_s
            ));
        }
        if !(self.limit_rad > 0.0) {
            return Err(format!(
                "servo position limit must be > 0 rad (got {})",
                self.limit_rad
            ));
        }
        Ok(())
    }
}

/// Largest ωn·h of one sub-step (|pole|·h_sub ≤ 0.1).
const MAX_POLE_STEP: f64 = 0.1;
/// Upper bound on sub-steps per call (a huge h with a stiff servo: just settle).
const MAX_SUBSTEPS: usize = 100_000;
/// Mode changes handled inside one sub-step before finishing it without event location.
const MAX_EVENTS: usize = 16;
/// Relative slack for detecting a limit crossing (rounding must not trigger an event).
const SLACK: f64 = 1e-12;
/// Within this fraction of the limit of its command (and the rate's likewise), a servo is
/// at rest on it.
const SETTLED: f64 = 1e-15;

/// One servo axis. Starts at rest at 0 with a 0 command.
#[derive(Debug, Clone, PartialEq)]
pub struct Servo {
    params: ServoParams,
    valid: bool,
    x: f64,
    v: f64,
    /// The held command, already clipped at ±limit.
    cmd: f64,
    /// The last interval's transition coefficients (τ, E·C, E·S): the sub-steps repeat τ.
    coeffs: std::cell::Cell<(f64, f64, f64)>,
}

impl Servo {
    /// A servo at rest at 0 (see [`ServoParams::validate`] for invalid parameters).
    pub fn new(params: ServoParams) -> Servo {
        Servo {
            params,
            valid: params.validate().is_ok(),
            x: 0.0,
            v: 0.0,
            cmd: 0.0,
            coeffs: std::cell::Cell::new((f64::NAN, 0.0, 0.0)),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &ServoParams {
        &self.params
    }

    /// Deflection, rad.
    pub fn position_rad(&self) -> f64 {
        self.x
    }

    /// Deflection rate, rad/s.
    pub fn rate_rad_s(&self) -> f64 {
        self.v
    }

    /// The command being followed (the last finite command, clipped at ±limit), rad.
    pub fn command_rad(&self) -> f64 {
        self.cmd
    }

    /// Puts the servo at rest at `position_rad` (clipped at ±limit) and makes that the held
    /// command, so it stays there until commanded. A non-finite value is ignored.
    pub fn set(&mut self, position_rad: f64) {
        if position_rad.is_finite() {
            let p = self.clip(position_rad);
            self.x = p;
            self.v = 0.0;
            self.cmd = p;
        }
    }

    /// Advances by `h` seconds with `command_rad` held over the step. A non-finite command keeps
    /// the previous one; a non-positive or non-finite `h` does nothing.
    pub fn step(&mut self, command_rad: f64, h: f64) {
        if command_rad.is_finite() {
            self.cmd = self.clip(command_rad);
        }
        if !self.valid || !(h > 0.0) || !h.is_finite() {
            return;
        }
        // At rest on its command it stays there (the exact solution), whatever h: the common
        // case of a servo whose engine does not burn or does not steer.
        if self.x == self.cmd && self.v == 0.0 {
            return;
        }
        if self.within_limits_throughout() {
            // The linear mode over the whole step: no limit can be reached, so neither a
            // rate ramp, a stop nor the limits' clean-up of `advance` applies (its result,
            // without its tests: a tenth of a rigid-body flight was the servos).
            (self.x, self.v) = self.propagate(self.x, self.v, h);
        } else {
            let n = ((self.fastest_pole() * h / MAX_POLE_STEP).ceil())
                .clamp(1.0, MAX_SUBSTEPS as f64) as usize;
            let hs = h / n as f64;
            for _ in 0..n {
                self.advance(hs);
            }
        }
        // Settled on its command to 1e-15 of its limit (1e-16 rad for the paper's), in
        // position and in the rate's scale ωn·e: at rest there, the limit the exact solution
        // only approaches. A servo no longer commanded (a separated booster's, half the
        // paper's flight) then costs nothing.
        let settled = SETTLED * self.params.limit_rad;
        if (self.x - self.cmd).abs() <= settled
            && self.v.abs() <= settled * self.params.natural_frequency_rad_s
        {
            self.x = self.cmd;
            self.v = 0.0;
        }
    }

    /// Whether the linear mode cannot reach a limit whatever the step, so that the step needs
    /// no sub-steps to catch an excursion: V = ẋ² + ωn²·(x − c)² never grows
    /// (dV/dt = −4ζωn·ẋ² ≤ 0), so |ẋ| ≤ √V and |x| ≤ |c| + √V/ωn for as long as the command
    /// is held. Most steps of a flight are such (the sub-steps were a tenth of its time).
    fn within_limits_throughout(&self) -> bool {
        let w = self.params.natural_frequency_rad_s;
        let (r, l) = (self.params.rate_limit_rad_s, self.params.limit_rad);
        let e = self.x - self.cmd;
        let v_bound = self.v * self.v + w * w * e * e;
        // A margin well above rounding, so that the check at the step's end cannot trip.
        let margin = 1.0 - 1e-9;
        // √V < r and |c| + √V/ωn < l, compared squared: the square root and the division
        // were a third of the servos' time (perf), waiting on their latency.
        let (rate, room) = (r * margin, (l * margin - self.cmd.abs()) * w);
        v_bound < rate * rate && room > 0.0 && v_bound < room * room
    }

    fn clip(&self, v: f64) -> f64 {
        let l = self.params.limit_rad;
        // `max`/`min` (not `clamp`) so that a bad limit cannot panic.
        v.max(-l).min(l)
    }

    fn fastest_pole(&self) -> f64 {
        let (w, z) = (self.params.natural_frequency_rad_s, self.params.damping);
        if z > 1.0 {
            w * (z + (z * z - 1.0).sqrt())
        } else {
            w
        }
    }

    /// Linear-mode acceleration.
    fn accel(&self, x: f64, v: f64) -> f64 {
        let (w, z) = (self.params.natural_frequency_rad_s, self.params.damping);
        w * w * (self.cmd - x) - 2.0 * z * w * v
    }

    /// Whether [`Servo::step`] under `command_rad` would leave it as it is, whatever the step:
    /// at rest on its command, which `command_rad` does not change.
    pub fn rests_under(&self, command_rad: f64) -> bool {
        self.x == self.cmd
            && self.v == 0.0
            && (!command_rad.is_finite() || self.clip(command_rad) == self.cmd)
    }

    /// Exact solution of the linear mode after τ from (x, v), the command held.
    fn propagate(&self, x: f64, v: f64, tau: f64) -> (f64, f64) {
        let (w, z) = (self.params.natural_frequency_rad_s, self.params.damping);
        let (ec, es) = self.transition(tau);
        let e0 = x - self.cmd;
        let zw = z * w;
        let e1 = ec * e0 + es * (zw * e0 + v);
        let v1 = ec * v + es * (-w * w * e0 - zw * v);
        (self.cmd + e1, v1)
    }

    /// Takes `other`'s last transition coefficients when it is the same actuator (equal
    /// parameters): servos of identical engines stepped over the same interval then compute
    /// e^{Aτ} once between them, with the same result to the bit.
    pub fn share_transition(&self, other: &Servo) {
        if self.params == other.params {
            self.coeffs.set(other.coeffs.get());
        }
    }

    /// The coefficients (E·C, E·S) of e^{Aτ}, from the cache when τ repeats.
    fn transition(&self, tau: f64) -> (f64, f64) {
        let (t, ec, es) = self.coeffs.get();
        if t == tau {
            return (ec, es);
        }
        let c = self.compute_transition(tau);
        self.coeffs.set((tau, c.0, c.1));
        c
    }

    fn compute_transition(&self, tau: f64) -> (f64, f64) {
        let (w, z) = (self.params.natural_frequency_rad_s, self.params.damping);
        // e^{Aτ} = E·(C·I + S·(A − sI)), s = −ζωn, for A = [[0, 1], [−ωn², −2ζωn]];
        // ec = E·C and es = E·S are formed directly so that no factor overflows.
        if z < 1.0 {
            let wd = w * (1.0 - z * z).sqrt();
            let e = (-z * w * tau).exp();
            let s = if wd > 0.0 { (wd * tau).sin() / wd } else { tau };
            (e * (wd * tau).cos(), e * s)
        } else if z == 1.0 {
            let e = (-w * tau).exp();
            (e, e * tau)
        } else {
            let q = w * (z * z - 1.0).sqrt();
            // Slow and fast poles: −ωn/(ζ + √(ζ²−1)) (no cancellation) and −ωn(ζ + √(ζ²−1)).
            let slow = (-w / (z + (z * z - 1.0).sqrt()) * tau).exp();
            let fast = (-w * (z + (z * z - 1.0).sqrt()) * tau).exp();
            (0.5 * (slow + fast), 0.5 * (slow - fast) / q)
        }
    }

    fn violates(&self, x: f64, v: f64) -> bool {
        let (r, l) = (self.params.rate_limit_rad_s, self.params.limit_rad);
        v.abs() > r * (1.0 + SLACK) || x.abs() > l * (1.0 + SLACK)
    }

    /// Hard limits after a linear interval (removes rounding beyond the limits).
    fn enforce(&mut self) {
        let (r, l) = (self.params.rate_limit_rad_s, self.params.limit_rad);
        if self.x.abs() >= l {
            self.x = l.copysign(self.x);
            if self.v * self.x > 0.0 {
                self.v = 0.0;
            }
        }
        if self.v.abs() > r {
            self.v = r.copysign(self.v);
        }
    }

    /// Advances one sub-step, locating the mode changes inside it.
    fn advance(&mut self, mut dt: f64) {
        let (w, z) = (self.params.natural_frequency_rad_s, self.params.damping);
        let (r, l) = (self.params.rate_limit_rad_s, self.params.limit_rad);
        let mut events = 0;
        // Set when a ramp has just ended (acceleration ≈ 0): rounding must not restart it.
        let mut ramp_ended = false;
        while dt > 0.0 {
            if events >= MAX_EVENTS {
                // Pathological chattering: finish the interval in the linear mode.
                (self.x, self.v) = self.propagate(self.x, self.v, dt);
                self.enforce();
                return;
            }
            events += 1;
            if !ramp_ended && self.v.abs() >= r && self.accel(self.x, self.v) * self.v > 0.0 {
                // Rate-saturated ramp. The linear acceleration ωn²(c − x − vt) − 2ζωn·v falls
                // to zero at t = (c − x)/v − 2ζ/ωn; the stop is reached at (±l − x)/v.
                let v = r.copysign(self.v);
                let t_exit = ((self.cmd - self.x) / v - 2.0 * z / w).max(0.0);
                let t_stop = ((l.copysign(v) - self.x) / v).max(0.0);
                if t_stop <= t_exit && t_stop <= dt {
                    self.x = l.copysign(v);
                    self.v = 0.0;
                    dt -= t_stop;
                } else {
                    let t = t_exit.min(dt);
                    self.x += v * t;
                    self.v = v;
                    dt -= t;
                    ramp_ended = true;
                }
                continue;
            }
            let (x1, v1) = self.propagate(self.x, self.v, dt);
            if !self.violates(x1, v1) {
                (self.x, self.v) = (x1, v1);
                self.enforce();
                return;
            }
            // A limit is crossed inside the interval: bisect for the crossing on the exact
            // solution (the sub-step is short, so the first crossing is the one bracketed).
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let (xm, vm) = self.propagate(self.x, self.v, mid);
                if self.violates(xm, vm) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let (xh, vh) = self.propagate(self.x, self.v, hi);
            if xh.abs() > l * (1.0 + SLACK) {
                // The stop: zero the rate into it.
                self.x = l.copysign(xh);
                self.v = 0.0;
            } else {
                // Start of rate saturation.
                self.x = xh;
                self.v = r.copysign(vh);
                self.enforce();
            }
            ramp_ended = false;
            dt -= hi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Uniform numbers in [0, 1) from an xorshift64 stream (reproducible, no dependency).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn params(w: f64, z: f64, rate: f64, limit: f64) -> ServoParams {
        ServoParams {
            natural_frequency_rad_s: w,
            damping: z,
            rate_limit_rad_s: rate,
            limit_rad: limit,
        }
    }

    /// Analytic unit-step response of ẍ = ωn²(1 − x) − 2ζωn ẋ from rest: (x, ẋ).
    fn step_response(w: f64, z: f64, t: f64) -> (f64, f64) {
        if z < 1.0 {
            let wd = w * (1.0 - z * z).sqrt();
            let e = (-z * w * t).exp();
            let k = z / (1.0 - z * z).sqrt();
            (
                1.0 - e * ((wd * t).cos() + k * (wd * t).sin()),
                e * w / (1.0 - z * z).sqrt() * (wd * t).sin(),
            )
        } else if z == 1.0 {
            let e = (-w * t).exp();
            (1.0 - e * (1.0 + w * t), e * w * w * t)
        } else {
            // Poles p1, p2 (both negative): x = 1 + (p2 e^{p1 t} − p1 e^{p2 t})/(p1 − p2).
            let q = (z * z - 1.0).sqrt();
            let (p1, p2) = (-w * (z - q), -w * (z + q));
            let (e1, e2) = ((p1 * t).exp(), (p2 * t).exp());
            (
                1.0 + (p2 * e1 - p1 * e2) / (p1 - p2),
                p1 * p2 * (e1 - e2) / (p1 - p2),
            )
        }
    }

    // The linear mode is the exact zero-order-hold solution, so with no limit active the only
    // error is rounding: a few ulps per sub-step, ~1e-14·A after a few hundred sub-steps. The
    // tolerance 1e-12·A leaves a 100× margin and is far below any integration error (an RK4 step
    // of ωn·h = 0.1 would err by ~1e-6·A).
    #[test]
    fn small_step_is_the_exact_second_order_response_for_every_damping() {
        let a = 0.01;
        for z in [0.0, 0.3, 0.7, 1.0, 1.6] {
            let w = 40.0;
            let mut s = Servo::new(params(w, z, 1e3, 1.0));
            for k in 1..=300 {
                s.step(a, 0.01);
                let (x, v) = step_response(w, z, k as f64 * 0.01);
                assert!(
                    (s.position_rad() - a * x).abs() < 1e-12 * a,
                    "ζ={z} k={k}: {} vs {}",
                    s.position_rad(),
                    a * x
                );
                assert!(
                    (s.rate_rad_s() - a * v).abs() < 1e-12 * a * w,
                    "ζ={z} k={k}"
                );
            }
        }
    }

    #[test]
    fn a_shared_transition_steps_as_the_servos_own_and_only_between_equal_servos() {
        let (a, b) = (params(40.0, 0.7, 1e3, 1.0), params(45.0, 0.7, 1e3, 1.0));
        let mut lead = Servo::new(a);
        lead.step(0.01, 0.0123);
        let (mut own, mut shared, mut other) = (Servo::new(a), Servo::new(a), Servo::new(b));
        own.step(0.02, 0.0123);
        shared.share_transition(&lead);
        assert_eq!(shared.coeffs.get(), lead.coeffs.get());
        shared.step(0.02, 0.0123);
        assert_eq!(shared, own, "to the bit");
        // Another actuator keeps its own coefficients (none yet).
        other.share_transition(&lead);
        assert!(other.coeffs.get().0.is_nan());
        let mut alone = Servo::new(b);
        other.step(0.02, 0.0123);
        alone.step(0.02, 0.0123);
        assert_eq!(other, alone);
    }

    #[test]
    fn small_step_overshoot_and_peak_time_are_the_analytic_ones() {
        let (w, z, a, h) = (40.0, 0.4, 0.01, 1e-4);
        let mut s = Servo::new(params(w, z, 1e3, 1.0));
        let mut peak = f64::NEG_INFINITY;
        let mut t_peak = f64::NAN;
        let mut prev = (0.0, 0.0);
        for k in 1..=2000 {
            s.step(a, h);
            let t = k as f64 * h;
            peak = peak.max(s.position_rad());
            // First downward zero of the rate, linearly interpolated between samples.
            if t_peak.is_nan() && prev.1 > 0.0 && s.rate_rad_s() <= 0.0 {
                t_peak = prev.0 + h * prev.1 / (prev.1 - s.rate_rad_s());
            }
            prev = (t, s.rate_rad_s());
        }
        let root = (1.0 - z * z).sqrt();
        let mp = (-PI * z / root).exp();
        let tp = PI / (w * root);
        // Sampling error of the maximum: x ≈ x_p − ½|ẍ_p|(t − tp)², |ẍ_p| = ωn²·Mp·A, |t − tp| ≤ h/2.
        let dpeak = 0.5 * w * w * mp * a * (0.5 * h).powi(2);
        let overshoot = peak / a - 1.0;
        assert!(
            overshoot <= mp + 1e-12 && overshoot >= mp - dpeak / a - 1e-12,
            "overshoot {overshoot} vs {mp}"
        );
        // Linear interpolation of the zero of ẋ: error ≤ |x'''/(2ẍ)|·h²/4 = ζωn·h²/4 at the peak.
        let dtp = z * w * h * h / 4.0;
        assert!(
            (t_peak - tp).abs() <= 2.0 * dtp,
            "t_peak {t_peak} vs {tp} (bound {dtp})"
        );
    }

    #[test]
    fn large_step_ramps_at_exactly_the_rate_limit_and_stays_inside_the_stop() {
        let (w, z, r, l, h) = (40.0, 0.2, 0.5, 0.1, 0.01);
        let mut s = Servo::new(params(w, z, r, l));
        // Independent prediction: from rest the linear response to the clipped command c = l
        // has ẋ = c·ωn/√(1−ζ²)·e^{−ζωn t}·sin(ωd t); the ramp starts when that reaches r
        // (bisection on the analytic formula), then x = x_R + r·(t − t_R) until the linear
        // acceleration vanishes at x_exit = c − 2ζr/ωn.
        let (mut lo, mut hi) = (0.0, 0.02);
        assert!(l * step_response(w, z, hi).1 > r);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if l * step_response(w, z, mid).1 > r {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let t_r = lo;
        let x_r = l * step_response(w, z, t_r).0;
        let x_exit = l - 2.0 * z * r / w;
        let mut ramp_samples = 0;
        let mut reached_stop = None;
        let mut prev_x = 0.0;
        let mut exit_bracketed = false;
        for k in 1..=300 {
            s.step(1.0, h); // far beyond the limit: clipped at l
            let t = k as f64 * h;
            let (x, v) = (s.position_rad(), s.rate_rad_s());
            assert!(x.abs() <= l, "k={k}: {x} beyond the stop");
            assert!(v.abs() <= r, "k={k}: rate {v}");
            if v == r {
                ramp_samples += 1;
                assert!(
                    (x - (x_r + r * (t - t_r))).abs() < 1e-12,
                    "k={k}: {x} vs ramp {}",
                    x_r + r * (t - t_r)
                );
            } else if ramp_samples > 0 && !exit_bracketed {
                exit_bracketed = true;
                assert!(prev_x <= x_exit && x_exit <= x, "{prev_x} {x_exit} {x}");
            }
            if let Some(k0) = reached_stop {
                assert!(x == l && v == 0.0, "k={k}: left the stop reached at {k0}");
            } else if x == l {
                assert_eq!(v, 0.0, "the stop zeroes the rate");
                reached_stop = Some(k);
            }
            prev_x = x;
        }
        // The ramp lasts (x_exit − x_R)/r ≈ 0.18 s: at least 17 full samples of 10 ms.
        assert!(ramp_samples >= ((x_exit - x_r) / r / h) as usize - 1);
        assert!(reached_stop.is_some());
        // Without the stop the same motion overshoots the command: the stop did the holding.
        let mut free = Servo::new(params(w, z, r, 10.0));
        let mut max_free = 0.0_f64;
        for _ in 0..300 {
            free.step(l, h);
            max_free = max_free.max(free.position_rad());
        }
        assert!(max_free > l + 1e-3, "{max_free}");
    }

    #[test]
    fn a_servo_settled_on_its_command_comes_to_rest_there_and_one_passing_through_does_not() {
        // 5 Hz, ζ 0.7 (the paper's): from a 0.05 rad step the exact response is within 1e-16
        // rad of the command after about 1.6 s (e^{−ζωn·t}); from then on the servo is at
        // rest on its command, exactly, as the exact solution is in the limit.
        let p = params(31.4, 0.7, 0.35, 0.1);
        let mut s = Servo::new(p);
        let mut at_rest = None;
        for k in 1..=300 {
            s.step(0.05, 0.01);
            if s.position_rad() == 0.05 && s.rate_rad_s() == 0.0 {
                at_rest.get_or_insert(k);
            } else {
                assert!(at_rest.is_none(), "left rest at step {k}");
            }
        }
        let k = at_rest.expect("came to rest");
        assert!((130..=220).contains(&k), "at rest after {k} steps");
        // Moving through its command fast (no rate limit), it is not stopped there.
        let mut fast = Servo::new(params(31.4, 0.2, f64::INFINITY, 0.1));
        fast.set(-0.08);
        let mut crossed = false;
        for _ in 0..200 {
            fast.step(0.0, 0.001);
            crossed |= fast.position_rad() > 0.0;
            assert!(fast.rate_rad_s() != 0.0 || fast.position_rad() != 0.0);
        }
        assert!(crossed, "the underdamped servo overshoots its command");
    }

    #[test]
    fn steady_state_equals_the_command() {
        let (w, z) = (30.0, 0.7);
        for c in [0.05, -0.03, 0.0, 0.2, -1.0] {
            let mut s = Servo::new(params(w, z, 0.3, 0.087));
            for _ in 0..500 {
                s.step(c, 0.01);
            }
            // After 5 s the transient is ~e^{−ζωn·5} = e^{−105}: only rounding is left.
            let expect = c.clamp(-0.087, 0.087);
            assert!(
                (s.position_rad() - expect).abs() < 1e-14,
                "{c}: {}",
                s.position_rad()
            );
            assert!(s.rate_rad_s().abs() < 1e-12);
        }
    }

    #[test]
    fn sinusoid_inside_the_bandwidth_has_the_linear_gain_and_phase() {
        let (w, z, amp) = (50.0, 0.6, 0.01);
        let h = 1e-3;
        let period_steps = 600; // ω = 2π/0.6 s ≈ 10.5 rad/s = ωn/4.8
        let om = 2.0 * PI / (period_steps as f64 * h);
        let mut s = Servo::new(params(w, z, 10.0, 0.2)); // peak rate ≈ 0.1 rad/s: no limit active
        // The command is held over each step at its mid-step value; such a staircase has the
        // fundamental amp·sinc(ωh/2)·sin(ωt) (zero-order hold: e^{−sh/2}·sinc, the half-step
        // delay cancelled by sampling at mid-step).
        let sinc = (om * h / 2.0).sin() / (om * h / 2.0);
        let settle = 5000; // 5 s: transient e^{−ζωn·5} = e^{−150}
        let periods = 5;
        let (mut sa, mut ca) = (0.0, 0.0);
        for k in 0..settle + periods * period_steps {
            let t_mid = (k as f64 + 0.5) * h;
            s.step(amp * (om * t_mid).sin(), h);
            if k >= settle {
                let t = (k + 1) as f64 * h;
                sa += s.position_rad() * (om * t).sin();
                ca += s.position_rad() * (om * t).cos();
            }
        }
        // Discrete Fourier projection over whole periods (exact orthogonality of the samples).
        let n = (periods * period_steps) as f64;
        let (bs, bc) = (2.0 * sa / n, 2.0 * ca / n);
        let gain = (bs * bs + bc * bc).sqrt() / (amp * sinc);
        let phase = bc.atan2(bs);
        // G(jω) = ωn² / (ωn² − ω² + 2jζωnω).
        let g = w * w / ((w * w - om * om).powi(2) + (2.0 * z * w * om).powi(2)).sqrt();
        let ph = -(2.0 * z * w * om).atan2(w * w - om * om);
        // What remains: the staircase's harmonics at 2πm/h ± ω (relative amplitude ≲ ωh/(2πm)
        // ≈ 2e-3), attenuated by (ωn/(2π/h))² ≈ 6e-5 and aliased back by the sampling: ~1e-7.
        assert!((gain - g).abs() < 1e-6 * g, "gain {gain} vs {g}");
        assert!((phase - ph).abs() < 1e-6, "phase {phase} vs {ph}");
        // The check is not vacuous: inside the bandwidth the response already lags and grows.
        assert!(g > 1.01 && ph < -0.1);
    }

    #[test]
    fn a_servo_that_rests_under_a_command_is_left_as_it_was_by_a_step_under_it() {
        // What the computer's servo loop passes over: at rest on its command, under that
        // command again, a command clipped to it, or a non-finite one (held). A new command,
        // a servo still moving, or one not yet on its command is stepped.
        let p = params(40.0, 0.5, 1.0, 0.1);
        let mut s = Servo::new(p);
        s.set(0.1);
        for (command, rests) in [
            (0.1, true),
            (0.3, true),
            (f64::NAN, true),
            (f64::INFINITY, true),
            (0.05, false),
            (-0.1, false),
        ] {
            assert_eq!(s.rests_under(command), rests, "{command}");
            let mut stepped = s.clone();
            stepped.step(command, 0.01);
            let state = |s: &Servo| (s.x, s.v, s.cmd);
            assert_eq!(state(&stepped) == state(&s), rests, "{command}");
        }
        s.step(0.05, 0.01);
        assert!(s.rate_rad_s() != 0.0 && !s.rests_under(0.05));
        // On the command in position but still moving: not at rest.
        let mut moving = Servo::new(p);
        moving.step(0.05, 0.005);
        moving.x = moving.cmd;
        assert!(moving.v != 0.0 && !moving.rests_under(0.05));
    }

    #[test]
    fn non_finite_commands_hold_the_last_command_and_set_puts_it_at_rest() {
        let p = params(40.0, 0.5, 1.0, 0.1);
        let mut a = Servo::new(p);
        let mut b = Servo::new(p);
        a.step(0.05, 0.01);
        b.step(0.05, 0.01);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            a.step(bad, 0.01);
            b.step(0.05, 0.01);
            assert_eq!(a, b);
        }
        // A step of zero, negative or NaN length does nothing.
        for h in [0.0, -0.01, f64::NAN] {
            a.step(0.05, h);
            assert_eq!(a, b);
        }
        a.set(0.5);
        assert_eq!(
            (a.position_rad(), a.rate_rad_s(), a.command_rad()),
            (0.1, 0.0, 0.1)
        );
        a.step(f64::NAN, 1.0);
        assert_eq!((a.position_rad(), a.rate_rad_s()), (0.1, 0.0));
        // Invalid parameters: refused by validate, and the servo does not move (nor panic).
        let bad = params(f64::NAN, 0.5, 1.0, 0.1);
        assert!(bad.validate().unwrap_err().contains("natural frequency"));
        assert!(params(40.0, -1.0, 1.0, 0.1).validate().is_err());
        assert!(params(40.0, 0.5, 0.0, 0.1).validate().is_err());
        assert!(params(40.0, 0.5, 1.0, f64::NAN).validate().is_err());
        assert!(
            params(40.0, 0.5, f64::INFINITY, f64::INFINITY)
                .validate()
                .is_ok()
        );
        let mut c = Servo::new(bad);
        c.step(0.05, 0.01);
        assert_eq!(c.position_rad(), 0.0);
    }

    #[test]
    fn limits_hold_for_random_parameters_commands_and_step_lengths() {
        // A logical invariant of the hybrid integration: whatever the parameters (under- and
        // over-damped), the commands (mostly beyond the limit) and the step lengths, the
        // position never leaves ±limit, the rate never leaves ±rate_limit, nothing is NaN.
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        for _ in 0..200 {
            let p = params(
                5.0 + 200.0 * rnd(),
                3.0 * rnd(),
                0.05 + 2.0 * rnd(),
                0.02 + 0.2 * rnd(),
            );
            let mut s = Servo::new(p);
            for _ in 0..200 {
                s.step(rnd() - 0.5, 0.001 + 0.05 * rnd());
                let (x, v) = (s.position_rad(), s.rate_rad_s());
                assert!(
                    x.abs() <= p.limit_rad && v.abs() <= p.rate_limit_rad_s,
                    "{p:?}: {x} {v}"
                );
            }
        }
    }

    #[test]
    fn a_step_taken_whole_when_no_limit_can_be_reached_is_the_sub_stepped_one() {
        // Where the bound says no limit can be reached, the step is taken in one exact
        // interval; the trajectory sampled densely over long horizons never leaves the limits
        // (the bound holds), and the whole step equals four sub-steps to rounding (both are
        // the exact solution).
        let mut rnd = uniform(0x9e37_79b9_7f4a_7c15);
        let mut whole = 0;
        for _ in 0..300 {
            let p = params(
                5.0 + 60.0 * rnd(),
                1.5 * rnd(),
                0.1 + rnd(),
                0.05 + 0.2 * rnd(),
            );
            let mut s = Servo::new(p);
            s.set((rnd() - 0.5) * p.limit_rad);
            s.cmd = (rnd() - 0.5) * 0.6 * p.limit_rad;
            s.v = (rnd() - 0.5) * 0.6 * p.rate_limit_rad_s;
            if !s.within_limits_throughout() {
                continue;
            }
            whole += 1;
            for k in 1..=400 {
                let (x, v) = s.propagate(s.x, s.v, k as f64 * 0.005);
                assert!(
                    x.abs() < p.limit_rad && v.abs() < p.rate_limit_rad_s,
                    "{p:?}"
                );
            }
            let mut sub = s.clone();
            s.step(s.cmd, 0.02);
            for _ in 0..4 {
                sub.advance(0.005);
            }
            assert!(
                (s.x - sub.x).abs() < 1e-14 * p.limit_rad,
                "{} {}",
                s.x,
                sub.x
            );
            assert!((s.v - sub.v).abs() < 1e-13 * p.rate_limit_rad_s);
        }
        assert!(whole > 50, "only {whole} cases inside the bound");
    }
}

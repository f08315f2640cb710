//! Strapdown navigation in the launch-inertial frame L (DESIGN.md §7).
//!
//! The flight computer integrates the IMU's increments (Δθ, Δv, in body axes) once per
//! computer cycle of length h:
//!
//! ```text
//! φ     = Δθ + (1/12) Δθ₋ × Δθ                                   (coning)
//! q_mid = q ⊗ exp(Δθ/2)
//! Δv'   = Δv + (1/24) Δθ × (Δθ × Δv) + (1/12)(Δθ₋ × Δv + Δv₋ × Δθ)  (rotation, sculling)
//! r_mid = r + v·h/2
//! v⁺    = v + R(q_mid) Δv' + g(r_mid)·h
//! r⁺    = r + (v + v⁺)/2 · h
//! q⁺    = q ⊗ exp(φ)
//! ```
//!
//! where Δθ₋, Δv₋ are the previous cycle's increments. With [`Strapdown::corrections`] off the
//! algorithm is the plain one (φ = Δθ, Δv' = Δv). The `(1/24)` term is what turns the
//! mid-cycle rotation into the exact ∫R(t)f dt for a constant rate and specific force:
//! exp(−Δθ/2)·∫₀¹exp(sΔθ)ds = I + [Δθ×]²/24 + O(Δθ⁴).
//!
//! Order of accuracy (local = per cycle, global = over a fixed flight time; h the cycle):
//!
//! | quantity | plain | with corrections |
//! |---|---|---|
//! | attitude | exact if the rotation axis is fixed in the body; else local h³ (coning), global h² | local h⁴, global h³ |
//! | velocity from Δv | local h³ ([ω×]²f h³/24 and sculling), global h² | local h⁴, global h³ (constant ω and f: local h⁵) |
//! | velocity from gravity | midpoint rule at the predicted r_mid: local h³, global h²; exact for uniform gravity | same |
//! | position | trapezoid: local h³·(jerk)/12, global h²; exact for constant acceleration in L | same |
//!
//! So the position is second order overall and, in uniform gravity, the velocity with
//! corrections is third order. The corrections from the previous cycle are applied only when
//! the previous cycle had the same length (within 1e-6 relative); [`Strapdown::reset_history`]
//! forgets it (call it when the computer switches to another IMU).

use crate::env::attitude::euler_from_c_bl;
use crate::na::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use crate::parts::imu::ImuIncrements;

/// The navigated state: position, velocity and attitude in L, and the time they hold at.
#[derive(Debug, Clone, PartialEq)]
pub struct Strapdown {
    /// Position in L, m.
    pub r_m: Vector3<f64>,
    /// Velocity in L (inertial), m/s.
    pub v_m_s: Vector3<f64>,
    /// Attitude: maps body components to L components (v_L = q · v_b).
    pub q: UnitQuaternion<f64>,
    /// Time, s from lift-off command.
    pub t_s: f64,
    /// Apply the coning, sculling and second-order rotation corrections (default true).
    pub corrections: bool,
    /// The previous cycle's (Δθ, Δv, dt), for the coning and sculling corrections.
    previous: Option<(Vector3<f64>, Vector3<f64>, f64)>,
}

impl Strapdown {
    /// A navigator that starts from the given state exactly (corrections on).
    pub fn new(t_s: f64, r_m: Vector3<f64>, v_m_s: Vector3<f64>, q: UnitQuaternion<f64>) -> Self {
        Self {
            r_m,
            v_m_s,
            q,
            t_s,
            corrections: true,
            previous: None,
        }
    }

    /// Initial alignment on the pad at `t_s` (s): position `r_m` (m, L) and velocity `v_m_s`
    /// (m/s, L) as given, and the attitude the true one `q_true` (body → L) turned by the small
    /// alignment-error rotation vector `alignment_error_rad` (rad, body axes):
    /// q = q_true ⊗ exp(δ). A body vector x is then believed to point along q_true·(exp(δ)·x).
    pub fn aligned(
        t_s: f64,
        r_m: Vector3<f64>,
        v_m_s: Vector3<f64>,
        q_true: UnitQuaternion<f64>,
        alignment_error_rad: &Vector3<f64>,
    ) -> Self {
        Self::new(t_s, r_m, v_m_s, q_true * rotation_exp(alignment_error_rad))
    }

    /// One computer cycle with the increments `inc` (dt = `inc.dt_s`) and the gravitational
    /// acceleration `gravity` (m/s², L) as a function of position in L (see the module
    /// documentation for the algorithm and its order). An empty interval (dt not > 0) is
    /// ignored.
    pub fn update(&mut self, inc: &ImuIncrements, gravity: &dyn Fn(&Vector3<f64>) -> Vector3<f64>) {
        let dt = inc.dt_s;
        if !(dt > 0.0) {
            return;
        }
        let dth = inc.dtheta_rad;
        let dv = inc.dv_m_s;
        let mut phi = dth;
        let mut dv_b = dv;
        if self.corrections {
            dv_b += dth.cross(&dth.cross(&dv)) / 24.0;
            if let Some((dth0, dv0, dt0)) = self.previous
                && (dt0 - dt).abs() <= 1e-6 * dt
            {
                phi += dth0.cross(&dth) / 12.0;
                dv_b += (dth0.cross(&dv) + dv0.cross(&dth)) / 12.0;
            }
        }
        let q_mid = self.q * rotation_exp(&(dth * 0.5));
        let r_mid = self.r_m + self.v_m_s * (0.5 * dt);
        let v_new = self.v_m_s + q_mid * dv_b + gravity(&r_mid) * dt;
        self.r_m += (self.v_m_s + v_new) * (0.5 * dt);
        self.v_m_s = v_new;
        self.q *= rotation_exp(&phi);
        self.q.renormalize();
        self.t_s += dt;
        self.previous = Some((dth, dv, dt));
    }

    /// Forgets the previous cycle's increments, so the next cycle applies no coning or
    /// sculling correction (use after an IMU switch or a gap in the increments).
    pub fn reset_history(&mut self) {
        self.previous = None;
    }

    /// C_BL = R(q)ᵀ: maps L components to body components.
    pub fn c_bl(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().matrix().transpose()
    }

    /// Navigated pitch, yaw, roll (rad) in the launch frame, C_BL = Rx(roll)·Ry(yaw)·Rz(pitch)
    /// (DESIGN.md §3; yaw within ±90°).
    pub fn euler_launch(&self) -> [f64; 3] {
        euler_from_c_bl(&self.c_bl())
    }
}

/// The unit quaternion of the rotation vector `v` (rad): exp(v/2) in quaternion terms,
/// with a series for tiny angles.
fn rotation_exp(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    let th2 = v.norm_squared();
    let (s, c) = if th2 < 1e-8 {
        // sin(θ/2)/θ and cos(θ/2) to θ⁴: the next terms are below 1e-26.
        (
            0.5 - th2 / 48.0 + th2 * th2 / 3840.0,
            1.0 - th2 / 8.0 + th2 * th2 / 384.0,
        )
    } else {
        let th = th2.sqrt();
        let (sh, ch) = (0.5 * th).sin_cos();
        (sh / th, ch)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(c, s * v.x, s * v.y, s * v.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::attitude::{c_bl, quaternion_l_to_b, rates_between};
    use crate::parts::imu::{Imu, ImuErrors, Noise};
    use std::f64::consts::FRAC_PI_2;

    const G0: f64 = 9.80665;
    const MU: f64 = 3.986004418e14;
    const RE: f64 = 6_371_000.0;

    fn uniform_g(_: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(0.0, -G0, 0.0)
    }

    /// Point-mass gravity with the Earth's centre below the pad.
    fn point_mass_g(r: &Vector3<f64>) -> Vector3<f64> {
        let d = r - Vector3::new(0.0, -RE, 0.0);
        -d * (MU / d.norm().powi(3))
    }

    fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
        (a.inverse() * b).angle()
    }

    /// ∫_{t0}^{t1} f dt by Gauss–Legendre with 5 nodes on each of 2 halves (exact for
    /// polynomials of degree 9; for the smooth, slow functions here the error is < 1e-18 of
    /// the integral).
    fn integrate(f: &dyn Fn(f64) -> Vector3<f64>, t0: f64, t1: f64) -> Vector3<f64> {
        let a = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let b = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let wa = (322.0 + 13.0 * 70f64.sqrt()) / 900.0;
        let wb = (322.0 - 13.0 * 70f64.sqrt()) / 900.0;
        let nodes = [(0.0, 128.0 / 225.0), (a, wa), (-a, wa), (b, wb), (-b, wb)];
        let mut sum = Vector3::zeros();
        let half = 0.5 * (t1 - t0);
        for k in 0..2 {
            let lo = t0 + k as f64 * half;
            let (mid, rad) = (lo + 0.5 * half, 0.5 * half);
            for (x, w) in nodes {
                sum += f(mid + rad * x) * (w * rad);
            }
        }
        sum
    }

    /// A smoothly rotating, accelerating flight known in closed form: launch-frame Euler
    /// angles φ, ψ, γ (rates scaled by `spin`) and a position polynomial plus sinusoid.
    struct Flight {
        spin: f64,
        gravity: fn(&Vector3<f64>) -> Vector3<f64>,
    }

    impl Flight {
        fn r0() -> Vector3<f64> {
            Vector3::new(0.0, 0.0, 0.0)
        }
        fn v0() -> Vector3<f64> {
            Vector3::new(323.184, 0.0, 240.963)
        }
        /// (φ, ψ, γ) and their rates.
        fn angles(&self, t: f64) -> ([f64; 3], [f64; 3]) {
            let s = self.spin;
            let a = [
                FRAC_PI_2 - 0.008 * s * t + 0.02 * (0.3 * s * t).sin(),
                0.03 * (0.2 * s * t).sin(),
                0.05 * (0.15 * s * t).sin() + 0.002 * s * t,
            ];
            let d = [
                s * (-0.008 + 0.006 * (0.3 * s * t).cos()),
                s * 0.006 * (0.2 * s * t).cos(),
                s * (0.0075 * (0.15 * s * t).cos() + 0.002),
            ];
            (a, d)
        }
        /// R(q) = C_BLᵀ = Rz(φ)ᵀRy(ψ)ᵀRx(γ)ᵀ = A_z(φ)A_y(ψ)A_x(γ), A the active rotations.
        fn q(&self, t: f64) -> UnitQuaternion<f64> {
            let ([p, y, r], _) = self.angles(t);
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p)
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), y)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r)
        }
        /// Ṙ = R[ω×] with R = A_z A_y A_x: ω_b = A_xᵀA_yᵀ φ̇ z + A_xᵀ ψ̇ y + γ̇ x.
        fn omega_b(&self, t: f64) -> Vector3<f64> {
            let ([_, y, r], [dp, dy, dr]) = self.angles(t);
            let ax = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
            let ay = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), y);
            ax.inverse() * (ay.inverse() * Vector3::z() * dp + Vector3::y() * dy)
                + Vector3::x() * dr
        }
        fn r(&self, t: f64) -> Vector3<f64> {
            Self::r0()
                + Self::v0() * t
                + Vector3::new(
                    0.05 * t.powi(3),
                    7.5 * t * t + t.powi(3) / 120.0,
                    300.0 * (1.0 - (0.04 * t).cos()),
                )
        }
        fn v(&self, t: f64) -> Vector3<f64> {
            Self::v0()
                + Vector3::new(
                    0.15 * t * t,
                    15.0 * t + t * t / 40.0,
                    12.0 * (0.04 * t).sin(),
                )
        }
        fn a(&self, t: f64) -> Vector3<f64> {
            Vector3::new(0.3 * t, 15.0 + t / 20.0, 0.48 * (0.04 * t).cos())
        }
        /// Specific force in body axes: Rᵀ(a − g(r)).
        fn f_b(&self, t: f64) -> Vector3<f64> {
            self.q(t).inverse() * (self.a(t) - (self.gravity)(&self.r(t)))
        }
        fn increments(&self, t0: f64, t1: f64) -> ImuIncrements {
            ImuIncrements {
                dv_m_s: integrate(&|t| self.f_b(t), t0, t1),
                dtheta_rad: integrate(&|t| self.omega_b(t), t0, t1),
                dt_s: t1 - t0,
            }
        }
        /// Max over the cycles of the (position, velocity, attitude) errors, and the
        /// position error vector at the end.
        fn fly(&self, t_end: f64, dt: f64, corrections: bool) -> ([f64; 3], Vector3<f64>) {
            let mut nav = Strapdown::new(0.0, self.r(0.0), self.v(0.0), self.q(0.0));
            nav.corrections = corrections;
            let n = (t_end / dt).round() as usize;
            let mut err = [0.0f64; 3];
            for k in 0..n {
                let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
                nav.update(&self.increments(t0, t1), &self.gravity);
                err[0] = err[0].max((nav.r_m - self.r(t1)).norm());
                err[1] = err[1].max((nav.v_m_s - self.v(t1)).norm());
                err[2] = err[2].max(angle_between(&nav.q, &self.q(t1)));
            }
            (err, nav.r_m - self.r(n as f64 * dt))
        }
    }

    #[test]
    fn the_test_flight_kinematics_are_consistent() {
        // The truth generator's own conventions, checked against the crate's attitude module
        // (an independent implementation): R(q) = C_BLᵀ, and ω_b equals the rate between
        // neighbouring attitudes (central difference, error O(h²) ≈ 1e-10 here).
        let f = Flight {
            spin: 1.0,
            gravity: uniform_g,
        };
        for t in [0.0, 13.0, 57.5, 99.0] {
            let ([p, y, r], _) = f.angles(t);
            let q = quaternion_l_to_b(&c_bl(p, y, r));
            assert!(angle_between(&q, &f.q(t)) < 1e-14);
            let h = 1e-4;
            let c = |t: f64| {
                let ([p, y, r], _) = f.angles(t);
                c_bl(p, y, r)
            };
            let w_fd = rates_between(&c(t - h), &c(t + h), 2.0 * h);
            assert!(
                (w_fd - f.omega_b(t)).norm() < 1e-9,
                "{}",
                w_fd - f.omega_b(t)
            );
            // a = dv/dt = d²r/dt²
            let a_fd = (f.v(t + h) - f.v(t - h)) / (2.0 * h);
            let v_fd = (f.r(t + h) - f.r(t - h)) / (2.0 * h);
            assert!((a_fd - f.a(t)).norm() < 1e-7 && (v_fd - f.v(t)).norm() < 1e-6);
        }
    }

    #[test]
    fn at_rest_the_accelerometers_read_minus_g_and_nothing_moves() {
        // A body at rest in L under gravity feels the specific force −g (the pad holds it up);
        // the navigated state must stay put. The only error is rounding: R(q)·(R(q)ᵀ(−g h))
        // + g h leaves a few ε·|g|·h ≈ 1e-17·(a few) m/s per cycle, the same every cycle, so
        // after N = 5000 cycles |v| ≲ N·1e-15 = 5e-12 m/s and |r| ≲ N²h·1e-15/2 = 2.5e-10 m;
        // the bounds below leave a factor 20. A sign error would give 2g·t.
        for gravity in [uniform_g as fn(&Vector3<f64>) -> Vector3<f64>, point_mass_g] {
            let q = quaternion_l_to_b(&c_bl(FRAC_PI_2, 0.01, -0.3));
            let r0 = Vector3::zeros();
            let mut nav = Strapdown::aligned(0.0, r0, Vector3::zeros(), q, &Vector3::zeros());
            let h = 0.02;
            let inc = ImuIncrements {
                dv_m_s: q.inverse() * (-gravity(&r0) * h),
                dtheta_rad: Vector3::zeros(),
                dt_s: h,
            };
            for _ in 0..5000 {
                nav.update(&inc, &gravity);
            }
            eprintln!(
                "at rest 100 s: |r| = {:.2e} m, |v| = {:.2e} m/s",
                nav.r_m.norm(),
                nav.v_m_s.norm()
            );
            assert!(nav.v_m_s.norm() < 1e-10, "{}", nav.v_m_s);
            assert!(nav.r_m.norm() < 5e-9, "{}", nav.r_m);
            assert!(angle_between(&nav.q, &q) < 1e-15);
            assert!((nav.t_s - 100.0).abs() < 1e-9);
        }
    }

    /// Constant body rate w about the fixed unit axis n, constant specific force f (body),
    /// uniform gravity: the closed-form truth (with exp([n×]wu) = I + sin(wu)[n×] + (1 −
    /// cos(wu))[n×]², integrated once and twice in u).
    fn fixed_axis_errors(dt: f64, t_end: f64, corrections: bool) -> [f64; 3] {
        let n = Vector3::new(1.0, 2.0, -1.0).normalize();
        let w = 1.0;
        let f = Vector3::new(30.0, -2.0, 1.5);
        let g = uniform_g(&Vector3::zeros());
        let q0 = quaternion_l_to_b(&c_bl(1.2, 0.1, 0.3));
        let (r0, v0) = (
            Vector3::new(10.0, 20.0, -5.0),
            Vector3::new(300.0, 50.0, 200.0),
        );
        let nx = n.cross_matrix();
        let nx2 = nx * nx;
        let truth = |t: f64| {
            let (s, c) = (w * t).sin_cos();
            let q = q0 * UnitQuaternion::from_scaled_axis(n * (w * t));
            let i1 = Matrix3::identity() * t + nx * ((1.0 - c) / w) + nx2 * (t - s / w);
            let i2 = Matrix3::identity() * (0.5 * t * t)
                + nx * (t / w - s / (w * w))
                + nx2 * (0.5 * t * t + (c - 1.0) / (w * w));
            let v = v0 + g * t + q0 * (i1 * f);
            let r = r0 + v0 * t + g * (0.5 * t * t) + q0 * (i2 * f);
            (r, v, q)
        };
        let mut nav = Strapdown::new(0.0, r0, v0, q0);
        nav.corrections = corrections;
        let inc = ImuIncrements {
            dv_m_s: f * dt,
            dtheta_rad: n * (w * dt),
            dt_s: dt,
        };
        let steps = (t_end / dt).round() as usize;
        let mut err = [0.0f64; 3];
        for k in 1..=steps {
            nav.update(&inc, &uniform_g);
            let (r, v, q) = truth(k as f64 * dt);
            err[0] = err[0].max((nav.r_m - r).norm());
            err[1] = err[1].max((nav.v_m_s - v).norm());
            err[2] = err[2].max(angle_between(&nav.q, &q));
        }
        err
    }

    fn sci(e: &[f64]) -> String {
        e.iter()
            .map(|x| format!("{x:.3e}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn order(e: &[f64]) -> Vec<f64> {
        e.windows(2).map(|p| (p[0] / p[1]).log2()).collect()
    }

    #[test]
    fn constant_rate_about_a_fixed_axis_converges_at_the_promised_order() {
        // Errors behave as C·h^p(1 + O(ωh)); with ω·h ≤ 0.1 the observed order log2(e(h)/e(h/2))
        // sits within ±0.25 of p (measured deviations are printed).
        let dts = [0.1, 0.05, 0.025, 0.0125];
        for corrections in [false, true] {
            let e: Vec<[f64; 3]> = dts
                .iter()
                .map(|&dt| fixed_axis_errors(dt, 10.0, corrections))
                .collect();
            let er: Vec<f64> = e.iter().map(|x| x[0]).collect();
            let ev: Vec<f64> = e.iter().map(|x| x[1]).collect();
            let eq: Vec<f64> = e.iter().map(|x| x[2]).collect();
            eprintln!(
                "fixed axis, corrections {corrections}: r {} {:.3?}",
                sci(&er),
                order(&er)
            );
            eprintln!("  v {} {:.3?}; attitude {}", sci(&ev), order(&ev), sci(&eq));
            // Rotation about a body-fixed axis is integrated exactly: only rounding
            // (≈ 1e-16 per cycle, 800 cycles).
            assert!(eq.iter().all(|&x| x < 1e-12), "{eq:?}");
            // Position: trapezoid rule, second order.
            assert!(order(&er).iter().all(|p| (p - 2.0).abs() < 0.25), "{er:?}");
            if corrections {
                // exp(−Δθ/2)·J(Δθ) = I + [Δθ×]²/24 + [Δθ×]⁴/1920 + …: the first neglected
                // term is fifth order locally, so fourth order globally. The last halving
                // is left out: at e ≈ 1e-9 m/s it nears the rounding floor of |v|·ε·√N.
                assert!(
                    order(&ev[..3]).iter().all(|p| (p - 4.0).abs() < 0.25),
                    "{ev:?}"
                );
            } else {
                // Mid-cycle rotation alone: local [ω×]²f·h³/24, second order globally.
                assert!(order(&ev).iter().all(|p| (p - 2.0).abs() < 0.25), "{ev:?}");
            }
        }
    }

    #[test]
    fn general_motion_converges_at_the_promised_order() {
        // Rotation about a wandering axis (coning and sculling present), time-varying
        // specific force, uniform gravity; truth from the closed-form trajectory and
        // increments by Gauss–Legendre quadrature of the analytic ω_b and f_b.
        let flight = Flight {
            spin: 30.0,
            gravity: uniform_g,
        };
        let dts = [0.04, 0.02, 0.01, 0.005];
        for corrections in [false, true] {
            let runs: Vec<_> = dts
                .iter()
                .map(|&dt| flight.fly(10.0, dt, corrections))
                .collect();
            let e: Vec<[f64; 3]> = runs.iter().map(|x| x.0).collect();
            // Euler–Maclaurin: the trapezoidal sum of exact nodal velocities exceeds ∫v dt by
            // (h²/12)(a(T) − a(0)) + O(h⁴).
            let em: Vec<f64> = runs
                .iter()
                .zip(dts)
                .map(|(x, h)| (x.1 - (flight.a(10.0) - flight.a(0.0)) * (h * h / 12.0)).norm())
                .collect();
            eprintln!(
                "  final δr − Euler–Maclaurin {} {:.3?}",
                sci(&em),
                order(&em)
            );
            let er: Vec<f64> = e.iter().map(|x| x[0]).collect();
            let ev: Vec<f64> = e.iter().map(|x| x[1]).collect();
            let eq: Vec<f64> = e.iter().map(|x| x[2]).collect();
            eprintln!(
                "general, corrections {corrections}: r {} {:.3?}",
                sci(&er),
                order(&er)
            );
            eprintln!("  v {} {:.3?}", sci(&ev), order(&ev));
            eprintln!("  attitude {} {:.3?}", sci(&eq), order(&eq));
            let near = |e: &[f64], p: f64, tol: f64| order(e).iter().all(|o| (o - p).abs() < tol);
            if corrections {
                // Attitude (coning) and velocity (sculling, rotation) are third order.
                assert!(near(&ev, 3.0, 0.25), "{ev:?}");
                assert!(near(&eq, 3.0, 0.25), "{eq:?}");
                // Position: its h² error is the trapezoid's, predicted by Euler–Maclaurin; the
                // rest (the integrated third-order velocity error and O(h⁴) terms) is third
                // order: checked on the last two halvings, where the O(h⁴) part has faded.
                let em_term = (flight.a(10.0) - flight.a(0.0)).norm() * dts[3] * dts[3] / 12.0;
                assert!(em[3] < 0.15 * em_term, "{} vs {em_term}", em[3]);
                assert!(near(&em[1..], 3.0, 0.35), "{em:?}");
            } else {
                // Everything second order.
                assert!(near(&er, 2.0, 0.25), "{er:?}");
                assert!(near(&ev, 2.0, 0.25), "{ev:?}");
                assert!(near(&eq, 2.0, 0.25), "{eq:?}");
            }
        }
    }

    #[test]
    fn a_hundred_second_flight_at_20_ms_stays_within_a_metre() {
        // Pitch-over from 90° at ≈ 0.5°/s with yaw and roll wobbles, acceleration growing
        // from 15 to 34 m/s², point-mass gravity; exact increments.
        let flight = Flight {
            spin: 1.0,
            gravity: point_mass_g,
        };
        for corrections in [true, false] {
            let ([er, ev, eq], dr_end) = flight.fly(100.0, 0.02, corrections);
            eprintln!(
                "100 s at 20 ms, corrections {corrections}: |δr| {er:.3e} m, |δv| {ev:.3e} m/s, \
                 attitude {eq:.3e} rad"
            );
            assert!(er < 1.0, "{er}");
            if corrections {
                // The millimetre left is the trapezoid's Euler–Maclaurin term (h²/12)(a(T) − a(0)).
                let em = (flight.a(100.0) - flight.a(0.0)) * (0.02 * 0.02 / 12.0);
                eprintln!(
                    "  |final δr| {:.4e} m, |Euler–Maclaurin term| {:.4e} m, |difference| {:.2e} m",
                    dr_end.norm(),
                    em.norm(),
                    (dr_end - em).norm()
                );
                assert!((dr_end - em).norm() < 0.05 * em.norm(), "{dr_end} vs {em}");
            }
        }
    }

    #[test]
    fn euler_angles_follow_a_pitch_rate() {
        // Turning the pitch angle φ at constant yaw ψ and roll γ is a rotation about L's z
        // axis, whose body components Rx(γ)Ry(ψ)ẑ are constant: a body-fixed axis, which the
        // algorithm integrates exactly.
        let (p0, y0, r0, rate) = (FRAC_PI_2, 0.05, -0.2, -0.01);
        let c0 = c_bl(p0, y0, r0);
        let q0 = quaternion_l_to_b(&c0);
        let mut nav = Strapdown::aligned(
            0.0,
            Vector3::zeros(),
            Vector3::zeros(),
            q0,
            &Vector3::zeros(),
        );
        let [p, y, r] = nav.euler_launch();
        assert!((p - p0).abs() < 1e-14 && (y - y0).abs() < 1e-14 && (r - r0).abs() < 1e-14);
        let axis_b = c0 * Vector3::z();
        let h = 0.02;
        let inc = ImuIncrements {
            dv_m_s: Vector3::zeros(),
            dtheta_rad: axis_b * (rate * h),
            dt_s: h,
        };
        for _ in 0..3000 {
            nav.update(&inc, &|_| Vector3::zeros());
        }
        let [p, y, r] = nav.euler_launch();
        let p_expect = p0 + rate * 60.0;
        assert!((p - p_expect).abs() < 1e-12, "{}", p - p_expect);
        assert!((y - y0).abs() < 1e-12 && (r - r0).abs() < 1e-12, "{y} {r}");
    }

    #[test]
    fn alignment_error_gives_velocity_error_a_delta_t() {
        // Vertical ascent: nose up (body x = L y), specific force a along the nose, uniform
        // gravity, no rotation. A tilt δ about a horizontal body axis u makes the computer put
        // the specific force along exp(δu)·x: velocity error R(δu × x)·a·t (small angle),
        // position error ½·a·δ·t² the same way. On the pad body y = −x_L and body z = z_L, so
        // δ about z_b gives −aδt along x_L and δ about y_b gives −aδt along z_L.
        // Exactly, the error is a·t·(sin δ along that direction, (cos δ − 1) along the nose):
        // the small-angle answer is off by a·t·δ³/6 sideways and a·t·δ²/2 along the nose.
        let (a, delta, t_end, h) = (25.0, 1e-3, 100.0, 0.02);
        let q = quaternion_l_to_b(&c_bl(FRAC_PI_2, 0.0, 0.0));
        for (axis, dir) in [(Vector3::z(), -Vector3::x()), (Vector3::y(), -Vector3::z())] {
            let mut nav =
                Strapdown::aligned(0.0, Vector3::zeros(), Vector3::zeros(), q, &(axis * delta));
            let inc = ImuIncrements {
                dv_m_s: Vector3::new(a * h, 0.0, 0.0),
                dtheta_rad: Vector3::zeros(),
                dt_s: h,
            };
            let steps = (t_end / h).round() as usize;
            for _ in 0..steps {
                nav.update(&inc, &uniform_g);
            }
            let v_true = Vector3::y() * ((a - G0) * t_end);
            let r_true = Vector3::y() * (0.5 * (a - G0) * t_end * t_end);
            let dv = nav.v_m_s - v_true;
            let dr = nav.r_m - r_true;
            let dv_expect = dir * (a * delta * t_end);
            let dr_expect = dir * (0.5 * a * delta * t_end * t_end);
            let tol_v = a * t_end * delta * delta * (0.5 + delta / 6.0) * 1.01 + 1e-9;
            eprintln!(
                "alignment {axis:?}: δv = {:.6e} m/s (aδt = {:.6e}), small-angle residual {:.3e}",
                dv.dot(&dir),
                a * delta * t_end,
                (dv - dv_expect).norm()
            );
            assert!((dv - dv_expect).norm() < tol_v, "{dv}");
            assert!((dr - dr_expect).norm() < 0.5 * t_end * tol_v, "{dr}");
        }
    }

    /// Per-axis mean square of the navigated velocity and position errors at `checkpoints`
    /// (s), over `seeds` runs of a body at rest with accelerometer white noise only.
    fn noise_runs(noise: Noise, sigma: f64, seeds: u64, checkpoints: &[f64]) -> Vec<(f64, f64)> {
        let (h_phys, cycle) = (0.005, 4); // 200 Hz physics, 50 Hz computer
        let dt = h_phys * cycle as f64;
        let q = quaternion_l_to_b(&c_bl(1.3, 0.2, 0.7));
        let f_b = q.inverse() * -uniform_g(&Vector3::zeros());
        let errors = ImuErrors {
            noise,
            accel_noise_m_s_sqrt_s: sigma,
            ..Default::default()
        };
        let mut sums = vec![(0.0, 0.0); checkpoints.len()];
        for seed in 0..seeds {
            let mut imu = Imu::new("imu", errors.clone(), seed);
            let mut nav = Strapdown::aligned(
                0.0,
                Vector3::zeros(),
                Vector3::zeros(),
                q,
                &Vector3::zeros(),
            );
            let mut k = 0;
            for (i, &tc) in checkpoints.iter().enumerate() {
                let target = (tc / dt).round() as usize;
                while k < target {
                    for _ in 0..cycle {
                        imu.sample(h_phys, &f_b, &Vector3::zeros());
                    }
                    nav.update(&imu.read(), &uniform_g);
                    k += 1;
                }
                sums[i].0 += nav.v_m_s.norm_squared();
                sums[i].1 += nav.r_m.norm_squared();
            }
        }
        let n = 3.0 * seeds as f64;
        sums.iter().map(|(v, r)| (v / n, r / n)).collect()
    }

    #[test]
    fn accelerometer_white_noise_drives_velocity_error_of_variance_sigma_squared_t() {
        // At rest with no rotation, the navigated velocity error is R·Σ(noise): each L axis
        // has variance σ²t (R is orthogonal and the noise isotropic), and the position error,
        // the trapezoidal sum of it, has variance σ²h³Σ_{j<N}(j + ½)² = σ²(t³/3 − t·h²/12).
        // Both are Gaussian (sums of thousands of steps). Over n = 3·seeds samples the
        // mean-square estimator has relative standard error √(2/n) = 0.041 for 400 seeds;
        // allowed 5× that (0.20). Checking t = 5 s and 20 s tests the growth ∝ t (and t³).
        let sigma = 0.01;
        let seeds = 400;
        let checkpoints = [5.0, 20.0];
        let tol = 5.0 * (2.0 / (3.0 * seeds as f64)).sqrt();
        let dt = 0.02;
        for noise in [Noise::Gaussian, Noise::Uniform] {
            let stats = noise_runs(noise, sigma, seeds, &checkpoints);
            for (&t, &(msv, msr)) in checkpoints.iter().zip(stats.iter()) {
                let rv = msv / (sigma * sigma * t);
                let rr = msr / (sigma * sigma * (t.powi(3) / 3.0 - t * dt * dt / 12.0));
                eprintln!("{noise:?} t = {t}: var(δv)/σ²t = {rv:.3}, var(δr)/(σ²t³/3) = {rr:.3}");
                assert!((rv - 1.0).abs() < tol, "{noise:?} {t}: {rv}");
                assert!((rr - 1.0).abs() < tol, "{noise:?} {t}: {rr}");
            }
        }
    }
}

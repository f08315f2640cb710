//! Inertial measurement unit: a triad of accelerometers and a triad of rate-integrating gyros
//! that output velocity and angle increments (Δv, Δθ) in body axes.
//!
//! The simulation calls [`Imu::sample`] once per physics step with the true specific force at
//! the sensor's mounting point and the true inertial angular rate; the flight computer calls
//! [`Imu::read`] once per computer cycle and gets the increments accumulated since the last
//! read. The error model, per triad (accelerometers shown; gyros are the same with the rate):
//!
//! ```text
//! Δv_step = S · (I + [m×]) · f · h  +  b · h  +  σ · √h · n        (n: unit-variance noise)
//! b       ← b + σ_b · √h · n'                                       (bias random walk)
//! S       = diag(1 + ppm · 1e-6)
//! ```
//!
//! and [`Imu::read`] quantises the accumulated sum to the least significant bit, carrying the
//! remainder to the next read, so that the quantisation error never exceeds half an LSB in
//! the running total.
//!
//! Every random number comes from one `ChaCha8Rng` per sensor, seeded from the run seed and
//! the sensor's name ([`stream_rng`]): the same seed gives the same numbers, and two IMUs
//! flying in one run draw independent streams.

use crate::na::{Matrix3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Shape of the white noise (and of the bias-walk steps). Both have zero mean and unit
/// variance before scaling, so an error budget given as σ means the same for either.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Noise {
    /// Uniform on [−√3, √3] (standard deviation 1): the source paper's choice. The white
    /// noise of one step of length h is then bounded by √3 · σ · √h.
    #[default]
    Uniform,
    /// Standard normal.
    Gaussian,
}

/// The error budget of one IMU. [`Default`] is a perfect IMU (all errors zero).
///
/// Misalignment `m` is a small rotation vector: the triad measures (I + [m×]) x of a body-axes
/// vector x, i.e. `m` is the rotation vector of the body-to-sensor component transformation
/// C_sb ≈ I + [m×] (equivalently, the sensor axes are the body axes turned by −m).
/// The scale factor of each sensor axis then acts on what that axis senses.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuErrors {
    /// Distribution of the white noise and of the bias-walk steps.
    pub noise: Noise,
    /// Accelerometer bias at switch-on, m/s², sensor axes.
    pub accel_bias_m_s2: Vector3<f64>,
    /// Accelerometer scale-factor error per axis, parts per million.
    pub accel_scale_ppm: Vector3<f64>,
    /// Accelerometer-triad misalignment, rad (small rotation vector, see the type's doc).
    pub accel_misalignment_rad: Vector3<f64>,
    /// Velocity random walk, m/s/√s: the standard deviation of the Δv error accumulated over
    /// 1 s by the white noise (over T seconds it is this times √T).
    pub accel_noise_m_s_sqrt_s: f64,
    /// Accelerometer bias random walk, m/s²/√s: the bias's standard deviation grows as this
    /// times √t.
    pub accel_bias_walk_m_s2_sqrt_s: f64,
    /// Δv least significant bit, m/s; 0 means no quantisation.
    pub accel_quantum_m_s: f64,
    /// Gyro bias at switch-on, rad/s, sensor axes.
    pub gyro_bias_rad_s: Vector3<f64>,
    /// Gyro scale-factor error per axis, parts per million.
    pub gyro_scale_ppm: Vector3<f64>,
    /// Gyro-triad misalignment, rad (small rotation vector, see the type's doc).
    pub gyro_misalignment_rad: Vector3<f64>,
    /// Angle random walk, rad/√s: the standard deviation of the Δθ error accumulated over 1 s.
    pub gyro_noise_rad_sqrt_s: f64,
    /// Gyro bias random walk, rad/s/√s.
    pub gyro_bias_walk_rad_s_sqrt_s: f64,
    /// Δθ least significant bit, rad; 0 means no quantisation.
    pub gyro_quantum_rad: f64,
}

impl Default for ImuErrors {
    fn default() -> Self {
        Self {
            noise: Noise::Uniform,
            accel_bias_m_s2: Vector3::zeros(),
            accel_scale_ppm: Vector3::zeros(),
            accel_misalignment_rad: Vector3::zeros(),
            accel_noise_m_s_sqrt_s: 0.0,
            accel_bias_walk_m_s2_sqrt_s: 0.0,
            accel_quantum_m_s: 0.0,
            gyro_bias_rad_s: Vector3::zeros(),
            gyro_scale_ppm: Vector3::zeros(),
            gyro_misalignment_rad: Vector3::zeros(),
            gyro_noise_rad_sqrt_s: 0.0,
            gyro_bias_walk_rad_s_sqrt_s: 0.0,
            gyro_quantum_rad: 0.0,
        }
    }
}

impl ImuErrors {
    /// True when every error is exactly zero: the IMU then outputs the exact increments and
    /// draws no random numbers.
    pub fn is_perfect(&self) -> bool {
        let zero = Vector3::zeros();
        self.accel_bias_m_s2 == zero
            && self.accel_scale_ppm == zero
            && self.accel_misalignment_rad == zero
            && self.accel_noise_m_s_sqrt_s == 0.0
            && self.accel_bias_walk_m_s2_sqrt_s == 0.0
            && self.accel_quantum_m_s == 0.0
            && self.gyro_bias_rad_s == zero
            && self.gyro_scale_ppm == zero
            && self.gyro_misalignment_rad == zero
            && self.gyro_noise_rad_sqrt_s == 0.0
            && self.gyro_bias_walk_rad_s_sqrt_s == 0.0
            && self.gyro_quantum_rad == 0.0
    }
}

/// Increments accumulated by an IMU between two reads, in sensor (≈ body) axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuIncrements {
    /// Velocity increment, m/s: the integral of the specific force over the interval.
    pub dv_m_s: Vector3<f64>,
    /// Angle increment, rad: the integral of the inertial angular rate over the interval.
    pub dtheta_rad: Vector3<f64>,
    /// Length of the interval, s (the sum of the physics steps sampled).
    pub dt_s: f64,
}

/// An inertial measurement unit with its error model and its own random stream.
#[derive(Debug, Clone)]
pub struct Imu {
    name: String,
    errors: ImuErrors,
    perfect: bool,
    rng: ChaCha8Rng,
    /// S (I + [m×]) for each triad.
    accel_map: Matrix3<f64>,
    gyro_map: Matrix3<f64>,
    accel_bias: Vector3<f64>,
    gyro_bias: Vector3<f64>,
    /// Accumulated since the last read, including the quantisation remainder carried over.
    dv: Vector3<f64>,
    dtheta: Vector3<f64>,
    dt: f64,
}

impl Imu {
    /// An IMU called `name` with the error budget `errors`; its random stream is
    /// [`stream_rng`]`(run_seed, name)`.
    pub fn new(name: &str, errors: ImuErrors, run_seed: u64) -> Imu {
        let map = |ppm: &Vector3<f64>, m: &Vector3<f64>| {
            let s = Matrix3::from_diagonal(&ppm.map(|p| 1.0 + p * 1e-6));
            s * (Matrix3::identity() + m.cross_matrix())
        };
        Imu {
            name: name.to_string(),
            perfect: errors.is_perfect(),
            rng: stream_rng(run_seed, name),
            accel_map: map(&errors.accel_scale_ppm, &errors.accel_misalignment_rad),
            gyro_map: map(&errors.gyro_scale_ppm, &errors.gyro_misalignment_rad),
            accel_bias: errors.accel_bias_m_s2,
            gyro_bias: errors.gyro_bias_rad_s,
            errors,
            dv: Vector3::zeros(),
            dtheta: Vector3::zeros(),
            dt: 0.0,
        }
    }

    /// The sensor's name (it also names its random stream).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The error budget the IMU was built with.
    pub fn errors(&self) -> &ImuErrors {
        &self.errors
    }

    /// The accelerometer bias now, m/s² (it random-walks from `accel_bias_m_s2`).
    pub fn accel_bias(&self) -> Vector3<f64> {
        self.accel_bias
    }

    /// The gyro bias now, rad/s (it random-walks from `gyro_bias_rad_s`).
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.gyro_bias
    }

    /// Time accumulated since the last read, s.
    pub fn pending_s(&self) -> f64 {
        self.dt
    }

    /// Samples one physics step of length `h` (s) over which the true specific force
    /// `specific_force_b` (m/s², body axes, at the mounting point; see
    /// [`specific_force_at`]) and inertial angular rate `rate_b` (rad/s, body axes) are held.
    ///
    /// Adds, per triad, S(I + [m×])·x·h + b·h + σ√h·n to the pending increment, then walks
    /// the bias by σ_b√h·n'. The draws per step, in order: 3 accelerometer noise, 3
    /// accelerometer bias walk, 3 gyro noise, 3 gyro bias walk, whatever the σ values are
    /// (so switching one error off does not change the others' realisation); a perfect IMU
    /// draws nothing. A step with `h` not > 0 (or NaN) is ignored.
    pub fn sample(&mut self, h: f64, specific_force_b: &Vector3<f64>, rate_b: &Vector3<f64>) {
        if !(h > 0.0) {
            return;
        }
        self.dt += h;
        if self.perfect {
            self.dv += specific_force_b * h;
            self.dtheta += rate_b * h;
            return;
        }
        let sqrt_h = h.sqrt();
        let e = &self.errors;
        let (sa, sab) = (e.accel_noise_m_s_sqrt_s, e.accel_bias_walk_m_s2_sqrt_s);
        let (sg, sgb) = (e.gyro_noise_rad_sqrt_s, e.gyro_bias_walk_rad_s_sqrt_s);
        let noise = e.noise;
        let n_a = draw3(&mut self.rng, noise);
        let n_ab = draw3(&mut self.rng, noise);
        let n_g = draw3(&mut self.rng, noise);
        let n_gb = draw3(&mut self.rng, noise);

        self.dv +=
            self.accel_map * specific_force_b * h + self.accel_bias * h + n_a * (sa * sqrt_h);
        self.accel_bias += n_ab * (sab * sqrt_h);
        self.dtheta += self.gyro_map * rate_b * h + self.gyro_bias * h + n_g * (sg * sqrt_h);
        self.gyro_bias += n_gb * (sgb * sqrt_h);
    }

    /// The increments accumulated since the last read, each component rounded to the nearest
    /// multiple of its LSB; the remainder stays pending for the next read (so the sum of all
    /// reads differs from the sum of all samples by at most half an LSB per axis). Resets
    /// the pending interval.
    pub fn read(&mut self) -> ImuIncrements {
        let dv = quantise(&self.dv, self.errors.accel_quantum_m_s);
        let dtheta = quantise(&self.dtheta, self.errors.gyro_quantum_rad);
        self.dv -= dv;
        self.dtheta -= dtheta;
        let dt_s = self.dt;
        self.dt = 0.0;
        ImuIncrements {
            dv_m_s: dv,
            dtheta_rad: dtheta,
            dt_s,
        }
    }
}

/// Specific force (m/s², body axes) at a point offset `lever_b` (m, body axes) from the centre
/// of mass of a rigid body whose centre of mass feels `f_cg_b`, rotating at `rate_b` (rad/s)
/// with angular acceleration `rate_dot_b` (rad/s²), both inertial and in body axes:
/// f + ω̇ × ρ + ω × (ω × ρ).
pub fn specific_force_at(
    f_cg_b: &Vector3<f64>,
    rate_b: &Vector3<f64>,
    rate_dot_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
) -> Vector3<f64> {
    f_cg_b + rate_dot_b.cross(lever_b) + rate_b.cross(&rate_b.cross(lever_b))
}

/// The random stream of the sensor (or any other consumer) called `name` in a run seeded
/// with `run_seed`.
///
/// Derivation: `h = FNV-1a-64(name as UTF-8 bytes)`; `s = splitmix64_mix(run_seed) XOR h`;
/// the four next outputs of a SplitMix64 generator started at state `s` are the four 64-bit
/// words (little-endian) of the 32-byte ChaCha8 key, stream 0. (`splitmix64_mix` is the
/// SplitMix64 output function applied to `x + 0x9E3779B97F4A7C15`, i.e. the first output of a
/// generator started at `x`.) Same seed and name, same stream; a different name or seed
/// gives an unrelated key.
pub fn stream_rng(run_seed: u64, name: &str) -> ChaCha8Rng {
    let mut first = run_seed;
    let mut state = splitmix64(&mut first) ^ fnv1a64(name.as_bytes());
    let mut key = [0u8; 32];
    for chunk in key.chunks_exact_mut(8) {
        chunk.copy_from_slice(&splitmix64(&mut state).to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// 64-bit FNV-1a hash.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// One step of Vigna's SplitMix64: advances `state` and returns the next output.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Three independent zero-mean, unit-variance draws.
fn draw3(rng: &mut ChaCha8Rng, noise: Noise) -> Vector3<f64> {
    let mut one = || match noise {
        // random::<f64>() is uniform on [0, 1): map to [−√3, √3).
        Noise::Uniform => (2.0 * rng.random::<f64>() - 1.0) * 3f64.sqrt(),
        Noise::Gaussian => rng.sample::<f64, _>(StandardNormal),
    };
    let x = one();
    let y = one();
    let z = one();
    Vector3::new(x, y, z)
}

/// Rounds each component to the nearest multiple of `lsb` (no rounding unless `lsb` > 0).
fn quantise(x: &Vector3<f64>, lsb: f64) -> Vector3<f64> {
    let lsb = lsb.abs();
    if lsb > 0.0 {
        x.map(|c| (c / lsb).round() * lsb)
    } else {
        *x
    }
}

/// The true motion of the vehicle proper at one instant, as its sensors would sample it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// Time, s.
    pub t_s: f64,
    /// Position in L of the granularity's reference point, m.
    pub r: Vector3<f64>,
    /// Inertial velocity in L of the reference point, m/s.
    pub v: Vector3<f64>,
    /// Attitude: maps body-axis components to launch-frame components (v_L = q v_b q*).
    pub q: UnitQuaternion<f64>,
    /// Inertial angular velocity, body axes, rad/s.
    pub rate_b: Vector3<f64>,
    /// Angular acceleration, body axes, rad/s².
    pub rate_dot_b: Vector3<f64>,
    /// Specific force at the centre of mass, body axes, m/s².
    pub specific_force_b: Vector3<f64>,
    /// Centre of mass in the stack frame, m.
    pub cg_m: Vector3<f64>,
    /// How fast the centre of mass moves through the structure as the tanks drain, stack
    /// frame (body axes), m/s.
    pub cg_rate_m_s: Vector3<f64>,
    /// Where the point `r`, `v` describe sits in the stack frame, m.
    pub reference_m: Vector3<f64>,
    /// The rotation of the body over the step that just ended (body axes, rad), where the
    /// granularity knows it exactly (multibody: the body's rate varies inside the step with
    /// its joints, so sampling it at the step's ends would not integrate to the rotation).
    pub step_rotation_b: Option<Vector3<f64>>,
    /// The mean specific force at the centre of mass over the step that just ended (body axes,
    /// m/s²), where the granularity knows it exactly (multibody: the force it applied over the
    /// step on the mass of mid-step; sampling its instants would lag the step by half a step).
    pub step_specific_force_b: Option<Vector3<f64>>,
}

impl Sensed {
    /// Specific force at the structure point `at_m` (stack frame), body axes: the rigid-body
    /// terms about the current centre of mass, and ω × ḋ of the centre of mass drifting away
    /// from the point (d = point − cg) as the tanks drain.
    pub fn specific_force_at(&self, at_m: &Vector3<f64>) -> Vector3<f64> {
        specific_force_at(
            &self.specific_force_b,
            &self.rate_b,
            &self.rate_dot_b,
            &(at_m - self.cg_m),
        ) - self.rate_b.cross(&self.cg_rate_m_s)
    }

    /// The rotational part of the specific force at the structure point `at_m`: what
    /// [`Sensed::specific_force_at`] adds to the centre of mass's.
    pub fn rotational_specific_force_at(&self, at_m: &Vector3<f64>) -> Vector3<f64> {
        self.specific_force_at(at_m) - self.specific_force_b
    }

    /// Position and inertial velocity in L of the structure point `at_m` (stack frame).
    pub fn point(&self, at_m: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let d = at_m - self.reference_m;
        (self.r + self.q * d, self.v + self.q * self.rate_b.cross(&d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vec_close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
        (a - b).amax() <= tol
    }

    #[test]
    fn reference_values_of_fnv1a_and_splitmix64() {
        // Published test vectors: FNV-1a 64 (Fowler–Noll–Vo reference) and SplitMix64 seeded
        // with 1234567 (Rosetta Code "Pseudo-random numbers/Splitmix64").
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
        let mut s = 1234567u64;
        let out: Vec<u64> = (0..5).map(|_| splitmix64(&mut s)).collect();
        assert_eq!(
            out,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423,
                4593380528125082431,
                16408922859458223821
            ]
        );
    }

    #[test]
    fn a_perfect_imu_integrates_the_exact_increments() {
        assert!(ImuErrors::default().is_perfect());
        let mut imu = Imu::new("perfect", ImuErrors::default(), 7);
        // A piecewise-constant input: the exact integral is Σ h·x; steps of unequal length.
        let (mut dv, mut dth, mut t) = (Vector3::zeros(), Vector3::zeros(), 0.0);
        let mut max_err: f64 = 0.0;
        for k in 0..1000 {
            let h = 0.001 + 1e-4 * (k % 7) as f64;
            let tk = k as f64 * 0.01;
            let f = Vector3::new(20.0 + tk.sin(), -3.0 * tk.cos(), 0.5 * tk);
            let w = Vector3::new(0.1 * tk.cos(), 0.02, -0.3 * (2.0 * tk).sin());
            imu.sample(h, &f, &w);
            dv += f * h;
            dth += w * h;
            t += h;
            if k % 10 == 9 {
                let inc = imu.read();
                // Accumulating in the same order in both places: equal to within rounding of
                // the partial sums (10 terms of size ≤ 0.03).
                max_err = max_err
                    .max((inc.dv_m_s - dv).amax())
                    .max((inc.dtheta_rad - dth).amax());
                assert!((inc.dt_s - t).abs() < 1e-15);
                dv = Vector3::zeros();
                dth = Vector3::zeros();
                t = 0.0;
            }
        }
        assert!(max_err < 1e-15, "{max_err}");
    }

    #[test]
    fn scale_factor_misalignment_and_bias_give_the_analytic_error() {
        let h = 0.01;
        let n = 100; // T = 1 s
        let t = h * n as f64;
        let f = Vector3::new(10.0, 2.0, -3.0);
        let w = Vector3::new(0.5, -0.2, 0.1);

        // Each effect alone, with the answer worked by hand.
        // Scale factor: +1000 ppm on x, −500 ppm on y.
        let e = ImuErrors {
            accel_scale_ppm: Vector3::new(1000.0, -500.0, 0.0),
            gyro_scale_ppm: Vector3::new(0.0, 2000.0, 0.0),
            ..Default::default()
        };
        let mut imu = Imu::new("a", e, 1);
        (0..n).for_each(|_| imu.sample(h, &f, &w));
        let inc = imu.read();
        // Δv error = (10·1e-3, 2·(−5e-4), 0)·T; Δθ error = (0, −0.2·2e-3, 0)·T.
        assert!(vec_close(
            &(inc.dv_m_s - f * t),
            &Vector3::new(0.01, -0.001, 0.0),
            1e-13
        ));
        assert!(vec_close(
            &(inc.dtheta_rad - w * t),
            &Vector3::new(0.0, -4e-4, 0.0),
            1e-14
        ));

        // Misalignment 1 mrad about z: (I + [m×]) f = f + m × f; m × (10, 0, 0) = (0, 0.01, 0).
        let e = ImuErrors {
            accel_misalignment_rad: Vector3::new(0.0, 0.0, 1e-3),
            gyro_misalignment_rad: Vector3::new(2e-3, 0.0, 0.0),
            ..Default::default()
        };
        let mut imu = Imu::new("a", e, 1);
        let fx = Vector3::new(10.0, 0.0, 0.0);
        let wz = Vector3::new(0.0, 0.0, 0.5);
        (0..n).for_each(|_| imu.sample(h, &fx, &wz));
        let inc = imu.read();
        assert!(vec_close(
            &(inc.dv_m_s - fx * t),
            &Vector3::new(0.0, 0.01, 0.0),
            1e-13
        ));
        // (2e-3, 0, 0) × (0, 0, 0.5) = (0, −1e-3, 0).
        assert!(vec_close(
            &(inc.dtheta_rad - wz * t),
            &Vector3::new(0.0, -1e-3, 0.0),
            1e-14
        ));

        // Bias: the error is b·T.
        let e = ImuErrors {
            accel_bias_m_s2: Vector3::new(0.01, -0.02, 0.03),
            gyro_bias_rad_s: Vector3::new(1e-5, 0.0, -2e-5),
            ..Default::default()
        };
        let mut imu = Imu::new("a", e, 1);
        (0..n).for_each(|_| imu.sample(h, &f, &w));
        let inc = imu.read();
        assert!(vec_close(
            &(inc.dv_m_s - f * t),
            &Vector3::new(0.01, -0.02, 0.03),
            1e-13
        ));
        assert!(vec_close(
            &(inc.dtheta_rad - w * t),
            &Vector3::new(1e-5, 0.0, -2e-5),
            1e-14
        ));

        // All together, against the model written component by component:
        // Δv_i = (1 + ppm_i·1e-6)·(f + m × f)_i·T + b_i·T.
        let (ppm, m, b) = (
            Vector3::new(300.0, -700.0, 150.0),
            Vector3::new(1e-3, -2e-3, 3e-3),
            Vector3::new(0.01, -0.02, 0.03),
        );
        let e = ImuErrors {
            accel_scale_ppm: ppm,
            accel_misalignment_rad: m,
            accel_bias_m_s2: b,
            ..Default::default()
        };
        let mut imu = Imu::new("a", e, 1);
        (0..n).for_each(|_| imu.sample(h, &f, &w));
        let inc = imu.read();
        let mxf = Vector3::new(
            m.y * f.z - m.z * f.y,
            m.z * f.x - m.x * f.z,
            m.x * f.y - m.y * f.x,
        );
        let expect =
            Vector3::from_fn(|i, _| (1.0 + ppm[i] * 1e-6) * (f[i] + mxf[i]) * t + b[i] * t);
        assert!(
            vec_close(&inc.dv_m_s, &expect, 1e-13),
            "{}",
            inc.dv_m_s - expect
        );
        // The Δθ triad is perfect in this budget.
        assert!(vec_close(&inc.dtheta_rad, &(w * t), 1e-14));
    }

    #[test]
    fn quantisation_carries_its_remainder() {
        let (qa, qg) = (0.01, 1e-4);
        let e = ImuErrors {
            accel_quantum_m_s: qa,
            gyro_quantum_rad: qg,
            ..Default::default()
        };
        let mut imu = Imu::new("q", e, 3);
        let h = 0.001;
        let f = Vector3::new(1.2345, -0.777, 3.3);
        let w = Vector3::new(0.0123, -0.0456, 0.00789);
        let (mut sum_dv, mut sum_dth) = (Vector3::zeros(), Vector3::zeros());
        let reads = 10_000;
        for _ in 0..reads {
            for _ in 0..7 {
                imu.sample(h, &f, &w);
            }
            let inc = imu.read();
            // Every output is a whole number of LSBs.
            for c in inc.dv_m_s.iter() {
                assert!((c / qa - (c / qa).round()).abs() < 1e-6);
            }
            for c in inc.dtheta_rad.iter() {
                assert!((c / qg - (c / qg).round()).abs() < 1e-6);
            }
            sum_dv += inc.dv_m_s;
            sum_dth += inc.dtheta_rad;
        }
        let t = h * 7.0 * reads as f64;
        // Without the carry each read would round 7 ms·1.2345 = 8.64e-3 up to 1e-2, an error of
        // 13.6 m/s after 10 000 reads; with it the total is within half an LSB (plus rounding).
        let err_dv = (sum_dv - f * t).amax();
        let err_dth = (sum_dth - w * t).amax();
        assert!(err_dv <= 0.5 * qa + 1e-9, "{err_dv}");
        assert!(err_dth <= 0.5 * qg + 1e-11, "{err_dth}");
    }

    #[test]
    fn the_stream_depends_on_seed_and_name_only() {
        let e = ImuErrors {
            noise: Noise::Gaussian,
            accel_noise_m_s_sqrt_s: 0.01,
            gyro_noise_rad_sqrt_s: 1e-4,
            ..Default::default()
        };
        let run = |name: &str, seed: u64| {
            let mut imu = Imu::new(name, e.clone(), seed);
            (0..50)
                .map(|_| {
                    imu.sample(0.01, &Vector3::new(0.0, 9.8, 0.0), &Vector3::zeros());
                    imu.read()
                })
                .collect::<Vec<_>>()
        };
        let a = run("stage1_imu", 42);
        assert_eq!(a, run("stage1_imu", 42));
        let b = run("stage2_imu", 42);
        let c = run("stage1_imu", 43);
        // No increment of the other streams coincides with this one's.
        for (x, (y, z)) in a.iter().zip(b.iter().zip(c.iter())) {
            assert!(x.dv_m_s != y.dv_m_s && x.dv_m_s != z.dv_m_s);
            assert!(x.dtheta_rad != y.dtheta_rad && x.dtheta_rad != z.dtheta_rad);
        }
    }

    /// Sample variance of the Δv and Δθ errors accumulated over `k` steps of `h`, from
    /// `reads` reads (3 axes each), divided by σ²T; also the mean divided by σ√T.
    fn noise_statistics(noise: Noise, h: f64, k: usize, reads: usize) -> [(f64, f64); 2] {
        let (sa, sg) = (0.02, 3e-4);
        let e = ImuErrors {
            noise,
            accel_noise_m_s_sqrt_s: sa,
            gyro_noise_rad_sqrt_s: sg,
            ..Default::default()
        };
        let mut imu = Imu::new("noise", e, 2024);
        let f = Vector3::new(30.0, -1.0, 0.5);
        let w = Vector3::new(0.01, 0.2, -0.05);
        let t = h * k as f64;
        let (mut s1a, mut s2a, mut s1g, mut s2g) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..reads {
            let mut dv_true = Vector3::zeros();
            let mut dth_true = Vector3::zeros();
            for _ in 0..k {
                imu.sample(h, &f, &w);
                dv_true += f * h;
                dth_true += w * h;
            }
            let inc = imu.read();
            let ea = inc.dv_m_s - dv_true;
            let eg = inc.dtheta_rad - dth_true;
            s1a += ea.sum();
            s2a += ea.norm_squared();
            s1g += eg.sum();
            s2g += eg.norm_squared();
        }
        let n = 3.0 * reads as f64;
        [
            (s2a / n / (sa * sa * t), s1a / n / (sa * t.sqrt())),
            (s2g / n / (sg * sg * t), s1g / n / (sg * t.sqrt())),
        ]
    }

    #[test]
    fn white_noise_accumulates_to_variance_sigma_squared_t() {
        // Each read's error per axis is a sum of k iid zero-mean steps of variance σ²h, so its
        // variance is exactly σ²T for either distribution. With the mean known (zero), the
        // estimator s² = Σe²/n over n = 3·reads samples has E[s²] = σ²T and
        // Var[s²] = (μ₄ − σ⁴T²)/n = (2 + κ)σ⁴T²/n, κ the excess kurtosis of the sum
        // (0 for Gaussian, −1.2/k for a sum of k uniforms). So the relative standard error of
        // s²/(σ²T) is at most √(2/n) = 0.0183 for n = 6000; we allow 5 standard errors
        // (0.091), which a correct model exceeds with probability < 1e-6 while any error in
        // the √h scaling or the uniform's width (a factor ≥ 2 or 3) is far outside. The mean
        // has standard error 1/√n = 0.0129 in units of σ√T: allowed 5× that.
        // Two configurations (T = 3 s in 300 steps, T = 0.2 s in 200 steps) check that the
        // variance scales with T and not with the step count or the step length.
        let reads = 2000;
        let n = 3.0 * reads as f64;
        let tol_var = 5.0 * (2.0 / n).sqrt();
        let tol_mean = 5.0 / n.sqrt();
        for noise in [Noise::Gaussian, Noise::Uniform] {
            for (h, k) in [(0.01, 300), (0.001, 200)] {
                for (i, (var, mean)) in noise_statistics(noise, h, k, reads).iter().enumerate() {
                    eprintln!(
                        "{noise:?} h={h} k={k} triad {i}: s²/σ²T = {var:.4}, mean = {mean:.4}"
                    );
                    assert!((var - 1.0).abs() < tol_var, "{noise:?} {h} {i}: {var}");
                    assert!(mean.abs() < tol_mean, "{noise:?} {h} {i}: {mean}");
                }
            }
        }
    }

    #[test]
    fn uniform_noise_is_bounded_by_root_three_sigma_per_step() {
        let (sa, sg, h) = (0.1, 1e-3, 0.01);
        let steps = 20_000;
        for noise in [Noise::Uniform, Noise::Gaussian] {
            let e = ImuErrors {
                noise,
                accel_noise_m_s_sqrt_s: sa,
                gyro_noise_rad_sqrt_s: sg,
                ..Default::default()
            };
            let mut imu = Imu::new("bounded", e, 5);
            let f = Vector3::new(0.0, 9.80665, 0.0);
            let (mut max_a, mut max_g): (f64, f64) = (0.0, 0.0);
            for _ in 0..steps {
                imu.sample(h, &f, &Vector3::zeros());
                let inc = imu.read();
                max_a = max_a.max((inc.dv_m_s - f * h).amax());
                max_g = max_g.max(inc.dtheta_rad.amax());
            }
            let (bound_a, bound_g) = (3f64.sqrt() * sa * h.sqrt(), 3f64.sqrt() * sg * h.sqrt());
            let (ra, rg) = (max_a / bound_a, max_g / bound_g);
            eprintln!("{noise:?}: max/bound accel {ra:.5}, gyro {rg:.5}");
            match noise {
                // Never beyond the bound (up to the rounding of f·h + e − f·h), and the support
                // is the full width: P(all 60 000 draws < 0.99·bound) = 0.995^60000 ≈ e^−300.
                Noise::Uniform => {
                    assert!(ra <= 1.0 + 1e-9 && rg <= 1.0 + 1e-12, "{ra} {rg}");
                    assert!(ra > 0.99 && rg > 0.99, "{ra} {rg}");
                }
                // A Gaussian passes √3σ with probability 8.3 %: it must, many times over.
                Noise::Gaussian => assert!(ra > 1.2 && rg > 1.2, "{ra} {rg}"),
            }
        }
    }

    #[test]
    fn bias_walk_has_variance_sigma_squared_t() {
        // The bias after T is b0 + Σ σ_b√h·n: its increments over disjoint intervals are
        // independent with variance σ_b²T. Same estimator and tolerance as the white-noise
        // test: n = 3·2000 samples, 5 standard errors of √(2/n).
        let (sab, sgb) = (1e-3, 1e-5);
        let e = ImuErrors {
            noise: Noise::Uniform,
            accel_bias_walk_m_s2_sqrt_s: sab,
            gyro_bias_walk_rad_s_sqrt_s: sgb,
            accel_bias_m_s2: Vector3::new(0.1, 0.0, 0.0),
            ..Default::default()
        };
        let mut imu = Imu::new("walk", e, 11);
        let (h, k, intervals) = (0.02, 100, 2000);
        let t = h * k as f64;
        let (mut sa, mut sg) = (0.0, 0.0);
        for _ in 0..intervals {
            let (ba, bg) = (imu.accel_bias(), imu.gyro_bias());
            (0..k).for_each(|_| imu.sample(h, &Vector3::zeros(), &Vector3::zeros()));
            sa += (imu.accel_bias() - ba).norm_squared();
            sg += (imu.gyro_bias() - bg).norm_squared();
            imu.read();
        }
        let n = 3.0 * intervals as f64;
        let (ra, rg) = (sa / n / (sab * sab * t), sg / n / (sgb * sgb * t));
        eprintln!("bias walk variance / σ²T: accel {ra:.4}, gyro {rg:.4}");
        let tol = 5.0 * (2.0 / n).sqrt();
        assert!(
            (ra - 1.0).abs() < tol && (rg - 1.0).abs() < tol,
            "{ra} {rg}"
        );
    }

    #[test]
    fn specific_force_at_a_lever_arm_is_centripetal_plus_tangential() {
        // A point at radius ρ on x of a body spinning about z at ω with angular acceleration
        // α moves on a circle: its acceleration is −ω²ρ (radial) and αρ (tangential, +y).
        let (w, alpha, rho) = (3.0, 0.5, 2.0);
        let f_cg = Vector3::new(1.0, -2.0, 30.0);
        let f = specific_force_at(
            &f_cg,
            &Vector3::new(0.0, 0.0, w),
            &Vector3::new(0.0, 0.0, alpha),
            &Vector3::new(rho, 0.0, 0.0),
        );
        let expect = f_cg + Vector3::new(-w * w * rho, alpha * rho, 0.0);
        assert!(vec_close(&f, &expect, 1e-14), "{f}");
        // A point on the spin axis feels only the centre's specific force.
        let f = specific_force_at(
            &f_cg,
            &Vector3::new(0.0, 0.0, w),
            &Vector3::zeros(),
            &Vector3::new(0.0, 0.0, 5.0),
        );
        assert!(vec_close(&f, &f_cg, 1e-14));
    }
}

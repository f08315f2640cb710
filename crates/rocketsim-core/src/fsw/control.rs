//! Attitude control laws and control allocation (DESIGN.md §7; the paper's "synthetic
//! controller").
//!
//! * [`ChannelGains`]: the scheduled gains a0(t) (rad/rad) and a1(t) (rad per rad/s, i.e. s) of
//!   one channel, as [`Table1`]s: linear between the time nodes, held outside them.
//! * [`AttitudeController`]: per channel (pitch, yaw, roll) u = a0(t)·Δangle + a1(t)·rate,
//!   passed through a first-order low-pass filter discretised exactly.
//! * [`Allocation`]: the declared matrix from the three channel commands to each engine's two
//!   swing angles (δy, δz), each saturated at the engine's gimbal limit.
//! * [`allocation_from_geometry`]: the matrix for a cluster of engines, from where they sit.
//!
//! Channel order everywhere: `[pitch, yaw, roll]`.
//!
//! ## Conventions of the allocation (body axes, x toward the nose)
//!
//! An engine swung by (δy, δz) thrusts along d = (cos δz cos δy, sin δz cos δy, −sin δy); to
//! first order d ≈ (1, δz, −δy). Pitch is the rotation about body z, yaw about body y, roll
//! about body x. An engine at r_i − r_cg = (−l, y_i, z_i) (l > 0: behind the centre of mass)
//! with thrust F gives, to first order in δ, the control moment
//!
//! ```text
//! M_x = −F (y_i δy_i + z_i δz_i),   M_y = −F l δy_i,   M_z = −F l δz_i
//! ```
//!
//! (plus the δ-independent moment F (0, z_i, −y_i), which vanishes for a centred cluster).
//! A positive channel command produces a negative moment about its own axis: it corrects a
//! positive attitude error.

use crate::model::control::ChannelGains;
use crate::model::control::check_allocation;
use crate::na::DMatrix;

/// Per-channel attitude control law with a first-order output filter.
#[derive(Debug, Clone, PartialEq)]
pub struct AttitudeController {
    gains: [ChannelGains; 3],
    tau_s: f64,
    y: [f64; 3],
}

impl AttitudeController {
    /// A controller with the three channels' gains (`[pitch, yaw, roll]`) and the output filter's
    /// time constant; `filter_tau_s` not > 0 (0, or NaN) means no filter. The output starts at 0.
    pub fn new(gains: [ChannelGains; 3], filter_tau_s: f64) -> Self {
        Self {
            gains,
            tau_s: filter_tau_s,
            y: [0.0; 3],
        }
    }

    /// The gains.
    pub fn gains(&self) -> &[ChannelGains; 3] {
        &self.gains
    }

    /// One control cycle at time `t` of length `dt`: u_i = a0_i(t)·e_i + a1_i(t)·ω_i, then
    /// y_i += (1 − e^{−dt/τ})·(u_i − y_i), the exact discretisation of τẏ = u − y for u held
    /// over the cycle (with no filter y_i = u_i). Returns the filtered channel commands, rad.
    ///
    /// A channel whose u is not finite (a NaN error or rate, a NaN gain time) keeps its last
    /// output, so that one bad sample does not poison the filter. A `dt` not > 0 leaves a
    /// filtered output unchanged.
    pub fn update(
        &mut self,
        t: f64,
        dt: f64,
        errors_rad: [f64; 3],
        rates_rad_s: [f64; 3],
    ) -> [f64; 3] {
        let filtered = self.tau_s > 0.0;
        let alpha = if filtered && dt > 0.0 {
            -(-dt / self.tau_s).exp_m1()
        } else {
            0.0
        };
        for i in 0..3 {
            let (a0, a1) = self.gains[i].at(t);
            let u = a0 * errors_rad[i] + a1 * rates_rad_s[i];
            if !u.is_finite() {
                continue;
            }
            if filtered {
                self.y[i] += alpha * (u - self.y[i]);
            } else {
                self.y[i] = u;
            }
        }
        self.y
    }

    /// Clears the filter (output back to 0).
    pub fn reset(&mut self) {
        self.y = [0.0; 3];
    }

    /// The last output, rad.
    pub fn output(&self) -> [f64; 3] {
        self.y
    }
}

/// The "synthetic controller": a declared matrix from the channel commands (u_pitch, u_yaw,
/// u_roll) to the swing angles (δy, δz) of each engine, with saturation at each engine's
/// gimbal limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Allocation {
    engines: Vec<usize>,
    matrix: Vec<[f64; 3]>,
    limits_rad: Vec<f64>,
}

impl Allocation {
    /// `engines`: the engine indices driven; `matrix`: two rows per engine, row 2k the δy of
    /// engine k and row 2k+1 its δz, each row the coefficients of (u_pitch, u_yaw, u_roll);
    /// `limits_rad[k]`: the gimbal limit of engine k on each axis (≥ 0, `f64::INFINITY` for
    /// none). Shapes, finiteness and repeated engines are checked.
    pub fn new(
        engines: Vec<usize>,
        matrix: Vec<[f64; 3]>,
        limits_rad: Vec<f64>,
    ) -> Result<Allocation, String> {
        check_allocation(&engines, &matrix, &limits_rad)?;
        Ok(Allocation {
            engines,
            matrix,
            limits_rad,
        })
    }

    /// The engine indices.
    pub fn engines(&self) -> &[usize] {
        &self.engines
    }

    /// The matrix (rows δy, δz per engine; columns pitch, yaw, roll).
    pub fn matrix(&self) -> &[[f64; 3]] {
        &self.matrix
    }

    /// The gimbal limits, rad.
    pub fn limits_rad(&self) -> &[f64] {
        &self.limits_rad
    }

    /// (engine index, δy, δz) for each engine, rad. Each axis is saturated at ±limit on its own
    /// (a square limit, as the gimbals are two independent single-axis actuators: a saturated
    /// axis does not scale the other one down, so the direction of the swing can change under
    /// saturation). A non-finite command gives a non-finite angle (not a limit value), which a
    /// [`crate::parts::servo::Servo`] ignores by holding its last command.
    pub fn allocate(&self, u: [f64; 3]) -> Vec<(usize, f64, f64)> {
        let dot = |row: &[f64; 3]| row[0] * u[0] + row[1] * u[1] + row[2] * u[2];
        let sat = |v: f64, l: f64| if v.is_nan() { v } else { v.max(-l).min(l) };
        self.engines
            .iter()
            .enumerate()
            .map(|(k, &e)| {
                let l = self.limits_rad[k];
                (
                    e,
                    sat(dot(&self.matrix[2 * k]), l),
                    sat(dot(&self.matrix[2 * k + 1]), l),
                )
            })
            .collect()
    }
}

/// The allocation matrix (rows δy, δz per engine; columns pitch, yaw, roll) of a cluster of
/// identical engines thrusting along +x_b, with gimbal points at the lateral positions
/// `gimbals_yz_m` = (y_i, z_i), all in one plane behind the centre of mass (which is on the
/// axis). The lever arm l and the thrust drop out.
///
/// Normalisation (targets of the first-order control moment, see the module notes):
/// * u_pitch = 1 rad gives the moment of every engine swung δz = 1 rad: M_z = −n F l;
/// * u_yaw = 1 rad gives the moment of every engine swung δy = 1 rad: M_y = −n F l;
/// * u_roll = 1 rad gives the roll moment of every engine swung 1 rad tangentially (its thrust
///   tilted along (z_i, −y_i)/r_i): M_x = −F Σ r_i;
/// * each channel gives no first-order moment on the other two axes.
///
/// The matrix is the minimum-norm solution of these 3 equations in the 2n angles (the
/// pseudo-inverse of the first-order moment map). For a centred cluster (Σy_i = Σz_i = 0) it
/// is, in closed form, δz_i = u_pitch, δy_i = u_yaw and (δy_i, δz_i) = (y_i, z_i)·c·u_roll with
/// c = Σr_i / Σr_i²: roll is shared in proportion to the radius, i.e. 1 rad tangential on
/// every engine when they all sit at one radius. An off-centre cluster is still decoupled to
/// first order whenever the map has rank 3. With no roll authority (every engine on the axis)
/// the roll column is 0; other rank-deficient layouts (one off-axis engine) get the
/// least-squares compromise and are coupled. An empty list gives an empty matrix.
pub fn allocation_from_geometry(gimbals_yz_m: &[(f64, f64)]) -> Vec<[f64; 3]> {
    let n = gimbals_yz_m.len();
    if n == 0 {
        return Vec::new();
    }
    // B: rows (pitch, yaw, roll) = (M_z/(F l), M_y/(F l), M_x/F) per angle; columns δy_k, δz_k.
    let mut b = DMatrix::<f64>::zeros(3, 2 * n);
    let mut sum_r = 0.0;
    for (k, &(y, z)) in gimbals_yz_m.iter().enumerate() {
        b[(0, 2 * k + 1)] = -1.0;
        b[(1, 2 * k)] = -1.0;
        b[(2, 2 * k)] = -y;
        b[(2, 2 * k + 1)] = -z;
        sum_r += y.hypot(z);
    }
    let mut target = DMatrix::<f64>::zeros(3, 3);
    target[(0, 0)] = -(n as f64);
    target[(1, 1)] = -(n as f64);
    target[(2, 2)] = -sum_r;
    let svd = b.svd(true, true);
    let smax = svd.singular_values.max();
    let k = match svd.pseudo_inverse(1e-12 * smax) {
        Ok(pinv) => pinv * target,
        Err(_) => return vec![[f64::NAN; 3]; 2 * n],
    };
    (0..2 * n)
        .map(|r| [k[(r, 0)], k[(r, 1)], k[(r, 2)]])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::na::Vector3;

    #[test]
    fn control_law_without_filter_is_the_scheduled_pd_law() {
        let g =
            |a: f64| ChannelGains::new(vec![0.0, 10.0], vec![a, 2.0 * a], vec![0.1, 0.3]).unwrap();
        let mut c = AttitudeController::new([g(1.0), g(2.0), g(3.0)], 0.0);
        // At t = 5: a0 = 1.5a, a1 = 0.2.
        let out = c.update(5.0, 0.02, [0.01, -0.02, 0.03], [0.1, 0.2, -0.3]);
        let want = [
            1.5 * 0.01 + 0.2 * 0.1,
            3.0 * -0.02 + 0.2 * 0.2,
            4.5 * 0.03 + 0.2 * -0.3,
        ];
        for i in 0..3 {
            assert!((out[i] - want[i]).abs() < 1e-15, "{out:?} vs {want:?}");
        }
        assert_eq!(c.output(), out);
        // A NaN input keeps that channel's last output only.
        let out2 = c.update(5.0, 0.02, [f64::NAN, 0.0, 0.0], [0.0; 3]);
        assert_eq!(out2, [out[0], 0.0, 0.0]);
        c.reset();
        assert_eq!(c.output(), [0.0; 3]);
    }

    #[test]
    fn filter_step_response_is_the_exact_first_order_one() {
        let tau = 0.5;
        for dt in [0.005, 0.02, 0.1] {
            let mut c = AttitudeController::new(
                [
                    ChannelGains::constant(1.0, 0.0),
                    ChannelGains::constant(2.0, 0.0),
                    ChannelGains::constant(0.0, 1.0),
                ],
                tau,
            );
            let n = (tau / dt).round() as usize;
            let mut out = [0.0; 3];
            for k in 0..4 * n {
                out = c.update(k as f64 * dt, dt, [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
                let t = (k + 1) as f64 * dt;
                // Exact discretisation: y(t_k) = u·(1 − e^{−t_k/τ}) at every sample, whatever dt;
                // rounding grows by ~1 ulp per cycle (≤ 400 cycles here).
                let want = 1.0 - (-t / tau).exp();
                assert!((out[0] - want).abs() < 1e-13, "dt={dt} k={k}");
                assert!((out[1] - 2.0 * want).abs() < 2e-13);
                assert!((out[2] - want).abs() < 1e-13);
                if k + 1 == n {
                    assert!((out[0] - (1.0 - (-1.0_f64).exp())).abs() < 1e-13);
                }
            }
            assert!(out[0] < 1.0 && out[0] > 0.98);
        }
    }

    #[test]
    fn allocation_refuses_bad_shapes_with_a_message() {
        let m = vec![[1.0, 0.0, 0.0]; 4];
        let e = Allocation::new(vec![0, 1], m[..3].to_vec(), vec![0.1, 0.1]).unwrap_err();
        assert!(e.contains("4 rows") && e.contains("has 3"), "{e}");
        let e = Allocation::new(vec![0, 1], m.clone(), vec![0.1]).unwrap_err();
        assert!(e.contains("one gimbal limit per engine"), "{e}");
        let e = Allocation::new(vec![3, 3], m.clone(), vec![0.1, 0.1]).unwrap_err();
        assert!(e.contains("engine 3 is listed twice"), "{e}");
        let e = Allocation::new(vec![], vec![], vec![]).unwrap_err();
        assert!(e.contains("at least one engine"), "{e}");
        let mut bad = m.clone();
        bad[3][2] = f64::NAN;
        let e = Allocation::new(vec![0, 1], bad, vec![0.1, 0.1]).unwrap_err();
        assert!(
            e.contains("row 4") && e.contains("δz of engine 1") && e.contains("roll"),
            "{e}"
        );
        let e = Allocation::new(vec![0, 1], m.clone(), vec![0.1, f64::NAN]).unwrap_err();
        assert!(e.contains("gimbal limit of engine 1"), "{e}");
        assert!(Allocation::new(vec![0, 1], m, vec![0.1, f64::INFINITY]).is_ok());
    }

    #[test]
    fn allocation_saturates_each_axis_at_the_limit() {
        let a = Allocation::new(
            vec![4, 7],
            vec![
                [0.0, 1.0, 0.5],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, -0.5],
                [1.0, 0.0, 0.0],
            ],
            vec![0.05, 0.2],
        )
        .unwrap();
        // Inside the limits: the plain matrix product.
        let out = a.allocate([0.01, 0.02, 0.02]);
        assert_eq!(out[0].0, 4);
        assert_eq!(out[1].0, 7);
        assert!((out[0].1 - 0.03).abs() < 1e-15 && (out[0].2 - 0.01).abs() < 1e-15);
        assert!((out[1].1 - 0.01).abs() < 1e-15 && (out[1].2 - 0.01).abs() < 1e-15);
        // δy of engine 4 would be 0.06 + 0.05 = 0.11 > 0.05: held at the limit, while its δz
        // (0.1 > 0.05) is held too; engine 7 (limit 0.2) is not limited on δz (0.1) and δy
        // (0.06 − 0.05 = 0.01).
        let out = a.allocate([0.1, 0.06, 0.1]);
        assert_eq!((out[0].1, out[0].2), (0.05, 0.05));
        assert!((out[1].1 - 0.01).abs() < 1e-15 && (out[1].2 - 0.1).abs() < 1e-15);
        // Each axis on its own: a saturated δy leaves δz alone.
        let out = a.allocate([0.03, -1.0, 0.0]);
        assert_eq!(out[0].1, -0.05);
        assert!((out[0].2 - 0.03).abs() < 1e-15);
        assert_eq!(out[1].1, -0.2);
        // A NaN command is passed on as NaN, not as a limit value.
        assert!(a.allocate([f64::NAN, 0.0, 0.0])[0].2.is_nan());
    }

    /// Moment about the centre of mass of unit-thrust engines at (−l, y_i, z_i) swung by
    /// (δy_i, δz_i), from the exact thrust direction: an implementation independent of the
    /// allocation's linear algebra.
    fn moment(l: f64, yz: &[(f64, f64)], deltas: &[(f64, f64)]) -> Vector3<f64> {
        yz.iter()
            .zip(deltas)
            .map(|(&(y, z), &(dy, dz))| {
                let rho = Vector3::new(-l, y, z);
                let d = Vector3::new(dz.cos() * dy.cos(), dz.sin() * dy.cos(), -dy.sin());
                rho.cross(&d)
            })
            .sum()
    }

    fn ring(radius: f64, angles_deg: &[f64]) -> Vec<(f64, f64)> {
        // θ from +y_b toward +z_b (reference README): y = r cos θ, z = r sin θ.
        angles_deg
            .iter()
            .map(|a| (radius * a.to_radians().cos(), radius * a.to_radians().sin()))
            .collect()
    }

    #[test]
    fn geometric_allocation_gives_each_channel_its_own_negative_moment() {
        let mut stage1 = vec![(0.85, 0.0), (-0.85, 0.0)];
        stage1.extend(ring(2.8, &[0.0, 90.0, 180.0, 270.0]));
        type Layout = (&'static str, Vec<(f64, f64)>, bool);
        let layouts: Vec<Layout> = vec![
            ("core pair on y", vec![(0.85, 0.0), (-0.85, 0.0)], true),
            ("pair on z", vec![(0.0, 0.85), (0.0, -0.85)], true),
            ("boosters", ring(2.8, &[0.0, 90.0, 180.0, 270.0]), true),
            ("stage 2", ring(1.0, &[45.0, 135.0, 225.0, 315.0]), true),
            ("stage 1, six engines", stage1, true),
            // Off-centre and asymmetric: decoupled only through the pseudo-inverse.
            ("skewed", vec![(0.3, 0.2), (-0.8, 0.5), (0.4, -1.1)], false),
        ];
        let l = 5.0;
        let u = 1e-4;
        for (name, yz, centred) in &layouts {
            let k = allocation_from_geometry(yz);
            assert_eq!(k.len(), 2 * yz.len());
            let n = yz.len() as f64;
            let sum_r: f64 = yz.iter().map(|(y, z)| y.hypot(*z)).sum();
            let sum_abs_rho: f64 = yz.iter().map(|(y, z)| (l * l + y * y + z * z).sqrt()).sum();
            let m0 = moment(l, yz, &vec![(0.0, 0.0); yz.len()]);
            // Intended first-order moments per unit command: (M_x, M_y, M_z).
            let intended = [
                Vector3::new(0.0, 0.0, -n * l), // pitch
                Vector3::new(0.0, -n * l, 0.0), // yaw
                Vector3::new(-sum_r, 0.0, 0.0), // roll
            ];
            for ch in 0..3 {
                let mut uc = [0.0; 3];
                uc[ch] = u;
                let deltas: Vec<(f64, f64)> = (0..yz.len())
                    .map(|i| {
                        let row = |r: &[f64; 3]| r[0] * uc[0] + r[1] * uc[1] + r[2] * uc[2];
                        (row(&k[2 * i]), row(&k[2 * i + 1]))
                    })
                    .collect();
                let dmax = deltas
                    .iter()
                    .fold(0.0_f64, |m, d| m.max(d.0.abs()).max(d.1.abs()));
                // |d(δ) − (1, δz, −δy)| ≤ δ²·√(1 + δ²/2) ≤ 1.01·δ² (δ = max|δy|,|δz| ≤ 0.1),
                // so the exact moment departs from the first-order one by at most
                // 1.01·δ²·Σ|ρ_i| (unit thrust), plus rounding (~1e-15·Σ|ρ_i|).
                let bound = 1.01 * dmax * dmax * sum_abs_rho + 1e-14 * sum_abs_rho;
                let dm = moment(l, yz, &deltas) - m0;
                let want = intended[ch] * u;
                for axis in 0..3 {
                    assert!(
                        (dm[axis] - want[axis]).abs() <= bound,
                        "{name}, channel {ch}, axis {axis}: {} vs {} (bound {bound:e})",
                        dm[axis],
                        want[axis]
                    );
                }
                // Own axis (x for roll, y for yaw, z for pitch) is negative and dominant.
                // The check discriminates: a first-order cross-coupling of even 0.1 % of the
                // own-axis moment would exceed the bound (which is O(u²) against O(u)).
                let own = [2, 1, 0][ch];
                assert!(dm[own] < 0.0);
                assert!(bound < 1e-3 * want[own].abs(), "{name} ch {ch}: {bound:e}");
            }
            if *centred {
                // The closed form of a centred cluster.
                let c = sum_r / yz.iter().map(|(y, z)| y * y + z * z).sum::<f64>();
                for (i, &(y, z)) in yz.iter().enumerate() {
                    let (ry, rz) = (k[2 * i], k[2 * i + 1]);
                    let want_y = [0.0, 1.0, c * y];
                    let want_z = [1.0, 0.0, c * z];
                    for j in 0..3 {
                        assert!((ry[j] - want_y[j]).abs() < 1e-12, "{name}: {ry:?}");
                        assert!((rz[j] - want_z[j]).abs() < 1e-12, "{name}: {rz:?}");
                    }
                }
            }
        }
        // Equal radii: every engine swings 1 rad tangentially per unit roll command.
        let k = allocation_from_geometry(&ring(1.0, &[45.0, 135.0, 225.0, 315.0]));
        for i in 0..4 {
            assert!((k[2 * i][2].hypot(k[2 * i + 1][2]) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn geometric_allocation_without_roll_authority_has_a_zero_roll_column() {
        let k = allocation_from_geometry(&[(0.0, 0.0)]);
        assert_eq!(k.len(), 2);
        let want = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
        for r in 0..2 {
            for c in 0..3 {
                assert!((k[r][c] - want[r][c]).abs() < 1e-12, "{k:?}");
            }
        }
        assert!(allocation_from_geometry(&[]).is_empty());
    }
}

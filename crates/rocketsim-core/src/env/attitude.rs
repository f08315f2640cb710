//! Attitude conventions of DESIGN.md §3: the launch-frame Euler angles (pitch φ about z, yaw ψ
//! about the new y, roll γ about x_b), quaternions, and yaw/pitch/roll from north-east-down.

use crate::na::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// C_BL = Rx(γ) Ry(ψ) Rz(φ): takes L components to body components (reference README §1).
pub fn c_bl(pitch: f64, yaw: f64, roll: f64) -> Matrix3<f64> {
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let (sr, cr) = roll.sin_cos();
    let rz = Matrix3::new(cp, sp, 0.0, -sp, cp, 0.0, 0.0, 0.0, 1.0);
    let ry = Matrix3::new(cy, 0.0, -sy, 0.0, 1.0, 0.0, sy, 0.0, cy);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, sr, 0.0, -sr, cr);
    rx * ry * rz
}

/// The body x axis in L for pitch and yaw: (cos φ cos ψ, sin φ cos ψ, −sin ψ).
pub fn body_x(pitch: f64, yaw: f64) -> Vector3<f64> {
    Vector3::new(pitch.cos() * yaw.cos(), pitch.sin() * yaw.cos(), -yaw.sin())
}

/// Pitch, yaw, roll (rad) of a body whose axes have L components given by the columns of
/// C_LB = C_BLᵀ; the inverse of [`c_bl`] for |ψ| < 90°.
pub fn euler_from_c_bl(c: &Matrix3<f64>) -> [f64; 3] {
    // Row 0 of C_BL is x_b in L: (cφ cψ, sφ cψ, −sψ).
    let yaw = (-c[(0, 2)]).clamp(-1.0, 1.0).asin();
    let pitch = c[(0, 1)].atan2(c[(0, 0)]);
    // Rows 1 and 2 carry γ through their z components: (.., .., cψ sγ) and (.., .., cψ cγ).
    let roll = c[(1, 2)].atan2(c[(2, 2)]);
    [pitch, yaw, roll]
}

/// The attitude quaternion: its rotation maps body components to L components (it turns the
/// L axes onto the body axes), i.e. R(q) = C_BLᵀ.
pub fn quaternion_l_to_b(c_bl: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(c_bl.transpose()))
}

/// The attitude quaternion of launch-frame Euler angles, [`quaternion_l_to_b`] of
/// [`c_bl`]`(pitch, yaw, roll)` without the matrix: C_LB = C_BLᵀ turns by φ about z, then ψ about
/// the new y, then γ about x_b, i.e. q = q_z(φ) ⊗ q_y(ψ) ⊗ q_x(γ).
pub fn quaternion_from_euler(pitch: f64, yaw: f64, roll: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, yaw, pitch)
}

/// Yaw, pitch, roll (rad) of the body relative to north-east-down (aerospace z-y-x order),
/// given C_BL and the N, E, D unit vectors in L as the columns of `ned_in_l`.
///
/// The pitch is the arctangent of the nose's vertical and horizontal components (an arcsine
/// of the vertical one alone loses half its digits near ±90°). Pointing straight up or down
/// (the nose's horizontal part below [`GIMBAL_LOCK`], a vehicle standing on the pad) yaw and
/// roll turn about the same axis and only their combination is defined: the whole turn is
/// given to the yaw and the roll is 0, the usual convention, instead of splitting it by the
/// rounding of two vanishing numbers.
pub fn ned_euler(c_bl: &Matrix3<f64>, ned_in_l: &Matrix3<f64>) -> [f64; 3] {
    // C_BN = C_BL · C_LN, where C_LN has the NED axes as columns.
    let c = c_bl * ned_in_l;
    let horizontal = c[(0, 0)].hypot(c[(0, 1)]);
    let pitch = (-c[(0, 2)]).atan2(horizontal);
    if horizontal < GIMBAL_LOCK {
        // At ±90° of pitch the second row is (∓sin(ψ ∓ φ)..., cos(ψ ∓ φ), 0) (φ the roll):
        // with φ = 0 it gives ψ.
        return [(-c[(1, 0)]).atan2(c[(1, 1)]), pitch, 0.0];
    }
    let yaw = c[(0, 1)].atan2(c[(0, 0)]);
    let roll = c[(1, 2)].atan2(c[(2, 2)]);
    [yaw, pitch, roll]
}

/// The cosine of the pitch below which [`ned_euler`] takes the attitude as pointing straight
/// up or down: there the yaw and roll apart are known to no better than the rounding of the
/// matrix (~1e-16) over it, a microradian at this bound.
pub const GIMBAL_LOCK: f64 = 1e-10;

/// C_BL of a body given its yaw, pitch, roll from north-east-down.
pub fn c_bl_from_ned(yaw: f64, pitch: f64, roll: f64, ned_in_l: &Matrix3<f64>) -> Matrix3<f64> {
    let c_bn = *Rotation3::from_euler_angles(roll, pitch, yaw).matrix();
    // from_euler_angles gives R = Rz(yaw) Ry(pitch) Rx(roll), the body-to-NED rotation.
    c_bn.transpose() * ned_in_l.transpose()
}

/// Body rates (rad/s, body axes) of an attitude that moves from C_BL(t) to C_BL(t + h).
pub fn rates_between(c0: &Matrix3<f64>, c1: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    // C_BL(t+h) C_BL(t)ᵀ = exp(−[ω×] h) in body axes.
    // Through the quaternion: its log stays accurate for the tiny angles of one step, where
    // the rotation-matrix trace loses them. The product of two rotations is one, so the
    // closed form (Shepperd's, its vector part from the antisymmetric differences) serves;
    // nalgebra's iterative `from_matrix` for any matrix was 5 % of a rigid-body flight.
    let d = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        c1 * c0.transpose(),
    ));
    -d.scaled_axis() / h
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_quaternion_of_the_euler_angles_is_that_of_their_matrix() {
        for (p, y, r) in [
            (1.2, 0.0, 0.0),
            (0.3, -0.4, 0.5),
            (-2.0, 1.1, -3.0),
            (1.5, 0.2, 0.0),
        ] {
            let a = super::quaternion_from_euler(p, y, r);
            let b = super::quaternion_l_to_b(&super::c_bl(p, y, r));
            assert!(a.angle_to(&b) < 1e-14, "{p} {y} {r}: {a:?} vs {b:?}");
        }
    }

    use super::*;

    #[test]
    fn on_the_pad_the_body_x_axis_is_up_and_y_points_to_minus_x() {
        let c = c_bl(90f64.to_radians(), 0.0, 0.0);
        let xb = c.transpose() * Vector3::x();
        let yb = c.transpose() * Vector3::y();
        assert!((xb - Vector3::y()).norm() < 1e-15);
        assert!((yb + Vector3::x()).norm() < 1e-15);
    }

    #[test]
    fn euler_angles_round_trip() {
        for (p, y, r) in [(0.3, 0.2, -0.4), (1.5, -0.7, 2.0), (-2.0, 0.1, 0.0)] {
            let c = c_bl(p, y, r);
            let [p2, y2, r2] = euler_from_c_bl(&c);
            assert!((p - p2).abs() < 1e-12 && (y - y2).abs() < 1e-12 && (r - r2).abs() < 1e-12);
            assert!((c.transpose() * Vector3::x() - body_x(p, y)).norm() < 1e-15);
        }
    }

    #[test]
    fn quaternion_maps_body_to_launch_axes() {
        let c = c_bl(0.7, 0.1, 0.3);
        let q = quaternion_l_to_b(&c);
        let v_b = Vector3::new(1.0, 2.0, 3.0);
        assert!((q * v_b - c.transpose() * v_b).norm() < 1e-14);
    }

    #[test]
    fn rate_of_a_pitch_ramp_is_about_body_z() {
        let c0 = c_bl(1.0, 0.0, 0.0);
        let c1 = c_bl(1.0 + 0.02 * 0.01, 0.0, 0.0);
        let w = rates_between(&c0, &c1, 0.01);
        assert!((w - Vector3::new(0.0, 0.0, 0.02)).norm() < 1e-12, "{w}");
    }

    #[test]
    fn rates_of_a_tiny_turn_about_every_axis_keep_their_digits() {
        // C_BL(t+h) = exp(−[ω×]h)·C_BL(t), ω in body axes: over a millisecond the turn is a
        // few µrad, where a trace-based angle would keep three digits; the quaternion's
        // vector part keeps ten.
        let c0 = c_bl(0.9, -0.2, 0.4);
        for w in [
            Vector3::new(1e-3, -2e-3, 5e-4),
            Vector3::new(0.3, 0.1, -0.2),
            Vector3::new(0.0, 0.0, 1e-6),
        ] {
            let h = 1e-3;
            let c1 = Rotation3::new(-w * h).matrix() * c0;
            let got = rates_between(&c0, &c1, h);
            // Beyond the ten digits, the rounding of C_BL's entries (~2e-16) over h.
            assert!((got - w).norm() < 1e-9 * w.norm() + 1e-12, "{got} vs {w}");
        }
    }

    #[test]
    fn ned_euler_angles_rebuild_the_attitude_even_pointing_straight_up() {
        // Whatever the angles, they must give back the attitude; away from ±90° they are the
        // angles themselves. Standing on the pad (pitch 90° to rounding), yaw and roll split
        // one turn: all of it goes to the yaw, the same for a last-bit change of the frame,
        // where an arcsine pitch and two vanishing arctangents scattered it by tens of degrees.
        let ned = Matrix3::from_columns(&[
            Vector3::new(0.6, 0.0, -0.8),
            Vector3::new(0.8, 0.0, 0.6),
            -Vector3::y(),
        ]);
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (y, p, r) in [
            (0.4, 0.3, -0.2),
            (2.9, -1.2, 3.0),
            (0.7, half_pi, 0.0),
            (0.7, half_pi, 0.5),
            (-1.1, -half_pi, 0.3),
            (0.2, half_pi - 1e-7, -0.4),
            (0.2, half_pi - 1e-13, -0.4),
        ] {
            let c = c_bl_from_ned(y, p, r, &ned);
            let [y2, p2, r2] = ned_euler(&c, &ned);
            let back = c_bl_from_ned(y2, p2, r2, &ned);
            // Locked, the roll given to the yaw leaves O(cos pitch) of the attitude out.
            let slack = 1e-14 + 4.0 * p.cos().abs();
            assert!((back - c).norm() < slack, "{y} {p} {r}: {y2} {p2} {r2}");
            assert!((p2 - p).abs() < 1e-14, "{p} vs {p2}");
            if (half_pi - p.abs()) > 1e-6 {
                assert!((y2 - y).abs() < 1e-12 && (r2 - r).abs() < 1e-12);
            }
        }
        // Straight up, a frame moved by one ulp gives the same split.
        let c = c_bl_from_ned(0.7, half_pi, 0.5, &ned);
        let mut nudged = ned;
        nudged[(0, 0)] = nudged[(0, 0)].next_up();
        let (a, b) = (ned_euler(&c, &ned), ned_euler(&c, &nudged));
        assert!(
            a[2] == 0.0 && b[2] == 0.0 && (a[0] - b[0]).abs() < 1e-9,
            "{a:?} {b:?}"
        );
    }

    #[test]
    fn ned_euler_round_trips() {
        let ned = Matrix3::from_columns(&[
            Vector3::new(0.6, 0.0, -0.8),
            Vector3::new(0.8, 0.0, 0.6),
            -Vector3::y(),
        ]);
        let c = c_bl_from_ned(0.4, 0.3, -0.2, &ned);
        let [y, p, r] = ned_euler(&c, &ned);
        assert!((y - 0.4).abs() < 1e-12 && (p - 0.3).abs() < 1e-12 && (r + 0.2).abs() < 1e-12);
    }
}

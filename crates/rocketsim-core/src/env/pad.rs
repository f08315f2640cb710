//! A vehicle held on the Earth: how the pad turns with it, and what the vehicle's
//! accelerometers feel standing on it.

use crate::env::Environment;
use crate::na::{Unit, UnitQuaternion, Vector3};

/// The Earth's rotation over `t` seconds from lift-off, as a rotation of L vectors (how a
/// vehicle held on the pad turns).
pub fn earth_turn(we: &Vector3<f64>, t: f64) -> UnitQuaternion<f64> {
    match Unit::try_new(*we, 0.0) {
        Some(axis) => UnitQuaternion::from_axis_angle(&axis, we.norm() * t),
        None => UnitQuaternion::identity(),
    }
}

/// Specific force (body axes) on a vehicle held on the pad at `r` (L) with attitude `q`: the
/// pad's reaction to gravity and the centripetal acceleration of the turning Earth, which the
/// free-flight forces do not contain.
pub fn pad_specific_force(
    env: &Environment,
    r: &Vector3<f64>,
    q: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    let we = env.earth_rate();
    let centripetal = we.cross(&we.cross(&(env.r0() + r)));
    q.inverse() * (centripetal - env.gravity_at(r))
}

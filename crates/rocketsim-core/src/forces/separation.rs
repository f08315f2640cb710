//! Separation rockets: the small motors of a joint that was let go push the segment that
//! carries them, from the command on, for as long as their thrust table lasts.

use super::{BodyState, ForceSum, PointForce, Source};
use crate::forces::Config;
use crate::model::Vehicle;

/// Adds the thrust of every separation rocket carried by a segment of `body`.
pub(super) fn add(v: &Vehicle, cfg: &Config, body: &BodyState, t: f64, out: &mut ForceSum) {
    for (j, joint) in v.joints.iter().enumerate() {
        let Some(released) = cfg.released_at[j] else {
            continue;
        };
        let on = joint.rockets_on;
        if !body.segments.contains(&on) {
            continue;
        }
        let since = t - released;
        for (k, rocket) in joint.rockets.iter().enumerate() {
            let (first, last) = rocket.thrust.range();
            if since < first || since > last {
                continue;
            }
            out.forces.push(PointForce {
                source: Source::SeparationRocket(j, k),
                segment: on,
                at_m: v.segments[on].origin_in_stack_m + rocket.at_m,
                force_b: rocket.direction * rocket.thrust.eval_clamped(since),
            });
        }
    }
}

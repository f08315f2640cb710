//! Propulsion: each burning engine of a body pushes at its gimbal point along its swung (and
//! misaligned) nozzle axis, with the thrust its curve, throttle and the ambient pressure give,
//! and drains its tank.

use super::{BodyState, ForceSum, PointForce, Source};
use crate::forces::Config;
use crate::model::Vehicle;
use crate::na::Vector3;
use crate::parts::{CurveSample, EngineOutput};

/// Thrust direction in body axes for swing angles δy, δz (rad):
/// (cos δz cos δy, sin δz cos δy, −sin δy).
pub fn thrust_direction(delta_y: f64, delta_z: f64) -> Vector3<f64> {
    // An unswung engine (every one at point mass) costs no trigonometry: six of them were 7 %
    // of a point-mass flight's instructions (callgrind).
    if delta_y == 0.0 && delta_z == 0.0 {
        return Vector3::x();
    }
    let (sy, cy) = delta_y.sin_cos();
    let (sz, cz) = delta_z.sin_cos();
    Vector3::new(cz * cy, sz * cy, -sy)
}

/// The burning engines of the segments `segments` at time `t` under ambient pressure
/// `pressure_pa`: (engine index, its output).
///
/// Engines of one type lit at the same time ([`crate::parts::Engine::same_curve_as`]: the
/// paper's four boosters, its two core engines, a campaign's dispersed engines) look their
/// type's tables up once ([`crate::parts::Engine::curve_sample`]) and each applies its own
/// nozzle and scales.
///
/// No engine is gated on an empty tank here: the `<tank>_depleted` event cuts the engines off
/// at the located crossing. Gating inside an integration step would make the step that runs
/// the tank dry end with propellant left, and the crossing would be found late.
pub fn burning<'a>(
    v: &'a Vehicle,
    cfg: &'a Config,
    segments: &'a [usize],
    t: f64,
    pressure_pa: f64,
) -> impl Iterator<Item = (usize, EngineOutput)> + 'a {
    burning_with(v, cfg, segments, t, pressure_pa, None)
}

/// [`burning`], taking each engine's curve sample from `kept` where it holds the one of the
/// same burn time and flight time (and keeping there those it samples).
fn burning_with<'a>(
    v: &'a Vehicle,
    cfg: &'a Config,
    segments: &'a [usize],
    t: f64,
    pressure_pa: f64,
    mut kept: Option<&'a mut CurveCache>,
) -> impl Iterator<Item = (usize, EngineOutput)> + 'a {
    // (engine, burn time, its type's curve sample) of the types sampled so far; a vehicle
    // with more distinct types than this samples the rest each on its own.
    let mut sampled = [(usize::MAX, 0.0, None::<CurveSample>); 8];
    let mut m = 0;
    // The set as bits (segments 0..64, every vehicle so far), so that each engine asks one
    // bit instead of searching the list.
    let bits = segments
        .iter()
        .try_fold(0u64, |b, &s| (s < 64).then(|| b | 1 << s));
    v.engines.iter().enumerate().filter_map(move |(i, e)| {
        let inside = match bits {
            Some(b) => e.segment < 64 && b >> e.segment & 1 == 1,
            None => segments.contains(&e.segment),
        };
        if !inside {
            return None;
        }
        let tb = cfg.burn_time(i, t)?;
        if let Some(c) = kept.as_deref().and_then(|k| k.get(i, tb, t)) {
            return Some((
                i,
                c.map_or(EngineOutput::default(), |c| e.output_of(&c, pressure_pa)),
            ));
        }
        let kin = sampled[..m]
            .iter()
            .find(|(j, tj, _)| *tj == tb && e.same_curve_as(&v.engines[*j]));
        let curve = match kin {
            Some(&(_, _, c)) => c,
            None => {
                let c = e.curve_sample(tb, t);
                if m < sampled.len() {
                    sampled[m] = (i, tb, c);
                    m += 1;
                }
                c
            }
        };
        if let Some(k) = kept.as_deref_mut() {
            k.put(i, tb, t, curve);
        }
        let output = curve.map_or(EngineOutput::default(), |c| e.output_of(&c, pressure_pa));
        Some((i, output))
    })
}

/// The output of every burning engine of `body`: its thrust (kept in `out` for
/// [`add`]) and its tank's flow.
pub(super) fn outputs(v: &Vehicle, cfg: &Config, body: &BodyState, t: f64, out: &mut ForceSum) {
    let pressure = out.air.pressure_pa;
    for (i, output) in burning_with(v, cfg, body.segments, t, pressure, Some(&mut out.curves)) {
        out.flows[v.engines[i].tank] -= output.mass_flow_kg_s;
        out.thrust_n += output.thrust_n;
        out.engines.push((i, output.thrust_n));
    }
}

/// Adds the thrust of every engine [`outputs`] found burning, at its gimbal point along its
/// nozzle swung as `cfg` holds it.
pub(super) fn add(v: &Vehicle, cfg: &Config, out: &mut ForceSum) {
    for &(i, thrust_n) in &out.engines {
        let e = &v.engines[i];
        let [dy, dz] = cfg.gimbal_rad[i];
        let d = out
            .directions
            .of(i, [dy + e.misalignment_rad[1], dz + e.misalignment_rad[0]]);
        out.forces.push(PointForce {
            source: Source::Engine(i),
            segment: e.segment,
            at_m: v.segments[e.segment].origin_in_stack_m + e.gimbal_point_m,
            force_b: d * thrust_n,
        });
    }
}

/// The thrust directions last computed for each engine, by their angles: the swing angles
/// are held over a step, so its integration stages (and the kept sum) take them from here
/// instead of computing the same trigonometry again (a twentieth of a rigid-body flight).
#[derive(Debug, Default)]
pub struct DirectionCache(Vec<Option<([f64; 2], Vector3<f64>)>>);

impl Clone for DirectionCache {
    fn clone(&self) -> Self {
        DirectionCache(self.0.clone())
    }

    // Into the buffer already there: an integrator takes a cache every step.
    fn clone_from(&mut self, source: &Self) {
        self.0.clone_from(&source.0);
    }
}

impl DirectionCache {
    /// The direction of engine `i` swung by `angles` (δy, δz, rad), see [`thrust_direction`].
    pub fn of(&mut self, i: usize, angles: [f64; 2]) -> Vector3<f64> {
        if self.0.len() <= i {
            self.0.resize(i + 1, None);
        }
        match self.0[i] {
            Some((a, d)) if a == angles => d,
            _ => {
                let d = thrust_direction(angles[0], angles[1]);
                self.0[i] = Some((angles, d));
                d
            }
        }
    }
}

/// A cache holds no part of the sum's value.
impl PartialEq for DirectionCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Each engine's last curve sample, by its burn time and flight time (`None` inside: the
/// engine gave no thrust there). The curves depend on time alone, and an RK4 step sums twice
/// at each of its two new times (its two middle stages; its last stage and the state at its
/// end): the second sum at a time takes the first one's samples.
#[derive(Debug, Default)]
pub struct CurveCache(Vec<Option<(f64, f64, Option<CurveSample>)>>);

impl CurveCache {
    /// Engine `i`'s sample at burn time `tb` and flight time `t`, s, if kept.
    fn get(&self, i: usize, tb: f64, t: f64) -> Option<Option<CurveSample>> {
        match self.0.get(i) {
            Some(Some((b, at, c))) if *b == tb && *at == t => Some(*c),
            _ => None,
        }
    }

    fn put(&mut self, i: usize, tb: f64, t: f64, c: Option<CurveSample>) {
        if self.0.len() <= i {
            self.0.resize(i + 1, None);
        }
        self.0[i] = Some((tb, t, c));
    }
}

impl Clone for CurveCache {
    fn clone(&self) -> Self {
        CurveCache(self.0.clone())
    }

    // Into the buffer already there, as `DirectionCache`'s.
    fn clone_from(&mut self, source: &Self) {
        self.0.clone_from(&source.0);
    }
}

/// A cache holds no part of the sum's value.
impl PartialEq for CurveCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

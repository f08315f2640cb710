//! Liquid engines: thrust and mass flow from test-stand tables or rated values, throttle,
//! altitude compensation, gimbal geometry.

use std::sync::Arc;

use crate::na::Vector3;
use crate::table::Table1;

/// How an engine's vacuum thrust and mass flow depend on its burn time.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
// Its tables make the one variant larger than the other; an engine type holds one curve,
// behind an `Arc` shared by its engines.
#[allow(clippy::large_enum_variant)]
pub enum ThrustCurve {
    /// Interpolated test data against burn time (s): vacuum thrust (N) and mass flow (kg/s).
    Table {
        /// Vacuum thrust, N.
        thrust_vac_n: Table1,
        /// Mass flow, kg/s.
        mass_flow_kg_s: Table1,
        /// Largest tabulated mass flow, kg/s (defines the fraction of full start).
        max_mass_flow_kg_s: f64,
    },
    /// Rated values with a linear start transient.
    Rated {
        /// Vacuum thrust at full throttle, N.
        thrust_vac_n: f64,
        /// Mass flow at full throttle, kg/s.
        mass_flow_kg_s: f64,
        /// Linear build-up from ignition to full thrust, s.
        start_transient_s: f64,
    },
}

/// Thrust and mass flow of one engine at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EngineOutput {
    /// Thrust along the nozzle axis, N.
    pub thrust_n: f64,
    /// Propellant mass flow, kg/s.
    pub mass_flow_kg_s: f64,
}

/// What an engine type's curve and throttle give at one burn time and flight time, before an
/// engine's own nozzle and scales ([`Engine::output_of`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurveSample {
    /// Throttle k.
    pub throttle: f64,
    /// Vacuum thrust of the curve, N (before the throttle).
    pub thrust_vac_n: f64,
    /// Mass flow of the curve, kg/s (before the throttle).
    pub mass_flow_kg_s: f64,
    /// Fraction f of full flow reached (the start transient).
    pub fraction: f64,
}

/// The fraction of a rated engine's start transient reached `burn_time_s` after ignition.
fn transient_fraction(burn_time_s: f64, start_transient_s: f64) -> f64 {
    if start_transient_s > 0.0 {
        (burn_time_s / start_transient_s).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// An engine mounted on a segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Engine {
    /// Name.
    pub name: String,
    /// Index of its segment.
    pub segment: usize,
    /// Index of the tank that feeds it.
    pub tank: usize,
    /// Thrust data (shared by the engines of one type).
    pub curve: Arc<ThrustCurve>,
    /// Throttle against flight time (fraction of rated thrust), if any (shared likewise).
    pub throttle: Option<Arc<Table1>>,
    /// Nozzle exit area, m².
    pub exit_area_m2: f64,
    /// Gimbal point in the segment frame, m.
    pub gimbal_point_m: Vector3<f64>,
    /// Gimbal limit per axis, rad.
    pub gimbal_limit_rad: f64,
    /// Thrust and mass-flow scale.
    pub thrust_scale: f64,
    /// Specific-impulse scale at the same flow.
    pub isp_scale: f64,
    /// Fixed misalignment (about z, about y), rad.
    pub misalignment_rad: [f64; 2],
    /// Index of the servo that swings it.
    pub servo: Option<usize>,
}

impl Engine {
    /// Output at `burn_time_s` after ignition, flight time `t_s`, ambient pressure `pressure_pa`.
    ///
    /// Thrust follows the reference's rule F = f·(k·F_vac − A_e·p) with f the fraction of the
    /// start transient reached and k the throttle; it never goes negative (a nozzle does not
    /// pull).
    pub fn output(&self, burn_time_s: f64, t_s: f64, pressure_pa: f64) -> EngineOutput {
        self.curve_sample(burn_time_s, t_s)
            .map_or(EngineOutput::default(), |c| self.output_of(&c, pressure_pa))
    }

    /// What this engine's curve and throttle give at `burn_time_s` after ignition, flight
    /// time `t_s` (None before ignition): the same for every engine of its type
    /// ([`Engine::same_curve_as`]), whatever its own scales and nozzle.
    pub fn curve_sample(&self, burn_time_s: f64, t_s: f64) -> Option<CurveSample> {
        if burn_time_s < 0.0 {
            return None;
        }
        let throttle = self.throttle_at(t_s);
        let mass_flow_kg_s = self.curve_flow(burn_time_s);
        let (thrust_vac_n, fraction) = match &*self.curve {
            ThrustCurve::Table {
                thrust_vac_n,
                max_mass_flow_kg_s,
                ..
            } => {
                let fraction = if *max_mass_flow_kg_s > 0.0 {
                    mass_flow_kg_s / max_mass_flow_kg_s
                } else {
                    0.0
                };
                (thrust_vac_n.eval_clamped(burn_time_s), fraction)
            }
            ThrustCurve::Rated {
                thrust_vac_n,
                start_transient_s,
                ..
            } => {
                let f = transient_fraction(burn_time_s, *start_transient_s);
                (f * thrust_vac_n, f)
            }
        };
        Some(CurveSample {
            throttle,
            thrust_vac_n,
            mass_flow_kg_s,
            fraction,
        })
    }

    /// This engine's output from its type's `curve` sample, at ambient pressure
    /// `pressure_pa`: its nozzle and scales applied.
    pub fn output_of(&self, curve: &CurveSample, pressure_pa: f64) -> EngineOutput {
        let CurveSample {
            throttle: k,
            thrust_vac_n: f_vac,
            mass_flow_kg_s: mdot,
            fraction,
        } = *curve;
        let thrust =
            (k * f_vac * self.isp_scale - fraction * self.exit_area_m2 * pressure_pa).max(0.0);
        EngineOutput {
            thrust_n: thrust * self.thrust_scale,
            mass_flow_kg_s: Self::scaled_flow(k, mdot, self.thrust_scale),
        }
    }

    /// The mass flow alone of [`Engine::output`] (the same value to the bit, without the
    /// thrust's lookups), kg/s: what the build's burn-coverage check integrates.
    pub fn mass_flow_kg_s(&self, burn_time_s: f64, t_s: f64) -> f64 {
        if burn_time_s < 0.0 {
            return 0.0;
        }
        Self::scaled_flow(
            self.throttle_at(t_s),
            self.curve_flow(burn_time_s),
            self.thrust_scale,
        )
    }

    /// The curve's mass flow at `burn_time_s` (≥ 0), kg/s, before the throttle and scales.
    fn curve_flow(&self, burn_time_s: f64) -> f64 {
        match &*self.curve {
            ThrustCurve::Table { mass_flow_kg_s, .. } => mass_flow_kg_s.eval_clamped(burn_time_s),
            ThrustCurve::Rated {
                mass_flow_kg_s,
                start_transient_s,
                ..
            } => transient_fraction(burn_time_s, *start_transient_s) * mass_flow_kg_s,
        }
    }

    /// The first flight time more than `margin_s` after `t_s` at which this engine, lit at
    /// `ignited_s`, changes slope: a node of its curve (in burn time) or of its throttle table
    /// (in flight time), s; infinite if there is none.
    pub fn next_node_after(&self, ignited_s: f64, t_s: f64, margin_s: f64) -> f64 {
        let tb = t_s - ignited_s;
        let curve = match &*self.curve {
            ThrustCurve::Table {
                thrust_vac_n,
                mass_flow_kg_s,
                ..
            } => [thrust_vac_n, mass_flow_kg_s]
                .iter()
                .filter_map(|c| c.node_after(tb, margin_s))
                .fold(f64::INFINITY, f64::min),
            ThrustCurve::Rated {
                start_transient_s, ..
            } => [0.0, *start_transient_s]
                .into_iter()
                .find(|&n| n > tb + margin_s)
                .unwrap_or(f64::INFINITY),
        };
        let throttle = self
            .throttle
            .as_ref()
            .and_then(|k| k.node_after(t_s, margin_s))
            .unwrap_or(f64::INFINITY);
        (ignited_s + curve).min(throttle)
    }

    /// The throttle k at flight time `t_s` (1 without a throttle table).
    fn throttle_at(&self, t_s: f64) -> f64 {
        self.throttle.as_ref().map_or(1.0, |t| t.eval_clamped(t_s))
    }

    /// The flow of `mdot` (kg/s) throttled by `k` and scaled.
    fn scaled_flow(k: f64, mdot: f64, thrust_scale: f64) -> f64 {
        k * mdot * thrust_scale
    }

    /// Whether `other` has this engine's curve and throttle (one engine type, shared data
    /// compared by identity): its [`Engine::curve_sample`] is this one's.
    pub fn same_curve_as(&self, other: &Engine) -> bool {
        Arc::ptr_eq(&self.curve, &other.curve)
            && match (&self.throttle, &other.throttle) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }

    /// Whether `other` gives the same output as this engine at the same burn time, flight
    /// time and pressure: the same shared curve and throttle (one engine type), nozzle and
    /// scales. Identical engines (the paper's four boosters, its two core engines) are then
    /// evaluated once. Shared data is compared by identity: changing one engine's curve
    /// (through `Arc::make_mut`) parts it from its twins.
    pub fn same_output_as(&self, other: &Engine) -> bool {
        self.same_curve_as(other)
            && self.exit_area_m2 == other.exit_area_m2
            && self.thrust_scale == other.thrust_scale
            && self.isp_scale == other.isp_scale
    }

    /// Last burn time covered by the thrust table (infinite for rated engines), s.
    pub fn table_end_s(&self) -> f64 {
        match &*self.curve {
            ThrustCurve::Table { thrust_vac_n, .. } => thrust_vac_n.range().1,
            ThrustCurve::Rated { .. } => f64::INFINITY,
        }
    }

    /// The burn time from which the thrust curve gives no more thrust, s: the node after its
    /// last thrust above zero, for a table that ends at zero thrust (a motor's tail-off);
    /// infinite for a table that ends thrusting (held at its last value until the tank runs
    /// dry) and for a rated engine, which burns until its tank is empty.
    pub fn thrust_end_s(&self) -> f64 {
        match &*self.curve {
            ThrustCurve::Table { thrust_vac_n, .. } => {
                let (axis, values) = (thrust_vac_n.axis(), thrust_vac_n.values());
                match values.iter().rposition(|f| *f > 0.0) {
                    Some(k) if k + 1 < values.len() => axis[k + 1],
                    Some(_) => f64::INFINITY,
                    // A table that never thrusts ends at once.
                    None => axis.first().copied().unwrap_or(0.0),
                }
            }
            ThrustCurve::Rated { .. } => f64::INFINITY,
        }
    }

    /// Burn-time nodes of the thrust data, s: between two of them (and after the last) the
    /// curve's thrust and mass flow are linear in burn time (one table gives both).
    pub fn curve_nodes(&self) -> Vec<f64> {
        match &*self.curve {
            ThrustCurve::Table { thrust_vac_n, .. } => thrust_vac_n.axis().to_vec(),
            ThrustCurve::Rated {
                start_transient_s, ..
            } => vec![0.0, *start_transient_s],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Outside;

    fn rated() -> Engine {
        Engine {
            name: "e".into(),
            segment: 0,
            tank: 0,
            curve: Arc::new(ThrustCurve::Rated {
                thrust_vac_n: 964975.38,
                mass_flow_kg_s: 287.719,
                start_transient_s: 1.0,
            }),
            throttle: Some(Arc::new(
                Table1::new("k", vec![65.0, 79.666], vec![0.49169, 1.0], Outside::Clamp).unwrap(),
            )),
            exit_area_m2: 0.9524,
            gimbal_point_m: Vector3::zeros(),
            gimbal_limit_rad: 0.07,
            thrust_scale: 1.0,
            isp_scale: 1.0,
            misalignment_rad: [0.0; 2],
            servo: None,
        }
    }

    #[test]
    fn the_next_node_is_the_transients_end_or_the_throttles_node_in_flight_time() {
        // Lit at 64 s: the 1 s start transient ends at 65 s (burn time 1 s), and the throttle
        // table's nodes are at flight times 65 s and 79.666 s.
        let e = rated();
        assert_eq!(e.next_node_after(64.0, 63.5, 1e-9), 64.0);
        assert_eq!(e.next_node_after(64.0, 64.2, 1e-9), 65.0);
        assert_eq!(e.next_node_after(64.0, 65.0, 1e-9), 79.666);
        assert_eq!(e.next_node_after(64.0, 80.0, 1e-9), f64::INFINITY);
        // A tabulated curve: its nodes in burn time, shifted by the ignition.
        let mut t = rated();
        t.throttle = None;
        t.curve = Arc::new(ThrustCurve::Table {
            thrust_vac_n: Table1::new(
                "f",
                vec![0.0, 0.5, 2.0],
                vec![0.0, 1e5, 1e5],
                Outside::Clamp,
            )
            .unwrap(),
            mass_flow_kg_s: Table1::new(
                "m",
                vec![0.0, 0.5, 2.0],
                vec![0.0, 30.0, 30.0],
                Outside::Clamp,
            )
            .unwrap(),
            max_mass_flow_kg_s: 30.0,
        });
        assert_eq!(t.next_node_after(-1.0, -1.0, 1e-9), -0.5);
        assert_eq!(t.next_node_after(-1.0, 0.2, 1e-9), 1.0);
        assert_eq!(t.next_node_after(-1.0, 1.0, 1e-9), f64::INFINITY);
    }

    #[test]
    fn the_flow_alone_is_the_outputs_flow_to_the_bit() {
        // Rated (start transient, throttle table) and tabulated curves, dispersed scales,
        // before ignition and past the table's end.
        let mut table = rated();
        table.curve = Arc::new(ThrustCurve::Table {
            thrust_vac_n: Table1::new(
                "f",
                vec![0.0, 1.0, 60.0],
                vec![0.0, 2e6, 1.8e6],
                Outside::Clamp,
            )
            .unwrap(),
            mass_flow_kg_s: Table1::new(
                "m",
                vec![0.0, 1.0, 60.0],
                vec![0.0, 700.0, 650.0],
                Outside::Clamp,
            )
            .unwrap(),
            max_mass_flow_kg_s: 700.0,
        });
        for mut e in [rated(), table] {
            e.thrust_scale = 1.0123;
            e.isp_scale = 0.997;
            for tb in [-1.0, 0.0, 0.37, 1.0, 12.5, 59.99, 75.0] {
                for t in [0.0, 66.0, 72.3, 90.0] {
                    assert_eq!(e.mass_flow_kg_s(tb, t), e.output(tb, t, 3e4).mass_flow_kg_s);
                }
            }
        }
    }

    #[test]
    fn rated_engine_follows_the_reference_rule() {
        let e = rated();
        // Half-way through the start transient at 65.5 s: f = 0.5, k from the throttle table.
        let k = 0.49169 + (1.0 - 0.49169) * 0.5 / 14.666;
        let out = e.output(0.5, 65.5, 1000.0);
        let expected = 0.5 * (k * 964975.38 - 0.9524 * 1000.0);
        assert!(
            (out.thrust_n - expected).abs() < 1e-6,
            "{} vs {expected}",
            out.thrust_n
        );
        assert!((out.mass_flow_kg_s - 0.5 * k * 287.719).abs() < 1e-9);
        assert_eq!(e.output(-0.1, 64.9, 0.0), EngineOutput::default());
    }

    #[test]
    fn sea_level_thrust_of_the_stage1_engine() {
        // T_vac − A_e p_SL = 1 033 095 N for the reference stage-1 engine.
        let mut e = rated();
        e.curve = Arc::new(ThrustCurve::Rated {
            thrust_vac_n: 1107447.4605391521,
            mass_flow_kg_s: 333.6585,
            start_transient_s: 0.0,
        });
        e.throttle = None;
        e.exit_area_m2 = 0.733798246417672;
        let out = e.output(10.0, 10.0, 101325.0);
        assert!((out.thrust_n - 1033095.3532208815).abs() < 1e-6);
    }

    #[test]
    fn isp_scale_changes_thrust_not_flow() {
        let mut e = rated();
        let a = e.output(5.0, 90.0, 0.0);
        e.isp_scale = 0.99;
        let b = e.output(5.0, 90.0, 0.0);
        assert!((b.thrust_n / a.thrust_n - 0.99).abs() < 1e-12);
        assert_eq!(a.mass_flow_kg_s, b.mass_flow_kg_s);
    }
}

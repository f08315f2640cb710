//! The declared attitude control: each channel's scheduled gains, and the rules a control
//! allocation's matrix must meet. The laws that use them are the flight software's
//! (`crate::fsw::control`).

use crate::error::InputError;
use crate::table::{CsvTable, Outside, Table1};

/// Scheduled gains of one channel: a0(t) in rad/rad and a1(t) in rad per rad/s, each linear
/// between its time nodes and held at the end values outside them.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChannelGains {
    a0: Table1,
    a1: Table1,
}

impl ChannelGains {
    /// Gains from time nodes (strictly increasing, finite) and the values of a0 and a1 there.
    pub fn new(times_s: Vec<f64>, a0: Vec<f64>, a1_s: Vec<f64>) -> Result<Self, InputError> {
        Ok(Self {
            a0: Table1::new("control gains a0", times_s.clone(), a0, Outside::Clamp)?,
            a1: Table1::new("control gains a1", times_s, a1_s, Outside::Clamp)?,
        })
    }

    /// Gains from two tables against time. They are always evaluated with their end values
    /// held outside the axis, whatever the tables' own [`Outside`].
    pub fn from_tables(a0: Table1, a1: Table1) -> Self {
        Self { a0, a1 }
    }

    /// Constant gains.
    pub fn constant(a0: f64, a1_s: f64) -> Self {
        Self {
            a0: Table1::constant("control gains a0", a0),
            a1: Table1::constant("control gains a1", a1_s),
        }
    }

    /// (a0, a1) at time `t` (linear interpolation, held outside the nodes).
    pub fn at(&self, t: f64) -> (f64, f64) {
        (self.a0.eval_clamped(t), self.a1.eval_clamped(t))
    }
}

/// The three channels' gains from the declared gain CSV (`ControlSpec::gains`), whose columns
/// are `time_s,a0_pitch,a1_pitch_s,a0_yaw,a1_yaw_s,a0_roll,a1_roll_s`.
pub fn gains_from_csv(table: &CsvTable) -> Result<[ChannelGains; 3], InputError> {
    let channel = |name: &str| -> Result<ChannelGains, InputError> {
        Ok(ChannelGains::from_tables(
            table.table1("time_s", &format!("a0_{name}"), Outside::Clamp)?,
            table.table1("time_s", &format!("a1_{name}_s"), Outside::Clamp)?,
        ))
    };
    Ok([channel("pitch")?, channel("yaw")?, channel("roll")?])
}

/// Whether an allocation of `engines` by `matrix` (two rows per engine, δy then δz; columns
/// pitch, yaw, roll) with the gimbal limits `limits_rad` (one per engine) can be flown:
/// shapes, finiteness, repeated engines, limits ≥ 0. The message says what is wrong.
pub fn check_allocation(
    engines: &[usize],
    matrix: &[[f64; 3]],
    limits_rad: &[f64],
) -> Result<(), String> {
    let n = engines.len();
    if n == 0 {
        return Err("an allocation needs at least one engine".to_string());
    }
    if matrix.len() != 2 * n {
        return Err(format!(
            "the allocation matrix needs 2 rows per engine (δy then δz) for {n} engine(s), \
                 i.e. {} rows; it has {}",
            2 * n,
            matrix.len()
        ));
    }
    if limits_rad.len() != n {
        return Err(format!(
            "the allocation needs one gimbal limit per engine ({n}); it has {}",
            limits_rad.len()
        ));
    }
    for (k, e) in engines.iter().enumerate() {
        if engines[..k].contains(e) {
            return Err(format!("engine {e} is listed twice in the allocation"));
        }
    }
    for (r, row) in matrix.iter().enumerate() {
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "allocation matrix row {} ({} of engine {}), column {} ({}) is not finite: {}",
                r + 1,
                if r % 2 == 0 { "δy" } else { "δz" },
                engines[r / 2],
                c + 1,
                ["pitch", "yaw", "roll"][c],
                row[c]
            ));
        }
    }
    for (k, l) in limits_rad.iter().enumerate() {
        if !(*l >= 0.0) {
            return Err(format!(
                "the gimbal limit of engine {} must be >= 0 rad (got {l})",
                engines[k]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_interpolate_linearly_and_hold_outside_the_nodes() {
        let g = ChannelGains::new(
            vec![0.0, 10.0, 20.0, 30.0],
            vec![1.0, 3.0, 3.0, 0.0],
            vec![0.5, 0.1, 0.2, 0.2],
        )
        .unwrap();
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-15 && (a.1 - b.1).abs() < 1e-15;
        assert_eq!(g.at(0.0), (1.0, 0.5));
        assert!(close(g.at(2.5), (1.5, 0.4)));
        assert!(close(g.at(15.0), (3.0, 0.15)));
        assert!(close(g.at(25.0), (1.5, 0.2)));
        assert_eq!(g.at(-3.0), (1.0, 0.5));
        assert_eq!(g.at(1e6), (0.0, 0.2));
        assert_eq!(ChannelGains::constant(2.0, 0.3).at(-7.0), (2.0, 0.3));
        // Bad nodes are refused with a message.
        let e = ChannelGains::new(vec![0.0, 1.0], vec![1.0], vec![1.0, 1.0]).unwrap_err();
        assert!(e.message.contains("as many values"), "{e}");
        let e = ChannelGains::new(vec![0.0, 0.0], vec![1.0, 1.0], vec![1.0, 1.0]).unwrap_err();
        assert!(e.message.contains("increase strictly"), "{e}");
    }

    #[test]
    fn gains_read_from_the_declared_csv_columns() {
        let csv = CsvTable::parse(
            "gains.csv",
            "time_s,a0_pitch,a1_pitch_s,a0_yaw,a1_yaw_s,a0_roll,a1_roll_s\n\
             0,1,0.1,2,0.2,3,0.3\n10,2,0.3,4,0.6,6,0.9\n",
        )
        .unwrap();
        let [p, y, r] = gains_from_csv(&csv).unwrap();
        // Halfway: the mean of the two rows.
        let mid = [p.at(5.0), y.at(5.0), r.at(5.0)];
        let want = [(1.5, 0.2), (3.0, 0.4), (4.5, 0.6)];
        for (m, w) in mid.iter().zip(want) {
            assert!(
                (m.0 - w.0).abs() < 1e-15 && (m.1 - w.1).abs() < 1e-15,
                "{m:?}"
            );
        }
        let bad = CsvTable::parse("gains.csv", "time_s,a0_pitch\n0,1\n").unwrap();
        let e = gains_from_csv(&bad).unwrap_err();
        assert!(e.message.contains("a1_pitch_s"), "{e}");
    }
}

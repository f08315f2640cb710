//! Resolution and validation of the avionics declarations: IMUs, servos and the flight
//! computer (control gains, allocations, reaction control, cut-off gains).

use super::{Ctx, v3};
use crate::model::CutoffGains;
use crate::model::control::{check_allocation, gains_from_csv};
use crate::model::schema::{NoiseKind, VehicleFile};
use crate::model::vehicle::{AllocationDecl, ComputerDecl, ImuDecl, LateralDecl, RcsDecl};
use crate::parts::Engine;
use crate::parts::imu::{ImuErrors, Noise};
use crate::parts::servo::ServoParams;

/// The IMUs in declaration order.
pub(super) fn imus(cx: &mut Ctx, f: &VehicleFile, seg_names: &[String]) -> Vec<ImuDecl> {
    let mut out = Vec::new();
    for (name, sp) in &f.sensors {
        let key = format!("sensors.{name}");
        let segment = cx.lookup(&format!("{key}.segment"), &sp.segment, "segment", seg_names);
        for (k, v) in [
            ("accel_noise_m_s_sqrt_s", sp.accel_noise_m_s_sqrt_s),
            (
                "accel_bias_walk_m_s2_sqrt_s",
                sp.accel_bias_walk_m_s2_sqrt_s,
            ),
            ("accel_quantum_m_s", sp.accel_quantum_m_s),
            ("gyro_noise_rad_sqrt_s", sp.gyro_noise_rad_sqrt_s),
            (
                "gyro_bias_walk_rad_s_sqrt_s",
                sp.gyro_bias_walk_rad_s_sqrt_s,
            ),
            ("gyro_quantum_rad", sp.gyro_quantum_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                cx.err(
                    &format!("{key}.{k}"),
                    format!("must be zero or positive (got {v})"),
                );
            }
        }
        for (k, v) in [
            ("at_m", sp.at_m),
            ("accel_bias_m_s2", sp.accel_bias_m_s2),
            ("accel_scale_ppm", sp.accel_scale_ppm),
            ("accel_misalignment_rad", sp.accel_misalignment_rad),
            ("gyro_bias_rad_s", sp.gyro_bias_rad_s),
            ("gyro_scale_ppm", sp.gyro_scale_ppm),
            ("gyro_misalignment_rad", sp.gyro_misalignment_rad),
            ("alignment_error_rad", sp.alignment_error_rad),
        ] {
            if v.iter().any(|x| !x.is_finite()) {
                cx.err(
                    &format!("{key}.{k}"),
                    format!("must be finite numbers (got {v:?})"),
                );
            }
        }
        let errors = ImuErrors {
            noise: match sp.noise {
                NoiseKind::Uniform => Noise::Uniform,
                NoiseKind::Gaussian => Noise::Gaussian,
            },
            accel_bias_m_s2: v3(sp.accel_bias_m_s2),
            accel_scale_ppm: v3(sp.accel_scale_ppm),
            accel_misalignment_rad: v3(sp.accel_misalignment_rad),
            accel_noise_m_s_sqrt_s: sp.accel_noise_m_s_sqrt_s,
            accel_bias_walk_m_s2_sqrt_s: sp.accel_bias_walk_m_s2_sqrt_s,
            accel_quantum_m_s: sp.accel_quantum_m_s,
            gyro_bias_rad_s: v3(sp.gyro_bias_rad_s),
            gyro_scale_ppm: v3(sp.gyro_scale_ppm),
            gyro_misalignment_rad: v3(sp.gyro_misalignment_rad),
            gyro_noise_rad_sqrt_s: sp.gyro_noise_rad_sqrt_s,
            gyro_bias_walk_rad_s_sqrt_s: sp.gyro_bias_walk_rad_s_sqrt_s,
            gyro_quantum_rad: sp.gyro_quantum_rad,
        };
        out.push(ImuDecl {
            name: name.clone(),
            segment: segment.unwrap_or(0),
            at_m: v3(sp.at_m),
            errors,
            alignment_error_rad: v3(sp.alignment_error_rad),
        });
    }
    out
}

/// The servos in declaration order (engines refer to them by this index).
pub(super) fn servos(cx: &mut Ctx, f: &VehicleFile) -> Vec<ServoParams> {
    f.servos
        .iter()
        .map(|(name, sv)| {
            let p = ServoParams {
                natural_frequency_rad_s: sv.natural_frequency_rad_s,
                damping: sv.damping,
                rate_limit_rad_s: sv.rate_limit_deg_s.to_radians(),
                limit_rad: sv.limit_deg.to_radians(),
            };
            if let Err(m) = p.validate() {
                cx.err(&format!("servos.{name}"), m);
            }
            p
        })
        .collect()
}

/// The flight computer.
pub(super) fn computer(
    cx: &mut Ctx,
    f: &VehicleFile,
    engines: &[Engine],
    engine_names: &[String],
    imu_names: &[String],
) -> Option<ComputerDecl> {
    let c = f.computer.as_ref()?;
    let imu = c
        .imu
        .as_ref()
        .and_then(|n| cx.lookup("computer.imu", n, "sensor", imu_names));
    let (gains, filter_tau_s) = match &c.control {
        Some(ctl) => {
            let key = "computer.control.gains";
            let g = cx
                .table(key, &ctl.gains)
                .and_then(|t| match gains_from_csv(&t) {
                    Ok(g) => Some(g),
                    Err(e) => {
                        cx.errors.push(e);
                        None
                    }
                });
            if !(ctl.filter_tau_s.is_finite() && ctl.filter_tau_s >= 0.0) {
                cx.err(
                    "computer.control.filter_tau_s",
                    format!("must be zero or positive (got {})", ctl.filter_tau_s),
                );
            }
            (g, ctl.filter_tau_s.max(0.0))
        }
        None => (None, 0.0),
    };
    let mut allocations = Vec::new();
    for (name, a) in &c.allocation {
        let key = format!("computer.allocation.{name}");
        let idx: Vec<usize> = a
            .engines
            .iter()
            .filter_map(|e| cx.lookup(&format!("{key}.engines"), e, "engine", engine_names))
            .collect();
        // An engine that could not be built (its own error is reported) has a name but no
        // entry among the built engines: its allocation cannot be checked.
        let limits: Option<Vec<f64>> = idx
            .iter()
            .map(|&i| engines.get(i).map(|e| e.gimbal_limit_rad))
            .collect();
        if idx.len() == a.engines.len()
            && let Some(limits) = limits
        {
            if let Err(m) = check_allocation(&idx, &a.matrix, &limits) {
                cx.err(&format!("{key}.matrix"), m);
            }
            if a.matrix.iter().flatten().any(|x| !x.is_finite()) {
                cx.err(&format!("{key}.matrix"), "must be finite numbers");
            }
        }
        allocations.push(AllocationDecl::new(name.clone(), idx, a.matrix.clone()));
    }
    let rcs = c.rcs.as_ref().map(|r| {
        for (k, v) in [
            ("kp_n_m_per_rad", r.kp_n_m_per_rad),
            ("kd_n_m_s_per_rad", r.kd_n_m_s_per_rad),
            ("max_torque_n_m", r.max_torque_n_m),
        ] {
            if v.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                cx.err(
                    &format!("computer.rcs.{k}"),
                    format!("must be zero or positive (got {v:?})"),
                );
            }
        }
        RcsDecl {
            kp: v3(r.kp_n_m_per_rad),
            kd: v3(r.kd_n_m_s_per_rad),
            max_torque: v3(r.max_torque_n_m),
        }
    });
    let g = &c.guidance;
    if let Some(t) = g.nominal_cutoff_s
        && !t.is_finite()
    {
        cx.err(
            "computer.guidance.nominal_cutoff_s",
            format!("must be a finite time (got {t})"),
        );
    }
    let cutoff = g.cutoff_gains.as_ref().and_then(|file| {
        let key = "computer.guidance.cutoff_gains";
        let t = cx.table(key, file)?;
        let cols = [
            "k_x",
            "k_y",
            "k_z",
            "k_vx_s",
            "k_vy_s",
            "k_vz_s",
            "j_nominal_m",
            "t_nominal_s",
            "h_x",
            "h_y",
            "h_z",
            "h_vx_s",
            "h_vy_s",
            "h_vz_s",
            "h_nominal_m",
        ];
        let mut vals = [0.0; 15];
        for (i, col) in cols.iter().enumerate() {
            match t.column(col) {
                Ok(c) if c.len() == 1 => vals[i] = c[0],
                Ok(c) => {
                    cx.errors.push(
                        crate::error::InputError::new(
                            &t.file,
                            format!("holds one row of gains (found {})", c.len()),
                        )
                        .with_key(*col),
                    );
                    return None;
                }
                Err(e) => {
                    cx.errors.push(e);
                    return None;
                }
            }
        }
        Some(CutoffGains {
            k: [vals[0], vals[1], vals[2], vals[3], vals[4], vals[5]],
            j_nominal: vals[6],
            t_nominal_s: vals[7],
            h: [vals[8], vals[9], vals[10], vals[11], vals[12], vals[13]],
            h_nominal: vals[14],
        })
    });
    let lateral_nominal = match (&g.lateral_gains, &g.lateral_nominal) {
        (Some(_), Some(file)) => cx.table1(
            "computer.guidance.lateral_nominal",
            file,
            "time_s",
            "crossrange_m",
            crate::table::Outside::Clamp,
        ),
        (Some(_), None) => {
            cx.err(
                "computer.guidance.lateral_gains",
                "lateral guidance needs `lateral_nominal`, the nominal cross-range table (written by `rocketsim guidance design`)",
            );
            None
        }
        _ => None,
    };
    let lateral = g.lateral_gains.and_then(|k| {
        if k.iter().any(|x| !x.is_finite()) {
            cx.err("computer.guidance.lateral_gains", format!("must be finite numbers (got {k:?})"));
        }
        if g.cutoff_gains.is_none() {
            cx.err(
                "computer.guidance.lateral_gains",
                "lateral guidance steers on the cross-range gains of `cutoff_gains` (write them with `rocketsim guidance design`)",
            );
        }
        if !(g.lateral_limit_deg.is_finite() && g.lateral_limit_deg > 0.0 && g.lateral_limit_deg <= 30.0) {
            cx.err(
                "computer.guidance.lateral_limit_deg",
                format!("must be within (0, 30] degrees (got {})", g.lateral_limit_deg),
            );
        }
        Some(LateralDecl {
            gains: k,
            from_s: g.lateral_from_s.unwrap_or(f64::NEG_INFINITY),
            limit_rad: g.lateral_limit_deg.to_radians(),
            nominal: lateral_nominal.clone()?,
        })
    });
    Some(ComputerDecl {
        cycle_s: c.cycle_s,
        imu,
        gains,
        filter_tau_s,
        allocations,
        rcs,
        cutoff,
        nominal_cutoff_s: g
            .nominal_cutoff_s
            .or(cutoff.as_ref().map(|c| c.t_nominal_s)),
        lateral,
    })
}

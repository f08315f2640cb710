//! Resolution and validation of where, when and in what world the flight starts: the initial
//! state, the Earth and its environment, and the settings of the run.

use super::{Ctx, v3};
use crate::env::launch_rail::LaunchRail;
use crate::env::{Atmosphere, Environment, Epoch, Geodetic, GravityModel, Wind};
use crate::model::schema::{
    AtmosphereSpec, EarthShape, GravitySpec, InitialKind, InitialSpec, RailSpec, VehicleFile,
};
use crate::model::vehicle::{Initial, SimSettings};
use crate::table::Outside;

/// The environment (Earth, gravity, atmosphere, wind, seen from the site) and the initial state.
pub(super) fn environment(cx: &mut Ctx, f: &VehicleFile) -> (Environment, Initial) {
    let init = &f.initial;
    if !(-90.0..=90.0).contains(&init.latitude_deg) {
        cx.err(
            "initial.latitude_deg",
            format!(
                "must be within [-90, 90] degrees (got {})",
                init.latitude_deg
            ),
        );
    }
    if !(-360.0..=360.0).contains(&init.longitude_deg) {
        cx.err(
            "initial.longitude_deg",
            format!(
                "must be within [-360, 360] degrees (got {})",
                init.longitude_deg
            ),
        );
    }
    cx.finite("initial.altitude_m", &[init.altitude_m]);
    let azimuth_deg = launch_azimuth_deg(init);
    cx.finite("initial.azimuth_deg", &[azimuth_deg]);
    let epoch = match Epoch::parse(&init.epoch) {
        Ok(e) => e,
        Err(e) => {
            cx.err(
                "initial.epoch",
                format!("{e} (expected `YYYY-MM-DD HH:MM:SS`, UTC)"),
            );
            Epoch::parse("2000-01-01 12:00:00").unwrap_or_else(|_| unreachable_epoch())
        }
    };
    match init.kind {
        InitialKind::LaunchSite => {
            for (key, set) in [
                ("initial.velocity_ned_m_s", init.velocity_ned_m_s.is_some()),
                ("initial.attitude_ned_deg", init.attitude_ned_deg.is_some()),
                ("initial.body_rates_rad_s", init.body_rates_rad_s.is_some()),
            ] {
                if set {
                    cx.err(key, "only for `kind = \"free\"`: a launch-site start is at rest on the pad, pitch 90°");
                }
            }
        }
        InitialKind::Free => {
            if init.hold_down {
                cx.err(
                    "initial.hold_down",
                    "a free initial state cannot be held down (use `kind = \"launch-site\"`)",
                );
            }
            for (key, v) in [
                ("initial.velocity_ned_m_s", init.velocity_ned_m_s),
                ("initial.attitude_ned_deg", init.attitude_ned_deg),
                ("initial.body_rates_rad_s", init.body_rates_rad_s),
            ] {
                if let Some(v) = v {
                    cx.finite(key, &v);
                }
            }
        }
    }
    let site = Geodetic::from_deg(init.latitude_deg, init.longitude_deg, init.altitude_m);
    let env_spec = &f.environment;
    if env_spec.earth == EarthShape::Flat && env_spec.rotation {
        cx.err(
            "environment.rotation",
            "a flat Earth does not rotate: set `rotation = false`",
        );
    }
    if env_spec.earth == EarthShape::Flat
        && !matches!(env_spec.gravity, GravitySpec::Constant | GravitySpec::None)
    {
        cx.err(
            "environment.gravity",
            "a flat Earth takes `gravity = \"constant\"` or `\"none\"`",
        );
    }
    let gravity = match env_spec.gravity {
        GravitySpec::J2 => GravityModel::wgs84_j2(),
        GravitySpec::PointMass => GravityModel::PointMass {
            mu: crate::env::constants::MU_EARTH_M3_S2,
        },
        GravitySpec::Constant => GravityModel::Constant {
            g: crate::env::constants::G0_M_S2,
        },
        GravitySpec::None => GravityModel::Constant { g: 0.0 },
    };
    let atmosphere = match env_spec.atmosphere {
        AtmosphereSpec::Us76 => Atmosphere::Us76,
        AtmosphereSpec::None => Atmosphere::Vacuum,
    };
    let wind = match &env_spec.wind {
        None => Wind::None,
        Some(w) => match (w.speed_m_s, w.from_deg, &w.profile) {
            (Some(s), Some(d), None) => {
                cx.finite("environment.wind.speed_m_s", &[s, d]);
                Wind::from_speed_direction(s, d)
            }
            (None, None, Some(p)) => {
                let p = p.clone();
                match cx.table("environment.wind.profile", &p) {
                    Some(t) => {
                        let cols = (
                            t.column("alt_m"),
                            t.column("north_m_s"),
                            t.column("east_m_s"),
                        );
                        match cols {
                            (Ok(a), Ok(n), Ok(e)) => {
                                if let Err(e) = t.table1("alt_m", "north_m_s", Outside::Clamp) {
                                    cx.errors.push(e);
                                }
                                Wind::Profile {
                                    alt_m: a.to_vec(),
                                    north_m_s: n.to_vec(),
                                    east_m_s: e.to_vec(),
                                }
                            }
                            (a, n, e) => {
                                for r in [a.err(), n.err(), e.err()].into_iter().flatten() {
                                    cx.errors.push(r);
                                }
                                Wind::None
                            }
                        }
                    }
                    None => Wind::None,
                }
            }
            _ => {
                cx.err(
                    "environment.wind",
                    "declare either `speed_m_s` and `from_deg` (a constant wind) or `profile` (a table), not both",
                );
                Wind::None
            }
        },
    };
    let mut environment = Environment::new(
        env_spec.earth,
        site,
        azimuth_deg.to_radians(),
        epoch,
        env_spec.rotation,
        gravity,
        atmosphere,
        wind,
    );
    if let Some(radius) = env_spec.radius_m {
        if env_spec.earth != EarthShape::Spherical {
            cx.err(
                "environment.radius_m",
                "only a `spherical` Earth takes a radius (the WGS84 ellipsoid and the flat Earth have their own)",
            );
        } else if !(radius.is_finite() && radius > 0.0) {
            cx.err(
                "environment.radius_m",
                format!("must be a positive radius in metres (got {radius})"),
            );
        } else {
            environment = environment.with_sphere_radius(radius);
        }
    }
    let initial = Initial {
        rail: None,
        kind: init.kind,
        site,
        azimuth_rad: azimuth_deg.to_radians(),
        epoch,
        hold_down: init.hold_down,
        velocity_ned_m_s: v3(init.velocity_ned_m_s.unwrap_or([0.0; 3])),
        attitude_ned_rad: init
            .attitude_ned_deg
            .map(|a| [a[0].to_radians(), a[1].to_radians(), a[2].to_radians()]),
        body_rates_rad_s: v3(init.body_rates_rad_s.unwrap_or([0.0; 3])),
        ground_alt_m: init.ground_altitude_m.unwrap_or(match init.kind {
            InitialKind::LaunchSite => site.alt_m,
            InitialKind::Free => 0.0,
        }),
    };
    if let Some(g) = init.ground_altitude_m {
        cx.finite("initial.ground_altitude_m", &[g]);
    }
    let initial = Initial {
        rail: init.rail.as_ref().and_then(|r| rail(cx, init, r)),
        ..initial
    };
    (environment, initial)
}

/// The launch azimuth, degrees from north toward east: declared, or else a free state's
/// heading, so that the launch frame's x axis (downrange) points where the vehicle goes (a
/// free start toward the east otherwise flew "downrange" along z): the yaw of its declared
/// attitude, else the heading of its horizontal velocity; 0 (north) without either, and at a
/// launch site.
pub(super) fn launch_azimuth_deg(init: &InitialSpec) -> f64 {
    if let Some(a) = init.azimuth_deg {
        return a;
    }
    if init.kind != InitialKind::Free {
        return 0.0;
    }
    if let Some([yaw, _, _]) = init.attitude_ned_deg {
        return yaw;
    }
    match init.velocity_ned_m_s {
        Some([n, e, _]) if n != 0.0 || e != 0.0 => e.atan2(n).to_degrees(),
        _ => 0.0,
    }
}

/// The launch rail of `[initial.rail]`, checked.
fn rail(cx: &mut Ctx, init: &InitialSpec, r: &RailSpec) -> Option<LaunchRail> {
    let before = cx.errors.len();
    if init.kind != InitialKind::LaunchSite {
        cx.err(
            "initial.rail",
            "a rail stands at a launch site: only for `kind = \"launch-site\"`",
        );
    }
    if !(r.length_m.is_finite() && r.length_m > 0.0) {
        cx.err(
            "initial.rail.length_m",
            format!("must be a positive length in metres (got {})", r.length_m),
        );
    }
    if !(r.elevation_deg.is_finite() && r.elevation_deg > 0.0 && r.elevation_deg <= 90.0) {
        cx.err(
            "initial.rail.elevation_deg",
            format!(
                "must be above the horizon and at most vertical: 0 < elevation ≤ 90 degrees (got {})",
                r.elevation_deg
            ),
        );
    }
    let azimuth_deg = launch_azimuth_deg(init);
    let heading = r.heading_deg.unwrap_or(azimuth_deg);
    cx.finite("initial.rail.heading_deg", &[heading]);
    (cx.errors.len() == before).then(|| {
        LaunchRail::new(
            r.length_m,
            r.elevation_deg.to_radians(),
            heading.to_radians(),
            azimuth_deg.to_radians(),
        )
    })
}

/// The run's settings and envelope limits. The computer's cycle is checked here because it
/// must be a whole multiple of the physics step.
pub(super) fn simulation(cx: &mut Ctx, f: &VehicleFile) -> SimSettings {
    let s = &f.simulation;
    cx.positive("simulation.dt_s", s.dt_s);
    cx.finite("simulation.start_s", &[s.start_s]);
    if !(s.end_s > s.start_s && s.end_s.is_finite()) {
        cx.err(
            "simulation.end_s",
            format!("must come after start_s = {} (got {})", s.start_s, s.end_s),
        );
    }
    let multiple = |x: f64, dt: f64| {
        dt > 0.0 && x > 0.0 && ((x / dt) - (x / dt).round()).abs() < 1e-6 && (x / dt).round() >= 1.0
    };
    if !multiple(s.record_interval_s, s.dt_s) {
        cx.err(
            "simulation.record_interval_s",
            format!(
                "must be a positive whole multiple of dt_s = {} (got {})",
                s.dt_s, s.record_interval_s
            ),
        );
    }
    let cycle = f.computer.as_ref().map_or(0.02, |c| c.cycle_s);
    if f.computer.is_some() && !multiple(cycle, s.dt_s) {
        cx.err(
            "computer.cycle_s",
            format!(
                "must be a positive whole multiple of simulation.dt_s = {} (got {cycle})",
                s.dt_s
            ),
        );
    }
    for (i, t) in s.characterized_s.iter().enumerate() {
        if !t.is_finite() {
            cx.err(
                &format!("simulation.characterized_s[{i}]"),
                "must be a finite time",
            );
        }
    }
    let sim = SimSettings {
        dt_s: s.dt_s,
        start_s: s.start_s,
        end_s: s.end_s,
        record_interval_s: s.record_interval_s,
        characterized_s: s.characterized_s.clone(),
        computer_cycle_s: cycle,
        max_alpha: None,
        max_rate_rad_s: None,
    };
    let mut sim = sim;
    if let Some(l) = &f.limits {
        if let Some(a) = l.max_alpha_deg {
            cx.positive("limits.max_alpha_deg", a);
            let q = l.alpha_above_q_pa.unwrap_or(1000.0);
            if !(q.is_finite() && q >= 0.0) {
                cx.err(
                    "limits.alpha_above_q_pa",
                    format!("must be a finite number >= 0, Pa (got {q})"),
                );
            }
            sim.max_alpha = Some((a.to_radians(), q));
        } else if l.alpha_above_q_pa.is_some() {
            cx.err("limits.alpha_above_q_pa", "belongs with `max_alpha_deg`");
        }
        if let Some(r) = l.max_rate_deg_s {
            cx.positive("limits.max_rate_deg_s", r);
            sim.max_rate_rad_s = Some(r.to_radians());
        }
    }
    sim
}

fn unreachable_epoch() -> Epoch {
    // The literal above always parses; this keeps the loader panic-free all the same.
    Epoch::from_calendar(2000, 1, 1, 12, 0, 0.0).unwrap_or_else(|_| std::process::abort())
}

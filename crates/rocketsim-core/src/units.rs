//! Units as names state them: every column and declared key ends in its unit.

/// The unit a name's suffix states (`alt_m` → m, `vx_m_s` → m/s, `dry_inertia_kg_m2` →
/// kg.m2, `max_rate_deg_s` → deg/s, `kp_n_m_per_rad` → N.m/rad, `accel_noise_m_s_sqrt_s` →
/// m/s/√s), the convention of every column and declared key; `None` for a name without one.
///
/// One rule for every name: the longest suffix of the table below that the name ends with.
/// Compound units are whole suffixes (`_deg_s`, `_n_m_per_rad`, `_m_s_sqrt_s`), so that a
/// rate is never read as its last word (`max_rate_deg_s` was "s").
pub fn unit_of(name: &str) -> Option<&'static str> {
    // Longest suffix first: `_kg_m2` before `_m2`, `_m_s` before `_s`, `_deg_s` before `_s`,
    // `_n_m_per_rad` before `_per_rad`.
    const SUFFIXES: [(&str, &str); 30] = [
        ("_n_m_s_per_rad", "N.m.s/rad"),
        ("_rad_s_sqrt_s", "rad/s/√s"),
        ("_m_s2_sqrt_s", "m/s2/√s"),
        ("_n_m_per_rad", "N.m/rad"),
        ("_m_s_sqrt_s", "m/s/√s"),
        ("_rad_sqrt_s", "rad/√s"),
        ("_per_rad2", "1/rad2"),
        ("_per_rad", "1/rad"),
        ("_kg_m2", "kg.m2"),
        ("_kg_m3", "kg/m3"),
        ("_deg_s", "deg/s"),
        ("_rad_s", "rad/s"),
        ("_kg_s", "kg/s"),
        ("_j_kg", "J/kg"),
        ("_m_s2", "m/s2"),
        ("_m_s", "m/s"),
        ("_n_m", "N.m"),
        ("_ppm", "ppm"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_pa", "Pa"),
        ("_m2", "m2"),
        ("_m3", "m3"),
        ("_hz", "Hz"),
        // A serial line's rate, the key named by its unit.
        ("baud", "bit/s"),
        ("_us", "us"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    SUFFIXES
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::unit_of;

    #[test]
    fn compound_suffixes_are_read_whole() {
        // The units `rocketsim keys` printed wrong before: each read from its last word.
        for (name, unit) in [
            ("max_rate_deg_s", "deg/s"),
            ("rate_limit_deg_s", "deg/s"),
            ("max_torque_n_m", "N.m"),
            ("kp_n_m_per_rad", "N.m/rad"),
            ("kd_n_m_s_per_rad", "N.m.s/rad"),
            ("accel_noise_m_s_sqrt_s", "m/s/√s"),
            ("gyro_noise_rad_sqrt_s", "rad/√s"),
            ("accel_bias_walk_m_s2_sqrt_s", "m/s2/√s"),
            ("gyro_bias_walk_rad_s_sqrt_s", "rad/s/√s"),
            ("accel_scale_ppm", "ppm"),
            ("dry_inertia_kg_m2", "kg.m2"),
            ("cx_alpha2_per_rad2", "1/rad2"),
            ("vx_m_s", "m/s"),
            ("alt_m", "m"),
            ("thrust_n", "N"),
        ] {
            assert_eq!(unit_of(name), Some(unit), "{name}");
        }
        for name in ["thrust_scale", "kind", "damping", "stacks", "x_pos"] {
            assert_eq!(unit_of(name), None, "{name}");
        }
    }
}

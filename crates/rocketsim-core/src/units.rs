//! Units as names state them: every column and declared key ends in its unit.

/// The unit a name's suffix states (`alt_m` → m, `vx_m_s` → m/s, `dry_inertia_kg_m2` →
/// kg·m²), the convention of every column and declared key; `None` for a name without one.
pub fn unit_of(name: &str) -> Option<&'static str> {
    // Longest suffix first: `_kg_m2` before `_m2`, `_m_s` before `_s`.
    [
        ("_kg_m2", "kg.m2"),
        ("_kg_m3", "kg/m3"),
        ("_kg_s", "kg/s"),
        ("_j_kg", "J/kg"),
        ("_m_s2", "m/s2"),
        ("_m_s", "m/s"),
        ("_rad_s", "rad/s"),
        ("_per_rad2", "1/rad2"),
        ("_per_rad", "1/rad"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_pa", "Pa"),
        ("_m2", "m2"),
        ("_n", "N"),
        ("_hz", "Hz"),
        ("_us", "us"),
        ("_s", "s"),
        ("_m", "m"),
    ]
    .iter()
    .find(|(suffix, _)| name.ends_with(suffix))
    .map(|(_, u)| *u)
}

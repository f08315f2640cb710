//! Inertial measurement units (being written).

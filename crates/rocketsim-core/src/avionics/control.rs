//! Attitude control and allocation (being written).

//! Gimbal servo actuators (being written).

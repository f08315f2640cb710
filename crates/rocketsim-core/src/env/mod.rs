//! Environment: WGS84 Earth, frames, gravity, atmosphere, wind.

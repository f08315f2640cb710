//! Strapdown navigation (being written).

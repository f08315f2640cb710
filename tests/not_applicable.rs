//! Not applicable is NaN, never a 0.0 that reads as a measured perfect value.

mod common;

use rocketsim::{Fidelity, Vehicle};

fn gnc_values(s: &rocketsim::record::Sample) -> Vec<f64> {
    let g = s.gnc;
    let mut v = g.attitude_error_rad.to_vec();
    v.extend(g.nav_error_m);
    v.extend(g.nav_error_m_s);
    v.push(g.lateral_yaw_rad);
    v
}

#[test]
fn without_a_computer_nothing_is_navigated_or_steered() {
    let f = common::fly(&Vehicle::paper().unwrap(), None, &[]);
    assert!(f.samples.len() > 1000);
    for s in &f.samples {
        assert!(gnc_values(s).iter().all(|x| x.is_nan()), "t {}", s.time_s);
    }
    // The cut-off functional is declared and the point mass evaluates it on the true state.
    let s = f.body_samples(0).find(|s| s.time_s >= 100.0).unwrap();
    assert!(s.gnc.cutoff_to_go_m.is_finite() && s.gnc.cutoff_to_go_m > 0.0);
}

#[test]
fn with_a_computer_the_vehicle_proper_has_values_and_spent_bodies_none() {
    // The multibody flies (and records) the spent stages beside the vehicle proper.
    let f = common::fly_as(&Vehicle::paper().unwrap(), Fidelity::Multibody, None, &[]);
    let mut spent = 0;
    for s in &f.samples {
        if s.body == 0 {
            assert!(
                gnc_values(s).iter().all(|x| x.is_finite()),
                "t {}",
                s.time_s
            );
            assert!(s.program_rad.iter().all(|x| x.is_finite()));
        } else {
            spent += 1;
            assert!(gnc_values(s).iter().all(|x| x.is_nan()), "t {}", s.time_s);
            assert!(s.program_rad.iter().all(|x| x.is_nan()));
            assert!(s.gnc.cutoff_to_go_m.is_nan());
        }
    }
    assert!(spent > 100, "{spent}");
}

#[test]
fn a_vehicle_without_a_declared_cutoff_has_no_cutoff_functional() {
    let v = common::load(&common::free_space_rocket(None, ""));
    let f = common::fly(&v, None, &[]);
    assert!(f.samples.iter().all(|s| s.gnc.cutoff_to_go_m.is_nan()));
    // Nor a programme: it has no guidance.
    assert!(f.samples.iter().all(|s| s.program_rad[0].is_nan()));
}

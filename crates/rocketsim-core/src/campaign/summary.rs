//! The statistics of a campaign's rows: per column mean, standard deviation and percentiles,
//! and the 3-sigma dispersion ellipse of each impact point.

/// The statistics of one column over the runs that have a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Values counted (NaN cells are not).
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1).
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// 1st, 50th and 99th percentiles (linear between order statistics).
    pub p01: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

/// Statistics of `x` (NaN ignored); all NaN when nothing is left.
pub fn stats(x: &[f64]) -> Stats {
    let mut v: Vec<f64> = x.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let nan = f64::NAN;
    if n == 0 {
        return Stats {
            n,
            mean: nan,
            std: nan,
            min: nan,
            p01: nan,
            p50: nan,
            p99: nan,
            max: nan,
        };
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    let pct = |p: f64| {
        let r = p * (n - 1) as f64;
        let (lo, hi) = (r.floor() as usize, r.ceil() as usize);
        v[lo] + (v[hi] - v[lo]) * (r - lo as f64)
    };
    Stats {
        n,
        mean,
        std: var.sqrt(),
        min: v[0],
        p01: pct(0.01),
        p50: pct(0.5),
        p99: pct(0.99),
        max: v[n - 1],
    }
}

/// A dispersion ellipse of impact points on the local horizontal plane at their mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Points counted.
    pub n: usize,
    /// Mean latitude and longitude, degrees.
    pub mean_lat_deg: f64,
    /// Mean longitude, degrees.
    pub mean_lon_deg: f64,
    /// 3-sigma semi-major and semi-minor axes, m.
    pub semi_major_m: f64,
    /// 3-sigma semi-minor axis, m.
    pub semi_minor_m: f64,
    /// Bearing of the major axis, degrees clockwise from north, in [0, 180).
    pub major_bearing_deg: f64,
}

/// The 3-sigma ellipse of the points (lat, lon in degrees; pairs with a NaN are left out):
/// the eigen-decomposition of their north/east covariance on the mean sphere at the mean
/// point, axes three standard deviations long.
pub fn impact_ellipse(lat_deg: &[f64], lon_deg: &[f64]) -> Option<Ellipse> {
    let pts: Vec<(f64, f64)> = lat_deg
        .iter()
        .zip(lon_deg)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let lat0 = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let lon0 = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let r = crate::fsw::guidance::MEAN_EARTH_RADIUS_M;
    let ne: Vec<(f64, f64)> = pts
        .iter()
        .map(|(la, lo)| {
            (
                (la - lat0).to_radians() * r,
                (lo - lon0).to_radians() * r * lat0.to_radians().cos(),
            )
        })
        .collect();
    let m = (n - 1) as f64;
    let cnn = ne.iter().map(|p| p.0 * p.0).sum::<f64>() / m;
    let cee = ne.iter().map(|p| p.1 * p.1).sum::<f64>() / m;
    let cne = ne.iter().map(|p| p.0 * p.1).sum::<f64>() / m;
    // Eigenvalues of [[cnn, cne], [cne, cee]].
    let tr = cnn + cee;
    let det = cnn * cee - cne * cne;
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
    // Major axis direction (north, east) and its bearing.
    let angle = 0.5 * (2.0 * cne).atan2(cnn - cee);
    let bearing = angle.to_degrees().rem_euclid(180.0);
    Some(Ellipse {
        n,
        mean_lat_deg: lat0,
        mean_lon_deg: lon0,
        semi_major_m: 3.0 * l1.sqrt(),
        semi_minor_m: 3.0 * l2.sqrt(),
        major_bearing_deg: bearing,
    })
}

/// The summary of a campaign: per column its statistics, per impact point its ellipse.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Runs summarised, and how many failed.
    pub runs: usize,
    /// Runs that stopped or failed.
    pub failed: usize,
    /// (column, statistics).
    pub columns: Vec<(String, Stats)>,
    /// (impact point, ellipse).
    pub ellipses: Vec<(String, Ellipse)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_statistics_of_a_known_sample() {
        let s = stats(&[1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, 2.5);
        // Sample variance of 1..4: 5/3.
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(s.p50, 2.5);
        assert!((s.p99 - (3.0 + 0.97)).abs() < 1e-12);
        assert!(stats(&[f64::NAN]).mean.is_nan());
    }

    #[test]
    fn the_ellipse_of_points_along_a_line_has_no_width_and_its_bearing() {
        // Points spread north-east at 45° (equal north and east metres at the mean latitude).
        let lat0: f64 = 30.0;
        let k = lat0.to_radians().cos();
        let lat: Vec<f64> = (0..11).map(|i| lat0 + 0.01 * (i as f64 - 5.0)).collect();
        let lon: Vec<f64> = (0..11)
            .map(|i| 120.0 + 0.01 * (i as f64 - 5.0) / k)
            .collect();
        let e = impact_ellipse(&lat, &lon).unwrap();
        assert!((e.major_bearing_deg - 45.0).abs() < 1e-6, "{e:?}");
        assert!(e.semi_minor_m < 1e-6 * e.semi_major_m);
        // σ along the line: √2 · σ_north, σ_north = 0.01° · R · std(-5..5).
        let r = crate::fsw::guidance::MEAN_EARTH_RADIUS_M;
        let sd = (110.0f64 / 10.0).sqrt();
        let want = 3.0 * 2f64.sqrt() * 0.01f64.to_radians() * r * sd;
        assert!(
            (e.semi_major_m - want).abs() < 1e-6 * want,
            "{} vs {want}",
            e.semi_major_m
        );
    }
}

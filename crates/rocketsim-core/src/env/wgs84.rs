//! The WGS84 ellipsoid: geodetic ↔ ECEF conversion and local NED/ENU axes.

use super::constants::{WGS84_A_M, WGS84_B_M, WGS84_E2};
use crate::na::{Matrix3, Vector3};

/// A point given by geodetic latitude, longitude and height above the WGS84 ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Geodetic {
    /// Geodetic latitude (angle of the ellipsoid normal above the equator), rad, in [−π/2, π/2].
    pub lat_rad: f64,
    /// Longitude, east positive, rad, in (−π, π] when produced by [`Geodetic::from_ecef`].
    pub lon_rad: f64,
    /// Height above the ellipsoid along its normal, m (negative below the surface).
    pub alt_m: f64,
}

impl Geodetic {
    /// Builds a point from latitude and longitude in degrees and height in metres.
    pub fn from_deg(lat_deg: f64, lon_deg: f64, alt_m: f64) -> Geodetic {
        Geodetic {
            lat_rad: lat_deg.to_radians(),
            lon_rad: lon_deg.to_radians(),
            alt_m,
        }
    }

    /// Geodetic latitude, degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat_rad.to_degrees()
    }

    /// Longitude, degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon_rad.to_degrees()
    }

    /// Earth-centred, Earth-fixed position of the point, m.
    pub fn to_ecef(&self) -> Vector3<f64> {
        let (sb, cb) = self.lat_rad.sin_cos();
        let (sl, cl) = self.lon_rad.sin_cos();
        let n = prime_vertical_radius(sb);
        Vector3::new(
            (n + self.alt_m) * cb * cl,
            (n + self.alt_m) * cb * sl,
            (n * (1.0 - WGS84_E2) + self.alt_m) * sb,
        )
    }

    /// Geodetic coordinates of an ECEF position (m), exact to rounding everywhere.
    ///
    /// The height is found as the distance to the nearest point of the meridian ellipse, by
    /// Eberly's root of a convex, decreasing function solved with Newton from a lower bound:
    /// from there Newton cannot overshoot, so it converges monotonically for every point,
    /// including the poles, the equatorial plane, far above the Earth and inside the evolute
    /// near the centre, where closed forms (Bowring, Heikkinen) lose accuracy or fail.
    /// On the spin axis the latitude is ±90° (+90° at the centre itself, where the nearest
    /// surface points are the poles and the height is −b). Non-finite input gives NaN.
    pub fn from_ecef(r: &Vector3<f64>) -> Geodetic {
        let p = r.x.hypot(r.y);
        let z = r.z;
        let lon_rad = r.y.atan2(r.x);
        if !(p.is_finite() && z.is_finite()) {
            return Geodetic {
                lat_rad: f64::NAN,
                lon_rad,
                alt_m: f64::NAN,
            };
        }
        let (x0, x1) = nearest_on_meridian_ellipse(p, z.abs());
        // The ellipse normal at the foot point, gradient of (x/a)² + (y/b)², gives the latitude.
        let lat_abs = (WGS84_A_M * WGS84_A_M * x1).atan2(WGS84_B_M * WGS84_B_M * x0);
        let (s, c) = lat_abs.sin_cos();
        // Signed distance along the normal: positive outside the ellipsoid, negative inside.
        let alt_m = (p - x0) * c + (z.abs() - x1) * s;
        Geodetic {
            lat_rad: lat_abs.copysign(if z == 0.0 { 1.0 } else { z }),
            lon_rad,
            alt_m,
        }
    }

    /// Rotation whose columns are the local north, east and down unit vectors in ECEF
    /// (so it maps NED components to ECEF components).
    pub fn ned_to_ecef(&self) -> Matrix3<f64> {
        let (sb, cb) = self.lat_rad.sin_cos();
        let (sl, cl) = self.lon_rad.sin_cos();
        ned_axes(sb, cb, sl, cl)
    }

    /// Rotation whose columns are the local east, north and up unit vectors in ECEF
    /// (so it maps ENU components to ECEF components).
    pub fn enu_to_ecef(&self) -> Matrix3<f64> {
        let ned = self.ned_to_ecef();
        Matrix3::from_columns(&[ned.column(1).into(), ned.column(0).into(), -ned.column(2)])
    }
}

/// Where an ECEF position lies against the ellipsoid's meridian ellipse: its distance from
/// the spin axis and its foot point, the nearest point of the ellipsoid's meridian. The
/// height ([`MeridianFoot::altitude`]) and the local NED axes ([`MeridianFoot::ned_to_ecef`])
/// both follow from it, so a place needing both (the air's data in a wind) finds it once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeridianFoot {
    /// The position, ECEF, m.
    pub r_m: Vector3<f64>,
    /// Distance from the spin axis, m.
    pub p_m: f64,
    /// The foot point in the meridian half-plane of the position, folded to z ≥ 0:
    /// (distance from the axis, height above the equatorial plane), m.
    pub foot_m: (f64, f64),
}

impl MeridianFoot {
    /// The foot of `r` (ECEF, m); `None` for a position that is not finite.
    pub fn of(r: &Vector3<f64>) -> Option<MeridianFoot> {
        let p = (r.x * r.x + r.y * r.y).sqrt();
        if !(p.is_finite() && r.z.is_finite()) {
            return None;
        }
        Some(MeridianFoot {
            r_m: *r,
            p_m: p,
            foot_m: nearest_on_meridian_ellipse(p, r.z.abs()),
        })
    }

    /// Height above the ellipsoid, m (negative inside): the distance to the foot point,
    /// without the latitude's and longitude's trigonometry.
    pub fn altitude(&self) -> f64 {
        let (p, z) = (self.p_m, self.r_m.z.abs());
        let (x0, x1) = self.foot_m;
        // Squares, not `hypot` (a library call) nor divisions: every term is well inside the
        // range of a double for any point of the solar system.
        let d = ((p - x0) * (p - x0) + (z - x1) * (z - x1)).sqrt();
        let (a, b) = (WGS84_A_M, WGS84_B_M);
        if (p * b) * (p * b) + (z * a) * (z * a) >= (a * b) * (a * b) {
            d
        } else {
            -d
        }
    }

    /// The local north, east and down unit vectors (the columns, in ECEF):
    /// [`Geodetic::ned_to_ecef`] of [`Geodetic::from_ecef`], to rounding, without its
    /// arctangents and their sines and cosines. The longitude's cosine and sine are the
    /// position's own (x, y)/p, the latitude's those of the ellipse normal at the foot point,
    /// (b²·x0, a²·x1) normalised (on the spin axis, longitude 0 and latitude ±90°, as there).
    pub fn ned_to_ecef(&self) -> Matrix3<f64> {
        let (r, p) = (&self.r_m, self.p_m);
        let (cl, sl) = if p > 0.0 {
            (r.x / p, r.y / p)
        } else {
            (1.0, 0.0)
        };
        let (x0, x1) = self.foot_m;
        let (nc, ns) = (WGS84_B_M * WGS84_B_M * x0, WGS84_A_M * WGS84_A_M * x1);
        let h = (nc * nc + ns * ns).sqrt();
        let cb = nc / h;
        let sb = (ns / h).copysign(if r.z == 0.0 { 1.0 } else { r.z });
        ned_axes(sb, cb, sl, cl)
    }
}

/// Height above the ellipsoid of an ECEF position, m (negative inside, NaN where not
/// finite): [`MeridianFoot::altitude`], the distance to the foot point of
/// [`Geodetic::from_ecef`] (it is evaluated several times per integration step).
pub fn altitude_of_ecef(r: &Vector3<f64>) -> f64 {
    MeridianFoot::of(r).map_or(f64::NAN, |f| f.altitude())
}

/// The local north, east and down unit vectors (the columns, in ECEF) at an ECEF position
/// (m), NaN where not finite: [`MeridianFoot::ned_to_ecef`].
pub fn ned_to_ecef_at(r: &Vector3<f64>) -> Matrix3<f64> {
    MeridianFoot::of(r).map_or(Matrix3::from_element(f64::NAN), |f| f.ned_to_ecef())
}

/// The north, east and down unit vectors (the columns, in ECEF) of the latitude's and the
/// longitude's sines and cosines.
fn ned_axes(sb: f64, cb: f64, sl: f64, cl: f64) -> Matrix3<f64> {
    let north = Vector3::new(-sb * cl, -sb * sl, cb);
    let east = Vector3::new(-sl, cl, 0.0);
    let down = Vector3::new(-cb * cl, -cb * sl, -sb);
    Matrix3::from_columns(&[north, east, down])
}

/// Geocentric latitude of a position (angle of r above the equatorial plane), rad.
///
/// `r` must be in axes whose z is the spin axis (ECEF or ECI).
pub fn geocentric_latitude_rad(r: &Vector3<f64>) -> f64 {
    r.z.atan2(r.x.hypot(r.y))
}

/// Radius of curvature in the prime vertical N(φ) = a / √(1 − e² sin²φ), m.
fn prime_vertical_radius(sin_lat: f64) -> f64 {
    WGS84_A_M / (1.0 - WGS84_E2 * sin_lat * sin_lat).sqrt()
}

/// Nearest point (x0, x1) of the meridian ellipse (x/a)² + (y/b)² = 1 to (y0, y1) ≥ 0.
///
/// D. Eberly, "Distance from a Point to an Ellipse, an Ellipsoid, or a Hyperellipsoid"
/// (Geometric Tools, 2013): the foot point is x_i = e_i² y_i / (t + e_i²) where t is the
/// largest root of F(t) = Σ (e_i y_i / (t + e_i²))² − 1; with t = b² s this is
/// G(s) = (r z0 / (s + r))² + (z1 / (s + 1))² − 1, r = a²/b², z0 = y0/a, z1 = y1/b.
fn nearest_on_meridian_ellipse(y0: f64, y1: f64) -> (f64, f64) {
    let (a, b) = (WGS84_A_M, WGS84_B_M);
    let ratio = (a / b) * (a / b);
    let z0 = y0 / a;
    let z1 = y1 / b;
    if y1 == 0.0 {
        // On the equatorial plane: the foot is on the equator unless the point lies inside
        // the evolute (closer to the axis than a e²), where the nearest points leave the plane.
        let limit = (a * a - b * b) / a;
        if y0 < limit {
            let x0 = a * a * y0 / (a * a - b * b);
            let x1 = b * (1.0 - (x0 / a) * (x0 / a)).max(0.0).sqrt();
            return (x0, x1);
        }
        return (a, 0.0);
    }
    let rz0 = ratio * z0;
    // Solve in σ = s + 1: inside the evolute with a tiny z the root sits at s ≈ −1 + z1, and
    // carrying s itself would cancel away every digit of σ.
    let shift = ratio - 1.0;
    // G and its slope, from the two reciprocals (three divisions a step instead of five:
    // this runs for every force sum).
    let g = |sigma: f64| {
        let (i0, i1) = (1.0 / (sigma + shift), 1.0 / sigma);
        let u = rz0 * i0;
        let v = z1 * i1;
        let (u2, v2) = (u * u, v * v);
        (u2 + v2 - 1.0, -2.0 * (u2 * i0 + v2 * i1))
    };
    // Each term alone must be ≤ 1 at the root, so both bounds below are ≤ the root and G ≥ 0
    // there; G is convex and decreasing on σ > 0, so Newton from here never passes the root.
    let low = z1.max(rz0 - shift);
    let mut sigma = low;
    // From the bound the root takes six Newton steps for a point in flight; from this
    // estimate, two. At the root σ = y1/x1 = 1 + h/(N(1 − e²)) (h the height, N the prime
    // vertical radius); h is taken along the radius and N at the geocentric latitude, which
    // errs by about 1e-5 of h. G at the estimate tells its side of the root: below it, Newton
    // starts there; above it, the tangent there (G being convex) lands below the root.
    let reach = (y0 * y0 + y1 * y1).sqrt();
    let estimate = 1.0
        + reach * (1.0 - 1.0 / (z0 * z0 + z1 * z1).sqrt()) * a / (b * b)
            * (1.0 - WGS84_E2 * (y1 / reach) * (y1 / reach)).sqrt();
    if estimate > low {
        let (value, slope) = g(estimate);
        sigma = if value > 0.0 {
            estimate
        } else if slope < 0.0 {
            low.max(estimate - value / slope)
        } else {
            low
        };
    }
    for _ in 0..200 {
        let (value, slope) = g(sigma);
        if !(value > 0.0) || slope >= 0.0 {
            break;
        }
        let next = sigma - value / slope;
        if !(next > sigma) {
            break;
        }
        sigma = next;
    }
    (rz0 * a / (sigma + shift), y1 / sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: f64 = WGS84_B_M;

    #[test]
    fn the_ned_axes_without_trigonometry_are_those_of_the_geodetic_coordinates() {
        // Everywhere `from_ecef`'s doc covers: the poles, the equator, inside the
        // evolute near the centre, the centre itself, far above; the two agree to a few ulps.
        let mut points = vec![
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, B),
            Vector3::new(0.0, 0.0, -B - 1e5),
            Vector3::new(WGS84_A_M, 0.0, 0.0),
            Vector3::new(1e4, 0.0, 0.0),
            Vector3::new(2e4, -1e4, 1e-3),
            Vector3::new(0.0, 0.0, 1e3),
        ];
        for i in 0..40 {
            let lat = -1.5 + 3.0 * (i as f64) / 39.0;
            let lon = -3.1 + 0.155 * i as f64;
            for alt in [-6e6, -2e4, 0.0, 1.2e5, 3.6e7] {
                points.push(
                    Geodetic {
                        lat_rad: lat,
                        lon_rad: lon,
                        alt_m: alt,
                    }
                    .to_ecef(),
                );
            }
        }
        for r in points {
            let fast = ned_to_ecef_at(&r);
            let slow = Geodetic::from_ecef(&r).ned_to_ecef();
            let worst = (fast - slow).abs().max();
            assert!(worst < 4e-16, "{r:?}: {worst:e}\n{fast}{slow}");
        }
        assert!(ned_to_ecef_at(&Vector3::new(f64::NAN, 0.0, 1.0))[0].is_nan());
    }

    /// Altitude tolerance of a round trip: a 1e-9 m floor is ~1e-16 of the Earth's radius.
    fn assert_round_trip(g: Geodetic) {
        let back = Geodetic::from_ecef(&g.to_ecef());
        assert!(
            (back.alt_m - g.alt_m).abs() < 1e-6,
            "alt {g:?} -> {back:?} (Δ {} m)",
            back.alt_m - g.alt_m
        );
        assert!(
            (back.lat_rad - g.lat_rad).abs() < 1e-12,
            "lat {g:?} -> {back:?} (Δ {} rad)",
            back.lat_rad - g.lat_rad
        );
        // Longitude is meaningless on the axis.
        if g.lat_rad.abs() < std::f64::consts::FRAC_PI_2 - 1e-9 {
            let dlon = (back.lon_rad - g.lon_rad).sin().abs();
            assert!(dlon < 1e-12, "lon {g:?} -> {back:?}");
        }
    }

    #[test]
    fn the_height_alone_is_the_height_of_the_full_conversion() {
        for (lat, lon, alt) in [
            (0.0, 0.0, 0.0),
            (30.0, 120.0, 7.0),
            (30.5, 121.0, 119_157.9),
            (-89.9, 10.0, 5_000.0),
            (45.0, -60.0, -3_000.0),
            (89.0, 0.0, 1.0e6),
        ] {
            let g = Geodetic {
                lat_rad: f64::to_radians(lat),
                lon_rad: f64::to_radians(lon),
                alt_m: alt,
            };
            let r = g.to_ecef();
            let full = Geodetic::from_ecef(&r).alt_m;
            assert!((altitude_of_ecef(&r) - full).abs() < 1e-8, "{lat} {alt}");
        }
    }

    #[test]
    fn known_points_of_the_ellipsoid() {
        let r = Geodetic::from_deg(0.0, 0.0, 0.0).to_ecef();
        assert!((r - Vector3::new(WGS84_A_M, 0.0, 0.0)).norm() < 1e-9);
        let r = Geodetic::from_deg(90.0, 0.0, 0.0).to_ecef();
        assert!((r - Vector3::new(0.0, 0.0, B)).norm() < 1e-9);
        let r = Geodetic::from_deg(-90.0, 37.0, 100.0).to_ecef();
        assert!((r - Vector3::new(0.0, 0.0, -B - 100.0)).norm() < 1e-9);
        let r = Geodetic::from_deg(0.0, 90.0, 1000.0).to_ecef();
        assert!((r - Vector3::new(0.0, WGS84_A_M + 1000.0, 0.0)).norm() < 1e-9);

        let g = Geodetic::from_ecef(&Vector3::new(WGS84_A_M, 0.0, 0.0));
        assert!(g.alt_m.abs() < 1e-9 && g.lat_rad.abs() < 1e-15 && g.lon_rad == 0.0);
        let g = Geodetic::from_ecef(&Vector3::new(0.0, 0.0, B + 5.0));
        assert!((g.alt_m - 5.0).abs() < 1e-9);
        assert_eq!(g.lat_rad, std::f64::consts::FRAC_PI_2);
        let g = Geodetic::from_ecef(&Vector3::new(0.0, 0.0, -B));
        assert!(g.alt_m.abs() < 1e-9);
        assert_eq!(g.lat_rad, -std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn round_trips_on_a_grid_of_latitudes_longitudes_and_heights() {
        let lats = [
            -90.0,
            -89.999_999,
            -60.0,
            -30.0,
            -1e-9,
            0.0,
            1e-9,
            0.5,
            30.0,
            45.0,
            89.9,
            90.0,
        ];
        let lons = [-179.9, -120.0, 0.0, 45.0, 120.0, 180.0];
        let alts = [
            -6_000_000.0,
            -100_000.0,
            -5000.0,
            0.0,
            10.0,
            86_000.0,
            1.0e6,
            4.2e7,
        ];
        for &lat in &lats {
            for &lon in &lons {
                for &alt in &alts {
                    assert_round_trip(Geodetic::from_deg(lat, lon, alt));
                }
            }
        }
    }

    #[test]
    fn near_the_centre_the_nearest_surface_point_is_found() {
        // At the centre the nearest surface points are the poles, at distance b.
        let g = Geodetic::from_ecef(&Vector3::zeros());
        assert!((g.alt_m + B).abs() < 1e-9);
        assert_eq!(g.lat_rad.abs(), std::f64::consts::FRAC_PI_2);
        // On the equatorial plane but inside the evolute (p < a e² ≈ 42.7 km) the foot point
        // leaves the plane; the height must still be the true (brute-force) distance.
        for &(p, z) in &[
            (10_000.0, 0.0),
            (10_000.0, 1e-3),
            (40_000.0, 5.0),
            (1.0, 1.0),
            (50_000.0, 0.0),
        ] {
            let g = Geodetic::from_ecef(&Vector3::new(p, 0.0, z));
            let brute = brute_force_distance(p, z);
            assert!(
                (g.alt_m + brute).abs() < 1e-6,
                "p {p} z {z}: {} vs −{brute}",
                g.alt_m
            );
            // The foot point implied by (lat, alt) is on the ellipsoid and maps back.
            let foot = Geodetic { alt_m: 0.0, ..g };
            let back = foot.to_ecef() + foot.ned_to_ecef().column(2) * (-g.alt_m);
            assert!((back - Vector3::new(p, 0.0, z)).norm() < 1e-6);
        }
    }

    /// Distance from (p, z) to the meridian ellipse by dense sampling plus golden refinement.
    fn brute_force_distance(p: f64, z: f64) -> f64 {
        let d = |t: f64| (WGS84_A_M * t.cos() - p).hypot(B * t.sin() - z);
        let n = 20_000;
        let mut best = (0.0, f64::INFINITY);
        for i in 0..=n {
            let t = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            if d(t) < best.1 {
                best = (t, d(t));
            }
        }
        let step = 2.0 * std::f64::consts::PI / n as f64;
        let (mut lo, mut hi) = (best.0 - step, best.0 + step);
        for _ in 0..200 {
            let m1 = lo + (hi - lo) * 0.381_966;
            let m2 = hi - (hi - lo) * 0.381_966;
            if d(m1) < d(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        d(0.5 * (lo + hi))
    }

    #[test]
    fn ned_and_enu_axes_are_orthonormal_and_down_is_the_ellipsoid_normal() {
        for &(lat, lon) in &[(30.0, 120.0), (0.0, 0.0), (-89.0, -45.0), (90.0, 10.0)] {
            let g = Geodetic::from_deg(lat, lon, 0.0);
            let m = g.ned_to_ecef();
            assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-15);
            assert!((m.determinant() - 1.0).abs() < 1e-15);
            // Down is antiparallel to the gradient of the ellipsoid's implicit function.
            let r = g.to_ecef();
            let grad = Vector3::new(
                r.x / (WGS84_A_M * WGS84_A_M),
                r.y / (WGS84_A_M * WGS84_A_M),
                r.z / (B * B),
            )
            .normalize();
            assert!((m.column(2) + grad).norm() < 1e-15);
            // North points toward increasing latitude: moving 1 m north changes lat by 1/M.
            let step = Geodetic::from_ecef(&(r + m.column(0) * 1.0));
            assert!(step.lat_rad > g.lat_rad || lat == 90.0);
            let enu = g.enu_to_ecef();
            assert_eq!(enu.column(0), m.column(1));
            assert_eq!(enu.column(1), m.column(0));
            assert_eq!(enu.column(2), -m.column(2));
            assert!((enu.determinant() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn geocentric_latitude_is_below_geodetic_in_the_north() {
        // At 45° geodetic, the difference is ≈ 11.5' (0.1924°) on the surface.
        let r = Geodetic::from_deg(45.0, 0.0, 0.0).to_ecef();
        let diff = 45.0 - geocentric_latitude_rad(&r).to_degrees();
        assert!((diff - 0.192_4).abs() < 1e-3, "{diff}");
        assert_eq!(geocentric_latitude_rad(&Vector3::new(1.0, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn non_finite_input_gives_nan_not_a_panic() {
        let g = Geodetic::from_ecef(&Vector3::new(f64::NAN, 0.0, 1.0));
        assert!(g.alt_m.is_nan() && g.lat_rad.is_nan());
        let g = Geodetic::from_ecef(&Vector3::new(f64::INFINITY, 0.0, 1.0));
        assert!(g.alt_m.is_nan());
    }

    #[test]
    fn the_foot_point_is_the_root_a_bisection_finds() {
        // The foot's σ (Newton from an estimate, or from the bounds) against 200 bisections of
        // G(σ) = 0 on [low, hi], an independent and slow route: the foot points agree to
        // 5e-8 m from 6 000 km under the ground (inside the evolute) to 40 000 km out, at the
        // poles and on either side of the equator. (Deep inside, the bisection's own rounding
        // of G reaches 1.3e-8 m, against 9e-9 m for the Newton root: 50-digit arithmetic.)
        let (a, b) = (WGS84_A_M, WGS84_B_M);
        let ratio = (a / b) * (a / b);
        let bisected = |y0: f64, y1: f64| {
            let (z0, z1) = (y0 / a, y1 / b);
            let g = |s: f64| (ratio * z0 / (s + ratio - 1.0)).powi(2) + (z1 / s).powi(2) - 1.0;
            let (mut lo, mut hi) = (z1.max(ratio * z0 - (ratio - 1.0)), 1.0 + (z0 + z1) * ratio);
            assert!(g(lo) >= 0.0 && g(hi) <= 0.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if g(mid) > 0.0 { lo = mid } else { hi = mid }
            }
            let s = 0.5 * (lo + hi);
            (ratio * z0 * a / (s + ratio - 1.0), y1 / s)
        };
        let mut n = 0;
        for i in 0..3000 {
            let u = i as f64;
            let lat = ((u * 0.618_033_988_7).fract() - 0.5) * 0.999 * std::f64::consts::PI;
            let alt = [-6e6, -4e5, -1e3, 0.0, 30.0, 2e4, 1.5e5, 7e5, 4e7][i % 9];
            let r = Geodetic {
                lat_rad: lat,
                lon_rad: u,
                alt_m: alt,
            }
            .to_ecef();
            let (y0, y1) = (r.x.hypot(r.y), r.z.abs());
            if y1 == 0.0 {
                continue;
            }
            let (x0, x1) = nearest_on_meridian_ellipse(y0, y1);
            let (e0, e1) = bisected(y0, y1);
            assert!(
                (x0 - e0).abs() < 5e-8 && (x1 - e1).abs() < 5e-8,
                "{lat} {alt}: ({x0}, {x1}) vs ({e0}, {e1})"
            );
            n += 1;
        }
        assert!(n > 2900);
    }
}

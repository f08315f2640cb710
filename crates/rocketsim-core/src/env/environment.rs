//! The environment a flight sees: the Earth's shape and rotation, the launch frame, gravity,
//! air and wind, bundled so that dynamics ask one object for everything outside the vehicle.

use crate::env::constants::WGS84_A_M;
use crate::env::{
    Atmosphere, AtmosphereState, Epoch, Geodetic, GravityModel, LaunchFrame, OrbitalElements, Wind,
};
use crate::na::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Shape of the Earth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum EarthShape {
    /// WGS84 ellipsoid.
    #[default]
    Wgs84,
    /// A sphere of the WGS84 equatorial radius, or of `[environment] radius_m`.
    Spherical,
    /// A flat, non-rotating Earth with constant gravity (simple test cases).
    Flat,
}

/// Earth, frame, gravity, atmosphere and wind of one run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Environment {
    /// Shape of the Earth.
    pub earth: EarthShape,
    /// The launch-inertial frame L.
    pub frame: LaunchFrame,
    /// Gravity model.
    pub gravity: GravityModel,
    /// Atmosphere model.
    pub atmosphere: Atmosphere,
    /// Wind.
    pub wind: Wind,
    /// Wind added to the declared one from outside the vehicle file (an FMU's inputs), local
    /// north-east-down, m/s; zero unless set with [`Environment::set_added_wind`].
    added_wind_ned: Vector3<f64>,
    /// Radius of the spherical Earth, m (the WGS84 equatorial radius unless declared).
    radius_m: f64,
    site: Geodetic,
    azimuth_rad: f64,
    r0: Vector3<f64>,
    omega: Vector3<f64>,
    /// The unit spin axis in L ([`super::gravity::spin_axis`] of the frame's pole).
    spin_axis: Option<Vector3<f64>>,
    /// L components to Earth-centred inertial ones ([`LaunchFrame::l_to_eci`], kept).
    l_to_eci: Matrix3<f64>,
}

impl Environment {
    /// An environment launched from `site` along `azimuth_rad` at `epoch`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        earth: EarthShape,
        site: Geodetic,
        azimuth_rad: f64,
        epoch: Epoch,
        rotation: bool,
        gravity: GravityModel,
        atmosphere: Atmosphere,
        wind: Wind,
    ) -> Self {
        let rotates = rotation && earth != EarthShape::Flat;
        let frame = LaunchFrame::new(site, azimuth_rad, epoch, rotates);
        let r0 = match earth {
            EarthShape::Wgs84 => frame.r0(),
            // A sphere (and the flat Earth's notional centre) lies straight below the site.
            EarthShape::Spherical | EarthShape::Flat => {
                Vector3::new(0.0, WGS84_A_M + site.alt_m, 0.0)
            }
        };
        let omega = if rotates {
            frame.earth_rate()
        } else {
            Vector3::zeros()
        };
        let spin_axis = super::gravity::spin_axis(&frame.pole());
        Self {
            earth,
            frame,
            gravity,
            atmosphere,
            wind,
            added_wind_ned: Vector3::zeros(),
            radius_m: WGS84_A_M,
            site,
            azimuth_rad,
            r0,
            omega,
            spin_axis,
            l_to_eci: frame.l_to_eci(),
        }
    }

    /// The same environment on a spherical Earth of radius `radius_m` (m) instead of the
    /// WGS84 equatorial radius (NASA's round-Earth check cases take the sphere of the
    /// ellipsoid's area, 6 371 007.1809 m). Other shapes are unchanged.
    pub fn with_sphere_radius(mut self, radius_m: f64) -> Self {
        if self.earth == EarthShape::Spherical {
            self.radius_m = radius_m;
            self.r0 = Vector3::new(0.0, radius_m + self.site.alt_m, 0.0);
        }
        self
    }

    /// Radius of the spherical Earth, m.
    pub fn sphere_radius_m(&self) -> f64 {
        self.radius_m
    }

    /// The radius the apsides' heights are counted from, m: the ellipsoid's equatorial
    /// radius (6 378 137 m), or the sphere's; NaN on a flat Earth.
    pub fn reference_radius_m(&self) -> f64 {
        match self.earth {
            EarthShape::Wgs84 => WGS84_A_M,
            EarthShape::Spherical => self.radius_m,
            EarthShape::Flat => f64::NAN,
        }
    }

    /// The gravitational parameter the osculating orbit is computed with, m³/s²: the
    /// gravity model's μ (its point-mass term); NaN where there is no orbit to speak of
    /// (constant gravity, none, a flat Earth).
    pub fn orbit_mu(&self) -> f64 {
        match (self.earth, self.gravity) {
            (EarthShape::Flat, _) => f64::NAN,
            (_, GravityModel::J2 { mu, .. } | GravityModel::PointMass { mu }) => mu,
            _ => f64::NAN,
        }
    }

    /// Position (m) and velocity (m/s) of a state at `r`, `v` (L, inertial) in the
    /// Earth-centred inertial frame (the Earth-rotation-angle frame of [`LaunchFrame`]: z
    /// along the spin axis), from the Earth's centre.
    pub fn eci_state(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (self.l_to_eci * (self.r0 + r), self.l_to_eci * v)
    }

    /// The osculating orbit of a state at `r`, `v` (L, inertial): two-body elements about μ
    /// ([`Environment::orbit_mu`]) in the Earth-centred inertial frame, the apsides counted
    /// from [`Environment::reference_radius_m`].
    pub fn orbit(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> OrbitalElements {
        let (r, v) = self.eci_state(r, v);
        OrbitalElements::of(&r, &v, self.orbit_mu(), self.reference_radius_m())
    }

    /// Earth's centre → launch point in L, m.
    pub fn r0(&self) -> Vector3<f64> {
        self.r0
    }

    /// Earth rotation vector in L, rad/s (zero when the Earth does not rotate).
    pub fn earth_rate(&self) -> Vector3<f64> {
        self.omega
    }

    /// Gravitational acceleration at r (in L), m/s².
    pub fn gravity_at(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.gravity
            .acceleration_about(&(self.r0 + r), self.spin_axis.as_ref(), &Vector3::y())
    }

    /// Geodetic position of r (in L) at time t.
    pub fn geodetic(&self, r: &Vector3<f64>, t: f64) -> Geodetic {
        match self.earth {
            EarthShape::Wgs84 => self.frame.geodetic(r, t),
            EarthShape::Spherical => {
                let ecef = self.frame.l_to_ecef(t) * (self.r0 + r);
                let n = ecef.norm();
                Geodetic {
                    lat_rad: (ecef.z / n).clamp(-1.0, 1.0).asin(),
                    lon_rad: ecef.y.atan2(ecef.x),
                    alt_m: n - self.radius_m,
                }
            }
            EarthShape::Flat => {
                // A tangent plane: north and east distances become arc lengths on the sphere.
                let ned = self.ned_in_l().transpose() * r;
                Geodetic {
                    lat_rad: self.site.lat_rad + ned.x / WGS84_A_M,
                    lon_rad: self.site.lon_rad
                        + ned.y / (WGS84_A_M * self.site.lat_rad.cos().max(1e-9)),
                    alt_m: self.site.alt_m - ned.z,
                }
            }
        }
    }

    /// Height above the Earth's surface of r (in L) at time t, m. (The Earth's turn leaves
    /// the height unchanged: `t` is there for the callers' symmetry with the other queries.)
    pub fn altitude(&self, r: &Vector3<f64>, _t: f64) -> f64 {
        match self.earth {
            EarthShape::Flat => self.site.alt_m + r.y,
            EarthShape::Spherical => (self.r0 + r).norm() - self.radius_m,
            EarthShape::Wgs84 => self.frame.altitude(r),
        }
    }

    /// A lower bound of [`Environment::altitude`] at r (in L), m, without the ellipsoid's
    /// foot point: the height above the sphere of radius a that holds the ellipsoid (every
    /// point of the ellipsoid lies within a of the centre, so no point is nearer to it than
    /// to that sphere, inside or out). On a sphere or a plane it is the altitude.
    pub fn altitude_lower_bound(&self, r: &Vector3<f64>, t: f64) -> f64 {
        match self.earth {
            EarthShape::Wgs84 => (self.r0 + r).norm() - WGS84_A_M,
            _ => self.altitude(r, t),
        }
    }

    /// North, east, down unit vectors at the launch site, as columns in L.
    fn ned_in_l(&self) -> Matrix3<f64> {
        let (s, c) = self.azimuth_rad.sin_cos();
        let north = Vector3::new(c, 0.0, -s);
        let east = Vector3::new(s, 0.0, c);
        Matrix3::from_columns(&[north, east, -Vector3::y()])
    }

    /// Local north, east, down at r (in L) at time t, as columns in L.
    pub fn ned_at(&self, r: &Vector3<f64>, t: f64) -> Matrix3<f64> {
        match self.earth {
            EarthShape::Flat => self.ned_in_l(),
            // Down is toward the sphere's centre: the NED of the geocentric latitude.
            EarthShape::Spherical => {
                self.frame.l_to_ecef(t).transpose() * self.geodetic(r, t).ned_to_ecef()
            }
            EarthShape::Wgs84 => self.frame.ned_in_l(r, t),
        }
    }

    /// Adds a horizontal wind, the velocity the air moves with (north and east, m/s, toward
    /// where it goes), to the declared wind at every altitude. Replaces an earlier one.
    pub fn set_added_wind(&mut self, north_m_s: f64, east_m_s: f64) {
        self.added_wind_ned = Vector3::new(north_m_s, east_m_s, 0.0);
    }

    /// The wind added with [`Environment::set_added_wind`]: (north, east, down = 0), m/s.
    pub fn added_wind(&self) -> Vector3<f64> {
        self.added_wind_ned
    }

    /// Air at altitude h, m.
    pub fn air(&self, alt_m: f64) -> AtmosphereState {
        self.atmosphere.at(alt_m)
    }

    /// Velocity relative to the rotating Earth at r, v (in L): v − ω × R, m/s (in L).
    pub fn earth_relative_velocity(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        v - self.omega.cross(&(self.r0 + r))
    }

    /// Velocity relative to the air at r, v (in L) at time t: v − ω × R − wind, m/s.
    /// `alt_m` is the altitude of r (the wind is a function of altitude).
    pub fn air_velocity(
        &self,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        t: f64,
        alt_m: f64,
    ) -> Vector3<f64> {
        self.air_velocity_with(r, v, alt_m, || self.ned_at(r, t))
    }

    /// The height of r (in L, m) and the velocity relative to the air (m/s, in L) of a body
    /// at r moving with v (in L) at time t: [`Environment::altitude`] and
    /// [`Environment::air_velocity`], the same values, with the point's foot on the
    /// ellipsoid found once for both (the air data of every force sum need both).
    pub fn altitude_and_air_velocity(
        &self,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        t: f64,
    ) -> (f64, Vector3<f64>) {
        if let (EarthShape::Wgs84, Some(foot)) = (self.earth, self.frame.foot(r)) {
            let alt_m = foot.altitude();
            return (
                alt_m,
                self.air_velocity_with(r, v, alt_m, || self.frame.ned_in_l_of(&foot)),
            );
        }
        let alt_m = self.altitude(r, t);
        (alt_m, self.air_velocity(r, v, t, alt_m))
    }

    /// v − ω × R − wind, the local NED axes (as columns in L) from `ned` when a wind blows.
    fn air_velocity_with(
        &self,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
        alt_m: f64,
        ned: impl FnOnce() -> Matrix3<f64>,
    ) -> Vector3<f64> {
        let earth = self.earth_relative_velocity(r, v);
        let wind_ned = self.wind.at(alt_m) + self.added_wind_ned;
        // Calm air (a declared wind of speed 0 among them) needs no local north: the NED
        // frame was a tenth of a flight's cost for a wind of zero (callgrind).
        if wind_ned == Vector3::zeros() {
            earth
        } else {
            earth - ned() * wind_ned
        }
    }

    /// Where the point below `geo` lies from the launch site, m: (ground range, cross range).
    /// The ground range is the shortest distance over the Earth's surface (Karney's geodesic
    /// on the WGS84 ellipsoid, the great circle of a spherical Earth, the straight line of a
    /// flat one); the cross range is the signed distance from the launch azimuth's path
    /// (its great circle; the site's line on a flat Earth), positive to the right of it
    /// (east of a northward launch). On the ellipsoid the cross range takes the great circle
    /// of the mean radius through the geodesic's distance and azimuth (exact to the
    /// flattening's order, a few metres in a thousand kilometres).
    pub fn ground_track(&self, geo: &Geodetic) -> (f64, f64) {
        let a = self.azimuth_rad;
        match self.earth {
            EarthShape::Flat => {
                let dn = (geo.lat_rad - self.site.lat_rad) * WGS84_A_M;
                let de = (geo.lon_rad - self.site.lon_rad)
                    * WGS84_A_M
                    * self.site.lat_rad.cos().max(1e-9);
                (dn.hypot(de), -dn * a.sin() + de * a.cos())
            }
            EarthShape::Spherical => {
                let (s, azi) = great_circle(&self.site, geo);
                let r = self.radius_m;
                (s * r, r * (s.sin() * (azi - a).sin()).asin())
            }
            EarthShape::Wgs84 => {
                use geographiclib_rs::{Geodesic, InverseGeodesic};
                let (s12, azi1_deg, _azi2, _a12): (f64, f64, f64, f64) = Geodesic::wgs84().inverse(
                    self.site.lat_deg(),
                    self.site.lon_deg(),
                    geo.lat_deg(),
                    geo.lon_deg(),
                );
                let r = MEAN_RADIUS_M;
                let cross = r * ((s12 / r).sin() * (azi1_deg.to_radians() - a).sin()).asin();
                (s12, cross)
            }
        }
    }

    /// Earth-relative velocity of a point at r, v (in L) at time t, in its local
    /// north-east-down axes, m/s.
    pub fn velocity_ned(&self, r: &Vector3<f64>, v: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.ned_at(r, t).transpose() * self.earth_relative_velocity(r, v)
    }

    /// Position and inertial velocity in L of the Earth-fixed launch point at time t.
    pub fn pad_state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self.earth {
            EarthShape::Wgs84 => self.frame.pad_state(t),
            _ => {
                // Rotate R0 about ω by ωt (Rodrigues), the pad's path in inertial space.
                let w = self.omega.norm();
                if w == 0.0 {
                    return (Vector3::zeros(), Vector3::zeros());
                }
                let k = self.omega / w;
                let rot = nalgebra_rotation(&k, w * t);
                let r = rot * self.r0;
                (r - self.r0, self.omega.cross(&r))
            }
        }
    }

    /// Inertial velocity in L of a point at r moving with Earth-relative velocity `v_ned`.
    pub fn velocity_from_ned(
        &self,
        r: &Vector3<f64>,
        t: f64,
        v_ned: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.ned_at(r, t) * v_ned + self.omega.cross(&(self.r0 + r))
    }
}

/// The IUGG mean radius of the WGS84 ellipsoid, (2a + b)/3, m.
const MEAN_RADIUS_M: f64 = 6_371_008.771_4;

/// Central angle (rad) and initial azimuth (rad, from north toward east) of the great circle
/// from `from` to `to`, their latitudes taken on a sphere.
fn great_circle(from: &Geodetic, to: &Geodetic) -> (f64, f64) {
    let (s1, c1) = from.lat_rad.sin_cos();
    let (s2, c2) = to.lat_rad.sin_cos();
    let (sd, cd) = (to.lon_rad - from.lon_rad).sin_cos();
    // atan2 of the cross and dot products: well conditioned at every distance.
    let y = (c2 * sd).hypot(c1 * s2 - s1 * c2 * cd);
    let x = s1 * s2 + c1 * c2 * cd;
    (y.atan2(x), (c2 * sd).atan2(c1 * s2 - s1 * c2 * cd))
}

fn nalgebra_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = crate::na::Unit::new_normalize(*axis);
    *crate::na::Rotation3::from_axis_angle(&k, angle).matrix()
}

/// Gravitational acceleration (no centrifugal term) at a geodetic point, in north-east-down
/// components, m/s².
pub fn gravity_ned(model: &GravityModel, at: &Geodetic) -> Vector3<f64> {
    let r = at.to_ecef();
    let g_ecef = model.acceleration(&r, &Vector3::z(), &at.enu_to_ecef().column(2).into_owned());
    at.ned_to_ecef().transpose() * g_ecef
}

/// A flat, non-rotating Earth with constant gravity `g` (m/s²) and no air, at 0° N 0° E: the
/// environment of the analytic checks in unit tests.
#[cfg(test)]
pub(crate) fn flat_vacuum(g: f64) -> Environment {
    Environment::new(
        EarthShape::Flat,
        Geodetic::from_deg(0.0, 0.0, 0.0),
        0.0,
        Epoch::from_calendar(2000, 1, 1, 12, 0, 0.0).unwrap(),
        false,
        GravityModel::Constant { g },
        Atmosphere::Vacuum,
        Wind::None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j2_gravity_at_the_equator_points_down_and_matches_the_closed_form() {
        let g = gravity_ned(
            &GravityModel::wgs84_j2(),
            &Geodetic::from_deg(0.0, 0.0, 0.0),
        );
        // At the equator the J2 term adds 1.5·J2 to μ/a² (1 − 5 sin²φ = 1): an exact value.
        let mu = crate::env::constants::MU_EARTH_M3_S2;
        let expected = mu / (WGS84_A_M * WGS84_A_M) * (1.0 + 1.5 * crate::env::constants::J2_EARTH);
        assert!((g.z - expected).abs() < 1e-9, "{g}");
        assert!(g.x.abs() < 1e-12 && g.y.abs() < 1e-12);
    }

    #[test]
    fn air_velocity_on_the_pad_is_zero() {
        let env = Environment::new(
            EarthShape::Wgs84,
            Geodetic::from_deg(30.0, 120.0, 0.0),
            53.292170909143f64.to_radians(),
            Epoch::parse("2008-06-01 12:00:00").expect("epoch"),
            true,
            GravityModel::wgs84_j2(),
            Atmosphere::Us76,
            Wind::None,
        );
        for t in [0.0, 10.0, 100.0] {
            let (r, v) = env.pad_state(t);
            assert!(env.air_velocity(&r, &v, t, 0.0).norm() < 1e-9);
            assert!(env.altitude(&r, t).abs() < 1e-6);
        }
    }

    #[test]
    fn an_added_wind_is_the_declared_constant_wind_of_the_same_components() {
        let env = |wind| {
            Environment::new(
                EarthShape::Wgs84,
                Geodetic::from_deg(30.0, 120.0, 0.0),
                0.9,
                Epoch::parse("2008-06-01 12:00:00").expect("epoch"),
                true,
                GravityModel::wgs84_j2(),
                Atmosphere::Us76,
                wind,
            )
        };
        let declared = env(Wind::Constant {
            north_m_s: 7.0,
            east_m_s: -3.0,
        });
        let mut added = env(Wind::None);
        added.set_added_wind(7.0, -3.0);
        let mut both = env(Wind::Constant {
            north_m_s: 4.0,
            east_m_s: -1.0,
        });
        both.set_added_wind(3.0, -2.0);
        let (r, v) = declared.pad_state(20.0);
        let r = r + Vector3::new(1e3, 2e4, -3e3);
        let a = declared.air_velocity(&r, &v, 20.0, 2e4);
        for e in [&added, &both] {
            let b = e.air_velocity(&r, &v, 20.0, 2e4);
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
        // On the pad the air moves with the added wind: v_rel = −wind, 7.6 m/s of it.
        let (r0, v0) = added.pad_state(0.0);
        let rel = added.air_velocity(&r0, &v0, 0.0, 0.0);
        assert!((rel.norm() - 58f64.sqrt()).abs() < 1e-9, "{rel}");
    }

    #[test]
    fn the_air_data_route_finds_the_altitude_and_air_velocity_of_the_separate_queries() {
        // `altitude_and_air_velocity` finds the point's foot once for both values; they are
        // the separate queries' to the bit, on every Earth shape, in calm air and in a wind
        // (whose NED axes the foot gives), and NaN for a point that is not finite.
        for earth in [EarthShape::Wgs84, EarthShape::Spherical, EarthShape::Flat] {
            for wind in [
                Wind::None,
                Wind::Constant {
                    north_m_s: 12.0,
                    east_m_s: -7.0,
                },
            ] {
                let env = Environment::new(
                    earth,
                    Geodetic::from_deg(28.5, -80.6, 3.0),
                    1.2,
                    Epoch::parse("2008-06-01 12:00:00").expect("epoch"),
                    true,
                    GravityModel::wgs84_j2(),
                    Atmosphere::Us76,
                    wind,
                );
                for (k, t) in [0.0, 37.5, 410.0].into_iter().enumerate() {
                    let (r0, v0) = env.pad_state(t);
                    let r = r0 + Vector3::new(3e4, 6e4 * k as f64, -2e3 * k as f64);
                    let v = v0 + Vector3::new(900.0, 400.0, 30.0);
                    let alt = env.altitude(&r, t);
                    let (a, rel) = env.altitude_and_air_velocity(&r, &v, t);
                    assert_eq!(a.to_bits(), alt.to_bits(), "{earth:?} {t}");
                    assert_eq!(rel, env.air_velocity(&r, &v, t, alt), "{earth:?} {t}");
                }
                let bad = Vector3::from_element(f64::NAN);
                let (a, rel) = env.altitude_and_air_velocity(&bad, &Vector3::zeros(), 0.0);
                assert!(a.is_nan() && rel.iter().any(|x| x.is_nan()), "{earth:?}");
            }
        }
    }

    #[test]
    fn the_altitude_lower_bound_never_exceeds_the_altitude() {
        // On the ellipsoid the bound is the height above the sphere of radius a: below the
        // altitude everywhere (under the ground, at the poles, and far out, where the gap
        // tends to a less the local radius, at most a − b = 21.4 km); on a sphere it is the
        // altitude itself.
        for earth in [EarthShape::Wgs84, EarthShape::Spherical] {
            let env = Environment::new(
                earth,
                Geodetic::from_deg(62.0, 10.0, 500.0),
                0.4,
                Epoch::parse("2008-06-01 12:00:00").expect("epoch"),
                true,
                GravityModel::wgs84_j2(),
                Atmosphere::Us76,
                Wind::None,
            );
            let mut gap_far = f64::INFINITY;
            for i in 0..400 {
                let u = i as f64;
                let dir = Vector3::new((u * 0.7).sin(), (u * 1.3).cos(), (u * 0.37).sin());
                let reach = [-2e6, -3e4, -500.0, 0.0, 8e4, 6e5, 4e7][i % 7];
                let r = dir.normalize() * (6.37e6 + reach) - env.r0();
                let (low, alt) = (env.altitude_lower_bound(&r, 0.0), env.altitude(&r, 0.0));
                assert!(low <= alt + 1e-6, "{earth:?}: {low} > {alt} at {r}");
                if earth == EarthShape::Spherical {
                    assert_eq!(low, alt);
                } else if reach == 4e7 {
                    gap_far = gap_far.min(alt - low);
                }
            }
            if earth == EarthShape::Wgs84 {
                assert!(gap_far < 2.2e4, "{gap_far}");
            }
        }
    }
}

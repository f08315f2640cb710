//! Time and reference frames: UTC epochs, ECEF ↔ ECI, and the launch-inertial frame L.
//!
//! ECI here is the Earth-rotation-angle frame: ECEF rotated back by the IERS Earth rotation
//! angle about the spin axis, with no precession, nutation or polar motion. Over a launch
//! (minutes) those are far below anything the simulator resolves, and L is defined from the
//! ECEF axes at lift-off anyway, so ECI is only used to report positions in a star-fixed frame.

use std::f64::consts::TAU;

use super::EnvError;
use super::constants::OMEGA_EARTH_RAD_S;
use super::wgs84::{Geodetic, MeridianFoot};
use crate::na::{Matrix3, Vector3};

/// Julian date of J2000.0 (2000-01-01 12:00:00), days.
pub const JD_J2000: f64 = 2_451_545.0;

/// A UTC calendar instant (Gregorian calendar), used to orient the Earth at lift-off.
///
/// UT1 is taken equal to UTC: |UT1 − UTC| < 0.9 s, i.e. < 4″ of Earth rotation, which only
/// affects where in ECI the launch site is, not the flight relative to the Earth.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Epoch {
    year: i32,
    month: u32,
    day: u32,
    hour: u32,
    minute: u32,
    second: f64,
    /// Julian day number of the calendar day (the JD at its noon), kept as an integer so
    /// that day counts from J2000 stay exact and the fraction carries the full precision.
    jdn: i64,
}

impl Default for Epoch {
    /// J2000.0: 2000-01-01 12:00:00 UTC.
    fn default() -> Self {
        Epoch {
            year: 2000,
            month: 1,
            day: 1,
            hour: 12,
            minute: 0,
            second: 0.0,
            jdn: 2_451_545,
        }
    }
}

impl Epoch {
    /// Builds an epoch from UTC calendar fields, checking each range.
    ///
    /// Years 1583–9999 (Gregorian calendar), month 1–12, the day within that month (leap
    /// years included), hour 0–23, minute 0–59, second in [0, 60), or [60, 61) at 23:59 for a
    /// leap second (whose Earth rotation angle is then ambiguous by up to 1 s).
    pub fn from_calendar(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Result<Epoch, EnvError> {
        let bad = |what: String| Err(EnvError::InvalidEpoch(what));
        if !(1583..=9999).contains(&year) {
            return bad(format!("year {year} outside 1583–9999"));
        }
        if !(1..=12).contains(&month) {
            return bad(format!("month {month} outside 1–12"));
        }
        let dim = days_in_month(year, month);
        if day < 1 || day > dim {
            return bad(format!("day {day} outside 1–{dim} for {year}-{month:02}"));
        }
        if hour > 23 {
            return bad(format!("hour {hour} outside 0–23"));
        }
        if minute > 59 {
            return bad(format!("minute {minute} outside 0–59"));
        }
        let leap_ok = hour == 23 && minute == 59;
        let max_second = if leap_ok { 61.0 } else { 60.0 };
        if !(second >= 0.0 && second < max_second) {
            return bad(format!("second {second} outside [0, 60)"));
        }
        Ok(Epoch {
            year,
            month,
            day,
            hour,
            minute,
            second,
            jdn: julian_day_number(year, month, day),
        })
    }

    /// Parses `YYYY-MM-DDTHH:MM:SS[.fff][Z]`, the same with a space instead of `T`, or a bare
    /// `YYYY-MM-DD` (midnight). Times are UTC; no other offset than `Z` is accepted.
    pub fn parse(text: &str) -> Result<Epoch, EnvError> {
        let fail = |reason: &str| EnvError::EpochParse {
            input: text.to_string(),
            reason: reason.to_string(),
        };
        let s = text.trim();
        let s = s.strip_suffix('Z').unwrap_or(s);
        let (date, time) = match s.find(['T', ' ']) {
            Some(i) => (&s[..i], Some(s[i + 1..].trim_start())),
            None => (s, None),
        };
        let mut d = date.split('-');
        let (Some(y), Some(mo), Some(dd), None) = (d.next(), d.next(), d.next(), d.next()) else {
            return Err(fail("the date must be YYYY-MM-DD"));
        };
        let digits = |f: &str, n: usize| f.len() == n && f.bytes().all(|b| b.is_ascii_digit());
        if !(digits(y, 4) && digits(mo, 2) && digits(dd, 2)) {
            return Err(fail("the date must be YYYY-MM-DD"));
        }
        let num = |f: &str| f.parse::<u32>().map_err(|_| fail("not a number"));
        let year = y.parse::<i32>().map_err(|_| fail("bad year"))?;
        let (month, day) = (num(mo)?, num(dd)?);
        let (hour, minute, second) = match time {
            None => (0, 0, 0.0),
            Some(t) => {
                let mut f = t.split(':');
                let (Some(h), Some(mi), Some(sec), None) = (f.next(), f.next(), f.next(), f.next())
                else {
                    return Err(fail("the time must be HH:MM:SS"));
                };
                if !(digits(h, 2) && digits(mi, 2)) {
                    return Err(fail("the time must be HH:MM:SS"));
                }
                let (whole, frac) = sec.split_once('.').unwrap_or((sec, "0"));
                if !(digits(whole, 2)
                    && !frac.is_empty()
                    && frac.bytes().all(|b| b.is_ascii_digit()))
                {
                    return Err(fail("seconds must be SS or SS.fff"));
                }
                let second = sec.parse::<f64>().map_err(|_| fail("bad seconds"))?;
                (num(h)?, num(mi)?, second)
            }
        };
        Epoch::from_calendar(year, month, day, hour, minute, second)
    }

    /// Calendar fields (year, month, day, hour, minute, second) in UTC.
    pub fn calendar(&self) -> (i32, u32, u32, u32, u32, f64) {
        (
            self.year,
            self.month,
            self.day,
            self.hour,
            self.minute,
            self.second,
        )
    }

    /// Julian date (UTC), days. Resolution of the f64 result is about 40 µs.
    pub fn julian_date(&self) -> f64 {
        self.jdn as f64 - 0.5 + self.seconds_of_day() / 86_400.0
    }

    /// Days since J2000.0 (JD − 2451545.0), computed without the loss of forming the JD.
    pub fn days_since_j2000(&self) -> f64 {
        (self.jdn - 2_451_545) as f64 + (self.seconds_of_day() / 86_400.0 - 0.5)
    }

    /// IERS (2010) Earth rotation angle, rad in [0, 2π):
    /// ERA = 2π (0.7790572732640 + 1.00273781191135448 · (JD − 2451545.0)), with UT1 = UTC.
    pub fn earth_rotation_angle_rad(&self) -> f64 {
        // Split the whole days off first: they contribute whole turns (times 1) exactly,
        // leaving only the day fraction and the small 0.0027… term to round.
        let whole = (self.jdn - 2_451_545) as f64;
        let frac = self.seconds_of_day() / 86_400.0 - 0.5;
        let du = whole + frac;
        let turns = 0.779_057_273_264_0 + frac + 0.002_737_811_911_354_48 * du;
        turns.rem_euclid(1.0) * TAU
    }

    fn seconds_of_day(&self) -> f64 {
        f64::from(self.hour) * 3600.0 + f64::from(self.minute) * 60.0 + self.second
    }
}

fn is_leap(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

fn days_in_month(year: i32, month: u32) -> u32 {
    match month {
        2 if is_leap(year) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Julian day number of a Gregorian date (Fliegel & Van Flandern 1968, integer arithmetic).
fn julian_day_number(year: i32, month: u32, day: u32) -> i64 {
    let (y, m, d) = (i64::from(year), i64::from(month), i64::from(day));
    let a = (14 - m) / 12;
    let yy = y + 4800 - a;
    let mm = m + 12 * a - 3;
    d + (153 * mm + 2) / 5 + 365 * yy + yy / 4 - yy / 100 + yy / 400 - 32_045
}

/// Rotation taking ECEF components to ECI components: a turn by the Earth rotation angle
/// `era_rad` (rad) about the common z axis.
pub fn ecef_to_eci(era_rad: f64) -> Matrix3<f64> {
    let (s, c) = era_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation taking ECI components to ECEF components (transpose of [`ecef_to_eci`]).
pub fn eci_to_ecef(era_rad: f64) -> Matrix3<f64> {
    ecef_to_eci(era_rad).transpose()
}

/// The launch-inertial frame L of `DESIGN.md` §3.
///
/// Origin at the launch point at t = 0; x horizontal along the launch azimuth A (from north
/// toward east), y along the geodetic up (the ellipsoid normal), z = x × y. L is fixed in
/// inertial space from t = 0 (t in seconds from lift-off); the Earth turns under it. All
/// positions `r` are in L components relative to the L origin (m), velocities in m/s.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LaunchFrame {
    site: Geodetic,
    azimuth_rad: f64,
    epoch: Epoch,
    earth_rotates: bool,
    /// Earth rotation rate used, rad/s (0 when the Earth is held still).
    omega_e: f64,
    /// L → ECEF at t = 0 (columns: x_L, y_L, z_L in ECEF).
    c_l_ecef0: Matrix3<f64>,
    /// Earth's centre → launch point, L axes, m.
    r0: Vector3<f64>,
    /// Unit spin axis in L.
    pole: Vector3<f64>,
    /// Earth rotation vector in L, rad/s.
    omega: Vector3<f64>,
}

impl LaunchFrame {
    /// Sets the frame up at `site` with launch azimuth `azimuth_rad` (rad, from north toward
    /// east) at the UTC lift-off `epoch`; `earth_rotates = false` holds the Earth still
    /// (ω = 0) for simple cases while keeping the same geometry.
    pub fn new(site: Geodetic, azimuth_rad: f64, epoch: Epoch, earth_rotates: bool) -> Self {
        let enu = site.enu_to_ecef();
        let (e, n, u) = (enu.column(0), enu.column(1), enu.column(2));
        let (sa, ca) = azimuth_rad.sin_cos();
        let x = e * sa + n * ca;
        let z = e * ca - n * sa;
        let c_l_ecef0 = Matrix3::from_columns(&[x, u.into(), z]);
        let r0 = c_l_ecef0.transpose() * site.to_ecef();
        let pole = c_l_ecef0.transpose() * Vector3::z();
        let omega_e = if earth_rotates {
            OMEGA_EARTH_RAD_S
        } else {
            0.0
        };
        LaunchFrame {
            site,
            azimuth_rad,
            epoch,
            earth_rotates,
            omega_e,
            c_l_ecef0,
            r0,
            pole,
            omega: pole * omega_e,
        }
    }

    /// The launch site.
    pub fn site(&self) -> Geodetic {
        self.site
    }

    /// Launch azimuth, rad from north toward east.
    pub fn azimuth_rad(&self) -> f64 {
        self.azimuth_rad
    }

    /// Lift-off epoch (UTC).
    pub fn epoch(&self) -> Epoch {
        self.epoch
    }

    /// Whether the Earth rotates in this frame set-up.
    pub fn earth_rotates(&self) -> bool {
        self.earth_rotates
    }

    /// Earth's centre → launch point in L axes, m (the paper's R0).
    pub fn r0(&self) -> Vector3<f64> {
        self.r0
    }

    /// Earth rotation vector in L, rad/s: ωe (cos B cos A, sin B, −cos B sin A); zero when
    /// the Earth is held still.
    pub fn earth_rate(&self) -> Vector3<f64> {
        self.omega
    }

    /// Unit vector along the Earth's spin axis (toward the north pole) in L, defined even
    /// when the Earth is held still (gravity's J2 term needs it).
    pub fn pole(&self) -> Vector3<f64> {
        self.pole
    }

    /// Rotation taking L components to ECEF components at `t` s after lift-off.
    pub fn l_to_ecef(&self, t: f64) -> Matrix3<f64> {
        // ECEF has turned by ωe t about z relative to the ECEF axes frozen at lift-off.
        eci_to_ecef(self.omega_e * t) * self.c_l_ecef0
    }

    /// Rotation taking L components to ECI components (L is inertial: no time argument).
    pub fn l_to_eci(&self) -> Matrix3<f64> {
        ecef_to_eci(self.epoch.earth_rotation_angle_rad()) * self.c_l_ecef0
    }

    /// ECEF position (m) of the point at `r` (L, m) at time `t` (s).
    pub fn to_ecef(&self, r: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.l_to_ecef(t) * (self.r0 + r)
    }

    /// L position (m) of the ECEF position `r_ecef` (m) at time `t` (s); inverse of
    /// [`LaunchFrame::to_ecef`].
    pub fn from_ecef(&self, r_ecef: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.l_to_ecef(t).transpose() * r_ecef - self.r0
    }

    /// Height above the ellipsoid of the point at `r` (L, m), m. The Earth's turn about its
    /// axis leaves the height unchanged, so no time is needed (nor the turn's sine and cosine).
    pub fn altitude(&self, r: &Vector3<f64>) -> f64 {
        crate::env::wgs84::altitude_of_ecef(&self.ecef0(r))
    }

    /// The point at `r` (L, m) in the ECEF axes of lift-off, m: where it lies against the
    /// ellipsoid, which the Earth's turn about its axis does not change.
    fn ecef0(&self, r: &Vector3<f64>) -> Vector3<f64> {
        self.c_l_ecef0 * (self.r0 + r)
    }

    /// The meridian foot of the point at `r` (L, m), from which both its height
    /// ([`MeridianFoot::altitude`]) and its NED axes ([`LaunchFrame::ned_in_l_of`]) follow;
    /// `None` where `r` is not finite.
    pub fn foot(&self, r: &Vector3<f64>) -> Option<MeridianFoot> {
        MeridianFoot::of(&self.ecef0(r))
    }

    /// [`LaunchFrame::ned_in_l`] of the point whose foot is `foot`.
    pub fn ned_in_l_of(&self, foot: &MeridianFoot) -> Matrix3<f64> {
        self.c_l_ecef0.transpose() * foot.ned_to_ecef()
    }

    /// Geodetic coordinates of the point at `r` (L, m) at time `t` (s).
    pub fn geodetic(&self, r: &Vector3<f64>, t: f64) -> Geodetic {
        Geodetic::from_ecef(&self.to_ecef(r, t))
    }

    /// Local north, east and down unit vectors (the columns) at the point `r` (L, m) at
    /// time `t` (s), in L components: maps NED components to L components.
    ///
    /// They do not depend on `t`: the Earth turns about the axis of its ellipsoid, which
    /// carries each NED frame into the next meridian's, so a point fixed in L keeps its
    /// latitude and its NED axes in L. They are found in the ECEF axes of lift-off, without
    /// the turn's angle and without trigonometry ([`MeridianFoot::ned_to_ecef`]):
    /// with a wind, the local NED frame was a tenth of a dispersed flight's cost.
    pub fn ned_in_l(&self, r: &Vector3<f64>, _t: f64) -> Matrix3<f64> {
        self.foot(r)
            .map_or(Matrix3::from_element(f64::NAN), |f| self.ned_in_l_of(&f))
    }

    /// Velocity relative to the rotating Earth (and the air at rest on it), m/s:
    /// v − ω × (R0 + r), for inertial velocity `v` (L, m/s) at `r` (L, m).
    pub fn earth_relative_velocity(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        v - self.omega.cross(&(self.r0 + r))
    }

    /// Position (m) and inertial velocity (m/s) in L of the Earth-fixed launch point at time
    /// `t` (s), for a vehicle held on the pad; at t = 0 it is (0, ω × R0).
    pub fn pad_state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.from_ecef(&self.site.to_ecef(), t);
        (r, self.omega.cross(&(self.r0 + r)))
    }

    /// Inertial velocity in L (m/s) of a point at `r` (L, m) at `t` (s) that moves with
    /// Earth-relative velocity `v_ned` (north, east, down components, m/s).
    pub fn velocity_from_ned(
        &self,
        r: &Vector3<f64>,
        t: f64,
        v_ned: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.ned_in_l(r, t) * v_ned + self.omega.cross(&(self.r0 + r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AZ_DEG: f64 = 53.292_170_909_143;

    fn reference_frame() -> LaunchFrame {
        LaunchFrame::new(
            Geodetic::from_deg(30.0, 120.0, 0.0),
            AZ_DEG.to_radians(),
            Epoch::default(),
            true,
        )
    }

    #[test]
    fn julian_date_and_era_at_known_epochs() {
        let j2000 = Epoch::from_calendar(2000, 1, 1, 12, 0, 0.0).unwrap();
        assert_eq!(j2000.julian_date(), JD_J2000);
        assert_eq!(j2000, Epoch::default());
        // IERS Conventions (2010) eq. 5.15 at Du = 0.
        let era = j2000.earth_rotation_angle_rad();
        assert!((era - 0.779_057_273_264_0 * TAU).abs() < 1e-12);
        // Meeus, Astronomical Algorithms, ex. 7.a: 1957-10-04.81 is JD 2436116.31.
        let sputnik = Epoch::from_calendar(1957, 10, 4, 19, 26, 24.0).unwrap();
        assert!((sputnik.julian_date() - 2_436_116.31).abs() < 1e-9);
        // One sidereal rotation later, the ERA is the same; one solar day adds 0.9856°.
        let next_day = Epoch::from_calendar(2000, 1, 2, 12, 0, 0.0).unwrap();
        let gain = (next_day.earth_rotation_angle_rad() - era).rem_euclid(TAU);
        assert!((gain - 0.002_737_811_911_354_48 * TAU).abs() < 1e-12);
        // 2008-06-01 12:00 UTC: Du = 3074 days.
        let e = Epoch::parse("2008-06-01T12:00:00Z").unwrap();
        assert_eq!(e.days_since_j2000(), 3074.0);
        let expect = (0.779_057_273_264_0 + 1.002_737_811_911_354_5 * 3074.0_f64).rem_euclid(1.0);
        assert!((e.earth_rotation_angle_rad() - expect * TAU).abs() < 1e-9);
    }

    #[test]
    fn epoch_parsing_and_validation() {
        let a = Epoch::parse("2008-06-01T12:00:00Z").unwrap();
        let b = Epoch::parse("2008-06-01 12:00:00").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.calendar(), (2008, 6, 1, 12, 0, 0.0));
        let c = Epoch::parse(" 2008-06-01T12:00:30.25Z ").unwrap();
        assert_eq!(c.calendar().5, 30.25);
        assert_eq!(
            Epoch::parse("2008-06-01").unwrap().calendar(),
            (2008, 6, 1, 0, 0, 0.0)
        );
        assert!(Epoch::parse("2016-12-31T23:59:60.5Z").is_ok());
        for bad in [
            "",
            "2008-6-1 12:00:00",
            "2008-06-01T12:00",
            "2008-13-01T00:00:00Z",
            "2007-02-29T00:00:00Z",
            "2008-06-01T24:00:00Z",
            "2008-06-01T12:60:00Z",
            "2008-06-01T12:00:60Z",
            "2008-06-01T12:00:00+01:00",
            "2008-06-01T12:00:0x",
            "2008-06-01T12:00:00.Z",
            "１２３４-06-01",
        ] {
            assert!(Epoch::parse(bad).is_err(), "{bad:?} should fail");
        }
        assert!(Epoch::from_calendar(2008, 2, 29, 0, 0, 0.0).is_ok());
        assert!(Epoch::from_calendar(1900, 2, 29, 0, 0, 0.0).is_err());
        assert!(Epoch::from_calendar(2000, 1, 1, 0, 0, f64::NAN).is_err());
        assert!(Epoch::from_calendar(2000, 1, 1, 0, 0, -1.0).is_err());
        assert!(Epoch::from_calendar(1000, 1, 1, 0, 0, 0.0).is_err());
    }

    #[test]
    fn reference_site_r0_earth_rate_and_pad_velocity() {
        let l = reference_frame();
        // shared/reference/README.md §1.
        let r0_ref = Vector3::new(-11_060.558, 6_372_797.556, 14_834.646);
        assert!((l.r0() - r0_ref).amax() < 1e-3, "{:?}", l.r0());
        let (b, a) = (30f64.to_radians(), AZ_DEG.to_radians());
        let w = OMEGA_EARTH_RAD_S * Vector3::new(b.cos() * a.cos(), b.sin(), -b.cos() * a.sin());
        assert!((l.earth_rate() - w).norm() < 1e-18);
        assert!((l.pole().norm() - 1.0).abs() < 1e-15);
        let v0 = l.earth_rate().cross(&l.r0());
        // The paper's v(0) to 1 mm/s (its printed digits).
        assert!(
            (v0 - Vector3::new(323.184, 0.0, 240.963)).amax() < 1e-3,
            "{v0:?}"
        );
        let (r_pad, v_pad) = l.pad_state(0.0);
        assert_eq!(r_pad.norm(), 0.0);
        assert!((v_pad - v0).norm() < 1e-12);
    }

    #[test]
    fn launch_axes_are_orthonormal_right_handed_and_point_as_specified() {
        let l = reference_frame();
        let c = l.l_to_ecef(0.0);
        assert!((c.transpose() * c - Matrix3::identity()).norm() < 1e-15);
        assert!((c.determinant() - 1.0).abs() < 1e-15);
        let x: Vector3<f64> = c.column(0).into();
        let y: Vector3<f64> = c.column(1).into();
        let z: Vector3<f64> = c.column(2).into();
        assert!((x.cross(&y) - z).norm() < 1e-15);
        // y is the ellipsoid normal; x has azimuth A: its NED components are (cos A, sin A, 0).
        let ned = l.site().ned_to_ecef();
        assert!((y + ned.column(2)).norm() < 1e-15);
        let x_ned = ned.transpose() * x;
        let a = AZ_DEG.to_radians();
        assert!((x_ned - Vector3::new(a.cos(), a.sin(), 0.0)).norm() < 1e-15);
        // ned_in_l at the origin: up = y_L exactly, north·x = cos A.
        let m = l.ned_in_l(&Vector3::zeros(), 0.0);
        assert!((m.column(2) + Vector3::y()).norm() < 1e-12);
        assert!((m.column(0).x - a.cos()).abs() < 1e-12);
    }

    #[test]
    fn geodetic_of_the_origin_is_the_site() {
        let l = reference_frame();
        let g = l.geodetic(&Vector3::zeros(), 0.0);
        assert!((g.lat_deg() - 30.0).abs() < 1e-12);
        assert!((g.lon_deg() - 120.0).abs() < 1e-12);
        assert!(g.alt_m.abs() < 1e-6);
        // 1 km straight up along y_L is 1 km of geodetic height.
        let g = l.geodetic(&Vector3::new(0.0, 1000.0, 0.0), 0.0);
        assert!((g.alt_m - 1000.0).abs() < 1e-6 && (g.lat_deg() - 30.0).abs() < 1e-12);
    }

    #[test]
    fn a_point_moving_with_the_earth_keeps_its_geodetic_coordinates() {
        let l = reference_frame();
        let start = Geodetic::from_deg(31.0, 121.5, 2500.0);
        let mut r = l.from_ecef(&start.to_ecef(), 0.0);
        // Integrate dr/dt = ω × (R0 + r) (RK4, 1 s steps): the Earth-fixed motion seen in L.
        let f = |r: &Vector3<f64>| l.earth_rate().cross(&(l.r0() + r));
        for _ in 0..1000 {
            let k1 = f(&r);
            let k2 = f(&(r + k1 * 0.5));
            let k3 = f(&(r + k2 * 0.5));
            let k4 = f(&(r + k3));
            r += (k1 + k2 * 2.0 + k3 * 2.0 + k4) / 6.0;
        }
        let g = l.geodetic(&r, 1000.0);
        // RK4 error for a 0.073 rad arc in 1000 steps is ~1e-12 of the radius (≈ 1e-5 m).
        assert!((g.lat_rad - start.lat_rad).abs() < 1e-11);
        assert!((g.lon_rad - start.lon_rad).abs() < 1e-11);
        assert!((g.alt_m - start.alt_m).abs() < 1e-4);
        // The same point from pad_state-like closed form agrees with the integration.
        let closed = l.from_ecef(&start.to_ecef(), 1000.0);
        assert!((closed - r).norm() < 1e-4);
        // And the launch point's own pad state obeys the same law.
        let (rp, vp) = l.pad_state(1000.0);
        assert!(l.geodetic(&rp, 1000.0).alt_m.abs() < 1e-6);
        assert!(l.earth_relative_velocity(&rp, &vp).norm() < 1e-9);
    }

    #[test]
    fn round_trips_between_l_ecef_and_eci() {
        let l = reference_frame();
        let r = Vector3::new(12_345.0, 67_890.0, -4_321.0);
        for &t in &[0.0, 1.5, 600.0, 86_400.0] {
            let e = l.to_ecef(&r, t);
            assert!((l.from_ecef(&e, t) - r).norm() < 1e-8);
        }
        // ECI ← L equals ECI ← ECEF(t) ← L(t) for every t: L is inertial.
        let era0 = l.epoch().earth_rotation_angle_rad();
        for &t in &[0.0, 100.0, 5000.0] {
            let via_ecef = ecef_to_eci(era0 + OMEGA_EARTH_RAD_S * t) * l.l_to_ecef(t);
            assert!((via_ecef - l.l_to_eci()).norm() < 1e-14);
        }
        let m = ecef_to_eci(1.234);
        assert!((eci_to_ecef(1.234) * m - Matrix3::identity()).norm() < 1e-15);
        // A point on the x axis of ECEF appears at longitude ERA in ECI.
        let p = m * Vector3::x();
        assert!((p.y.atan2(p.x) - 1.234).abs() < 1e-15);
    }

    #[test]
    fn a_point_fixed_in_l_keeps_its_ned_axes_as_the_earth_turns() {
        // The NED axes in L, found without the Earth's turn, are those of the point's
        // geodetic coordinates in the turned ECEF frame, at any time, carried back into L.
        let l = reference_frame();
        for r in [
            Vector3::zeros(),
            Vector3::new(50_000.0, 30_000.0, 2_000.0),
            Vector3::new(-8e5, 2e5, 4e5),
        ] {
            for t in [0.0, 12.0, 3600.0, 43_082.0] {
                let turned = l.l_to_ecef(t).transpose() * l.geodetic(&r, t).ned_to_ecef();
                let worst = (l.ned_in_l(&r, t) - turned).abs().max();
                assert!(worst < 1e-14, "r {r:?} t {t}: {worst:e}");
            }
        }
    }

    #[test]
    fn velocity_from_ned_and_earth_relative_velocity_are_inverse() {
        let l = reference_frame();
        let r = Vector3::new(50_000.0, 30_000.0, 2_000.0);
        let v_ned = Vector3::new(10.0, -20.0, 3.0);
        let v = l.velocity_from_ned(&r, 12.0, &v_ned);
        let back = l.ned_in_l(&r, 12.0).transpose() * l.earth_relative_velocity(&r, &v);
        assert!((back - v_ned).norm() < 1e-12);
    }

    #[test]
    fn a_still_earth_has_no_rate_but_keeps_the_pole() {
        let l = LaunchFrame::new(
            Geodetic::from_deg(30.0, 120.0, 0.0),
            AZ_DEG.to_radians(),
            Epoch::default(),
            false,
        );
        assert_eq!(l.earth_rate(), Vector3::zeros());
        assert!((l.pole() - reference_frame().pole()).norm() < 1e-15);
        assert_eq!(l.l_to_ecef(1000.0), l.l_to_ecef(0.0));
        assert_eq!(l.pad_state(50.0).1, Vector3::zeros());
    }
}

//! The sun's position in the sky for a place and a UTC instant.
//!
//! The method is the one of NOAA's Solar Calculator (its spreadsheet's equations), which is
//! Jean Meeus's *Astronomical Algorithms* (2nd ed., 1998): the Julian day of chapter 7, the
//! "lower accuracy" solar coordinates of chapter 25 (geometric mean longitude and anomaly, the
//! equation of the centre, the aberration and nutation correction to the apparent longitude,
//! and the obliquity corrected for nutation), and the equation of time of chapter 28
//! (Smart's series, eq. 28.3). Meeus gives the chapter-25 method an accuracy of 0.01° in the
//! sun's coordinates; the elevation and azimuth inherit it (a few hundredths of a degree at
//! most, away from the zenith where the azimuth is undefined).
//!
//! Simplifications, all well below that accuracy: the instant is used as Terrestrial Time
//! (ΔT ≈ 70 s moves the sun 0.0008° along the ecliptic) and as UT1 (|UT1 − UTC| < 0.9 s, 0.004°
//! of hour angle); the observer is at the earth's centre (the solar parallax is 0.0024°).
//! Atmospheric **refraction is not applied**: the elevation is the geometric one (near the
//! horizon the visible sun stands about 0.5° higher).

use glam::DVec3;

/// The sun's position seen from a place on earth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolarAngles {
    /// Geometric elevation above the horizon, degrees (−90 to 90; negative at night).
    /// Atmospheric refraction is not applied.
    pub elevation_deg: f64,
    /// Azimuth from north, clockwise (east = 90), degrees in [0, 360).
    pub azimuth_deg: f64,
}

impl SolarAngles {
    /// Unit vector towards the sun in a local frame with +Z zenith, +Y north, +X east.
    pub fn direction(&self) -> DVec3 {
        let (e, a) = (
            self.elevation_deg.to_radians(),
            self.azimuth_deg.to_radians(),
        );
        DVec3::new(e.cos() * a.sin(), e.cos() * a.cos(), e.sin())
    }
}

/// Years [`sun_position`] accepts: NOAA states its equations for 1901–2099; the polynomial
/// terms are fitted about the year 2000, so this range keeps them where they were checked.
const YEARS: std::ops::RangeInclusive<i32> = 1901..=2099;

/// The sun's position at latitude `latitude_deg` (degrees, north positive), longitude
/// `longitude_deg` (degrees, east positive) and the UTC instant
/// `utc = (year, month, day, hour, minute, second)`, by the NOAA / Meeus method described in
/// the module documentation (about 0.01°; refraction not applied).
///
/// Errors, each with its fix: a latitude outside [−90, 90] or a longitude outside
/// [−180, 180] (or either not finite), a year outside 1901–2099, a month outside 1–12, a day
/// that the month does not have (leap years by the Gregorian rule), an hour outside 0–23, a
/// minute outside 0–59, a second outside [0, 60] (60 admits a leap second) or not finite.
pub fn sun_position(
    latitude_deg: f64,
    longitude_deg: f64,
    utc: (i32, u32, u32, u32, u32, f64),
) -> Result<SolarAngles, String> {
    let (year, month, day, hour, minute, second) = utc;
    if !(latitude_deg.is_finite() && (-90.0..=90.0).contains(&latitude_deg)) {
        return Err(format!(
            "latitude {latitude_deg}° is outside [−90°, 90°]. Fix: give the latitude in degrees, \
             north positive (e.g. 51.5 for London, −33.9 for Sydney)"
        ));
    }
    if !(longitude_deg.is_finite() && (-180.0..=180.0).contains(&longitude_deg)) {
        return Err(format!(
            "longitude {longitude_deg}° is outside [−180°, 180°]. Fix: give the longitude in \
             degrees, east positive (e.g. −0.13 for London, 151.2 for Sydney; subtract 360 from \
             a longitude measured 0–360° east)"
        ));
    }
    if !YEARS.contains(&year) {
        return Err(format!(
            "year {year} is outside {}–{}, where the solar position equations are valid. Fix: \
             give a year in that range",
            YEARS.start(),
            YEARS.end()
        ));
    }
    if !(1..=12).contains(&month) {
        return Err(format!(
            "month {month} does not exist. Fix: give the month as 1 (January) to 12 (December)"
        ));
    }
    let last_day = days_in_month(year, month);
    if !(1..=last_day).contains(&day) {
        return Err(format!(
            "day {day} does not exist in month {month} of {year}, which has {last_day} days. \
             Fix: give a day from 1 to {last_day}"
        ));
    }
    if hour > 23 {
        return Err(format!(
            "hour {hour} is outside 0–23. Fix: give the UTC hour on the 24-hour clock (24:00 is \
             0:00 of the next day)"
        ));
    }
    if minute > 59 {
        return Err(format!(
            "minute {minute} is outside 0–59. Fix: give the minute of the hour"
        ));
    }
    if !(second.is_finite() && (0.0..=60.0).contains(&second)) {
        return Err(format!(
            "second {second} is outside [0, 60]. Fix: give the second of the minute (60 only \
             for a leap second)"
        ));
    }
    let day_fraction = (f64::from(hour) * 3600.0 + f64::from(minute) * 60.0 + second) / 86_400.0;
    let jd = julian_day(year, month, f64::from(day) + day_fraction);
    let coordinates = solar_coordinates(jd);
    Ok(local_angles(
        latitude_deg,
        longitude_deg,
        day_fraction * 1440.0,
        coordinates,
    ))
}

/// Days in `month` of `year`, Gregorian calendar.
fn days_in_month(year: i32, month: u32) -> u32 {
    match month {
        4 | 6 | 9 | 11 => 30,
        2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        2 => 28,
        _ => 31,
    }
}

/// Julian day of a Gregorian date whose `day` carries the time as a fraction (Meeus eq. 7.1).
fn julian_day(year: i32, month: u32, day: f64) -> f64 {
    // January and February count as months 13 and 14 of the year before, so that the leap
    // day falls at the end of the counting year.
    let (y, m) = if month <= 2 {
        (f64::from(year - 1), f64::from(month + 12))
    } else {
        (f64::from(year), f64::from(month))
    };
    let a = (y / 100.0).floor();
    let b = 2.0 - a + (a / 4.0).floor();
    (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + day + b - 1524.5
}

/// The sun's equatorial coordinates that the local position needs.
#[derive(Clone, Copy, Debug)]
struct SolarCoordinates {
    /// Apparent ecliptic longitude, degrees; only the test against Meeus's worked example
    /// reads it (the declination is computed from it before it is stored).
    #[cfg_attr(not(test), allow(dead_code))]
    apparent_longitude_deg: f64,
    /// Declination, degrees.
    declination_deg: f64,
    /// Equation of time (apparent minus mean solar time), minutes.
    equation_of_time_min: f64,
}

/// Meeus chapter 25 (lower accuracy) and eq. 28.3 at Julian day `jd`.
fn solar_coordinates(jd: f64) -> SolarCoordinates {
    let t = (jd - 2_451_545.0) / 36_525.0;
    let l0 = (280.466_46 + t * (36_000.769_83 + t * 0.000_303_2)).rem_euclid(360.0);
    let m = 357.529_11 + t * (35_999.050_29 - 0.000_153_7 * t);
    let e = 0.016_708_634 - t * (0.000_042_037 + 0.000_000_126_7 * t);
    let m_rad = m.to_radians();
    let centre = m_rad.sin() * (1.914_602 - t * (0.004_817 + 0.000_014 * t))
        + (2.0 * m_rad).sin() * (0.019_993 - 0.000_101 * t)
        + (3.0 * m_rad).sin() * 0.000_289;
    let true_longitude = l0 + centre;
    // Ω, the longitude of the moon's ascending node: the main nutation term.
    let omega = (125.04 - 1934.136 * t).to_radians();
    let apparent_longitude = true_longitude - 0.005_69 - 0.004_78 * omega.sin();
    let mean_obliquity =
        23.0 + (26.0 + (21.448 - t * (46.815 + t * (0.000_59 - t * 0.001_813))) / 60.0) / 60.0;
    let obliquity = (mean_obliquity + 0.002_56 * omega.cos()).to_radians();
    let lambda = apparent_longitude.to_radians();
    let declination = (obliquity.sin() * lambda.sin()).asin();
    let y = (obliquity / 2.0).tan().powi(2);
    let l0_rad = l0.to_radians();
    let eot_rad = y * (2.0 * l0_rad).sin() - 2.0 * e * m_rad.sin()
        + 4.0 * e * y * m_rad.sin() * (2.0 * l0_rad).cos()
        - 0.5 * y * y * (4.0 * l0_rad).sin()
        - 1.25 * e * e * (2.0 * m_rad).sin();
    SolarCoordinates {
        apparent_longitude_deg: apparent_longitude.rem_euclid(360.0),
        declination_deg: declination.to_degrees(),
        // One degree of the earth's rotation is four minutes of time.
        equation_of_time_min: 4.0 * eot_rad.to_degrees(),
    }
}

/// Elevation and azimuth at a place, `utc_minutes` after 0:00 UTC, from the sun's coordinates.
fn local_angles(
    latitude_deg: f64,
    longitude_deg: f64,
    utc_minutes: f64,
    c: SolarCoordinates,
) -> SolarAngles {
    // Apparent solar time at the place: the mean time of its meridian (4 min per degree of
    // longitude) corrected by the equation of time; the hour angle is 0 at local noon.
    let true_solar_minutes =
        (utc_minutes + c.equation_of_time_min + 4.0 * longitude_deg).rem_euclid(1440.0);
    let hour_angle = (true_solar_minutes / 4.0 - 180.0).to_radians();
    let (phi, delta) = (latitude_deg.to_radians(), c.declination_deg.to_radians());
    // The sun's unit vector in east–north–up coordinates, by rotating the equatorial vector
    // (hour angle, declination) through the colatitude; atan2 of its horizontal components
    // gives the azimuth without the quadrant cases of the arccos form, also at the poles.
    let east = -delta.cos() * hour_angle.sin();
    let north = delta.sin() * phi.cos() - delta.cos() * phi.sin() * hour_angle.cos();
    let up = phi.sin() * delta.sin() + phi.cos() * delta.cos() * hour_angle.cos();
    SolarAngles {
        elevation_deg: up.clamp(-1.0, 1.0).asin().to_degrees(),
        azimuth_deg: east.atan2(north).to_degrees().rem_euclid(360.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (year, month, day, hour, minute, second), UTC.
    type Utc = (i32, u32, u32, u32, u32, f64);

    fn coordinates_at(utc: (i32, u32, u32, u32, u32, f64)) -> SolarCoordinates {
        let (y, mo, d, h, mi, s) = utc;
        let fraction = (f64::from(h) * 3600.0 + f64::from(mi) * 60.0 + s) / 86_400.0;
        solar_coordinates(julian_day(y, mo, f64::from(d) + fraction))
    }

    #[test]
    fn julian_day_matches_meeus_examples() {
        // Meeus, example 7.a: 1957 October 4.81 = JD 2436116.31; J2000.0 = 2451545.0.
        assert!((julian_day(1957, 10, 4.81) - 2_436_116.31).abs() < 1e-6);
        assert!((julian_day(2000, 1, 1.5) - 2_451_545.0).abs() < 1e-9);
        // Example 7.a's companion: 1988 January 27.0 = 2447187.5 (tests the month shift).
        assert!((julian_day(1988, 1, 27.0) - 2_447_187.5).abs() < 1e-9);
    }

    #[test]
    fn meeus_example_25a_and_28b() {
        // Meeus example 25.a (the method implemented here, at 1992 October 13.0 TD): apparent
        // longitude λ = 199.90895°, declination δ = −7.78507°. The same arithmetic, so only
        // rounding of the printed values separates us: 2e-4°.
        let c = coordinates_at((1992, 10, 13, 0, 0, 0.0));
        assert!(
            (c.apparent_longitude_deg - 199.908_95).abs() < 2e-4,
            "{c:?}"
        );
        assert!((c.declination_deg - -7.785_07).abs() < 2e-4, "{c:?}");
        // Example 28.b, the same instant: the equation of time is 13 min 42.6 s by the full
        // theory. Smart's series (eq. 28.3) with the low-accuracy coordinates agrees to a few
        // seconds of time: 0.1 min.
        assert!(
            (c.equation_of_time_min - (13.0 + 42.6 / 60.0)).abs() < 0.1,
            "{c:?}"
        );
    }

    #[test]
    fn declination_at_the_solstices_and_the_equinox() {
        // Instants of the 2024 solstices and equinox (to the minute, as almanacs give them):
        // the declination is then ±ε, the obliquity of date (23.436° mean, ±0.0025° nutation,
        // hence 23.44 ± 0.01°), and 0 at the equinox. A minute of error in the instant moves
        // δ by 0.0003° at the equinox and by nothing measurable at the solstices.
        let june = coordinates_at((2024, 6, 20, 20, 51, 0.0));
        assert!((june.declination_deg - 23.44).abs() < 0.01, "{june:?}");
        let december = coordinates_at((2024, 12, 21, 9, 21, 0.0));
        assert!(
            (december.declination_deg + 23.44).abs() < 0.01,
            "{december:?}"
        );
        let march = coordinates_at((2024, 3, 20, 3, 6, 0.0));
        assert!(march.declination_deg.abs() < 0.01, "{march:?}");
    }

    #[test]
    fn equinox_noon_elevation_is_ninety_minus_latitude() {
        // 2024 March 20 at Greenwich: the equinox was at 03:06 UTC and the declination moves
        // 0.39°/day then, so at noon (about 12:07 UTC) δ ≈ +0.15°. The highest elevation of the
        // day is 90° − |φ − δ|, which differs from 90° − |φ| by at most 0.15°: tolerance 0.2°.
        // The scan in 10 s steps misses the peak by less than 0.01° even overhead.
        for latitude in [-70.0, -35.0, 0.0, 20.0, 51.5, 80.0] {
            let noon_elevation = (0..450)
                .map(|k| {
                    let seconds = 11.5 * 3600.0 + f64::from(k) * 10.0;
                    let (h, rest) = ((seconds / 3600.0) as u32, seconds % 3600.0);
                    let utc = (2024, 3, 20, h, (rest / 60.0) as u32, rest % 60.0);
                    sun_position(latitude, 0.0, utc)
                        .expect("valid input")
                        .elevation_deg
                })
                .fold(f64::NEG_INFINITY, f64::max);
            let expected: f64 = 90.0 - f64::abs(latitude);
            assert!(
                (noon_elevation - expected).abs() < 0.2,
                "latitude {latitude}: {noon_elevation}"
            );
        }
    }

    /// An independent estimate of the sun's position: the *Astronomical Almanac*'s "low
    /// precision formulas for the sun" (mean longitude and anomaly linear in the days since
    /// J2000.0, a two-term equation of the centre, precision 0.01° for 1950–2050), the right
    /// ascension from the longitude, and the hour angle from Greenwich mean sidereal time, so
    /// that neither Meeus's polynomials, the equation of time nor our Julian day enter. The
    /// days since 2000 January 1, 12:00 UTC are counted from the calendar directly.
    fn almanac(latitude: f64, longitude: f64, utc: (i32, u32, u32, u32, u32, f64)) -> (f64, f64) {
        let (year, month, day, hour, minute, second) = utc;
        let whole_days: i64 = (2000..year)
            .map(|y| if days_in_month(y, 2) == 29 { 366 } else { 365 })
            .sum::<i64>()
            + (1..month)
                .map(|m| i64::from(days_in_month(year, m)))
                .sum::<i64>()
            + i64::from(day)
            - 1;
        let hours = f64::from(hour) + f64::from(minute) / 60.0 + second / 3600.0;
        let n = whole_days as f64 + (hours - 12.0) / 24.0;
        let mean_longitude = 280.460 + 0.985_647_4 * n;
        let g = (357.528 + 0.985_600_3 * n).to_radians();
        let lambda = (mean_longitude + 1.915 * g.sin() + 0.020 * (2.0 * g).sin()).to_radians();
        let epsilon = (23.439 - 0.000_000_4 * n).to_radians();
        let right_ascension = (epsilon.cos() * lambda.sin()).atan2(lambda.cos());
        let declination = (epsilon.sin() * lambda.sin()).asin();
        let sidereal = 280.460_618_37 + 360.985_647_366_29 * n;
        let hour_angle = (sidereal + longitude).to_radians() - right_ascension;
        let phi = latitude.to_radians();
        let sin_alt =
            phi.sin() * declination.sin() + phi.cos() * declination.cos() * hour_angle.cos();
        let alt = sin_alt.asin();
        // The textbook arccos form of the azimuth, with the afternoon half mirrored: a
        // different route from the atan2 of the code under test.
        let cos_az = (declination.sin() - sin_alt * phi.sin()) / (alt.cos() * phi.cos());
        let mut az = cos_az.clamp(-1.0, 1.0).acos().to_degrees();
        if hour_angle.sin() > 0.0 {
            az = 360.0 - az;
        }
        (alt.to_degrees(), az)
    }

    #[test]
    fn almanac_examples_agree_with_an_independent_method() {
        // Both methods claim about 0.01° in the sun's coordinates; elevation and azimuth
        // inherit errors of that order (the azimuth's more where the sun is high: an error d
        // across the sky moves the azimuth by d / cos(elevation)), so 0.05° in both.
        let cases = [
            // London, midsummer noon UTC.
            (51.5074, -0.1278, (2024, 6, 21, 12, 0, 0.0)),
            // New York, an autumn morning (16:30 UTC = 11:30 EST).
            (40.7128, -74.006, (2023, 11, 5, 16, 30, 0.0)),
            // Sydney, a summer afternoon (03:00 UTC = 14:00 AEDT).
            (-33.8688, 151.2093, (2025, 2, 10, 3, 0, 0.0)),
            // Tromsø, the midnight sun (23:00 UTC ≈ local solar midnight).
            (69.6492, 18.9553, (2022, 6, 25, 23, 0, 0.0)),
        ];
        for (lat, lon, utc) in cases {
            let ours = sun_position(lat, lon, utc).expect("valid input");
            let (elevation, azimuth) = almanac(lat, lon, utc);
            let daz = (ours.azimuth_deg - azimuth + 540.0).rem_euclid(360.0) - 180.0;
            assert!(
                (ours.elevation_deg - elevation).abs() < 0.05 && daz.abs() < 0.05,
                "{lat}, {lon}, {utc:?}: ours {ours:?}, almanac ({elevation}, {azimuth})"
            );
        }
        // Sanity of the cases themselves: London's midsummer sun stands 90 − 51.5 + 23.4 ≈ 62°
        // high, nearly south; Tromsø's midnight sun is low in the north, above the horizon.
        let london = sun_position(51.5074, -0.1278, cases[0].2).expect("valid input");
        assert!(
            (london.elevation_deg - 61.9).abs() < 0.3 && (london.azimuth_deg - 180.0).abs() < 3.0
        );
        let tromso = sun_position(69.6492, 18.9553, cases[3].2).expect("valid input");
        assert!(tromso.elevation_deg > 0.0 && tromso.elevation_deg < 5.0);
        assert!(tromso.azimuth_deg < 20.0 || tromso.azimuth_deg > 340.0);
    }

    #[test]
    fn direction_points_east_north_and_up() {
        let east = SolarAngles {
            elevation_deg: 0.0,
            azimuth_deg: 90.0,
        };
        assert!((east.direction() - DVec3::X).length() < 1e-12);
        let north = SolarAngles {
            elevation_deg: 30.0,
            azimuth_deg: 0.0,
        };
        let d = north.direction();
        assert!((d - DVec3::new(0.0, 0.75f64.sqrt(), 0.5)).length() < 1e-12);
        let up = SolarAngles {
            elevation_deg: 90.0,
            azimuth_deg: 123.0,
        };
        assert!((up.direction() - DVec3::Z).length() < 1e-12);
        // A morning sun is in the east: direction's x > 0.
        let morning = sun_position(0.0, 0.0, (2024, 3, 20, 8, 0, 0.0)).expect("valid input");
        // At 08:00 local solar time the hour angle is −60°: elevation ≈ 30°, azimuth ≈ 90°,
        // so x ≈ cos 30° = 0.87.
        assert!(morning.direction().x > 0.85 && (morning.direction().length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_refused_with_a_fix() {
        let ok = (2024, 3, 20, 12, 0, 0.0);
        let cases: [(f64, f64, Utc, &str); 10] = [
            (91.0, 0.0, ok, "latitude"),
            (f64::NAN, 0.0, ok, "latitude"),
            (0.0, 181.0, ok, "longitude"),
            (0.0, 0.0, (1800, 3, 20, 12, 0, 0.0), "year"),
            (0.0, 0.0, (2024, 13, 20, 12, 0, 0.0), "month"),
            (0.0, 0.0, (2023, 2, 29, 12, 0, 0.0), "28 days"),
            (0.0, 0.0, (2024, 4, 31, 12, 0, 0.0), "30 days"),
            (0.0, 0.0, (2024, 3, 20, 24, 0, 0.0), "hour"),
            (0.0, 0.0, (2024, 3, 20, 12, 60, 0.0), "minute"),
            (0.0, 0.0, (2024, 3, 20, 12, 0, -1.0), "second"),
        ];
        for (lat, lon, utc, word) in cases {
            let err = sun_position(lat, lon, utc).expect_err("bad input");
            assert!(err.contains(word) && err.contains("Fix:"), "{err}");
        }
        assert!(sun_position(0.0, 0.0, (2024, 2, 29, 12, 0, 60.0)).is_ok());
        assert!(sun_position(-90.0, 180.0, (2000, 2, 29, 0, 0, 0.0)).is_ok());
    }
}

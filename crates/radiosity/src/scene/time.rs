//! ISO 8601 instants with a UTC offset, for the sun's position: "2026-06-21T12:00:00Z",
//! "2026-06-21T14:00+02:00", "2026-06-21 12:00:30.5-05:00". Local time without an offset is
//! refused, since the sun's position depends on the hour in UTC.

/// A UTC instant: year, month, day, hour, minute, second.
pub type Utc = (i32, u32, u32, u32, u32, f64);

/// Days since 1970-01-01 of a proleptic Gregorian date (Hinnant's `days_from_civil`).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The date of a day count since 1970-01-01 (Hinnant's `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(month <= 2), month, day)
}

fn days_in_month(year: i64, month: i64) -> i64 {
    days_from_civil(year + i64::from(month == 12), month % 12 + 1, 1)
        - days_from_civil(year, month, 1)
}

fn number(text: &str, what: &str) -> Result<i64, String> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!("the {what} {text:?} is not a number"));
    }
    text.parse()
        .map_err(|_| format!("the {what} {text:?} is not a number"))
}

/// Parses an instant with its offset and converts it to UTC.
pub fn parse_utc(text: &str) -> Result<Utc, String> {
    let text = text.trim();
    let (date, rest) = text
        .split_once(['T', 't', ' '])
        .ok_or("a date and a time separated by \"T\" are needed")?;
    let mut date_parts = date.splitn(3, '-');
    let (Some(y), Some(mo), Some(d)) = (date_parts.next(), date_parts.next(), date_parts.next())
    else {
        return Err("the date must be YYYY-MM-DD".into());
    };
    let (year, month, day) = (number(y, "year")?, number(mo, "month")?, number(d, "day")?);
    if !(1..=12).contains(&month) || day < 1 || day > days_in_month(year, month) {
        return Err(format!("{date} is not a date"));
    }
    let (clock, offset_minutes) = if let Some(clock) = rest.strip_suffix(['Z', 'z']) {
        (clock, 0)
    } else if let Some(at) = rest.rfind(['+', '-']) {
        let (clock, offset) = rest.split_at(at);
        let sign = if offset.starts_with('-') { -1 } else { 1 };
        let (h, m) = offset[1..].split_once(':').unwrap_or((&offset[1..], "00"));
        let (h, m) = (number(h, "offset's hours")?, number(m, "offset's minutes")?);
        if h > 18 || m > 59 {
            return Err(format!("the offset {offset} is out of range"));
        }
        (clock, sign * (h * 60 + m))
    } else {
        return Err("the time has no UTC offset (\"Z\" or \"+HH:MM\")".into());
    };
    let mut clock_parts = clock.splitn(3, ':');
    let (Some(h), Some(mi)) = (clock_parts.next(), clock_parts.next()) else {
        return Err("the time must be HH:MM or HH:MM:SS".into());
    };
    let (hour, minute) = (number(h, "hour")?, number(mi, "minute")?);
    let second: f64 = match clock_parts.next() {
        None => 0.0,
        Some(s) => s
            .parse()
            .ok()
            .filter(|s: &f64| s.is_finite() && (0.0..60.0).contains(s))
            .ok_or(format!("the second {s:?} is not a number below 60"))?,
    };
    if hour > 23 || minute > 59 {
        return Err(format!("{clock} is not a time of day"));
    }
    let minutes = days_from_civil(year, month, day) * 1440 + hour * 60 + minute - offset_minutes;
    let (y, mo, d) = civil_from_days(minutes.div_euclid(1440));
    let in_day = minutes.rem_euclid(1440);
    let year = i32::try_from(y).map_err(|_| format!("the year {y} is out of range"))?;
    Ok((
        year,
        mo as u32,
        d as u32,
        (in_day / 60) as u32,
        (in_day % 60) as u32,
        second,
    ))
}

#[cfg(test)]
mod tests {
    use super::parse_utc;

    #[test]
    fn offsets_convert_to_utc_across_days_and_years() {
        assert_eq!(
            parse_utc("2026-06-21T12:00:00Z"),
            Ok((2026, 6, 21, 12, 0, 0.0))
        );
        assert_eq!(
            parse_utc("2026-06-21T14:30+02:00"),
            Ok((2026, 6, 21, 12, 30, 0.0))
        );
        assert_eq!(
            parse_utc("2026-12-31T20:00-05:00"),
            Ok((2027, 1, 1, 1, 0, 0.0))
        );
        assert_eq!(
            parse_utc("2024-03-01T00:15+01:00"),
            Ok((2024, 2, 29, 23, 15, 0.0))
        );
        assert_eq!(
            parse_utc("2026-06-21 06:00:30.5Z"),
            Ok((2026, 6, 21, 6, 0, 30.5))
        );
    }

    #[test]
    fn bad_instants_say_what_is_wrong() {
        for (text, says) in [
            ("2026-06-21T12:00", "offset"),
            ("2026-02-29T12:00Z", "not a date"),
            ("2026-06-21", "\"T\""),
            ("2026-06-21T25:00Z", "not a time"),
            ("2026-06-21T12:00+24:00", "out of range"),
            ("2026-xx-21T12:00Z", "month"),
        ] {
            let error = parse_utc(text).expect_err(text);
            assert!(error.contains(says), "{text}: {error}");
        }
    }
}

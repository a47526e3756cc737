//! EULUMDAT (`.ldt`) files, the European photometry format that Axel Stockmar described in
//! 1990, in the field list commonly published for it since.
//!
//! The format is a fixed sequence of one field per line:
//!
//! | line | field |
//! |------|-------|
//! | 1 | company, data bank, version |
//! | 2 | type indicator Ityp (0..3) |
//! | 3 | symmetry indicator Isym (0..4) |
//! | 4, 5 | number of C planes Mc over the full circle, their spacing Dc |
//! | 6, 7 | number of γ angles Ng in each plane, their spacing Dg |
//! | 8..12 | measurement report, luminaire name, luminaire number, file name, date/user |
//! | 13..15 | luminaire length/diameter, width (0: round), height, in mm |
//! | 16..21 | luminous area length/diameter, width (0: round), height at C0, C90, C180, C270, mm |
//! | 22..25 | downward flux fraction %, light output ratio LOR %, intensity conversion factor, tilt |
//! | 26 | number n of lamp sets |
//! | 26a..f | for each set: number of lamps, lamp type, total luminous flux of its lamps (lm), colour, colour rendering, wattage |
//! | then | 10 direct ratios, the Mc C angles, the Ng γ angles, the intensities in cd/klm |
//!
//! The symmetry indicator says which C planes the intensities are given for, all γ angles of
//! one plane after the other: Isym 0 all Mc planes (no symmetry), 1 the C0 plane alone
//! (rotational symmetry about the vertical axis), 2 C0..C180 (symmetric about the C0–C180
//! plane), 3 C270..C360..C90 (about the C90–C270 plane), 4 C0..C90 (about both planes). The
//! C and γ angles are read from the file's lists, not from Dc and Dg.
//!
//! Intensities are per 1000 lm of lamp flux. The lamp flux is the sum over the lamp sets of
//! field 26c, which is the total flux of all the lamps in the set (so it is not multiplied by
//! the number of lamps again), and the intensities are multiplied by it / 1000 and by the
//! conversion factor of line 24 (a factor 0, which some writers leave there, is taken as 1).
//! The luminaire flux the file states is that lamp flux × LOR / 100. A negative number of
//! lamps is how some writers mark absolute photometry (LED luminaires, whose lamps cannot be
//! measured alone): the flux field then is the luminaire's own flux, the intensities are still
//! per 1000 lm of it, and it is the stated flux as it is, without LOR.
//!
//! Numbers may use a decimal comma (`0,5`), as files written with German settings do.

use super::distribution::{Symmetry, expand_symmetry};
use super::{
    CandelaDistribution, Photometry, PhotometryFormat, Reader, ascending_within, line_error,
    parse_number, strip_bom, tokens,
};
use crate::error::Result;

/// The fixed lines the layout has before the lamp sets (line 26 is the number of sets).
const FIXED_LINES: usize = 26;
/// Fields per lamp set (26a..26f).
const LINES_PER_LAMP_SET: usize = 6;
/// Direct ratios, for room indices 0.60 .. 5.00.
const DIRECT_RATIOS: usize = 10;

/// Parses the text of a EULUMDAT file; `file` names it in messages.
pub fn parse_eulumdat(text: &str, file: &str) -> Result<Photometry> {
    let lines: Vec<&str> = strip_bom(text).lines().collect();
    let fields = Fields {
        file,
        lines: &lines,
    };

    let (_ityp, _) = fields.integer(2, "type indicator Ityp", 0..=3)?;
    let (isym, _) = fields.integer(3, "symmetry indicator Isym", 0..=4)?;
    let (mc, _) = fields.integer(4, "number of C planes Mc", 1..=100_000)?;
    fields.number(5, "distance between C planes Dc")?;
    let (ng, _) = fields.integer(
        6,
        "number of luminous intensities per C plane Ng",
        2..=100_000,
    )?;
    fields.number(7, "distance between luminous intensities Dg")?;
    let description = fields.text(9, "luminaire name")?.trim().to_string();
    for (line, what) in [
        (13, "length/diameter of the luminaire"),
        (14, "width of the luminaire"),
        (15, "height of the luminaire"),
    ] {
        fields.number(line, what)?;
    }
    let length = fields.non_negative(16, "length/diameter of the luminous area")?;
    let width = fields.non_negative(17, "width of the luminous area")?;
    let height = fields.non_negative(18, "height of the luminous area at C0")?;
    for (line, what) in [
        (19, "height of the luminous area at C90"),
        (20, "height of the luminous area at C180"),
        (21, "height of the luminous area at C270"),
        (22, "downward flux fraction DFF"),
    ] {
        fields.number(line, what)?;
    }
    let lor = fields.non_negative(23, "light output ratio LOR")?;
    let conversion = match fields.non_negative(24, "conversion factor for luminous intensities")? {
        0.0 => 1.0,
        factor => factor,
    };
    fields.number(25, "tilt of the luminaire during measurement")?;
    let (sets, _) = fields.integer(26, "number of lamp sets", 1..=1000)?;

    let mut lamp_flux = 0.0;
    let mut absolute = false;
    for set in 0..sets as usize {
        let first = FIXED_LINES + 1 + set * LINES_PER_LAMP_SET;
        let (lamps, lamps_line) = fields.integer(first, "number of lamps", -100_000..=100_000)?;
        if lamps == 0 {
            return Err(line_error(
                file,
                lamps_line,
                "number of lamps",
                format!("lamp set {} has 0 lamps", set + 1),
                "give the number of lamps in the set (negative for absolute photometry)".into(),
            ));
        }
        absolute |= lamps < 0;
        fields.text(first + 1, "type of lamps")?;
        let flux = fields.non_negative(first + 2, "total luminous flux of the lamps")?;
        lamp_flux += flux;
        fields.text(first + 3, "colour appearance / colour temperature")?;
        fields.text(first + 4, "colour rendering group / index")?;
        fields.number(first + 5, "wattage including ballast")?;
    }
    let flux_line = FIXED_LINES + 3;
    if lamp_flux <= 0.0 {
        return Err(line_error(
            file,
            flux_line,
            "total luminous flux of the lamps",
            "the lamp sets have no luminous flux, so the intensities, given per 1000 lm, \
             cannot be made absolute"
                .into(),
            "give the lamps' total luminous flux in lumens".into(),
        ));
    }
    let ratios_start = FIXED_LINES + 1 + sets as usize * LINES_PER_LAMP_SET;
    for i in 0..DIRECT_RATIOS {
        fields.number(ratios_start + i, "direct ratio")?;
    }

    // The angle lists and the intensities, read as values in order from here on, so that a
    // writer that puts several on a line is read as well.
    let angles_start = ratios_start + DIRECT_RATIOS;
    let (mc, ng) = (mc as usize, ng as usize);
    let (planes, symmetry) = match isym {
        0 => (mc, Symmetry::None),
        1 => (1, Symmetry::Rotational),
        2 => (mc / 2 + 1, Symmetry::AboutC0C180),
        3 => (mc / 2 + 1, Symmetry::AboutC90C270),
        _ => (mc / 4 + 1, Symmetry::Quadrant),
    };
    let divisor = match isym {
        2 | 3 => 2,
        4 => 4,
        _ => 1,
    };
    if mc % divisor != 0 {
        return Err(line_error(
            file,
            4,
            "number of C planes Mc",
            format!(
                "symmetry indicator {isym} (line 3) stores a {} of the circle, but {mc} C planes \
                 do not divide into it",
                if divisor == 2 { "half" } else { "quarter" }
            ),
            format!("give a number of C planes divisible by {divisor}"),
        ));
    }
    let body = lines.get(angles_start - 1..).unwrap_or(&[]);
    let mut reader = Reader {
        file,
        tokens: tokens(body, angles_start, &[]),
        pos: 0,
        last_line: super::last_text_line(&lines, 1),
        expected: mc + ng + planes * ng,
        counted_from: format!("from line {angles_start} on (C angles, γ angles, intensities)"),
        decimal_comma: true,
    };
    let (c_angles, c_lines) = reader.list(
        mc,
        "C angles",
        "the C angles ascend from 0 to below 360; if they do, check Mc on line 4",
        ascending_within(0.0, 360.0),
    )?;
    let (gamma, _) = reader.list(
        ng,
        "γ angles",
        "the γ angles ascend within 0..180; if they do, check Mc on line 4 and Ng on line 6",
        ascending_within(0.0, 180.0),
    )?;
    // The stored planes, by their place in the C angle list.
    let first_plane = if isym == 3 { 3 * mc / 4 } else { 0 };
    let plane_index = |k: usize| (first_plane + k) % mc;
    let stored_angles: Vec<f64> = (0..planes).map(|k| c_angles[plane_index(k)]).collect();
    let (want_first, want_last) = match isym {
        2 => (0.0, 180.0),
        3 => (270.0, 90.0),
        4 => (0.0, 90.0),
        _ => (0.0, stored_angles[planes - 1]),
    };
    for (k, want) in [(0, want_first), (planes - 1, want_last)] {
        let got = stored_angles[k];
        if (got - want).abs() > 1e-6 {
            return Err(line_error(
                file,
                c_lines[plane_index(k)],
                "C angles",
                format!(
                    "symmetry indicator {isym} (line 3) stores the C planes {want_first}..\
                     {want_last}, but this plane of them is at C = {got}"
                ),
                "the C angles list every plane of the circle, from 0 in steps of Dc; correct \
                 them or the symmetry indicator"
                    .into(),
            ));
        }
    }
    let scale = conversion * lamp_flux / 1000.0;
    let mut rows = Vec::with_capacity(planes);
    for _ in 0..planes {
        let (row, _) = reader.list(
            ng,
            "luminous intensities",
            "intensities are in cd/klm, ≥ 0; correct the value, or Isym (line 3), Mc (line 4) \
             and Ng (line 6) if the values are out of step",
            |value, _| (value < 0.0).then(|| format!("the intensity {value} is negative")),
        )?;
        rows.push(row.into_iter().map(|i| i * scale).collect::<Vec<f64>>());
    }
    if let Some(extra) = reader.rest().first() {
        return Err(line_error(
            file,
            4,
            "number of C planes Mc",
            format!(
                "Isym {isym}, Mc {mc} and Ng {ng} (lines 3, 4 and 6) make {} values from line \
                 {angles_start} on, but more follow from line {} on ({} extra)",
                reader.expected,
                extra.line,
                reader.rest().len()
            ),
            "correct Isym, Mc and Ng to the planes and angles the file lists, or remove the \
             extra values"
                .into(),
        ));
    }

    let (horizontal, rows) = expand_symmetry(&stored_angles, rows, symmetry);
    let distribution = CandelaDistribution::new(gamma, horizontal, rows).map_err(|problem| {
        line_error(
            file,
            angles_start,
            "the intensity table",
            problem,
            "check the angles and the intensities".into(),
        )
    })?;
    let stated_flux_lm = if absolute {
        Some(lamp_flux)
    } else if lor > 0.0 {
        Some(lamp_flux * lor / 100.0)
    } else {
        None
    };
    let mm = 0.001;
    let width = if width == 0.0 { length } else { width };
    Ok(Photometry {
        format: PhotometryFormat::Eulumdat,
        file: file.to_string(),
        description,
        distribution,
        stated_flux_lm,
        luminous_size_m: [width * mm, length * mm, height * mm],
    })
}

/// The fixed one-per-line fields, read by line number with errors that name it.
struct Fields<'a> {
    file: &'a str,
    lines: &'a [&'a str],
}

impl Fields<'_> {
    /// Line `line` (1-based) as text.
    fn text(&self, line: usize, what: &str) -> Result<&str> {
        self.lines.get(line - 1).copied().ok_or_else(|| {
            line_error(
                self.file,
                self.lines.len(),
                "end of the file",
                format!(
                    "the file ends at line {}, but the EULUMDAT layout has the {what} on line \
                     {line}",
                    self.lines.len()
                ),
                "the file is cut short or is not a EULUMDAT file: complete it from the source \
                 it came from"
                    .into(),
            )
        })
    }

    /// Line `line` as a finite number.
    fn number(&self, line: usize, what: &str) -> Result<f64> {
        let text = self.text(line, what)?.trim();
        parse_number(text, true).ok_or_else(|| {
            line_error(
                self.file,
                line,
                what,
                format!("{text:?} is not a finite number"),
                format!(
                    "the EULUMDAT layout has the {what} alone on line {line}: write it as a \
                     number, and check that no line before it is missing or extra"
                ),
            )
        })
    }

    /// Line `line` as a number ≥ 0.
    fn non_negative(&self, line: usize, what: &str) -> Result<f64> {
        let value = self.number(line, what)?;
        if value < 0.0 {
            return Err(line_error(
                self.file,
                line,
                what,
                format!("the {what} is {value}, below 0"),
                format!("give the {what} as a number ≥ 0"),
            ));
        }
        Ok(value)
    }

    /// Line `line` as a whole number within `range`, and the line.
    fn integer(
        &self,
        line: usize,
        what: &str,
        range: std::ops::RangeInclusive<i64>,
    ) -> Result<(i64, usize)> {
        let value = self.number(line, what)?;
        if value.fract() != 0.0 || value < *range.start() as f64 || value > *range.end() as f64 {
            return Err(line_error(
                self.file,
                line,
                what,
                format!(
                    "{value} is not a whole number from {} to {}",
                    range.start(),
                    range.end()
                ),
                format!(
                    "give the {what} on line {line} as a whole number from {} to {}",
                    range.start(),
                    range.end()
                ),
            ));
        }
        Ok((value as i64, line))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use glam::DVec3;

    fn dir(c: f64, gamma: f64) -> DVec3 {
        let (c, g) = (c.to_radians(), gamma.to_radians());
        DVec3::new(g.sin() * c.cos(), g.sin() * c.sin(), -g.cos())
    }

    /// A EULUMDAT file with `isym`, C planes every 90°, γ 0/90/180, lamp sets `sets`
    /// (number, flux), and `intensities` as the stored planes' values.
    fn ldt(isym: u8, sets: &[(i32, f64)], lor: f64, intensities: &[f64]) -> String {
        let mut l: Vec<String> = vec![
            "Test company".into(),
            "1".into(),
            isym.to_string(),
            "4".into(),
            "90".into(),
            "3".into(),
            "90".into(),
            "report".into(),
            "Test luminaire".into(),
            "T-1".into(),
            "t.ldt".into(),
            "2026".into(),
            "600".into(),
            "0".into(),
            "50".into(),
            "500".into(),
            "0".into(),
            "20".into(),
            "20".into(),
            "20".into(),
            "20".into(),
            "100".into(),
            lor.to_string(),
            "1,0".into(),
            "0".into(),
            sets.len().to_string(),
        ];
        for (n, flux) in sets {
            l.extend([
                n.to_string(),
                "LED".into(),
                flux.to_string(),
                "3000K".into(),
                "80".into(),
                "10".into(),
            ]);
        }
        l.extend((0..10).map(|_| "0.5".to_string()));
        l.extend(["0", "90", "180", "270"].map(String::from));
        l.extend(["0", "90", "180"].map(String::from));
        l.extend(intensities.iter().map(|i| i.to_string()));
        l.join("\r\n") + "\r\n"
    }

    #[test]
    fn cd_per_klm_scales_by_the_lamp_sets_flux() {
        // Two sets: 2 lamps of 1500 lm total, 1 lamp of 500 lm: 2000 lm of lamps.
        let text = ldt(1, &[(2, 1500.0), (1, 500.0)], 80.0, &[100.0, 50.0, 0.0]);
        let p = parse_eulumdat(&text, "t.ldt").unwrap();
        assert_eq!(p.format, PhotometryFormat::Eulumdat);
        assert_eq!(p.description, "Test luminaire");
        assert!((p.distribution.candela(-DVec3::Z) - 200.0).abs() < 1e-9);
        assert!((p.distribution.candela(dir(123.0, 45.0)) - 150.0).abs() < 1e-9);
        assert_eq!(p.stated_flux_lm, Some(1600.0));
        // Width 0: a round opening of 500 mm diameter.
        assert_eq!(p.luminous_size_m, [0.5, 0.5, 0.02]);
    }

    #[test]
    fn negative_lamp_count_is_absolute_photometry() {
        let text = ldt(1, &[(-1, 3000.0)], 100.0, &[100.0, 50.0, 0.0]);
        let p = parse_eulumdat(&text, "t.ldt").unwrap();
        assert!((p.distribution.candela(-DVec3::Z) - 300.0).abs() < 1e-9);
        assert_eq!(p.stated_flux_lm, Some(3000.0));
    }

    #[test]
    fn each_symmetry_stores_its_planes() {
        // Isym 4: C0, C90 stored.
        let p = parse_eulumdat(
            &ldt(
                4,
                &[(1, 1000.0)],
                100.0,
                &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
            ),
            "t.ldt",
        )
        .unwrap();
        let d = &p.distribution;
        assert!((d.candela(dir(180.0, 90.0)) - 20.0).abs() < 1e-9);
        assert!((d.candela(dir(270.0, 90.0)) - 50.0).abs() < 1e-9);
        assert!((d.candela(dir(315.0, 90.0)) - 35.0).abs() < 1e-9);
        // Isym 2: C0, C90, C180 stored; C270 mirrors C90.
        let p = parse_eulumdat(
            &ldt(
                2,
                &[(1, 1000.0)],
                100.0,
                &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
            ),
            "t.ldt",
        )
        .unwrap();
        assert!((p.distribution.candela(dir(270.0, 90.0)) - 5.0).abs() < 1e-9);
        assert!((p.distribution.candela(dir(180.0, 90.0)) - 8.0).abs() < 1e-9);
        // Isym 3: C270, C0, C90 stored; C180 mirrors C0.
        let p = parse_eulumdat(
            &ldt(
                3,
                &[(1, 1000.0)],
                100.0,
                &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
            ),
            "t.ldt",
        )
        .unwrap();
        let d = &p.distribution;
        assert!((d.candela(dir(270.0, 90.0)) - 2.0).abs() < 1e-9);
        assert!((d.candela(dir(0.0, 90.0)) - 5.0).abs() < 1e-9);
        assert!((d.candela(dir(90.0, 90.0)) - 8.0).abs() < 1e-9);
        assert!((d.candela(dir(180.0, 90.0)) - 5.0).abs() < 1e-9);
        // Isym 0: all four.
        let p = parse_eulumdat(
            &ldt(
                0,
                &[(1, 1000.0)],
                100.0,
                &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 4.0, 4.0],
            ),
            "t.ldt",
        )
        .unwrap();
        assert!((p.distribution.candela(dir(315.0, 10.0)) - 2.5).abs() < 1e-9);
    }

    fn error(text: &str) -> String {
        parse_eulumdat(text, "bad.ldt").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let good = ldt(1, &[(1, 1000.0)], 100.0, &[100.0, 50.0, 0.0]);
        let lines: Vec<&str> = good.lines().collect();
        let with = |line: usize, value: &str| {
            let mut l = lines.clone();
            l[line - 1] = value;
            l.join("\n")
        };
        let m = error(&with(3, "5"));
        assert!(
            m.starts_with("bad.ldt: line 3 (symmetry indicator Isym)"),
            "{m}"
        );
        let m = error(&with(23, "eighty"));
        assert!(
            m.starts_with("bad.ldt: line 23 (light output ratio LOR)"),
            "{m}"
        );
        // Lines: 26 fixed, 6 lamp set, 10 ratios, 4 C, 3 γ, then the intensities 50..52.
        let m = error(&with(51, "-50"));
        assert!(
            m.starts_with("bad.ldt: line 51 (luminous intensities)"),
            "{m}"
        );
        let m = error(&with(44, "0"));
        assert!(m.starts_with("bad.ldt: line 44 (C angles)"), "{m}");
        let m = error(&lines[..20].join("\n"));
        assert!(
            m.starts_with("bad.ldt: line 20 (end of the file)") && m.contains("line 21"),
            "{m}"
        );
        let m = error(&lines[..51].join("\n"));
        assert!(m.starts_with("bad.ldt: line 51 (end of the file)"), "{m}");
        assert!(m.contains("needs 10 values") && m.contains("has 9"), "{m}");
        let m = error(&(good.clone() + "7\n"));
        assert!(
            m.starts_with("bad.ldt: line 4 (number of C planes Mc)") && m.contains("line 53"),
            "{m}"
        );
        let half = ldt(2, &[(1, 1000.0)], 100.0, &[0.0; 9]).replacen("\r\n4\r\n", "\r\n3\r\n", 1);
        let m = error(&half);
        assert!(
            m.starts_with("bad.ldt: line 4 (number of C planes Mc)"),
            "{m}"
        );
    }
}

//! IES LM-63 files, the photometric data format of the Illuminating Engineering Society, as
//! ANSI/IESNA LM-63-02 and ANSI/IES LM-63-19 describe it (and the 1986, 1991 and 1995
//! layouts they grew from).
//!
//! The file is read in the standard's order:
//!
//! 1. An optional first line naming the revision: `IESNA:LM-63-1995`, `IESNA:LM-63-2002`,
//!    `IES:LM-63-2019` (or the older `IESNA91`). Without one the file is of the 1986 kind,
//!    whose lines before `TILT=` are free text.
//! 2. Keyword lines `[KEY] value`, `[MORE]` continuing the one before, up to the `TILT=`
//!    line. `[LUMCAT]` and `[LUMINAIRE]` become the description; the rest is not needed here.
//! 3. `TILT=NONE`, or `TILT=INCLUDE` followed by the tilt block (lamp-to-luminaire geometry,
//!    number of angles, the angles, their multiplying factors), which is checked and skipped:
//!    it says how the lamp output changes when the luminaire is tilted, and the distribution
//!    is for the luminaire as measured. `TILT=<file name>` points at a separate file, which
//!    is refused: it would have to be found next to the file, and LM-63-19 dropped it.
//! 4. Numbers separated by blanks or commas, with line breaks anywhere: number of lamps,
//!    lumens per lamp (−1: absolute photometry), candela multiplier, number of vertical and
//!    of horizontal angles, photometric type (1 = C, the only one read here), units (1 feet,
//!    2 metres), width, length and height of the luminous opening, ballast factor, a field
//!    that was the ballast-lamp photometric factor in 1986 and 1991, unused in 1995 and 2002
//!    and is the file generation type in 2019, input watts; then the vertical angles, the
//!    horizontal angles, and the candela values, all vertical angles of the first
//!    horizontal angle first.
//!
//! The candela in the table are multiplied by the candela multiplier and the ballast factor
//! (and, in the two oldest layouts, by the ballast-lamp photometric factor, which was a
//! multiplier then). The horizontal angles say the symmetry: a single angle (rotational),
//! 0..90 (symmetric in each quadrant), 0..180 (about the C0–C180 plane), 90..270 (about the
//! C90–C270 plane, which LM-63-02 allows) or up to 360 (none).

use super::distribution::{Symmetry, expand_symmetry};
use super::{
    CandelaDistribution, Photometry, PhotometryFormat, Reader, ascending_within, last_text_line,
    line_error, strip_bom, tokens,
};
use crate::error::Result;

/// Metres per foot, for files whose units type is 1.
const METRES_PER_FOOT: f64 = 0.3048;

/// The revisions of LM-63, as the first line names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Revision {
    /// No header line: the 1986 layout.
    Lm63_1986,
    /// `IESNA91`.
    Lm63_1991,
    /// `IESNA:LM-63-1995`.
    Lm63_1995,
    /// `IESNA:LM-63-2002`.
    Lm63_2002,
    /// `IES:LM-63-2019`.
    Lm63_2019,
}

/// Parses the text of an IES LM-63 file; `file` names it in messages.
pub fn parse_ies(text: &str, file: &str) -> Result<Photometry> {
    let lines: Vec<&str> = strip_bom(text).lines().collect();
    let header = lines.first().map(|l| l.trim().to_ascii_uppercase());
    let revision = match header.as_deref() {
        Some(h) if h.starts_with("IESNA:LM-63-1995") => Revision::Lm63_1995,
        Some(h) if h.starts_with("IESNA:LM-63-2002") => Revision::Lm63_2002,
        Some(h) if h.starts_with("IES:LM-63-2019") || h.starts_with("IESNA:LM-63-2019") => {
            Revision::Lm63_2019
        }
        Some(h) if h.starts_with("IESNA91") => Revision::Lm63_1991,
        _ => Revision::Lm63_1986,
    };

    // Keywords up to the TILT line; the last keyword read, for [MORE].
    let mut lumcat = String::new();
    let mut luminaire = String::new();
    let mut last_key = String::new();
    let mut tilt = None;
    for (index, line) in lines.iter().enumerate() {
        let trimmed = line.trim();
        if trimmed.to_ascii_uppercase().starts_with("TILT")
            && let Some((_, value)) = trimmed.split_once('=')
        {
            tilt = Some((index, value.trim()));
            break;
        }
        if let Some(rest) = trimmed.strip_prefix('[')
            && let Some((key, value)) = rest.split_once(']')
        {
            let key = key.trim().to_ascii_uppercase();
            let value = value.trim();
            let target = match key.as_str() {
                "MORE" => last_key.clone(),
                _ => key.clone(),
            };
            let field = match target.as_str() {
                "LUMCAT" => Some(&mut lumcat),
                "LUMINAIRE" => Some(&mut luminaire),
                _ => None,
            };
            if let Some(field) = field {
                if !field.is_empty() && !value.is_empty() {
                    field.push(' ');
                }
                field.push_str(value);
            }
            if key != "MORE" {
                last_key = key;
            }
        }
    }
    let Some((tilt_index, tilt_value)) = tilt else {
        return Err(line_error(
            file,
            last_text_line(&lines, 1),
            "end of the file",
            "the file has no TILT= line, which every IES LM-63 file has before its numbers".into(),
            "check that this is an IES file; if it is, add the line TILT=NONE after the \
             keyword lines"
                .into(),
        ));
    };
    let tilt_line = tilt_index + 1;

    let body = &lines[tilt_index + 1..];
    let mut reader = Reader {
        file,
        tokens: tokens(body, tilt_line + 1, &[',']),
        pos: 0,
        last_line: last_text_line(&lines, tilt_line),
        expected: 13,
        counted_from: "after the TILT line".into(),
        decimal_comma: false,
    };

    match tilt_value.to_ascii_uppercase().as_str() {
        "NONE" => {}
        "INCLUDE" => skip_tilt_block(&mut reader)?,
        _ => {
            return Err(line_error(
                file,
                tilt_line,
                "TILT",
                format!("TILT={tilt_value} refers to a separate tilt file, which is not read"),
                "inline it: write TILT=INCLUDE and, on the lines after it, the tilt file's \
                 contents (geometry, number of angles, angles, factors); or write TILT=NONE \
                 if the luminaire is not used tilted"
                    .into(),
            ));
        }
    }

    let (lamps, _) = reader.number("number of lamps")?;
    let (lumens_per_lamp, lumens_line) = reader.number("lumens per lamp")?;
    let (multiplier, multiplier_line) = reader.number("candela multiplier")?;
    let (vertical_count, counts_line) = reader.integer("number of vertical angles", 2..=100_000)?;
    let (horizontal_count, _) = reader.integer("number of horizontal angles", 1..=100_000)?;
    let (photometric_type, type_line) = reader.integer("photometric type", 1..=3)?;
    if photometric_type != 1 {
        let name = if photometric_type == 2 { "B" } else { "A" };
        return Err(line_error(
            file,
            type_line,
            "photometric type",
            format!(
                "photometric type {photometric_type} (type {name} photometry) is not \
                 supported, only type C (1), the one indoor luminaires are measured in"
            ),
            "convert the file to type C photometry (photometric type 1) with the \
             luminaire maker's photometry software, or ask the maker for a type C file"
                .into(),
        ));
    }
    let (units, _) = reader.integer("units type", 1..=2)?;
    let metres = if units == 1 { METRES_PER_FOOT } else { 1.0 };
    let (width, _) = reader.number("luminous width")?;
    let (length, _) = reader.number("luminous length")?;
    let (height, _) = reader.number("luminous height")?;
    let (ballast, ballast_line) = reader.number("ballast factor")?;
    let (old_factor, old_factor_line) = reader.number("ballast-lamp factor / future use")?;
    let _watts = reader.number("input watts")?;

    let positive = |value: f64, line: usize, what: &str| {
        if value > 0.0 {
            Ok(value)
        } else {
            Err(line_error(
                file,
                line,
                what,
                format!("the {what} is {value}, but it multiplies the candela values"),
                format!("give a {what} greater than 0 (1 when there is none)"),
            ))
        }
    };
    let mut scale = positive(multiplier, multiplier_line, "candela multiplier")?
        * positive(ballast, ballast_line, "ballast factor")?;
    if matches!(revision, Revision::Lm63_1986 | Revision::Lm63_1991) {
        scale *= positive(
            old_factor,
            old_factor_line,
            "ballast-lamp photometric factor",
        )?;
    }
    let stated_flux_lm = if lumens_per_lamp == -1.0 {
        None
    } else if lumens_per_lamp > 0.0 && lamps > 0.0 {
        Some(lamps * lumens_per_lamp)
    } else {
        return Err(line_error(
            file,
            lumens_line,
            "lumens per lamp",
            format!(
                "{lamps} lamps of {lumens_per_lamp} lumens each is not a photometry: the \
                 lumens must be above 0, or -1 for absolute photometry"
            ),
            "give the number of lamps and the lumens per lamp (both above 0), or -1 lumens \
             when the candela values are absolute"
                .into(),
        ));
    };

    let (nv, nh) = (vertical_count as usize, horizontal_count as usize);
    reader.expected = reader.pos + nv + nh + nv * nh;
    let counts_fix = format!(
        "the angles must ascend; if they do, check the numbers of vertical and horizontal \
         angles on line {counts_line}"
    );
    let (vertical, _) = reader.list(
        nv,
        "vertical angles",
        &counts_fix,
        ascending_within(0.0, 180.0),
    )?;
    let (horizontal, horizontal_lines) = reader.list(
        nh,
        "horizontal angles",
        &counts_fix,
        ascending_within(0.0, 360.0),
    )?;
    let mut rows = Vec::with_capacity(nh);
    for _ in 0..nh {
        let (row, _) = reader.list(
            nv,
            "candela values",
            "candela values are intensities, ≥ 0; correct the value, or the counts of angles \
             on the line before the angles if values are out of step",
            |value, _| (value < 0.0).then(|| format!("the candela value {value} is negative")),
        )?;
        rows.push(row.into_iter().map(|c| c * scale).collect::<Vec<f64>>());
    }
    if let Some(extra) = reader.rest().first() {
        return Err(line_error(
            file,
            counts_line,
            "number of vertical and horizontal angles",
            format!(
                "the counts say {nv} vertical and {nh} horizontal angles, so {} values after \
                 the TILT line, but more follow from line {} on ({} extra)",
                reader.expected,
                extra.line,
                reader.rest().len()
            ),
            "correct the numbers of angles to those the file lists, or remove the extra values"
                .into(),
        ));
    }

    let (first, last) = (horizontal[0], horizontal[nh - 1]);
    let max_step = horizontal
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0_f64, f64::max);
    let symmetry = if nh == 1 {
        Symmetry::Rotational
    } else if first == 0.0 && last == 90.0 {
        Symmetry::Quadrant
    } else if first == 0.0 && last == 180.0 {
        Symmetry::AboutC0C180
    } else if first == 90.0 && last == 270.0 {
        Symmetry::AboutC90C270
    } else if first == 0.0 && (last == 360.0 || last > 180.0 && 360.0 - last <= max_step) {
        // No symmetry. A table that stops one step short of 360 (0, 10, ..., 350) is closed
        // around the circle; one that stops further short is not a type C layout.
        Symmetry::None
    } else {
        return Err(line_error(
            file,
            horizontal_lines[nh - 1],
            "horizontal angles",
            format!(
                "the horizontal angles run from {first} to {last}, which is none of the type C \
                 layouts"
            ),
            "the horizontal angles must be the single angle 0, or run 0..90, 0..180, 90..270 \
             or from 0 to 360 (LM-63-02)"
                .into(),
        ));
    };
    let (horizontal, rows) = expand_symmetry(&horizontal, rows, symmetry);
    let distribution = CandelaDistribution::new(vertical, horizontal, rows).map_err(|problem| {
        line_error(
            file,
            counts_line,
            "the candela table",
            problem,
            "check the angles and the candela values".into(),
        )
    })?;

    let description = match (lumcat.is_empty(), luminaire.is_empty()) {
        (false, false) => format!("{lumcat} {luminaire}"),
        (false, true) => lumcat,
        _ => luminaire,
    };
    let size = |value: f64| value.abs() * metres;
    // LM-63-02 writes a round opening as a negative width and length (the diameter).
    let (width, length) = match (width < 0.0, length < 0.0, width == 0.0, length == 0.0) {
        (true, _, _, true) => (width, width),
        (_, true, true, _) => (length, length),
        _ => (width, length),
    };
    Ok(Photometry {
        format: PhotometryFormat::Ies,
        file: file.to_string(),
        description,
        distribution,
        stated_flux_lm,
        luminous_size_m: [size(width), size(length), size(height)],
    })
}

/// Reads and checks the block after `TILT=INCLUDE`: the lamp-to-luminaire geometry (1, 2 or
/// 3), the number of tilt angles, the angles, and a multiplying factor for each.
fn skip_tilt_block(reader: &mut Reader<'_>) -> Result<()> {
    reader.expected += 2;
    reader.integer("lamp-to-luminaire geometry", 1..=3)?;
    let (count, _) = reader.integer("number of tilt angles", 0..=100_000)?;
    let count = count as usize;
    reader.expected += 2 * count;
    reader.list(
        count,
        "tilt angles",
        "tilt angles ascend within 0..90 degrees",
        ascending_within(0.0, 90.0),
    )?;
    reader.list(
        count,
        "tilt multiplying factors",
        "the tilt factors are multipliers, ≥ 0, one for each tilt angle",
        |value, _| (value < 0.0).then(|| format!("the tilt factor {value} is negative")),
    )?;
    Ok(())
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

    /// A small bilateral file: 3 vertical angles, horizontal 0, 90, 180.
    const BILATERAL: &str = "IESNA:LM-63-2002
[TEST] unit
[LUMCAT] CAT-1
[LUMINAIRE] Test
[MORE] fixture
TILT=NONE
2 500 3.0 3 3 1 1 -1 0 0.5
0.5 1 40
0 45 90
0, 90, 180
10 20 30
40 50 60
70 80 90
";

    #[test]
    fn multiplier_and_ballast_scale_the_table_and_symmetry_mirrors_it() {
        let p = parse_ies(BILATERAL, "t.ies").unwrap();
        assert_eq!(p.format, PhotometryFormat::Ies);
        assert_eq!(p.description, "CAT-1 Test fixture");
        assert_eq!(p.stated_flux_lm, Some(1000.0));
        // Round opening: width −1 ft with length 0 is a 1 ft diameter.
        assert_eq!(p.luminous_size_m, [0.3048, 0.3048, 0.5 * 0.3048]);
        let d = &p.distribution;
        let scale = 3.0 * 0.5;
        assert!((d.candela(dir(0.0, 0.0)) - 10.0 * scale).abs() < 1e-9);
        assert!((d.candela(dir(90.0, 45.0)) - 50.0 * scale).abs() < 1e-9);
        // C = 270 mirrors C = 90, C = 225 mirrors C = 135.
        assert!((d.candela(dir(270.0, 90.0)) - 60.0 * scale).abs() < 1e-9);
        let c135 = d.candela(dir(135.0, 45.0));
        assert!((c135 - 65.0 * scale).abs() < 1e-9, "{c135}");
        assert!((d.candela(dir(225.0, 45.0)) - c135).abs() < 1e-9);
        assert_eq!(d.candela(dir(0.0, 100.0)), 0.0);
        assert_eq!(d.max_candela(), 90.0 * scale);
    }

    #[test]
    fn files_without_a_header_and_with_1991_factor() {
        let text =
            "Some free text\nmore text\nTILT=NONE\n1 -1 1 2 1 1 2 0 0 0 1 0.8 10 0 90 0 100 50\n";
        let p = parse_ies(text, "old.ies").unwrap();
        assert_eq!(p.stated_flux_lm, None);
        // The 1986 layout's ballast-lamp photometric factor (0.8) multiplies.
        assert!((p.distribution.candela(-DVec3::Z) - 80.0).abs() < 1e-9);
        assert_eq!(p.luminous_size_m, [0.0; 3]);
    }

    fn line_of(text: &str) -> String {
        parse_ies(text, "bad.ies").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_file_and_line() {
        let cut = BILATERAL.replace("70 80 90\n", "70 80\n");
        let m = line_of(&cut);
        assert!(m.starts_with("bad.ies: line 13 (end of the file)"), "{m}");
        assert!(m.contains("needs 28 values") && m.contains("has 27"), "{m}");
        let m = line_of(&BILATERAL.replace("40 50 60", "40 -50 60"));
        assert!(m.starts_with("bad.ies: line 12 (candela values)"), "{m}");
        let m = line_of(&BILATERAL.replace("40 50 60", "40 5O 60"));
        assert!(
            m.starts_with("bad.ies: line 12 (candela values)") && m.contains("\"5O\""),
            "{m}"
        );
        let m = line_of(&BILATERAL.replace("0 45 90\n", "0 90 45\n"));
        assert!(
            m.starts_with("bad.ies: line 9 (vertical angles)") && m.contains("line 7"),
            "{m}"
        );
        let m = line_of(&BILATERAL.replace("70 80 90\n", "70 80 90\n100\n"));
        assert!(m.starts_with("bad.ies: line 7 (number of vertical"), "{m}");
        assert!(m.contains("from line 14 on"), "{m}");
        let m = line_of(&BILATERAL.replace("3 3 1 1", "3 3 2 1"));
        assert!(
            m.starts_with("bad.ies: line 7 (photometric type)") && m.contains("type B"),
            "{m}"
        );
        let m = line_of(&BILATERAL.replace("TILT=NONE", "TILT=lamp.tlt"));
        assert!(
            m.starts_with("bad.ies: line 6 (TILT)") && m.contains("TILT=INCLUDE"),
            "{m}"
        );
        let m = line_of(&BILATERAL.replace("0, 90, 180", "0, 90, 200"));
        assert!(m.starts_with("bad.ies: line 10 (horizontal angles)"), "{m}");
        let m = line_of("IESNA:LM-63-2002\n[TEST] x\n");
        assert!(
            m.starts_with("bad.ies: line 2 (end of the file)") && m.contains("TILT"),
            "{m}"
        );
    }

    #[test]
    fn tilt_include_block_is_skipped() {
        let text = BILATERAL.replace(
            "TILT=NONE\n",
            "TILT=INCLUDE\n1\n3\n0 45\n90\n1.0 0.95 0.9\n",
        );
        let p = parse_ies(&text, "tilt.ies").unwrap();
        assert!((p.distribution.candela(dir(0.0, 0.0)) - 15.0).abs() < 1e-9);
        let bad = text.replace("1.0 0.95 0.9", "1.0 -0.95 0.9");
        let m = line_of(&bad);
        assert!(
            m.starts_with("bad.ies: line 11 (tilt multiplying factors)"),
            "{m}"
        );
    }
}

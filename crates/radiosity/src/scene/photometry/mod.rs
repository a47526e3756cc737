//! Luminaire photometry: the candela distribution a lamp maker measures, read from the two
//! file formats they publish it in.
//!
//! - IES files ([`parse_ies`]), after ANSI/IES LM-63 — the 1986 and 1991 layouts, LM-63-1995,
//!   ANSI/IESNA LM-63-02 and ANSI/IES LM-63-19: a header line naming the revision, keyword
//!   lines, a `TILT=` line, then numbers separated by blanks or commas in any line layout.
//! - EULUMDAT files ([`parse_eulumdat`]), the `.ldt` format described by Stockmar (1990)
//!   and published since as a fixed list of one field per line.
//!
//! Both are read into the same model, a type C [`CandelaDistribution`] in absolute candela
//! in the luminaire's own frame (nadir local −Z, C = 0 along local +X), with the flux the
//! file states and the size of its luminous opening. Only type C photometry (the vertical
//! axis through the luminaire as the polar axis, the one indoor luminaires use) is read;
//! type A and B files are refused with a message.
//!
//! Every error names the file and the line at fault and says what to change, as an
//! [`Error::InvalidScene`] whose element is `line N (what was read there)`.

mod distribution;
mod eulumdat;
mod ies;

pub use distribution::CandelaDistribution;
pub use eulumdat::parse_eulumdat;
pub use ies::parse_ies;

use crate::error::{Error, Result};
use std::path::Path;

/// Which file format a photometry came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotometryFormat {
    /// IES LM-63 (`.ies`).
    Ies,
    /// EULUMDAT (`.ldt`).
    Eulumdat,
}

/// A luminaire's photometry, read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Photometry {
    /// The format the file is in.
    pub format: PhotometryFormat,
    /// The file name as given, for messages.
    pub file: String,
    /// Luminaire / catalogue description from the file (IES `[LUMCAT]` and `[LUMINAIRE]`
    /// keywords, LDT luminaire name), may be empty.
    pub description: String,
    /// Absolute candela distribution (multipliers, ballast factor, cd/klm scaling all applied).
    pub distribution: CandelaDistribution,
    /// The luminous flux the file states in lumens, if it states one.
    ///
    /// IES: lumens per lamp × number of lamps, as the file gives them (the candela of a
    /// relative photometry are already scaled to these lamps; the candela multiplier and the
    /// ballast factor are not applied to this number); `None` for absolute photometry
    /// (lumens per lamp −1). EULUMDAT: the luminaire flux, the lamp sets' flux × LOR/100
    /// (see [`parse_eulumdat`] for the lamp sets and negative lamp counts).
    pub stated_flux_lm: Option<f64>,
    /// Luminous opening size in metres (width, length, height) from the file, zeros for a
    /// point. Width runs along the C0–C180 axis, length along C90–C270; a round opening
    /// (LM-63-2002's negative sizes, LDT's width 0) gives its diameter as both.
    pub luminous_size_m: [f64; 3],
}

/// Reads a file, choosing the format by extension (`.ies` / `.ldt`, case-insensitive); other
/// extensions are an error that says which ones are known. A UTF-8 byte-order mark is
/// skipped, and bytes that are not UTF-8 (EULUMDAT files are often Windows-1252) are read as
/// Latin-1, one character per byte, rather than failing: the text fields may show the odd
/// wrong letter, the numbers are ASCII either way.
pub fn read_photometry(path: &Path) -> Result<Photometry> {
    read_photometry_with(path, &|p| std::fs::read(p))
}

/// [`read_photometry`] reading the file with `read` (a scene's loader passes
/// [`crate::io::input::read_regular_file`]: regular files only, within the scene's folder).
pub fn read_photometry_with(
    path: &Path,
    read: &dyn Fn(&Path) -> std::io::Result<Vec<u8>>,
) -> Result<Photometry> {
    let file = path.display().to_string();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let parse: fn(&str, &str) -> Result<Photometry> = match extension.as_deref() {
        Some("ies") => parse_ies,
        Some("ldt") => parse_eulumdat,
        _ => {
            return Err(Error::InvalidScene {
                file,
                element: "the file name".into(),
                problem: "the extension does not say which photometry format the file is in".into(),
                fix: "name an IES LM-63 file *.ies or a EULUMDAT file *.ldt (either case)".into(),
            });
        }
    };
    let bytes = read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        action: "reading the photometry file",
        fix: if source.kind() == std::io::ErrorKind::PermissionDenied && source.get_ref().is_some()
        {
            // The loader's refusal of a file outside the scene's folder says how to allow it.
            "move the file into the scene's folder (or a subfolder of it), or, for a scene \
             you trust, allow files elsewhere with --allow-outside-paths (Python: \
             allow_outside_paths=True)"
        } else {
            "check that the file exists and is a readable regular file"
        },
        source,
    })?;
    parse(&decode(&bytes), &file)
}

/// The text of a file's bytes: UTF-8 if they are, Latin-1 otherwise.
fn decode(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(text) => text.to_string(),
        // Latin-1 maps every byte to the code point of the same number.
        Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
    }
}

/// The text without a leading UTF-8 byte-order mark.
fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// The error for line `line` of `file`: `what` names the field read there.
fn line_error(file: &str, line: usize, what: &str, problem: String, fix: String) -> Error {
    Error::InvalidScene {
        file: file.to_string(),
        element: format!("line {line} ({what})"),
        problem,
        fix,
    }
}

/// A number in the file, with the line it is on.
#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// The values of `lines` (the first being line `first_line`, 1-based), split at blanks and at
/// the characters `separators` holds.
fn tokens<'a>(lines: &[&'a str], first_line: usize, separators: &[char]) -> Vec<Token<'a>> {
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        for text in line.split(|c: char| c.is_whitespace() || separators.contains(&c)) {
            if !text.is_empty() {
                out.push(Token {
                    text,
                    line: first_line + i,
                });
            }
        }
    }
    out
}

/// Parses a value as a finite number; `decimal_comma` also takes `0,5` for 0.5.
fn parse_number(text: &str, decimal_comma: bool) -> Option<f64> {
    let value = if decimal_comma && text.contains(',') && !text.contains('.') {
        text.replace(',', ".").parse::<f64>().ok()?
    } else {
        text.parse::<f64>().ok()?
    };
    value.is_finite().then_some(value)
}

/// Reads a file's numbers in order, with errors that name the line of each.
struct Reader<'a> {
    file: &'a str,
    tokens: Vec<Token<'a>>,
    pos: usize,
    /// The number of the file's last line with text, which a cut-short file's error names.
    last_line: usize,
    /// How many values the layout needs in all, as far as the counts read so far say.
    expected: usize,
    /// Where the values counted in `expected` start: "after the TILT line".
    counted_from: String,
    decimal_comma: bool,
}

impl<'a> Reader<'a> {
    /// The next value as a finite number, and its line; `what` names it for messages.
    fn number(&mut self, what: &str) -> Result<(f64, usize)> {
        let Some(token) = self.tokens.get(self.pos).copied() else {
            return Err(line_error(
                self.file,
                self.last_line,
                "end of the file",
                format!(
                    "the file ends while {what} is still to come: the layout needs {} values \
                     {}, the file has {}",
                    self.expected.max(self.pos + 1),
                    self.counted_from,
                    self.tokens.len()
                ),
                "the file is cut short, or a count in it is too large: complete the file, or \
                 correct the number of angles it gives"
                    .into(),
            ));
        };
        self.pos += 1;
        match parse_number(token.text, self.decimal_comma) {
            Some(value) => Ok((value, token.line)),
            None => Err(line_error(
                self.file,
                token.line,
                what,
                format!("{:?} is not a finite number", token.text),
                format!("write {what} as a number (digits, a point for decimals)"),
            )),
        }
    }

    /// The next value as a whole number within `range`.
    fn integer(
        &mut self,
        what: &str,
        range: std::ops::RangeInclusive<i64>,
    ) -> Result<(i64, usize)> {
        let (value, line) = self.number(what)?;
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
                    "give {what} as a whole number from {} to {}",
                    range.start(),
                    range.end()
                ),
            ));
        }
        Ok((value as i64, line))
    }

    /// `count` values in order, each checked by `check` (which gets the value and the one
    /// before, and returns the problem), with their lines.
    fn list(
        &mut self,
        count: usize,
        what: &str,
        fix: &str,
        check: impl Fn(f64, Option<f64>) -> Option<String>,
    ) -> Result<(Vec<f64>, Vec<usize>)> {
        let mut values = Vec::with_capacity(count);
        let mut lines = Vec::with_capacity(count);
        for _ in 0..count {
            let (value, line) = self.number(what)?;
            if let Some(problem) = check(value, values.last().copied()) {
                return Err(line_error(self.file, line, what, problem, fix.to_string()));
            }
            values.push(value);
            lines.push(line);
        }
        Ok((values, lines))
    }

    /// The values left after the layout's last one.
    fn rest(&self) -> &[Token<'a>] {
        &self.tokens[self.pos.min(self.tokens.len())..]
    }
}

/// The number of the last line of `lines` with text on it (1-based), at least `at_least`.
fn last_text_line(lines: &[&str], at_least: usize) -> usize {
    lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(at_least, |i| (i + 1).max(at_least))
}

/// The check for angles that must ascend within `min..=max` degrees.
fn ascending_within(min: f64, max: f64) -> impl Fn(f64, Option<f64>) -> Option<String> {
    move |value, before| {
        if !(min..=max).contains(&value) {
            Some(format!("the angle {value} is outside {min}..{max} degrees"))
        } else {
            before.filter(|b| value <= *b).map(|before| {
                format!("the angle {value} does not ascend from the one before it, {before}")
            })
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn latin1_bytes_decode_one_character_per_byte() {
        assert_eq!(decode(b"Gr\xfcn 1"), "Grün 1");
        assert_eq!(decode("Grün".as_bytes()), "Grün");
        assert_eq!(strip_bom("\u{feff}IES"), "IES");
    }

    #[test]
    fn numbers_are_finite_and_decimal_commas_optional() {
        assert_eq!(parse_number("1.5", false), Some(1.5));
        assert_eq!(parse_number("0,5", true), Some(0.5));
        assert_eq!(parse_number("0,5", false), None);
        assert_eq!(parse_number("inf", false), None);
        assert_eq!(parse_number("NaN", true), None);
        assert_eq!(parse_number("abc", false), None);
    }

    #[test]
    fn unknown_extensions_name_the_known_ones() {
        let message = read_photometry(Path::new("lamp.txt"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("lamp.txt"), "{message}");
        assert!(
            message.contains(".ies") && message.contains(".ldt"),
            "{message}"
        );
        let missing = read_photometry(Path::new("no/such/lamp.IES")).unwrap_err();
        assert!(matches!(missing, Error::Io { .. }), "{missing}");
    }
}

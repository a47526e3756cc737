//! Where a text file stops being UTF-8, for messages that point at the byte.

/// The first byte of a file that is not UTF-8, and where it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Utf8Fault {
    /// Offset of the byte from the start of the file (0-based).
    pub offset: usize,
    /// The byte itself.
    pub byte: u8,
    /// Line of the byte (1-based).
    pub line: usize,
    /// Column of the byte on its line (1-based, in bytes).
    pub column: usize,
}

impl Utf8Fault {
    /// "line L, column C (byte offset N, 0xHH)".
    pub(crate) fn place(&self) -> String {
        format!(
            "line {}, column {} (byte offset {}, 0x{:02x})",
            self.line, self.column, self.offset, self.byte
        )
    }
}

/// The fix for a text file that is not UTF-8.
pub(crate) const FIX_NOT_UTF8: &str = "save the file as UTF-8 (an editor or exporter set to \
    Latin-1 or Windows-1252 writes an accented letter as one byte like this one)";

/// The first byte of `bytes` that is not valid UTF-8, or None if all of it is.
pub(crate) fn first_invalid(bytes: &[u8]) -> Option<Utf8Fault> {
    let offset = std::str::from_utf8(bytes).err()?.valid_up_to();
    let before = &bytes[..offset];
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    Some(Utf8Fault {
        offset,
        byte: bytes[offset],
        line: before.iter().filter(|&&b| b == b'\n').count() + 1,
        column: offset - line_start + 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_bad_byte_is_placed() {
        assert_eq!(first_invalid("héllo\n".as_bytes()), None);
        let fault = first_invalid(b"ab\ncd\xe9f\n\xff").expect("not UTF-8");
        assert_eq!(
            fault,
            Utf8Fault {
                offset: 5,
                byte: 0xe9,
                line: 2,
                column: 3
            }
        );
        assert_eq!(fault.place(), "line 2, column 3 (byte offset 5, 0xe9)");
        // A sequence cut short at the end of the file.
        let fault = first_invalid(b"x\xc3").expect("truncated");
        assert_eq!((fault.offset, fault.line, fault.column), (1, 1, 2));
    }
}

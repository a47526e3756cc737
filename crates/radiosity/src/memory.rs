//! How much memory the machine can give us, for guards before large allocations.

use crate::error::{Error, Result};

/// Refuses `what` (needing `needed` bytes) when it exceeds half of the memory available
/// (`None`: unknown, allowed): the rest of the pipeline and the rest of the machine need room.
pub fn refuse_beyond_half(
    what: impl FnOnce() -> String,
    needed: u64,
    available: Option<u64>,
    fix: &str,
) -> Result<()> {
    match available {
        Some(available) if needed > available / 2 => Err(Error::OutOfMemory {
            what: what(),
            needed_bytes: needed,
            available_bytes: available / 2,
            fix: fix.into(),
        }),
        _ => Ok(()),
    }
}

/// Bytes of memory available to new allocations (Linux `MemAvailable`), if known.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Peak resident memory of this process so far (Linux `VmHWM`), if known.
pub fn peak_resident_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

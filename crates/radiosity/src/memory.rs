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

/// Bytes of memory available to new allocations, if known: the machine's (Linux
/// `MemAvailable`), or less where this process may not use that much: its address-space
/// limit (`ulimit -v`, `RLIMIT_AS`) less what it has mapped, or its cgroup's `memory.max`
/// less what the cgroup uses. Without these a container or a `ulimit -v` would let a guard
/// pass that the allocation then fails, aborting the process.
pub fn available_bytes() -> Option<u64> {
    let machine = meminfo_bytes("/proc/meminfo", "MemAvailable:");
    let address_space = address_space_limit().map(|limit| {
        let mapped = meminfo_bytes("/proc/self/status", "VmSize:").unwrap_or(0);
        limit.saturating_sub(mapped)
    });
    let cgroup = cgroup_headroom();
    [machine, address_space, cgroup].into_iter().flatten().min()
}

/// A `KEY: N kB` line of a `/proc` file, in bytes.
fn meminfo_bytes(file: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// The soft address-space limit (`RLIMIT_AS`) in bytes, if there is one.
fn address_space_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// What the cgroup (v2) of this process may still allocate, if it has a limit.
fn cgroup_headroom() -> Option<u64> {
    let membership = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = membership.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = std::path::Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let max: u64 = std::fs::read_to_string(dir.join("memory.max"))
        .ok()?
        .trim()
        .parse()
        .ok()?;
    let current: u64 = std::fs::read_to_string(dir.join("memory.current"))
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(0);
    Some(max.saturating_sub(current))
}

/// Peak resident memory of this process so far (Linux `VmHWM`), if known.
pub fn peak_resident_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_are_read_from_proc() {
        // This machine has /proc: the machine's figure is known, and no limit raises it.
        let machine = meminfo_bytes("/proc/meminfo", "MemAvailable:").unwrap();
        let available = available_bytes().unwrap();
        assert!(available > 0 && available <= machine);
        assert!(meminfo_bytes("/proc/self/status", "VmSize:").unwrap() > 0);
    }
}

//! One memory budget for the process: every buffer whose size comes from a
//! file's header or a plan is checked against it *before* it is allocated,
//! so a 24-byte file that claims 65536³ samples is an error that names the
//! file, the need and the budget — not an abort.
//!
//! The default is half the machine's physical memory (`MemTotal` in
//! `/proc/meminfo`; 4 GiB where that cannot be read); `--max-memory`
//! changes it.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// The budget in bytes; 0 until set or first read.
static BUDGET: AtomicU64 = AtomicU64::new(0);

/// The budget in bytes.
pub fn get() -> u64 {
    match BUDGET.load(Ordering::Relaxed) {
        0 => {
            let b = default_budget();
            BUDGET.store(b, Ordering::Relaxed);
            b
        }
        b => b,
    }
}

/// Sets the budget (at least one byte).
pub fn set(bytes: u64) {
    BUDGET.store(bytes.max(1), Ordering::Relaxed);
}

/// Half the physical memory, or 4 GiB when it is unknown.
fn default_budget() -> u64 {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
    });
    total.map_or(4 << 30, |kib| kib.saturating_mul(1024) / 2)
}

/// Refuses `bytes` of memory for `what` (a file name, a render) when they
/// exceed the budget; `None` (a size that overflowed) is refused too.
pub fn check(what: impl std::fmt::Display, bytes: Option<u64>) -> Result<()> {
    let budget = get();
    match bytes {
        Some(b) if b <= budget => Ok(()),
        _ => Err(Error::Budget {
            what: what.to_string(),
            need: bytes,
            budget,
        }),
    }
}

/// `n` elements of `size` bytes, if that fits `u64`.
pub fn bytes(n: usize, size: usize) -> Option<u64> {
    (n as u64).checked_mul(size as u64)
}

/// Parses a size: a number of bytes, optionally with a `K`, `M`, `G` or `T`
/// suffix (powers of 1024; `KiB`, `MB` and the like are read alike).
pub fn parse(s: &str) -> Result<u64> {
    let t = s.trim();
    let digits = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(digits);
    let shift = match unit
        .trim()
        .to_ascii_lowercase()
        .trim_end_matches("ib")
        .trim_end_matches('b')
    {
        "" => 0,
        "k" => 10,
        "m" => 20,
        "g" => 30,
        "t" => 40,
        _ => {
            return Err(Error::usage(format!(
                "--max-memory `{s}`: unknown unit (K, M, G, T)"
            )))
        }
    };
    let v: f64 = num
        .parse()
        .map_err(|_| Error::usage(format!("--max-memory `{s}` is not a size (e.g. 8G)")))?;
    let b = v * (1u64 << shift) as f64;
    if !(b >= 1.0 && b < u64::MAX as f64) {
        return Err(Error::usage(format!("--max-memory `{s}` is out of range")));
    }
    Ok(b as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse("512").unwrap(), 512);
        assert_eq!(parse("8G").unwrap(), 8 << 30);
        assert_eq!(parse("1.5 MiB").unwrap(), 3 << 19);
        assert_eq!(parse("2kb").unwrap(), 2048);
        assert!(parse("lots").is_err() && parse("0").is_err() && parse("3X").is_err());
        assert!(default_budget() > 0);
    }
}

//! The host's errors: every one names what it is about — a file (and then
//! whether reading it failed or its contents are wrong), a command-line
//! value, or the core's refusal.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything the host can fail with.
#[derive(Debug)]
pub enum Error {
    /// Reading or writing `path` failed.
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The contents of `path` are malformed or unsupported.
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
    },
    /// A command-line value, option or scene-file entry is invalid (the
    /// text names it and says why).
    Usage(String),
    /// The core refused the scene, the volume or the buffers.
    Core(hisplat_core::Error),
    /// The system refused a resource (threads, a terminal).
    System(String),
    /// Failed, and another process says why (the other ranks of a
    /// distributed render: rank 0 reports every rank's failure).
    Quiet,
    /// `what` needs more memory than the budget allows ([`crate::budget`];
    /// `need` is `None` when the size does not even fit 64 bits).
    Budget {
        /// The file or the work that needs it.
        what: String,
        /// Bytes needed.
        need: Option<u64>,
        /// Bytes allowed.
        budget: u64,
    },
}

/// The host's results.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// A malformed `path`.
    pub fn format(path: &Path, reason: impl fmt::Display) -> Self {
        Error::Format {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        }
    }

    /// An invalid command-line value.
    pub fn usage(what: impl fmt::Display) -> Self {
        Error::Usage(what.to_string())
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
            Error::Format { path, reason } => write!(f, "{}: {reason}", path.display()),
            Error::Usage(what) | Error::System(what) => f.write_str(what),
            Error::Quiet => f.write_str("failed (another rank reports why)"),
            Error::Core(e) => write!(f, "{e}"),
            Error::Budget { what, need, budget } => {
                match need {
                    Some(n) => write!(f, "{what}: needs {}", Size(*n))?,
                    None => write!(f, "{what}: needs more than 2^64 bytes")?,
                }
                write!(
                    f,
                    ", more than the memory budget of {} (--max-memory)",
                    Size(*budget)
                )
            }
        }
    }
}

/// A byte count as people read it: bytes, KiB, MiB or GiB.
struct Size(u64);

impl fmt::Display for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = self.0 as f64;
        match self.0 {
            n if n < 1 << 10 => write!(f, "{n} bytes"),
            n if n < 1 << 20 => write!(f, "{:.1} KiB", b / 1024.0),
            n if n < 1 << 30 => write!(f, "{:.1} MiB", b / (1u64 << 20) as f64),
            _ => write!(f, "{:.1} GiB", b / (1u64 << 30) as f64),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            Error::Core(e) => Some(e),
            _ => None,
        }
    }
}

impl From<hisplat_core::Error> for Error {
    fn from(e: hisplat_core::Error) -> Self {
        Error::Core(e)
    }
}

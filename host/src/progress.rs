//! A progress bar on standard error for work that takes more than about a
//! second; never drawn when standard error is not a terminal (logs and
//! pipes get the plain lines only).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long work runs before its bar appears.
const DELAY: Duration = Duration::from_secs(1);

/// The most times a bar hears of steps over its job: a render takes a step
/// per plane and tile, and handing each to the bar read the clock each time
/// (2 % of a frame of the MNI head); a job of few steps passes each on.
const UPDATES: u64 = 512;

/// Counts steps of a job; safe to advance from any thread.
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    terminal: bool,
    shown: AtomicBool,
    /// Steps taken, ahead of the bar's position by less than `batch`.
    steps: AtomicU64,
    /// Steps passed on to the bar at once.
    batch: u64,
}

impl Progress {
    /// A bar of `len` steps, labelled `what`, hidden for its first second.
    pub fn new(len: u64, what: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} steps, {per_sec}, {elapsed} (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_string());
        Progress {
            bar,
            start: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
            shown: AtomicBool::new(false),
            steps: AtomicU64::new(0),
            batch: (len / UPDATES).max(1),
        }
    }

    /// Makes the job `len` steps long in all (the steps taken stay).
    pub fn set_len(&self, len: u64) {
        self.bar.set_length(len);
    }

    /// Advances by one step.
    pub fn inc(&self) {
        self.inc_by(1);
    }

    /// Advances by `n` steps; the bar moves when a batch of them is full.
    pub fn inc_by(&self, n: u32) {
        let n = u64::from(n);
        let before = self.steps.fetch_add(n, Ordering::Relaxed);
        if (before + n) / self.batch == before / self.batch {
            return;
        }
        if self.terminal
            && self.start.elapsed() >= DELAY
            && !self.shown.swap(true, Ordering::AcqRel)
        {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        // The count itself, not a sum of batches: threads may pass theirs
        // in either order.
        let pos = self.steps.load(Ordering::Relaxed);
        if pos > self.bar.position() {
            self.bar.set_position(pos);
        }
    }

    /// Prints a line above the bar (or plainly, when there is no bar).
    pub fn println(&self, line: impl AsRef<str>) {
        if self.shown.load(Ordering::Acquire) {
            self.bar.println(line);
        } else {
            eprintln!("{}", line.as_ref());
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bar hears of the steps in batches, at their count, from any
    /// number of threads, and never lags a full batch behind; a short job
    /// (the tradeoff's variants) passes on every step.
    #[test]
    fn the_bar_follows_the_count_in_batches() {
        let p = Progress::new(131_072, "test");
        assert_eq!(p.batch, 256);
        for _ in 0..3 {
            p.inc_by(100);
        }
        assert_eq!(p.bar.position(), 300, "the batch at 256 was passed on");
        p.inc_by(1);
        assert_eq!(p.bar.position(), 300, "within a batch the bar waits");
        p.inc_by(1000);
        assert_eq!(p.bar.position(), 1301);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| (0..1000).for_each(|_| p.inc()));
            }
        });
        let (pos, steps) = (p.bar.position(), p.steps.load(Ordering::Relaxed));
        assert_eq!(steps, 5301);
        assert!(pos <= steps && steps - pos < p.batch, "{pos} of {steps}");
        let short = Progress::new(30, "variants");
        short.inc();
        assert_eq!(short.bar.position(), 1);
    }
}

//! The defmt logger: frames go to the file `defmt.log` on the host through
//! semihosting (QEMU opens it in its working directory), so standard output
//! keeps the plain result lines that CI compares. Decode on the host with
//! `defmt-print -e target/thumbv7em-none-eabihf/release/hisplat-firmware < defmt.log`
//! (`cargo install defmt-print`). Logging happens outside timed sections.

use core::sync::atomic::{AtomicBool, Ordering};

use cortex_m_semihosting::nr::open::W_TRUNC_BINARY;
use cortex_m_semihosting::syscall;

#[defmt::global_logger]
struct Logger;

static TAKEN: AtomicBool = AtomicBool::new(false);
static mut RESTORE: critical_section::RestoreState = critical_section::RestoreState::invalid();
static mut ENCODER: defmt::Encoder = defmt::Encoder::new();
/// The host file's handle once opened (`usize::MAX`: refused).
static mut FILE: Option<usize> = None;

const NAME: &[u8] = b"defmt.log\0";

/// Appends encoded bytes to the log file, opening it on first use; a host
/// that refuses the file loses the log, not the run.
fn emit(bytes: &[u8]) {
    // SAFETY: only called between `acquire` and `release`, inside the
    // critical section they hold, so nothing else touches FILE.
    let file = unsafe { &mut *core::ptr::addr_of_mut!(FILE) };
    // SAFETY: SYS_OPEN with a nul-terminated name and its length.
    let fd = *file.get_or_insert_with(|| unsafe {
        syscall!(OPEN, NAME.as_ptr(), W_TRUNC_BINARY, NAME.len() - 1)
    });
    if fd != usize::MAX && !bytes.is_empty() {
        // SAFETY: SYS_WRITE of a live buffer to the handle opened above
        // (it returns the bytes not written; a lost log is acceptable).
        let _ = unsafe { syscall!(WRITE, fd, bytes.as_ptr(), bytes.len()) };
    }
}

// SAFETY: the frame is written inside a critical section taken in `acquire`
// and released in `release`; re-entrance is refused (the flag).
unsafe impl defmt::Logger for Logger {
    fn acquire() {
        // SAFETY: paired with the release in `release`.
        let restore = unsafe { critical_section::acquire() };
        if TAKEN.swap(true, Ordering::Relaxed) {
            panic!("defmt logger taken reentrantly");
        }
        // SAFETY: inside the critical section just taken.
        unsafe {
            RESTORE = restore;
            (*core::ptr::addr_of_mut!(ENCODER)).start_frame(emit);
        }
    }

    unsafe fn flush() {}

    unsafe fn release() {
        // SAFETY: the caller holds the logger (defmt's contract).
        unsafe {
            (*core::ptr::addr_of_mut!(ENCODER)).end_frame(emit);
            TAKEN.store(false, Ordering::Relaxed);
            critical_section::release(RESTORE);
        }
    }

    unsafe fn write(bytes: &[u8]) {
        // SAFETY: the caller holds the logger (defmt's contract).
        unsafe { (*core::ptr::addr_of_mut!(ENCODER)).write(bytes, emit) };
    }
}

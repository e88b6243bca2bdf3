//! Stopping a run from outside: Ctrl-C (SIGINT), and SIGTERM and SIGHUP, which schedulers
//! (Slurm's `scancel` and time limits, Kubernetes, systemd) send, finish the run with the
//! cases done so far, exit 130; a second signal quits at once. A SIGINT the run was
//! started with ignored (a background job of a non-interactive shell) stays ignored.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// The process's interrupt flag, set by the first of the signals; installed by the first
/// call, which the command line makes before any work.
pub(super) fn flag() -> Arc<AtomicBool> {
    static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    STOP.get_or_init(|| {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let sigint_ignored = sigint_ignored();
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                crate::control::external::end_all_groups();
                std::process::exit(130);
            }
            eprintln!(
                "\ninterrupted: writing the cases finished so far (a second Ctrl-C or SIGTERM quits now)"
            );
        });
        if sigint_ignored {
            // SAFETY: setting a signal's disposition to SIG_IGN touches no memory.
            unsafe {
                libc::signal(libc::SIGINT, libc::SIG_IGN);
            }
        }
        stop
    })
    .clone()
}

/// Whether this process was started with SIGINT ignored.
fn sigint_ignored() -> bool {
    // SAFETY: a null new action only reads the current one into `old`.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(libc::SIGINT, std::ptr::null(), &mut old) == 0
            && old.sa_sigaction == libc::SIG_IGN
    }
}

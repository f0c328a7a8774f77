//! SIGINT, SIGTERM (and SIGHUP for the console) become a stop request that the control
//! loop reads at its next period boundary. The handler only stores to atomics, which is
//! async-signal-safe; a second SIGINT or SIGTERM gets the default action (a way out if
//! the stop hangs). SIGHUP keeps its handler: a closing terminal sends it more than once
//! (tmux, then the kernel's hang-up of the session), and the second must not kill the
//! run before its log is finished.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::SeqCst);
    STOP.store(true, Ordering::SeqCst);
}

/// Install the handlers; `hangup` adds SIGHUP (the terminal went away).
pub fn install(hangup: bool) -> std::io::Result<()> {
    let mut sigs = vec![libc::SIGINT, libc::SIGTERM];
    if hangup {
        sigs.push(libc::SIGHUP);
    }
    for sig in sigs {
        // SAFETY: a zeroed sigaction is a valid start; the handler is an extern "C" fn
        // that only touches atomics.
        let rc = unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            sa.sa_flags = if sig == libc::SIGHUP {
                libc::SA_RESTART
            } else {
                libc::SA_RESETHAND | libc::SA_RESTART
            };
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut())
        };
        if rc != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// The signal that asked to stop, if any.
pub fn requested() -> Option<i32> {
    STOP.load(Ordering::SeqCst).then(|| SIGNAL.load(Ordering::SeqCst))
}

/// Name of a signal number for messages.
pub fn name(sig: i32) -> &'static str {
    match sig {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "signal",
    }
}

/// Ask to stop from inside the program (tests, the console's quit).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

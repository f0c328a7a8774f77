//! The I/O task's wake-up for the control thread waiting on an empty event ring: a futex.
//! The control thread sleeps in the kernel until the task has pushed or its deadline
//! comes (no socket, no lock, no allocation); the task pays one syscall per batch only
//! while the control thread is asleep. A sequence number closes the race between "the
//! ring is empty" and going to sleep: a push after the check changes it, and the futex
//! then returns at once.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

#[derive(Debug, Default)]
pub struct Wake {
    seq: AtomicU32,
    sleepers: AtomicU32,
}

impl Wake {
    /// The sequence number to pass to `wait`: read it before looking at the ring.
    pub fn seen(&self) -> u32 {
        self.seq.load(Ordering::SeqCst)
    }

    /// Sleep until `notify` after `seen()` returned `seen`, or `timeout` passes. May
    /// return early (a signal, a spurious wake-up): the caller looks again.
    pub fn wait(&self, seen: u32, timeout: Duration) {
        self.sleepers.fetch_add(1, Ordering::SeqCst);
        let ts = libc::timespec {
            tv_sec: libc::time_t::try_from(timeout.as_secs()).unwrap_or(libc::time_t::MAX),
            // Below 1e9: fits any c_long.
            tv_nsec: timeout.subsec_nanos() as libc::c_long,
        };
        // SAFETY: the futex word is a live AtomicU32 (borrowed for the whole call), the
        // timespec lives on this stack frame; FUTEX_WAIT only reads both. The result
        // (woken, timed out, EAGAIN because the word changed, EINTR) needs no handling:
        // the caller re-checks the ring and its deadline in every case.
        unsafe {
            libc::syscall(
                libc::SYS_futex,
                self.seq.as_ptr(),
                libc::FUTEX_WAIT | libc::FUTEX_PRIVATE_FLAG,
                seen,
                &ts as *const libc::timespec,
                std::ptr::null::<u32>(),
                0u32,
            );
        }
        self.sleepers.fetch_sub(1, Ordering::SeqCst);
    }

    /// Wake the waiter, if any: call after pushing.
    pub fn notify(&self) {
        self.seq.fetch_add(1, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) != 0 {
            // SAFETY: FUTEX_WAKE on a live AtomicU32; it touches no memory of ours.
            unsafe {
                libc::syscall(
                    libc::SYS_futex,
                    self.seq.as_ptr(),
                    libc::FUTEX_WAKE | libc::FUTEX_PRIVATE_FLAG,
                    i32::MAX,
                    std::ptr::null::<libc::timespec>(),
                    std::ptr::null::<u32>(),
                    0u32,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::time::Instant;

    #[test]
    fn a_wait_times_out_and_a_notify_wakes_it_early() {
        let w = Arc::new(Wake::default());
        let t0 = Instant::now();
        w.wait(w.seen(), Duration::from_millis(5));
        assert!(t0.elapsed() >= Duration::from_millis(5));

        // A notify between `seen` and `wait` is not lost.
        let seen = w.seen();
        w.notify();
        let t0 = Instant::now();
        w.wait(seen, Duration::from_secs(5));
        assert!(t0.elapsed() < Duration::from_secs(1));

        let other = w.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(20));
            other.notify();
        });
        let t0 = Instant::now();
        let seen = w.seen();
        while w.seen() == seen && t0.elapsed() < Duration::from_secs(5) {
            w.wait(seen, Duration::from_secs(5));
        }
        assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
        t.join().unwrap();
    }
}

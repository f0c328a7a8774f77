//! Pacing: `Fast` runs periods back to back (simulated time); `Realtime` sleeps to
//! absolute deadlines on CLOCK_MONOTONIC, so that a late period does not delay the next.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Pace {
    #[default]
    Fast,
    Realtime,
}

impl Pace {
    pub fn name(self) -> &'static str {
        match self {
            Pace::Fast => "fast",
            Pace::Realtime => "realtime",
        }
    }
}

/// CLOCK_MONOTONIC in nanoseconds.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    (ts.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(ts.tv_nsec as u64)
}

/// Sleep until the absolute CLOCK_MONOTONIC instant `deadline_ns`.
pub fn sleep_until_ns(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        // EINTR (a signal): go back to sleep toward the same absolute deadline.
        if rc != libc::EINTR {
            break;
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Pacer {
    pace: Pace,
    period_ns: u64,
    start_ns: u64,
}

impl Pacer {
    pub fn new(pace: Pace, period_s: f64) -> Self {
        Pacer {
            pace,
            period_ns: (period_s * 1e9).round() as u64,
            start_ns: monotonic_ns(),
        }
    }

    pub fn pace(&self) -> Pace {
        self.pace
    }

    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Deadline of period `n`.
    pub fn deadline_ns(&self, n: u64) -> u64 {
        self.start_ns + n * self.period_ns
    }

    /// Wait for period `n`; returns the wake-up time and how late it was (ns, ≥ 0).
    pub fn wait(&self, n: u64) -> (u64, u64) {
        match self.pace {
            Pace::Fast => (monotonic_ns(), 0),
            Pace::Realtime => {
                let deadline = self.deadline_ns(n);
                if monotonic_ns() < deadline {
                    sleep_until_ns(deadline);
                }
                let now = monotonic_ns();
                (now, now.saturating_sub(deadline))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_advances() {
        let a = monotonic_ns();
        let b = monotonic_ns();
        assert!(b >= a);
    }

    #[test]
    fn realtime_never_wakes_before_its_deadline() {
        let p = Pacer::new(Pace::Realtime, 0.001);
        for n in 1..20 {
            let (now, late) = p.wait(n);
            assert!(now >= p.deadline_ns(n));
            assert_eq!(late, now - p.deadline_ns(n));
        }
    }
}

//! The loop's own watchdogs: a burst of missed deadlines, and feedback that stops coming.

use saac_core::control::Feedback;

/// What the deadline watch asks of the loop this period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Deadline {
    Met,
    /// A burst on a simulated cell: warn (once).
    Warn,
    /// A burst on a cell that needs its deadlines: fault and hold.
    Fault,
}

pub(super) struct DeadlineWatch {
    /// One bit a period, the newest lowest: set when the period started over a period late.
    missed_window: u64,
    burst: u32,
    /// The backend needs its deadlines (a real cell); simulated time waits for the loop.
    critical: bool,
    warned: bool,
}

impl DeadlineWatch {
    pub fn new(burst: u32, critical: bool) -> Self {
        DeadlineWatch {
            missed_window: 0,
            burst,
            critical,
            warned: false,
        }
    }

    pub fn period(&mut self, missed: bool) -> Deadline {
        self.missed_window = (self.missed_window << 1) | u64::from(missed);
        if self.missed_window.count_ones() < self.burst {
            return Deadline::Met;
        }
        if self.critical {
            Deadline::Fault
        } else if !self.warned {
            // A late period harms nothing in simulated time: once is enough.
            self.warned = true;
            Deadline::Warn
        } else {
            Deadline::Met
        }
    }
}

/// The last fresh feedback and how many periods have gone without one.
pub(super) struct FeedbackWatch {
    stale: u32,
    stale_periods: u32,
    pub last: Feedback,
}

impl FeedbackWatch {
    pub fn new(stale_periods: u32, start: Feedback) -> Self {
        FeedbackWatch {
            stale: 0,
            stale_periods,
            last: start,
        }
    }

    pub fn fresh(&mut self, fb: Feedback) -> Feedback {
        self.stale = 0;
        self.last = fb;
        fb
    }

    /// No sample this period; true once too many periods in a row had none.
    pub fn missing(&mut self) -> bool {
        self.stale = self.stale.saturating_add(1);
        self.stale >= self.stale_periods
    }
}

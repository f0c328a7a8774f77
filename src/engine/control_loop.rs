//! The loop body, one per period, the same at fast and at realtime pace:
//! wait → due commands → read feedback → `ControlCore::step` → write command → hand over.
//! Nothing here allocates, locks or formats after start.

use super::command::Command;
use super::pacer::{monotonic_ns, Pace, Pacer};
use super::{Record, RunSpec};
use crate::control::{ControlCore, CoreCommand, Feedback};
use crate::cycle::Faults;
use crate::event::{Event, EventKind};

/// What the loop counted while it ran.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopStats {
    pub periods: u64,
    /// Records the hand-off ring could not take (realtime only; fast pace waits instead).
    pub dropped: u64,
    pub stopped: bool,
}

/// Periods without fresh feedback before the loop holds.
pub const STALE_LIMIT_PERIODS: u32 = 4;

struct Out {
    producer: rtrb::Producer<Record>,
    pace: Pace,
    dropped: u64,
}

impl Out {
    fn push(&mut self, mut r: Record) {
        loop {
            match self.producer.push(r) {
                Ok(()) => return,
                Err(rtrb::PushError::Full(back)) => {
                    // Simulated time can wait for the log; real time cannot.
                    if self.pace == Pace::Realtime || self.producer.is_abandoned() {
                        self.dropped += 1;
                        return;
                    }
                    r = back;
                    std::thread::yield_now();
                }
            }
        }
    }
}

fn apply(core: &mut ControlCore, cmd: Command, t_s: f64, log_time_ns: u64, out: &mut Out) -> bool {
    let (name, value) = cmd.describe();
    let result = match cmd {
        Command::Core(c) => core.command(c),
        Command::Gain(g, v) => core.command(CoreCommand::SetGains(g.set(core.gains(), v))),
        Command::Mark(label) => {
            out.push(Record::Event {
                event: Event {
                    t_s,
                    kind: EventKind::Mark(label),
                },
                log_time_ns,
            });
            return false;
        }
        Command::Stop => {
            // Stop freezes the arm where it is before the run ends.
            let _ = core.command(CoreCommand::Hold);
            Ok(())
        }
    };
    let kind = match result {
        Ok(()) => EventKind::Command { name, value },
        Err(_) => EventKind::Refused { name },
    };
    out.push(Record::Event {
        event: Event { t_s, kind },
        log_time_ns,
    });
    matches!(cmd, Command::Stop)
}

pub fn run(spec: RunSpec, producer: rtrb::Producer<Record>) -> LoopStats {
    let RunSpec {
        mut core,
        mut backend,
        pace,
        periods,
        script,
        start_epoch_ns,
    } = spec;
    let period_s = core.period_s();
    let pacer = Pacer::new(pace, period_s);
    let mut out = Out {
        producer,
        pace,
        dropped: 0,
    };
    let mut next = 0usize;
    let mut stale = 0u32;
    let mut last_fb = Feedback {
        x_m: core.x_c_m(),
        f_n: 0.0,
    };
    let mut stopped = false;
    let mut n: u64 = 0;
    let log_time = |n: u64, wake_ns: u64| match pace {
        Pace::Fast => start_epoch_ns + n * pacer.period_ns(),
        Pace::Realtime => start_epoch_ns + wake_ns.saturating_sub(pacer.start_ns()),
    };
    out.push(Record::Event {
        event: Event {
            t_s: 0.0,
            kind: EventKind::RunStarted,
        },
        log_time_ns: log_time(0, pacer.start_ns()),
    });

    while periods.is_none_or(|p| n < p) && !stopped {
        let (wake_ns, late_ns) = pacer.wait(n);
        let t_s = n as f64 * period_s;
        let log_time_ns = log_time(n, wake_ns);

        // Commands due by now, applied at this period boundary.
        while next < script.len() && script[next].t_s <= t_s + 0.5 * period_s {
            stopped |= apply(&mut core, script[next].command, t_s, log_time_ns, &mut out);
            next += 1;
        }

        let fb = match backend.read() {
            Ok(Some(fb)) => {
                stale = 0;
                last_fb = fb;
                fb
            }
            Ok(None) => {
                stale = stale.saturating_add(1);
                if stale == STALE_LIMIT_PERIODS {
                    core.raise(Faults::STALE_FEEDBACK);
                    let _ = core.command(CoreCommand::Hold);
                }
                last_fb
            }
            Err(_) => {
                core.raise(Faults::BACKEND);
                let _ = core.command(CoreCommand::Hold);
                last_fb
            }
        };
        let mut cycle = core.step(t_s, fb);
        if backend.write(cycle.x_c_m).is_err() {
            core.raise(Faults::BACKEND);
            let _ = core.command(CoreCommand::Hold);
        }
        if pace == Pace::Realtime {
            cycle.period_error_us = late_ns as f64 / 1e3;
        }
        cycle.compute_us = monotonic_ns().saturating_sub(wake_ns) as f64 / 1e3;
        out.push(Record::Cycle { cycle, log_time_ns });
        n += 1;
    }
    let end_ns = log_time(n, monotonic_ns());
    out.push(Record::Event {
        event: Event {
            t_s: n as f64 * period_s,
            kind: EventKind::RunEnded,
        },
        log_time_ns: end_ns,
    });
    LoopStats {
        periods: n,
        dropped: out.dropped,
        stopped,
    }
}

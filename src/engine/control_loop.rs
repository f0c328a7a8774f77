//! The loop body, one per period, the same at fast and at realtime pace:
//! wait → due commands → read feedback → `ControlCore::step` → write command → hand over.
//! Nothing here allocates, locks or formats after start.

use super::command::Command;
use super::task_runner::TaskRunner;
use super::{signals, Record, RunSpec};
use crate::control::{ControlCore, CoreCommand, Feedback};
use crate::cycle::Faults;
use crate::event::{Event, EventKind};
use crate::pacer::{monotonic_ns, Pace, Pacer};
use crate::rt;

/// What the loop counted while it ran.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopStats {
    pub periods: u64,
    /// Records the log ring could not take (realtime only; fast pace waits instead).
    pub dropped: u64,
    /// Records the viewer rings could not take, summed over viewers.
    pub viewer_dropped: u64,
    /// The run ended on a Stop command or a signal, not on its period count.
    pub stopped: bool,
    /// The signal that stopped it, if any.
    pub signal: Option<i32>,
}

/// Commands taken from the ring in one period at the most, so a flood cannot stall it.
const MAX_COMMANDS_PER_PERIOD: usize = 16;

struct Out {
    log: rtrb::Producer<Record>,
    viewers: Vec<rtrb::Producer<Record>>,
    pace: Pace,
    dropped: u64,
    viewer_dropped: u64,
}

impl Out {
    fn push(&mut self, mut r: Record) {
        loop {
            match self.log.push(r) {
                Ok(()) => break,
                Err(rtrb::PushError::Full(back)) => {
                    // Simulated time can wait for the log; real time cannot.
                    if self.pace == Pace::Realtime || self.log.is_abandoned() {
                        self.dropped += 1;
                        break;
                    }
                    r = back;
                    std::thread::yield_now();
                }
            }
        }
        // A viewer that falls behind loses periods, never the loop's time.
        for v in &mut self.viewers {
            if v.push(r).is_err() && !v.is_abandoned() {
                self.viewer_dropped += 1;
            }
        }
    }

    /// A frame for the log only (viewers draw periods, not frames). A full ring drops it
    /// at realtime pace and counts it; fast pace waits, as for any record.
    fn push_frame(&mut self, frame: crate::backend::LoggedFrame, log_time_ns: u64) {
        let mut r = Record::Frame { frame, log_time_ns };
        loop {
            match self.log.push(r) {
                Ok(()) => break,
                Err(rtrb::PushError::Full(back)) => {
                    if self.pace == Pace::Realtime || self.log.is_abandoned() {
                        self.dropped += 1;
                        break;
                    }
                    r = back;
                    std::thread::yield_now();
                }
            }
        }
    }

    fn event(&mut self, t_s: f64, kind: EventKind, log_time_ns: u64) {
        self.push(Record::Event {
            event: Event { t_s, kind },
            log_time_ns,
        });
    }
}

/// Apply one operator command; returns true for Stop.
fn apply(
    core: &mut ControlCore,
    task: &mut Option<TaskRunner>,
    cmd: Command,
    t_s: f64,
    log_time_ns: u64,
    out: &mut Out,
) -> bool {
    let (name, value) = cmd.describe();
    let result = match cmd {
        Command::Task(t) => match task.as_mut().map(|r| r.command(t, core)) {
            Some(true) => Ok(()),
            _ => Err(crate::control::Refused::Invalid(
                "no task, or not in a state for that",
            )),
        },
        Command::Core(c) => core.command(c),
        // On the gains in force: the operator takes over from what the schedule was running.
        Command::Gain(g, v) => core.command(CoreCommand::SetGains(g.set(core.gains_in_force(), v))),
        Command::Mark(label) => {
            out.event(t_s, EventKind::Mark(label), log_time_ns);
            return false;
        }
        Command::Stop => Ok(()),
    };
    let kind = match result {
        Ok(()) => EventKind::Command { name, value },
        Err(_) => EventKind::Refused { name },
    };
    out.event(t_s, kind, log_time_ns);
    matches!(cmd, Command::Stop)
}

/// EMCY events logged a period; more wait for the next (a node cannot send that many).
const MAX_EMCY_PER_PERIOD: usize = 8;

pub fn run(spec: RunSpec, log: rtrb::Producer<Record>) -> LoopStats {
    let RunSpec {
        mut core,
        mut backend,
        pace,
        periods,
        script,
        start_epoch_ns,
        rt: rt_settings,
        mut commands,
        mut estop,
        viewers,
        watch_signals,
        mut task,
        stop_when_task_over,
    } = spec;
    let period_s = core.period_s();
    let safety = core.safety();
    // Simulated time has no deadline: a fast run under SCHED_FIFO would only starve the
    // machine (and its own log thread, on a pinned CPU).
    let refused = match pace {
        Pace::Realtime => {
            let refused = rt::apply(&rt_settings);
            // mlockall stalls the other threads' page faults while it locks the process:
            // a period's pause lets the I/O threads bring period 0 a fresh sample.
            crate::pacer::sleep_until_ns(monotonic_ns() + (period_s * 1e9) as u64);
            refused
        }
        Pace::Fast => Vec::new(),
    };
    let pacer = Pacer::new(pace, period_s);
    // Real time logs wall time from the pacer's start, not from the caller's (a console
    // that took seconds to connect would log every period that much early).
    let epoch_ns = match pace {
        Pace::Fast => start_epoch_ns,
        Pace::Realtime => crate::timefmt::now_epoch_ns(),
    };
    let mut out = Out {
        log,
        viewers,
        pace,
        dropped: 0,
        viewer_dropped: 0,
    };
    let log_time = |n: u64, wake_ns: u64| match pace {
        Pace::Fast => epoch_ns + n * pacer.period_ns(),
        Pace::Realtime => epoch_ns + wake_ns.saturating_sub(pacer.start_ns()),
    };
    out.event(0.0, EventKind::RunStarted, log_time(0, pacer.start_ns()));
    for w in refused {
        out.event(0.0, EventKind::Warning(w), log_time(0, pacer.start_ns()));
    }

    let mut next = 0usize;
    let mut stale = 0u32;
    let mut last_fb = Feedback {
        x_m: core.x_c_m(),
        f_n: 0.0,
    };
    let mut missed_window = 0u64;
    let deadline_critical = backend.deadline_critical();
    let mut had_faults = false;
    // Not the core's: so that the first period tells the backend the starting mode.
    let mut last_mode = (crate::cycle::Mode::Idle, true);
    let mut link = backend.link();
    if let Some(l) = link {
        out.event(0.0, EventKind::Link(l), log_time(0, pacer.start_ns()));
    }
    let mut warned_burst = false;
    let mut stop = false;
    let mut signal = None;
    let mut n: u64 = 0;

    while periods.is_none_or(|p| n < p) {
        let (wake_ns, late_ns) = pacer.wait(n);
        let t_s = n as f64 * period_s;
        let log_time_ns = log_time(n, wake_ns);

        // A period that starts more than one period late is a missed deadline.
        missed_window = (missed_window << 1) | u64::from(late_ns > pacer.period_ns());
        if missed_window.count_ones() >= safety.missed_deadline_burst {
            if !deadline_critical {
                // Simulated time waits for the loop: a late period harms nothing, so warn once.
                if !warned_burst {
                    warned_burst = true;
                    out.event(
                        t_s,
                        EventKind::Warning("missed-deadline burst (simulated cell: no hold)"),
                        log_time_ns,
                    );
                }
            } else if !core.faults().contains(Faults::DEADLINE_MISS) {
                core.raise(Faults::DEADLINE_MISS);
                let _ = core.command(CoreCommand::Hold);
            }
        }

        // The E-stop ring first, so that no backlog of other commands delays it; its
        // Hold is applied after them, so that a command of the same period cannot undo it.
        let mut estop_cmd = None;
        if let Some(ring) = estop.as_mut() {
            for _ in 0..MAX_COMMANDS_PER_PERIOD {
                match ring.pop() {
                    Ok(cmd) => estop_cmd = Some(cmd),
                    Err(_) => break,
                }
            }
        }
        // Commands due by now, applied at this period boundary.
        while next < script.len() && script[next].t_s <= t_s + 0.5 * period_s {
            stop |= apply(
                &mut core,
                &mut task,
                script[next].command,
                t_s,
                log_time_ns,
                &mut out,
            );
            next += 1;
        }
        if let Some(ring) = commands.as_mut() {
            for _ in 0..MAX_COMMANDS_PER_PERIOD {
                match ring.pop() {
                    Ok(cmd) => stop |= apply(&mut core, &mut task, cmd, t_s, log_time_ns, &mut out),
                    Err(_) => break,
                }
            }
        }
        if let Some(cmd) = estop_cmd {
            stop |= apply(&mut core, &mut task, cmd, t_s, log_time_ns, &mut out);
        }
        if watch_signals && signal.is_none() {
            if let Some(sig) = signals::requested() {
                signal = Some(sig);
                stop = true;
                out.event(
                    t_s,
                    EventKind::Command {
                        name: signals::name(sig),
                        value: None,
                    },
                    log_time_ns,
                );
            }
        }
        if stop {
            // The safe state: the arm stays where it is; this last period commands it.
            let _ = core.command(CoreCommand::Hold);
        }
        // Cleared by the operator: a cell that stopped on its own fault may go on.
        let faulted = !core.faults().is_empty();
        if had_faults && !faulted {
            backend.rearm();
        }
        had_faults = faulted;
        // Drives that need enabling hear of Start, and of a fault hold, this period.
        let mode_now = (core.mode(), faulted);
        if mode_now != last_mode {
            last_mode = mode_now;
            backend.mode(mode_now.0, mode_now.1);
        }

        let read_start_ns = monotonic_ns();
        let fb = match backend.read() {
            Ok(Some(fb)) => {
                stale = 0;
                last_fb = fb;
                fb
            }
            Ok(None) => {
                stale = stale.saturating_add(1);
                // Raised again if the operator clears it while feedback is still stale.
                if stale >= safety.stale_periods && !core.faults().contains(Faults::STALE_FEEDBACK) {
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
        // The backend's own watchdogs (CAN: missing nodes, heartbeats, bad frames, bus).
        let found = backend.take_faults();
        if !found.is_empty() && !core.faults().contains(found) {
            core.raise(found);
            let _ = core.command(CoreCommand::Hold);
        }
        let step_start_ns = monotonic_ns();
        // The task moves the tool across the part before the force loop's step.
        let task_out = task.as_mut().map(|r| r.step(&mut core, period_s));
        if let Some(o) = &task_out {
            // Refused before the run on a backend without lateral motion; still a fault.
            if backend.set_lateral(o.lateral_m).is_err() && !core.faults().contains(Faults::BACKEND) {
                core.raise(Faults::BACKEND);
                let _ = core.command(CoreCommand::Hold);
            }
        }
        let mut cycle = core.step(t_s, fb);
        // Read before the write moves the simulator on: the force behind this reading.
        cycle.true_f_n = backend.true_force_n().unwrap_or(f64::NAN);
        if let Some(h) = backend.sensor() {
            cycle.sensor_age_us = h.age_us;
            cycle.sensor_rate_hz = h.rate_hz;
            cycle.sensor_lost = h.lost;
        }
        if let Some(o) = task_out {
            cycle.lateral_x_m = o.lateral_m[0];
            cycle.lateral_y_m = o.lateral_m[1];
            cycle.task = o.state;
            cycle.pass = o.pass;
            cycle.task_done_m = o.done_m;
            cycle.task_left_s = o.left_s;
        }
        let write_start_ns = monotonic_ns();
        if backend.write(cycle.x_c_m).is_err() {
            core.raise(Faults::BACKEND);
            let _ = core.command(CoreCommand::Hold);
        }
        // Refused by the IK: latched now, held from the next period (the joints keep
        // their last targets meanwhile, so the arm did not move).
        let found = backend.take_faults();
        if !found.is_empty() && !core.faults().contains(found) {
            core.raise(found);
            let _ = core.command(CoreCommand::Hold);
        }
        backend.take_frames(&mut |frame| out.push_frame(frame, log_time_ns));
        // A node's EMCY with its code, beside the fault it raised.
        for _ in 0..MAX_EMCY_PER_PERIOD {
            match backend.take_emcy() {
                Some(e) => out.event(t_s, e, log_time_ns),
                None => break,
            }
        }
        let now_link = backend.link();
        if now_link != link {
            link = now_link;
            if let Some(l) = link {
                out.event(t_s, EventKind::Link(l), log_time_ns);
            }
        }
        let write_end_ns = monotonic_ns();
        if pace == Pace::Realtime {
            cycle.period_error_us = late_ns as f64 / 1e3;
        }
        cycle.read_us = step_start_ns.saturating_sub(read_start_ns) as f64 / 1e3;
        cycle.step_us = write_start_ns.saturating_sub(step_start_ns) as f64 / 1e3;
        cycle.write_us = write_end_ns.saturating_sub(write_start_ns) as f64 / 1e3;
        cycle.compute_us = monotonic_ns().saturating_sub(wake_ns) as f64 / 1e3;
        cycle.dropped = out.dropped;
        cycle.viewer_dropped = out.viewer_dropped;
        out.push(Record::Cycle { cycle, log_time_ns });
        n += 1;
        if stop_when_task_over && task.as_ref().is_some_and(|r| r.is_over(&core)) {
            stop = true;
        }
        if stop {
            break;
        }
    }
    backend.shutdown();
    out.event(
        n as f64 * period_s,
        EventKind::RunEnded,
        log_time(n, monotonic_ns()),
    );
    LoopStats {
        periods: n,
        dropped: out.dropped,
        viewer_dropped: out.viewer_dropped,
        stopped: stop,
        signal,
    }
}

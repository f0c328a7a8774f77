//! The loop body, one per period, the same at fast and at realtime pace:
//! wait → due commands → read feedback → task → `ControlCore::step` → write command →
//! hand over. Nothing here allocates, locks or formats after start.

mod inputs;
mod out;
mod watch;

use super::command::{Command, Confirmation};
use super::setup_moves::SetupMoves;
use super::task_runner::TaskRunner;
use super::{signals, Record, RunSpec};
use crate::backend::Backend;
use crate::pacer::{monotonic_ns, Pace, Pacer};
use crate::rt;
use inputs::{Inputs, MAX_COMMANDS_PER_PERIOD};
use out::Out;
use saac_core::control::{ControlCore, CoreCommand, Feedback, Refused};
use saac_core::cycle::{BackendPart, Cycle, Faults, Mode, TaskPart, TimingPart};
use saac_core::event::EventKind;
use watch::{Deadline, DeadlineWatch, FeedbackWatch};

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

/// EMCY events logged a period; more wait for the next (a node cannot send that many).
const MAX_EMCY_PER_PERIOD: usize = 8;

pub fn run(spec: RunSpec, log: rtrb::Producer<Record>) -> LoopStats {
    let mut l = Loop::start(spec, log);
    while l.periods.is_none_or(|p| l.n < p) {
        if l.period() {
            break;
        }
    }
    l.finish()
}

/// Where one period is in time.
#[derive(Debug, Clone, Copy)]
struct Tick {
    t_s: f64,
    wake_ns: u64,
    late_ns: u64,
    log_time_ns: u64,
}

/// The monotonic times at which a period's stages began, for its timing fields.
#[derive(Debug, Clone, Copy)]
struct Stamps {
    read_start_ns: u64,
    step_start_ns: u64,
    write_start_ns: u64,
    write_end_ns: u64,
}

/// The loop's state between periods; one method per stage of a period.
struct Loop {
    core: ControlCore,
    backend: Box<dyn Backend>,
    task: Option<TaskRunner>,
    setup: Option<SetupMoves>,
    inputs: Inputs,
    out: Out,
    pacer: Pacer,
    pace: Pace,
    period_s: f64,
    /// Wall-clock time of period 0, for log times.
    epoch_ns: u64,
    periods: Option<u64>,
    watch_signals: bool,
    stop_when_task_over: bool,
    deadline: DeadlineWatch,
    feedback: FeedbackWatch,
    had_faults: bool,
    /// The mode and fault state the backend was last told of.
    last_mode: (Mode, bool),
    /// The link state last seen, as its event (so the loop names no cell type).
    link: Option<EventKind>,
    stop: bool,
    signal: Option<i32>,
    n: u64,
}

impl Loop {
    fn start(spec: RunSpec, log: rtrb::Producer<Record>) -> Loop {
        let RunSpec {
            core,
            backend,
            pace,
            periods,
            script,
            start_epoch_ns,
            rt: rt_settings,
            commands,
            estop,
            viewers,
            frame_viewers,
            watch_signals,
            task,
            stop_when_task_over,
            warnings,
            setup,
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
        let start_fb = Feedback {
            x_m: core.x_c_m(),
            f_n: 0.0,
        };
        let mut l = Loop {
            deadline: DeadlineWatch::new(safety.missed_deadline_burst, backend.deadline_critical()),
            feedback: FeedbackWatch::new(safety.stale_periods, start_fb),
            link: backend.link().map(EventKind::Link),
            core,
            backend,
            task,
            setup,
            inputs: Inputs::new(script, commands, estop),
            out: Out::new(log, viewers, frame_viewers, pace),
            pacer,
            pace,
            period_s,
            epoch_ns,
            periods,
            watch_signals,
            stop_when_task_over,
            had_faults: false,
            // Not the core's: so that the first period tells the backend the starting mode.
            last_mode: (Mode::Idle, true),
            stop: false,
            signal: None,
            n: 0,
        };
        let t0_ns = l.log_time(0, l.pacer.start_ns());
        l.out.event(0.0, EventKind::RunStarted, t0_ns);
        for w in refused.into_iter().chain(warnings) {
            l.out.event(0.0, EventKind::Warning(w), t0_ns);
        }
        if let Some(link) = l.link {
            l.out.event(0.0, link, t0_ns);
        }
        l
    }

    /// The log time of period `n` that woke at `wake_ns`.
    fn log_time(&self, n: u64, wake_ns: u64) -> u64 {
        match self.pace {
            Pace::Fast => self.epoch_ns + n * self.pacer.period_ns(),
            Pace::Realtime => self.epoch_ns + wake_ns.saturating_sub(self.pacer.start_ns()),
        }
    }

    /// One period; returns true when the run stops after it.
    fn period(&mut self) -> bool {
        let (wake_ns, late_ns) = self.pacer.wait(self.n);
        let tick = Tick {
            t_s: self.n as f64 * self.period_s,
            wake_ns,
            late_ns,
            log_time_ns: self.log_time(self.n, wake_ns),
        };
        self.check_deadline(&tick);
        self.take_commands(&tick);
        self.tell_backend_mode();
        let read_start_ns = monotonic_ns();
        let fb = self.read_feedback();
        self.step_setup(&fb, &tick);
        let step_start_ns = monotonic_ns();
        let task = self.step_task();
        let core = self.core.step_part(tick.t_s, fb);
        // Read before the write moves the simulator on: the force behind this reading.
        let backend = self.backend_part();
        let write_start_ns = monotonic_ns();
        self.write_command(core.x_c_m);
        self.pass_on_backend_news(&tick);
        let stamps = Stamps {
            read_start_ns,
            step_start_ns,
            write_start_ns,
            write_end_ns: monotonic_ns(),
        };
        let timing = self.timing_part(&tick, &stamps);
        let cycle = Cycle::assemble(core, task, backend, timing);
        self.out.push(Record::Cycle {
            cycle,
            log_time_ns: tick.log_time_ns,
        });
        self.n += 1;
        if self.stop_when_task_over && self.task.as_ref().is_some_and(|r| r.is_over(&self.core)) {
            self.stop = true;
        }
        self.stop
    }

    /// Latch `f` and hold: every fault the loop finds (the core finds its own) ends here.
    fn raise_and_hold(&mut self, f: Faults) {
        self.core.raise(f);
        let _ = self.core.command(CoreCommand::Hold);
    }

    /// `raise_and_hold`, unless `f` is empty or already latched (a hold ordered once is
    /// not ordered again each period, so that the operator's retract can go on).
    fn raise_once(&mut self, f: Faults) {
        if !f.is_empty() && !self.core.faults().contains(f) {
            self.raise_and_hold(f);
        }
    }

    /// A period that starts more than one period late is a missed deadline.
    fn check_deadline(&mut self, tick: &Tick) {
        match self.deadline.period(tick.late_ns > self.pacer.period_ns()) {
            Deadline::Met => {}
            Deadline::Warn => self.out.event(
                tick.t_s,
                EventKind::Warning("missed-deadline burst (simulated cell: no hold)"),
                tick.log_time_ns,
            ),
            Deadline::Fault => self.raise_once(Faults::DEADLINE_MISS),
        }
    }

    /// The commands due by now, applied at this period boundary, then a signal's stop.
    fn take_commands(&mut self, tick: &Tick) {
        // The E-stop ring first, so that no backlog of other commands delays it; its
        // Hold is applied after them, so that a command of the same period cannot undo it.
        let estop = self.inputs.take_estop();
        while let Some(cmd) = self.inputs.next_due(tick.t_s, self.period_s) {
            self.stop |= self.apply(cmd, tick);
        }
        for _ in 0..MAX_COMMANDS_PER_PERIOD {
            match self.inputs.pop_live() {
                Some(cmd) => self.stop |= self.apply(cmd, tick),
                None => break,
            }
        }
        if let Some(cmd) = estop {
            self.stop |= self.apply(cmd, tick);
        }
        if self.watch_signals && self.signal.is_none() {
            if let Some(sig) = signals::requested() {
                self.signal = Some(sig);
                self.stop = true;
                let kind = EventKind::Command {
                    name: signals::name(sig),
                    value: None,
                };
                self.out.event(tick.t_s, kind, tick.log_time_ns);
            }
        }
        if self.stop {
            // The safe state: the arm stays where it is; this last period commands it.
            let _ = self.core.command(CoreCommand::Hold);
        }
    }

    /// Apply one operator command and confirm it (or its refusal); returns true for Stop.
    fn apply(&mut self, cmd: Command, tick: &Tick) -> bool {
        let result = match cmd {
            Command::Task(t) => match self.task.as_mut().map(|r| r.command(t, &mut self.core)) {
                Some(true) => Ok(()),
                _ => Err(Refused::Invalid("no task, or not in a state for that")),
            },
            Command::Core(CoreCommand::Start) if self.setup_blocks_start() => Err(Refused::Invalid(
                "the tool was jogged off the task's start, or a jog is moving: restart the console to run the task",
            )),
            Command::Core(c) => self.core.command(c),
            // On the gains in force: the operator takes over from what the schedule was running.
            Command::Gain(g, v) => {
                let gains = g.set(self.core.gains_in_force(), v);
                self.core.command(CoreCommand::SetGains(gains))
            }
            Command::Mark(_) | Command::Stop => Ok(()),
            Command::Jog(_) | Command::Touch => self.apply_setup(cmd),
        };
        let confirmation = Confirmation {
            t_s: tick.t_s,
            command: cmd,
            refused: result.err(),
        };
        self.out.confirm(confirmation, tick.log_time_ns);
        matches!(cmd, Command::Stop)
    }

    /// A jog or a touch-off, if the loop is idle; the cell checks a jog's line first.
    fn apply_setup(&mut self, cmd: Command) -> Result<(), Refused> {
        let busy = self
            .task
            .as_ref()
            .is_some_and(|t| t.moves_the_arm() || self.core.mode() != Mode::Idle);
        let Some(s) = self.setup.as_mut() else {
            return Err(Refused::Invalid("this run takes no jog or touch-off"));
        };
        match cmd {
            Command::Jog(d) => s.jog(d, &self.core, &*self.backend, busy),
            _ => s.touch(&self.core, busy),
        }
    }

    /// A Start while a jog or touch-off moves, or with a task after a jog moved the tool
    /// off the task's start (its route begins there).
    fn setup_blocks_start(&self) -> bool {
        self.setup
            .as_ref()
            .is_some_and(|s| s.is_moving() || (self.task.is_some() && s.moved()))
    }

    /// The setup move of this period (after the read, before the core's step).
    fn step_setup(&mut self, fb: &Feedback, tick: &Tick) {
        let Some(s) = self.setup.as_mut() else {
            return;
        };
        if let Some(e) = s.step(&mut self.core, &mut *self.backend, fb) {
            self.out.event(tick.t_s, e, tick.log_time_ns);
        }
    }

    /// Drives that need enabling hear of Start, and of a fault hold, this period.
    fn tell_backend_mode(&mut self) {
        // Cleared by the operator: a cell that stopped on its own fault may go on.
        let faulted = !self.core.faults().is_empty();
        if self.had_faults && !faulted {
            self.backend.rearm();
        }
        self.had_faults = faulted;
        // A task's transit moves the arm while the force loop idles: drives stay enabled.
        let transit = self.task.as_ref().is_some_and(TaskRunner::moves_the_arm)
            || self.setup.as_ref().is_some_and(SetupMoves::is_moving);
        let mode = match self.core.mode() {
            Mode::Idle if transit => Mode::Run,
            m => m,
        };
        let mode_now = (mode, faulted);
        if mode_now != self.last_mode {
            self.last_mode = mode_now;
            self.backend.mode(mode_now.0, mode_now.1);
        }
    }

    /// This period's feedback, or the last fresh one; with the backend's watchdogs.
    fn read_feedback(&mut self) -> Feedback {
        let fb = match self.backend.read() {
            Ok(Some(fb)) => self.feedback.fresh(fb),
            Ok(None) => {
                // Raised again if the operator clears it while feedback is still stale.
                if self.feedback.missing() {
                    self.raise_once(Faults::STALE_FEEDBACK);
                }
                self.feedback.last
            }
            Err(_) => {
                self.raise_and_hold(Faults::BACKEND);
                self.feedback.last
            }
        };
        // The backend's own watchdogs (CAN: missing nodes, heartbeats, bad frames, bus).
        let found = self.backend.take_faults();
        self.raise_once(found);
        fb
    }

    /// The task moves the tool across the part before the force loop's step.
    fn step_task(&mut self) -> TaskPart {
        let Some(runner) = self.task.as_mut() else {
            return TaskPart::NONE;
        };
        runner.set_arm_following(self.backend.following());
        let o = runner.step(&mut self.core, self.period_s);
        // Refused before the run on a backend without lateral motion; still a fault.
        if self.backend.set_lateral(o.lateral_m).is_err() {
            self.raise_once(Faults::BACKEND);
        }
        o.part()
    }

    /// What the cell knows and the core does not.
    fn backend_part(&self) -> BackendPart {
        let sensor = self.backend.sensor();
        BackendPart {
            true_f_n: self.backend.true_force_n().unwrap_or(f64::NAN),
            sensor_age_us: sensor.map_or(0.0, |h| h.age_us),
            sensor_rate_hz: sensor.map_or(0.0, |h| h.rate_hz),
            sensor_lost: sensor.map_or(0, |h| h.lost),
            arm: self.backend.arm_part(),
        }
    }

    fn write_command(&mut self, x_c_m: f64) {
        if self.backend.write(x_c_m).is_err() {
            self.raise_and_hold(Faults::BACKEND);
        }
        // Refused by the IK: latched now, held from the next period (the joints keep
        // their last targets meanwhile, so the arm did not move).
        let found = self.backend.take_faults();
        self.raise_once(found);
    }

    /// The backend's frames, EMCY events and link changes, to the log.
    fn pass_on_backend_news(&mut self, tick: &Tick) {
        let log_time_ns = tick.log_time_ns;
        let out = &mut self.out;
        self.backend
            .take_frames(&mut |frame| out.push_frame(frame, log_time_ns));
        // A node's EMCY with its code, beside the fault it raised.
        for _ in 0..MAX_EMCY_PER_PERIOD {
            match self.backend.take_emcy() {
                Some(e) => self.out.event(tick.t_s, e, log_time_ns),
                None => break,
            }
        }
        let now_link = self.backend.link().map(EventKind::Link);
        if now_link != self.link {
            self.link = now_link;
            if let Some(l) = now_link {
                self.out.event(tick.t_s, l, log_time_ns);
            }
        }
    }

    /// Measured last, just before the hand-off, so that `compute_us` covers the period.
    fn timing_part(&self, tick: &Tick, s: &Stamps) -> TimingPart {
        let us = |ns: u64| ns as f64 / 1e3;
        TimingPart {
            // Simulated time has no deadline to miss.
            period_error_us: match self.pace {
                Pace::Realtime => us(tick.late_ns),
                Pace::Fast => 0.0,
            },
            read_us: us(s.step_start_ns.saturating_sub(s.read_start_ns)),
            step_us: us(s.write_start_ns.saturating_sub(s.step_start_ns)),
            write_us: us(s.write_end_ns.saturating_sub(s.write_start_ns)),
            compute_us: us(monotonic_ns().saturating_sub(tick.wake_ns)),
            dropped: self.out.dropped,
            viewer_dropped: self.out.viewer_dropped,
        }
    }

    fn finish(mut self) -> LoopStats {
        self.backend.shutdown();
        let t_s = self.n as f64 * self.period_s;
        let log_time_ns = self.log_time(self.n, monotonic_ns());
        self.out.event(t_s, EventKind::RunEnded, log_time_ns);
        LoopStats {
            periods: self.n,
            dropped: self.out.dropped,
            viewer_dropped: self.out.viewer_dropped,
            stopped: self.stop,
            signal: self.signal,
        }
    }
}

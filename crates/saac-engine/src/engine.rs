//! The engine: a dedicated control thread that runs the loop at the profile's period and
//! hands every period over lock-free; a consumer thread logs it and keeps the metrics.

pub mod build;
pub mod command;
pub mod control_loop;
pub mod setup_moves;
pub mod signals;
pub mod sink;
pub mod task_runner;

use std::thread;

use crate::backend::Backend;
pub use command::{Command, Confirmation, Scheduled};
pub use control_loop::LoopStats;
use saac_core::control::ControlCore;
use saac_core::cycle::Cycle;
use saac_core::event::Event;
// The engine runs at a pace; a run spec names it, so it is part of the engine's API.
pub use crate::pacer::Pace;
pub use sink::Sink;

/// What the control thread hands over: a period, or an event it alone knows of.
// A ring slot holds any variant in place: boxing the period would allocate on the
// control thread.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Record {
    Cycle {
        cycle: Cycle,
        log_time_ns: u64,
    },
    Event {
        event: Event,
        log_time_ns: u64,
    },
    /// An operator command the loop applied or refused (logged as its `event()`).
    Command {
        confirmation: Confirmation,
        log_time_ns: u64,
    },
    /// A CAN frame, both ways (when `can.log_frames` is on).
    Frame {
        frame: crate::backend::LoggedFrame,
        log_time_ns: u64,
    },
}

/// Capacity of the hand-off ring: 4 s of periods at 200 Hz with their CAN frames (about
/// 17 a period when they are logged), so that a stalled disk has time to recover before
/// anything is dropped.
pub const RING_CAPACITY: usize = 16384;

/// Everything a run needs.
pub struct RunSpec {
    pub core: ControlCore,
    pub backend: Box<dyn Backend>,
    pub pace: Pace,
    /// Stop after this many periods; `None` runs until a Stop command.
    pub periods: Option<u64>,
    /// Scripted commands, by time.
    pub script: Vec<Scheduled>,
    /// Wall-clock epoch of the run's start, for log times.
    pub start_epoch_ns: u64,
    /// SCHED_FIFO, mlockall, CPU pinning for the control thread.
    pub rt: crate::rt::RtSettings,
    /// Live operator commands (the console).
    pub commands: Option<rtrb::Consumer<Command>>,
    /// The E-stop ring, fed by the console's key reader without the UI loop: drained
    /// before `commands` each period, and its Hold applied after them, so that it wins
    /// its period (see `control_loop`).
    pub estop: Option<rtrb::Consumer<Command>>,
    /// Rings to viewers (the console): they get every record, or lose some if they lag.
    pub viewers: Vec<rtrb::Producer<Record>>,
    /// Viewer rings that take the logged CAN frames as well (the live view serves
    /// `/can/tx` and `/can/rx`); counted in `viewer_dropped` like the others.
    pub frame_viewers: Vec<rtrb::Producer<Record>>,
    /// Stop on SIGINT/SIGTERM (see `signals::install`).
    pub watch_signals: bool,
    /// A polishing task, run from the first period.
    pub task: Option<task_runner::TaskRunner>,
    /// End the run once the task is over and the tool is back up (headless).
    pub stop_when_task_over: bool,
    /// The profile's warnings (settings that load but will not run well), logged at the start.
    pub warnings: Vec<&'static str>,
    /// Jog and touch-off from the console (the force loop idle).
    pub setup: Option<setup_moves::SetupMoves>,
}

impl RunSpec {
    /// A run with no live commands, viewers, signals or real-time settings.
    pub fn new(core: ControlCore, backend: Box<dyn Backend>, pace: Pace, periods: Option<u64>) -> Self {
        RunSpec {
            core,
            backend,
            pace,
            periods,
            script: Vec::new(),
            start_epoch_ns: 0,
            rt: crate::rt::RtSettings::default(),
            commands: None,
            estop: None,
            viewers: Vec::new(),
            frame_viewers: Vec::new(),
            watch_signals: false,
            task: None,
            stop_when_task_over: false,
            warnings: Vec::new(),
            setup: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error("cannot start the control thread: {0}")]
    Spawn(std::io::Error),
    #[error("the control thread panicked: {0}")]
    ControlPanicked(String),
    #[error("the log thread panicked: {0}")]
    SinkPanicked(String),
    /// The log stopped taking records: the rest of the run is not in it.
    #[error("the log lost the rest of the run")]
    Sink(#[source] sink::SinkError),
}

/// How a run ended. The sink comes back even when something failed, so that the
/// caller can still finish the log.
pub struct RunOutcome<S> {
    pub sink: S,
    /// `None` if the control thread panicked.
    pub stats: Option<LoopStats>,
    /// The control thread's panic message.
    pub control_panic: Option<String>,
    /// The first error (or panic) of the sink; later records were dropped.
    pub sink_error: Option<sink::SinkError>,
}

impl<S> RunOutcome<S> {
    /// The first failure as an error (taken out: an I/O error is not `Clone`), after the
    /// caller has saved what it could. Print it with its sources (`{:#}` of anyhow).
    pub fn take_failure(&mut self) -> Option<EngineError> {
        if let Some(p) = &self.control_panic {
            return Some(EngineError::ControlPanicked(p.clone()));
        }
        self.sink_error.take().map(EngineError::Sink)
    }
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    crate::panic_message::of(&*p)
        .unwrap_or("unknown panic")
        .to_string()
}

/// Hand everything queued to the sink; returns whether there was anything.
fn drain<S: Sink>(
    consumer: &mut rtrb::Consumer<Record>,
    sink: &mut S,
    error: &mut Option<sink::SinkError>,
) -> bool {
    let mut got = false;
    while let Ok(r) = consumer.pop() {
        got = true;
        // After a sink failure (an error or a panic) keep draining, so that the loop
        // never waits on a dead log.
        if error.is_none() {
            match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sink.record(&r))) {
                Ok(Ok(())) => {}
                Ok(Err(e)) => *error = Some(e),
                Err(p) => *error = Some(sink::SinkError::Panicked(panic_text(p))),
            }
        }
    }
    got
}

/// Run to completion: the control loop on its own thread, the sink on this one.
pub fn run<S: Sink>(spec: RunSpec, mut sink: S) -> Result<RunOutcome<S>, EngineError> {
    // The log stays off the control thread's CPU (the control thread pins itself there).
    if let (Pace::Realtime, Some(cpu)) = (spec.pace, spec.rt.cpu) {
        let _ = crate::io::runtime::keep_off_cpu(cpu);
    }
    let (producer, mut consumer) = rtrb::RingBuffer::<Record>::new(RING_CAPACITY);
    let handle = thread::Builder::new()
        .name("saac-control".into())
        .spawn(move || control_loop::run(spec, producer))
        .map_err(EngineError::Spawn)?;

    let mut sink_error = None;
    while !handle.is_finished() {
        if !drain(&mut consumer, &mut sink, &mut sink_error) {
            thread::sleep(std::time::Duration::from_millis(1));
        }
        if let Err(e) = sink.idle() {
            sink_error.get_or_insert(e);
        }
    }
    let joined = handle.join();
    // Whatever the loop pushed before it ended (or panicked) still goes to the log.
    drain(&mut consumer, &mut sink, &mut sink_error);
    let (stats, control_panic) = match joined {
        Ok(s) => (Some(s), None),
        Err(p) => (None, Some(panic_text(p))),
    };
    Ok(RunOutcome {
        sink,
        stats,
        control_panic,
        sink_error,
    })
}

/// A run in the background, for the console: the log thread (which starts the control
/// thread) runs apart from the caller, who talks to the loop through the rings.
pub struct Background<S> {
    handle: thread::JoinHandle<Result<RunOutcome<S>, EngineError>>,
}

impl<S: Sink + Send + 'static> Background<S> {
    pub fn spawn(spec: RunSpec, sink: S) -> Result<Self, EngineError> {
        let handle = thread::Builder::new()
            .name("saac-log".into())
            .spawn(move || run(spec, sink))
            .map_err(EngineError::Spawn)?;
        Ok(Background { handle })
    }

    /// The run has ended (after a Stop, a signal or its period count).
    pub fn is_finished(&self) -> bool {
        self.handle.is_finished()
    }

    /// Wait for the end of the run.
    pub fn join(self) -> Result<RunOutcome<S>, EngineError> {
        self.handle
            .join()
            .map_err(|p| EngineError::SinkPanicked(panic_text(p)))?
    }
}

//! Where the periods go off the control thread: the metrics, the log, a viewer.

use super::{Command, Record};
use crate::control::CoreCommand;
use crate::cycle::Cycle;
use crate::event::{self, Event, EventKind};
use crate::metrics::segments::Segmenter;
use crate::metrics::MetricsAccumulator;

/// A consumer of the control thread's records. Runs off the control thread.
pub trait Sink {
    fn record(&mut self, r: &Record) -> Result<(), String>;
    /// Called when the ring is empty (time-based work such as flushing).
    fn idle(&mut self) -> Result<(), String> {
        Ok(())
    }
}

/// Metrics plus the events derived from consecutive cycles, with an optional
/// downstream that receives the cycles and all events (the log writer).
pub struct RunSink<D> {
    pub metrics: MetricsAccumulator,
    /// The run's segments, for the report (`None`: the report lists none).
    pub segments: Option<Segmenter>,
    pub downstream: D,
    prev: Option<Cycle>,
    pub events: u64,
    /// Messages of the run's warning events (refused real-time settings and the like).
    pub warnings: Vec<String>,
}

/// Something that stores cycles and events (the MCAP writer, or nothing).
pub trait Store {
    fn cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), String>;
    fn event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), String>;
    /// A CAN frame (only when the profile logs them).
    fn frame(&mut self, _f: &crate::backend::LoggedFrame, _log_time_ns: u64) -> Result<(), String> {
        Ok(())
    }
    fn idle(&mut self) -> Result<(), String> {
        Ok(())
    }
}

/// A store that keeps nothing (`--no-log`).
pub struct NoStore;

impl Store for NoStore {
    fn cycle(&mut self, _: &Cycle, _: u64) -> Result<(), String> {
        Ok(())
    }
    fn event(&mut self, _: &Event, _: u64) -> Result<(), String> {
        Ok(())
    }
}

impl<D: Store> RunSink<D> {
    pub fn new(metrics: MetricsAccumulator, downstream: D) -> Self {
        RunSink {
            metrics,
            segments: None,
            downstream,
            prev: None,
            events: 0,
            warnings: Vec::new(),
        }
    }

    /// Cut the run into segments as it goes (on this, the log thread).
    pub fn with_segments(mut self, s: Segmenter) -> Self {
        self.segments = Some(s);
        self
    }
}

impl<D: Store> Sink for RunSink<D> {
    fn record(&mut self, r: &Record) -> Result<(), String> {
        match r {
            Record::Cycle { cycle, log_time_ns } => {
                self.metrics.push(cycle);
                if let Some(s) = self.segments.as_mut() {
                    s.push(cycle);
                }
                let mut result = Ok(());
                if let Some(prev) = self.prev {
                    let down = &mut self.downstream;
                    let count = &mut self.events;
                    event::changes(&prev, cycle, &mut |e| {
                        *count += 1;
                        if result.is_ok() {
                            result = down.event(&e, *log_time_ns);
                        }
                    });
                }
                self.prev = Some(*cycle);
                result?;
                self.downstream.cycle(cycle, *log_time_ns)
            }
            Record::Event { event, log_time_ns } => {
                self.events += 1;
                if let EventKind::Warning(w) = event.kind {
                    self.warnings.push(w.to_string());
                }
                self.downstream.event(event, *log_time_ns)
            }
            Record::Command {
                confirmation: c,
                log_time_ns,
            } => {
                self.events += 1;
                // A scripted command the loop refused: the run is not the one asked for.
                self.warnings.extend(c.refusal());
                // The loop sends it before the period that applies it: the cut is there.
                if let (Command::Core(CoreCommand::SetForce(f)), None) = (c.command, c.refused) {
                    if let Some(s) = self.segments.as_mut() {
                        s.set_point(f);
                    }
                }
                self.downstream.event(&c.event(), *log_time_ns)
            }
            Record::Frame { frame, log_time_ns } => self.downstream.frame(frame, *log_time_ns),
        }
    }

    fn idle(&mut self) -> Result<(), String> {
        self.downstream.idle()
    }
}

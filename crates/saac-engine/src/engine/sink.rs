//! Where the periods go off the control thread: the metrics, the log, a viewer.

use super::{Command, Record};
use saac_core::control::CoreCommand;
use saac_core::cycle::Cycle;
use saac_core::event::{self, Event, EventKind};
use saac_core::metrics::segments::Segmenter;
use saac_core::metrics::MetricsAccumulator;

/// Why a store could not keep a record.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The log file refused it; the log's error names the file and the reason.
    #[error(transparent)]
    Log(#[from] saac_log::LogError),
}

/// Why a sink stopped taking records (the run goes on; later records are dropped).
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The sink panicked, with its message.
    #[error("the log writer panicked: {0}")]
    Panicked(String),
}

/// A consumer of the control thread's records. Runs off the control thread.
pub trait Sink {
    fn record(&mut self, r: &Record) -> Result<(), SinkError>;
    /// Called when the ring is empty (time-based work such as flushing).
    fn idle(&mut self) -> Result<(), SinkError> {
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
    /// Messages of the run's warning events (refused real-time settings and the like), and
    /// of the CiA 402 drives the master stopped trusting.
    pub warnings: Vec<String>,
}

/// Something that stores cycles and events (the MCAP writer, or nothing).
pub trait Store {
    fn cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), StoreError>;
    fn event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), StoreError>;
    /// A CAN frame (only when the profile logs them).
    fn frame(&mut self, _f: &crate::backend::LoggedFrame, _log_time_ns: u64) -> Result<(), StoreError> {
        Ok(())
    }
    fn idle(&mut self) -> Result<(), StoreError> {
        Ok(())
    }
}

/// A store that keeps nothing (`--no-log`).
pub struct NoStore;

impl Store for NoStore {
    fn cycle(&mut self, _: &Cycle, _: u64) -> Result<(), StoreError> {
        Ok(())
    }
    fn event(&mut self, _: &Event, _: u64) -> Result<(), StoreError> {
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

impl<D: Store> RunSink<D> {
    /// The metrics and segments take every record; the store gets it with the events
    /// derived from consecutive cycles.
    fn store(&mut self, r: &Record) -> Result<(), StoreError> {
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
                match event.kind {
                    EventKind::Warning(w) => self.warnings.push(w.to_string()),
                    // A drive the master stopped trusting: its one line, in the report too.
                    EventKind::DriveFault(_) => self.warnings.push(event.message()),
                    _ => {}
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
}

impl<D: Store> Sink for RunSink<D> {
    fn record(&mut self, r: &Record) -> Result<(), SinkError> {
        Ok(self.store(r)?)
    }

    fn idle(&mut self) -> Result<(), SinkError> {
        Ok(self.downstream.idle()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::EngineError;
    use saac_log::LogError;

    /// A log that refuses everything.
    struct Refusing;

    fn refused() -> StoreError {
        LogError::Invalid {
            path: "run.mcap".into(),
            reason: "no room".into(),
        }
        .into()
    }

    impl Store for Refusing {
        fn cycle(&mut self, _: &Cycle, _: u64) -> Result<(), StoreError> {
            Err(refused())
        }
        fn event(&mut self, _: &Event, _: u64) -> Result<(), StoreError> {
            Err(refused())
        }
    }

    #[test]
    fn a_store_error_stays_typed_and_prints_each_reason_once() {
        let mut sink = RunSink::new(MetricsAccumulator::new([0.0, 1.0], 0.1, 0.005), Refusing);
        let e = sink
            .record(&Record::Event {
                event: Event {
                    t_s: 0.0,
                    kind: EventKind::RunStarted,
                },
                log_time_ns: 0,
            })
            .unwrap_err();
        assert!(matches!(
            e,
            SinkError::Store(StoreError::Log(LogError::Invalid { .. }))
        ));
        let chain = format!("{:#}", anyhow::Error::new(EngineError::Sink(e)));
        assert_eq!(
            chain,
            "the log lost the rest of the run: run.mcap: invalid saac log: no room"
        );
        let panicked = EngineError::Sink(SinkError::Panicked("boom".into()));
        assert_eq!(
            format!("{:#}", anyhow::Error::new(panicked)),
            "the log lost the rest of the run: the log writer panicked: boom"
        );
    }
}

//! Slice B: the engine on the profile's simulator at realtime pace, logging to an MCAP
//! file as a run does, at the profile's real-time settings. A tap on the sink keeps each
//! period's error (the Cycle's `period_error_us`) for the statistics over all slices.

use std::path::Path;

use anyhow::Context;

use crate::backend::Backend;
use crate::cycle::Mode;
use crate::engine::build::RunPlan;
use crate::engine::sink::{RunSink, Sink, SinkError};
use crate::engine::{self, Pace, Record};
use crate::log::LogWriter;
use crate::profile::Profile;
use crate::run_setup::{self, LogChoice};

pub struct EngineSlice {
    pub errors_us: Vec<f64>,
    /// Each period's work (`Cycle::compute_us`) and its write stage (`write_us`: on a
    /// joint cell the IK, the checks and the hand-off to the link), µs.
    pub compute_us: Vec<f64>,
    pub write_us: Vec<f64>,
    /// The run's warnings (refused real-time settings among them).
    pub warnings: Vec<String>,
    /// Records the log ring dropped.
    pub dropped: u64,
}

/// The run's own sink, plus the period errors on the side.
struct Tap {
    inner: RunSink<Option<LogWriter>>,
    errors_us: Vec<f64>,
    compute_us: Vec<f64>,
    write_us: Vec<f64>,
}

impl Sink for Tap {
    fn record(&mut self, r: &Record) -> Result<(), SinkError> {
        if let Record::Cycle { cycle, .. } = r {
            self.errors_us.push(cycle.period_error_us);
            self.compute_us.push(cycle.compute_us);
            self.write_us.push(cycle.write_us);
        }
        self.inner.record(r)
    }
    fn idle(&mut self) -> Result<(), SinkError> {
        self.inner.idle()
    }
}

/// Where a slice runs: the profile's simulator, or an emulated cabinet in process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum On {
    Simulator,
    Cabinet,
}

pub fn slice(
    profile: &Profile,
    profile_path: &Path,
    text: &str,
    periods: u64,
    log_path: &Path,
    on: On,
) -> anyhow::Result<EngineSlice> {
    // Kept until the slice ends: dropping it stops the cabinet.
    let cabinet = match on {
        On::Cabinet => Some(super::cabinet::start(profile).map_err(anyhow::Error::msg)?),
        On::Simulator => None,
    };
    let profile = cabinet.as_ref().map_or(profile, |c| &c.profile);
    let start_epoch_ns = crate::timefmt::now_epoch_ns();
    // The simulator, whatever the profile's cell, unless asked: this measures the PC.
    let backend: Box<dyn Backend> = match on {
        On::Cabinet => crate::cell::open::open(profile, Pace::Realtime).map_err(anyhow::Error::msg)?,
        On::Simulator => Box::new(run_setup::simulator(profile)),
    };
    let backend_name = backend.name();
    let settings = run_setup::settings(profile);
    let mut spec = settings.spec(RunPlan {
        backend,
        pace: Pace::Realtime,
        periods: Some(periods),
        mode: Mode::Run,
        start_epoch_ns,
    });
    spec.watch_signals = true;
    let meta = run_setup::run_meta(
        profile,
        profile_path,
        text,
        backend_name,
        Pace::Realtime,
        start_epoch_ns,
        None,
    );
    let (path, writer) = run_setup::open_log(&LogChoice::File(log_path.to_path_buf()), profile, &meta)?;
    let tap = Tap {
        inner: RunSink::new(settings.metrics(), writer),
        errors_us: Vec::with_capacity(periods as usize),
        compute_us: Vec::with_capacity(periods as usize),
        write_us: Vec::with_capacity(periods as usize),
    };
    let mut out = engine::run(spec, tap).context("the engine's slice")?;
    let failure = out.take_failure();
    let dropped = out.stats.map_or(0, |s| s.dropped);
    let Tap {
        inner,
        errors_us,
        compute_us,
        write_us,
    } = out.sink;
    let report = run_setup::finish(
        &profile.name,
        crate::report::NoiseFloor::of(profile),
        inner,
        path.as_deref(),
    )?;
    if let Some(f) = failure {
        return Err(anyhow::Error::new(f).context("the engine's slice"));
    }
    drop(cabinet);
    Ok(EngineSlice {
        errors_us,
        compute_us,
        write_us,
        warnings: report.warnings,
        dropped,
    })
}

//! `saac run --headless`: a whole run without a terminal UI, then its report.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::backend::Backend;
use crate::control::ControlCore;
use crate::cycle::{ControllerKind, Mode};
use crate::engine::sink::RunSink;
use crate::engine::{self, Pace, RunSpec, Scheduled};
use crate::log::{LogWriter, RunMeta};
use crate::metrics::MetricsAccumulator;
use crate::profile::can::BackendKind;
use crate::profile::{self, Profile};
use crate::report::Report;
use crate::sim::Simulator;
use crate::timefmt;

/// Where the log goes.
#[derive(Debug, Clone, PartialEq)]
pub enum LogChoice {
    /// `logs/<UTC time>-<profile>-<controller>.mcap`.
    Default,
    File(PathBuf),
    Off,
}

#[derive(Debug, Clone)]
pub struct Options {
    pub profile_path: PathBuf,
    pub controller: Option<ControllerKind>,
    pub duration_s: Option<f64>,
    pub pace: Pace,
    pub log: LogChoice,
    pub script: Vec<Scheduled>,
    pub window_s: Option<[f64; 2]>,
}

/// The default log folder and file name of a run.
pub fn default_log_path(start_epoch_ns: u64, profile: &str, controller: ControllerKind) -> PathBuf {
    Path::new("logs").join(format!(
        "{}-{profile}-{controller}.mcap",
        timefmt::compact_utc(start_epoch_ns)
    ))
}

/// Load a profile and apply the command line's overrides to it.
pub fn resolve_profile(opts: &Options) -> Result<(Profile, String), profile::ProfileError> {
    let (mut p, text) = profile::load(&opts.profile_path)?;
    if let Some(c) = opts.controller {
        p.control.controller = c;
    }
    if let Some(w) = opts.window_s {
        p.metrics.window = w;
    }
    if let Some(d) = opts.duration_s {
        p.metrics.duration_s = d;
    }
    Ok((p, text))
}

/// The metadata a log of this run carries.
pub fn run_meta(
    p: &Profile,
    profile_path: &Path,
    text: &str,
    backend: &str,
    pace: Pace,
    start_epoch_ns: u64,
) -> RunMeta {
    RunMeta {
        program_version: env!("CARGO_PKG_VERSION").to_string(),
        profile_name: p.name.clone(),
        profile_file_name: profile_path
            .file_name()
            .map_or_else(|| "profile.toml".into(), |n| n.to_string_lossy().into_owned()),
        profile_text: text.to_string(),
        profile_resolved_toml: toml::to_string(p).unwrap_or_default(),
        backend: backend.to_string(),
        controller: p.control.controller.to_string(),
        pace: pace.name().to_string(),
        period_s: p.control.period_s,
        start_epoch_ns,
    }
}

/// Run the profile's backend (simulator or CAN cell) headless and report.
pub fn run(opts: &Options, profile: Profile, text: &str) -> anyhow::Result<RunResult> {
    let start_epoch_ns = timefmt::now_epoch_ns();
    let periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let core = ControlCore::new(&profile, Mode::Run);
    let backend: Box<dyn Backend> = match profile.backend.kind {
        BackendKind::Sim => Box::new(Simulator::new(&profile)),
        BackendKind::Can => {
            Box::new(crate::can::open::backend(&profile, opts.pace).map_err(anyhow::Error::msg)?)
        }
    };
    let backend_name = backend.name();
    let log_frames =
        profile.backend.kind == BackendKind::Can && profile.can.as_ref().is_some_and(|c| c.log_frames);
    let mut script = opts.script.clone();
    script.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut spec = RunSpec::new(core, backend, opts.pace, Some(periods));
    spec.script = script;
    spec.start_epoch_ns = start_epoch_ns;
    spec.watch_signals = true;
    spec.rt = profile.realtime;
    let metrics = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );

    let log_path = match &opts.log {
        LogChoice::Off => None,
        LogChoice::File(p) => Some(p.clone()),
        LogChoice::Default => Some(default_log_path(
            start_epoch_ns,
            &profile.name,
            profile.control.controller,
        )),
    };
    let writer = match &log_path {
        None => None,
        Some(path) => {
            let meta = run_meta(
                &profile,
                &opts.profile_path,
                text,
                backend_name,
                opts.pace,
                start_epoch_ns,
            );
            let mut w = LogWriter::create(path, &meta)
                .with_context(|| format!("cannot create the log {}", path.display()))?;
            if log_frames {
                w.add_can_channels()
                    .with_context(|| format!("cannot add the CAN channels to {}", path.display()))?;
            }
            Some(w)
        }
    };
    let out = engine::run(spec, RunSink::new(metrics, writer))?;
    // Finish the log before reporting any failure: a failed run keeps its record.
    let failure = out.failure();
    let RunSink {
        metrics,
        downstream,
        warnings,
        ..
    } = out.sink;
    if let (Some(w), Some(path)) = (downstream, &log_path) {
        w.finish()
            .with_context(|| format!("cannot finish the log {}", path.display()))?;
    }
    if let Some(f) = failure {
        let saved = log_path
            .as_ref()
            .map_or_else(String::new, |p| format!(" (log saved: {})", p.display()));
        anyhow::bail!("{f}{saved}");
    }
    let signal = out.stats.and_then(|s| s.signal);
    let report = Report {
        profile: profile.name.clone(),
        metrics: metrics.finish(),
        warnings,
        log: log_path.map(|p| p.display().to_string()),
    };
    Ok(RunResult { report, signal })
}

/// A finished run: its report, and the signal that stopped it early, if one did.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub report: Report,
    pub signal: Option<i32>,
}

//! `saac run --headless`: a whole run without a terminal UI, then its report.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::backend::Backend;
use crate::control::ControlCore;
use crate::cycle::{ControllerKind, Mode};
use crate::engine::sink::RunSink;
use crate::engine::task_runner::TaskRunner;
use crate::engine::{self, Pace, RunSpec, Scheduled};
use crate::log::{LogWriter, RunMeta};
use crate::metrics::segments::Segmenter;
use crate::metrics::MetricsAccumulator;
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
    /// A task file (else the profile's `task`, if any).
    pub task_path: Option<PathBuf>,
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
        // A run shorter than the profile's window is measured over its second half (the
        // segments' steady part), so that its log stays a valid profile to report from.
        if opts.window_s.is_none() && p.metrics.window[1] > d {
            p.metrics.window = [d / 2.0, d];
        }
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
    task: Option<&crate::task::Task>,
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
        task_toml: task.and_then(|t| toml::to_string(t).ok()),
    }
}

/// The log file of a run and its writer, as chosen (none with `--no-log`).
pub fn open_log(
    choice: &LogChoice,
    profile: &Profile,
    meta: &RunMeta,
) -> anyhow::Result<(Option<PathBuf>, Option<LogWriter>)> {
    let path = match choice {
        LogChoice::Off => return Ok((None, None)),
        LogChoice::File(p) => p.clone(),
        LogChoice::Default => {
            default_log_path(meta.start_epoch_ns, &profile.name, profile.control.controller)
        }
    };
    let writer = LogWriter::create(&path, meta)
        .with_context(|| format!("cannot create the log {}", path.display()))?;
    Ok((Some(path), Some(writer)))
}

/// The profile's simulator run to its duration at fast pace, without a log: its metrics.
pub fn simulate(profile: &Profile) -> Result<crate::metrics::Metrics, engine::EngineError> {
    let periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let core = ControlCore::new(profile, Mode::Run);
    let spec = RunSpec::new(core, Box::new(Simulator::new(profile)), Pace::Fast, Some(periods));
    let acc = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );
    let mut out = engine::run(spec, RunSink::new(acc, crate::engine::sink::NoStore))?;
    match out.take_failure() {
        Some(e) => Err(e),
        None => Ok(out.sink.metrics.finish()),
    }
}

/// The task a run polishes: `--task`, else the profile's own (relative to its folder).
pub fn resolve_task(opts: &Options, profile: &Profile) -> anyhow::Result<Option<crate::task::Task>> {
    let path = match (&opts.task_path, &profile.task) {
        (Some(p), _) => p.clone(),
        (None, Some(rel)) => opts.profile_path.parent().unwrap_or(Path::new(".")).join(rel),
        (None, None) => return Ok(None),
    };
    crate::task::load(&path).map(Some).map_err(anyhow::Error::msg)
}

/// The run's task, loaded and checked against the profile (its forces, its backend, its
/// start height), without building anything for the run: for the command line to refuse
/// a bad task as it refuses a bad profile.
pub fn check_task(opts: &Options, profile: &Profile) -> anyhow::Result<Option<crate::task::Task>> {
    let task = resolve_task(opts, profile)?;
    if let Some(t) = &task {
        // A task's run lasts as long as the task, and its figures are taken on its path.
        if opts.duration_s.is_some() || opts.window_s.is_some() {
            anyhow::bail!(
                "task {}: --duration and --window do not apply to a task's run (it lasts as \
                 long as the task, and its figures are taken on the path)",
                t.name
            );
        }
        fit_task(&mut profile.clone(), t)?;
    }
    Ok(task)
}

/// Set the profile up for a task (the tool starts at the task's height, which the
/// profile's limits must allow) and build its runner; it allocates, so before the run.
pub fn prepare_task(profile: &mut Profile, t: &crate::task::Task) -> anyhow::Result<TaskRunner> {
    fit_task(profile, t)?;
    TaskRunner::new(t).map_err(|i| anyhow::anyhow!("task {}: {} = {}: {}", t.name, i.key, i.value, i.reason))
}

/// Whether the profile can run the task, with the profile set to start at its height.
fn fit_task(profile: &mut Profile, t: &crate::task::Task) -> anyhow::Result<()> {
    // A path on an arm that cannot move sideways would be reported as polished where the
    // tool never went.
    crate::cell::open::require(
        profile,
        crate::backend::Capability::Lateral,
        &format!("task {}", t.name),
    )
    .map_err(anyhow::Error::msg)?;
    // Every force of the schedule must be one the core takes and the phase detector sees.
    let (contact_n, max_n) = (profile.phase.contact_n, profile.limits.force_max_n);
    for (i, [_, f_n]) in t.force.points.iter().enumerate() {
        let why = if *f_n <= contact_n {
            format!("must exceed the profile's phase.contact_n = {contact_n} N")
        } else if let Some(m) = max_n.filter(|m| f_n >= m) {
            format!("must be below the profile's limits.force_max_n = {m} N")
        } else {
            continue;
        };
        anyhow::bail!("task {}: force.points[{i}] = {f_n} N: {why}", t.name);
    }
    profile.start.x_m = t.approach.start_height_m;
    profile.validate().map_err(|i| {
        anyhow::anyhow!(
            "task {}: start height: {} = {}: {}",
            t.name,
            i.key,
            i.value,
            i.reason
        )
    })
}

/// Run the profile's simulator headless and report.
pub fn run(opts: &Options, mut profile: Profile, text: &str) -> anyhow::Result<RunResult> {
    let start_epoch_ns = timefmt::now_epoch_ns();
    let task = resolve_task(opts, &profile)?;
    let mut periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let runner = match &task {
        Some(t) => {
            let r = prepare_task(&mut profile, t)?;
            // Time enough for the whole task at its feed, twice over, plus the approach.
            periods = ((2.0 * r.time_left_s() + t.approach.settle_s + 20.0) / profile.control.period_s)
                .round() as u64;
            Some(r)
        }
        None => None,
    };
    let core = ControlCore::new(&profile, Mode::Run);
    let backend: Box<dyn Backend> =
        crate::cell::open::open(&profile, opts.pace).map_err(anyhow::Error::msg)?;
    let backend_name = backend.name();
    let log_frames = log_frames(&profile);
    let mut script = opts.script.clone();
    script.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut spec = RunSpec::new(core, backend, opts.pace, Some(periods));
    spec.script = script;
    spec.start_epoch_ns = start_epoch_ns;
    spec.watch_signals = true;
    spec.rt = profile.realtime;
    spec.stop_when_task_over = runner.is_some();
    spec.task = runner;
    let metrics = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );

    let meta = run_meta(
        &profile,
        &opts.profile_path,
        text,
        backend_name,
        opts.pace,
        start_epoch_ns,
        task.as_ref(),
    );
    let (log_path, mut writer) = open_log(&opts.log, &profile, &meta)?;
    if let (true, Some(w), Some(path)) = (log_frames, writer.as_mut(), &log_path) {
        w.add_can_channels()
            .with_context(|| format!("cannot add the CAN channels to {}", path.display()))?;
    }
    let mut out = engine::run(
        spec,
        RunSink::new(metrics, writer).with_segments(segmenter(&profile)),
    )?;
    // Finish the log before reporting any failure: a failed run keeps its record.
    let failure = out.take_failure();
    let signal = out.stats.and_then(|s| s.signal);
    let report = finish(
        &profile.name,
        crate::report::NoiseFloor::of(&profile),
        out.sink,
        log_path.as_deref(),
    )?;
    if let Some(f) = failure {
        let saved = log_path
            .as_ref()
            .map_or_else(String::new, |p| format!(" (log saved: {})", p.display()));
        // With its sources: a typed error says what failed, its source why.
        anyhow::bail!("{:#}{saved}", anyhow::Error::new(f));
    }
    Ok(RunResult { report, signal })
}

/// The report's segmenter for a run of the profile.
pub fn segmenter(p: &Profile) -> Segmenter {
    Segmenter::new(p.phase.band_frac, p.control.period_s, p.set_point.f_d_n)
}

/// Whether the run logs the CAN frames (`can.log_frames` on a CAN cell).
pub fn log_frames(p: &Profile) -> bool {
    p.cell.arm == crate::profile::arm::ArmKind::Can && p.can.as_ref().is_some_and(|c| c.log_frames)
}

/// The report of a run, written into its log as the "report" record before the log is
/// finished (summary and index), so that a log browser lists it without reading periods.
pub fn finish(
    profile_name: &str,
    sensor_noise: Option<crate::report::NoiseFloor>,
    sink: RunSink<Option<LogWriter>>,
    log_path: Option<&Path>,
) -> anyhow::Result<Report> {
    let RunSink {
        metrics,
        segments,
        downstream,
        warnings,
        ..
    } = sink;
    let report = Report {
        profile: profile_name.to_string(),
        metrics: metrics.finish(),
        warnings,
        log: log_path.map(|p| p.display().to_string()),
        segments: segments.map_or_else(Vec::new, |s| s.finish()),
        sensor_noise,
    };
    if let (Some(mut w), Some(path)) = (downstream, log_path) {
        let context = || format!("cannot finish the log {}", path.display());
        w.write_report(&report.to_json()).with_context(context)?;
        w.finish().with_context(context)?;
    }
    Ok(report)
}

/// A finished run: its report, and the signal that stopped it early, if one did.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub report: Report,
    pub signal: Option<i32>,
}

//! `saac run --headless`: a whole run without a terminal UI, then its report.

use crate::backend::Backend;
use crate::cycle::Mode;
use crate::engine::build::RunPlan;
use crate::engine::sink::{NoStore, RunSink};
use crate::engine::task_runner::TaskRunner;
use crate::engine::{self, Pace};
use crate::profile::Profile;
use crate::report::Report;
use crate::run_setup::{self, Options};
use crate::timefmt;

/// The profile's simulator run to its duration at fast pace, without a log: its metrics.
pub fn simulate(profile: &Profile) -> Result<crate::metrics::Metrics, engine::EngineError> {
    let periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let (spec, sink) = run_setup::settings(profile).build(fast_on_the_simulator(profile, periods), NoStore);
    let mut out = engine::run(spec, sink)?;
    match out.take_failure() {
        Some(e) => Err(e),
        None => Ok(out.sink.metrics.finish()),
    }
}

/// `periods` of the profile's simulator at fast pace, from the start.
fn fast_on_the_simulator(profile: &Profile, periods: u64) -> RunPlan {
    RunPlan {
        backend: Box::new(run_setup::simulator(profile)),
        pace: Pace::Fast,
        periods: Some(periods),
        mode: Mode::Run,
        start_epoch_ns: 0,
    }
}

/// `task` on the profile's simulator at fast pace, without a log, to its end: its metrics
/// (with the passes). The profile's cell is taken as the simulator whatever it names (a
/// sweep of a real cell's profile runs its twin).
pub fn simulate_task(profile: &Profile, task: &crate::task::Task) -> anyhow::Result<crate::metrics::Metrics> {
    let mut profile = profile.clone();
    profile.cell = crate::profile::arm::CellParams::default();
    let runner = run_setup::prepare_task(&mut profile, task)?;
    let periods = task_periods(&runner, task, profile.control.period_s);
    let (mut spec, sink) =
        run_setup::settings(&profile).build(fast_on_the_simulator(&profile, periods), NoStore);
    spec.stop_when_task_over = true;
    spec.task = Some(runner);
    let mut out = engine::run(spec, sink)?;
    match out.take_failure() {
        Some(e) => Err(e.into()),
        None => Ok(out.sink.metrics.finish()),
    }
}

/// Periods enough for the whole task at its feed, twice over, plus the approach.
fn task_periods(runner: &TaskRunner, task: &crate::task::Task, period_s: f64) -> u64 {
    ((2.0 * runner.time_left_s() + task.approach.settle_s + 20.0) / period_s).round() as u64
}

/// Run the profile's simulator headless and report.
pub fn run(opts: &Options, profile: Profile, text: &str) -> anyhow::Result<RunResult> {
    run_live(opts, profile, text, None)
}

/// [`run`], served live on `live` (`--live`: the listener is bound before).
pub fn run_live(
    opts: &Options,
    mut profile: Profile,
    text: &str,
    live: Option<std::net::TcpListener>,
) -> anyhow::Result<RunResult> {
    let start_epoch_ns = timefmt::now_epoch_ns();
    let task = run_setup::resolve_task(opts, &profile)?;
    let mut periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let runner = match &task {
        Some(t) => {
            let r = run_setup::prepare_task(&mut profile, t)?;
            periods = task_periods(&r, t, profile.control.period_s);
            Some(r)
        }
        None => None,
    };
    let backend: Box<dyn Backend> =
        crate::cell::open::open(&profile, opts.pace).map_err(anyhow::Error::msg)?;
    let backend_name = backend.name();
    let log_frames = run_setup::log_frames(&profile);
    let settings = run_setup::settings(&profile);
    let mut spec = settings.spec(RunPlan {
        backend,
        pace: opts.pace,
        periods: Some(periods),
        mode: Mode::Run,
        start_epoch_ns,
    });
    spec.script = opts.script.clone();
    spec.script.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    spec.watch_signals = true;
    spec.stop_when_task_over = runner.is_some();
    spec.task = runner;

    let meta = run_setup::run_meta(
        &profile,
        &opts.profile_path,
        text,
        backend_name,
        opts.pace,
        start_epoch_ns,
        task.as_ref(),
    );
    let (log_path, mut writer) = run_setup::open_log(&opts.log, &profile, &meta)?;
    if let (true, Some(w)) = (log_frames, writer.as_mut()) {
        run_setup::add_can_channels(w)?;
    }
    let live = match live {
        Some(l) => {
            let (server, ring) = run_setup::start_live(l, &meta, &profile, crate::live::stderr_notes())?;
            // One line a test (or a script) can read the port from.
            eprintln!("{}", server.url_line());
            spec.frame_viewers.push(ring);
            Some(server)
        }
        None => None,
    };
    let out = engine::run(
        spec,
        RunSink::new(settings.metrics(), writer).with_segments(settings.segmenter()),
    );
    // The ring's producer went with the control thread: the clients get the last records.
    if let Some(server) = live {
        server.finish();
    }
    finish_run(out?, &profile, log_path)
}

/// The report of a run that ended, its log finished first: a failed run keeps its record.
fn finish_run(
    mut out: engine::RunOutcome<RunSink<Option<crate::log::LogWriter>>>,
    profile: &Profile,
    log_path: Option<std::path::PathBuf>,
) -> anyhow::Result<RunResult> {
    let failure = out.take_failure();
    let signal = out.stats.and_then(|s| s.signal);
    let report = run_setup::finish(
        &profile.name,
        crate::report::NoiseFloor::of(profile),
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

/// A finished run: its report, and the signal that stopped it early, if one did.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub report: Report,
    pub signal: Option<i32>,
}

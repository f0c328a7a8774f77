//! `saac run --headless`: a whole run without a terminal UI, then its report.

use crate::backend::Backend;
use crate::control::ControlCore;
use crate::cycle::Mode;
use crate::engine::sink::RunSink;
use crate::engine::{self, Pace, RunSpec};
use crate::metrics::MetricsAccumulator;
use crate::profile::Profile;
use crate::report::Report;
use crate::run_setup::{self, Options};
use crate::sim::Simulator;
use crate::timefmt;

/// The profile's simulator run to its duration at fast pace, without a log: its metrics.
pub fn simulate(profile: &Profile) -> Result<crate::metrics::Metrics, engine::EngineError> {
    let periods = (profile.metrics.duration_s / profile.control.period_s).round() as u64;
    let core = ControlCore::new(&profile.core_params(), Mode::Run);
    let spec = RunSpec::new(
        core,
        Box::new(Simulator::new(
            &profile.sim,
            profile.control.period_s,
            profile.start.x_m,
        )),
        Pace::Fast,
        Some(periods),
    );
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

/// `task` on the profile's simulator at fast pace, without a log, to its end: its metrics
/// (with the passes). The profile's cell is taken as the simulator whatever it names (a
/// sweep of a real cell's profile runs its twin).
pub fn simulate_task(profile: &Profile, task: &crate::task::Task) -> anyhow::Result<crate::metrics::Metrics> {
    let mut profile = profile.clone();
    profile.cell = crate::profile::arm::CellParams::default();
    let runner = run_setup::prepare_task(&mut profile, task)?;
    let periods = ((2.0 * runner.time_left_s() + task.approach.settle_s + 20.0) / profile.control.period_s)
        .round() as u64;
    let core = ControlCore::new(&profile.core_params(), Mode::Run);
    let sim = Simulator::new(&profile.sim, profile.control.period_s, profile.start.x_m);
    let mut spec = RunSpec::new(core, Box::new(sim), Pace::Fast, Some(periods));
    spec.stop_when_task_over = true;
    spec.task = Some(runner);
    let acc = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );
    let mut out = engine::run(spec, RunSink::new(acc, crate::engine::sink::NoStore))?;
    match out.take_failure() {
        Some(e) => Err(e.into()),
        None => Ok(out.sink.metrics.finish()),
    }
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
            // Time enough for the whole task at its feed, twice over, plus the approach.
            periods = ((2.0 * r.time_left_s() + t.approach.settle_s + 20.0) / profile.control.period_s)
                .round() as u64;
            Some(r)
        }
        None => None,
    };
    let core = ControlCore::new(&profile.core_params(), Mode::Run);
    let backend: Box<dyn Backend> =
        crate::cell::open::open(&profile, opts.pace).map_err(anyhow::Error::msg)?;
    let backend_name = backend.name();
    let log_frames = run_setup::log_frames(&profile);
    let mut script = opts.script.clone();
    script.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut spec = RunSpec::new(core, backend, opts.pace, Some(periods));
    spec.script = script;
    spec.start_epoch_ns = start_epoch_ns;
    spec.watch_signals = true;
    spec.rt = profile.realtime;
    spec.warnings = profile.warnings();
    spec.stop_when_task_over = runner.is_some();
    spec.task = runner;
    let metrics = MetricsAccumulator::new(
        profile.metrics.window,
        profile.phase.band_frac,
        profile.control.period_s,
    );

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
        RunSink::new(metrics, writer).with_segments(run_setup::segmenter(&profile)),
    );
    // The ring's producer went with the control thread: the clients get the last records.
    if let Some(server) = live {
        server.finish();
    }
    let mut out = out?;
    // Finish the log before reporting any failure: a failed run keeps its record.
    let failure = out.take_failure();
    let signal = out.stats.and_then(|s| s.signal);
    let report = run_setup::finish(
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

/// A finished run: its report, and the signal that stopped it early, if one did.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub report: Report,
    pub signal: Option<i32>,
}

//! The run set-up the headless run and the console share: the profile with the command
//! line's overrides, the task, the log and its metadata, and the report at the end.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::cycle::ControllerKind;
use crate::engine::build::RunSettings;
use crate::engine::sink::RunSink;
use crate::engine::task_runner::TaskRunner;
use crate::engine::{Pace, Scheduled};
use crate::log::{LogError, LogWriter, RunMeta};
use crate::metrics::segments::Segmenter;
use crate::profile::{self, Profile};
use crate::report::Report;
use crate::sim::Simulator;
use crate::timefmt;

/// Where the log goes.
#[derive(Debug, Clone, PartialEq)]
pub enum LogChoice {
    /// `logs/<UTC time>-<profile>-<controller>.mcap` (`…-2.mcap` and on for more runs in that second).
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

/// The default log file name of a run; the `n`th run (from 2) of one profile and
/// controller within the same second is `…-<controller>-<n>.mcap`.
pub fn default_log_name(start_epoch_ns: u64, profile: &str, controller: ControllerKind, n: u32) -> String {
    let time = timefmt::compact_utc(start_epoch_ns);
    match n {
        0 | 1 => format!("{time}-{profile}-{controller}.mcap"),
        n => format!("{time}-{profile}-{controller}-{n}.mcap"),
    }
}

/// Runs of one name a second: enough for any one operator or test suite.
const DEFAULT_LOG_NAME_TRIES: u32 = 1000;

/// The run's log in `dir` under its default name, numbered past any file of that name
/// (the name has 1 s resolution): creating it is the check, so two runs at once never
/// take the same file.
pub fn create_default_log(
    dir: &Path,
    profile: &Profile,
    meta: &RunMeta,
) -> anyhow::Result<(PathBuf, LogWriter)> {
    let name = |n| default_log_name(meta.start_epoch_ns, &profile.name, profile.control.controller, n);
    for n in 1..=DEFAULT_LOG_NAME_TRIES {
        let path = dir.join(name(n));
        match LogWriter::create(&path, meta) {
            Ok(w) => return Ok((path, w)),
            Err(LogError::Io { cause, .. }) if cause.kind() == std::io::ErrorKind::AlreadyExists => continue,
            // The error names the file: the context does not again.
            Err(e) => return Err(anyhow::Error::new(e).context("cannot create the log")),
        }
    }
    anyhow::bail!(
        "cannot create a log in {}: {} files named {} exist already",
        dir.display(),
        DEFAULT_LOG_NAME_TRIES,
        name(1)
    )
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
            let (path, writer) = create_default_log(Path::new("logs"), profile, meta)?;
            return Ok((Some(path), Some(writer)));
        }
    };
    let writer = LogWriter::create(&path, meta).context("cannot create the log")?;
    Ok((Some(path), Some(writer)))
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
    // An arm's start pose first: a task's pre-flight starts from it.
    if !profile.cell.is_sim() {
        crate::cell::preflight::check_start(profile).map_err(anyhow::Error::msg)?;
    }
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

/// Set the profile up for a task and build its runner; it allocates, so before the run.
/// On the simulator the tool starts at the task's height over the path's start; on an arm
/// it starts at the start pose, and the runner's route (checked by the pre-flight) takes it
/// there and back home.
pub fn prepare_task(profile: &mut Profile, t: &crate::task::Task) -> anyhow::Result<TaskRunner> {
    let route = fit_task(profile, t)?;
    let route = match route {
        Some(r) => Some(
            crate::engine::task_runner::route::RouteRun::new(r)
                .map_err(|e| anyhow::anyhow!("task {}: the transit: {e}", t.name))?,
        ),
        None => None,
    };
    TaskRunner::new(t, route)
        .map_err(|i| anyhow::anyhow!("task {}: {} = {}: {}", t.name, i.key, i.value, i.reason))
}

/// Whether the profile can run the task: on the simulator with the profile set to start at
/// the task's height; on an arm by the pre-flight, whose route it returns.
fn fit_task(
    profile: &mut Profile,
    t: &crate::task::Task,
) -> anyhow::Result<Option<crate::task::route::Route>> {
    // A path on an arm that cannot move sideways would be reported as polished where the
    // tool never went.
    crate::cell::open::require(
        profile,
        crate::backend::Capability::Lateral,
        &format!("task {}", t.name),
    )
    .map_err(anyhow::Error::msg)?;
    // Every force of the schedule must be one the core takes and the phase detector sees.
    profile.task_force_max_n = t.force.points.iter().map(|[_, f_n]| *f_n).reduce(f64::max);
    let (contact_n, max_n) = (profile.phase.contact_n, profile.limits.force_max_n);
    let ceiling_n = profile.force_ceiling_n();
    for (i, [_, f_n]) in t.force.points.iter().enumerate() {
        let why = if *f_n <= contact_n {
            format!("must exceed the profile's phase.contact_n = {contact_n} N")
        } else if let Some(m) = max_n.filter(|m| f_n >= m) {
            format!("must be below the profile's limits.force_max_n = {m} N")
        } else if *f_n >= ceiling_n {
            format!("must be below the force ceiling {ceiling_n} N (the arm's rating)")
        } else {
            continue;
        };
        anyhow::bail!("task {}: force.points[{i}] = {f_n} N: {why}", t.name);
    }
    if let Some(h) = t.finish.safe_height_m {
        profile.start.safe_x_m = Some(h);
    }
    let on_arm = !profile.cell.is_sim();
    if !on_arm {
        // The simulator has no start pose to keep: its tool starts at the task's height.
        profile.start.x_m = t.approach.start_height_m;
    }
    profile.validate().map_err(|i| {
        anyhow::anyhow!(
            "task {}: start height: {} = {}: {}",
            t.name,
            i.key,
            i.value,
            i.reason
        )
    })?;
    if on_arm {
        return crate::cell::preflight::check(profile, t)
            .map(Some)
            .map_err(anyhow::Error::msg);
    }
    // The simulator has no joints to check; its tool takes the same route as an arm's.
    let kind = t
        .path
        .geometry()
        .map_err(|i| anyhow::anyhow!("task {}: {} = {}: {}", t.name, i.key, i.value, i.reason))?;
    let first = crate::task::path::strokes(&kind)
        .first()
        .map_or([0.0, 0.0], |s| s.from_m);
    let x0 = profile.start.x_m;
    Ok(Some(crate::task::route::Route {
        home_m: [0.0, 0.0, x0],
        start_m: [first[0], first[1], x0],
        safe_x_m: profile.safe_x_m(),
        limits: profile.transit.tool_limits(1.0),
        period_s: profile.control.period_s,
    }))
}

/// The report's segmenter for a run of the profile.
pub fn segmenter(p: &Profile) -> Segmenter {
    settings(p).segmenter()
}

/// The run's own settings, from its profile: what the run builder takes.
pub fn settings(p: &Profile) -> RunSettings {
    RunSettings {
        core: p.core_params(),
        metrics_window_s: p.metrics.window,
        band_frac: p.phase.band_frac,
        rt: p.realtime,
        warnings: p.warnings(),
    }
}

/// The profile's spring-plate simulator, at its start.
pub fn simulator(p: &Profile) -> Simulator {
    Simulator::new(&p.sim, p.control.period_s, p.start.x_m)
}

/// Whether the run logs the CAN frames (`can.log_frames` on a CAN cell).
pub fn log_frames(p: &Profile) -> bool {
    p.cell.arm == crate::profile::arm::ArmKind::Can && p.can.as_ref().is_some_and(|c| c.log_frames)
}

/// Adds the CAN frames' channels to a run's log. The log's own error names the file, so
/// the context does not name it again.
pub fn add_can_channels(w: &mut LogWriter) -> anyhow::Result<()> {
    w.add_can_channels().map_err(can_channels_error)
}

fn can_channels_error(e: LogError) -> anyhow::Error {
    anyhow::Error::new(e).context("cannot add the CAN channels to the log")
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
        mut warnings,
        ..
    } = sink;
    let metrics = metrics.finish();
    if let Some(w) = crate::report::empty_window_of_run(&metrics) {
        warnings.push(w);
    }
    let report = Report {
        profile: profile_name.to_string(),
        metrics,
        warnings,
        log: log_path.map(|p| p.display().to_string()),
        segments: segments.map_or_else(Vec::new, |s| s.finish()),
        sensor_noise,
    };
    if let (Some(mut w), Some(_)) = (downstream, log_path) {
        w.write_report(&report.to_json())
            .context("cannot finish the log")?;
        w.finish().context("cannot finish the log")?;
    }
    Ok(report)
}

/// The run's live view on `listener` (`--live`), telling its clients what the log's
/// "saac" record says of the run; its ring goes into `RunSpec::frame_viewers`.
pub fn start_live(
    listener: std::net::TcpListener,
    meta: &RunMeta,
    profile: &Profile,
    notes: crate::live::Notes,
) -> anyhow::Result<(crate::live::LiveServer, rtrb::Producer<crate::engine::Record>)> {
    let setup = crate::live::Setup {
        name: format!("saac-console {} ({})", meta.program_version, meta.profile_name),
        metadata: meta.saac_record(),
        session_id: meta.start_epoch_ns.to_string(),
        can_frames: log_frames(profile),
        avoid_cpu: profile.realtime.cpu,
        notes,
    };
    Ok(crate::live::LiveServer::start(listener, setup)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_can_channels_error_names_the_log_once() {
        let path = PathBuf::from("/tmp/run.mcap");
        let e = LogError::Write {
            path: path.clone(),
            cause: mcap::McapError::UnexpectedEof,
        };
        let cause = mcap::McapError::UnexpectedEof.to_string();
        let text = format!("{:#}", can_channels_error(e));
        assert_eq!(
            text,
            format!("cannot add the CAN channels to the log: /tmp/run.mcap: cannot write the log: {cause}")
        );
        assert_eq!(text.matches("/tmp/run.mcap").count(), 1);
    }
}

#[cfg(test)]
/// The force ceiling of profiles without `[limits]` (`Profile::force_ceiling_n`), with
/// their tasks fitted here.
mod ceiling_tests {
    use crate::profile::{load, Profile};
    use std::path::Path;

    fn shipped(name: &str) -> Profile {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
        load(&dir.join(name)).expect("a shipped profile").0
    }

    fn with_task(mut p: Profile, task: &str) -> Profile {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/tasks");
        let t = crate::task::load(&dir.join(task)).expect("a shipped task");
        super::prepare_task(&mut p, &t).expect("the task fits");
        p
    }

    #[test]
    fn a_profile_without_limits_gets_twice_what_it_asks_below_the_arms_rating() {
        // paper-s1: f_d = 10 N, no [limits]: 2 × 10 = 20 N.
        let s1 = shipped("paper-s1.toml");
        assert_eq!(s1.limits.force_max_n, None);
        assert_eq!(s1.force_ceiling_n(), 20.0);
        assert_eq!(s1.core_params().f_d_max_n, 20.0);
        // paper-s3: f_d = 20 N: 40 N.
        assert_eq!(shipped("paper-s3.toml").force_ceiling_n(), 40.0);
        // S1 with line-wavy's task, 10 N stepping to 15 N: 2 × 15 = 30 N.
        assert_eq!(with_task(s1.clone(), "line-wavy.toml").force_ceiling_n(), 30.0);
        // S3 asked for 30 N by a task: 60 N, cut to the AUBO-i5's 5 kg × 9.80665 = 49.03325 N.
        let mut s3 = shipped("paper-s3.toml");
        s3.task_force_max_n = Some(30.0);
        assert!((s3.force_ceiling_n() - 49.033_25).abs() < 1e-9);
    }

    #[test]
    fn a_task_profile_with_limits_keeps_its_force_limit() {
        // wavy-plate: limits.force_max_n = 40 N, its task asks 15 N at most.
        let p = with_task(shipped("wavy-plate.toml"), "line-wavy.toml");
        assert_eq!(p.task_force_max_n, Some(15.0));
        assert_eq!(p.force_ceiling_n(), 40.0);
    }
}

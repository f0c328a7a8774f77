//! Logs for the review's tests: real simulated runs written with a fixed start time and
//! zero timing (the only parts of a fast run that vary), so screens are the same on
//! every machine; and bad files of each kind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ratatui::backend::TestBackend;
use ratatui::Terminal;
use saac_console::control::ControlCore;
use saac_console::cycle::{ControllerKind, Cycle, Mode};
use saac_console::engine::command::parse_switch;
use saac_console::engine::sink::{RunSink, Store, StoreError};
use saac_console::engine::{self, Pace, RunSpec};
use saac_console::event::Event;
use saac_console::log::meta::{PROFILE_MEDIA_TYPE, PROFILE_METADATA, SAAC_METADATA};
use saac_console::log::schema::{
    cycle_schema_text, CYCLE_SCHEMA_NAME, CYCLE_TOPIC, EVENT_TOPIC, FOXGLOVE_LOG_SCHEMA, LOG_SCHEMA_NAME,
    MESSAGE_ENCODING, SCHEMA_ENCODING, SCHEMA_VERSION_KEY,
};
use saac_console::log::{LogWriter, RunMeta};
use saac_console::metrics::MetricsAccumulator;
use saac_console::report::Report;
use saac_console::run_setup::{self, LogChoice, Options};
use saac_console::sim::Simulator;
use saac_console::ui::review::Review;

/// 2026-06-12 17:05:01 UTC, then a minute later for each further log.
pub const START_NS: u64 = 1_781_283_901_000_000_000;
pub const MINUTE_NS: u64 = 60_000_000_000;

/// A log writer that zeroes the loop's timing, which is the one thing of a fast run that
/// varies from machine to machine.
struct Steady(LogWriter);

impl Store for Steady {
    fn cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), StoreError> {
        let c = Cycle {
            compute_us: 0.0,
            read_us: 0.0,
            step_us: 0.0,
            write_us: 0.0,
            period_error_us: 0.0,
            ..*c
        };
        self.0.write_cycle(&c, log_time_ns).map_err(StoreError::from)
    }
    fn event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), StoreError> {
        self.0.write_event(e, log_time_ns).map_err(StoreError::from)
    }
}

/// A simulated run of `profiles/<profile>.toml` logged to `dir/<file>`, as `saac run
/// --headless` does, with `start_ns` as its start. `switches` as `--switch` takes them.
pub fn logged_run(
    dir: &Path,
    file: &str,
    profile: &str,
    controller: Option<ControllerKind>,
    switches: &[&str],
    start_ns: u64,
) -> PathBuf {
    logged_task_run(dir, file, profile, controller, switches, start_ns, None)
}

/// `logged_run` with the profile's task (or `task`, a file under `profiles/tasks/`) run
/// as `saac run --headless` runs one: until the task is over.
pub fn logged_task_run(
    dir: &Path,
    file: &str,
    profile: &str,
    controller: Option<ControllerKind>,
    switches: &[&str],
    start_ns: u64,
    task: Option<&str>,
) -> PathBuf {
    let path = dir.join(file);
    let profile_path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("profiles")
        .join(format!("{profile}.toml"));
    let opts = Options {
        profile_path: profile_path.clone(),
        controller,
        duration_s: None,
        pace: Pace::Fast,
        log: LogChoice::File(path.clone()),
        script: switches.iter().map(|s| parse_switch(s).unwrap()).collect(),
        window_s: None,
        task_path: task.map(|t| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("profiles/tasks")
                .join(t)
        }),
    };
    let (mut p, text) = run_setup::resolve_profile(&opts).unwrap();
    let mut periods = (p.metrics.duration_s / p.control.period_s).round() as u64;
    // As headless::run: a task sets the run up and runs it to its end.
    let task = run_setup::resolve_task(&opts, &p).unwrap();
    let runner = task.as_ref().map(|t| {
        let r = run_setup::prepare_task(&mut p, t).unwrap();
        periods = ((2.0 * r.time_left_s() + 20.0) / p.control.period_s).round() as u64;
        r
    });
    let mut spec = RunSpec::new(
        ControlCore::new(&p.core_params(), Mode::Run),
        Box::new(Simulator::new(&p.sim, p.control.period_s, p.start.x_m)),
        Pace::Fast,
        Some(periods),
    );
    spec.script = opts.script.clone();
    spec.start_epoch_ns = start_ns;
    spec.stop_when_task_over = runner.is_some();
    spec.task = runner;
    let meta = run_setup::run_meta(
        &p,
        &profile_path,
        &text,
        "sim",
        Pace::Fast,
        start_ns,
        task.as_ref(),
    );
    let writer = LogWriter::create(&path, &meta).unwrap();
    let acc = MetricsAccumulator::new(p.metrics.window, p.phase.band_frac, p.control.period_s);
    let mut out = engine::run(spec, RunSink::new(acc, Steady(writer))).unwrap();
    assert!(out.take_failure().is_none());
    let RunSink {
        metrics,
        downstream,
        warnings,
        ..
    } = out.sink;
    let report = Report {
        profile: p.name.clone(),
        metrics: metrics.finish(),
        warnings,
        log: Some(file.to_string()),
        segments: Vec::new(),
        sensor_noise: None,
    };
    let mut w = downstream.0;
    w.write_report(&report.to_json()).unwrap();
    w.finish().unwrap();
    path
}

/// The review's screen as the operator sees it.
pub fn screen(r: &Review, w: u16, h: u16) -> TestBackend {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(r, f.area())).unwrap();
    t.backend().clone()
}

pub fn text(b: &TestBackend) -> String {
    saac_console::ui::console::screen_text(b)
}

/// Drives `r` with a key script through the session's off-screen loop (the mechanism
/// of `saac review --keys FILE --offscreen WxH`); returns the last frame.
pub fn keys(r: &mut Review, script: &str, w: u16, h: u16) -> String {
    let steps = saac_console::ui::script::parse(script).unwrap();
    let opts = saac_console::ui::review::session::ReviewOptions {
        script: Some(steps),
        offscreen: Some((w, h)),
    };
    saac_console::ui::review::session::run(r, &opts).unwrap().unwrap()
}

/// `saac SUBCOMMAND FILE` fails (status 1) with one line on stderr that holds `why`, and
/// no panic.
pub fn fails_in_one_line(subcommand: &str, file: &Path, why: &str) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_saac"))
        .arg(subcommand)
        .arg(file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let name = file.display();
    assert_eq!(out.status.code(), Some(1), "{name}: {err}");
    assert_eq!(err.lines().count(), 1, "{name}: {err}");
    assert!(err.contains(why) && !err.contains("panicked"), "{name}: {err}");
}

/// A complete MCAP of another program.
pub fn foreign_mcap(path: &Path) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(path).unwrap())).unwrap();
    let ch = w
        .add_channel(0, "/camera/info", "json", &Default::default())
        .unwrap();
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: 1,
            publish_time: 1,
        },
        b"{}",
    )
    .unwrap();
    w.finish().unwrap();
}

/// A saac log written by hand as a given schema version would write it: `cycles` as JSON
/// objects (so a test can leave fields out), `version` in the channels and the metadata.
pub fn hand_written_log(path: &Path, version: &str, cycles: &[serde_json::Value]) {
    let mut meta = RunMeta {
        program_version: "0.0.9".into(),
        profile_name: "flat".into(),
        profile_file_name: "flat.toml".into(),
        profile_text: String::new(),
        profile_resolved_toml: String::new(),
        backend: "sim".into(),
        controller: "saac".into(),
        pace: "fast".into(),
        period_s: 0.005,
        start_epoch_ns: START_NS,
        task_toml: None,
    };
    let mut record = meta.saac_record();
    record.insert("schema_version".into(), version.into());
    // The real profile, so that the figures use its band and window.
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
    let (p, text) = saac_console::profile::load(&profile).unwrap();
    meta.profile_resolved_toml = toml::to_string(&p).unwrap();
    meta.profile_text = text;
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(path).unwrap())).unwrap();
    let channel_meta = BTreeMap::from([(SCHEMA_VERSION_KEY.to_string(), version.to_string())]);
    let cs = w
        .add_schema(CYCLE_SCHEMA_NAME, SCHEMA_ENCODING, cycle_schema_text().as_bytes())
        .unwrap();
    let cc = w
        .add_channel(cs, CYCLE_TOPIC, MESSAGE_ENCODING, &channel_meta)
        .unwrap();
    let ls = w
        .add_schema(LOG_SCHEMA_NAME, SCHEMA_ENCODING, FOXGLOVE_LOG_SCHEMA.as_bytes())
        .unwrap();
    w.add_channel(ls, EVENT_TOPIC, MESSAGE_ENCODING, &channel_meta)
        .unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: SAAC_METADATA.into(),
        metadata: record,
    })
    .unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: PROFILE_METADATA.into(),
        metadata: meta.profile_record(),
    })
    .unwrap();
    w.attach(&mcap::Attachment {
        log_time: START_NS,
        create_time: START_NS,
        name: "paper-s1.toml".into(),
        media_type: PROFILE_MEDIA_TYPE.into(),
        data: std::borrow::Cow::Borrowed(meta.profile_text.as_bytes()),
    })
    .unwrap();
    for (i, c) in cycles.iter().enumerate() {
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: cc,
                sequence: i as u32,
                log_time: START_NS + i as u64 * 5_000_000,
                publish_time: START_NS + i as u64 * 5_000_000,
            },
            &serde_json::to_vec(c).unwrap(),
        )
        .unwrap();
    }
    w.finish().unwrap();
}

/// A log written through the program's own writer with `cycles` and, if given, `task_toml`
/// as its "task" record (which need not parse); the profile is paper S1's.
pub fn hand_task_log(path: &Path, task_toml: Option<&str>, cycles: &[Cycle]) {
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
    let (p, text) = saac_console::profile::load(&profile).unwrap();
    let mut meta = run_setup::run_meta(&p, &profile, &text, "sim", Pace::Fast, START_NS, None);
    meta.task_toml = task_toml.map(str::to_string);
    let mut w = LogWriter::create(path, &meta).unwrap();
    for (i, c) in cycles.iter().enumerate() {
        w.write_cycle(c, START_NS + i as u64 * 5_000_000).unwrap();
    }
    w.finish().unwrap();
}

/// Cycles as an early schema-1 log has them: without `dropped` and `viewer_dropped`.
pub fn early_schema_cycles(n: u64) -> Vec<serde_json::Value> {
    (0..n)
        .map(|i| {
            let c = Cycle {
                n: i,
                t_s: i as f64 * 0.005,
                f_d_n: 10.0,
                f_e_n: 9.5 + 0.001 * i as f64,
                ..Cycle::default()
            };
            let mut v = serde_json::to_value(c).unwrap();
            let o = v.as_object_mut().unwrap();
            assert!(o.remove("dropped").is_some() && o.remove("viewer_dropped").is_some());
            v
        })
        .collect()
}

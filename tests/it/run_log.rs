//! A real run's log: the periods read back identical, `saac report` on the log equals
//! the run's own report, the default file name, and an independent reader on it.

use std::path::Path;
use std::process::Command;

use saac_console::control::ControlCore;
use saac_console::cycle::{Cycle, Mode};
use saac_console::engine::sink::{RunSink, Store, StoreError};
use saac_console::engine::{self, Pace, RunSpec};
use saac_console::event::Event;
use saac_console::log::{read_log, LogWriter};
use saac_console::metrics::MetricsAccumulator;
use saac_console::profile;
use saac_console::run_setup;
use saac_console::sim::Simulator;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn profile_path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles").join(name)
}

/// The log writer, keeping a copy of every cycle it was given.
struct Tee {
    writer: LogWriter,
    cycles: Vec<Cycle>,
}

impl Store for Tee {
    fn cycle(&mut self, c: &Cycle, t: u64) -> Result<(), StoreError> {
        self.cycles.push(*c);
        self.writer.write_cycle(c, t).map_err(StoreError::from)
    }
    fn event(&mut self, e: &Event, t: u64) -> Result<(), StoreError> {
        self.writer.write_event(e, t).map_err(StoreError::from)
    }
}

#[test]
fn a_run_reads_back_with_identical_periods() {
    let path = profile_path("paper-s4.toml");
    let (p, text) = profile::load(&path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("s4.mcap");
    let meta = run_setup::run_meta(
        &p,
        &path,
        &text,
        "sim",
        Pace::Fast,
        1_700_000_000_000_000_000,
        None,
    );
    let tee = Tee {
        writer: LogWriter::create(&log, &meta).unwrap(),
        cycles: vec![],
    };
    let mut spec = RunSpec::new(
        ControlCore::new(&p.core_params(), Mode::Run),
        Box::new(Simulator::new(&p.sim, p.control.period_s, p.start.x_m)),
        Pace::Fast,
        Some(4000),
    );
    spec.start_epoch_ns = meta.start_epoch_ns;
    let acc = MetricsAccumulator::new(p.metrics.window, p.phase.band_frac, p.control.period_s);
    let out = engine::run(spec, RunSink::new(acc, tee)).unwrap();
    let Tee { writer, cycles } = out.sink.downstream;
    writer.finish().unwrap();

    let back = read_log(&log, false).unwrap();
    assert!(back.complete);
    assert_eq!(back.cycles.len(), 4000);
    assert_eq!(cycles.len(), 4000);
    for (a, b) in cycles.iter().zip(&back.cycles) {
        // Bit for bit, through JSON: serialise both and compare the text.
        assert_eq!(
            serde_json::to_string(a).unwrap(),
            serde_json::to_string(b).unwrap()
        );
        assert_eq!(a.x_c_m.to_bits(), b.x_c_m.to_bits());
    }
    // Fast pace: log time is the simulated clock, T = 5 ms from the start epoch.
    for (i, t) in back.cycle_log_times_ns.iter().enumerate() {
        assert_eq!(*t, meta.start_epoch_ns + i as u64 * 5_000_000);
    }
    let m = back.meta.unwrap();
    assert_eq!(m.profile_name, "paper-s4");
    assert_eq!(m.profile_text, text);
    assert_eq!(
        profile::parse(&m.profile_resolved_toml, Path::new("x")).unwrap(),
        p
    );
    assert!(back
        .events
        .iter()
        .any(|e| e.name == "phase" && e.message == "phase contact -> tracking"));
}

fn run_json(args: &[&str], cwd: &Path) -> serde_json::Value {
    let out = Command::new(BIN).args(args).current_dir(cwd).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn saac_report_on_the_log_equals_the_runs_report() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let prof = profile_path("paper-s1.toml");
    let run = run_json(
        &[
            "run",
            "--headless",
            "--profile",
            prof.to_str().unwrap(),
            "--controller",
            "aac",
            "--switch",
            "8:saac",
            "--command",
            "12:fd=12",
            "--log",
            log.to_str().unwrap(),
            "--report",
            "json",
        ],
        dir.path(),
    );
    let report = run_json(&["report", log.to_str().unwrap(), "--json"], dir.path());
    assert_eq!(run, report);
    // The segments too: the run cut them as it went, the report from the log's events.
    let segs = run["segments"].as_array().expect("segments");
    let cuts: Vec<_> = segs
        .iter()
        .map(|g| (g["cause"].clone(), g["t0_s"].clone()))
        .collect();
    assert_eq!(
        cuts,
        vec![
            (serde_json::json!("start"), serde_json::json!(0.0)),
            (serde_json::json!({"switch": "saac"}), serde_json::json!(8.0)),
            (serde_json::json!({"set_point": 12.0}), serde_json::json!(12.0)),
        ]
    );
    for key in [
        "controller",
        "duration_s",
        "cycles",
        "t_contact_s",
        "t_settle_s",
        "overshoot_n",
        "window_s",
        "mse_n2",
        "mean_abs_error_n",
        "max_abs_error_n",
        "k_hat_final",
        "x_hat_final",
        "faults",
        "log",
        "timing",
    ] {
        assert!(run.get(key).is_some(), "report lacks {key}");
    }
    assert_eq!(run["controller"], "aac");
    assert_eq!(run["cycles"], 4000);
    assert_eq!(run["switches"][0]["to"], "saac");
    assert_eq!(run["window_s"], serde_json::json!([10.0, 20.0]));
    // Another window from the command line, on the same log.
    let narrow = run_json(
        &["report", log.to_str().unwrap(), "--json", "--window", "15:20"],
        dir.path(),
    );
    assert_eq!(narrow["window_s"], serde_json::json!([15.0, 20.0]));
    // t = 15.000 … 19.995 s: the run's last period starts at 19.995 s.
    assert_eq!(narrow["window_cycles"], 1000);
}

#[test]
fn without_log_a_run_writes_to_logs_with_time_profile_and_controller() {
    let dir = tempfile::tempdir().unwrap();
    let prof = profile_path("paper-s2.toml");
    let r = run_json(
        &[
            "run",
            "--headless",
            "--profile",
            prof.to_str().unwrap(),
            "--duration",
            "1",
            "--report",
            "json",
        ],
        dir.path(),
    );
    let log = r["log"].as_str().unwrap();
    let name = Path::new(log).file_name().unwrap().to_str().unwrap();
    assert!(log.starts_with("logs/"), "{log}");
    assert!(name.ends_with("-paper-s2-saac.mcap"), "{name}");
    // 20261212T170501Z-...: 16 characters of UTC time.
    assert_eq!(name.find('-'), Some(16), "{name}");
    assert!(dir.path().join(log).exists());
    let none = run_json(
        &[
            "run",
            "--headless",
            "--profile",
            prof.to_str().unwrap(),
            "--duration",
            "1",
            "--no-log",
            "--report",
            "json",
        ],
        dir.path(),
    );
    assert!(none["log"].is_null());
}

#[test]
#[cfg_attr(
    not(saac_peer_mcap),
    ignore = "needs python3 with mcap and zstandard (pip install mcap zstandard); then touch build.rs"
)]
fn an_independent_reader_finds_one_message_per_period_in_a_real_run() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("exp.mcap");
    let prof = profile_path("paper-experiment.toml");
    run_json(
        &[
            "run",
            "--headless",
            "--profile",
            prof.to_str().unwrap(),
            "--log",
            log.to_str().unwrap(),
            "--report",
            "json",
        ],
        dir.path(),
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_mcap.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(&log)
        .args(["--periods", "4000"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A profile without [limits] (paper-s1: f_d = 10 N) has a force ceiling of 2 × 10 =
/// 20 N: `fd=1e9` is refused as a profile's force limit refuses it, with the ceiling.
#[test]
fn a_set_point_above_the_ceiling_of_a_profile_without_limits_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let prof = profile_path("paper-s1.toml");
    let args = [
        "run",
        "--headless",
        "--profile",
        prof.to_str().unwrap(),
        "--duration",
        "4",
        "--command",
        "3:fd=1e9",
        "--command",
        "3.5:fd=19.5",
        "--no-log",
        "--report",
        "json",
    ];
    let run = run_json(&args, dir.path());
    assert_eq!(
        run["warnings"],
        serde_json::json!(["refused fd=1000000000 at 3.000 s: f_d must be below the force limit 20 N"])
    );
}

/// A scripted command the loop refuses is a warning of the report, with its value, time
/// and reason (and of `saac report` on the log, by name); the run goes on and exits 0.
#[test]
fn a_refused_command_is_a_warning_of_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let prof = profile_path("spring-plate.toml");
    let args = [
        "run",
        "--headless",
        "--profile",
        prof.to_str().unwrap(),
        "--duration",
        "4",
        "--command",
        "3:fd=1e9",
        "--log",
        log.to_str().unwrap(),
        "--report",
        "json",
    ];
    let run = run_json(&args, dir.path());
    assert_eq!(
        run["warnings"],
        serde_json::json!(["refused fd=1000000000 at 3.000 s: f_d must be below the force limit 40 N"])
    );
    // The log keeps the refusal's name only (its format is unchanged).
    let report = run_json(&["report", log.to_str().unwrap(), "--json"], dir.path());
    assert_eq!(report["warnings"], serde_json::json!(["refused fd"]));
    // The log's event text is the same as before confirmations were typed.
    let back = read_log(&log, false).unwrap();
    let refused: Vec<_> = back.events.iter().filter(|e| e.name == "refused").collect();
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert_eq!((refused[0].level, refused[0].message.as_str()), (3, "refused fd"));
}

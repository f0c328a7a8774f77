//! `saac report` where there is little or nothing to report: a log of no periods is an
//! error of one line (exit 1), and a window that holds no periods is a warning.

use std::path::{Path, PathBuf};
use std::process::Output;

use saac_console::log::LogWriter;
use saac_console::pacer::Pace;
use saac_console::profile;
use saac_console::run_setup;

use crate::common_cli;
use common_cli::saac;

fn profile_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s2.toml")
}

/// A finished log of a real profile that holds no period.
fn log_without_periods(path: &Path) {
    let (p, text) = profile::load(&profile_path()).unwrap();
    let meta = run_setup::run_meta(
        &p,
        &profile_path(),
        &text,
        "sim",
        Pace::Fast,
        1_781_283_901_000_000_000,
        None,
    );
    LogWriter::create(path, &meta).unwrap().finish().unwrap();
}

/// Status 1, one line on stderr that holds `want`, nothing on stdout.
fn one_line_error(o: &Output, want: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: ") && err.contains(want), "{err}");
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn a_log_of_no_periods_is_an_error_of_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("empty.mcap");
    log_without_periods(&log);
    let want = format!(
        "{}: the log holds no control periods: nothing to report",
        log.display()
    );
    for format in [&[][..], &["--json"][..], &["--markdown"][..]] {
        let mut args = vec!["report", log.to_str().unwrap()];
        args.extend(format);
        one_line_error(&saac(&args), &want);
    }
}

#[test]
fn a_cut_log_that_recovers_no_periods_is_an_error_of_one_line_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.mcap");
    log_without_periods(&whole);
    // Its summary and footer cut off, as a killed run's would be.
    let bytes = std::fs::read(&whole).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 40]).unwrap();
    let o = saac(&["report", cut.to_str().unwrap()]);
    one_line_error(
        &o,
        &format!(
            "{}: the log holds no control periods: nothing to report (",
            cut.display()
        ),
    );
    // The recovery's note is in that line, not a warning line of its own.
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
}

#[test]
fn a_window_past_the_run_is_a_warning_in_the_report_and_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let log = log.to_str().unwrap();
    let profile = profile_path();
    let run = saac(&[
        "run",
        "--headless",
        "--duration",
        "2",
        "--profile",
        profile.to_str().unwrap(),
        "--log",
        log,
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));

    let want = "the window [3, 4] s holds no periods: the log's periods run from 0.000 to 1.995 s";
    let o = saac(&["report", log, "--json", "--window", "3:4"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["window_cycles"], 0);
    assert_eq!(r["warnings"], serde_json::json!([want]));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!("warning: {log}: {want}\n")
    );

    let text = saac(&["report", log, "--window", "3:4"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains(&format!("warning                {want}")));

    // A window inside the run: no such warning.
    let inside = saac(&["report", log, "--json", "--window", "1:2"]);
    let r: serde_json::Value = serde_json::from_slice(&inside.stdout).unwrap();
    assert_eq!(r["warnings"], serde_json::json!([]));
    assert!(
        inside.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&inside.stderr)
    );
}

#[test]
fn a_run_whose_window_misses_it_says_so_in_its_report() {
    let profile = profile_path();
    let args = [
        "run",
        "--headless",
        "--no-log",
        "--duration",
        "2",
        "--window",
        "3:4",
    ];
    let o = saac(&[&args[..], &["--profile", profile.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    // 400 periods of 5 ms.
    let want = "the window [3, 4] s holds no periods: the run lasted 2.000 s";
    assert!(out.contains(&format!("warning                {want}")), "{out}");
    // A window inside the run: no such warning.
    let inside = saac(&[
        "run",
        "--headless",
        "--no-log",
        "--duration",
        "2",
        "--window",
        "1:2",
        "--profile",
        profile.to_str().unwrap(),
    ]);
    assert!(!String::from_utf8_lossy(&inside.stdout).contains("holds no periods"));
}

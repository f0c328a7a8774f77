//! The log read by an independent implementation: the PyPI `mcap` package, through
//! tests/python/check_mcap.py. Ignored where python3 could not import mcap and zstandard
//! when it was built (build.rs), except on CI (which installs them), where that fails.

use crate::common_log as common;

use std::path::Path;
use std::process::{Command, Output};

use common::*;

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/check_mcap.py");

fn check(path: &Path, periods: Option<usize>) -> Output {
    let mut cmd = Command::new("python3");
    cmd.arg(SCRIPT).arg(path);
    if let Some(n) = periods {
        cmd.args(["--periods", &n.to_string()]);
    }
    cmd.output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
#[cfg_attr(
    not(saac_peer_mcap),
    ignore = "needs python3 with mcap and zstandard (pip install mcap zstandard); then touch build.rs"
)]
fn python_mcap_reads_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_run(&path, &synthetic_cycles(2500), &synthetic_events(), 600)
        .finish()
        .unwrap();

    let ok = check(&path, Some(2500));
    assert!(ok.status.success(), "{}", text(&ok));
    let out = text(&ok);
    assert!(out.starts_with("ok "), "{out}");
    assert!(out.contains("2500 periods (n 0..2499), 13 events"), "{out}");
    assert!(out.contains("attachment flat.toml"), "{out}");
    assert_eq!(out.lines().count(), 1, "{out}");

    // The script does fail: on a wrong count and on a cut-off file.
    let wrong = check(&path, Some(2501));
    assert_eq!(wrong.status.code(), Some(1), "{}", text(&wrong));
    assert!(
        text(&wrong).contains("2500 periods, expected 2501"),
        "{}",
        text(&wrong)
    );
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let failed = check(&cut, None);
    assert_eq!(failed.status.code(), Some(1), "{}", text(&failed));
    assert!(text(&failed).starts_with("FAIL "), "{}", text(&failed));
}

#[test]
#[cfg_attr(
    not(saac_peer_mcap),
    ignore = "needs python3 with mcap and zstandard (pip install mcap zstandard); then touch build.rs"
)]
fn python_mcap_reads_a_log_with_no_periods() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty_run.mcap");
    write_run(&path, &[], &[], 0).finish().unwrap();
    let ok = check(&path, Some(0));
    assert!(ok.status.success(), "{}", text(&ok));
    assert!(text(&ok).contains("0 periods, 0 events"), "{}", text(&ok));
}

#[test]
#[cfg_attr(
    not(saac_peer_mcap),
    ignore = "needs python3 with mcap and zstandard (pip install mcap zstandard); then touch build.rs"
)]
fn python_mcap_reads_a_polishing_task_log() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("task.mcap");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = Command::new(env!("CARGO_BIN_EXE_saac"))
        .args(["run", "--headless", "--profile"])
        .arg(root.join("profiles/soft-patch.toml"))
        .arg("--task")
        .arg(root.join("profiles/tasks/line-soft-patch.toml"))
        .arg("--log")
        .arg(&path)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", text(&run));
    let ok = check(&path, None);
    assert!(ok.status.success(), "{}", text(&ok));
    // The task record is there, and its states came in the order a task goes through.
    let out = text(&ok);
    assert!(out.contains("metadata saac+profile+task"), "{out}");
    assert!(
        out.contains("task transit>approach>running>dwell>lift>return>done"),
        "{out}"
    );
    // Its per-pass figures, recomputed in Python from the periods, match the report's.
    assert!(out.contains("1 passes agree with the report"), "{out}");
}

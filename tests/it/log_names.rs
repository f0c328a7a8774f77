//! The default log name never collides: runs of one profile and controller that start in
//! the same second (the name's resolution) each get a file of their own, and the log list
//! still reads the profile and controller from such a name.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use saac_console::pacer::Pace;
use saac_console::profile;
use saac_console::review::catalog;
use saac_console::run_setup;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn profile_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s2.toml")
}

/// A short headless run in `dir` without `--log`: the log its report names.
fn run_default_log(dir: &Path) -> String {
    let o = Command::new(BIN)
        .args([
            "run",
            "--headless",
            "--duration",
            "0.2",
            "--report",
            "json",
            "--profile",
        ])
        .arg(profile_path())
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    r["log"].as_str().unwrap().to_string()
}

#[test]
fn logs_opened_for_the_same_start_time_are_different_files() {
    let (p, text) = profile::load(&profile_path()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // One start time for all three: the worst case, whatever this machine's speed.
    let meta = run_setup::run_meta(
        &p,
        &profile_path(),
        &text,
        "sim",
        Pace::Fast,
        1_781_283_901_000_000_000,
        None,
    );
    let logs = dir.path().join("logs");
    let mut paths = Vec::new();
    let mut writers = Vec::new();
    for _ in 0..3 {
        let (path, writer) = run_setup::create_default_log(&logs, &p, &meta).unwrap();
        paths.push(path);
        writers.push(writer);
    }
    let names: Vec<_> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "20260612T170501Z-paper-s2-saac.mcap",
            "20260612T170501Z-paper-s2-saac-2.mcap",
            "20260612T170501Z-paper-s2-saac-3.mcap",
        ]
    );
    for w in writers {
        w.finish().unwrap();
    }
    // The list reads a numbered name as the plain one (for a killed run, it has only
    // the name): the same profile and controller.
    let cut = logs.join("20260612T170501Z-paper-s2-saac-12.mcap");
    std::fs::write(&cut, [mcap::MAGIC, b"cut off"].concat()).unwrap();
    let e = catalog::entry(&cut);
    assert_eq!(e.status, catalog::Status::Incomplete);
    assert_eq!(e.profile.as_deref(), Some("paper-s2"));
    assert_eq!(e.controllers, ["saac"]);
}

#[test]
fn runs_started_together_without_log_all_succeed() {
    let dir = tempfile::tempdir().unwrap();
    // Three at once: on this machine they start within a second of each other.
    let logs: Vec<String> = std::thread::scope(|s| {
        let runs: Vec<_> = (0..3).map(|_| s.spawn(|| run_default_log(dir.path()))).collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    });
    let distinct: BTreeSet<&String> = logs.iter().collect();
    assert_eq!(distinct.len(), 3, "{logs:?}");
    assert_eq!(std::fs::read_dir(dir.path().join("logs")).unwrap().count(), 3);
    for log in &logs {
        assert!(log.starts_with("logs/"), "{log}");
        let o = Command::new(BIN)
            .args(["report", "--json", log])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{log}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

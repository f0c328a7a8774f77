//! An I/O error prints its reason once, in one line naming the file: neither the error
//! types nor the printing of their chain repeat it.

use std::path::Path;

use crate::common_cli;
use common_cli::saac;

/// A short headless S2 run logging to `log` fails with exactly `want`.
fn run_logging_to(log: &str, want: &str) {
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s2.toml");
    let args = [
        "run",
        "--headless",
        "--duration",
        "0.1",
        "--profile",
        profile.to_str().unwrap(),
        "--log",
        log,
    ];
    fails_with(&args, want);
}

/// The command fails with status 1 and exactly `want` on stderr.
fn fails_with(args: &[&str], want: &str) {
    let o = saac(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err, format!("error: {want}\n"), "{args:?}");
}

#[test]
fn report_on_a_missing_file_says_why_once() {
    fails_with(
        &["report", "no-such-run.mcap"],
        "no-such-run.mcap: No such file or directory (os error 2)",
    );
}

#[test]
fn a_log_that_cannot_be_created_says_why_once() {
    let dir = tempfile::tempdir().unwrap();
    // A folder cannot be made under a file.
    let file = dir.path().join("plain-file");
    std::fs::write(&file, "").unwrap();
    let folder = file.join("logs");
    let log = folder.join("run.mcap");
    let log = log.to_str().unwrap();
    run_logging_to(
        log,
        &format!(
            "cannot create the log: {}: Not a directory (os error 20)",
            folder.display()
        ),
    );
}

#[test]
fn a_log_that_exists_already_says_why_once() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    std::fs::write(&log, "").unwrap();
    run_logging_to(
        log.to_str().unwrap(),
        &format!(
            "cannot create the log: {}: File exists (os error 17)",
            log.display()
        ),
    );
}

#[test]
fn a_missing_profile_says_why_once() {
    let o = saac(&["check-profile", "no-such-profile.toml"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err,
        "error: no-such-profile.toml: cannot read: No such file or directory (os error 2)\n"
    );
    assert_ne!(o.status.code(), Some(0));
}

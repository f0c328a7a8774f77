//! Durations and windows on the command line are bounded, and a refusal says the bound in
//! our words (exit status 2), never clap's "unexpected argument" for a negative number.

use std::path::Path;

use crate::common_cli;
use common_cli::saac;

/// A refusal: status 2, one line on stderr that holds `want`, and no run.
fn refused(args: &[&str], want: &str) {
    let o = saac(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}");
}

fn headless(extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "run",
        "--headless",
        "--no-log",
        "--profile",
        "profiles/paper-s2.toml",
    ]
    .map(String::from)
    .to_vec();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn a_run_duration_outside_0_to_24_h_is_refused_with_the_bound() {
    for d in ["1e300", "86401", "-5", "0", "NaN", "inf", "-inf"] {
        let args = headless(&["--duration", d]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let shown = d.parse::<f64>().unwrap();
        refused(
            &args,
            &format!("--duration {shown:?}: must be more than 0 and at most 86400 s (24 h)"),
        );
    }
    // A length inside the bounds runs.
    let o = saac(
        &headless(&["--duration", "0.1"])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_window_outside_0_to_24_h_is_refused_with_the_bound() {
    let log = Path::new("no-such-log.mcap").to_str().unwrap();
    for w in ["-5:10", "10:1e300", "0:86401", "NaN:1", "5:5"] {
        let want = format!("--window {w:?}: needs 0 <= T0 < T1 <= 86400 s (24 h)");
        let args = headless(&["--window", w]);
        refused(&args.iter().map(String::as_str).collect::<Vec<_>>(), &want);
        // Refused before the log is opened: the missing file is not what it says.
        refused(&["report", log, "--window", w], &want);
    }
}

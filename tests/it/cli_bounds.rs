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

/// `saac timing --duration`: 1 to 3600 s, in our words for `-inf` too (not clap's
/// "unexpected argument '-i'").
#[test]
fn a_timing_duration_outside_1_to_3600_s_is_refused_with_the_bound() {
    for (d, shown) in [
        ("-inf", "-inf"),
        ("0", "0"),
        ("nan", "NaN"),
        ("inf", "inf"),
        ("-5", "-5"),
        ("3601", "3601"),
    ] {
        refused(
            &["timing", "--duration", d],
            &format!("--duration {shown}: must be 1 to 3600 seconds"),
        );
    }
}

/// `saac sweep`: its run length (above 0, at most 3600 s), an axis's count and ends, and
/// the seeds, each refused in our words before any run.
#[test]
fn sweep_bounds_are_refused_in_our_words() {
    let sweep = |extra: &[&str], want: &str| {
        let mut a = vec!["sweep", "--axis", "k_p=1:2:2"];
        a.extend(extra);
        refused(&a, want);
    };
    for (d, shown) in [
        ("-inf", "-inf"),
        ("0", "0"),
        ("nan", "NaN"),
        ("3601", "3601"),
        ("-5", "-5"),
    ] {
        sweep(
            &["--duration", d],
            &format!("--duration {shown}: must be above 0 and at most 3600 s"),
        );
    }
    for (axis, want) in [
        ("k_d_s=1:2:0", "k_d_s: the count must be 1 to 1000, not 0"),
        ("k_d_s=-inf:1:3", "k_d_s: \"-inf\" is not a finite number"),
        ("k_d_s=1:nan:3", "k_d_s: \"nan\" is not a finite number"),
    ] {
        sweep(&["--axis", axis], want);
    }
    sweep(
        &["--seeds", "5-1"],
        "--seeds \"5-1\": want A-B with A <= B, at most 100000",
    );
}

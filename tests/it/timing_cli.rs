//! `saac timing`: the JSON's shape and sanity, the text's loops and verdict, and the
//! refusals. No assert on the figures themselves: this machine's clock is noisy.

use std::path::Path;

use crate::common_cli;
use common_cli::saac;

fn check_loop(j: &serde_json::Value, name: &str, expected: u64) {
    let l = &j[name];
    let periods = l["periods"].as_u64().unwrap();
    assert_eq!(l["expected_periods"].as_u64().unwrap(), expected, "{name}");
    // The engine's log ring may drop a few periods on a loaded machine, never most.
    assert!(
        periods <= expected && periods * 10 >= expected * 9,
        "{name}: {periods} of {expected}"
    );
    let (p50, p99, max) = (
        l["p50_us"].as_f64().unwrap(),
        l["p99_us"].as_f64().unwrap(),
        l["max_us"].as_f64().unwrap(),
    );
    assert!(
        0.0 <= p50 && p50 <= p99 && p99 <= max,
        "{name}: {p50} {p99} {max}"
    );
    assert!(l["misses"].as_u64().unwrap() <= periods, "{name}");
    assert!(l["drift_us"].as_f64().unwrap().is_finite(), "{name}");
}

#[test]
fn json_has_both_loops_and_a_verdict() {
    let o = saac(&[
        "timing",
        "--profile",
        "profiles/spring-plate.toml",
        "--duration",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let period_us = j["period_us"].as_f64().unwrap();
    assert_eq!(period_us, 5000.0);
    assert_eq!(j["duration_s"].as_f64().unwrap(), 2.0);
    // 2 s at 5 ms: 400 periods, half to each loop.
    let per_loop = (2.0 / 2.0 / (period_us / 1e6)).round() as u64;
    check_loop(&j, "floor", per_loop);
    check_loop(&j, "engine", per_loop);
    assert!(j["p99_ratio"].as_f64().unwrap().is_finite());
    let v = &j["verdict"];
    assert!(["PASS", "FAIL"].contains(&v["verdict"].as_str().unwrap()));
    assert_eq!(v["pass"].as_bool().unwrap(), v["verdict"] == "PASS");
    assert_eq!(
        v["pass"].as_bool().unwrap(),
        v["reasons"].as_array().unwrap().is_empty()
    );
    assert!(
        j["refused"].as_array().unwrap().is_empty(),
        "this machine (root) grants what the shipped profile asks"
    );
}

#[test]
fn text_names_both_loops_a_verdict_and_the_refused_pinning() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let text = std::fs::read_to_string(shipped).unwrap();
    // A CPU no machine has: the OS refuses the pinning, the run goes on without it.
    assert!(text.contains("\ncpu = 1 "), "the shipped profile pins CPU 1");
    let text = text.replace("\ncpu = 1 ", "\ncpu = 100000 ");
    let profile = dir.path().join("pinned.toml");
    std::fs::write(&profile, text).unwrap();
    let o = saac(&[
        "timing",
        "--profile",
        profile.to_str().unwrap(),
        "--duration",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("floor (bare clock_nanosleep)"), "{out}");
    assert!(out.contains("engine (simulator, log on)"), "{out}");
    assert!(out.contains("engine p99 / floor p99"), "{out}");
    assert!(out.contains("CPU pin CPU 100000"), "{out}");
    assert!(out.contains("refused: CPU pinning refused by the OS"), "{out}");
    assert!(out.contains("fix: set [realtime] cpu"), "{out}");
    let verdict = out.lines().find(|l| l.starts_with("verdict: ")).unwrap();
    assert!(
        verdict.starts_with("verdict: PASS") || verdict.starts_with("verdict: FAIL"),
        "{verdict}"
    );
}

#[test]
fn bad_durations_and_profiles_exit_2() {
    for d in ["0", "0.5", "3601", "-3", "nan", "inf", "abc"] {
        let o = saac(&["timing", "--duration", d]);
        assert_eq!(o.status.code(), Some(2), "--duration {d}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("duration"), "{d}: {err}");
        assert!(o.stdout.is_empty());
    }
    let o = saac(&["timing", "--profile", "profiles/no-such.toml", "--duration", "1"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
}

//! Can this PC hold the period? PASS when the engine misses no more periods than the bare
//! loop and its p99 is within 1.5 × the floor's p99 + 30 µs (issue 12).

use serde::Serialize;

use super::stats::Summary;
use super::Refusal;

pub const P99_FACTOR: f64 = 1.5;
pub const P99_SLACK_US: f64 = 30.0;

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Verdict {
    /// "PASS" or "FAIL".
    pub verdict: &'static str,
    pub pass: bool,
    /// The engine's p99 may be up to this (µs).
    pub p99_limit_us: f64,
    /// Why it failed (empty on a pass).
    pub reasons: Vec<String>,
}

pub fn judge(floor: &Summary, engine: &Summary, log_dropped: u64) -> Verdict {
    let p99_limit_us = P99_FACTOR * floor.p99_us + P99_SLACK_US;
    let mut reasons = Vec::new();
    if engine.misses > floor.misses {
        reasons.push(format!(
            "the engine missed {} periods, the bare loop {}",
            engine.misses, floor.misses
        ));
    }
    if engine.p99_us > p99_limit_us {
        reasons.push(format!(
            "the engine's p99 {:.0} µs is over {P99_FACTOR} × the floor's {:.0} µs + {P99_SLACK_US} µs = {:.0} µs",
            engine.p99_us, floor.p99_us, p99_limit_us
        ));
    }
    if log_dropped > 0 {
        // Not judged by issue 12, but a run on this PC would lose log records.
        reasons.push(format!("the log ring dropped {log_dropped} records"));
    }
    let pass = reasons.is_empty();
    Verdict {
        verdict: if pass { "PASS" } else { "FAIL" },
        pass,
        p99_limit_us,
        reasons,
    }
}

/// A refusal with its one-line fix.
pub fn refusal(w: &str) -> Refusal {
    Refusal {
        what: w.to_string(),
        fix: crate::rt::fix(w).to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(p99_us: f64, misses: u64) -> Summary {
        Summary {
            periods: 100,
            expected_periods: 100,
            p50_us: 1.0,
            p99_us,
            max_us: p99_us,
            misses,
            drift_us: 0.0,
        }
    }

    #[test]
    fn pass_within_the_margin_fail_past_it() {
        assert!(judge(&s(100.0, 0), &s(180.0, 0), 0).pass);
        let v = judge(&s(100.0, 0), &s(181.0, 0), 0);
        assert_eq!(v.verdict, "FAIL");
        assert!(v.reasons[0].contains("p99"));
        let v = judge(&s(100.0, 1), &s(100.0, 2), 0);
        assert!(!v.pass && v.reasons[0].contains("missed 2"));
        assert!(!judge(&s(100.0, 0), &s(100.0, 0), 3).pass);
    }

    #[test]
    fn each_refusal_has_its_fix() {
        let w = crate::rt::apply(&crate::rt::RtSettings {
            cpu: Some(100_000),
            ..Default::default()
        });
        assert!(crate::rt::is_refusal(w[0]));
        assert!(refusal(w[0]).fix.contains("nproc"));
        assert!(refusal("SCHED_FIFO refused by the OS (x)").fix.contains("rtprio"));
        assert!(refusal("mlockall refused by the OS (x)").fix.contains("memlock"));
    }
}

//! S1 through a whole link (a cell's emulator on loopback) next to S1 on the in-process
//! simulator: the runs, and the comparison of their phases and figures.

use std::path::Path;

use saac_console::cycle::{ControllerKind, Phase};
use saac_console::engine::Scheduled;
use saac_console::headless;
use saac_console::log::{read_log, LogContents};
use saac_console::metrics::Metrics;
use saac_console::pacer::Pace;
use saac_console::profile::{self, Profile};
use saac_console::run_setup::{LogChoice, Options};

pub const S1: &str = "profiles/paper-s1.toml";

pub struct Run {
    pub metrics: Metrics,
    pub log: LogContents,
    /// The run's report's warnings.
    pub warnings: Vec<String>,
}

/// S1's profile text as shipped.
pub fn s1_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(S1)).unwrap()
}

/// A headless run of `text` (S1 with a cell's tables added) under `controller`, logged
/// to `dir/name.mcap`, with the operator's `script`; the log must be complete.
pub fn run_s1(
    text: &str,
    controller: ControllerKind,
    (dir, name): (&Path, &str),
    pace: Pace,
    script: Vec<Scheduled>,
) -> Run {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(S1);
    let mut p: Profile = profile::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
    p.control.controller = controller;
    let log = dir.join(format!("{name}.mcap"));
    let opts = Options {
        profile_path: path,
        controller: Some(controller),
        duration_s: None,
        pace,
        log: LogChoice::File(log.clone()),
        script,
        window_s: None,
        task_path: None,
    };
    let r = headless::run(&opts, p, text).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    let back = read_log(&log, false).unwrap();
    assert!(back.complete, "{name}: log complete");
    Run {
        metrics: r.report.metrics,
        log: back,
        warnings: r.report.warnings,
    }
}

/// The phase sequence with the period each phase starts.
pub fn phases(log: &LogContents) -> Vec<(Phase, u64)> {
    let mut v: Vec<(Phase, u64)> = Vec::new();
    for c in &log.cycles {
        if v.last().is_none_or(|(p, _)| *p != c.phase) {
            v.push((c.phase, c.n));
        }
    }
    v
}

/// `got` (over `link`) within `rel` of the simulator's `want`.
pub fn within(link: &str, name: &str, got: f64, want: f64, rel: f64) {
    let err = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        err <= rel,
        "{name}: {link} {got} vs simulator {want} ({:.2} %)",
        err * 100.0
    );
}

/// The same phases in the same order, each starting at most `lag` periods apart (`later`:
/// only ever later over the link).
pub fn same_phases(link: &str, sim: &Run, other: &Run, lag: u64, later: bool) {
    let (ps, pc) = (phases(&sim.log), phases(&other.log));
    assert_eq!(
        ps.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        pc.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        "phase sequence"
    );
    for ((_, a), (_, b)) in ps.iter().zip(&pc) {
        let ok = if later {
            *b >= *a && b - a <= lag
        } else {
            a.abs_diff(*b) <= lag
        };
        assert!(ok, "phase change at period {a} (simulator) vs {b} ({link})");
    }
}

/// Every figure of the report within `rel` of the simulator's.
pub fn same_figures(link: &str, s: &Metrics, c: &Metrics, rel: f64) {
    let w = |name: &str, got: Option<f64>, want: Option<f64>| {
        within(link, name, got.unwrap(), want.unwrap(), rel)
    };
    w("t_contact_s", c.t_contact_s, s.t_contact_s);
    w("t_settle_s", c.t_settle_s, s.t_settle_s);
    w("mse_n2", c.mse_n2, s.mse_n2);
    w("mean_abs_error_n", c.mean_abs_error_n, s.mean_abs_error_n);
    w("max_abs_error_n", c.max_abs_error_n, s.max_abs_error_n);
    within(link, "k_hat_final", c.k_hat_final, s.k_hat_final, rel);
    within(link, "x_hat_final", c.x_hat_final, s.x_hat_final, rel);
    if s.overshoot_n > 1e-3 {
        within(link, "overshoot_n", c.overshoot_n, s.overshoot_n, rel);
    }
}

/// Both runs' figures on one line, for the closing notes.
pub fn print_figures(what: &str, link: &str, s: &Metrics, c: &Metrics) {
    let f = |v: Option<f64>| v.unwrap_or(f64::NAN);
    eprintln!(
        "{what}: contact {:?} / {:?} s, settle {:?} / {:?} s, overshoot {:.4e} / {:.4e} N, \
         MSE {:.4e} / {:.4e} N², mean |e| {:.4e} / {:.4e} N, max |e| {:.4e} / {:.4e} N, k̂ {:.3} / {:.3}, \
         x̂ {:.6} / {:.6} (simulator / {link})",
        s.t_contact_s,
        c.t_contact_s,
        s.t_settle_s,
        c.t_settle_s,
        s.overshoot_n,
        c.overshoot_n,
        f(s.mse_n2),
        f(c.mse_n2),
        f(s.mean_abs_error_n),
        f(c.mean_abs_error_n),
        f(s.max_abs_error_n),
        f(c.max_abs_error_n),
        s.k_hat_final,
        c.k_hat_final,
        s.x_hat_final,
        c.x_hat_final,
    );
}

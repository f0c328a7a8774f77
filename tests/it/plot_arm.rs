//! `saac plot` of an arm's fields: the measured joints and their targets, the tool tip in
//! the work frame, its tilt to the part's normal and a transit's progress. A log written
//! with known periods is read back and drawn; the values drawn are checked against the
//! ones written (the tilt in degrees and the transit in percent, converted here), the
//! SVG's axis labels and legend against the units; a simulator's log, which has none of
//! them, gives labelled empty panels when they are asked for and none by default; a long
//! arm log keeps a one-period joint spike through the min/max overview.

use crate::common_review;

use std::path::Path;
use std::process::{Command, Output};

use common_review::{hand_task_log, logged_run, START_NS};
use saac_console::cycle::{Cycle, Phase, TaskState};
use saac_console::plot::chart::{Data, Figure};
use saac_console::plot::signals::{self, Signal};
use saac_console::plot::{build, logs, Options, RunInput};

const BIN: &str = env!("CARGO_BIN_EXE_saac");
const PERIODS: u64 = 400;

fn plot(args: &[&str]) -> Output {
    Command::new(BIN).arg("plot").args(args).output().unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
}

fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// Period `n` of an arm moving through a transit (its first half) and then pressing: each
/// joint on its own slope, the targets 0.01 rad ahead, the tip along x, the tilt 0 to 2°.
fn arm_period(n: u64) -> Cycle {
    let k = n as f64;
    let q = |j: f64| 0.1 * j + 0.001 * k;
    let half = PERIODS / 2;
    Cycle {
        n,
        t_s: k * 0.005,
        phase: if n < half { Phase::Free } else { Phase::Tracking },
        task: if n < half {
            TaskState::Transit
        } else {
            TaskState::Running
        },
        f_d_n: 10.0,
        f_e_n: 10.0,
        transit: if n < half { k / half as f64 } else { f64::NAN },
        q1_rad: q(1.0),
        q2_rad: q(2.0),
        q3_rad: q(3.0),
        q4_rad: q(4.0),
        q5_rad: q(5.0),
        q6_rad: q(6.0),
        q1_cmd_rad: q(1.0) + 0.01,
        q2_cmd_rad: q(2.0) + 0.01,
        q3_cmd_rad: q(3.0) + 0.01,
        q4_cmd_rad: q(4.0) + 0.01,
        q5_cmd_rad: q(5.0) + 0.01,
        q6_cmd_rad: q(6.0) + 0.01,
        tip_x_m: 1e-4 * k,
        tip_y_m: -0.02,
        tip_z_m: 0.001 - 2e-6 * k,
        tilt_rad: (2.0 * k / PERIODS as f64).to_radians(),
        true_f_n: f64::NAN,
        ..Cycle::default()
    }
}

fn arm_log(dir: &Path) -> std::path::PathBuf {
    let cycles: Vec<Cycle> = (0..PERIODS).map(arm_period).collect();
    let log = dir.join("arm.mcap");
    hand_task_log(&log, None, &cycles);
    log
}

fn line<'a>(fig: &'a Figure, y_label: &str, series: &str) -> &'a [(f64, f64)] {
    let p = fig
        .panels
        .iter()
        .find(|p| p.y_label == y_label)
        .unwrap_or_else(|| panic!("no panel {y_label}"));
    let s = p
        .series
        .iter()
        .find(|s| s.label == series)
        .unwrap_or_else(|| panic!("{y_label}: no series {series}"));
    match &s.data {
        Data::Line(pts) => pts,
        Data::Band(_) => panic!("{series} is a line"),
    }
}

#[test]
fn an_arm_log_draws_what_it_holds_in_the_axes_units() {
    let tmp = tempfile::tempdir().unwrap();
    let log = arm_log(tmp.path());
    let run = logs::load(&log).unwrap();
    let opts = Options {
        signals: Some(signals::parse("arm").unwrap()),
        ..Options::default()
    };
    let fig = build(&[run.input()], &opts).unwrap();
    let labels: Vec<&str> = fig.panels.iter().map(|p| p.y_label.as_str()).collect();
    assert_eq!(
        labels,
        ["joint angle, rad", "tool tip, m", "tilt, deg", "transit, %"]
    );
    for n in 0..PERIODS {
        let want = arm_period(n);
        let i = n as usize;
        let t = n as f64 * 0.005;
        for j in 1..=6 {
            let q = 0.1 * j as f64 + 0.001 * n as f64;
            assert_eq!(line(&fig, "joint angle, rad", &format!("q{j}"))[i], (t, q));
            let cmd = line(&fig, "joint angle, rad", &format!("q{j}_cmd"))[i];
            assert_eq!(cmd, (t, q + 0.01));
        }
        assert_eq!(line(&fig, "tool tip, m", "tip_x")[i].1, want.tip_x_m);
        assert_eq!(line(&fig, "tool tip, m", "tip_z")[i].1, want.tip_z_m);
        let tilt_deg = 2.0 * n as f64 / PERIODS as f64;
        assert!((line(&fig, "tilt, deg", "tilt")[i].1 - tilt_deg).abs() < 1e-9);
        let transit = line(&fig, "transit, %", "transit")[i].1;
        if n < PERIODS / 2 {
            assert!((transit - n as f64 / 2.0).abs() < 1e-9, "{n}: {transit}");
        } else {
            assert!(transit.is_nan(), "no transit after it: {transit}");
        }
    }
}

#[test]
fn the_svg_of_an_arm_log_has_its_panels_units_and_legends() {
    let tmp = tempfile::tempdir().unwrap();
    let log = arm_log(tmp.path());
    let out = tmp.path().join("arm.svg");
    // By default: every signal with data, the arm's among them.
    ok(&plot(&[log.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let t = texts(&std::fs::read_to_string(&out).unwrap());
    let has = |s: &str| t.iter().any(|x| x == s);
    for s in [
        "force, N",
        "joint angle, rad",
        "tool tip, m",
        "tilt, deg",
        "transit, %",
        "q1",
        "q6",
        "q1_cmd",
        "q6_cmd",
        "tip_x",
        "tip_y",
        "tip_z",
        "tilt",
        "transit",
    ] {
        assert!(has(s), "{s}: {t:?}");
    }
    // The tilt's axis is in degrees: it reads up to 2 (it would be 0.035 in rad).
    let out = tmp.path().join("tilt.svg");
    ok(&plot(&[
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--signals",
        "tilt_rad,q3_cmd_rad",
    ]));
    let t = texts(&std::fs::read_to_string(&out).unwrap());
    assert!(t.iter().any(|x| x == "2"), "{t:?}");
    assert!(
        t.iter().any(|x| x == "q3_cmd") && !t.iter().any(|x| x == "q3"),
        "{t:?}"
    );
    assert!(!t.iter().any(|x| x == "force, N"), "{t:?}");
}

#[test]
fn a_simulator_log_has_no_arm_panels_but_labelled_empty_ones_when_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let log = logged_run(tmp.path(), "s1.mcap", "paper-s1", None, &[], START_NS);
    let cycles = saac_console::log::read_log(&log, false).unwrap().cycles;
    assert!(cycles.iter().all(|c| c.q1_rad.is_nan() && c.tilt_rad.is_nan()));
    let out = tmp.path().join("s1.svg");
    ok(&plot(&[log.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let t = texts(&std::fs::read_to_string(&out).unwrap());
    assert!(t.iter().any(|x| x == "force, N"));
    for s in ["joint angle, rad", "tool tip, m", "tilt, deg", "transit, %"] {
        assert!(!t.iter().any(|x| x == s), "{s} in a simulator's plot: {t:?}");
    }
    let out = tmp.path().join("asked.svg");
    ok(&plot(&[
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--signals",
        "joints,tilt",
    ]));
    let t = texts(&std::fs::read_to_string(&out).unwrap());
    for s in [
        "joint angle, rad",
        "tilt, deg",
        "joints: measured (solid) and targets (dashed) (no data in this window)",
        "tool axis to the part's normal (no data in this window)",
    ] {
        assert!(t.iter().any(|x| x == s), "{s}: {t:?}");
    }
    // An unknown joint is an option's error, before any log is read.
    let o = plot(&[
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--signals",
        "q7_rad",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("unknown \"q7_rad\"") && err.contains("q6_cmd_rad") && err.contains("tilt_rad"));
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_joint_spike_of_one_period_survives_a_long_window() {
    // 100,000 periods (8 min) of joint 3 at 0.5 rad, but 0.75 rad at period 61,111.
    let spike_at = 61_111u64;
    let cycles: Vec<Cycle> = (0..100_000u64)
        .map(|n| Cycle {
            q3_rad: if n == spike_at { 0.75 } else { 0.5 },
            ..arm_period(n % PERIODS)
        })
        .enumerate()
        .map(|(i, c)| Cycle {
            n: i as u64,
            t_s: i as f64 * 0.005,
            ..c
        })
        .collect();
    let opts = Options {
        signals: Some(vec![Signal::Joint(2)]),
        size_px: Some((1200, 400)),
        ..Options::default()
    };
    let fig = build(&[RunInput::new("long", &cycles)], &opts).unwrap();
    let pts = line(&fig, "joint angle, rad", "q3");
    assert!(pts.len() < cycles.len() / 4, "decimated: {}", pts.len());
    let max = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let min = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert_eq!((min, max), (0.5, 0.75));
}

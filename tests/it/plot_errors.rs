//! `saac plot`'s bad inputs: each one line on stderr and the status `saac report` gives
//! the same kind (2 for an option, 1 for a log); a damaged log plots what precedes the
//! damage, with a warning.

use crate::common_review;

use std::path::Path;
use std::process::{Command, Output};

use common_review::{foreign_mcap, logged_run, START_NS};

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn plot(args: &[&str]) -> Output {
    Command::new(BIN).arg("plot").args(args).output().unwrap()
}

fn fails(o: &Output, status: i32, why: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(status), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(why) && !err.contains("panicked"), "{why}: {err}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn bad_inputs_are_one_line_each() {
    let tmp = tempfile::tempdir().unwrap();
    let log = logged_run(tmp.path(), "s1.mcap", "paper-s1", None, &[], START_NS);
    let out = tmp.path().join("o.svg");
    let (log, out) = (s(&log), s(&out));
    fails(
        &plot(&[log, "--out", "x.pdf"]),
        2,
        "x.pdf: unknown format: the output must end in .svg or .png",
    );
    fails(&plot(&[log, "--out", "noext"]), 2, "unknown format");
    let missing = tmp.path().join("missing.mcap");
    fails(&plot(&[s(&missing), "--out", out]), 1, "missing.mcap");
    fails(&plot(&[s(&missing), "--out", out]), 1, "No such file");
    fails(
        &plot(&[log, "--out", out, "--window", "20:10"]),
        2,
        "--window \"20:10\"",
    );
    fails(
        &plot(&[log, "--out", out, "--window", "abc"]),
        2,
        "expected T0:T1",
    );
    fails(&plot(&[log, "--out", out, "--window", "-1:2"]), 2, "--window");
    // The run is 20 s: a window after it holds nothing.
    fails(
        &plot(&[log, "--out", out, "--window", "30:40"]),
        1,
        "holds no period",
    );
    fails(
        &plot(&[log, "--out", out, "--size", "10x10"]),
        2,
        "--size \"10x10\"",
    );
    fails(&plot(&[log, "--out", out, "--size", "wide"]), 2, "expected WxH");
    fails(
        &plot(&[log, "--out", out, "--signals", "forces"]),
        2,
        "unknown \"forces\"",
    );
    let no_dir = tmp.path().join("no/such/dir/o.svg");
    fails(&plot(&[log, "--out", s(&no_dir)]), 1, "cannot write");
    let foreign = tmp.path().join("camera.mcap");
    foreign_mcap(&foreign);
    fails(&plot(&[s(&foreign), "--out", out]), 1, "not a saac log");
    let text = tmp.path().join("notes.mcap");
    std::fs::write(&text, "not a log").unwrap();
    fails(&plot(&[s(&text), "--out", out]), 1, "notes.mcap");
    fails(
        &plot(&[s(tmp.path()), "--out", out]),
        1,
        "a folder, not a log file",
    );
    // Nothing was written by any of them.
    assert!(!Path::new(out).exists());
}

#[test]
fn a_damaged_log_plots_what_precedes_the_damage() {
    let tmp = tempfile::tempdir().unwrap();
    let log = logged_run(tmp.path(), "s1.mcap", "paper-s1", None, &[], START_NS);
    let bytes = std::fs::read(&log).unwrap();
    let cut = tmp.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let out = tmp.path().join("cut.svg");
    let o = plot(&[s(&cut), "--out", s(&out)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.starts_with("warning: ") && err.contains("cut.mcap"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(roxmltree::Document::parse(&svg).is_ok());
    // What was recovered is shorter than the run: the axis ends before 20 s.
    let recovered = saac_console::log::read_log(&cut, true).unwrap();
    let last = recovered.cycles.last().unwrap().t_s;
    assert!(last > 1.0 && last < 19.0, "{last}");
}

//! End to end, through a real terminal: `saac review DIR` in a detached tmux server of its
//! own (own socket, fixed 160×48), driven with the keys an engineer presses: open the
//! newest log, scrub to its end, compare two runs, quit. The terminal must be given back.
//! Without tmux: fails on CI (CI set), skips with a message elsewhere.

use crate::common_review;
use crate::common_tmux;

use common_review::{logged_run, MINUTE_NS, START_NS};
use common_tmux::Tmux;
use saac_console::cycle::ControllerKind;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

#[test]
#[cfg_attr(
    not(saac_peer_tmux),
    ignore = "needs tmux (apt-get install tmux, as .ci/run does); then touch build.rs"
)]
fn an_engineer_reviews_and_compares_in_a_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    logged_run(d, "s1-saac.mcap", "paper-s1", None, &[], START_NS);
    logged_run(
        d,
        "s1-aac.mcap",
        "paper-s1",
        Some(ControllerKind::Aac),
        &[],
        START_NS + MINUTE_NS,
    );
    let done = d.join("done");
    // The shell reports the exit status once the review has given the terminal back.
    let command = format!(
        "{BIN} review {}; echo \"exit $?\" > {}; sleep 30",
        d.display(),
        done.display()
    );
    let t = Tmux::start("compare", &command, d);
    t.wait_for("saac review", 20);
    t.wait_for("2 logs", 20);
    t.keys("Enter");
    t.wait_for("s1-aac.mcap │ paper-s1", 20);
    t.wait_for("4000 periods", 20);
    t.keys("End");
    // The cursor's time, in its panel (two signals a line at this size).
    t.wait_for("19.995", 20);
    t.keys("q");
    t.wait_for("sorted by start", 20);
    // Mark both, compare.
    t.keys("c");
    t.keys("Down");
    t.keys("Space");
    t.keys("C");
    let s = t.wait_for("A s1-aac.mcap vs B s1-saac.mcap", 20);
    assert!(s.contains("MSE N²"), "{s}");
    t.keys("q");
    t.wait_for("sorted by start", 20);
    t.keys("q");
    let mut status = String::new();
    t.wait_until("the review's exit", 30, |_| {
        status = std::fs::read_to_string(&done).unwrap_or_default();
        status.ends_with('\n')
    });
    assert_eq!(status.trim(), "exit 0");
    // The alternate screen is left: the shell's screen is back, without the review.
    let s = t.screen();
    assert!(!s.contains("sorted by start"), "{s}");
}

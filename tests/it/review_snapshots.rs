//! The review's screens as the operator sees them: the list, a run, a zoomed run, a
//! compare of AAC against SAAC on the same profile and of two segments, at 80×24 and
//! 160×48. Built from simulated runs logged with fixed start times (tests/common_review),
//! driven by key scripts. Review a changed snapshot before accepting it.

use crate::common_review;

use std::path::{Path, PathBuf};

use common_review::{keys, logged_run, logged_task_run, screen, text, MINUTE_NS, START_NS};
use saac_console::cycle::ControllerKind;
use saac_console::ui::review::{Review, Screen};

const SIZES: [(u16, u16); 2] = [(80, 24), (160, 48)];

/// `logs/` with: paper S1 under SAAC and under AAC, paper S4 switching AAC → SAAC at
/// 10 s, a killed copy of S4 (60 % of its bytes) and an empty file.
fn fixture() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("logs");
    std::fs::create_dir(&dir).unwrap();
    logged_run(&dir, "s1-saac.mcap", "paper-s1", None, &[], START_NS);
    logged_run(
        &dir,
        "s1-aac.mcap",
        "paper-s1",
        Some(ControllerKind::Aac),
        &[],
        START_NS + MINUTE_NS,
    );
    let s4 = logged_run(
        &dir,
        "s4-switch.mcap",
        "paper-s4",
        Some(ControllerKind::Aac),
        &["10:saac"],
        START_NS + 2 * MINUTE_NS,
    );
    let bytes = std::fs::read(&s4).unwrap();
    std::fs::write(
        dir.join("20260612T171000Z-paper-s4-aac.mcap"),
        &bytes[..bytes.len() * 6 / 10],
    )
    .unwrap();
    std::fs::write(dir.join("empty.mcap"), b"").unwrap();
    (tmp, dir)
}

fn open(dir: &Path) -> Review {
    Review::open_dir(dir).unwrap()
}

#[test]
fn the_list_at_both_sizes() {
    let (_tmp, dir) = fixture();
    let r = open(&dir);
    for (w, h) in SIZES {
        let shot = screen(&r, w, h);
        let t = text(&shot);
        // Newest first; the killed log from its name, the empty one with its reason.
        assert!(
            t.contains("2026-06-12 17:07:01Z") || t.contains("06-12 17:07"),
            "{t}"
        );
        assert!(t.contains("paper-s4"));
        insta::assert_snapshot!(format!("list_{w}x{h}"), shot);
    }
}

/// 120 columns, where the start time and the profile used to be cut ("2026-06", "paper-s"):
/// the file column (named under the table) gives way first.
#[test]
fn the_list_at_120_columns_shows_start_times_and_profiles_whole() {
    let (_tmp, dir) = fixture();
    let r = open(&dir);
    let shot = screen(&r, 120, 30);
    let t = text(&shot);
    for whole in [
        "2026-06-12 17:07:01Z",
        "2026-06-12 17:05:01Z",
        "paper-s1 ",
        "paper-s4 ",
        "aac→saac",
    ] {
        assert!(t.contains(whole), "{whole}: {t}");
    }
    insta::assert_snapshot!("list_120x30", shot);
}

#[test]
fn the_list_names_why_a_log_cannot_be_opened() {
    let (_tmp, dir) = fixture();
    let mut r = open(&dir);
    // Newest first: S4, S1-AAC, S1-SAAC, then the two without a start time.
    let t = keys(&mut r, "end\n", 80, 24);
    assert!(t.contains("empty.mcap · 0 B"), "{t}");
    assert!(t.contains("cannot be opened: empty or too short for MCAP"), "{t}");
    let t = keys(&mut r, "up\nenter\n", 80, 24);
    assert_eq!(r.screen(), Screen::Run, "the killed run opens: {t}");
    assert!(t.contains("recovered: truncated at byte"), "{t}");
}

/// S4 open, the cursor jumped to its first contact through the events list.
fn s4_at_contact(dir: &Path, w: u16, h: u16) -> (Review, String) {
    let mut r = open(dir);
    // S4 is the newest: first in the list. Events: run started, phase free → contact, …
    let t = keys(&mut r, "enter\ntab\ndown\nenter\n", w, h);
    (r, t)
}

#[test]
fn a_run_at_both_sizes() {
    let (_tmp, dir) = fixture();
    for (w, h) in SIZES {
        let (r, t) = s4_at_contact(&dir, w, h);
        assert_eq!(r.screen(), Screen::Run);
        // The S4 log's first contact, as `saac report` gives it: 0.415 s, period 83.
        assert_eq!(r.cursor(), Some(83), "{t}");
        assert!(t.contains("0.415"), "{t}");
        assert!(t.contains("aac→saac"), "{t}");
        insta::assert_snapshot!(format!("run_{w}x{h}"), screen(&r, w, h));
    }
}

#[test]
fn a_zoomed_run_and_its_segments() {
    let (_tmp, dir) = fixture();
    for (w, h) in SIZES {
        let (mut r, _) = s4_at_contact(&dir, w, h);
        // 20 s → 10 → 5 → 2 s around the cursor, 25 steps of 1 % (0.02 s, 4 periods)
        // to the right, one period more, then the segments in focus.
        let steps = "right\n".repeat(25);
        let t = keys(&mut r, &format!("+\n+\n+\n{steps}shift-right\ntab\n"), w, h);
        let win = r.window().unwrap();
        assert!((win.span_s() - 2.0).abs() < 1e-9, "{win:?}");
        assert!(win.t0_s <= 0.415 && 0.415 <= win.t1_s, "{win:?}");
        assert_eq!(r.cursor(), Some(83 + 25 * 4 + 1));
        assert!(t.contains("segments"), "{t}");
        insta::assert_snapshot!(format!("run_zoomed_{w}x{h}"), screen(&r, w, h));
    }
}

#[test]
fn aac_against_saac_on_the_same_profile() {
    let (_tmp, dir) = fixture();
    for (w, h) in SIZES {
        let mut r = open(&dir);
        // Newest first: S4, S1 under AAC, S1 under SAAC. Mark the two S1 runs.
        let t = keys(&mut r, "down\nc\ndown\nspace\nC\n", w, h);
        assert_eq!(r.screen(), Screen::Compare, "{t}");
        assert!(t.contains("A s1-aac.mcap") && t.contains("B s1-saac.mcap"), "{t}");
        // The README's S1 figures of SAAC: contact 0.375 s, settled 1.5 s after it.
        assert!(t.contains("0.375") && t.contains("1.500"), "{t}");
        insta::assert_snapshot!(format!("compare_{w}x{h}"), screen(&r, w, h));
    }
}

#[test]
fn two_segments_of_one_run() {
    let (_tmp, dir) = fixture();
    let mut r = open(&dir);
    // S4: segments in focus, mark 1 (AAC) and 2 (SAAC), compare.
    let t = keys(&mut r, "enter\ntab\ntab\nc\ndown\nc\nC\n", 80, 24);
    assert_eq!(r.screen(), Screen::Compare, "{t}");
    assert!(
        t.contains("s4-switch.mcap § 1") && t.contains("s4-switch.mcap § 2"),
        "{t}"
    );
    assert!(
        t.contains("segment 2 (10.00–19.99 s)") || t.contains("segment 2 (10.00–20.00 s)"),
        "{t}"
    );
    insta::assert_snapshot!("compare_segments_80x24", screen(&r, 80, 24));
    // Back to the run, back to the list.
    keys(&mut r, "q\nq\n", 80, 24);
    assert_eq!(r.screen(), Screen::List);
}

#[test]
fn the_help_of_the_run_view() {
    let (_tmp, dir) = fixture();
    let (mut r, _) = s4_at_contact(&dir, 80, 24);
    let t = keys(&mut r, "?\n", 80, 24);
    assert!(t.contains("cursor by 1 % of the window"), "{t}");
    insta::assert_snapshot!("help_run_80x24", screen(&r, 80, 24));
    // Keys other than ? and Esc do not act behind the help.
    let before = r.cursor();
    keys(&mut r, "right\nesc\n", 80, 24);
    assert_eq!(r.cursor(), before);
}

/// `logs/` with one run of the soft-patch profile and its raster task (60 × 20 mm, three
/// lines 10 mm apart, each a pass).
fn task_fixture() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("logs");
    std::fs::create_dir(&dir).unwrap();
    let log = logged_task_run(&dir, "soft-patch.mcap", "soft-patch", None, &[], START_NS, None);
    (tmp, log)
}

#[test]
fn a_task_run_with_its_map_and_passes_at_both_sizes() {
    let (_tmp, log) = task_fixture();
    let cycles = saac_console::log::read_log(&log, false).unwrap().cycles;
    for (w, h) in SIZES {
        let mut r = Review::open_file(&log).unwrap();
        // The task, pass 2 shown whole with the cursor at its start, then half-way along.
        let steps = "right\n".repeat(50);
        let t = keys(&mut r, &format!("t\ndown\nenter\n{steps}"), w, h);
        assert!(t.contains("task: raster-soft-patch"), "{t}");
        assert!(t.contains("passes") && t.contains("mean|e_f| N"), "{t}");
        // The raster's three lines are three passes.
        for pass in ["   1 ", "   2 ", "   3 "] {
            assert!(t.contains(pass), "{pass}: {t}");
        }
        assert!(!t.contains("   4 "), "{t}");
        // Each 60 mm line at 10 mm/s with 0.05 m/s² ramps: 60 / 10 + 0.01 / 0.05 = 6.2 s,
        // counted here from the periods of each pass.
        for pass in 1..=3 {
            let time = cycles.iter().filter(|c| c.pass == pass).count() as f64 * 0.005;
            assert!((time - 6.2).abs() < 0.1, "pass {pass}: {time}");
            assert!(t.contains(&format!("{time:.2}")), "{pass}: {time}: {t}");
        }
        let c = &cycles[r.cursor().unwrap()];
        // Pass 2 is the line at y = 10 mm, run from x = 60 mm back to 0: half-way (the
        // window is the pass, about 6 s at 10 mm/s) the tool is near the middle.
        assert_eq!(c.pass, 2, "{c:?}");
        assert!((c.lateral_y_m - 0.01).abs() < 1e-6, "{c:?}");
        assert!((0.02..0.04).contains(&c.lateral_x_m), "{c:?}");
        assert!(t.contains('◆') && t.contains("▸    2"), "{t}");
        // The task key is listed in the footer and the help.
        assert!(t.contains(" t  task"), "{t}");
        insta::assert_snapshot!(format!("run_task_{w}x{h}"), screen(&r, w, h));
    }
}

#[test]
fn the_help_of_a_task_run_lists_the_task_key() {
    let (_tmp, log) = task_fixture();
    let mut r = Review::open_file(&log).unwrap();
    let t = keys(&mut r, "?\n", 80, 24);
    assert!(t.contains("the task: path map and passes"), "{t}");
}

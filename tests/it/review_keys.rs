//! The review's keys, driven by key scripts through the session's off-screen loop (the
//! console's mechanism), against values known from the runs: paper S1 has 4000 periods
//! of 5 ms and its first contact at 0.375 s (period 75).

use crate::common_review;

use std::path::Path;
use std::process::Command;

use common_review::{hand_task_log, keys, logged_run, MINUTE_NS, START_NS};
use saac_console::cycle::{ControllerKind, Cycle, Phase, TaskState};
use saac_console::ui::review::{Review, Screen};

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn fixture(dir: &Path) {
    logged_run(dir, "s1-saac.mcap", "paper-s1", None, &[], START_NS);
    logged_run(
        dir,
        "s1-aac.mcap",
        "paper-s1",
        Some(ControllerKind::Aac),
        &[],
        START_NS + MINUTE_NS,
    );
    logged_run(
        dir,
        "s4-switch.mcap",
        "paper-s4",
        Some(ControllerKind::Aac),
        &["10:saac"],
        START_NS + 2 * MINUTE_NS,
    );
}

/// Where each file's row is on the screen, top to bottom.
fn order(screen: &str) -> Vec<&'static str> {
    let mut rows: Vec<(usize, &'static str)> = ["s1-saac", "s1-aac", "s4-switch"]
        .into_iter()
        .filter_map(|n| screen.find(&format!("{n}.mcap")).map(|at| (at, n)))
        .collect();
    rows.sort();
    rows.into_iter().map(|(_, n)| n).collect()
}

#[test]
fn sort_keys_cycle_and_reverse() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let mut r = Review::open_dir(tmp.path()).unwrap();
    // Wide enough for the file column. Newest first.
    assert_eq!(
        order(&keys(&mut r, "", 160, 20)),
        ["s4-switch", "s1-aac", "s1-saac"]
    );
    // s: profile, duration, MSE (smallest first): S1-SAAC 4.1e-9 < S1-AAC 2.7e-8 < S4.
    let t = keys(&mut r, "s\ns\ns\n", 160, 20);
    assert!(t.contains("sorted by MSE ▲"), "{t}");
    assert_eq!(order(&t), ["s1-saac", "s1-aac", "s4-switch"]);
    let t = keys(&mut r, "r\n", 160, 20);
    assert_eq!(order(&t), ["s4-switch", "s1-aac", "s1-saac"]);
    // The selection stays on its log: S4 was selected at the start and still is.
    let t = keys(&mut r, "enter\n", 160, 20);
    assert!(t.contains("s4-switch.mcap │ paper-s4"), "{t}");
}

fn s1(dir: &Path) -> Review {
    let path = logged_run(dir, "s1.mcap", "paper-s1", None, &[], START_NS);
    let mut r = Review::open_file(&path).unwrap();
    r.wait_loaded();
    r
}

#[test]
fn the_cursor_scrubs_pages_and_zooms() {
    let tmp = tempfile::tempdir().unwrap();
    let mut r = s1(tmp.path());
    assert_eq!((r.screen(), r.cursor()), (Screen::Run, Some(0)));
    let w = r.window().unwrap();
    assert_eq!((w.t0_s, w.t1_s), (0.0, 19.995), "the whole run");
    keys(&mut r, "end\n", 80, 24);
    assert_eq!(r.cursor(), Some(3999));
    keys(&mut r, "home\n", 80, 24);
    assert_eq!(r.cursor(), Some(0));
    // 1 % of 19.995 s is 0.19995 s: the nearest period is 40 (0.200 s).
    keys(&mut r, "right\n", 80, 24);
    assert_eq!(r.cursor(), Some(40));
    keys(&mut r, "shift-right\n", 80, 24);
    assert_eq!(r.cursor(), Some(41));
    keys(&mut r, "shift-left\nshift-left\n", 80, 24);
    assert_eq!(r.cursor(), Some(39));
    // + : the next round span, 10 s, with the cursor (0.195 s) where it was on screen.
    keys(&mut r, "+\n", 80, 24);
    let w = r.window().unwrap();
    let t0 = 0.195 * (1.0 - 10.0 / 19.995);
    assert!(
        (w.span_s() - 10.0).abs() < 1e-9 && (w.t0_s - t0).abs() < 1e-9,
        "{w:?}"
    );
    // A page: the cursor 10 s on, the window too but not past the run's end.
    keys(&mut r, "pgdn\n", 80, 24);
    let w = r.window().unwrap();
    assert!((w.t0_s - 9.995).abs() < 1e-9, "{w:?}");
    assert_eq!(r.cursor(), Some(39 + 2000));
    keys(&mut r, "pgup\n", 80, 24);
    assert_eq!(r.cursor(), Some(39));
    // - back out to the whole run, and 0 from anywhere.
    keys(&mut r, "+\n+\n+\n0\n", 80, 24);
    assert_eq!(r.window().unwrap().span_s(), 19.995);
    // At the whole run a page goes to the end.
    keys(&mut r, "pgdn\n", 80, 24);
    assert_eq!(r.cursor(), Some(3999));
}

#[test]
fn events_and_segments_jump_the_cursor() {
    let tmp = tempfile::tempdir().unwrap();
    let mut r = s1(tmp.path());
    // Events: run started, phase free → contact (0.375 s), …
    let t = keys(&mut r, "tab\ndown\nenter\n", 80, 24);
    assert_eq!(r.cursor(), Some(75), "{t}");
    assert!(t.contains("phase free -> contact"), "{t}");
    // Segments (one: S1 never switches): Enter shows it whole, the cursor at its contact.
    keys(&mut r, "end\n+\n+\ntab\nenter\n", 80, 24);
    assert_eq!(r.cursor(), Some(75));
    let w = r.window().unwrap();
    assert_eq!((w.t0_s, w.t1_s), (0.0, 19.995));
    // Up/down stop at the ends of the lists.
    keys(&mut r, "up\nup\ndown\ndown\nenter\n", 80, 24);
    assert_eq!(r.cursor(), Some(75));
}

#[test]
fn marks_and_compare() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let mut r = Review::open_dir(tmp.path()).unwrap();
    let t = keys(&mut r, "C\n", 80, 24);
    assert_eq!(r.screen(), Screen::List);
    assert!(t.contains("mark two runs or segments first"), "{t}");
    // Three marks: the first goes; B is S1-SAAC, A is S1-AAC.
    let t = keys(&mut r, "c\ndown\nc\ndown\nc\nC\n", 80, 24);
    assert_eq!(r.screen(), Screen::Compare, "{t}");
    assert!(t.contains("A s1-aac.mcap vs B s1-saac.mcap"), "{t}");
    // Zoom and pan act; q goes back to the list with the marks kept.
    keys(&mut r, "+\nleft\nright\n0\n", 80, 24);
    let t = keys(&mut r, "q\n", 80, 24);
    assert_eq!(r.screen(), Screen::List);
    assert!(t.contains(" A ") || t.contains("A "), "{t}");
    // Unmark by marking again.
    let t = keys(&mut r, "c\n", 80, 24);
    assert!(t.contains("unmarked"), "{t}");
    // q on the list quits.
    keys(&mut r, "q\n", 80, 24);
    assert!(r.wants_quit());
}

#[test]
fn saac_review_runs_a_key_script_off_screen() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let script = tmp.path().join("open.keys");
    std::fs::write(&script, "# the newest log, its end\nenter\nend\n").unwrap();
    let out = Command::new(BIN)
        .arg("review")
        .arg(tmp.path())
        .arg("--keys")
        .arg(&script)
        .args(["--offscreen", "80x24"])
        .output()
        .unwrap();
    let screen = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(screen.lines().count(), 24, "{screen}");
    assert!(
        screen.contains("s4-switch.mcap │ paper-s4 │ sim │ aac→saac"),
        "{screen}"
    );
    assert!(screen.contains("t      19.995 n        3999"), "{screen}");

    // Scripts of the live console that wait for a phase make no sense here.
    std::fs::write(&script, "until=tracking\n").unwrap();
    let out = Command::new(BIN)
        .arg("review")
        .arg(tmp.path())
        .arg("--keys")
        .arg(&script)
        .args(["--offscreen", "80x24"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("until= waits for a phase"));
    // No terminal, no off-screen: refused with the way out.
    let out = Command::new(BIN).arg("review").arg(tmp.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs a terminal"));
}

#[test]
fn the_task_key_selects_and_shows_a_pass() {
    // Two passes of 2 s (400 periods each) along a 40 mm line, no task record.
    let cycles: Vec<Cycle> = (0..800)
        .map(|i| Cycle {
            n: i,
            t_s: i as f64 * 0.005,
            task: TaskState::Running,
            pass: 1 + (i / 400) as u32,
            phase: Phase::Tracking,
            lateral_x_m: i as f64 * 0.00005,
            f_d_n: 10.0,
            f_e_n: 9.8,
            ..Cycle::default()
        })
        .collect();
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("passes.mcap");
    hand_task_log(&log, None, &cycles);
    let mut r = Review::open_file(&log).unwrap();
    // At 80×24 the task replaces the signals and the segments.
    let t = keys(&mut r, "t\n", 80, 24);
    assert!(
        t.contains("task: logged positions") && t.contains(" passes "),
        "{t}"
    );
    assert!(!t.contains("cursor (N") && !t.contains("segments"), "{t}");
    // ↓ Enter: pass 2 whole (its periods from 2 s to 3.995 s), the cursor at its first.
    keys(&mut r, "down\nenter\n", 80, 24);
    assert_eq!(r.cursor(), Some(400));
    let w = r.window().unwrap();
    assert!(
        (w.t0_s - 2.0).abs() < 1e-9 && (w.t1_s - 3.995).abs() < 1e-9,
        "{w:?}"
    );
    // ↑ Enter: pass 1; t again: the signals and segments are back.
    keys(&mut r, "up\nenter\n", 80, 24);
    assert_eq!(r.cursor(), Some(0));
    let t = keys(&mut r, "t\n", 80, 24);
    assert!(t.contains("cursor (N") && t.contains("segments"), "{t}");
}

/// The SVG's `<text>` contents.
fn svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("the export is XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

#[test]
fn e_exports_the_run_view_and_the_compare_as_svg_beside_the_log() {
    let tmp = tempfile::tempdir().unwrap();
    fixture(tmp.path());
    let mut r = Review::open_file(&tmp.path().join("s1-saac.mcap")).unwrap();
    // The whole run (4000 periods of 5 ms: 0 to 19.995 s), the cursor moved 1 % in.
    let t = keys(&mut r, "right\ne\n", 120, 30);
    let first = tmp.path().join("s1-saac-0-19.995.svg");
    assert!(first.exists(), "{t}");
    assert!(
        t.contains("exported") && t.contains("s1-saac-0-19.995.svg"),
        "{t}"
    );
    let texts = svg_texts(&first);
    let cursor = r.cursor().unwrap();
    let cursor_label = format!("cursor {:.3} s", cursor as f64 * 0.005);
    assert!(
        cursor > 0 && texts.contains(&cursor_label),
        "{cursor_label}: {texts:?}"
    );
    assert!(texts.iter().any(|x| x == "force, N") && texts.iter().any(|x| x == "position, m"));
    assert!(texts.iter().any(|x| x == "paper-s1 — saac"), "{texts:?}");
    // Again: a new name, the first file kept as it was.
    let before = std::fs::read(&first).unwrap();
    let t = keys(&mut r, "e\n", 120, 30);
    assert!(tmp.path().join("s1-saac-0-19.995-2.svg").exists(), "{t}");
    assert_eq!(std::fs::read(&first).unwrap(), before);
    // The help lists the key.
    let t = keys(&mut r, "?\n", 120, 40);
    assert!(t.contains("write this view as SVG"), "{t}");
    keys(&mut r, "?\n", 120, 30);

    // A compare of S1 AAC and SAAC: both whole, t = 0 at each contact (0.375 s for SAAC).
    let mut r = Review::open_dir(tmp.path()).unwrap();
    let t = keys(&mut r, "down\nc\ndown\nc\nC\ne\n", 120, 30);
    assert_eq!(r.screen(), Screen::Compare, "{t}");
    let made: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.contains("-vs-"))
        .collect();
    assert_eq!(made.len(), 1, "{made:?}");
    assert!(
        made[0].starts_with("s1-aac-vs-s1-saac-m") && made[0].ends_with(".svg"),
        "{made:?}"
    );
    assert!(t.contains("exported"), "{t}");
    let texts = svg_texts(&tmp.path().join(&made[0]));
    for want in [
        "f_e · s1-aac.mcap (aac)",
        "f_e · s1-saac.mcap (saac)",
        "time from contact, s",
    ] {
        assert!(texts.iter().any(|x| x == want), "{want}: {texts:?}");
    }
}

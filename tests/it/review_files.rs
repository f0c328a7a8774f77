//! The log browser's list and the exports, on real runs and on bad files.

use crate::common_review;

use std::path::Path;
use std::process::Command;

use saac_console::cycle::{Cycle, Phase, TaskState};
use saac_console::ui::review::Review;

use saac_console::review::catalog::{self, SortKey, Status};

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn run(dir: &Path, profile: &str, extra: &[&str]) -> std::path::PathBuf {
    let log = dir.join(format!("{profile}-{}.mcap", extra.len()));
    let prof = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("profiles")
        .join(format!("{profile}.toml"));
    let out = Command::new(BIN)
        .args(["run", "--headless", "--report", "json", "--profile"])
        .arg(prof)
        .arg("--log")
        .arg(&log)
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    log
}

#[test]
fn the_list_reads_summaries_and_names_every_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s1 = run(d, "paper-s1", &[]);
    let s4 = run(d, "paper-s4", &["--controller", "aac", "--switch", "10:saac"]);
    // A killed run: the first 60 % of a log, as SIGKILL would leave it.
    let bytes = std::fs::read(&s1).unwrap();
    std::fs::write(
        d.join("20261212T100000Z-paper-s1-saac.mcap"),
        &bytes[..bytes.len() * 6 / 10],
    )
    .unwrap();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    std::fs::write(
        d.join("noise.mcap"),
        (0..5000u32).map(|i| (i * 7919 % 251) as u8).collect::<Vec<_>>(),
    )
    .unwrap();
    common_review::foreign_mcap(&d.join("foreign.mcap"));
    std::fs::write(d.join("notes.txt"), b"not a log").unwrap();

    let entries = catalog::scan(d).unwrap();
    assert_eq!(entries.len(), 6, "only .mcap files are listed");
    let by = |name: &str| {
        entries
            .iter()
            .find(|e| e.path.file_name().unwrap() == name)
            .unwrap()
    };

    let a = by(s1.file_name().unwrap().to_str().unwrap());
    assert_eq!(a.status, Status::Complete);
    assert_eq!(a.profile.as_deref(), Some("paper-s1"));
    assert_eq!(a.backend.as_deref(), Some("sim"));
    assert_eq!(a.duration_s, Some(20.0));
    assert_eq!(a.controllers, vec!["saac"]);
    // The paper-S1 figures of this code (README): contact 0.375 s, settling 1.5 s.
    assert_eq!(a.t_contact_s, Some(0.375));
    assert!((a.t_settle_s.unwrap() - 1.5).abs() < 1e-9);
    assert!(a.faults.is_empty());

    let b = by(s4.file_name().unwrap().to_str().unwrap());
    assert_eq!(b.controllers, vec!["aac", "saac"]);
    assert!(b.mse_n2.unwrap() > 0.0);

    let k = by("20261212T100000Z-paper-s1-saac.mcap");
    assert_eq!(k.status, Status::Incomplete);
    assert_eq!(k.profile.as_deref(), Some("paper-s1"), "from the file name");
    for (name, why) in [
        ("empty.mcap", "empty"),
        ("noise.mcap", "not an MCAP"),
        ("foreign.mcap", "not a saac log"),
    ] {
        match &by(name).status {
            Status::Unreadable(reason) => assert!(reason.contains(why), "{name}: {reason}"),
            other => panic!("{name}: {other:?}"),
        }
    }

    let mut sorted = entries.clone();
    catalog::sort(&mut sorted, SortKey::Mse, false);
    assert_eq!(sorted[0].path, s1, "S1 has the smallest MSE");
    assert!(sorted[5].mse_n2.is_none(), "entries without the key go last");
    catalog::sort(&mut sorted, SortKey::Profile, false);
    assert!(sorted.windows(2).all(|w| w[0].profile <= w[1].profile));
}

#[test]
fn report_exports_csv_and_markdown_with_segments() {
    let dir = tempfile::tempdir().unwrap();
    let log = run(
        dir.path(),
        "paper-s4",
        &["--controller", "aac", "--switch", "10:saac"],
    );
    let csv = dir.path().join("out.csv");
    let out = Command::new(BIN)
        .arg("report")
        .arg(&log)
        .arg("--markdown")
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = String::from_utf8(out.stdout).unwrap();
    assert!(md.starts_with("# Run report: paper-s4"));
    let rows: Vec<_> = md
        .lines()
        .filter(|l| l.starts_with("| 1 |") || l.starts_with("| 2 |"))
        .collect();
    assert_eq!(rows.len(), 2, "{md}");
    assert!(
        rows[0].contains("| aac | 0.000 | 9.995 |") && rows[1].contains("| saac | 10.000 | 19.995 |"),
        "{rows:?}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 4001, "a header and one row per period");
    let last: Vec<_> = text.lines().last().unwrap().split(',').collect();
    assert_eq!((last[0], last[1], last[17]), ("3999", "19.995", "saac"));
}

#[test]
fn report_on_bad_files_says_one_line_and_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    std::fs::write(d.join("text.mcap"), b"hello, this is not MCAP at all").unwrap();
    common_review::foreign_mcap(&d.join("foreign.mcap"));
    for (name, why) in [
        ("empty.mcap", "empty"),
        ("text.mcap", "not an MCAP"),
        ("foreign.mcap", "not a saac log"),
        ("missing.mcap", "No such file"),
    ] {
        common_review::fails_in_one_line("report", &d.join(name), why);
    }
}

/// 4 s along a 40 mm line at y = 5 mm, pressing (pass 1), the force 1 N short of 10 N
/// for the first half and on it for the second.
fn pressing_along_a_line() -> Vec<Cycle> {
    (0..800)
        .map(|i| Cycle {
            n: i,
            t_s: i as f64 * 0.005,
            task: TaskState::Running,
            pass: 1,
            phase: Phase::Tracking,
            lateral_x_m: i as f64 * 0.00005,
            lateral_y_m: 0.005,
            f_d_n: 10.0,
            f_e_n: if i < 400 { 9.0 } else { 10.0 },
            ..Cycle::default()
        })
        .collect()
}

#[test]
fn a_task_record_that_does_not_parse_opens_without_the_path() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("bad-task.mcap");
    common_review::hand_task_log(&log, Some("[path]\nkind = 7 ]]"), &pressing_along_a_line());
    let mut r = Review::open_file(&log).unwrap();
    for (w, h) in [(80, 24), (160, 48)] {
        let t = common_review::keys(&mut r, "t\n", w, h);
        assert!(t.contains("task: record does not parse"), "{t}");
        // No strokes (`·`), but the error where the tool pressed: 1 N, near a 0.5 N band
        // (▓), on the first half, in band (▒) on the second.
        assert!(
            !t.contains('·') && t.contains("▓▓▓▓▓") && t.contains("▒▒▒▒▒"),
            "{t}"
        );
        // One pass of 4 s, mean |e_f| 0.5 N, max 1 N.
        assert!(t.contains("0.00    4.00       0.5000      1.0000"), "{t}");
        common_review::keys(&mut r, "t\n", w, h);
    }
}

#[test]
fn without_a_task_record_the_map_is_drawn_from_the_logged_positions() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("no-task.mcap");
    common_review::hand_task_log(&log, None, &pressing_along_a_line());
    let mut r = Review::open_file(&log).unwrap();
    let t = common_review::keys(&mut r, "t\n", 80, 24);
    assert!(t.contains("task: logged positions"), "{t}");
    assert!(t.contains("▓▓▓▒▒▒") && t.contains('◆'), "{t}");
    // Any size draws, the task focused or not.
    for (w, h) in [(1, 1), (20, 6), (119, 30), (120, 14), (250, 70)] {
        common_review::keys(&mut r, "t\n", w, h);
    }
    // A plain run keeps its screen: no task key, and t only says so.
    let plain = tmp.path().join("plain.mcap");
    let flat: Vec<Cycle> = pressing_along_a_line()
        .into_iter()
        .map(|c| Cycle {
            task: TaskState::None,
            pass: 0,
            ..c
        })
        .collect();
    common_review::hand_task_log(&plain, None, &flat);
    let mut r = Review::open_file(&plain).unwrap();
    let t = common_review::keys(&mut r, "t\n", 80, 24);
    assert!(
        t.contains("this run has no polishing task") && !t.contains(" t  task"),
        "{t}"
    );
}

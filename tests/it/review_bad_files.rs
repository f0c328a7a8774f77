//! Bad files through the review's open path (the one `saac review FILE` and Enter in the
//! list take): truncated at several offsets, bytes flipped, empty, not MCAP, an MCAP of
//! another program, a folder, no permission, an older and a newer schema. None panics;
//! one that cannot be opened gets one line saying why; a damaged one opens with what it
//! holds and says how much was recovered. Expected counts come from the mcap crate's
//! own index of the intact file, not from our reader.

use crate::common_review;

use std::path::{Path, PathBuf};

use common_review::{
    early_schema_cycles, foreign_mcap, hand_written_log, logged_run, screen, text, START_NS,
};
use saac_console::log::schema::CYCLE_TOPIC;
use saac_console::ui::review::{Review, Screen};

/// Opens `path` as Enter does, waits for the load, and returns the review and its screen.
fn open(path: &Path) -> (Review, String) {
    let mut r = Review::open_file(path).unwrap();
    r.wait_loaded();
    let t = text(&screen(&r, 80, 24));
    (r, t)
}

/// The file cannot be opened: the list stays, with one line naming the file and `why`.
fn refused(path: &Path, why: &str) {
    let (r, t) = open(path);
    let name = path.file_name().unwrap().to_str().unwrap();
    assert_eq!(r.screen(), Screen::List, "{name}: {t}");
    let m = r.message().unwrap_or_else(|| panic!("{name}: no message: {t}"));
    assert_eq!(m.lines().count(), 1, "{m}");
    assert!(m.starts_with(name) && m.contains(why), "{name}: {m}");
    // It is on the screen, on the line above the keys.
    let rows: Vec<&str> = t.lines().collect();
    assert!(rows[22].starts_with(&format!(" {name}: ")), "{t}");
    assert!(!t.contains("panicked"));
}

/// Cycle messages of the intact file's chunks that end at or before `cut`, by mcap's
/// index; with the index of the chunk holding `at`, those before it.
fn periods_in_chunks(log: &Path, keep: impl Fn(u64, u64) -> bool) -> usize {
    let bytes = std::fs::read(log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .filter(|c| keep(c.chunk_start_offset, c.chunk_start_offset + c.chunk_length))
        .map(|c| {
            summary
                .stream_chunk(&bytes, c)
                .unwrap()
                .filter(|m| m.as_ref().unwrap().channel.topic == CYCLE_TOPIC)
                .count()
        })
        .sum()
}

fn chunk_spans(log: &Path) -> Vec<(u64, u64)> {
    let bytes = std::fs::read(log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .map(|c| (c.chunk_start_offset, c.chunk_start_offset + c.chunk_length))
        .collect()
}

fn s1(dir: &Path) -> PathBuf {
    logged_run(dir, "s1.mcap", "paper-s1", None, &[], START_NS)
}

#[test]
fn a_truncated_log_opens_with_what_it_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let log = s1(tmp.path());
    let bytes = std::fs::read(&log).unwrap();
    let len = bytes.len();
    let spans = chunk_spans(&log);
    assert!(spans.len() >= 3, "the test wants several chunks: {spans:?}");
    // Cut after 10 %, 50 %, 90 % of the file, one byte short, and in the end magic.
    let mut opened = 0;
    for cut in [len / 10, len / 2, len * 9 / 10, len - 1, len - 4] {
        let path = tmp.path().join(format!("cut-{cut}.mcap"));
        std::fs::write(&path, &bytes[..cut]).unwrap();
        let expected = periods_in_chunks(&log, |_, end| end <= cut as u64);
        let (r, t) = open(&path);
        if expected == 0 {
            // Before the first periods' chunk ends there is nothing to show: one line.
            assert_eq!(r.screen(), Screen::List, "{cut}: {t}");
            let m = r.message().unwrap();
            assert!(m.contains("no periods to show: truncated at byte"), "{cut}: {m}");
            continue;
        }
        assert_eq!(r.screen(), Screen::Run, "{cut}: {t}");
        assert_eq!(r.loaded_periods(), expected, "cut at {cut} of {len}");
        opened += 1;
        let header: &str = t.lines().nth(1).unwrap();
        assert!(header.contains("recovered:"), "{cut}: {t}");
        // The note, whole, says how much.
        let big = text(&screen(&r, 240, 30));
        assert!(
            big.contains(&format!("recovered {expected} periods")),
            "{cut}: {big}"
        );
    }
    assert!(opened >= 3, "most cuts leave periods to show");
}

#[test]
fn flipped_bytes_cost_the_chunk_they_hit() {
    let tmp = tempfile::tempdir().unwrap();
    let log = s1(tmp.path());
    let bytes = std::fs::read(&log).unwrap();
    let spans = chunk_spans(&log);
    let mut opened = 0;
    for (k, (start, end)) in spans.iter().enumerate().take(4) {
        // A byte in the middle of chunk k's compressed records.
        let at = (start + end) / 2;
        let mut bad = bytes.clone();
        bad[at as usize] ^= 0x5a;
        let path = tmp.path().join(format!("flip-{k}.mcap"));
        std::fs::write(&path, &bad).unwrap();
        let expected = periods_in_chunks(&log, |s, _| s < *start);
        let (r, t) = open(&path);
        if expected == 0 {
            // The preamble's chunk (schemas, channels) or the first periods' chunk.
            assert_eq!(r.screen(), Screen::List, "{k}: {t}");
            assert!(r.message().unwrap().contains("damaged"), "{k}: {t}");
            continue;
        }
        assert_eq!(r.screen(), Screen::Run, "{k}: {t}");
        assert_eq!(r.loaded_periods(), expected, "flip in chunk {k}");
        opened += 1;
        assert!(t.contains("recovered: damaged at byte"), "{k}: {t}");
    }
    assert!(
        opened >= 2,
        "flips past the first periods' chunk leave periods to show"
    );
    // The magic: not MCAP any more.
    let mut bad = bytes.clone();
    bad[2] ^= 0xff;
    let path = tmp.path().join("flip-magic.mcap");
    std::fs::write(&path, &bad).unwrap();
    refused(&path, "not an MCAP file");
    // A byte of the summary: every period is there; the note says what is wrong.
    let mut bad = bytes.clone();
    let at = bad.len() - 40;
    bad[at] ^= 0x5a;
    let path = tmp.path().join("flip-summary.mcap");
    std::fs::write(&path, &bad).unwrap();
    let (r, t) = open(&path);
    assert_eq!(r.screen(), Screen::Run, "{t}");
    assert_eq!(r.loaded_periods(), 4000);
    assert!(t.contains("recovered:"), "{t}");
}

#[test]
fn files_that_are_not_saac_logs_get_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    refused(&d.join("empty.mcap"), "empty or too short for MCAP");
    std::fs::write(d.join("notes.mcap"), b"hello, this is not MCAP at all").unwrap();
    refused(&d.join("notes.mcap"), "not an MCAP file");
    foreign_mcap(&d.join("camera.mcap"));
    refused(&d.join("camera.mcap"), "not a saac log: no /saac/cycle channel");
    // Another program's log, cut short: no summary to tell, the reader finds out.
    let bytes = std::fs::read(d.join("camera.mcap")).unwrap();
    std::fs::write(d.join("camera-cut.mcap"), &bytes[..bytes.len() - 30]).unwrap();
    refused(&d.join("camera-cut.mcap"), "no /saac/cycle channel");
    std::fs::create_dir(d.join("folder.mcap")).unwrap();
    refused(&d.join("folder.mcap"), "a folder, not a log file");
    refused(&d.join("missing.mcap"), "No such file");
}

#[test]
fn a_log_without_read_permission_gets_one_line() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let log = s1(tmp.path());
    std::fs::set_permissions(&log, std::fs::Permissions::from_mode(0o000)).unwrap();
    if std::fs::File::open(&log).is_ok() {
        eprintln!("skipped: this user reads files without permission (root)");
        return;
    }
    refused(&log, "Permission denied");
}

#[test]
fn an_early_schema_1_log_opens_with_the_missing_fields_as_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("early.mcap");
    hand_written_log(&path, "1", &early_schema_cycles(400));
    let (mut r, t) = open(&path);
    assert_eq!(r.screen(), Screen::Run, "{t}");
    assert_eq!(r.loaded_periods(), 400);
    assert!(!t.contains("recovered"), "a sound file: {t}");
    let t = common_review::keys(&mut r, "end\n", 80, 24);
    // The last period as written: f_e = 9.5 + 0.001 · 399; dropped counts read as 0.
    assert!(t.contains("9.899"), "{t}");
    assert!(t.contains("0/0"), "{t}");
}

#[test]
fn a_log_of_a_newer_schema_says_why_it_cannot_be_opened() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("future.mcap");
    hand_written_log(&path, "2", &early_schema_cycles(50));
    let why = "written by a newer saac-console (log schema 2; this one reads schema 1)";
    refused(&path, why);
    // The same without its summary: the reader says it, not the list.
    let bytes = std::fs::read(&path).unwrap();
    let cut = tmp.path().join("future-cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 30]).unwrap();
    refused(&cut, why);
    let odd = tmp.path().join("odd.mcap");
    hand_written_log(&odd, "banana", &early_schema_cycles(5));
    refused(&odd, "unknown log schema \"banana\"");
}

#[test]
fn saac_review_on_a_bad_file_prints_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("empty.mcap"), b"").unwrap();
    foreign_mcap(&d.join("camera.mcap"));
    for (name, why) in [
        ("empty.mcap", "empty"),
        ("camera.mcap", "not a saac log"),
        ("missing.mcap", "No such file"),
    ] {
        common_review::fails_in_one_line("review", &d.join(name), why);
    }
}

//! The writer puts a second's worth of periods on disk while it runs, so a killed run
//! loses at most that.

use crate::common_log as common;

use std::time::{Duration, Instant};

use common::*;
use saac_console::log::{read_log, LogWriter};

#[test]
fn periods_reach_the_disk_once_a_second_passes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("live.mcap");
    let cycles = synthetic_cycles(100);
    let mut w = LogWriter::create(&path, &sample_meta()).unwrap();
    let t0 = Instant::now();
    for (i, c) in cycles[..50].iter().enumerate() {
        w.write_cycle(c, cycle_time_ns(i)).unwrap();
    }
    // Under a second: nothing flushed, and the 50 periods (about 20 KiB, inside the
    // writer's 64 KiB buffer and zstd's window) are not on disk yet.
    assert!(!w.maybe_flush_at(t0).unwrap());
    let before = read_log(&path, true).unwrap();
    assert_eq!(before.cycles.len(), 0);
    assert!(!before.complete);

    let t1 = t0 + Duration::from_millis(1500);
    assert!(w.maybe_flush_at(t1).unwrap());
    // Read while the writer is still open, as after a kill.
    let live = read_log(&path, true).unwrap();
    assert_eq!(live.cycles.len(), 50);
    assert_prefix(&live.cycles, &cycles);
    assert!(!live.complete);
    assert!(live.recovered_note.unwrap().contains("truncated"));
    assert!(read_log(&path, false).is_err());
    assert_eq!(w.bytes_written(), std::fs::metadata(&path).unwrap().len());

    for (i, c) in cycles.iter().enumerate().skip(50) {
        w.write_cycle(c, cycle_time_ns(i)).unwrap();
    }
    // The interval counts from the last flush, not from the start.
    assert!(!w.maybe_flush_at(t1 + Duration::from_millis(999)).unwrap());
    assert!(w.maybe_flush_at(t1 + Duration::from_millis(1000)).unwrap());
    assert_eq!(read_log(&path, true).unwrap().cycles.len(), 100);
    let size_live = w.bytes_written();

    w.finish().unwrap();
    let done = read_log(&path, false).unwrap();
    assert!(done.complete);
    assert_eq!(done.cycles.len(), 100);
    assert!(std::fs::metadata(&path).unwrap().len() > size_live);
}

#[test]
fn a_flush_with_nothing_new_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("idle.mcap");
    let mut w = LogWriter::create(&path, &sample_meta()).unwrap();
    let size = w.bytes_written();
    assert!(size > 0);
    w.flush().unwrap();
    w.flush().unwrap();
    assert_eq!(w.bytes_written(), size);
    assert_eq!(std::fs::metadata(&path).unwrap().len(), size);
    // The preamble alone is already a readable (if unfinished) log.
    let log = read_log(&path, true).unwrap();
    assert_eq!(log.meta, Some(sample_meta()));
    assert!(log.cycles.is_empty());
}

//! `read_log_parallel` gives exactly what the sequential `read_log` gives: for sound logs
//! of many chunks (a channel added mid-run too), and for cut or corrupt ones, where it
//! falls back to the sequential reader's recovery and errors.

use crate::common_log as common;

use std::path::Path;

use common::*;
use saac_console::backend::LoggedFrame;
use saac_console::can_frame::CanFrame;
use saac_console::log::{parallel, read_log, read_log_parallel, LogContents};

fn same(got: &LogContents, want: &LogContents) {
    assert_eq!(got.cycles.len(), want.cycles.len());
    for (g, w) in got.cycles.iter().zip(&want.cycles) {
        assert_same_cycle(g, w);
    }
    assert_eq!(got.cycle_log_times_ns, want.cycle_log_times_ns);
    assert_eq!(got.events, want.events);
    assert_eq!(got.can_frames, want.can_frames);
    assert_eq!(got.meta, want.meta);
    assert_eq!(got.complete, want.complete);
    assert_eq!(got.recovered_note, want.recovered_note);
    assert_eq!(got.report_json, want.report_json);
}

/// 2000 periods in chunks of 50, with events; CAN channels added after 700 periods and a
/// frame a period from then on, so that later chunks use a channel the first lacks.
fn write_log(path: &Path) {
    let cycles = synthetic_cycles(2000);
    let mut w = write_run(path, &cycles[..700], &synthetic_events(), 50);
    w.add_can_channels().unwrap();
    for (i, c) in cycles.iter().enumerate().skip(700) {
        w.write_cycle(c, cycle_time_ns(i)).unwrap();
        let frame = LoggedFrame {
            rx: i % 2 == 0,
            frame: CanFrame::new(0x181 + (i % 4) as u16, &[i as u8, 1, 2]).unwrap(),
            t_us: i as u64 * 5000,
        };
        w.write_frame(&frame, cycle_time_ns(i)).unwrap();
        if (i + 1) % 50 == 0 {
            w.flush().unwrap();
        }
    }
    w.finish().unwrap();
}

#[test]
fn a_sound_log_of_many_chunks_reads_the_same_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_log(&path);
    let chunks = mcap::Summary::read(&std::fs::read(&path).unwrap())
        .unwrap()
        .unwrap()
        .chunk_indexes
        .len();
    assert!(chunks >= 40, "{chunks} chunks");
    // The parallel path itself read it, not the fallback.
    same(
        &parallel::read_sound(&path).unwrap(),
        &read_log(&path, false).unwrap(),
    );
    for tolerant in [false, true] {
        let want = read_log(&path, tolerant).unwrap();
        let got = read_log_parallel(&path, tolerant).unwrap();
        assert_eq!(got.cycles.len(), 2000);
        assert_eq!(got.can_frames.len(), 1300);
        assert!(got.complete && got.recovered_note.is_none());
        same(&got, &want);
    }
}

#[test]
fn a_cut_or_corrupt_log_gets_the_sequential_readers_answer() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_log(&path);
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mid = &summary.chunk_indexes[summary.chunk_indexes.len() / 2];

    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..mid.chunk_start_offset as usize + 100]).unwrap();
    let mut corrupt = bytes.clone();
    corrupt[(mid.chunk_start_offset + mid.chunk_length / 2) as usize] ^= 0x55;
    let flipped = dir.path().join("corrupt.mcap");
    std::fs::write(&flipped, &corrupt).unwrap();

    for p in [&cut, &flipped] {
        let want = read_log(p, true).unwrap();
        let got = read_log_parallel(p, true).unwrap();
        assert!(
            !got.cycles.is_empty() && got.cycles.len() < 2000,
            "{}",
            got.cycles.len()
        );
        assert!(got.recovered_note.is_some());
        same(&got, &want);
        assert!(parallel::read_sound(p).is_none());
        // Strict: the same error, word for word.
        let want = read_log(p, false).err().unwrap().to_string();
        let got = read_log_parallel(p, false).err().unwrap().to_string();
        assert_eq!(got, want);
    }
}

//! Cut-off, corrupt and foreign files: errors or recovered prefixes, never a panic.

use crate::common_log as common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::*;
use saac_console::cycle::Cycle;
use saac_console::log::{read_log, LogError};
use saac_console::sim::rng::Rng;

struct Run {
    _dir: tempfile::TempDir,
    bytes: Vec<u8>,
    cycles: Vec<Cycle>,
}

/// A finished log with a chunk per `flush_every` periods.
fn run(periods: usize, flush_every: usize) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let cycles = synthetic_cycles(periods);
    write_run(&path, &cycles, &synthetic_events(), flush_every)
        .finish()
        .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    Run {
        _dir: dir,
        bytes,
        cycles,
    }
}

fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Byte offset just past the data of chunk `k` (from the mcap crate's own index), and
/// the log time of its last message.
fn chunk_end(bytes: &[u8], k: usize) -> (usize, u64) {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let c = &summary.chunk_indexes[k];
    (
        (c.chunk_start_offset + c.chunk_length) as usize,
        c.message_end_time,
    )
}

#[test]
fn a_truncated_file_reads_back_tolerantly_as_a_prefix() {
    let r = run(3000, 500);
    let len = r.bytes.len();
    let dir = tempfile::tempdir().unwrap();
    let mut last_count = 0;
    // From just past the preamble to one byte short of the end, in file order.
    let (after_preamble, _) = chunk_end(&r.bytes, 0);
    let mut cuts: Vec<usize> = (1..20)
        .map(|i| after_preamble + (len - after_preamble) * i / 20)
        .collect();
    cuts.extend([len - 1, len - 8, len - 30]);
    cuts.sort();
    for cut in cuts {
        let p = write_file(dir.path(), "cut.mcap", &r.bytes[..cut]);
        let strict = read_log(&p, false);
        assert!(
            matches!(strict, Err(LogError::Damaged { .. })),
            "cut at {cut}: {strict:?}"
        );

        let log = read_log(&p, true).unwrap();
        assert!(!log.complete, "cut at {cut}");
        let note = log.recovered_note.clone().unwrap();
        assert!(note.contains("truncated"), "cut at {cut}: {note}");
        assert!(
            note.contains(&format!("recovered {} periods", log.cycles.len())),
            "{note}"
        );
        assert_prefix(&log.cycles, &r.cycles);
        assert!(log.cycles.len() >= last_count, "cut at {cut} lost periods");
        last_count = log.cycles.len();
        assert_eq!(
            log.meta,
            Some(sample_meta()),
            "the preamble is whole at cut {cut}"
        );
    }
    // Cut inside the summary: every period survives.
    assert_eq!(last_count, 3000);
}

#[test]
fn a_cut_at_a_chunk_boundary_keeps_exactly_the_whole_chunks() {
    // 300 periods of these cycles (1.5 KiB each) stay under the 512 KiB chunk size, so
    // the flushes, not the size, cut the chunks.
    let r = run(2000, 300);
    let dir = tempfile::tempdir().unwrap();
    // Chunk 0 holds the schemas and channels; chunks 1.. hold 300 periods each.
    for k in 1..=3 {
        let (end, last_time) = chunk_end(&r.bytes, k);
        let expected = (0..r.cycles.len())
            .filter(|&i| cycle_time_ns(i) <= last_time)
            .count();
        assert_eq!(expected, 300 * k);
        let log = read_log(&write_file(dir.path(), "cut.mcap", &r.bytes[..end]), true).unwrap();
        assert_eq!(log.cycles.len(), expected, "chunk {k}");
        assert_prefix(&log.cycles, &r.cycles);
        // A cut one byte into the next chunk recovers the same.
        let log = read_log(&write_file(dir.path(), "cut.mcap", &r.bytes[..end + 1]), true).unwrap();
        assert_eq!(log.cycles.len(), expected, "chunk {k} + 1 byte");
    }
}

/// Where to flip: every byte of the preamble (header, definitions, metadata, attachment)
/// and of the file's tail (statistics, indexes, footer), every 4th of the chunks and every
/// 16th of the summary's repeated schemas (each read takes a millisecond or two).
fn flip_positions(bytes: &[u8]) -> Vec<usize> {
    let (preamble_end, _) = chunk_end(bytes, 0);
    let summary_start = mcap::read::footer(bytes).unwrap().summary_start as usize;
    let tail = bytes.len() - 400;
    (0..bytes.len())
        .filter(|&at| match at {
            _ if at < preamble_end + 1000 || at >= tail => true,
            _ if at < summary_start => at % 4 == 0,
            _ => at % 16 == 0,
        })
        .collect()
}

/// Flipped bytes: a strict read always fails; a tolerant read fails or keeps only periods
/// that are exactly as written.
#[test]
fn flipped_bytes_are_caught_and_never_panic() {
    let r = run(30, 10);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("flipped.mcap");
    let mut kept_all = 0;
    for at in flip_positions(&r.bytes) {
        let mut bytes = r.bytes.clone();
        bytes[at] ^= if at % 2 == 0 { 0xff } else { 0x01 };
        std::fs::write(&p, &bytes).unwrap();
        let strict = read_log(&p, false);
        assert!(strict.is_err(), "flip at {at} of {} went unnoticed", bytes.len());
        if let Ok(log) = read_log(&p, true) {
            assert!(log.recovered_note.is_some(), "flip at {at}: no note");
            assert!(!log.complete, "flip at {at}");
            let mut last = None;
            for c in &log.cycles {
                assert!(last < Some(c.n), "flip at {at}: periods out of order");
                assert_same_cycle(c, &r.cycles[c.n as usize]);
                last = Some(c.n);
            }
            kept_all += usize::from(log.cycles.len() == r.cycles.len());
        }
    }
    // Damage past the data (summary, footer) costs no period.
    assert!(kept_all > 100, "{kept_all}");
}

#[test]
fn empty_random_and_magic_only_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng::new(9);
    let random: Vec<u8> = (0..5000).map(|_| rng.next_u64() as u8).collect();
    let mut magic_then_noise = mcap::MAGIC.to_vec();
    magic_then_noise.extend(&random);
    let cases: [(&str, &[u8]); 5] = [
        ("empty", &[]),
        ("random", &random),
        ("short", &[0x89, b'M']),
        ("magic", mcap::MAGIC),
        ("magic_then_noise", &magic_then_noise),
    ];
    for (name, bytes) in cases {
        let p = write_file(dir.path(), name, bytes);
        for tolerant in [false, true] {
            let err = read_log(&p, tolerant).unwrap_err();
            let text = err.to_string();
            assert!(text.contains(name), "{name}: the error names the file: {text}");
            match name {
                "empty" => assert!(text.contains("empty"), "{text}"),
                "random" | "short" => assert!(text.contains("not an MCAP file"), "{text}"),
                _ => assert!(matches!(err, LogError::Damaged { .. }), "{name}: {text}"),
            }
        }
    }
    let missing = read_log(&dir.path().join("missing.mcap"), true).unwrap_err();
    assert!(matches!(missing, LogError::Io { .. }), "{missing}");
}

/// A sound MCAP written by something else.
fn foreign(path: &Path, topic: &str, schema: (&str, &str), encoding: &str, data: &[u8]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let schema_id = w.add_schema(schema.0, schema.1, b"{}").unwrap();
    let channel = w
        .add_channel(schema_id, topic, encoding, &BTreeMap::new())
        .unwrap();
    for seq in 0..10 {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: seq,
            log_time: u64::from(seq),
            publish_time: u64::from(seq),
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn an_mcap_from_another_program_is_not_a_saac_log() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("other.mcap");
    foreign(
        &other,
        "/imu",
        ("sensor.Imu", "jsonschema"),
        "json",
        br#"{"ax":1}"#,
    );
    let wrong_schema = dir.path().join("wrong_schema.mcap");
    foreign(
        &wrong_schema,
        "/saac/cycle",
        ("other.Cycle", "jsonschema"),
        "json",
        b"{}",
    );
    let wrong_encoding = dir.path().join("wrong_encoding.mcap");
    foreign(
        &wrong_encoding,
        "/saac/cycle",
        ("saac.Cycle", "jsonschema"),
        "cbor",
        b"{}",
    );
    for tolerant in [false, true] {
        let err = read_log(&other, tolerant).unwrap_err();
        assert!(matches!(err, LogError::NotSaac { .. }), "{err}");
        assert!(
            err.to_string().contains("not a saac log: no /saac/cycle channel"),
            "{err}"
        );
        for p in [&wrong_schema, &wrong_encoding] {
            let err = read_log(p, tolerant).unwrap_err();
            assert!(matches!(err, LogError::NotSaac { .. }), "{err}");
            assert!(err.to_string().contains("/saac/cycle has schema"), "{err}");
        }
    }
}

#[test]
fn a_saac_topic_with_bad_messages_is_an_error_or_a_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad_json.mcap");
    foreign(
        &p,
        "/saac/cycle",
        ("saac.Cycle", "jsonschema"),
        "json",
        br#"{"n": "three"}"#,
    );
    let err = read_log(&p, false).unwrap_err();
    assert!(
        err.to_string().contains("/saac/cycle message 0 does not decode"),
        "{err}"
    );
    let log = read_log(&p, true).unwrap();
    assert!(log.cycles.is_empty());
    assert!(log.recovered_note.unwrap().contains("does not decode"));
}

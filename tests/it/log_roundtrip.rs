//! A written log reads back exactly, and holds what Foxglove and other MCAP readers expect.

use crate::common_log as common;

use common::*;
use saac_console::log::writer::CHUNK_SIZE_BYTES;
use saac_console::log::{read_log, LogError, LogWriter};

const PERIODS: usize = 3000;

#[test]
fn cycles_events_and_metadata_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let cycles = synthetic_cycles(PERIODS);
    let events = synthetic_events();
    let written = write_run(&path, &cycles, &events, 700).finish().unwrap();
    assert_eq!(written, path);

    let log = read_log(&path, false).unwrap();
    assert!(log.complete);
    assert_eq!(log.recovered_note, None);
    assert_eq!(log.cycles.len(), PERIODS);
    assert_prefix(&log.cycles, &cycles);
    let times: Vec<u64> = (0..PERIODS).map(cycle_time_ns).collect();
    assert_eq!(log.cycle_log_times_ns, times);
    assert_eq!(log.meta, Some(sample_meta()));

    assert_eq!(log.events.len(), events.len());
    for (j, (got, want)) in log.events.iter().zip(&events).enumerate() {
        assert_eq!(got.name, want.name());
        assert_eq!(got.message, want.message());
        assert_eq!(got.level, want.level() as u8);
        let slot = event_slot(j, events.len(), PERIODS);
        assert_eq!(got.log_time_ns, cycle_time_ns(slot));
    }
    // Known values, independent of the formatting code.
    assert_eq!(
        (log.events[0].name.as_str(), log.events[0].level),
        ("run_started", 2)
    );
    assert_eq!(log.events[4].message, "fault force_limit,bad_force");
    assert_eq!(log.events[4].level, 4);
    // A latched limit fault means repeated hits and a hold: an error (a single hit is a LimitHit warning).
    assert_eq!(log.events[5].level, 4);
    assert_eq!(log.events[10].message, "mark pass 2 — \"edge\"");
    assert_eq!(log.events[12].name, "run_ended");
}

#[test]
fn non_finite_values_are_stored_as_strings() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let c = saac_console::cycle::Cycle {
        f_e_n: f64::NAN,
        x_m: f64::NEG_INFINITY,
        k_hat_n_per_m: f64::INFINITY,
        ..Default::default()
    };
    let mut w = LogWriter::create(&path, &sample_meta()).unwrap();
    w.write_cycle(&c, START_EPOCH_NS).unwrap();
    w.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let msg = summary
        .stream_chunk(&bytes, summary.chunk_indexes.last().unwrap())
        .unwrap()
        .map(|m| m.unwrap())
        .find(|m| m.channel.topic == "/saac/cycle")
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&msg.data).unwrap();
    assert_eq!(v["f_e_n"], "NaN");
    assert_eq!(v["x_m"], "-inf");
    assert_eq!(v["k_hat_n_per_m"], "inf");
    assert_eq!(v["phase"], "free");
    assert_eq!(v["controller"], "saac");
}

/// What other MCAP readers see, through the mcap crate's own summary reader.
#[test]
fn the_file_has_foxglove_schemas_channels_metadata_and_attachment() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_run(&path, &synthetic_cycles(100), &synthetic_events(), 0)
        .finish()
        .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();

    let mut topics: Vec<_> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (
                c.topic.clone(),
                c.message_encoding.clone(),
                s.name.clone(),
                s.encoding.clone(),
                c.metadata.get("schema_version").cloned(),
            )
        })
        .collect();
    topics.sort();
    let v1 = Some("1".to_string());
    assert_eq!(
        topics,
        vec![
            (
                "/saac/cycle".into(),
                "json".into(),
                "saac.Cycle".into(),
                "jsonschema".into(),
                v1.clone()
            ),
            (
                "/saac/event".into(),
                "json".into(),
                "foxglove.Log".into(),
                "jsonschema".into(),
                v1
            ),
        ]
    );
    for s in summary.schemas.values() {
        let schema: serde_json::Value = serde_json::from_slice(&s.data).unwrap();
        assert_eq!(schema["title"], s.name.as_str());
    }
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 100 + 13);

    let mut names = vec![];
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, index).unwrap();
        if m.name == "saac" {
            assert_eq!(m.metadata["backend"], "sim");
            assert_eq!(m.metadata["period_s"], "0.005");
            assert_eq!(m.metadata["start_epoch_ns"], START_EPOCH_NS.to_string());
            assert_eq!(m.metadata["schema_version"], "1");
        }
        if m.name == "profile" {
            assert_eq!(m.metadata["toml"], RESOLVED_TOML);
        }
        if m.name == "task" {
            assert_eq!(Some(&m.metadata["toml"]), sample_meta().task_toml.as_ref());
        }
        names.push(m.name);
    }
    names.sort();
    assert_eq!(names, ["profile", "saac", "task"]);

    assert_eq!(summary.attachment_indexes.len(), 1);
    let a = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).unwrap();
    assert_eq!(
        (a.name.as_str(), a.media_type.as_str()),
        ("flat.toml", "application/toml")
    );
    assert_eq!(&a.data[..], PROFILE_TEXT.as_bytes());
}

#[test]
fn chunks_stay_bounded_without_flushes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_run(&path, &synthetic_cycles(PERIODS), &[], 0)
        .finish()
        .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let sizes: Vec<u64> = summary
        .chunk_indexes
        .iter()
        .map(|c| c.uncompressed_size)
        .collect();
    // A cycle message is under 2 KiB (57 fields of random reals), so a chunk closes
    // within 2 KiB past the target.
    assert!(sizes.len() >= 3, "{sizes:?}");
    assert!(sizes.iter().all(|&s| s <= CHUNK_SIZE_BYTES + 2048), "{sizes:?}");
    assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    assert_eq!(read_log(&path, false).unwrap().cycles.len(), PERIODS);
}

#[test]
fn a_tolerant_read_of_a_sound_file_is_the_strict_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    write_run(&path, &synthetic_cycles(500), &synthetic_events(), 100)
        .finish()
        .unwrap();
    let (tolerant, strict) = (read_log(&path, true).unwrap(), read_log(&path, false).unwrap());
    // Field by field: the cycles hold NaN, which `==` never equals.
    assert_eq!(tolerant.cycles.len(), 500);
    assert_prefix(&tolerant.cycles, &strict.cycles);
    assert_eq!(tolerant.cycle_log_times_ns, strict.cycle_log_times_ns);
    assert_eq!(tolerant.events, strict.events);
    assert_eq!(tolerant.meta, strict.meta);
    assert_eq!((tolerant.complete, tolerant.recovered_note), (true, None));
}

#[test]
fn create_makes_parent_dirs_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("logs/2024/run.mcap");
    let w = LogWriter::create(&path, &sample_meta()).unwrap();
    assert_eq!(w.path(), path);
    w.finish().unwrap();
    let before = std::fs::read(&path).unwrap();
    match LogWriter::create(&path, &sample_meta()) {
        Err(LogError::Io { cause, .. }) => assert_eq!(cause.kind(), std::io::ErrorKind::AlreadyExists),
        other => panic!(
            "expected AlreadyExists, got {:?}",
            other.map(|w| w.path().to_path_buf())
        ),
    }
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let log = read_log(&path, false).unwrap();
    assert!(log.cycles.is_empty() && log.events.is_empty() && log.complete);
}

/// An hour at 5 ms. Ignored by default (slow in a debug build); run with
/// `cargo test --release --test it log_roundtrip:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn an_hour_of_periods_reads_back() {
    const HOUR: usize = 720_000;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hour.mcap");
    let cycles = synthetic_cycles(HOUR);
    let t = std::time::Instant::now();
    write_run(&path, &cycles, &synthetic_events(), 200)
        .finish()
        .unwrap();
    let written = t.elapsed();
    let t = std::time::Instant::now();
    let log = read_log(&path, false).unwrap();
    let read = t.elapsed();
    assert_eq!(log.cycles.len(), HOUR);
    assert_prefix(&log.cycles, &cycles);
    let mib = std::fs::metadata(&path).unwrap().len() as f64 / (1024.0 * 1024.0);
    eprintln!("{HOUR} periods: {mib:.1} MiB, written in {written:?}, read in {read:?}");
}

//! CPU per period of the MCAP log writer (issue 12 item 6), in alternating slices against a
//! bare loop, so that a machine shared with other builds shows as a ratio that holds still.
//!
//! The periods are those of a real 20 s S1 run (4,000 cycles, read back from its log). Each
//! slice writes them all to a new file: open, 4,000 periods, finish. Variants:
//! - `old`: the writer before this change: serde_json, zstd at mcap's default level (3),
//!   512 KiB chunks, on the writer's thread;
//! - `bare_mcap`: the same JSON written by the bare `mcap` crate, its defaults (the issue's
//!   reference, 1.6 µs; zstd may use worker threads: process CPU counts them);
//! - `fast_l3` / `serde_l1`: one change at a time (our encoder at the old level; zstd
//!   level 1 with serde_json);
//! - `fast_l-1`, `fast_l-4`, `fast_none`: our encoder with zstd's fast levels -1 and -4 (mcap
//!   takes a u32 level and casts it to zstd's i32: u32::MAX is -1) and uncompressed, for
//!   comparison;
//! - `writer`: `LogWriter` as it is, at fast pace (chunks close on size);
//! - `writer_rt`: `LogWriter` flushed every 200 periods, as a real-time run does each second;
//! - `encode_serde` / `encode_fast`: the JSON of a period alone, serde_json and ours;
//! - `bare`: fixed arithmetic, the yardstick.
//!
//! `cargo bench --features bench --bench log` (LOG_BENCH_ROUNDS=15).

use std::collections::BTreeMap;
use std::fs::File;
use std::hint::black_box;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions};
use saac_console::cycle::Cycle;
use saac_console::headless;
use saac_console::log::encode::CycleEncoder;
use saac_console::log::schema::{cycle_schema_text, CYCLE_SCHEMA_NAME, CYCLE_TOPIC};
use saac_console::log::{read_log, LogWriter, RunMeta};
use saac_console::pacer::Pace;
use saac_console::run_setup::{self, LogChoice, Options};

/// CPU time of the whole process (zstd worker threads included), seconds.
fn cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a pointer to a timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The periods and metadata of a real 20 s S1 run.
fn paper_run(dir: &Path) -> (Vec<Cycle>, Vec<u64>, RunMeta) {
    let log = dir.join("source.mcap");
    let opts = Options {
        profile_path: Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml"),
        controller: None,
        duration_s: None,
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![],
        window_s: None,
        task_path: None,
    };
    let (p, text) = run_setup::resolve_profile(&opts).expect("profile");
    headless::run(&opts, p, &text).expect("run");
    let back = read_log(&log, false).expect("read back");
    (back.cycles, back.cycle_log_times_ns, back.meta.expect("meta"))
}

/// The old path and the bare crate: serde_json (or, `fast`, our encoder) into an mcap
/// writer with `opts`.
fn write_bare(path: &Path, opts: WriteOptions, cycles: &[Cycle], times: &[u64], fast: bool) {
    let file = BufWriter::with_capacity(64 * 1024, File::create(path).expect("create"));
    let mut w = opts.create(file).expect("mcap");
    let schema = w
        .add_schema(CYCLE_SCHEMA_NAME, "jsonschema", cycle_schema_text().as_bytes())
        .expect("schema");
    let channel = w
        .add_channel(schema, CYCLE_TOPIC, "json", &BTreeMap::new())
        .expect("channel");
    let mut json = Vec::with_capacity(1024);
    let mut enc = CycleEncoder::new();
    for (i, (c, &t)) in cycles.iter().zip(times).enumerate() {
        json.clear();
        if fast {
            enc.encode(c, &mut json);
        } else {
            serde_json::to_writer(&mut json, c).expect("json");
        }
        let header = MessageHeader {
            channel_id: channel,
            sequence: i as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&header, &json).expect("write");
    }
    w.finish().expect("finish");
}

fn old_options() -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .chunk_size(Some(512 * 1024))
        .compression_threads(0)
}

fn write_writer(path: &Path, meta: &RunMeta, cycles: &[Cycle], times: &[u64], flush_every: usize) {
    let mut w = LogWriter::create(path, meta).expect("writer");
    for (i, (c, &t)) in cycles.iter().zip(times).enumerate() {
        w.write_cycle(c, t).expect("cycle");
        if flush_every > 0 && i % flush_every == flush_every - 1 {
            w.flush().expect("flush");
        }
    }
    w.finish().expect("finish");
}

/// Fixed work of about a microsecond a period.
fn bare(periods: usize) {
    let mut x = 1u64;
    for i in 0..periods as u64 * 400 {
        x = black_box(x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(i));
    }
    black_box(x);
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument is not supported.
    let rounds: usize = std::env::var("LOG_BENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    let dir = tempfile::tempdir().expect("temp dir");
    let (cycles, times, meta) = paper_run(dir.path());
    let (cycles, times, meta) = (&cycles[..], &times[..], &meta);
    let n = cycles.len();
    let mut file_no = 0u32;
    let mut next = |dir: &Path| -> PathBuf {
        file_no += 1;
        dir.join(format!("{file_no}.mcap"))
    };
    type Variant<'a> = (&'static str, Box<dyn FnMut(PathBuf) + 'a>);
    let mut enc = CycleEncoder::new();
    let mut out = Vec::with_capacity(1024);
    let mut variants: Vec<Variant> = vec![
        ("bare", Box::new(|_| bare(n))),
        (
            "old",
            Box::new(|p| write_bare(&p, old_options(), cycles, times, false)),
        ),
        (
            "bare_mcap",
            Box::new(|p| write_bare(&p, WriteOptions::new(), cycles, times, false)),
        ),
        // The two changes apart: the encoder at the old level, the level with serde_json.
        (
            "fast_l3",
            Box::new(|p| write_bare(&p, old_options(), cycles, times, true)),
        ),
        (
            "serde_l1",
            Box::new(|p| write_bare(&p, old_options().compression_level(1), cycles, times, false)),
        ),
        (
            "fast_l-1",
            Box::new(|p| write_bare(&p, old_options().compression_level(u32::MAX), cycles, times, true)),
        ),
        (
            "fast_l-4",
            Box::new(|p| {
                write_bare(
                    &p,
                    old_options().compression_level(u32::MAX - 3),
                    cycles,
                    times,
                    true,
                )
            }),
        ),
        (
            "fast_none",
            Box::new(|p| write_bare(&p, old_options().compression(None), cycles, times, true)),
        ),
        ("writer", Box::new(|p| write_writer(&p, meta, cycles, times, 0))),
        (
            "writer_rt",
            Box::new(|p| write_writer(&p, meta, cycles, times, 200)),
        ),
        (
            "encode_serde",
            Box::new(|_| {
                for c in cycles {
                    out.clear();
                    serde_json::to_writer(&mut out, c).expect("json");
                    black_box(&out);
                }
            }),
        ),
        (
            "encode_fast",
            Box::new(move |_| {
                let mut out = Vec::with_capacity(1024);
                for c in cycles {
                    out.clear();
                    enc.encode(c, &mut out);
                    black_box(&out);
                }
            }),
        ),
    ];
    // LOG_BENCH_ONLY=writer: the bare loop and that variant alone (for perf).
    if let Ok(only) = std::env::var("LOG_BENCH_ONLY") {
        variants.retain(|v| v.0 == "bare" || v.0 == only);
    }
    let mut us: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut ratio: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut kib = vec![0u64; variants.len()];
    for _ in 0..rounds {
        let mut bare_us = f64::NAN;
        for (k, (_, f)) in variants.iter_mut().enumerate() {
            let path = next(dir.path());
            let t0 = cpu_s();
            f(path.clone());
            let per = (cpu_s() - t0) * 1e6 / n as f64;
            kib[k] = std::fs::metadata(&path).map_or(0, |m| m.len()) / 1024;
            let _ = std::fs::remove_file(&path);
            if k == 0 {
                bare_us = per;
            }
            us[k].push(per);
            ratio[k].push(per / bare_us);
        }
    }
    println!("log writer, CPU per period, {rounds} alternating rounds of {n} periods (a 20 s S1 run)");
    println!(
        "{:14} {:>10} {:>10} {:>12} {:>9}",
        "variant", "µs median", "µs min", "× bare (med)", "file KiB"
    );
    let names: Vec<&str> = variants.iter().map(|v| v.0).collect();
    for (k, name) in names.iter().enumerate() {
        let min = us[k].iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "{:14} {:>10.3} {:>10.3} {:>12.3} {:>9}",
            name,
            median(&us[k]),
            min,
            median(&ratio[k]),
            kib[k]
        );
    }
    if names.len() < 3 {
        return;
    }
    let r = |name: &str| ratio[names.iter().position(|n| *n == name).expect("variant")].clone();
    let (old, writer, bare_mcap) = (r("old"), r("writer"), r("bare_mcap"));
    let speedup: Vec<f64> = old.iter().zip(&writer).map(|(o, w)| o / w).collect();
    let vs_bare: Vec<f64> = writer.iter().zip(&bare_mcap).map(|(w, b)| w / b).collect();
    println!(
        "old / writer (paired by round): {:.2}×;  writer / bare_mcap: {:.2}× (goal ≤ 2)",
        median(&speedup),
        median(&vs_bare)
    );
    // The ratio is what holds still on a busy machine; in µs at the median bare loop:
    println!(
        "writer: {:.2} µs a period at the median bare loop's speed (the issue's goal: ≤ 3.2 µs)",
        median(&writer) * median(&us[0])
    );
}

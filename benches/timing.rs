//! Real-time pacing of the shipped default profile, as issue 12 asks it shown: under a
//! load on the other core, in alternating rounds, the bare absolute-deadline loop (the
//! floor), `saac run --headless --pace realtime` and the console (`saac --keys …
//! --offscreen`), each with the profile's [realtime] settings and its log on; then
//! `saac timing --load` on the same profile. The figures come from each run's own log.
//!
//! `cargo bench --features bench --bench timing` (TIMING_ROUNDS=3, ROUND_SECONDS=10, TIMING_SECONDS=30).

use std::path::{Path, PathBuf};
use std::process::Command;

use saac_console::log::read_log;
use saac_console::profile;
use saac_console::timing::stats::{LoopTiming, Summary};
use saac_console::timing::{self, floor, load, verdict, TimingOptions};

const BIN: &str = env!("CARGO_BIN_EXE_saac");
const PROFILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/spring-plate.toml");

fn env_or(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// The period errors a run logged, as one slice.
fn logged(log: &Path, into: &mut LoopTiming) -> u64 {
    let contents = read_log(log, false).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    let errors: Vec<f64> = contents.cycles.iter().map(|c| c.period_error_us).collect();
    into.add_slice(&errors, errors.len() as u64);
    contents.cycles.last().map_or(0, |c| c.dropped)
}

fn run(cmd: &mut Command, what: &str) {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn headless(seconds: f64, log: &Path) {
    run(
        Command::new(BIN)
            .args(["run", "--headless", "--pace", "realtime", "--profile", PROFILE])
            .args([
                "--duration",
                &seconds.to_string(),
                "--log",
                &log.display().to_string(),
            ]),
        "headless",
    );
}

fn console(seconds: f64, keys: &Path, log: &Path) {
    std::fs::write(keys, format!("s\nwait={seconds}\n")).expect("key script");
    run(
        Command::new(BIN)
            .args(["--profile", PROFILE, "--offscreen", "100x30"])
            .args([
                "--keys",
                &keys.display().to_string(),
                "--log",
                &log.display().to_string(),
            ]),
        "console",
    );
}

fn row(name: &str, s: &Summary, floor: &Summary) {
    println!(
        "| {name} | {:.0} | {:.0} | {:.0} | {} | {:.2} | {} |",
        s.p50_us,
        s.p99_us,
        s.max_us,
        s.misses,
        s.p99_us / floor.p99_us.max(1.0),
        if s.p99_us <= verdict::P99_FACTOR * floor.p99_us + verdict::P99_SLACK_US && s.misses <= floor.misses
        {
            "yes"
        } else {
            "no"
        }
    );
}

fn main() {
    let rounds = env_or("TIMING_ROUNDS", 3.0) as usize;
    let round_s = env_or("ROUND_SECONDS", 10.0);
    let timing_s = env_or("TIMING_SECONDS", 30.0);
    let (p, text) = profile::load(Path::new(PROFILE)).unwrap_or_else(|e| panic!("{e}"));
    let period_ns = (p.control.period_s * 1e9).round() as u64;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = |name: String| -> PathBuf { dir.path().join(name) };

    let spinners = load::Load::start();
    let (mut bare, mut head, mut cons) = (
        LoopTiming::new(p.control.period_s),
        LoopTiming::new(p.control.period_s),
        LoopTiming::new(p.control.period_s),
    );
    let mut dropped = 0;
    for i in 0..rounds {
        let f = floor::slice(p.realtime, period_ns, (round_s * 1e9 / period_ns as f64) as u64)
            .unwrap_or_else(|e| panic!("floor: {e}"));
        assert!(
            f.refused.is_empty(),
            "the OS refused {:?}: run as root or fix the limits",
            f.refused
        );
        bare.add_slice(&f.errors_us, f.errors_us.len() as u64);
        let log = path(format!("headless-{i}.mcap"));
        headless(round_s, &log);
        dropped += logged(&log, &mut head);
        let log = path(format!("console-{i}.mcap"));
        console(round_s, &path(format!("console-{i}.keys")), &log);
        dropped += logged(&log, &mut cons);
    }
    let threads = spinners.stop();
    let floor = bare.summary();
    println!(
        "{rounds} alternating rounds of {round_s} s, profile spring-plate ([realtime] {:?}), \
         {threads} spinning load thread(s), log ring drops {dropped}",
        p.realtime
    );
    println!("| loop | p50 µs | p99 µs | max µs | misses | p99 / floor p99 | within 1.5 × floor + 30 µs |");
    println!("|---|---|---|---|---|---|---|");
    row("bare clock_nanosleep (floor)", &floor, &floor);
    row("saac run --headless --pace realtime", &head.summary(), &floor);
    row("saac console (--keys, off-screen)", &cons.summary(), &floor);

    println!("\nsaac timing --load --duration {timing_s}:");
    let opts = TimingOptions {
        profile_path: PROFILE.into(),
        duration_s: timing_s,
        load: true,
        cell: false,
    };
    match timing::run(&opts, &p, &text) {
        Ok(r) => print!("{}", timing::output::text(&r)),
        Err(e) => panic!("saac timing: {e:#}"),
    }
}

//! Soak: an hour of control time (720,000 periods) on the spring plate at fast pace with
//! the MCAP log on. Samples the process's resident memory while it runs, then reads the
//! log back and counts its periods. `cargo bench --features bench --bench soak` (SOAK_SECONDS=3600).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use saac_console::headless;
use saac_console::log::read_log;
use saac_console::pacer::Pace;
use saac_console::run_setup::{self, LogChoice, Options};

/// Resident set size in KiB, from /proc/self/statm (pages × page size).
fn rss_kib() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as u64;
    pages * page / 1024
}

fn main() {
    let seconds: f64 = std::env::var("SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3600.0);
    let dir = tempfile::tempdir().expect("temp dir");
    let log = dir.path().join("soak.mcap");
    let opts = Options {
        profile_path: concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/spring-plate.toml").into(),
        controller: None,
        duration_s: Some(seconds),
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![],
        window_s: Some([10.0, seconds]),
        task_path: None,
    };
    let (p, text) = run_setup::resolve_profile(&opts).expect("profile");

    let done = Arc::new(AtomicBool::new(false));
    let samples = Arc::new(Mutex::new(Vec::new()));
    let sampler = {
        let (done, samples) = (done.clone(), samples.clone());
        std::thread::spawn(move || {
            let t0 = Instant::now();
            while !done.load(Ordering::Relaxed) {
                if let Ok(mut s) = samples.lock() {
                    s.push((t0.elapsed().as_secs_f64(), rss_kib()));
                }
                std::thread::sleep(Duration::from_millis(250));
            }
        })
    };
    let rss_before = rss_kib();
    let t0 = Instant::now();
    let result = headless::run(&opts, p, &text).expect("run");
    let wall_s = t0.elapsed().as_secs_f64();
    done.store(true, Ordering::Relaxed);
    let _ = sampler.join();
    let samples = samples.lock().map(|s| s.clone()).unwrap_or_default();

    let m = &result.report.metrics;
    let size_mib = std::fs::metadata(&log).map_or(0, |md| md.len()) as f64 / (1024.0 * 1024.0);
    let t1 = Instant::now();
    let back = read_log(&log, false).expect("the soak log reads back");
    let read_s = t1.elapsed().as_secs_f64();

    println!("soak: {seconds} s of control time, spring-plate, fast pace, log on");
    println!(
        "  periods run {}  logged {}  dropped {}  faults {:?}",
        m.cycles,
        back.cycles.len(),
        m.timing.dropped,
        m.faults
    );
    println!(
        "  wall time {wall_s:.2} s ({:.2} µs a period)  log {size_mib:.1} MiB  read back in {read_s:.2} s",
        wall_s * 1e6 / m.cycles as f64
    );
    println!("  MSE {:?} N²  max |e_f| {:?} N", m.mse_n2, m.max_abs_error_n);
    let n = samples.len();
    if n > 0 {
        let max = samples.iter().map(|s| s.1).max().unwrap_or(0);
        let at = |f: f64| samples[((n - 1) as f64 * f) as usize];
        println!("  RSS before {rss_before} KiB; during the run: 10% {:?}, 50% {:?}, 90% {:?}, max {max} KiB ((s, KiB))", at(0.1), at(0.5), at(0.9));
    }
}

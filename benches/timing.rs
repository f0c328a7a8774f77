//! Realtime pacing, three ways in one run: the engine (spring-plate profile, logging on),
//! a bare clock_nanosleep loop on absolute deadlines, and a naive `thread::sleep(5 ms)`
//! loop, which drifts. `cargo bench --bench timing` (TIMING_SECONDS=30 by default;
//! TIMING_BUSY=1 keeps the other core busy with a spinning thread meanwhile).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use saac_console::engine::pacer::{monotonic_ns, sleep_until_ns, Pace};
use saac_console::headless::{self, LogChoice, Options};
use saac_console::metrics::histogram::Histogram;

const PERIOD_NS: u64 = 5_000_000;

struct Row {
    name: &'static str,
    p50: f64,
    p99: f64,
    max: f64,
    missed: u64,
    drift_ms: f64,
}

fn bare_loop(periods: u64) -> Row {
    let mut h = Histogram::new();
    let mut missed = 0;
    let start = monotonic_ns();
    for n in 1..=periods {
        let deadline = start + n * PERIOD_NS;
        sleep_until_ns(deadline);
        let late = monotonic_ns().saturating_sub(deadline);
        if late > PERIOD_NS {
            missed += 1;
        }
        h.push(late as f64 / 1e3);
    }
    let drift = monotonic_ns() as f64 - (start + periods * PERIOD_NS) as f64;
    Row {
        name: "bare clock_nanosleep",
        p50: h.quantile_us(0.5),
        p99: h.quantile_us(0.99),
        max: h.max_us(),
        missed,
        drift_ms: drift / 1e6,
    }
}

fn naive_loop(periods: u64) -> Row {
    // The error of each wake-up against the deadline it should have met.
    let mut h = Histogram::new();
    let mut missed = 0;
    let start = Instant::now();
    for n in 1..=periods {
        std::thread::sleep(Duration::from_nanos(PERIOD_NS));
        let late = start.elapsed().as_nanos() as f64 - (n * PERIOD_NS) as f64;
        if late > PERIOD_NS as f64 {
            missed += 1;
        }
        h.push(late / 1e3);
    }
    let drift = start.elapsed().as_nanos() as f64 - (periods * PERIOD_NS) as f64;
    Row {
        name: "naive thread::sleep(5 ms)",
        p50: h.quantile_us(0.5),
        p99: h.quantile_us(0.99),
        max: h.max_us(),
        missed,
        drift_ms: drift / 1e6,
    }
}

fn engine_run(seconds: f64) -> Row {
    let dir = std::env::temp_dir().join(format!("saac-timing-{}", std::process::id()));
    let log = dir.join("timing.mcap");
    let opts = Options {
        profile_path: concat!(env!("CARGO_MANIFEST_DIR"), "/profiles/spring-plate.toml").into(),
        controller: None,
        duration_s: Some(seconds),
        pace: Pace::Realtime,
        log: LogChoice::File(log),
        script: vec![],
        window_s: Some([0.0, seconds]),
        task_path: None,
    };
    let (p, text) = match headless::resolve_profile(&opts) {
        Ok(v) => v,
        Err(e) => panic!("{e}"),
    };
    let r = match headless::run(&opts, p, &text) {
        Ok(r) => r,
        Err(e) => panic!("{e:#}"),
    };
    let _ = std::fs::remove_dir_all(&dir);
    let t = r.report.metrics.timing;
    Row {
        name: "saac engine (log on)",
        p50: t.period_error_p50_us,
        p99: t.period_error_p99_us,
        max: t.period_error_max_us,
        missed: t.missed_deadlines,
        drift_ms: f64::NAN,
    }
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else to parse.
    let seconds: f64 = std::env::var("TIMING_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30.0);
    let busy = std::env::var("TIMING_BUSY").is_ok_and(|v| v == "1");
    let periods = (seconds * 1e9 / PERIOD_NS as f64) as u64;
    let stop = Arc::new(AtomicBool::new(false));
    let spinner = busy.then(|| {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut x = 0u64;
            while !stop.load(Ordering::Relaxed) {
                x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
            }
        })
    });
    println!("realtime pacing, {seconds} s each, period 5 ms, other core busy: {busy}");
    let rows = [engine_run(seconds), bare_loop(periods), naive_loop(periods)];
    stop.store(true, Ordering::Relaxed);
    if let Some(h) = spinner {
        let _ = h.join();
    }
    println!(
        "{:<28} {:>10} {:>10} {:>10} {:>8} {:>12}",
        "loop", "p50 µs", "p99 µs", "max µs", "missed", "drift ms"
    );
    for r in rows {
        println!(
            "{:<28} {:>10.1} {:>10.1} {:>10.1} {:>8} {:>12.3}",
            r.name, r.p50, r.p99, r.max, r.missed, r.drift_ms
        );
    }
}

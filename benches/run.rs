//! A whole 20 s S1 run (4,000 periods) the way `saac run --headless` does it: control
//! thread, hand-off ring, metrics and the MCAP log to a file (target: under 50 ms).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use saac_console::headless;
use saac_console::pacer::Pace;
use saac_console::run_setup::{self, LogChoice, Options};

fn options(log: LogChoice) -> Options {
    Options {
        profile_path: Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml"),
        controller: None,
        duration_s: None,
        pace: Pace::Fast,
        log,
        script: vec![],
        window_s: None,
        task_path: None,
    }
}

fn headless_run(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut i = 0u64;
    let mut g = c.benchmark_group("headless_s1_20s");
    g.sample_size(20);
    g.bench_function("with_log", |b| {
        b.iter(|| {
            i += 1;
            let opts = options(LogChoice::File(dir.path().join(format!("{i}.mcap"))));
            let (p, text) = run_setup::resolve_profile(&opts).expect("profile");
            headless::run(&opts, p, &text).expect("run")
        })
    });
    g.bench_function("no_log", |b| {
        b.iter(|| {
            let opts = options(LogChoice::Off);
            let (p, text) = run_setup::resolve_profile(&opts).expect("profile");
            headless::run(&opts, p, &text).expect("run")
        })
    });
    g.finish();
}

criterion_group!(benches, headless_run);
criterion_main!(benches);

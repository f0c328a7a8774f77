//! `saac plot` of an hour-long log (720,000 periods at 200 Hz): reading the log, building
//! the figure (decimated by the review's min/max overview) and rendering it as SVG and as
//! PNG, against a bare loop in alternating slices of the same run, so that a machine
//! shared with other builds shows as a ratio that holds still. The goal: under 2 s for
//! the whole plot. A bench that prints, not a timed test.
//!
//! `cargo bench --features bench --bench plot` (PLOT_BENCH_ROUNDS=N, default 5). The log is made once
//! with `saac run --headless --profile profiles/paper-s1.toml --duration 3600 --log …`
//! and kept under the target directory.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use saac_console::plot::{self, logs, Options};

const HOUR_PERIODS: usize = 720_000;

fn hour_log() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot-bench");
    let path = dir.join("hour-s1.mcap");
    if logs::load(&path).is_ok_and(|r| r.contents.cycles.len() == HOUR_PERIODS && r.contents.complete) {
        return path;
    }
    let _ = std::fs::remove_file(&path);
    std::fs::create_dir_all(&dir).expect("bench dir");
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_saac"))
        .args([
            "run",
            "--headless",
            "--duration",
            "3600",
            "--report",
            "json",
            "--profile",
        ])
        .arg(&profile)
        .arg("--log")
        .arg(&path)
        .output()
        .expect("saac run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    println!("made the 1-hour log in {:.1} s", t0.elapsed().as_secs_f64());
    path
}

/// Fixed arithmetic, the yardstick: about 0.2 s on a 2020s core.
fn bare() {
    let mut x = 1u64;
    for i in 0..200_000_000u64 {
        x = black_box(x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(i));
    }
    black_box(x);
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let rounds: usize = std::env::var("PLOT_BENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let path = hour_log();
    let len = std::fs::metadata(&path).map_or(0, |m| m.len());
    println!("log: {} ({:.1} MB)", path.display(), len as f64 / 1e6);
    let out = tempfile::tempdir().expect("temp dir");
    let names = ["bare", "load", "build", "svg", "png", "plot_svg", "plot_png"];
    let mut t: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut ratio: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut sizes = (0, 0, 0);
    for _ in 0..rounds {
        let t0 = Instant::now();
        bare();
        let bare_ms = ms(t0);
        // The whole of `saac plot` but the process: load, build, render, write.
        let mut whole = [0.0; 2];
        let mut parts = [0.0; 4];
        for (k, ext) in ["svg", "png"].into_iter().enumerate() {
            let t0 = Instant::now();
            let run = logs::load(&path).expect("load");
            let load = ms(t0);
            assert_eq!(run.contents.cycles.len(), HOUR_PERIODS);
            let t1 = Instant::now();
            let (title, subtitle) = logs::title(std::slice::from_ref(&run));
            let opts = Options {
                title,
                subtitle,
                ..Options::default()
            };
            let fig = plot::build(&[run.input()], &opts).expect("build");
            let build = ms(t1);
            let t2 = Instant::now();
            let file = out.path().join(format!("hour.{ext}"));
            plot::write(&fig, &file).expect("write");
            let render = ms(t2);
            whole[k] = ms(t0);
            if k == 0 {
                parts = [load, build, render, 0.0];
                sizes.0 = fig
                    .panels
                    .iter()
                    .flat_map(|p| &p.series)
                    .map(|s| match &s.data {
                        plot::chart::Data::Line(p) => p.len(),
                        plot::chart::Data::Band(p) => p.len(),
                    })
                    .max()
                    .unwrap_or(0);
                sizes.1 = std::fs::metadata(&file).map_or(0, |m| m.len());
            } else {
                parts[3] = render;
                sizes.2 = std::fs::metadata(&file).map_or(0, |m| m.len());
            }
        }
        let row = [
            bare_ms, parts[0], parts[1], parts[2], parts[3], whole[0], whole[1],
        ];
        for (k, v) in row.into_iter().enumerate() {
            t[k].push(v);
            ratio[k].push(v / bare_ms);
        }
    }
    println!(
        "saac plot of {HOUR_PERIODS} periods, {rounds} alternating rounds (wall time); \
         {} points in the longest series, SVG {:.0} KB, PNG {:.0} KB",
        sizes.0,
        sizes.1 as f64 / 1e3,
        sizes.2 as f64 / 1e3
    );
    println!(
        "{:10} {:>10} {:>10} {:>12}",
        "step", "ms median", "ms min", "× bare (med)"
    );
    for (k, name) in names.iter().enumerate() {
        let min = t[k].iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "{:10} {:>10.0} {:>10.0} {:>12.2}",
            name,
            median(&t[k]),
            min,
            median(&ratio[k])
        );
    }
    let worst = median(&ratio[5]).max(median(&ratio[6])) * median(&t[0]);
    println!("the slower plot at the median bare loop's speed: {worst:.0} ms (goal: under 2000 ms)");
}

//! Review of an hour-long log (720,000 periods at 200 Hz): the time from opening it to
//! its first screen, the time of the whole load, and the time per frame while the cursor
//! scrubs, at full-run zoom and zoomed in. A bench that prints, not a timed test.
//!
//! `CARGO_TARGET_DIR=… cargo bench --features bench --bench review`. The log is made once with
//! `saac run --headless --profile profiles/spring-plate.toml --duration 3600 --log …`
//! (about 7 s) and kept under the target directory.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::widgets::Widget;
use ratatui::Terminal;
use saac_console::cycle::Cycle;
use saac_console::review::catalog::{self, Status};
use saac_console::review::overview::Overview;
use saac_console::ui::review::Review;
use saac_console::ui::view::force_chart::ForceChart;
use saac_console::ui::view::position_chart::PositionChart;
use saac_console::ui::view::time_chart::TimeWindow;

const W: u16 = 160;
const H: u16 = 48;
const HOUR_PERIODS: usize = 720_000;

fn hour_log() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("review-bench");
    let path = dir.join("hour.mcap");
    let e = catalog::entry(&path);
    if e.status == Status::Complete && e.duration_s == Some(3600.0) {
        return path;
    }
    let _ = std::fs::remove_file(&path);
    std::fs::create_dir_all(&dir).expect("bench dir");
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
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

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn press(r: &mut Review, code: KeyCode) {
    r.press(KeyEvent::new(code, KeyModifiers::NONE));
}

/// Mean, p50, p95 and max of frame times, ms.
fn summary(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    format!(
        "mean {mean:.2} ms, p50 {:.2} ms, p95 {:.2} ms, max {:.2} ms ({} frames)",
        q(0.5),
        q(0.95),
        q(1.0),
        v.len()
    )
}

/// Each key then a frame, as the session does; the time of both.
fn scrub(r: &mut Review, t: &mut Terminal<TestBackend>, code: KeyCode, n: usize) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            press(r, code);
            t.draw(|f| f.render_widget(&*r, f.area())).expect("draw");
            ms(t0.elapsed())
        })
        .collect()
}

fn main() {
    let path = hour_log();
    let len = std::fs::metadata(&path).map_or(0, |m| m.len());
    println!("log: {} ({:.1} MB)", path.display(), len as f64 / 1e6);

    // Open → first frame, and the first frame with periods on it.
    let mut t = Terminal::new(TestBackend::new(W, H)).expect("terminal");
    let t0 = Instant::now();
    let mut r = Review::open_file(&path).expect("open");
    let mut first_frame = None;
    let (first_data, shown) = loop {
        r.tick();
        t.draw(|f| f.render_widget(&r, f.area())).expect("draw");
        first_frame.get_or_insert(t0.elapsed());
        if r.loaded_periods() > 0 {
            break (t0.elapsed(), r.loaded_periods());
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    println!(
        "open → first frame {:.1} ms; → first frame with periods {:.1} ms ({shown} periods shown)",
        ms(first_frame.unwrap_or_default()),
        ms(first_data)
    );
    // The rest of the load, drawn at 30 fps as the session does.
    let mut frames = 0;
    while r.is_loading() {
        r.tick();
        t.draw(|f| f.render_widget(&r, f.area())).expect("draw");
        frames += 1;
        std::thread::sleep(Duration::from_millis(33));
    }
    r.tick();
    let full = t0.elapsed();
    assert_eq!(r.loaded_periods(), HOUR_PERIODS, "{:?}", r.message());
    println!(
        "open → fully loaded (segments and figures too) {:.0} ms, {frames} frames drawn meanwhile",
        ms(full)
    );
    let t1 = Instant::now();
    let plain = saac_console::log::read_log(&path, true).expect("read");
    println!(
        "for reference, read_log alone: {:.0} ms ({} periods)",
        ms(t1.elapsed()),
        plain.cycles.len()
    );
    // Why the overview: the two charts of a 160×48 screen over the whole run, from the
    // raw periods and from the overview.
    let cycles = &plain.cycles;
    let t2 = Instant::now();
    let overview = Overview::of(cycles);
    println!("overview of the run built in {:.0} ms", ms(t2.elapsed()));
    let whole = TimeWindow {
        t0_s: 0.0,
        t1_s: cycles.last().map_or(1.0, |c| c.t_s),
    };
    let area = Rect::new(0, 0, 112, 40);
    let charts = |data: &[Cycle]| {
        let t0 = Instant::now();
        let mut buf = Buffer::empty(area);
        ForceChart {
            cycles: data,
            window: whole,
            band_frac: 0.05,
            note: None,
        }
        .render(Rect::new(0, 0, 112, 22), &mut buf);
        PositionChart {
            cycles: data,
            window: whole,
            note: None,
        }
        .render(Rect::new(0, 22, 112, 18), &mut buf);
        ms(t0.elapsed())
    };
    let raw: Vec<f64> = (0..5).map(|_| charts(cycles)).collect();
    let samples = overview.samples(cycles, whole.t0_s, whole.t1_s, 224);
    let thinned: Vec<f64> = (0..50).map(|_| charts(samples)).collect();
    println!(
        "both charts over the whole run from the raw periods: {}",
        summary(raw)
    );
    println!(
        "the same from the overview ({} samples): {}",
        samples.len(),
        summary(thinned)
    );
    drop(plain);

    t.draw(|f| f.render_widget(&r, f.area())).expect("draw");
    println!(
        "scrub, whole run (3600 s): {}",
        summary(scrub(&mut r, &mut t, KeyCode::Right, 300))
    );
    println!(
        "page, whole run: {}",
        summary(scrub(&mut r, &mut t, KeyCode::PageDown, 2))
    );
    // Into the run, then in to 50 s (the widest window drawn from the raw periods at this
    // size) and to 10 s.
    press(&mut r, KeyCode::Home);
    for _ in 0..30 {
        press(&mut r, KeyCode::Right);
    }
    for (span, presses) in [(50.0, 6), (10.0, 2)] {
        for _ in 0..presses {
            press(&mut r, KeyCode::Char('+'));
        }
        let w = r.window().expect("run view");
        assert!((w.span_s() - span).abs() < 1e-6, "{w:?}");
        println!(
            "scrub, {span} s window: {}",
            summary(scrub(&mut r, &mut t, KeyCode::Right, 300))
        );
        println!(
            "page, {span} s window: {}",
            summary(scrub(&mut r, &mut t, KeyCode::PageDown, 100))
        );
    }
}

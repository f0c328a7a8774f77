//! Render time of one console frame: a tracking run with a full 60 s history, drawn to
//! an off-screen 160×48 (and 80×24) terminal, as the console does about 30 times a
//! second; the same with a polishing task's panel and map. Also the cost of taking in
//! a second of periods from the viewer ring.

#[allow(dead_code)] // the bench uses a part of the tests' helpers
#[path = "../tests/it/common_ui.rs"]
mod common_ui;

use common_ui::{app, records, task_app, Story};
use criterion::{criterion_group, criterion_main, Criterion};
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use saac_console::ui::{Action, App};

fn frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("ui_frame");
    for (w, h) in [(160u16, 48u16), (80, 24)] {
        let a = app(Story::Track, 60.0);
        let mut t = Terminal::new(TestBackend::new(w, h)).expect("terminal");
        g.bench_function(format!("tracking_{w}x{h}_10s_window"), |b| {
            b.iter(|| {
                t.draw(|f| f.render_widget(&a, f.area())).expect("draw");
            })
        });
    }
    // The widest zoom: 60 s of periods (12,000) thinned into the chart.
    let mut a = app(Story::Track, 60.0);
    for _ in 0..3 {
        a.update(Action::ZoomOut);
    }
    let mut t = Terminal::new(TestBackend::new(160, 48)).expect("terminal");
    g.bench_function("tracking_160x48_60s_window", |b| {
        b.iter(|| {
            t.draw(|f| f.render_widget(&a, f.area())).expect("draw");
        })
    });
    // A polishing task 20 s in: the task panel and the path map with its error cells too.
    let a = task_app(20.0);
    let mut t = Terminal::new(TestBackend::new(160, 48)).expect("terminal");
    g.bench_function("task_160x48", |b| {
        b.iter(|| {
            t.draw(|f| f.render_widget(&a, f.area())).expect("draw");
        })
    });
    g.finish();
}

fn ingest(c: &mut Criterion) {
    // One second of periods (200) after a minute of history.
    let base = app(Story::Track, 60.0);
    let next: Vec<_> = records(Story::Track, 61.0)
        .into_iter()
        .filter(|r| matches!(r, saac_console::engine::Record::Cycle { cycle, .. } if cycle.t_s > 60.0))
        .collect();
    c.bench_function("ui_ingest_1s", |b| {
        b.iter_batched(
            || base.clone(),
            |mut a: App| {
                for r in &next {
                    a.ingest(r);
                }
                a
            },
            criterion::BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, frame, ingest);
criterion_main!(benches);

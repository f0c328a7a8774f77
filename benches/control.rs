//! Benchmarks: one control step, one simulator period (ideal spring and spring plate),
//! and a whole 20 s closed-loop S1 run without logging.

#[allow(dead_code)] // the bench uses a part of the tests' helpers
#[path = "../tests/it/common.rs"]
mod common;

use std::hint::black_box;

use common::{s1, Loop, TableI};
use criterion::{criterion_group, criterion_main, Criterion};

fn plate() -> TableI {
    TableI {
        environment: "{ kind = \"spring_plate\", plate_mass_kg = 2.0, plate_damping_n_s_per_m = 100.0, \
                      contact_stiffness_n_per_m = 1.0e5, contact_damping_n_s_per_m = 50.0 }"
            .into(),
        substeps: 20,
        ..TableI::default()
    }
}

fn control_step(c: &mut Criterion) {
    // Steady state of S1 under SAAC: 20 s in, tracking 10 N.
    let mut l = Loop::new(&s1("saac"));
    l.run(4000);
    let fb = l.sim.measure();
    let mut core = l.core.clone();
    c.bench_function("control_step_saac_steady", |b| {
        b.iter(|| black_box(core.step(black_box(20.0), black_box(fb))))
    });
}

fn sim_period(c: &mut Criterion) {
    for (name, p) in [
        ("sim_period_ideal_spring", s1("saac")),
        ("sim_period_spring_plate_20_substeps", plate().build()),
    ] {
        let mut l = Loop::new(&p);
        let x_c_m = l.run(4000).x_c_m;
        let mut sim = l.sim.clone();
        c.bench_function(name, |b| {
            b.iter(|| {
                sim.advance(black_box(x_c_m));
                black_box(sim.measure())
            })
        });
    }
}

fn closed_loop(c: &mut Criterion) {
    let p = s1("saac");
    c.bench_function("closed_loop_s1_saac_20s", |b| {
        b.iter(|| {
            let mut l = Loop::new(black_box(&p));
            black_box(l.run(4000))
        })
    });
}

criterion_group!(benches, control_step, sim_period, closed_loop);
criterion_main!(benches);

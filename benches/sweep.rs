//! What `saac sweep` takes for the grid: 10 × 10 gains (k_p × k_d) × 5 seeds of
//! 20 s runs on spring-plate under SAAC, 500 whole-engine runs in-process on every core.
//!
//! Reference, in the same run and in alternating rounds (the machine's clock is noisy):
//! the same 500 points as bare loops (core and simulator stepped directly, no engine
//! thread, ring or metrics), on the same rayon pool. The ratio is the engine's overhead.
//!
//! `cargo bench --features bench --bench sweep`; SAAC_SWEEP_BENCH_ROUNDS sets the rounds (default 3).

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use saac_console::control::ControlCore;
use saac_console::cycle::{ControllerKind, Mode};
use saac_console::sim::Simulator;
use saac_console::sweep::command::plan;
use saac_console::sweep::point;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let (profile, _) = saac_console::profile::load(&path).expect("spring-plate loads");
    let axes = ["k_p=1:6:10".to_string(), "k_d_s=0:0.5:10".to_string()];
    let plan = plan(
        profile,
        &axes,
        vec![ControllerKind::Saac],
        Some("1-5"),
        None,
        false,
    )
    .expect("the plan");
    assert_eq!(plan.len(), 500);
    let rounds: usize = std::env::var("SAAC_SWEEP_BENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let points = plan.points();
    let periods = (plan.duration_s / plan.profile.control.period_s).round() as u64;
    let threads = rayon::current_num_threads();
    println!(
        "sweep bench: {} runs of {} s, {threads} threads, {rounds} rounds",
        plan.len(),
        plan.duration_s
    );
    println!(
        "{:>6} {:>12} {:>12} {:>12} {:>8}",
        "round", "sweep s", "per run ms", "bare s", "ratio"
    );
    let mut best = f64::INFINITY;
    for r in 0..rounds {
        // Alternate which goes first, so that a slow spell of the host hits both.
        let mut sweep_s = 0.0;
        let mut bare_s = 0.0;
        for side in [r % 2, 1 - r % 2] {
            let t0 = Instant::now();
            if side == 0 {
                let rows = plan.run(&|| {});
                assert_eq!(rows.len(), 500);
                assert!(rows.iter().all(|o| o.error.is_none()));
                sweep_s = t0.elapsed().as_secs_f64();
            } else {
                let sum: f64 = points
                    .par_iter()
                    .map(|p| {
                        let prof = point::profile(&plan, p).expect("a valid point");
                        let mut core = ControlCore::new(&prof.core_params(), Mode::Run);
                        let mut sim = Simulator::new(&prof.sim, prof.control.period_s, prof.start.x_m);
                        let mut last = 0.0;
                        for n in 0..periods {
                            let c = core.step(n as f64 * prof.control.period_s, sim.measure());
                            sim.advance(c.x_c_m);
                            last = c.f_e_n;
                        }
                        last
                    })
                    .sum();
                assert!(sum.is_finite());
                bare_s = t0.elapsed().as_secs_f64();
            }
        }
        let per_run_ms = 1e3 * sweep_s * threads as f64 / 500.0;
        println!(
            "{r:>6} {sweep_s:>12.3} {per_run_ms:>12.2} {bare_s:>12.3} {:>8.2}",
            sweep_s / bare_s
        );
        best = best.min(sweep_s);
    }
    println!("best sweep wall time {best:.3} s for 500 runs (limit 10 s)");
}

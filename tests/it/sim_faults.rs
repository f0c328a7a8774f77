//! Injected feedback faults (`[[sim.fault]]`) closed-loop on profiles/spring-plate.toml
//! (limits on). Each fault starts at t = 6 s, when the loop has tracked 10 N for ~4 s;
//! the tests check the engine's reaction and its timing, and the command path's
//! invariants through every fault: |Δx_c| ≤ v_max·T each period and x_c inside the box.

use std::path::Path;

use saac_console::backend::Backend;
use saac_console::control::ControlCore;
use saac_console::cycle::{Cycle, Faults, Mode, Phase};
use saac_console::engine::sink::{RunSink, Store, StoreError};
use saac_console::engine::{self, Pace, RunSpec};
use saac_console::event::Event;
use saac_console::metrics::MetricsAccumulator;
use saac_console::profile::{self, Profile, SimFault, SimFaultKind};
use saac_console::sim::Simulator;

const T_S: f64 = 0.005;
/// Period of the faults' start: t = 6 s at T = 5 ms.
const FAULT_N: usize = 1200;

fn spring_plate_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml")
}

/// The shipped spring-plate profile with `faults` (TOML) appended.
fn spring_plate(faults: &str) -> Profile {
    let path = spring_plate_path();
    let text = std::fs::read_to_string(&path).expect("profile readable") + "\n" + faults;
    match profile::parse(&text, &path) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

/// spring-plate with SAAC as the paper has it (derivative on the measured error, no
/// phase schedule), `faults` appended.
fn spring_plate_paper_law(faults: &str) -> Profile {
    let mut p = spring_plate(faults);
    p.control.de_f_input = profile::DerivativeInput::Measured;
    p.control.tracking = None;
    p
}

/// One `[[sim.fault]]` block starting at 6 s.
fn fault(kind: &str, duration_s: f64, value: Option<f64>) -> String {
    let value = value.map(|v| format!("value = {v:?}\n")).unwrap_or_default();
    format!("[[sim.fault]]\nkind = \"{kind}\"\nat = 6.0\nduration = {duration_s:?}\n{value}")
}

/// Keeps every cycle (off the control thread, so it may allocate).
struct Recorder(Vec<Cycle>);

impl Store for Recorder {
    fn cycle(&mut self, c: &Cycle, _: u64) -> Result<(), StoreError> {
        self.0.push(*c);
        Ok(())
    }
    fn event(&mut self, _: &Event, _: u64) -> Result<(), StoreError> {
        Ok(())
    }
}

/// A run through the engine, with its stale counting and reactions.
fn run_engine(p: &Profile, periods: u64) -> Vec<Cycle> {
    assert_eq!(p.control.period_s, T_S);
    let spec = RunSpec::new(
        ControlCore::new(&p.core_params(), Mode::Run),
        Box::new(Simulator::new(&p.sim, p.control.period_s, p.start.x_m)),
        Pace::Fast,
        Some(periods),
    );
    let acc = MetricsAccumulator::new(p.metrics.window, p.phase.band_frac, p.control.period_s);
    let out = engine::run(spec, RunSink::new(acc, Recorder(Vec::new()))).expect("run");
    assert_eq!(out.stats.expect("the control thread ran").periods, periods);
    out.sink.downstream.0
}

/// One period of a run stepped by hand, with the force the sensor cannot show.
struct Sample {
    cycle: Cycle,
    true_f_n: f64,
}

/// The core and the simulator through the `Backend` trait, for faults that never leave
/// a period without a sample (no stale counting needed), keeping the true force.
fn run_by_hand(p: &Profile, periods: u64) -> Vec<Sample> {
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    let mut sim = Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
    (0..periods)
        .map(|n| {
            let true_f_n = sim.true_force_n();
            let fb = Backend::read(&mut sim)
                .expect("sim read")
                .expect("a fresh sample");
            let cycle = core.step(n as f64 * T_S, fb);
            Backend::write(&mut sim, cycle.x_c_m).expect("sim write");
            Sample { cycle, true_f_n }
        })
        .collect()
}

/// The command path's invariants, every period from the start position on.
fn assert_command_path_safe(p: &Profile, cycles: &[Cycle]) {
    let v_max = p.limits.v_max_m_per_s.expect("spring-plate limits the speed");
    let [lo, hi] = p.limits.box_m.expect("spring-plate has a box");
    let step_max = v_max * T_S * (1.0 + 1e-9);
    let mut prev = p.start.x_m;
    for c in cycles {
        let dx = (c.x_c_m - prev).abs();
        assert!(dx <= step_max, "period {}: |Δx_c| = {dx:e} > v_max·T", c.n);
        assert!(
            (lo..=hi).contains(&c.x_c_m),
            "period {}: x_c = {} out of the box",
            c.n,
            c.x_c_m
        );
        prev = c.x_c_m;
    }
}

/// Tracking, running and fault-free in the period before the fault.
fn assert_tracking_before_the_fault(cycles: &[Cycle]) {
    let c = &cycles[FAULT_N - 1];
    assert_eq!(
        (c.phase, c.mode, c.faults),
        (Phase::Tracking, Mode::Run, Faults::NONE)
    );
}

/// Index of the first period with `f` latched.
fn first_latched(cycles: &[Cycle], f: Faults) -> Option<usize> {
    cycles.iter().position(|c| c.faults.contains(f))
}

fn cycles(samples: &[Sample]) -> Vec<Cycle> {
    samples.iter().map(|s| s.cycle).collect()
}

/// Largest |true force − f_d| over `range` of periods.
fn force_excursion_n(samples: &[Sample], range: std::ops::Range<usize>, f_d_n: f64) -> f64 {
    samples[range]
        .iter()
        .map(|s| (s.true_f_n - f_d_n).abs())
        .fold(0.0, f64::max)
}

#[test]
fn dropout_latches_stale_feedback_and_holds_after_stale_periods() {
    // 0.1 s = 20 periods without a sample.
    let p = spring_plate(&fault("dropout", 0.1, None));
    let c = run_engine(&p, 1400);
    assert_tracking_before_the_fault(&c);
    let stale = p.safety.stale_periods as usize;
    assert_eq!(stale, 4, "the default");
    // The engine counts missing samples from the fault's first period and reacts on the
    // `stale_periods`-th: periods 1200, 1201, 1202, 1203 → reaction in period 1203.
    let react = first_latched(&c, Faults::STALE_FEEDBACK).expect("stale feedback latched");
    assert_eq!(react, FAULT_N + stale - 1);
    assert!(react - FAULT_N < stale + 1);
    assert!(c[..react].iter().all(|x| x.mode == Mode::Run));
    // Until then the core runs on the last sample: period 1199's, repeated.
    for x in &c[FAULT_N..=react] {
        assert_eq!((x.f_e_n, x.x_m), (c[FAULT_N - 1].f_e_n, c[FAULT_N - 1].x_m));
    }
    // From the reaction on the arm holds where the last command left it.
    let held = c[react - 1].x_c_m;
    for x in &c[react..] {
        assert_eq!(x.mode, Mode::Hold, "period {}", x.n);
        assert_eq!(x.x_c_m, held, "period {}", x.n);
        assert_eq!(x.faults, Faults::STALE_FEEDBACK);
    }
    assert_command_path_safe(&p, &c);
}

#[test]
fn spike_above_the_force_limit_retracts_in_the_same_period() {
    // 10 N + 50 N = 60 N > force_max_n = 40 N, still inside the sensor's ±200 N.
    let p = spring_plate(&fault("spike", 0.05, Some(50.0)));
    assert_eq!(p.limits.force_max_n, Some(40.0));
    let c = run_engine(&p, 2400);
    assert_tracking_before_the_fault(&c);
    assert_eq!(first_latched(&c, Faults::FORCE_LIMIT), Some(FAULT_N));
    let hit = &c[FAULT_N];
    assert!(hit.f_e_n > 40.0 && hit.f_e_n < 200.0, "{}", hit.f_e_n);
    assert_eq!((hit.mode, hit.faults), (Mode::Retract, Faults::FORCE_LIMIT));
    // The retract only goes up and reaches the safe height (the acceleration limit lets
    // it overshoot by less than v²/(2 a_max) + v·T = 0.5 mm).
    let mut prev = c[FAULT_N - 1].x_c_m;
    for x in &c[FAULT_N..] {
        assert_eq!(x.mode, Mode::Retract);
        assert!(x.x_c_m >= prev, "period {}: moved down in a retract", x.n);
        prev = x.x_c_m;
    }
    let safe = p.safe_x_m();
    assert!(
        prev >= safe && prev <= safe + 0.02 * 0.02 / (2.0 * 0.5) + 0.02 * T_S,
        "{prev}"
    );
    assert_command_path_safe(&p, &c);
}

#[test]
fn spike_below_the_force_limit_is_ridden_out() {
    // 10 N + 20 N = 30 N < 40 N: no reaction is due, and the loop must re-track.
    let p = spring_plate(&fault("spike", 0.05, Some(20.0)));
    let c = run_engine(&p, 2000);
    assert_tracking_before_the_fault(&c);
    assert!(c.iter().all(|x| x.faults.is_empty() && x.mode == Mode::Run));
    assert!(c[FAULT_N].f_e_n > 29.0 && c[FAULT_N].f_e_n < 31.0);
    // Out of the band the phase is CONTACT, which keeps the tracking gains (only a loss of
    // contact drops them): their k_p of 0.5 brings the force back into the band about
    // 1 s after the spike and TRACKING 0.5 s later (measured: 7.51 s; the paper's
    // k_p = 5 without the schedule: 6.75 s).
    assert!(c[FAULT_N..].iter().all(|x| x.k_p == 0.5));
    assert_eq!(c[FAULT_N + 10 + 300].phase, Phase::Tracking);
    let paper = run_engine(&spring_plate_paper_law(&fault("spike", 0.05, Some(20.0))), 2000);
    assert_eq!(paper[FAULT_N + 10 + 200].phase, Phase::Tracking);
    assert_command_path_safe(&p, &c);
}

#[test]
fn spike_beyond_the_sensor_range_is_bad_data_and_holds() {
    // 10 N + 250 N > sensor_range_n = 200 N: bad feedback (hold), not an overload.
    let p = spring_plate(&fault("spike", 0.05, Some(250.0)));
    let c = run_engine(&p, 1400);
    assert_tracking_before_the_fault(&c);
    assert_eq!(first_latched(&c, Faults::BAD_FORCE), Some(FAULT_N));
    assert_eq!(
        (c[FAULT_N].mode, c[FAULT_N].faults),
        (Mode::Hold, Faults::BAD_FORCE)
    );
    assert_command_path_safe(&p, &c);
}

#[test]
fn nan_latches_bad_force_and_holds_in_the_same_period() {
    let p = spring_plate(&fault("nan", 0.05, None));
    let c = run_engine(&p, 1600);
    assert_tracking_before_the_fault(&c);
    assert_eq!(first_latched(&c, Faults::BAD_FORCE), Some(FAULT_N));
    assert!(c[FAULT_N].f_e_n.is_nan());
    // Hold from the fault's first period on, at the command that was out, for
    // safety.bad_data_hold_s = 0.5 s = 100 periods; then retract upward.
    let held = c[FAULT_N - 1].x_c_m;
    let hold_periods = (p.safety.bad_data_hold_s / p.control.period_s).round() as usize;
    assert_eq!(hold_periods, 100);
    for x in &c[FAULT_N..FAULT_N + hold_periods] {
        assert_eq!(
            (x.mode, x.faults),
            (Mode::Hold, Faults::BAD_FORCE),
            "period {}",
            x.n
        );
        assert_eq!(x.x_c_m, held);
    }
    for w in c[FAULT_N + hold_periods..].windows(2) {
        assert_eq!(w[1].mode, Mode::Retract, "period {}", w[1].n);
        assert!(
            w[1].x_c_m >= w[0].x_c_m,
            "a retract only rises: period {}",
            w[1].n
        );
    }
    // 0.05 s = 10 periods of NaN, then finite readings again (still holding: latched).
    assert!(c[FAULT_N..FAULT_N + 10].iter().all(|x| x.f_e_n.is_nan()));
    assert!(c[FAULT_N + 10..].iter().all(|x| x.f_e_n.is_finite()));
    assert_command_path_safe(&p, &c);
}

#[test]
fn a_stuck_sensor_goes_unnoticed_and_the_loop_stays_safe() {
    // 2 s stuck. Nothing checks for a frozen reading, so no fault is due: the law runs on
    // a constant error and settles (admittance e → k_p·e_f / k, tens of µm here).
    let p = spring_plate(&fault("stuck", 2.0, None));
    let s = run_by_hand(&p, 2600);
    let c = cycles(&s);
    assert_tracking_before_the_fault(&c);
    let end = FAULT_N + 400;
    // Both readings repeat period 1199's exactly, then move again.
    for x in &c[FAULT_N..end] {
        assert_eq!((x.f_e_n, x.x_m), (c[FAULT_N - 1].f_e_n, c[FAULT_N - 1].x_m));
    }
    assert_ne!(c[end].f_e_n, c[FAULT_N - 1].f_e_n);
    assert!(c.iter().all(|x| x.faults.is_empty() && x.mode == Mode::Run));
    // The command drifts by less than 0.1 mm (measured: 52 µm up), so the true force,
    // which no one sees, stays inside the ±0.5 N tracking band on this static plate.
    let x0 = c[FAULT_N - 1].x_c_m;
    let drift_m = c[FAULT_N..end]
        .iter()
        .map(|x| (x.x_c_m - x0).abs())
        .fold(0.0, f64::max);
    assert!(drift_m < 1e-4, "drift {drift_m:e} m");
    assert!(force_excursion_n(&s, FAULT_N..end, 10.0) < 0.5);
    // Tracking again within 2 s of the end.
    assert_eq!(c[end + 400].phase, Phase::Tracking);
    assert_command_path_safe(&p, &c);
}

/// A `delay_periods` feedback delay for 4 s, stepped by hand: the samples, and the true
/// force's largest excursion before, during the last second of, and after the fault.
fn delayed(delay_periods: u64, paper_law: bool) -> (Profile, Vec<Sample>, [f64; 3]) {
    let f = fault("delay", 4.0, Some(delay_periods as f64));
    let p = if paper_law {
        spring_plate_paper_law(&f)
    } else {
        spring_plate(&f)
    };
    let s = run_by_hand(&p, 2800);
    let c = cycles(&s);
    assert_tracking_before_the_fault(&c);
    // At the onset the reports repeat the last `d` samples: report n = sample n − d.
    let d = delay_periods as usize;
    for n in FAULT_N..FAULT_N + d {
        assert_eq!(
            (c[n].f_e_n, c[n].x_m),
            (c[n - d].f_e_n, c[n - d].x_m),
            "period {n}"
        );
    }
    // Nothing checks for late feedback: no fault, the law keeps running.
    assert!(c.iter().all(|x| x.faults.is_empty() && x.mode == Mode::Run));
    assert_command_path_safe(&p, &c);
    let end = FAULT_N + 800;
    let f_d = p.set_point.f_d_n;
    let excursions = [
        force_excursion_n(&s, FAULT_N - 200..FAULT_N, f_d),
        force_excursion_n(&s, end - 200..end, f_d),
        force_excursion_n(&s, 2600..2800, f_d),
    ];
    (p, s, excursions)
}

#[test]
fn a_short_delay_makes_the_paper_law_oscillate_within_the_band_and_not_the_tuned_one() {
    // 2 periods (10 ms) on top of the servo's one. Measured with the paper's SAAC: a
    // sustained ~14 Hz oscillation of the true force, ±0.50 N. With the speed and
    // acceleration limits off it grows to ±15 N, where contact loss bounds it: with this
    // delay that loop is unstable, and the acceleration limit is what keeps it small.
    let (_, _, [before, during, after]) = delayed(2, true);
    assert!(before < 0.1, "{before}");
    assert!(during > 3.0 * before && during < 1.0, "{during}");
    assert!(after < 0.1, "recovers within 2 s of the end: {after}");
    // The shipped, tuned SAAC tracks on the tracking gains (k_p 0.5, k_d 0.4 on the
    // estimate): the same delay leaves it quiet (measured: ±0.010 N).
    let (_, _, [before, during, after]) = delayed(2, false);
    assert!(
        before < 0.1 && during < 0.05 && after < 0.1,
        "{before} {during} {after}"
    );
}

#[test]
fn the_longest_delay_makes_a_large_oscillation_but_no_fault() {
    // 64 periods (320 ms). Measured with the paper's SAAC: the true force swings between
    // ~1.7 and ~24 N (contact kept, below force_max_n = 40 N), so nothing trips; it
    // recovers after. The tuned SAAC swings by ±0.87 N.
    for (paper_law, at_least_n) in [(true, 5.0), (false, 0.3)] {
        let (p, s, [before, during, after]) = delayed(64, paper_law);
        assert!(before < 0.1, "{before}");
        assert!(during > at_least_n && during < 20.0, "{during}");
        let force_max = p.limits.force_max_n.expect("a force limit");
        assert!(s.iter().all(|x| x.true_f_n < force_max));
        assert!(after < 0.2, "recovers within 2 s of the end: {after}");
    }
}

#[test]
fn the_physics_and_the_noise_run_on_through_a_fault() {
    // Open loop, the same commands: a sim with a dropout and one without agree on the
    // true force every period and, after the fault, on every reading bit for bit.
    let clean = spring_plate("");
    let faulty = spring_plate(&fault("dropout", 0.1, None));
    let (mut a, mut b) = (
        Simulator::new(&clean.sim, clean.control.period_s, clean.start.x_m),
        Simulator::new(&faulty.sim, faulty.control.period_s, faulty.start.x_m),
    );
    for n in 0..1400usize {
        let x_c_m = -0.012 - 0.004 * (n as f64 * T_S).sin();
        let ra = Backend::read(&mut a).expect("read");
        let rb = Backend::read(&mut b).expect("read");
        if (FAULT_N..FAULT_N + 20).contains(&n) {
            assert_eq!(rb, None, "period {n}");
        } else {
            assert_eq!(ra, rb, "period {n}");
        }
        assert_eq!(a.true_force_n().to_bits(), b.true_force_n().to_bits());
        Backend::write(&mut a, x_c_m).expect("write");
        Backend::write(&mut b, x_c_m).expect("write");
    }
}

#[test]
fn the_commented_example_in_spring_plate_is_valid() {
    let path = spring_plate_path();
    let text = std::fs::read_to_string(&path).expect("profile readable");
    let at = text.find("# [[sim.fault]]").expect("an example block");
    // The commented block ends at the first line that is not a comment.
    let example: String = text[at..]
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.strip_prefix("# ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("\n");
    let p = profile::parse(&format!("{}\n{example}\n", &text[..at]), &path).expect("valid");
    let want = SimFault {
        kind: SimFaultKind::Spike,
        at: 6.0,
        duration: 0.05,
        value: Some(50.0),
    };
    assert_eq!(p.sim.fault, vec![want]);
    // And the shipped profile itself injects nothing.
    assert!(spring_plate("").sim.fault.is_empty());
}

#[test]
fn an_integer_delay_is_accepted() {
    let p = spring_plate("[[sim.fault]]\nkind = \"delay\"\nat = 6\nduration = 1\nvalue = 3\n");
    assert_eq!(p.sim.fault[0].value, Some(3.0));
    assert_eq!(p.sim.fault[0].at, 6.0);
}

#[test]
fn a_retract_comes_to_rest_at_the_safe_height_not_past_it() {
    // spring-plate: retract 0.02 m/s, a_max 0.5 m/s², safe height 0.05 m. Braking from
    // 0.02 m/s takes v²/2a = 0.4 mm; the retract must start braking that far below.
    let p = spring_plate("");
    let mut core = saac_console::control::ControlCore::new(&p.core_params(), Mode::Run);
    let mut sim = saac_console::sim::Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
    let mut top = f64::NEG_INFINITY;
    for n in 0..8000u64 {
        if n == 1200 {
            core.command(saac_console::control::CoreCommand::Retract).unwrap();
        }
        let c = core.step(n as f64 * p.control.period_s, sim.measure());
        sim.advance(c.x_c_m);
        top = top.max(c.x_c_m);
    }
    let safe = p.safe_x_m();
    // The period grid leaves at most one period's speed step, a·T² = 12.5 µm (it was 0.4 mm
    // before the retract braked in time).
    let a_t2 = 0.5 * p.control.period_s * p.control.period_s;
    assert!(
        top <= safe + a_t2,
        "went {} mm past the safe height",
        (top - safe) * 1e3
    );
    assert!(
        (core.x_c_m() - safe).abs() <= a_t2,
        "came to rest at {} m",
        core.x_c_m()
    );
}

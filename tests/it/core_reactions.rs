//! The core's safe reactions to each typed fault (docs/faults.md), with the timing worked
//! out by hand: bad feedback holds, then retracts; a limit hit warns, repeated hits hold;
//! an estimate out of bounds freezes the estimator and falls back to AC; an overload
//! retracts; faults raised by the engine hold. After any of them the core keeps producing
//! cycles, ClearFaults clears the latch and leaves the mode, and only Start runs again.

use crate::common;

use common::{s1, Loop, TableI, T_S};
use saac_console::control::{CoreCommand, Feedback, Refused};
use saac_console::cycle::{ControllerKind, Cycle, Faults, Mode};
use saac_console::event::{self, Event, EventKind, Level};

/// One closed-loop period whose feedback `tamper` may spoil before the core sees it.
fn period(l: &mut Loop, tamper: impl FnOnce(&mut Feedback)) -> Cycle {
    let mut fb = l.sim.measure();
    tamper(&mut fb);
    let c = l.core.step(l.n as f64 * T_S, fb);
    l.sim.advance(c.x_c_m);
    l.n += 1;
    c
}

/// `periods` clean periods, appended to `cycles`.
fn run(l: &mut Loop, periods: usize, cycles: &mut Vec<Cycle>) {
    for _ in 0..periods {
        cycles.push(period(l, |_| {}));
    }
}

/// The events the cycle sequence shows, as the log and the console derive them.
fn events(cycles: &[Cycle]) -> Vec<Event> {
    let mut out = vec![];
    for w in cycles.windows(2) {
        event::changes(&w[0], &w[1], &mut |e| out.push(e));
    }
    out
}

fn limit_hits(cycles: &[Cycle]) -> Vec<(f64, Faults)> {
    events(cycles)
        .into_iter()
        .filter_map(|e| match e.kind {
            EventKind::LimitHit(f) => Some((e.t_s, f)),
            _ => None,
        })
        .collect()
}

fn mode_changes(cycles: &[Cycle]) -> Vec<(u64, Mode, Mode)> {
    cycles
        .windows(2)
        .filter(|w| w[0].mode != w[1].mode)
        .map(|w| (w[1].n, w[0].mode, w[1].mode))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Bad feedback: hold, then retract.
//
// Profile: S1 (SAAC), safe height −0.24 m, retract 0.02 m/s = 0.1 mm a period, speed limit
// 0.05 m/s = 0.25 mm a period, bad_data_hold_s = 0.1 s = 20 periods at T = 5 ms.
// Bad reading at period N = 600 (3 s, tracking near x = −0.28):
//   cycles N .. N+19:  Hold, x_c exactly the command of period N−1;
//   cycle  N+20:       Retract, x_c = held + 0.1 mm;
//   then 0.1 mm a period up to −0.24 m: (−0.24 − (−0.28)) / 1e-4 ≈ 400 periods, and there.
// ---------------------------------------------------------------------------------------

const BAD_AT: usize = 600;
const HOLD_PERIODS: usize = 20;
const RETRACT_M_PER_PERIOD: f64 = 0.02 * T_S;
const V_MAX_M_PER_S: f64 = 0.05;
const SAFE_X_M: f64 = -0.24;

fn bad_data_profile() -> TableI {
    TableI {
        safe_x_m: Some(SAFE_X_M),
        retract_speed_m_per_s: Some(0.02),
        limits: format!(
            "v_max_m_per_s = {V_MAX_M_PER_S:?}\nsensor_range_n = 500.0\nposition_range_m = [-0.5, 0.0]"
        ),
        safety: "bad_data_hold_s = 0.1".into(),
        ..TableI::default()
    }
}

#[derive(Debug, Clone, Copy)]
enum Spoil {
    ForceNan,
    ForceBeyondRange,
    PositionInf,
    PositionImplausible,
}

impl Spoil {
    fn apply(self, fb: &mut Feedback) {
        match self {
            Spoil::ForceNan => fb.f_n = f64::NAN,
            Spoil::ForceBeyondRange => fb.f_n = 600.0,
            Spoil::PositionInf => fb.x_m = f64::INFINITY,
            Spoil::PositionImplausible => fb.x_m = 0.5,
        }
    }
    fn fault(self) -> Faults {
        match self {
            Spoil::ForceNan | Spoil::ForceBeyondRange => Faults::BAD_FORCE,
            Spoil::PositionInf | Spoil::PositionImplausible => Faults::BAD_POSITION,
        }
    }
}

#[test]
fn bad_feedback_holds_then_retracts_at_the_exact_period() {
    // (what goes bad, for how many periods): a glitch that recovers retracts all the same.
    let cases = [
        (Spoil::ForceNan, 3),
        (Spoil::ForceBeyondRange, usize::MAX),
        (Spoil::PositionInf, 1),
        (Spoil::PositionImplausible, usize::MAX),
    ];
    for (spoil, bad_periods) in cases {
        let mut l = Loop::new(&bad_data_profile().build());
        let mut cycles = vec![];
        run(&mut l, BAD_AT, &mut cycles);
        for k in 0..HOLD_PERIODS + 600 {
            let c = period(&mut l, |fb| {
                if k < bad_periods {
                    spoil.apply(fb)
                }
            });
            cycles.push(c);
        }
        let what = format!("{spoil:?} for {bad_periods} periods");
        assert!(cycles[..BAD_AT]
            .iter()
            .all(|c| c.mode == Mode::Run && c.faults.is_empty()));
        let held = cycles[BAD_AT - 1].x_c_m;
        assert!(held < -0.275, "{what}: in contact before, x_c = {held}");
        for c in &cycles[BAD_AT..BAD_AT + HOLD_PERIODS] {
            assert_eq!(c.mode, Mode::Hold, "{what}: period {}", c.n);
            assert_eq!(c.x_c_m, held, "{what}: period {} moved in the hold", c.n);
            assert!(c.faults.contains(spoil.fault()), "{what}: {:?}", c.faults);
        }
        let first = &cycles[BAD_AT + HOLD_PERIODS];
        assert_eq!(first.mode, Mode::Retract, "{what}");
        assert!(
            (first.x_c_m - held - RETRACT_M_PER_PERIOD).abs() < 1e-12,
            "{what}: first retract step {:e}",
            first.x_c_m - held
        );
        // The whole way: no jump, the retract at its speed, up to the safe height, and the
        // fault stays latched.
        let mut moving = 0;
        for w in cycles.windows(2) {
            let dx = w[1].x_c_m - w[0].x_c_m;
            assert!(
                dx.abs() <= V_MAX_M_PER_S * T_S + 1e-15,
                "{what}: period {}: {dx:e}",
                w[1].n
            );
            if w[1].mode == Mode::Retract {
                assert!(
                    (0.0..=RETRACT_M_PER_PERIOD + 1e-12).contains(&dx),
                    "{what}: period {}: retract step {dx:e}",
                    w[1].n
                );
                if w[0].x_c_m < SAFE_X_M - RETRACT_M_PER_PERIOD {
                    assert!(
                        (dx - RETRACT_M_PER_PERIOD).abs() < 1e-12,
                        "{what}: period {}",
                        w[1].n
                    );
                }
                moving += u32::from(dx > 0.0);
            }
        }
        let last = cycles[cycles.len() - 1];
        assert_eq!(last.mode, Mode::Retract, "{what}");
        assert_eq!(last.x_c_m, SAFE_X_M, "{what}: stops at the safe height");
        assert!(last.faults.contains(spoil.fault()), "{what}: {:?}", last.faults);
        assert!(
            (395..=405).contains(&moving),
            "{what}: {moving} periods of motion"
        );
        // The same story in the events: run → hold with the fault at N, hold → retract at N + 20.
        let n0 = BAD_AT as u64;
        assert_eq!(
            mode_changes(&cycles),
            vec![
                (n0, Mode::Run, Mode::Hold),
                (n0 + HOLD_PERIODS as u64, Mode::Hold, Mode::Retract)
            ],
            "{what}"
        );
        let faults: Vec<_> = events(&cycles)
            .into_iter()
            .filter(|e| matches!(e.kind, EventKind::FaultRaised(_)))
            .map(|e| (e.t_s, e.kind, e.level()))
            .collect();
        assert_eq!(
            faults,
            vec![(
                n0 as f64 * T_S,
                EventKind::FaultRaised(spoil.fault()),
                Level::Error
            )],
            "{what}"
        );
    }
}

#[test]
fn bad_feedback_with_no_hold_time_retracts_at_once() {
    let p = TableI {
        safety: "bad_data_hold_s = 0.0".into(),
        ..bad_data_profile()
    }
    .build();
    let mut l = Loop::new(&p);
    let before = l.run(BAD_AT as u64);
    let c = period(&mut l, |fb| fb.f_n = f64::NAN);
    assert_eq!(c.mode, Mode::Retract);
    assert!((c.x_c_m - before.x_c_m - RETRACT_M_PER_PERIOD).abs() < 1e-12);
}

#[test]
fn clear_faults_disarms_the_retract_and_leaves_the_mode_until_start() {
    let mut l = Loop::new(&bad_data_profile().build());
    let mut cycles = vec![];
    run(&mut l, BAD_AT, &mut cycles);
    // One bad period, then clear 5 periods into the hold: the latch goes, the hold stays,
    // and no retract comes at N + 20 (nothing is bad any more).
    cycles.push(period(&mut l, |fb| fb.f_n = f64::NAN));
    run(&mut l, 4, &mut cycles);
    l.core.command(CoreCommand::ClearFaults).expect("clear");
    run(&mut l, 100, &mut cycles);
    let held = cycles[BAD_AT - 1].x_c_m;
    for c in &cycles[BAD_AT..] {
        assert_eq!(c.mode, Mode::Hold, "period {}", c.n);
        assert_eq!(c.x_c_m, held, "period {}", c.n);
    }
    assert!(cycles[BAD_AT + 4].faults.contains(Faults::BAD_FORCE));
    assert!(cycles[BAD_AT + 5..].iter().all(|c| c.faults.is_empty()));

    // Start runs again; new bad data arms a new hold-then-retract from its own period.
    l.core.command(CoreCommand::Start).expect("start");
    run(&mut l, 200, &mut cycles);
    assert!(cycles[cycles.len() - 200..].iter().all(|c| c.mode == Mode::Run));
    let n1 = cycles.len();
    // Bad all along this time, and cleared 5 periods in: still bad, so the next period
    // latches it again and the retract is due 20 periods after that one.
    for k in 0..HOLD_PERIODS + 20 {
        if k == 5 {
            l.core.command(CoreCommand::ClearFaults).expect("clear");
        }
        cycles.push(period(&mut l, |fb| fb.f_n = f64::NAN));
    }
    let held = cycles[n1 - 1].x_c_m;
    for (k, c) in cycles[n1..].iter().enumerate() {
        assert!(c.faults.contains(Faults::BAD_FORCE), "k = {k}");
        let want = if k < 5 + HOLD_PERIODS {
            Mode::Hold
        } else {
            Mode::Retract
        };
        assert_eq!(c.mode, want, "k = {k}");
        if want == Mode::Hold {
            assert_eq!(c.x_c_m, held, "k = {k}");
        }
    }
    // Cleared after the retract was ordered: the retract goes on until Start.
    l.core.command(CoreCommand::ClearFaults).expect("clear");
    let c = l.period();
    assert_eq!((c.mode, c.faults), (Mode::Retract, Faults::NONE));
    assert!(c.x_c_m > cycles[cycles.len() - 1].x_c_m);
    assert_eq!(l.core.command(CoreCommand::Start), Ok(()));
    assert_eq!(l.period().mode, Mode::Run);
}

#[test]
fn an_operator_hold_after_the_retract_is_kept() {
    // The retract is the reaction, once; the operator may stop it, and bad data that goes
    // on does not order it again until the faults are cleared.
    let mut l = Loop::new(&bad_data_profile().build());
    l.run(BAD_AT as u64);
    let bad = |fb: &mut Feedback| fb.f_n = f64::NAN;
    for _ in 0..HOLD_PERIODS + 10 {
        period(&mut l, bad);
    }
    assert_eq!(l.core.mode(), Mode::Retract);
    l.core.command(CoreCommand::Hold).expect("hold");
    let held = period(&mut l, bad);
    for _ in 0..200 {
        let c = period(&mut l, bad);
        assert_eq!((c.mode, c.x_c_m), (Mode::Hold, held.x_c_m));
    }
    assert_eq!(l.core.command(CoreCommand::Start), Err(Refused::Faulted));
}

#[test]
fn an_overload_retracts_at_once() {
    // force_max 30 N: a reading of 40 N at N latches FORCE_LIMIT and retracts in that very
    // period, 0.1 mm up (no acceleration limit to turn round against).
    let p = TableI {
        limits: "force_max_n = 30.0".into(),
        ..bad_data_profile()
    }
    .build();
    let mut l = Loop::new(&p);
    let before = l.run(BAD_AT as u64);
    let c = period(&mut l, |fb| fb.f_n = 40.0);
    assert!(c.faults.contains(Faults::FORCE_LIMIT));
    assert_eq!(c.mode, Mode::Retract);
    assert!((c.x_c_m - before.x_c_m - RETRACT_M_PER_PERIOD).abs() < 1e-12);
    // Good readings again do not bring it back: Retract until cleared and started.
    let c = l.run(50);
    assert_eq!(c.mode, Mode::Retract);
    assert_eq!(l.core.command(CoreCommand::Start), Err(Refused::Faulted));
}

// ---------------------------------------------------------------------------------------
// Limits: one hit clamps and warns; `limit_hits_to_hold` consecutive ones hold.
// ---------------------------------------------------------------------------------------

#[test]
fn a_single_limit_hit_warns_once_and_latches_nothing() {
    // AC with the reference of eq. 8 (x_d = x_e − f_d / k_e = −0.28) settles at rest with
    // f_e = f_d. Then one reading 100 N too high (a knock on the tool): u = e_f falls by
    // 100 N for one period, so ė jumps by T · 100 / m = 0.1 m/s and x_c would rise at
    // 0.1 m/s. The speed limit 0.07 m/s clamps that period. The next one the rate has
    // decayed by 1 − b T / m = 0.4 to about 0.04 m/s: under the limit, no second hit.
    let p = TableI {
        controller: "ac",
        ac_x_d_m: Some(-0.28),
        limits: "v_max_m_per_s = 0.07".into(),
        ..TableI::default()
    }
    .build();
    let mut l = Loop::new(&p);
    let mut cycles = vec![];
    run(&mut l, 3000, &mut cycles);
    assert!(
        cycles.iter().all(|c| c.limited.is_empty()),
        "the settling is not clamped"
    );
    cycles.push(period(&mut l, |fb| fb.f_n += 100.0));
    run(&mut l, 400, &mut cycles);
    let hits: Vec<u64> = cycles
        .iter()
        .filter(|c| !c.limited.is_empty())
        .map(|c| c.n)
        .collect();
    assert_eq!(hits, vec![3000], "exactly the knock's period is clamped");
    let knock = &cycles[3000];
    assert_eq!(knock.limited, Faults::SPEED_LIMIT);
    assert!((knock.x_c_m - cycles[2999].x_c_m - 0.07 * T_S).abs() < 1e-12);
    assert!(cycles.iter().all(|c| c.faults.is_empty() && c.mode == Mode::Run));
    assert_eq!(limit_hits(&cycles), vec![(3000.0 * T_S, Faults::SPEED_LIMIT)]);
    let warning = events(&cycles)
        .into_iter()
        .find(|e| matches!(e.kind, EventKind::LimitHit(_)))
        .expect("a LimitHit event");
    assert_eq!(warning.level(), Level::Warning);
    assert_eq!(warning.message(), "limit speed_limit");
}

/// S1 under AC with a box whose floor, −0.26 m, is above the surface (−0.27): the law
/// keeps asking to go lower, so once x_c reaches the floor every period is clamped.
fn box_floor_profile(hits: u32) -> TableI {
    TableI {
        controller: "ac",
        limits: "box_m = [-0.26, -0.20]".into(),
        safety: format!("limit_hits_to_hold = {hits}"),
        ..TableI::default()
    }
}

#[test]
fn repeated_limit_hits_latch_and_hold_at_exactly_that_period() {
    const HITS: usize = 10;
    let mut l = Loop::new(&box_floor_profile(HITS as u32).build());
    let mut cycles = vec![];
    run(&mut l, 600, &mut cycles);
    let first = cycles
        .iter()
        .position(|c| !c.limited.is_empty())
        .expect("the box floor is reached");
    let latch = first + HITS - 1;
    for c in &cycles[first..latch] {
        assert_eq!(c.limited, Faults::WORKSPACE_LIMIT, "period {}", c.n);
        assert_eq!(c.x_c_m, -0.26, "period {}", c.n);
        assert_eq!((c.mode, c.faults), (Mode::Run, Faults::NONE), "period {}", c.n);
    }
    let c = &cycles[latch];
    // The tenth clamp latches the limit that acted (the box, not the speed limit) and
    // holds in that period: x_c stays where the ninth put it.
    assert_eq!(c.faults, Faults::WORKSPACE_LIMIT);
    assert_eq!(c.limited, Faults::WORKSPACE_LIMIT);
    assert_eq!(c.mode, Mode::Hold);
    assert_eq!(c.x_c_m, cycles[latch - 1].x_c_m);
    for c in &cycles[latch + 1..] {
        assert_eq!((c.mode, c.x_c_m), (Mode::Hold, -0.26), "period {}", c.n);
        assert!(c.limited.is_empty(), "a hold is not clamped");
        assert_eq!(c.faults, Faults::WORKSPACE_LIMIT);
    }
    // One warning when the clamping began, one error when it latched.
    let t = |n: usize| n as f64 * T_S;
    assert_eq!(limit_hits(&cycles), vec![(t(first), Faults::WORKSPACE_LIMIT)]);
    let latched: Vec<_> = events(&cycles)
        .into_iter()
        .filter(|e| matches!(e.kind, EventKind::FaultRaised(_)))
        .map(|e| (e.t_s, e.level(), e.message()))
        .collect();
    assert_eq!(
        latched,
        vec![(t(latch), Level::Error, "fault workspace_limit".to_string())]
    );
    assert_eq!(mode_changes(&cycles), vec![(latch as u64, Mode::Run, Mode::Hold)]);
    // ClearFaults leaves the hold; Start runs into the floor again and counts from zero.
    l.core.command(CoreCommand::ClearFaults).expect("clear");
    assert_eq!(l.period().mode, Mode::Hold);
    l.core.command(CoreCommand::Start).expect("start");
    let again: Vec<Cycle> = (0..HITS).map(|_| l.period()).collect();
    assert!(again[..HITS - 1]
        .iter()
        .all(|c| c.mode == Mode::Run && c.faults.is_empty()));
    assert_eq!(again[HITS - 1].mode, Mode::Hold);
    assert_eq!(again[HITS - 1].faults, Faults::WORKSPACE_LIMIT);
}

#[test]
fn an_interrupted_streak_starts_again() {
    // Nine clamped periods, an operator hold of one period, a resume: the count restarts,
    // so it takes ten more clamped periods, not one, to latch.
    const HITS: usize = 10;
    let mut l = Loop::new(&box_floor_profile(HITS as u32).build());
    let mut c = l.period();
    while c.limited.is_empty() {
        c = l.period();
    }
    for _ in 1..HITS - 1 {
        c = l.period();
    }
    assert_eq!((c.mode, c.faults), (Mode::Run, Faults::NONE));
    l.core.command(CoreCommand::Hold).expect("hold");
    assert!(l.period().limited.is_empty());
    l.core.command(CoreCommand::Start).expect("start");
    for k in 0..HITS {
        let c = l.period();
        assert_eq!(c.limited, Faults::WORKSPACE_LIMIT, "k = {k}");
        let want = if k < HITS - 1 { Mode::Run } else { Mode::Hold };
        assert_eq!(c.mode, want, "k = {k}");
    }
}

// ---------------------------------------------------------------------------------------
// Estimate out of bounds: freeze the estimator, fall back to AC at the x_d in effect.
// ---------------------------------------------------------------------------------------

#[test]
fn an_estimate_clamp_falls_back_to_ac_by_hand() {
    // The first two periods of S1 under SAAC (tests/it/core_by_hand.rs), with k̂ clamped to
    // [1499.9999, 1600]. Period 0: ε = 0, nothing changes. Period 1 would take k̂ to
    // 1499.999 655 998, below the clamp: the update is dropped, k̂ = 1500 and x̂ = −0.25
    // stay, AC takes x_d = −0.25 − 1/150, and the input is AC's u = e_f = 10 N:
    //   e = −0.006 483 333, ė = 0.036 666 67 (period 0)
    //   ë = (10 − 600 · 0.036 666 67 + 1000 · 0.006 483 333) / 5 = (10 − 22 + 6.483 333)/5
    //     = −1.103 333
    //   ė = 0.036 666 67 − 0.005 · 1.103 333 = 0.031 15
    //   e = −0.006 483 333 + 0.005 · 0.031 15 = −0.006 327 583
    //   x_c = x_d − e = −0.256 666 667 + 0.006 327 583 = −0.250 339 083
    let p = TableI {
        k_hat_range_n_per_m: [1499.9999, 1600.0],
        ..TableI::default()
    }
    .build();
    let mut core = saac_console::control::ControlCore::new(&p.core_params(), Mode::Run);
    let c0 = core.step(0.0, Feedback { x_m: -0.25, f_n: 0.0 });
    assert_eq!((c0.controller, c0.faults), (ControllerKind::Saac, Faults::NONE));
    let c1 = core.step(
        T_S,
        Feedback {
            x_m: c0.x_c_m,
            f_n: 0.0,
        },
    );
    assert_eq!(c1.controller, ControllerKind::Ac);
    assert_eq!(c1.faults, Faults::ESTIMATE_BOUND);
    assert_eq!(c1.mode, Mode::Run, "the loop goes on");
    assert_eq!(c1.k_hat_n_per_m, 1500.0);
    assert_eq!(c1.x_hat_m, -0.25);
    assert_eq!(c1.x_d_m, c0.x_d_m);
    assert!(
        (c1.eps_n - 0.275).abs() < 1e-9,
        "ε of the dropped update is still shown"
    );
    assert!(
        (c1.de_m_per_s - 0.031_15).abs() < 1e-12,
        "ė = {:e}",
        c1.de_m_per_s
    );
    assert!((c1.e_m + 0.006_327_583_333).abs() < 1e-12, "e = {:e}", c1.e_m);
    assert!(
        (c1.x_c_m + 0.250_339_083_333).abs() < 1e-12,
        "x_c = {:e}",
        c1.x_c_m
    );
    // Frozen from then on.
    let mut x = c1.x_c_m;
    for n in 2..50 {
        let c = core.step(n as f64 * T_S, Feedback { x_m: x, f_n: 0.0 });
        assert_eq!((c.k_hat_n_per_m, c.x_hat_m, c.x_d_m), (1500.0, -0.25, c0.x_d_m));
        assert_eq!(c.controller, ControllerKind::Ac);
        x = c.x_c_m;
    }
}

/// S1 under SAAC with k̂ clamped to [1499, 1501]: in free space k̂ falls (dk̂/dt = α x ε,
/// x < 0, ε > 0), to 1499 about 0.3 s into the approach, just before contact.
fn tight_estimate_profile() -> TableI {
    TableI {
        k_hat_range_n_per_m: [1499.0, 1501.0],
        ..TableI::default()
    }
}

#[test]
fn an_estimate_clamp_freezes_the_estimator_and_switches_bumplessly() {
    let mut l = Loop::new(&tight_estimate_profile().build());
    let mut cycles = vec![];
    run(&mut l, 2000, &mut cycles);
    let at = cycles
        .iter()
        .position(|c| c.faults.contains(Faults::ESTIMATE_BOUND))
        .expect("the clamp acts");
    let c = cycles[at];
    assert!(c.t_s > 0.05 && c.f_e_n == 0.0, "during the approach: {c:?}");
    assert!(cycles[..at].iter().all(|c| c.controller == ControllerKind::Saac));
    assert!(cycles[at..].iter().all(|c| c.controller == ControllerKind::Ac));
    // Frozen at the last in-range values, from the switch on; x_d is the one in effect.
    let prev = cycles[at - 1];
    // Just above the floor: less than the one update (T |α x ε|) that would have crossed it.
    let one_update = T_S * (c.x_m * c.eps_n).abs();
    assert!(
        prev.k_hat_n_per_m > 1499.0 && prev.k_hat_n_per_m - 1499.0 < one_update,
        "{prev:?} {c:?}"
    );
    for c in &cycles[at..] {
        assert_eq!(c.k_hat_n_per_m, prev.k_hat_n_per_m, "period {}", c.n);
        assert_eq!(c.x_hat_m, prev.x_hat_m, "period {}", c.n);
        assert_eq!(c.x_d_m, prev.x_d_m, "period {}", c.n);
        assert_eq!((c.mode, c.faults), (Mode::Run, Faults::ESTIMATE_BOUND));
    }
    // Bumpless: the step at the switch is no larger than the steps around it.
    let dx = |n: usize| (cycles[n].x_c_m - cycles[n - 1].x_c_m).abs();
    let around = (at - 5..at).chain(at + 1..=at + 5).map(dx).fold(0.0, f64::max);
    assert!(
        dx(at) <= around + 1e-9,
        "|Δx_c| at the switch {:e}, around {around:e}",
        dx(at)
    );
    // AC goes on with the frozen reference. Here that reference is the one of the approach,
    // x_d = −0.2593, so in free space AC settles where k e = e_f = f_d (eq. 3 at rest):
    // x_c = x_d − f_d / k = x_d − 0.01 = −0.2693 m, 0.7 mm short of the surface at −0.27.
    // Safe, and what the table in docs/faults.md says: the operator sees no contact.
    let last = cycles[cycles.len() - 1];
    assert!(
        (last.x_c_m - (prev.x_d_m - 0.01)).abs() < 1e-5,
        "AC at rest: {last:?}"
    );
    assert_eq!(last.f_e_n, 0.0);
    assert_eq!(last.faults, Faults::ESTIMATE_BOUND);
    let switches: Vec<_> = events(&cycles)
        .into_iter()
        .filter(|e| {
            matches!(
                e.kind,
                EventKind::ControllerSwitched { .. } | EventKind::FaultRaised(_)
            )
        })
        .map(|e| e.kind)
        .collect();
    assert_eq!(
        switches,
        vec![
            EventKind::ControllerSwitched {
                from: ControllerKind::Saac,
                to: ControllerKind::Ac
            },
            EventKind::FaultRaised(Faults::ESTIMATE_BOUND)
        ]
    );
}

#[test]
fn the_adaptive_laws_wait_for_clear_faults_after_an_estimate_clamp() {
    let mut l = Loop::new(&tight_estimate_profile().build());
    let mut c = l.period();
    while !c.faults.contains(Faults::ESTIMATE_BOUND) {
        c = l.period();
    }
    let frozen = (c.k_hat_n_per_m, c.x_hat_m);
    for k in [ControllerKind::Saac, ControllerKind::Aac] {
        assert_eq!(
            l.core.command(CoreCommand::SetController(k)),
            Err(Refused::Faulted)
        );
    }
    assert_eq!(
        l.core.command(CoreCommand::SetController(ControllerKind::Ac)),
        Ok(())
    );
    let c = l.period();
    assert_eq!(c.controller, ControllerKind::Ac);
    assert_eq!((c.k_hat_n_per_m, c.x_hat_m), frozen);
    // Start is refused while it is latched (as with any fault); a hold and a resume
    // therefore need ClearFaults, which also thaws the estimator.
    l.core.command(CoreCommand::Hold).expect("hold");
    l.period();
    assert_eq!(l.core.command(CoreCommand::Start), Err(Refused::Faulted));
    l.core.command(CoreCommand::ClearFaults).expect("clear");
    assert_eq!(l.core.command(CoreCommand::Start), Ok(()));
    // Cleared: the operator may go back to SAAC, accepted at once. The estimator resumes
    // from its frozen values; here k̂ is still pushing at its floor, so the first update
    // clamps again and the core falls back to AC again, as bumplessly.
    assert_eq!(
        l.core.command(CoreCommand::SetController(ControllerKind::Saac)),
        Ok(())
    );
    assert_eq!(l.core.controller(), ControllerKind::Saac);
    let before = l.core.x_c_m();
    let c = l.period();
    assert_eq!((c.k_hat_n_per_m, c.x_hat_m), frozen);
    assert_eq!(
        (c.controller, c.faults),
        (ControllerKind::Ac, Faults::ESTIMATE_BOUND)
    );
    assert!((c.x_c_m - before).abs() < 1e-3);
}

#[test]
fn clear_faults_thaws_the_estimator_from_its_frozen_values() {
    // As in the by-hand case above, k̂ freezes at 1500, x̂ at −0.25 in period 1. After
    // ClearFaults the next update starts from there. With f_e = 5 N at x = −0.25:
    //   ε = 1500 · (−0.25 + 0.25) − 5 = −5 N
    //   dk̂/dt = α x ε = −0.25 · −5 = 1.25       → k̂ = 1500 + 0.005 · 1.25 = 1500.006 25
    //   dx̂/dt = −β (ε/k̂)((α/β) x x̂ + 1) = (5/1500)(0.0625 + 1) = 0.003 541 667
    //                                           → x̂ = −0.25 + 0.005 · 0.003 541 667 = −0.249 982 292
    // inside [1499.9999, 1600]: no clamp. The controller stays AC until the operator switches.
    let p = TableI {
        k_hat_range_n_per_m: [1499.9999, 1600.0],
        ..TableI::default()
    }
    .build();
    let mut core = saac_console::control::ControlCore::new(&p.core_params(), Mode::Run);
    let c0 = core.step(0.0, Feedback { x_m: -0.25, f_n: 0.0 });
    let c1 = core.step(
        T_S,
        Feedback {
            x_m: c0.x_c_m,
            f_n: 0.0,
        },
    );
    assert_eq!(c1.faults, Faults::ESTIMATE_BOUND);
    assert!(core.estimator_frozen());
    core.command(CoreCommand::ClearFaults).expect("clear");
    assert!(!core.estimator_frozen());
    let c2 = core.step(2.0 * T_S, Feedback { x_m: -0.25, f_n: 5.0 });
    assert_eq!(c2.faults, Faults::NONE);
    assert_eq!(c2.controller, ControllerKind::Ac);
    assert!((c2.eps_n + 5.0).abs() < 1e-12);
    assert!(
        (c2.k_hat_n_per_m - 1_500.006_25).abs() < 1e-9,
        "k̂ = {}",
        c2.k_hat_n_per_m
    );
    assert!(
        (c2.x_hat_m + 0.249_982_291_667).abs() < 1e-12,
        "x̂ = {}",
        c2.x_hat_m
    );
    // AC's reference is still the frozen one: the thawed estimates do not move x_d.
    assert_eq!(c2.x_d_m, c0.x_d_m);
}

// ---------------------------------------------------------------------------------------
// Faults the engine raises: stale feedback, backend error, deadline burst → Hold.
// ---------------------------------------------------------------------------------------

#[test]
fn faults_raised_by_the_engine_hold_until_cleared_and_started() {
    for f in [Faults::STALE_FEEDBACK, Faults::BACKEND, Faults::DEADLINE_MISS] {
        let mut l = Loop::new(&s1("saac"));
        let before = l.run(300);
        // What the engine does: latch, then Hold, before the period's step.
        l.core.raise(f);
        l.core.command(CoreCommand::Hold).expect("hold");
        // The loop keeps running: cycles keep coming, frozen, with the fault latched.
        for _ in 0..100 {
            let c = l.period();
            assert_eq!((c.mode, c.x_c_m, c.faults), (Mode::Hold, before.x_c_m, f));
        }
        assert_eq!(l.core.command(CoreCommand::Start), Err(Refused::Faulted));
        l.core.command(CoreCommand::ClearFaults).expect("clear");
        let c = l.period();
        assert_eq!((c.mode, c.faults), (Mode::Hold, Faults::NONE), "{f:?}");
        l.core.command(CoreCommand::Start).expect("start");
        assert_eq!(l.period().mode, Mode::Run);
    }
}

#[test]
fn a_raised_estimate_bound_brings_its_reaction() {
    // ESTIMATE_BOUND latched from outside means what it means from inside: AC, frozen.
    let mut l = Loop::new(&s1("saac"));
    let before = l.run(300);
    l.core.raise(Faults::ESTIMATE_BOUND);
    let c = l.period();
    assert_eq!((c.controller, c.mode), (ControllerKind::Ac, Mode::Run));
    assert_eq!(
        (c.k_hat_n_per_m, c.x_hat_m, c.x_d_m),
        (before.k_hat_n_per_m, before.x_hat_m, before.x_d_m)
    );
}

// ---------------------------------------------------------------------------------------
// The shipped default profile: limits on, and a normal run sets none of the reactions off.
// ---------------------------------------------------------------------------------------

#[test]
fn the_default_profile_runs_without_a_reaction() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let (p, _) = saac_console::profile::load(&path).expect("spring-plate loads");
    let mut l = Loop::new(&p);
    let periods = (p.metrics.duration_s / T_S).round() as u64;
    let mut longest = 0u32;
    let mut streak = 0u32;
    for _ in 0..periods {
        let c = l.period();
        assert!(c.faults.is_empty(), "t = {}: {:?}", c.t_s, c.faults);
        assert_eq!(c.mode, Mode::Run);
        streak = if c.limited.is_empty() { 0 } else { streak + 1 };
        longest = longest.max(streak);
    }
    assert!(
        longest < p.safety.limit_hits_to_hold,
        "longest clamped run {longest} periods"
    );
}

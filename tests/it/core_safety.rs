//! Property tests of the control core's safety layer: whatever the feedback and the
//! operator send, the command stays finite, in the box and within the speed limit; bad
//! feedback latches its fault, never drives the law, holds and then retracts on time; an
//! overload retracts; repeated limit hits hold; an estimate clamp freezes the estimator
//! under AC; a cycle in Hold never moves.

use crate::common;

use common::{TableI, T_S};
use proptest::prelude::*;
use saac_console::control::{ControlCore, CoreCommand, Feedback};
use saac_console::cycle::{ControllerKind, Cycle, Faults, Mode};
use saac_console::profile::{Gains, Profile};

const BOX_M: [f64; 2] = [-0.30, -0.20];
const V_MAX_M_PER_S: f64 = 0.05;
const SENSOR_RANGE_N: f64 = 500.0;
const FORCE_MAX_N: f64 = 50.0;
const POSITION_RANGE_M: [f64; 2] = [-0.5, 0.0];

fn limited_profile() -> Profile {
    limited_profile_table().build()
}

fn limited_profile_table() -> TableI {
    TableI {
        limits: format!(
            "box_m = {BOX_M:?}\nv_max_m_per_s = {V_MAX_M_PER_S:?}\na_max_m_per_s2 = 1.0\n\
             force_max_n = {FORCE_MAX_N:?}\nsensor_range_n = {SENSOR_RANGE_N:?}\n\
             position_range_m = {POSITION_RANGE_M:?}"
        ),
        ..TableI::default()
    }
}

/// The paper's profiles have no speed, force or range limits; only a box here.
fn box_only_profile() -> Profile {
    TableI {
        limits: format!("box_m = {BOX_M:?}"),
        ..TableI::default()
    }
    .build()
}

/// The limited profile with reactions that come quickly enough for a short run to see
/// them: a 4-period bad-data hold, a hold after 3 clamped periods (the acceleration limit
/// clamps often under random forces), and a k̂ range tight enough for the clamp to act.
fn reactive_profile() -> Profile {
    TableI {
        k_hat_range_n_per_m: [1499.0, 1501.0],
        safety: "bad_data_hold_s = 0.02\nlimit_hits_to_hold = 3".into(),
        ..limited_profile_table()
    }
    .build()
}

/// Kinds of bad reading. The three cores of a lockstep run each get a different kind from
/// the same class, so a difference in their commands would show the bad value was used.
#[derive(Debug, Clone, Copy)]
enum Bad {
    /// NaN, +inf, −inf: bad whatever the profile.
    NonFinite,
    /// ±1e12 or just outside the plausible range: bad only where the profile has a range.
    OutOfRange(f64),
}

#[derive(Debug, Clone, Copy)]
enum Reading {
    Good(f64),
    Bad(Bad),
}

/// What a reading becomes in core `i` of the lockstep run; `range` is the profile's
/// plausible range for this channel, if it has one.
fn value(r: Reading, i: usize, range: Option<[f64; 2]>) -> f64 {
    match r {
        Reading::Good(v) => v,
        Reading::Bad(Bad::NonFinite) => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][i % 3],
        Reading::Bad(Bad::OutOfRange(d)) => match range {
            Some([lo, hi]) => [1e12, hi + d, lo - d][i % 3],
            None => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][i % 3],
        },
    }
}

fn reading(good: impl Strategy<Value = f64>) -> impl Strategy<Value = Reading> {
    prop_oneof![
        8 => good.prop_map(Reading::Good),
        1 => Just(Reading::Bad(Bad::NonFinite)),
        // Distances over many decades: just outside the range matters most.
        1 => prop_oneof![1e-9..1e-3f64, 1e-3..100.0f64, 100.0..1e6f64]
            .prop_map(|d| Reading::Bad(Bad::OutOfRange(d))),
    ]
}

/// Any f64 an operator or a broken client could send.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
        Just(1e300),
        Just(-1e12),
        -100.0..100.0f64,
        any::<f64>(),
    ]
}

fn gains() -> impl Strategy<Value = Gains> {
    let plausible = (
        0.1..50.0f64,
        0.0..3000.0f64,
        0.0..5000.0f64,
        0.0..10.0f64,
        0.0..1.0f64,
        0.01..10.0f64,
        0.01..10.0f64,
    );
    let wild = (
        any_number(),
        any_number(),
        any_number(),
        any_number(),
        any_number(),
        any_number(),
        any_number(),
    );
    prop_oneof![plausible, wild].prop_map(|(m, b, k, k_p, k_d, alpha, beta)| Gains {
        m_kg: m,
        b_n_s_per_m: b,
        k_n_per_m: k,
        k_p,
        k_d_s: k_d,
        alpha,
        beta,
    })
}

fn command() -> impl Strategy<Value = CoreCommand> {
    prop_oneof![
        3 => Just(CoreCommand::Start),
        1 => Just(CoreCommand::Hold),
        1 => Just(CoreCommand::Retract),
        1 => prop::sample::select(ControllerKind::ALL.to_vec()).prop_map(CoreCommand::SetController),
        1 => prop_oneof![any_number(), 1.0..49.0f64].prop_map(CoreCommand::SetForce),
        1 => gains().prop_map(CoreCommand::SetGains),
        1 => prop_oneof![Just(0u32), 1..20u32, any::<u32>()].prop_map(CoreCommand::Tare),
        2 => Just(CoreCommand::ClearFaults),
    ]
}

#[derive(Debug, Clone)]
struct Period {
    x: Reading,
    f: Reading,
    /// Applied at the boundary before the period.
    commands: Vec<CoreCommand>,
}

fn period() -> impl Strategy<Value = Period> {
    (
        // Positions around the box, some outside it but still plausible.
        reading(-0.35..-0.15f64),
        // Forces from a little negative (noise, bias) to above the force limit.
        reading(prop_oneof![4 => -2.0..30.0f64, 1 => -20.0..120.0f64]),
        prop_oneof![3 => Just(vec![]), 1 => prop::collection::vec(command(), 1..3)],
    )
        .prop_map(|(x, f, commands)| Period { x, f, commands })
}

fn periods() -> impl Strategy<Value = Vec<Period>> {
    prop::collection::vec(period(), 100..600)
}

/// Everything in a cycle the law computed (not the raw feedback it echoes), bit for bit.
fn law_bits(c: &Cycle) -> impl PartialEq + std::fmt::Debug {
    (
        [
            c.x_c_m,
            c.x_d_m,
            c.e_m,
            c.de_m_per_s,
            c.k_hat_n_per_m,
            c.x_hat_m,
            c.f_d_n,
            c.e_f_n,
            c.de_f_n_per_s,
            c.eps_n,
            c.f_hat_n,
        ]
        .map(f64::to_bits),
        c.mode,
        c.phase,
        c.controller,
        c.faults,
        c.limited,
    )
}

fn in_range(v: f64, r: Option<[f64; 2]>) -> bool {
    v.is_finite() && r.is_none_or(|[lo, hi]| v >= lo && v <= hi)
}

/// Run three cores in lockstep that differ only in the bad values, and check each period.
fn check_run(p: &Profile, periods: &[Period]) -> Result<(), TestCaseError> {
    let l = p.limits;
    let box_m = l.box_m.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    let force_range = l.sensor_range_n.map(|r| [-r, r]);
    let mut cores: Vec<ControlCore> = (0..3)
        .map(|_| ControlCore::new(&p.core_params(), Mode::Idle))
        .collect();
    let mut prev_x_c = p.start.x_m;
    let mut prev_faults = Faults::NONE;
    let mut prev_estimates = (p.control.k_hat0_n_per_m, p.control.x_hat0_m);
    // The reactions' clocks, kept from the cycles alone.
    let hits_to_hold = p.safety.limit_hits_to_hold.max(1);
    let hold_periods = (p.safety.bad_data_hold_s / T_S).round() as usize;
    let mut bad_data = BadData::Clear;
    let mut streak = 0u32;
    for (n, per) in periods.iter().enumerate() {
        let mut cleared = false;
        for cmd in &per.commands {
            let r0 = cores[0].command(*cmd);
            for core in &mut cores[1..] {
                prop_assert_eq!(&core.command(*cmd), &r0, "period {}: {:?}", n, cmd);
            }
            cleared |= *cmd == CoreCommand::ClearFaults;
        }
        let tare_n = cores[0].tare_offset_n();
        let t_s = n as f64 * T_S;
        let cycles: Vec<Cycle> = cores
            .iter_mut()
            .enumerate()
            .map(|(i, core)| {
                let fb = Feedback {
                    x_m: value(per.x, i, l.position_range_m),
                    f_n: value(per.f, i, force_range),
                };
                core.step(t_s, fb)
            })
            .collect();
        let c = &cycles[0];
        let raw_x = value(per.x, 0, l.position_range_m);
        let raw_f = value(per.f, 0, force_range);
        for other in &cycles[1..] {
            prop_assert_eq!(
                law_bits(other),
                law_bits(c),
                "period {}: bad value reached the law",
                n
            );
        }

        let x_c = c.x_c_m;
        prop_assert!(x_c.is_finite(), "period {}: x_c = {}", n, x_c);
        prop_assert!(
            x_c >= box_m[0] && x_c <= box_m[1],
            "period {}: x_c = {} outside the box",
            n,
            x_c
        );
        prop_assert_eq!(x_c.to_bits(), cores[0].x_c_m().to_bits());
        if let Some(v) = l.v_max_m_per_s {
            let dx = (x_c - prev_x_c).abs();
            prop_assert!(dx <= v * T_S + 1e-12, "period {}: |Δx_c| = {:e}", n, dx);
        }

        // Latched faults stay until cleared.
        if !cleared {
            prop_assert!(
                c.faults.contains(prev_faults) || prev_faults.is_empty(),
                "period {}: fault unlatched",
                n
            );
        }
        let bad_force = !in_range(raw_f, force_range);
        let bad_position = !in_range(raw_x, l.position_range_m);
        if bad_force {
            prop_assert!(
                c.faults.contains(Faults::BAD_FORCE),
                "period {}: f = {} not flagged",
                n,
                raw_f
            );
        }
        if bad_position {
            prop_assert!(
                c.faults.contains(Faults::BAD_POSITION),
                "period {}: x = {} not flagged",
                n,
                raw_x
            );
        }
        if bad_force || bad_position {
            prop_assert!(c.mode != Mode::Run, "period {}: running on bad data", n);
            // Frozen, or moving up (away from the surface) under a retract.
            let ok = x_c == prev_x_c || (c.mode == Mode::Retract && x_c >= prev_x_c);
            prop_assert!(
                ok,
                "period {}: bad data moved x_c {} → {} in {:?}",
                n,
                prev_x_c,
                x_c,
                c.mode
            );
        }
        if !bad_force {
            if let Some(max) = l.force_max_n {
                if raw_f - tare_n > max {
                    prop_assert!(
                        c.faults.contains(Faults::FORCE_LIMIT),
                        "period {}: overload not latched",
                        n
                    );
                    prop_assert_eq!(c.mode, Mode::Retract, "period {}: overload does not retract", n);
                }
            }
        }
        if c.mode == Mode::Retract {
            prop_assert!(
                x_c >= prev_x_c,
                "period {}: retract moved down {} → {}",
                n,
                prev_x_c,
                x_c
            );
        }
        // A cycle in Hold or Idle never moves, whatever put it there.
        if matches!(c.mode, Mode::Hold | Mode::Idle) {
            prop_assert_eq!(x_c, prev_x_c, "period {}: {:?} moved", n, c.mode);
        }

        // Bad data: Hold at the first bad period, Retract exactly `hold_periods` later,
        // whether or not the data came back; ClearFaults disarms it.
        if cleared {
            bad_data = BadData::Clear;
        }
        if (bad_force || bad_position) && bad_data == BadData::Clear {
            bad_data = BadData::Holding(n);
        }
        if let BadData::Holding(n0) = bad_data {
            if n == n0 + hold_periods {
                prop_assert_eq!(
                    c.mode,
                    Mode::Retract,
                    "period {}: no retract after bad data at {}",
                    n,
                    n0
                );
                bad_data = BadData::Retracted;
            } else {
                prop_assert!(
                    matches!(c.mode, Mode::Hold | Mode::Retract),
                    "period {}: {:?} while holding on bad data from {}",
                    n,
                    c.mode,
                    n0
                );
            }
        }

        // Limits: `hits_to_hold` consecutive clamped Run periods latch what acted and hold
        // in the last of them (the only way a Hold cycle shows a limit); fewer latch nothing.
        let new_faults = c
            .faults
            .newly_set(if cleared { Faults::NONE } else { prev_faults });
        let limit_faults = Faults::WORKSPACE_LIMIT.union(Faults::SPEED_LIMIT);
        if !c.limited.is_empty() && c.mode == Mode::Run {
            prop_assert!(
                streak + 1 < hits_to_hold,
                "period {}: clamped {} times, no hold",
                n,
                streak + 1
            );
            prop_assert!(
                !new_faults.intersects(limit_faults),
                "period {}: a hit latched",
                n
            );
            streak += 1;
        } else if !c.limited.is_empty() && c.mode == Mode::Hold {
            prop_assert_eq!(
                streak + 1,
                hits_to_hold,
                "period {}: held after {} hits",
                n,
                streak + 1
            );
            prop_assert!(
                c.faults.contains(c.limited),
                "period {}: {:?} acted, {:?} latched",
                n,
                c.limited,
                c.faults
            );
            streak = 0;
        } else {
            prop_assert!(
                !new_faults.intersects(limit_faults),
                "period {}: {:?} latched without a run of hits",
                n,
                new_faults
            );
            streak = 0;
        }

        // Estimate out of bounds: AC, with k̂ and x̂ exactly as the period before, for as
        // long as it is latched (so a switch back to AAC/SAAC is refused).
        let estimates = (c.k_hat_n_per_m, c.x_hat_m);
        if c.faults.contains(Faults::ESTIMATE_BOUND) {
            prop_assert_eq!(c.controller, ControllerKind::Ac, "period {}", n);
            prop_assert_eq!(estimates, prev_estimates, "period {}: estimator not frozen", n);
        }
        let [k_lo, k_hi] = p.control.k_hat_range_n_per_m;
        prop_assert!(c.k_hat_n_per_m >= k_lo && c.k_hat_n_per_m <= k_hi, "period {}", n);

        prev_x_c = x_c;
        prev_faults = c.faults;
        prev_estimates = estimates;
    }
    Ok(())
}

/// The bad-data reaction as the property sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum BadData {
    Clear,
    /// First bad period since the last ClearFaults.
    Holding(usize),
    Retracted,
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn limits_hold_whatever_comes_in(periods in periods()) {
        check_run(&limited_profile(), &periods)?;
    }

    #[test]
    fn the_box_holds_without_other_limits(periods in periods()) {
        check_run(&box_only_profile(), &periods)?;
    }

    #[test]
    fn reactions_come_on_time_whatever_comes_in(periods in periods()) {
        check_run(&reactive_profile(), &periods)?;
    }
}

// ---------------------------------------------------------------------------------------
// Cases the properties found or that they cannot see (liveness), kept as plain tests.
// ---------------------------------------------------------------------------------------

fn assert_close_v(dx_m: f64, want_m: f64) {
    assert!(
        (dx_m - want_m).abs() < 1e-12,
        "moved {dx_m:e} m in a period, not {want_m:e}"
    );
}

#[test]
fn a_retract_never_keeps_pressing_down() {
    // Moving down at the speed limit, then an overload: with a_max = 1 m/s² the
    // acceleration limit alone would need 10 periods (1.25 mm more travel) to turn round.
    let p = limited_profile();
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    // A force of 0 in free space: the law drives the tool down, soon at v_max.
    let mut prev = p.start.x_m;
    for n in 0..60 {
        let x = core.step(n as f64 * T_S, Feedback { x_m: prev, f_n: 0.0 }).x_c_m;
        if n == 59 {
            assert_close_v(prev - x, V_MAX_M_PER_S * T_S);
        }
        prev = x;
    }
    let before = prev;
    let overload = core.step(60.0 * T_S, Feedback { x_m: prev, f_n: 60.0 });
    assert!(overload.faults.contains(Faults::FORCE_LIMIT));
    assert_eq!(overload.mode, Mode::Retract);
    assert_eq!(overload.x_c_m, prev, "the overload period stops the arm");
    for n in 61..200 {
        let c = core.step(n as f64 * T_S, Feedback { x_m: prev, f_n: 60.0 });
        assert!(
            c.x_c_m >= prev,
            "period {n}: retract went down {prev} → {}",
            c.x_c_m
        );
        prev = c.x_c_m;
    }
    assert!(prev > before, "the retract moves up");
}

#[test]
fn the_sensor_range_applies_to_the_raw_reading() {
    // Tare at 20 N (a heavy tool), then the sensor reads 510 N, beyond its 500 N range:
    // bad feedback, though 510 − 20 = 490 N would be inside the range.
    let p = limited_profile();
    let mut core = ControlCore::new(&p.core_params(), Mode::Idle);
    core.command(CoreCommand::Tare(4)).expect("tare before start");
    for n in 0..4 {
        core.step(
            n as f64 * T_S,
            Feedback {
                x_m: -0.25,
                f_n: 20.0,
            },
        );
    }
    assert_eq!(core.tare_offset_n(), 20.0);
    let c = core.step(
        4.0 * T_S,
        Feedback {
            x_m: -0.25,
            f_n: 510.0,
        },
    );
    assert!(c.faults.contains(Faults::BAD_FORCE), "{:?}", c.faults);
    assert!(!c.faults.contains(Faults::FORCE_LIMIT));
}

#[test]
fn an_overflow_in_the_model_does_not_freeze_the_core_for_good() {
    // Without a sensor range a reading of 1e308 N is accepted; it overflows the admittance
    // model. The core must stay finite, end in a safe state, and drive x_c again once the
    // operator has cleared the faults and restarted.
    let p = box_only_profile();
    let hits = p.safety.limit_hits_to_hold;
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    let mut x = -0.25;
    for n in 0..10 {
        x = core.step(n as f64 * T_S, Feedback { x_m: x, f_n: 0.0 }).x_c_m;
    }
    let before = core.step(10.0 * T_S, Feedback { x_m: x, f_n: 0.0 });
    x = before.x_c_m;
    let spike = core.step(11.0 * T_S, Feedback { x_m: x, f_n: 1e308 });
    assert!(spike.x_c_m.is_finite());
    // The spike drives x̂ far past its clamp: the estimator freezes at the values it had
    // and the core falls back to AC at the x_d in effect.
    assert!(
        spike.faults.contains(Faults::ESTIMATE_BOUND),
        "{:?}",
        spike.faults
    );
    assert_eq!(spike.controller, ControllerKind::Ac);
    assert_eq!(spike.k_hat_n_per_m, before.k_hat_n_per_m);
    assert_eq!(spike.x_hat_m, before.x_hat_m);
    assert_eq!(spike.x_d_m, before.x_d_m);
    // AC's input −1e308 N leaves the model with ė ≈ −1e305 m/s, finite but absurd: the law
    // asks for x_c far above the box, the box clamps every period, and after
    // `limit_hits_to_hold` such periods (the spike's the first) the core holds.
    let mut prev = spike.x_c_m;
    let hold_n = 11 + u64::from(hits) - 1;
    for n in 12..=hold_n + 50 {
        let c = core.step(n as f64 * T_S, Feedback { x_m: prev, f_n: 0.0 });
        assert!(c.e_m.is_finite() && c.de_m_per_s.is_finite(), "period {n}: {c:?}");
        assert!(c.de_f_n_per_s.is_finite(), "period {n}: {c:?}");
        assert_eq!(c.x_c_m, BOX_M[1], "period {n}");
        let latched = c.faults.contains(Faults::WORKSPACE_LIMIT);
        assert_eq!(latched, n >= hold_n, "period {n}: {:?}", c.faults);
        assert_eq!(
            c.mode,
            if n >= hold_n { Mode::Hold } else { Mode::Run },
            "period {n}"
        );
        prev = c.x_c_m;
    }
    // Start re-seats the model at rest on the held command: the approach resumes.
    core.command(CoreCommand::ClearFaults).expect("clear");
    core.command(CoreCommand::Start).expect("start");
    let mut lowest = f64::INFINITY;
    for n in hold_n + 51..hold_n + 551 {
        let c = core.step(n as f64 * T_S, Feedback { x_m: prev, f_n: 0.0 });
        assert!(c.e_m.is_finite() && c.de_m_per_s.is_finite(), "period {n}: {c:?}");
        lowest = lowest.min(c.x_c_m);
        prev = c.x_c_m;
    }
    assert!(lowest < -0.22, "the approach did not resume: lowest x_c {lowest}");
}

//! The control step must not allocate (it runs on the 200 Hz thread). A counting global
//! allocator counts the allocations of this thread while `COUNTING` is on.

use crate::common;

use crate::common_alloc;

use common::{s1, Loop, TableI, T_S};
use common_alloc::allocations;
use saac_console::control::{ControlCore, CoreCommand, Feedback, Refused};
use saac_console::cycle::{ControllerKind, Faults, Mode};

#[test]
fn the_counter_sees_an_allocation() {
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert_eq!(v.len(), 16);
    assert!(n >= 1);
}

#[test]
fn ten_thousand_steps_do_not_allocate() {
    // Closed loop S1 (free space, contact, tracking) under each law, SAAC with sensor noise.
    for p in [
        TableI {
            sensor: "noise_n = 1.0e-4".into(),
            ..TableI::default()
        }
        .build(),
        s1("aac"),
        s1("ac"),
    ] {
        let mut core = ControlCore::new(&p.core_params(), Mode::Run);
        // Feedback is gathered outside the count; only the core's steps are counted.
        let mut fbs = Vec::with_capacity(10_000);
        let mut shadow = Loop::new(&p);
        for _ in 0..10_000 {
            fbs.push(shadow.sim.measure());
            let c = shadow.core.step(shadow.n as f64 * T_S, fbs[fbs.len() - 1]);
            shadow.sim.advance(c.x_c_m);
            shadow.n += 1;
        }
        let (n, last) = allocations(|| {
            let mut last = None;
            for (i, fb) in fbs.iter().enumerate() {
                last = Some(core.step(i as f64 * T_S, *fb));
            }
            last
        });
        assert_eq!(n, 0, "{} allocations in 10 000 steps", n);
        assert!(last.is_some_and(|c| c.x_c_m.is_finite()));
    }
}

#[test]
fn the_simulator_does_not_allocate_per_period() {
    let mut l = Loop::new(&s1("saac"));
    let (n, _) = allocations(|| l.run(10_000));
    assert_eq!(n, 0, "{n} allocations in 10 000 closed-loop periods");
}

#[test]
fn the_simulator_with_every_fault_does_not_allocate_per_period() {
    // One fault of each kind, closed loop through `report` (what `Backend::read` returns).
    let text = TableI::default().toml()
        + r#"
[[sim.fault]]
kind = "delay"
at = 0.5
duration = 1.0
value = 64
[[sim.fault]]
kind = "stuck"
at = 2.0
duration = 0.5
[[sim.fault]]
kind = "spike"
at = 3.0
duration = 0.1
value = 5.0
[[sim.fault]]
kind = "dropout"
at = 4.0
duration = 0.1
[[sim.fault]]
kind = "nan"
at = 5.0
duration = 0.1
"#;
    let p = saac_console::profile::parse(&text, std::path::Path::new("inline.toml")).expect("valid");
    assert_eq!(p.sim.fault.len(), 5);
    let mut l = Loop::new(&p);
    let mut last = Feedback { x_m: 0.0, f_n: 0.0 };
    let (n, dropped) = allocations(|| {
        let mut dropped = 0u32;
        for i in 0..2000u64 {
            let fb = l.sim.report().unwrap_or_else(|| {
                dropped += 1;
                last
            });
            last = fb;
            let c = l.core.step(i as f64 * T_S, fb);
            l.sim.advance(c.x_c_m);
        }
        dropped
    });
    assert_eq!(n, 0, "{n} allocations in 2000 periods with faults");
    // The dropout hid 0.1 s = 20 periods.
    assert_eq!(dropped, 20);
}

#[test]
fn accepted_commands_do_not_allocate() {
    let p = TableI {
        limits: "force_max_n = 50.0".into(),
        ..TableI::default()
    }
    .build();
    let mut l = Loop::new(&p);
    l.run(10);
    let gains = l.core.gains();
    let bad = Feedback {
        x_m: f64::NAN,
        f_n: 0.0,
    };
    let (n, results) = allocations(|| {
        let mut ok = 0u32;
        let mut refused_quietly = 0u32;
        for round in 0..1000 {
            for cmd in [
                CoreCommand::SetController(ControllerKind::Aac),
                CoreCommand::SetController(ControllerKind::Ac),
                CoreCommand::SetController(ControllerKind::Saac),
                CoreCommand::SetForce(12.0),
                CoreCommand::SetGains(gains),
                CoreCommand::Tare(5),
                CoreCommand::Hold,
                CoreCommand::Start,
                CoreCommand::Retract,
                CoreCommand::ClearFaults,
                CoreCommand::Start,
            ] {
                ok += u32::from(l.core.command(cmd).is_ok());
            }
            // A refusal without a message: Start with a fault latched.
            l.core.step(round as f64 * T_S, bad);
            refused_quietly += u32::from(l.core.command(CoreCommand::Start) == Err(Refused::Faulted));
            l.core.command(CoreCommand::ClearFaults).ok();
        }
        (ok, refused_quietly)
    });
    assert_eq!(n, 0, "{n} allocations in 13 000 commands");
    assert_eq!(results, (11_000, 1000));
}

#[test]
fn the_safe_reactions_do_not_allocate() {
    // Each reaction of the core in one run: an estimate clamp during the approach (k̂ range
    // [1499, 1501]: AC, frozen), refused SetControllers, repeated hits on a box floor that
    // AC then runs into (hold), then bad feedback (hold, then retract after 4 periods).
    let p = TableI {
        k_hat_range_n_per_m: [1499.0, 1501.0],
        limits: "box_m = [-0.268, -0.20]".into(),
        safety: "bad_data_hold_s = 0.02\nlimit_hits_to_hold = 10".into(),
        ..TableI::default()
    }
    .build();
    let mut l = Loop::new(&p);
    let (n, (seen, refused, retracted)) = allocations(|| {
        let mut seen = Faults::NONE;
        let mut refused = 0u32;
        let mut retracted = false;
        for k in 0..2000u32 {
            if k % 100 == 50 {
                let r = l.core.command(CoreCommand::SetController(ControllerKind::Saac));
                refused += u32::from(r == Err(Refused::Faulted));
            }
            if k == 1000 {
                l.core.command(CoreCommand::ClearFaults).ok();
                l.core.command(CoreCommand::Start).ok();
            }
            let mut fb = l.sim.measure();
            if k == 1500 {
                fb.f_n = f64::NAN;
            }
            let c = l.core.step(f64::from(k) * T_S, fb);
            l.sim.advance(c.x_c_m);
            seen.insert(c.faults);
            retracted |= c.mode == Mode::Retract;
        }
        (seen, refused, retracted)
    });
    assert_eq!(n, 0, "{n} allocations in 2000 periods of reactions");
    for f in [Faults::ESTIMATE_BOUND, Faults::WORKSPACE_LIMIT, Faults::BAD_FORCE] {
        assert!(seen.contains(f), "{f:?} not reached: {seen:?}");
    }
    assert!(refused > 0 && retracted);
}

#[test]
fn refusals_do_not_allocate_either() {
    // A refusal carries a fixed reason: the command path never allocates.
    let mut l = Loop::new(&s1("saac"));
    let (n, r) = allocations(|| l.core.command(CoreCommand::SetForce(f64::NAN)));
    assert!(matches!(r, Err(Refused::Invalid(_))));
    assert_eq!(n, 0);
    let mut bad = l.core.gains();
    bad.m_kg = -1.0;
    let (n, r) = allocations(|| l.core.command(CoreCommand::SetGains(bad)));
    assert_eq!(r, Err(Refused::Invalid("gain m must be > 0")));
    assert_eq!(n, 0);
}

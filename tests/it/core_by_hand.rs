//! The whole control step against values worked out by hand from the paper's equations
//! (Liu & Li 2023, eqs. 3, 7, 9, 17–20; Table I), plus the implementation's start-up,
//! switching, set-point, tare, hold and retract behaviour.

use crate::common;

use common::{s1, Loop, TableI, T_S};
use saac_console::control::{ControlCore, CoreCommand, Feedback, Refused};
use saac_console::cycle::{ControllerKind, Cycle, Mode, Phase};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b, tol): (f64, f64, f64) = ($a, $b, $tol);
        assert!(
            close(a, b, tol),
            "{} = {a:e}, expected {b:e} (±{tol:e})",
            stringify!($a)
        );
    }};
}

/// Start of S1: tool at x̂0 = −0.25 m, free space (x_e = −0.27 below it).
const START: Feedback = Feedback { x_m: -0.25, f_n: 0.0 };

/// `ë` and the input `u` the admittance saw in period `c`, recovered from the state before
/// (`prev`) and after: `ë = (ė' − ė) / T`, and `u = m ë + b ė + k e` with the old state.
fn dde_and_u(prev_e: f64, prev_de: f64, c: &Cycle) -> (f64, f64) {
    let dde = (c.de_m_per_s - prev_de) / T_S;
    (dde, 5.0 * dde + 600.0 * prev_de + 1000.0 * prev_e)
}

// ---------------------------------------------------------------------------------------
// The first two periods of S1, by hand.
//
// At construction (eq. 19): x_d = x̂ − f_d / k̂ = −0.25 − 10/1500 = −0.25 − 1/150
// = −0.256 666 7. The admittance state is seated on the start position so that
// x_c = x_d − e = −0.25 (bumpless start): e = x_d − x_c = −1/150 = −0.006 666 7, ė = 0.
//
// Period 0, x = −0.25, f_e = 0:
//   e_f = 10 − 0 = 10; ė_f = 0 (first sample of the backward difference).
//   ε = k̂ (x̂ − x) − f_e = 1500 · 0 − 0 = 0, so eqs. 17–18 change nothing:
//   k̂ = 1500, x̂ = −0.25, x_d = −0.256 666 7.
// ---------------------------------------------------------------------------------------

#[test]
fn first_periods_of_s1_under_saac_by_hand() {
    let mut core = ControlCore::new(&s1("saac").core_params(), Mode::Run);
    let e0 = -1.0 / 150.0;
    // SAAC, eq. 20: u = k_p e_f + k_d ė_f = 3 · 10 + 0.1 · 0 = 30 N.
    // ë = (u − b ė − k e) / m = (30 − 0 + 1000/150) / 5 = (30 + 6.666 667) / 5 = 22/3 = 7.333 333
    // ė = 0 + T ë = 0.005 · 22/3 = 0.11/3 = 0.036 666 67
    // e = e0 + T ė = −1/150 + 0.005 · 0.11/3 = (−0.02 + 0.000 55)/3 = −0.006 483 333
    // x_c = x_d − e = −0.25 − 1/150 + 0.019 45/3 = −0.25 − 0.000 55/3 = −0.250 183 333
    let c = core.step(0.0, START);
    assert_close!(c.eps_n, 0.0, 1e-12);
    assert_close!(c.f_hat_n, 0.0, 1e-12);
    assert_close!(c.k_hat_n_per_m, 1500.0, 1e-12);
    assert_close!(c.x_hat_m, -0.25, 1e-15);
    assert_close!(c.x_d_m, -0.25 - 1.0 / 150.0, 1e-15);
    assert_close!(c.e_f_n, 10.0, 1e-12);
    assert_close!(c.de_f_n_per_s, 0.0, 1e-12);
    let (dde, u) = dde_and_u(e0, 0.0, &c);
    assert_close!(u, 30.0, 1e-9);
    assert_close!(dde, 22.0 / 3.0, 1e-9);
    assert_close!(c.de_m_per_s, 0.11 / 3.0, 1e-14);
    assert_close!(c.e_m, -0.019_45 / 3.0, 1e-15);
    assert_close!(c.x_c_m, -0.25 - 0.000_55 / 3.0, 1e-15);

    // Period 1: the ideal servo put the tool at x = x_c = −0.250 183 333, still free (f_e = 0).
    //   ε = 1500 · (−0.25 + 0.250 183 333) = 1500 · 0.000 55/3 = 0.275 N
    //   dk̂/dt = α x ε = −0.250 183 333 · 0.275 = −0.068 800 417
    //     → k̂ = 1500 − 0.005 · 0.068 800 417 = 1499.999 655 998
    //   dx̂/dt = −β (ε/k̂)((α/β) x x̂ + 1) = −(0.275/1500)(0.250 183 333 · 0.25 + 1)
    //         = −1.833 333e-4 · 1.062 545 833 = −1.948 000 694e-4
    //     → x̂ = −0.25 − 0.005 · 1.948 000 694e-4 = −0.25 − 9.740 003 47e-7 = −0.250 000 974 000 347
    //   x_d = x̂ − 10/k̂ = −0.250 000 974 000 3 − 0.006 666 668 196 = −0.256 667 642 196
    //   e_f = 10, ė_f = (10 − 10)/T = 0, u = 30
    //   ë = (30 − 600 · 0.036 666 67 − 1000 · (−0.006 483 333)) / 5 = (30 − 22 + 6.483 333)/5
    //     = 2.896 667
    //   ė = 0.036 666 67 + 0.005 · 2.896 667 = 0.051 15
    //   e = −0.006 483 333 + 0.005 · 0.051 15 = −0.006 227 583
    //   x_c = x_d − e = −0.256 667 642 196 + 0.006 227 583 = −0.250 440 059
    let x1 = c.x_c_m;
    let c1 = core.step(T_S, Feedback { x_m: x1, f_n: 0.0 });
    assert_close!(c1.eps_n, 0.275, 1e-9);
    assert_close!(c1.k_hat_n_per_m, 1_499.999_655_998, 1e-8);
    assert_close!(c1.x_hat_m, -0.250_000_974_000_347, 1e-15);
    assert_close!(c1.x_d_m, -0.256_667_642_196, 1e-11);
    assert_close!(c1.de_f_n_per_s, 0.0, 1e-9);
    let (dde, u) = dde_and_u(c.e_m, c.de_m_per_s, &c1);
    assert_close!(u, 30.0, 1e-9);
    assert_close!(dde, 2.896_666_667, 1e-8);
    assert_close!(c1.de_m_per_s, 0.051_15, 1e-12);
    assert_close!(c1.e_m, -0.006_227_583_333, 1e-12);
    assert_close!(c1.x_c_m, -0.250_440_058_863, 1e-11);
}

#[test]
fn first_periods_of_s1_under_aac_by_hand() {
    let mut core = ControlCore::new(&s1("aac").core_params(), Mode::Run);
    let e0 = -1.0 / 150.0;
    // AAC, eq. 3 with eq. 19's reference: u = e_f = 10 N.
    // ë = (10 + 1000/150)/5 = (10 + 6.666 667)/5 = 10/3 = 3.333 333
    // ė = 0.005 · 10/3 = 0.05/3 = 0.016 666 67
    // e = −1/150 + 0.005 · 0.05/3 = (−0.02 + 0.000 25)/3 = −0.006 583 333
    // x_c = −0.25 − 1/150 + 0.019 75/3 = −0.25 − 0.000 25/3 = −0.250 083 333
    let c = core.step(0.0, START);
    assert_close!(c.eps_n, 0.0, 1e-12);
    assert_close!(c.k_hat_n_per_m, 1500.0, 1e-12);
    assert_close!(c.x_hat_m, -0.25, 1e-15);
    assert_close!(c.x_d_m, -0.25 - 1.0 / 150.0, 1e-15);
    let (dde, u) = dde_and_u(e0, 0.0, &c);
    assert_close!(u, 10.0, 1e-9);
    assert_close!(dde, 10.0 / 3.0, 1e-9);
    assert_close!(c.de_m_per_s, 0.05 / 3.0, 1e-14);
    assert_close!(c.e_m, -0.019_75 / 3.0, 1e-15);
    assert_close!(c.x_c_m, -0.25 - 0.000_25 / 3.0, 1e-15);

    // Period 1 at x = −0.250 083 333, free:
    //   ε = 1500 · 0.000 25/3 = 0.125 N
    //   dk̂/dt = −0.250 083 333 · 0.125 = −0.031 260 417 → k̂ = 1500 − 0.000 156 302 = 1499.999 843 698
    //   dx̂/dt = −(0.125/1500)(0.250 083 333 · 0.25 + 1) = −8.333 333e-5 · 1.062 520 833
    //         = −8.854 340 3e-5 → x̂ = −0.25 − 4.427 170e-7 = −0.250 000 442 717
    //   x_d = x̂ − 10/k̂ = −0.250 000 442 717 − 0.006 666 667 361 = −0.256 667 110 078
    //   ë = (10 − 600 · 0.016 666 67 + 1000 · 0.006 583 333)/5 = (10 − 10 + 6.583 333)/5 = 1.316 667
    //   ė = 0.016 666 67 + 0.005 · 1.316 667 = 0.023 25
    //   e = −0.006 583 333 + 0.005 · 0.023 25 = −0.006 467 083
    //   x_c = −0.256 667 110 078 + 0.006 467 083 = −0.250 200 027
    let c1 = core.step(
        T_S,
        Feedback {
            x_m: c.x_c_m,
            f_n: 0.0,
        },
    );
    assert_close!(c1.eps_n, 0.125, 1e-9);
    assert_close!(c1.k_hat_n_per_m, 1_499.999_843_698, 1e-8);
    assert_close!(c1.x_hat_m, -0.250_000_442_717, 1e-12);
    assert_close!(c1.x_d_m, -0.256_667_110_078, 1e-11);
    let (dde, u) = dde_and_u(c.e_m, c.de_m_per_s, &c1);
    assert_close!(u, 10.0, 1e-9);
    assert_close!(dde, 1.316_666_667, 1e-8);
    assert_close!(c1.de_m_per_s, 0.023_25, 1e-12);
    assert_close!(c1.e_m, -0.006_467_083_333, 1e-12);
    assert_close!(c1.x_c_m, -0.250_200_026_745, 1e-11);
}

#[test]
fn saac_derivative_term_by_hand() {
    // In contact, two readings 0.1 N apart: ė_f = (e_f(1) − e_f(0))/T = (−0.1)/0.005 = −20 N/s,
    // so u = k_p e_f + k_d ė_f = 3 · (10 − 5.1) + 0.1 · (−20) = 14.7 − 2 = 12.7 N.
    let mut core = ControlCore::new(&s1("saac").core_params(), Mode::Run);
    let c0 = core.step(
        0.0,
        Feedback {
            x_m: -0.275,
            f_n: 5.0,
        },
    );
    let c1 = core.step(
        T_S,
        Feedback {
            x_m: -0.275,
            f_n: 5.1,
        },
    );
    assert_close!(c1.e_f_n, 4.9, 1e-12);
    assert_close!(c1.de_f_n_per_s, -20.0, 1e-9);
    let (_, u) = dde_and_u(c0.e_m, c0.de_m_per_s, &c1);
    assert_close!(u, 12.7, 1e-8);
}

#[test]
fn saac_derivative_on_the_estimate_by_hand() {
    // The same two periods with ė taken of f_d − f̂_e (`de_f_input = "estimate"`), f̂_e from
    // the estimates before each update, α = β = 1, T = 0.005:
    //   period 0: f̂ = 1500 (−0.25 + 0.275) = 37.5, ε = 37.5 − 5 = 32.5;
    //     k̂ ← 1500 + T · (−0.275 · 32.5) = 1499.955 312 5,
    //     x̂ ← −0.25 − T (32.5/1500)(0.275 · 0.25 + 1) = −0.250 115 781 25;
    //   period 1: f̂ = 1499.955 312 5 · (0.275 − 0.250 115 781 25) = 37.325 216 11;
    //   ė = ((10 − 37.325 216 11) − (10 − 37.5)) / T = 34.956 777 7 N/s.
    // The reading of period 1 (5.1 N, or 5.3) does not enter it.
    for f1 in [5.1, 5.3] {
        let mut p = s1("saac");
        p.control.de_f_input = saac_console::profile::DerivativeInput::Estimate;
        let mut core = ControlCore::new(&p.core_params(), Mode::Run);
        let c0 = core.step(
            0.0,
            Feedback {
                x_m: -0.275,
                f_n: 5.0,
            },
        );
        assert_close!(c0.de_f_n_per_s, 0.0, 1e-12);
        let c1 = core.step(T_S, Feedback { x_m: -0.275, f_n: f1 });
        assert_close!(c1.de_f_n_per_s, 34.956_777_7, 1e-6);
        // The proportional term still takes the measured error: u = 3 (10 − f1) + 0.1 ė.
        let (_, u) = dde_and_u(c0.e_m, c0.de_m_per_s, &c1);
        assert_close!(u, 3.0 * (10.0 - f1) + 0.1 * 34.956_777_7, 1e-6);
    }
}

// ---------------------------------------------------------------------------------------
// AC's steady-state force error, eq. (7).
//
// In steady state of m ë + b ė + k e = e_f: k e = e_f = f_d − f_e. With the ideal servo
// x = x_c = x_d − e, and the spring f_e = k_e (x_e − x) = k_e (x_e − x_d) + k_e e. Then
//   f_e = k_e (x_e − x_d) + (k_e/k)(f_d − f_e)
//   f_e (k + k_e) = k k_e (x_e − x_d) + k_e f_d
//   e_f = f_d − f_e = [k f_d + k k_e (x_d − x_e)] / (k + k_e) = k (k_e (x_d − x_e) + f_d)/(k + k_e)
// which is the design note's eq. (7) with e_f = f_d − f_e, as the note says: the signs agree.
// It is zero when x_d = x_e − f_d/k_e (eq. 8).
// ---------------------------------------------------------------------------------------

fn ac_steady_error(k: f64, k_e: f64, x_d: f64, x_e: f64, f_d: f64) -> f64 {
    k * (k_e * (x_d - x_e) + f_d) / (k + k_e)
}

#[test]
fn ac_steady_state_error_matches_eq_7() {
    // (x_d, k_e, e_f by hand):
    //   −0.275, 1000: 1000 (1000 · (−0.005) + 10)/2000 = 1000 · 5/2000 = 2.5 N  (f_e = 7.5)
    //   −0.280, 1000: 1000 (−10 + 10)/2000 = 0                                  (eq. 8)
    //   −0.290, 1000: 1000 (−20 + 10)/2000 = −5 N                               (f_e = 15)
    //   −0.272, 2000: 1000 (2000 · (−0.002) + 10)/3000 = 1000 · 6/3000 = 2 N     (f_e = 8)
    for (x_d, k_e, by_hand) in [
        (-0.275, 1000.0, 2.5),
        (-0.280, 1000.0, 0.0),
        (-0.290, 1000.0, -5.0),
        (-0.272, 2000.0, 2.0),
    ] {
        assert_close!(ac_steady_error(1000.0, k_e, x_d, -0.27, 10.0), by_hand, 1e-9);
        let p = TableI {
            controller: "ac",
            ac_x_d_m: Some(x_d),
            k_e_n_per_m: k_e,
            ..TableI::default()
        }
        .build();
        let mut l = Loop::new(&p);
        let c = l.run(4000); // 20 s
        assert_eq!(c.controller, ControllerKind::Ac);
        assert_close!(c.x_d_m, x_d, 0.0);
        let f_e = l.sim.true_force_n();
        assert_close!(10.0 - f_e, by_hand, 1e-3);
        assert_close!(c.e_f_n, by_hand, 1e-3);
    }
}

// ---------------------------------------------------------------------------------------
// Bumpless start and switching.
// ---------------------------------------------------------------------------------------

#[test]
fn start_from_rest_is_bumpless() {
    for kind in ["ac", "aac", "saac"] {
        let p = s1(kind);
        // Headless start (Run at construction): the naive e(0) = 0 would put x_c at
        // x_d(0) = −0.25 − 10/1500, 6.7 mm away. The first command must stay within the
        // motion of one period: no further than the second period moves.
        let mut l = Loop::new(&p);
        let c0 = l.period();
        let c1 = l.period();
        let first = (c0.x_c_m - p.start.x_m).abs();
        assert!(
            first <= (c1.x_c_m - c0.x_c_m).abs(),
            "{kind}: first step {first:e}"
        );
        assert!(first < 1e-3, "{kind}: first step {first:e}");

        // Console start: idle for a while (x_c stays exactly at the start), then Start.
        let mut core = ControlCore::new(&p.core_params(), Mode::Idle);
        for n in 0..20 {
            let c = core.step(n as f64 * T_S, START);
            assert_eq!(c.x_c_m, p.start.x_m, "{kind}: idle moved");
            assert_eq!(c.mode, Mode::Idle);
        }
        core.command(CoreCommand::Start).expect("start");
        let c0 = core.step(20.0 * T_S, START);
        let c1 = core.step(
            21.0 * T_S,
            Feedback {
                x_m: c0.x_c_m,
                f_n: 0.0,
            },
        );
        let first = (c0.x_c_m - p.start.x_m).abs();
        assert!(
            first <= (c1.x_c_m - c0.x_c_m).abs(),
            "{kind}: first step after Start {first:e}"
        );
    }
}

/// Run S1 closed loop with the paper's sensor noise, switch law at `switch_at` periods
/// (each applied at a period boundary), and return the x_c trace and the switch periods.
fn switching_run(first: &'static str, switches: &[(u64, ControllerKind)]) -> (Vec<f64>, Vec<Cycle>) {
    let p = TableI {
        controller: first,
        sensor: "noise_n = 1.0e-4".into(),
        ..TableI::default()
    }
    .build();
    let mut l = Loop::new(&p);
    let total = switches.last().map_or(0, |s| s.0) + 400;
    let mut xs = vec![p.start.x_m];
    let mut cycles = vec![];
    for n in 0..total {
        if let Some((_, k)) = switches.iter().find(|s| s.0 == n) {
            assert_eq!(
                cycles.last().map(|c: &Cycle| c.phase),
                Some(Phase::Tracking),
                "switch while tracking"
            );
            l.core.command(CoreCommand::SetController(*k)).expect("switch");
        }
        let c = l.period();
        xs.push(c.x_c_m);
        cycles.push(c);
    }
    (xs, cycles)
}

#[test]
fn switching_while_tracking_is_bumpless() {
    use ControllerKind::{Aac, Ac, Saac};
    // Every ordered pair of laws, each switch 1 s after the last; tracking from ~2.5 s on.
    let switches: Vec<(u64, ControllerKind)> = [Aac, Saac, Ac, Aac, Ac, Saac]
        .into_iter()
        .enumerate()
        .map(|(i, k)| (1000 + 200 * i as u64, k))
        .collect();
    let (xs, cycles) = switching_run("saac", &switches);
    // xs[0] is the start, xs[n + 1] the command of period n.
    let dx = |n: u64| (xs[n as usize + 1] - xs[n as usize]).abs();
    for &(n_s, k) in &switches {
        assert_eq!(cycles[n_s as usize].controller, k);
        let around = (n_s - 10..n_s)
            .chain(n_s + 1..=n_s + 10)
            .map(dx)
            .fold(0.0, f64::max);
        let at = dx(n_s);
        assert!(
            at <= 1.5 * around + 1e-9,
            "switch to {k} at {n_s}: |Δx_c| = {at:e}, around {around:e}"
        );
    }
}

#[test]
fn saac_aac_switch_changes_x_c_by_the_input_change_only() {
    // Switching between AAC and SAAC keeps x_d and the admittance state; only the input u
    // changes, and the semi-implicit step moves e by T² Δu / m. So the command of the switch
    // period differs from the unswitched run's by −T² (u_new − u_old)/m, where
    // u_SAAC − u_AAC = (k_p − 1) e_f + k_d ė_f, with that period's e_f, ė_f.
    for (from, to, sign) in [
        ("saac", ControllerKind::Aac, -1.0),
        ("aac", ControllerKind::Saac, 1.0),
    ] {
        let p = TableI {
            controller: from,
            sensor: "noise_n = 1.0e-4".into(),
            ..TableI::default()
        }
        .build();
        let mut l = Loop::new(&p);
        l.run(1000);
        let mut other = Loop {
            core: l.core.clone(),
            sim: l.sim.clone(),
            n: l.n,
        };
        other
            .core
            .command(CoreCommand::SetController(to))
            .expect("switch");
        let kept = l.period();
        let switched = other.period();
        let du = sign * (2.0 * kept.e_f_n + 0.1 * kept.de_f_n_per_s);
        assert_close!(switched.e_f_n, kept.e_f_n, 0.0);
        assert_close!(switched.x_d_m, kept.x_d_m, 0.0);
        assert_close!(switched.x_c_m - kept.x_c_m, -T_S * T_S * du / 5.0, 1e-15);
    }
}

// ---------------------------------------------------------------------------------------
// Set-point ramp.
// ---------------------------------------------------------------------------------------

#[test]
fn force_set_point_ramps_at_its_rate() {
    // 100 N/s at T = 5 ms: 0.5 N a period.
    let p = TableI {
        f_d_rate_n_per_s: Some(100.0),
        limits: "force_max_n = 50.0".into(),
        ..TableI::default()
    }
    .build();
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    let mut n = 0u32;
    let mut step = |core: &mut ControlCore| {
        n += 1;
        core.step(
            f64::from(n) * T_S,
            Feedback {
                x_m: -0.28,
                f_n: 10.0,
            },
        )
    };
    assert_close!(step(&mut core).f_d_n, 10.0, 0.0);
    core.command(CoreCommand::SetForce(12.0)).expect("12 N");
    assert_eq!(core.f_d_target_n(), 12.0);
    for want in [10.5, 11.0, 11.5, 12.0, 12.0] {
        let c = step(&mut core);
        assert_close!(c.f_d_n, want, 1e-12);
        // eq. 19 with the ramped set-point.
        assert_close!(c.x_d_m, c.x_hat_m - c.f_d_n / c.k_hat_n_per_m, 1e-15);
    }
    core.command(CoreCommand::SetForce(10.8)).expect("10.8 N");
    for want in [11.5, 11.0, 10.8, 10.8] {
        assert_close!(step(&mut core).f_d_n, want, 1e-12);
    }
    for bad in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
        assert!(
            matches!(core.command(CoreCommand::SetForce(bad)), Err(Refused::Invalid(_))),
            "f_d = {bad} accepted"
        );
    }
    // At or above limits.force_max_n: refused with the limit.
    for over in [50.0, 1e9] {
        assert_eq!(
            core.command(CoreCommand::SetForce(over)),
            Err(Refused::AboveCeiling(50.0)),
            "f_d = {over}"
        );
    }
    assert_eq!(core.f_d_target_n(), 10.8);
    assert!(core.command(CoreCommand::SetForce(49.0)).is_ok());
}

#[test]
fn force_set_point_without_rate_steps() {
    let mut core = ControlCore::new(&s1("saac").core_params(), Mode::Run);
    core.step(0.0, START);
    // Below S1's force ceiling, 2 × 10 = 20 N (it has no [limits]).
    core.command(CoreCommand::SetForce(19.0)).expect("19 N");
    assert_eq!(core.step(T_S, START).f_d_n, 19.0);
}

// ---------------------------------------------------------------------------------------
// Tare.
// ---------------------------------------------------------------------------------------

#[test]
fn tare_removes_a_sensor_bias_in_free_space() {
    for (noise, tol) in [(0.0, 1e-12), (1e-4, 2e-4)] {
        let p = TableI {
            sensor: format!("bias_n = 0.5\nnoise_n = {noise:?}"),
            ..TableI::default()
        }
        .build();
        let mut l = Loop::new(&p);
        l.core = ControlCore::new(&p.core_params(), Mode::Idle);
        let c = l.period();
        assert_close!(c.f_e_n, 0.5, noise + 1e-12);
        l.core
            .command(CoreCommand::Tare(100))
            .expect("tare in free space");
        l.run(100);
        assert_close!(l.core.tare_offset_n(), 0.5, noise + 1e-12);
        for _ in 0..10 {
            let c = l.period();
            assert_close!(c.f_e_n, 0.0, tol);
        }
        assert!(matches!(
            l.core.command(CoreCommand::Tare(0)),
            Err(Refused::Invalid(_))
        ));
    }
}

#[test]
fn tare_is_refused_in_contact() {
    let mut l = Loop::new(&s1("saac"));
    let c = l.run(400);
    assert_ne!(c.phase, Phase::Free);
    assert_eq!(l.core.command(CoreCommand::Tare(10)), Err(Refused::NotFree));
}

// ---------------------------------------------------------------------------------------
// Hold and retract.
// ---------------------------------------------------------------------------------------

#[test]
fn hold_freezes_x_c_exactly() {
    // During the fast approach (0.1 s) and while tracking (4 s).
    for at in [20, 800] {
        let mut l = Loop::new(&s1("saac"));
        let before = l.run(at);
        l.core.command(CoreCommand::Hold).expect("hold");
        for _ in 0..200 {
            let c = l.period();
            assert_eq!(c.mode, Mode::Hold);
            assert_eq!(c.x_c_m, before.x_c_m);
        }
    }
}

#[test]
fn resume_after_a_hold_starts_from_rest() {
    // The arm is at rest after a hold, so a resume must start the model at rest (ė = 0)
    // wherever it was when the hold came: during the fast approach or while tracking.
    // With e = x_d − x_c (seated on the held command), ė = 0 and ė_f = 0 (the derivative
    // restarts), eq. 20 gives ë = (k_p e_f − k e)/m, then ė = T ë, e' = e + T ė.
    for at in [20, 60, 800] {
        let mut l = Loop::new(&s1("saac"));
        let moving = l.run(at);
        l.core.command(CoreCommand::Hold).expect("hold");
        let held = l.run(200);
        assert_eq!(held.x_c_m, moving.x_c_m);
        l.core.command(CoreCommand::Start).expect("resume");
        let c = l.period();
        let e = held.x_d_m - held.x_c_m;
        let dde = (3.0 * c.e_f_n - 1000.0 * e) / 5.0;
        assert_close!(c.de_f_n_per_s, 0.0, 0.0);
        assert_close!(c.de_m_per_s, T_S * dde, 1e-12);
        assert_close!(c.e_m, e + T_S * T_S * dde, 1e-12);
        assert_close!(c.x_c_m, c.x_d_m - c.e_m, 1e-15);
        // During the approach the model had a real rate when held (0.05 m/s at 0.1 s), so
        // the check above tells a restart at rest from one that kept the old rate.
        if at < 100 {
            assert!(
                moving.de_m_per_s.abs() > 0.01,
                "hold at {at}: ė = {:e}",
                moving.de_m_per_s
            );
        }
    }
}

#[test]
fn retract_moves_up_at_the_retract_speed_and_stops_at_the_safe_height() {
    // 0.02 m/s at 5 ms: 0.1 mm a period, up to the safe height −0.24 m.
    let p = TableI {
        safe_x_m: Some(-0.24),
        retract_speed_m_per_s: Some(0.02),
        ..TableI::default()
    }
    .build();
    let mut l = Loop::new(&p);
    let mut prev = l.run(600).x_c_m; // 3 s: in contact near −0.28
    assert!(prev < -0.275);
    l.core.command(CoreCommand::Retract).expect("retract");
    let mut moving = 0;
    for _ in 0..600 {
        let c = l.period();
        assert_eq!(c.mode, Mode::Retract);
        let dx = c.x_c_m - prev;
        if prev < -0.24 - 1e-4 {
            assert_close!(dx, 1e-4, 1e-12);
            moving += 1;
        } else {
            assert!((0.0..=1e-4 + 1e-12).contains(&dx), "Δx_c = {dx:e}");
        }
        prev = c.x_c_m;
    }
    assert_eq!(prev, -0.24, "stops at the safe height");
    // From ≈ −0.28 to −0.24 is ≈ 40 mm: ≈ 400 periods at 0.1 mm.
    assert!((395..=405).contains(&moving), "{moving} periods of motion");
}

// ---------------------------------------------------------------------------------------
// Gains scheduled by phase (`[control.tracking]`).
//
// S1's SAAC (k_p = 3, k_d = 0.1) with tracking gains k_p = 1, k_d = 0.05, a dwell of 4
// periods and a ramp of 4 periods. The reading stays at 9.9 N (inside the ±5 % band of
// 10 N), so e_f = 0.1 and ė_f = 0 from the second period: u = k_p · 0.1.
// TRACKING is entered in period i; the period after each one reads the phase it ended in,
// so periods i+1 … i+4 see 0, T, 2T, 3T of TRACKING (inside the dwell: k_p = 3), period
// i+5 sees 4T: the ramp's first quarter, k_p = 3 + ¼ (1 − 3) = 2.5, k_d = 0.0875; then
// 2.0, 1.5 and 1.0. Contact lost (FREE): the base gains from the next period on.
// ---------------------------------------------------------------------------------------

#[test]
fn tracking_gains_ramp_in_after_the_dwell_and_drop_on_loss_of_contact() {
    let mut p = s1("saac");
    p.control.tracking = Some(saac_console::profile::TrackingGains {
        k_p: Some(1.0),
        k_d_s: Some(0.05),
        b_n_s_per_m: None,
        dwell_s: 4.0 * T_S,
        ramp_s: 4.0 * T_S,
    });
    let mut core = ControlCore::new(&p.core_params(), Mode::Run);
    let at = Feedback {
        x_m: -0.275,
        f_n: 9.9,
    };
    let cycles: Vec<Cycle> = (0..200).map(|n| core.step(n as f64 * T_S, at)).collect();
    let i = cycles
        .iter()
        .position(|c| c.phase == Phase::Tracking)
        .expect("tracking");
    for c in &cycles[..=i + 4] {
        assert_eq!(
            (c.k_p, c.k_d_s, c.b_n_s_per_m),
            (3.0, 0.1, 600.0),
            "period {}",
            c.n
        );
    }
    let want = [(2.5, 0.0875), (2.0, 0.075), (1.5, 0.0625), (1.0, 0.05)];
    for (k, (k_p, k_d)) in want.iter().enumerate() {
        let c = &cycles[i + 5 + k];
        assert_close!(c.k_p, *k_p, 1e-12);
        assert_close!(c.k_d_s, *k_d, 1e-12);
        // The admittance saw u = k_p e_f with the k_p in force.
        let prev = &cycles[i + 4 + k];
        let (_, u) = dde_and_u(prev.e_m, prev.de_m_per_s, c);
        assert_close!(u, k_p * 0.1, 1e-6);
    }
    assert!(cycles[i + 9..].iter().all(|c| c.k_p == 1.0 && c.k_d_s == 0.05));

    // Contact lost: free after S1's release dwell, then the base gains at once.
    let lost: Vec<Cycle> = (0..50)
        .map(|n| core.step((200 + n) as f64 * T_S, Feedback { x_m: -0.26, f_n: 0.0 }))
        .collect();
    let j = lost.iter().position(|c| c.phase == Phase::Free).expect("free");
    assert_eq!(
        lost[j].k_p, 1.0,
        "the period that finds contact lost still ran on them"
    );
    assert!(lost[j + 1..].iter().all(|c| c.k_p == 3.0 && c.k_d_s == 0.1));

    // The operator's gains are the gains from then on, in every phase.
    let mut g = core.gains();
    g.k_p = 4.0;
    core.command(CoreCommand::SetGains(g)).unwrap();
    let again: Vec<Cycle> = (0..200).map(|n| core.step((250 + n) as f64 * T_S, at)).collect();
    assert!(again.iter().any(|c| c.phase == Phase::Tracking));
    assert!(again.iter().all(|c| c.k_p == 4.0));
}

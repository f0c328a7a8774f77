use super::*;
use crate::cycle::Phase;
use ControllerKind::*;

fn cyc(n: u64, f_e: f64, c: ControllerKind, mode: Mode) -> Cycle {
    let phase = if f_e > 0.5 { Phase::Contact } else { Phase::Free };
    Cycle {
        n,
        t_s: n as f64,
        f_d_n: 10.0,
        f_e_n: f_e,
        controller: c,
        phase,
        mode,
        ..Cycle::default()
    }
}

fn run(seq: &[(f64, ControllerKind, Mode)]) -> Vec<Cycle> {
    seq.iter()
        .enumerate()
        .map(|(i, (f, c, m))| cyc(i as u64, *f, *c, *m))
        .collect()
}

fn close(a: Option<f64>, b: f64) -> bool {
    // |e_f| is kept in f32: 1e-7 of itself.
    a.is_some_and(|a| (a - b).abs() < 1e-6)
}

#[test]
fn splits_at_switches_with_figures_by_hand() {
    use Mode::Run;
    // t: 0   1   2     3    4     5    | 6    7     8    9    10  (switch to AAC at t = 6)
    // f: 0   5   10.2  9.9  10.3  9.8  | 11   10.1  10   9.6  10.2
    let cycles = run(&[
        (0.0, Saac, Run),
        (5.0, Saac, Run),
        (10.2, Saac, Run),
        (9.9, Saac, Run),
        (10.3, Saac, Run),
        (9.8, Saac, Run),
        (11.0, Aac, Run),
        (10.1, Aac, Run),
        (10.0, Aac, Run),
        (9.6, Aac, Run),
        (10.2, Aac, Run),
    ]);
    let s = of_run(&cycles, &[], 0.05, 1e-3, 10.0); // a short period: no slack at the window ends
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].start, s[0].end, s[1].start, s[1].end), (0, 6, 6, 11));
    assert_eq!((s[0].cause, s[1].cause), (Cause::Start, Cause::Switch(Aac)));
    assert_eq!(
        (s[0].t0_s, s[0].t1_s, s[1].t0_s, s[1].t1_s),
        (0.0, 5.0, 6.0, 10.0)
    );
    // SAAC: contact at 1 s; last out-of-band sample at 1 s, settled from 2 s: 1 s after contact.
    assert_eq!(s[0].t_contact_s, Some(1.0));
    assert_eq!(s[0].t_settle_s, Some(1.0));
    // Settled over [2, 5]: the steady window is its second half, [3.5, 5]: t = 4 and 5.
    assert_eq!(s[0].steady_s, Some([3.5, 5.0]));
    // Errors −0.3, 0.2: MSE (0.09 + 0.04)/2 = 0.065, max 0.3.
    assert!(close(s[0].mse_n2, 0.065), "{:?}", s[0].mse_n2);
    assert!(close(s[0].max_abs_error_n, 0.3));
    assert!((s[0].overshoot_n - 0.3).abs() < 1e-12);
    // AAC began in contact (0 s from its start); out of band at 6 s, settled from 7 s;
    // steady window [8.5, 10]: t = 9 and 10, errors 0.4, −0.2 → MSE 0.1, max 0.4.
    assert_eq!(s[1].t_contact_s, Some(0.0));
    assert_eq!(s[1].t_settle_s, Some(1.0));
    assert!((s[1].overshoot_n - 1.0).abs() < 1e-12);
    assert_eq!(s[1].steady_s, Some([8.5, 10.0]));
    assert!(close(s[1].mse_n2, 0.1));
    assert!(close(s[1].max_abs_error_n, 0.4));
}

#[test]
fn periods_out_of_the_loop_belong_to_no_segment() {
    use Mode::{Hold, Idle, Retract, Run};
    // t: 0 idle, 1 idle | 2 run 0 N, 3 run 10 N, 4 run 10.2 N | 5 hold | 6 run 9.9, 7 run 10.4
    // | 8 retract.
    let cycles = run(&[
        (0.0, Saac, Idle),
        (0.0, Saac, Idle),
        (0.0, Saac, Run),
        (10.0, Saac, Run),
        (10.2, Saac, Run),
        (10.1, Saac, Hold),
        (9.9, Saac, Run),
        (10.4, Saac, Run),
        (0.0, Saac, Retract),
    ]);
    let s = of_run(&cycles, &[], 0.05, 1e-3, 10.0);
    assert_eq!(s.len(), 2);
    // The first from the Start (t = 2), timed from there: contact 1 s later, settled at once.
    assert_eq!((s[0].cause, s[0].start, s[0].end), (Cause::Start, 2, 5));
    assert_eq!((s[0].t0_s, s[0].t1_s), (2.0, 4.0));
    assert_eq!((s[0].t_contact_s, s[0].t_settle_s), (Some(1.0), Some(0.0)));
    // Settled over [3, 4]: window [3.5, 4]: t = 4, error −0.2 → MSE 0.04.
    assert_eq!(s[0].steady_s, Some([3.5, 4.0]));
    assert!(close(s[0].mse_n2, 0.04));
    // The resume after the hold: in contact from its first period (t = 6), in band at
    // 6 and 7 (|e| 0.1, 0.4 ≤ 0.5): window [6.5, 7]: t = 7, error −0.4 → MSE 0.16.
    assert_eq!((s[1].cause, s[1].start, s[1].end), (Cause::Start, 6, 8));
    assert_eq!((s[1].t_contact_s, s[1].t_settle_s), (Some(0.0), Some(0.0)));
    assert!(close(s[1].mse_n2, 0.16));
    assert!(close(s[1].max_abs_error_n, 0.4));
    assert!((s[1].overshoot_n - 0.4).abs() < 1e-12);
}

#[test]
fn an_operator_set_point_cuts_and_a_ramp_does_not() {
    let mut seg = Segmenter::new(0.05, 1e-3, 10.0);
    let mut c = cyc(0, 10.0, Saac, Mode::Run);
    seg.push(&c);
    // The ramp moves f_d every period: no cut.
    for (n, f_d) in [(1, 10.5), (2, 11.0)] {
        c.n = n;
        c.t_s = n as f64;
        c.f_d_n = f_d;
        seg.push(&c);
    }
    // A command to the target it already has: no cut either.
    seg.set_point(10.0);
    c.n = 3;
    c.t_s = 3.0;
    seg.push(&c);
    assert!(seg.closed().is_empty());
    // A new target cuts at the next period, and only there.
    seg.set_point(12.0);
    for n in [4, 5] {
        c.n = n;
        c.t_s = n as f64;
        seg.push(&c);
    }
    let s = seg.finish();
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].start, s[0].end, s[1].start, s[1].end), (0, 4, 4, 6));
    assert_eq!(s[1].cause, Cause::SetPoint(12.0));
    assert_eq!((s[1].t0_s, s[1].t1_s), (4.0, 5.0));
    // The same cut from indexed commands, as a log gives them.
    let cycles: Vec<Cycle> = (0..6).map(|n| cyc(n, 10.0, Saac, Mode::Run)).collect();
    let s = of_run(&cycles, &[(3, 10.0), (4, 12.0)], 0.05, 1e-3, 10.0);
    assert_eq!(
        s.iter().map(|g| (g.start, g.end)).collect::<Vec<_>>(),
        vec![(0, 4), (4, 6)]
    );
}

#[test]
fn an_unsettled_segment_has_no_steady_figures() {
    let cycles: Vec<_> = (0..5).map(|i| cyc(i, 20.0, Ac, Mode::Run)).collect();
    let s = of_run(&cycles, &[], 0.05, 1e-3, 10.0);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].steady_s, None);
    assert_eq!(s[0].mse_n2, None);
    assert!(of_run(&[], &[], 0.05, 1.0, 10.0).is_empty());
    let idle: Vec<_> = (0..3).map(|i| cyc(i, 0.0, Ac, Mode::Idle)).collect();
    assert!(of_run(&idle, &[], 0.05, 1.0, 10.0).is_empty());
}

#[test]
fn reads_the_logged_fd_command() {
    assert_eq!(logged_set_point("command", "command fd=11"), Some(11.0));
    assert_eq!(logged_set_point("command", "command fd=10.5"), Some(10.5));
    assert_eq!(logged_set_point("command", "command kp=1"), None);
    assert_eq!(logged_set_point("refused", "refused fd"), None);
}

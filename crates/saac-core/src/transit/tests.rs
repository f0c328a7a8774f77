use super::*;

const PERIOD_S: f64 = 0.005;

/// A console-like transit: 0.25 m/s, 1 m/s², 5 m/s³ (v ≥ a²/j, so a long leg reaches both limits).
const LIMITS: Limits = Limits {
    speed_m_per_s: 0.25,
    accel_m_per_s2: 1.0,
    jerk_m_per_s3: 5.0,
};

/// Up to a clearance height, across, down: legs of 0.15, 0.5 and 0.2 m.
const UP_ACROSS_DOWN: [[f64; 3]; 4] = [
    [0.4, -0.1, 0.3],
    [0.4, -0.1, 0.45],
    [0.1, 0.3, 0.45],
    [0.1, 0.3, 0.25],
];

fn plan(points: &[[f64; 3]]) -> Transit {
    match Transit::plan(points, LIMITS, PERIOD_S) {
        Ok(t) => t,
        Err(e) => panic!("plan failed: {e}"),
    }
}

/// The start sample and every stepped sample up to the first done one.
fn run(t: &mut Transit) -> Vec<Sample> {
    let mut out = vec![t.at(0.0)];
    for _ in 0..1_000_000 {
        let s = t.step();
        out.push(s);
        if s.done {
            return out;
        }
    }
    panic!("not done after 1e6 periods");
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] - b[i])
}
fn norm(a: [f64; 3]) -> f64 {
    a[0].hypot(a[1]).hypot(a[2])
}

/// Distance of `p` from the segment `a`–`b`.
fn off_segment_m(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let (ab, ap) = (sub(b, a), sub(p, a));
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let u = (dot(ap, ab) / dot(ab, ab)).clamp(0.0, 1.0);
    norm(sub(ap, ab.map(|x| x * u)))
}

/// Peak |Δᵏp|/hᵏ over the samples, k = 1, 2, 3: finite-difference speed, accel and jerk.
fn fd_peaks(p: &[[f64; 3]], h: f64) -> [f64; 3] {
    let d = |q: &[[f64; 3]]| -> Vec<[f64; 3]> { q.windows(2).map(|w| sub(w[1], w[0])).collect() };
    let (d1, d2, d3) = (d(p), d(&d(p)), d(&d(&d(p))));
    let peak = |q: &[[f64; 3]], k: i32| q.iter().map(|x| norm(*x)).fold(0.0, f64::max) / h.powi(k);
    [peak(&d1, 1), peak(&d2, 2), peak(&d3, 3)]
}

/// Finite differences within the limits. The path is C² (rest-to-rest corners, and a stop starts from
/// the current p, v, a) with bounded jerk, so Δᵏp/hᵏ is a mean of p⁽ᵏ⁾ under a non-negative kernel of
/// unit mass (the B-spline Peano kernel): in exact arithmetic it cannot exceed the limit. What is left
/// is rounding: each position is off by ≤ ~4ε·|p| per coordinate (the lerp, s/L), which the k-th
/// difference amplifies by ≤ 2ᵏ/hᵏ (√3 for the norm); plus Ruckig's own ~1e-15 relative rounding of
/// its phase limits, covered by 1e-9 relative.
fn assert_fd_within(p: &[[f64; 3]], lim: Limits, h: f64, what: &str) {
    let p_max = p
        .iter()
        .flat_map(|q| q.iter())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let limits = [lim.speed_m_per_s, lim.accel_m_per_s2, lim.jerk_m_per_s3];
    for (k, (peak, limit)) in fd_peaks(p, h).into_iter().zip(limits).enumerate() {
        let k = k as i32 + 1;
        let rounding = 2f64.powi(k) * 4.0 * f64::EPSILON * p_max * 3f64.sqrt() / h.powi(k);
        let tol = limit * 1e-9 + rounding;
        assert!(
            peak <= limit + tol,
            "{what}: FD derivative {k} peaks at {peak} > {limit} + {tol:e}"
        );
    }
}

/// Rest to rest over L with max speed and accel both reached (v ≥ a²/j, L ≥ v(v/a + a/j)): each ramp
/// to v takes v/a + a/j (two jerk phases a/j, one constant-accel phase v/a − a/j) and covers
/// v(v/a + a/j)/2 by symmetry, so T = 2(v/a + a/j) + (L − v(v/a + a/j))/v = L/v + v/a + a/j.
#[test]
fn a_long_leg_takes_the_closed_form_trapezoid_time() {
    let (v, a, j) = (LIMITS.speed_m_per_s, LIMITS.accel_m_per_s2, LIMITS.jerk_m_per_s3);
    let l = 0.5;
    assert!(v >= a * a / j && l >= v * (v / a + a / j));
    let t = plan(&[[0.0; 3], [l, 0.0, 0.0]]);
    let expected_s = l / v + v / a + a / j; // 2.45 s
    assert!(
        (t.duration_s() - expected_s).abs() < 1e-9,
        "{} vs {expected_s}",
        t.duration_s()
    );
    // It cruises at max speed in the middle.
    let mid = t.at(expected_s / 2.0);
    assert!((mid.speed_m_per_s - v).abs() < 1e-12 && mid.accel_m_per_s2.abs() < 1e-12);
}

/// Short leg, neither v nor a reached: four jerk phases of τ (+j, −j, −j, +j), L = 2jτ³, so
/// T = 4τ = 4(L/2j)^(1/3); the peak speed jτ² at T/2 and peak accel jτ must stay below v and a.
#[test]
fn a_short_leg_takes_the_closed_form_jerk_only_time() {
    let (v, a, j) = (LIMITS.speed_m_per_s, LIMITS.accel_m_per_s2, LIMITS.jerk_m_per_s3);
    let l = 0.01;
    let tau_s = (l / (2.0 * j)).cbrt(); // 0.1 s
    assert!(j * tau_s * tau_s < v && j * tau_s < a);
    let t = plan(&[[0.0; 3], [0.0, l, 0.0]]);
    assert!((t.duration_s() - 4.0 * tau_s).abs() < 1e-9, "{}", t.duration_s());
    let peak = t.at(2.0 * tau_s).speed_m_per_s;
    assert!((peak - j * tau_s * tau_s).abs() < 1e-12, "{peak}");
    assert!((t.at(tau_s).accel_m_per_s2 - j * tau_s).abs() < 1e-12);
}

/// Short leg, a reached but not v: jerk phases τ = a/j around a constant-accel phase x, peak speed
/// a(τ + x), and L = a(τ + x)(2τ + x) (peak speed × ramp time, by symmetry): x from the quadratic
/// x² + 3τx + 2τ² − L/a = 0, T = 2(2τ + x).
#[test]
fn a_short_leg_reaching_max_accel_takes_the_closed_form_time() {
    let (v, a, j) = (LIMITS.speed_m_per_s, LIMITS.accel_m_per_s2, LIMITS.jerk_m_per_s3);
    let l = 0.1;
    let tau_s = a / j;
    let x_s = (-3.0 * tau_s + (tau_s * tau_s + 4.0 * l / a).sqrt()) / 2.0;
    assert!(x_s > 0.0 && a * (tau_s + x_s) < v);
    let t = plan(&[[0.0; 3], [0.0, 0.0, -l]]);
    assert!(
        (t.duration_s() - 2.0 * (2.0 * tau_s + x_s)).abs() < 1e-9,
        "{}",
        t.duration_s()
    );
}

#[test]
fn sampled_legs_stay_within_the_limits_on_the_segments_and_end_on_target_at_rest() {
    for points in [&UP_ACROSS_DOWN[..2], &UP_ACROSS_DOWN[1..3], &UP_ACROSS_DOWN[..]] {
        let mut t = plan(points);
        let samples = run(&mut t);
        let p: Vec<[f64; 3]> = samples.iter().map(|s| s.p_m).collect();
        assert_fd_within(&p, LIMITS, PERIOD_S, "transit");
        let last = samples[samples.len() - 1];
        assert_eq!(last.p_m, points[points.len() - 1], "ends exactly at the target");
        assert_eq!(
            (last.v_m_per_s, last.speed_m_per_s, last.accel_m_per_s2),
            ([0.0; 3], 0.0, 0.0)
        );
        assert!(t.is_done() && !t.is_stopping() && !t.is_stopped() && t.progress() == 1.0);
        // Last FD speed: the final period's mean speed, small (the profile's tail is cubic).
        assert!(norm(sub(p[p.len() - 1], p[p.len() - 2])) / PERIOD_S < 1e-3);
        for s in &samples {
            let off = off_segment_m(s.p_m, points[s.leg], points[s.leg + 1]);
            assert!(off < 1e-12, "{off} m off leg {}", s.leg);
            assert!(s.speed_m_per_s >= -1e-12 && s.speed_m_per_s <= LIMITS.speed_m_per_s * (1.0 + 1e-12));
        }
        // Still done, at the same point, later on.
        assert_eq!(t.step(), last);
    }
}

#[test]
fn three_legs_play_in_order_each_rest_to_rest_and_the_durations_add() {
    let mut t = plan(&UP_ACROSS_DOWN);
    let legs: Vec<&Leg> = t.legs().collect();
    assert_eq!(legs.len(), 3);
    let mut sum_s = 0.0;
    for (i, leg) in legs.iter().enumerate() {
        // Each leg as long as the same leg planned alone, starting where the previous one ends.
        let alone = plan(&UP_ACROSS_DOWN[i..i + 2]);
        assert_eq!(leg.duration_s(), alone.duration_s());
        assert_eq!(leg.start_s(), sum_s);
        assert_eq!(
            (leg.from_m(), leg.to_m()),
            (UP_ACROSS_DOWN[i], UP_ACROSS_DOWN[i + 1])
        );
        // At rest at its ends.
        for tau_s in [0.0, leg.duration_s()] {
            let s = t.at(leg.start_s() + tau_s);
            assert!(
                s.speed_m_per_s.abs() < 1e-12 && s.accel_m_per_s2.abs() < 1e-12,
                "{s:?}"
            );
        }
        sum_s += leg.duration_s();
    }
    assert_eq!(t.duration_s(), sum_s);
    // Closed forms: 0.15 and 0.2 m reach both limits too (≥ v(v/a + a/j) = 0.1125 m).
    let closed_s: f64 = [0.15, 0.5, 0.2].iter().map(|l| l / 0.25 + 0.25 + 0.2).sum();
    assert!((t.duration_s() - closed_s).abs() < 1e-9);
    let samples = run(&mut t);
    assert!(samples.windows(2).all(|w| w[1].leg >= w[0].leg), "legs in order");
    assert_eq!(samples.iter().map(|s| s.leg).max(), Some(2));
    // Done on the first period at or past the duration.
    let n = samples.len() - 1;
    assert!(n as f64 * PERIOD_S >= sum_s && ((n - 1) as f64) * PERIOD_S < sum_s);
    assert!((t.elapsed_s() - n as f64 * PERIOD_S).abs() < 1e-12);
}

#[test]
fn progress_runs_from_0_to_1_by_path_length() {
    let mut t = plan(&UP_ACROSS_DOWN);
    assert_eq!(t.progress(), 0.0);
    let (mut last, mut halfway) = (0.0, false);
    while !t.step().done {
        assert!(t.progress() >= last);
        last = t.progress();
        // Halfway along the middle leg (it starts at 0.15/0.25 + 0.45 s and lasts 2.45 s):
        // (0.15 + 0.25) / 0.85 of the path.
        if (t.elapsed_s() - (1.05 + 2.45 / 2.0)).abs() < 1e-9 {
            assert!((t.progress() - 0.4 / 0.85).abs() < 1e-12, "{}", t.progress());
            halfway = true;
        }
    }
    assert!(halfway && t.progress() == 1.0);
}

/// A stop from cruise: the decel ramp mirrors the accel ramp, v(v/a + a/j)/2 = 0.05625 m in
/// v/a + a/j = 0.45 s.
#[test]
fn a_stop_from_cruise_takes_the_closed_form_distance_and_time() {
    let mut t = plan(&[[0.0; 3], [1.0, 0.0, 0.0]]);
    while t.elapsed_s() < 2.0 {
        t.step();
    }
    let expected_m = 0.25 * (0.25 + 0.2) / 2.0;
    assert!(
        (t.stopping_distance_m() - expected_m).abs() < 1e-12,
        "{}",
        t.stopping_distance_m()
    );
    let (k0, x0) = (t.elapsed_s(), t.step().p_m[0]);
    t.stop();
    let d = t.stopping_distance_m();
    while !t.step().done {}
    assert!((t.elapsed_s() - k0 - PERIOD_S - 0.45).abs() <= PERIOD_S);
    assert!((t.step().p_m[0] - x0 - d).abs() < 1e-12);
}

/// Stop from every 5th period of the three legs, compared with the prediction and the limits.
#[test]
fn stops_from_many_states_rest_where_predicted_within_the_limits() {
    let mut master = plan(&UP_ACROSS_DOWN);
    let mut history = vec![master.at(0.0).p_m];
    let mut stops = 0;
    while !master.is_done() {
        if master.k % 5 == 0 {
            check_stop(master.clone(), &UP_ACROSS_DOWN, &history);
            stops += 1;
        }
        history.push(master.step().p_m);
    }
    assert!(stops >= 190, "{stops}");
}

/// Stop `t` (planned through `points`) now; `history` holds its positions so far, for finite
/// differences across the switch.
fn check_stop(mut t: Transit, points: &[[f64; 3]], history: &[[f64; 3]]) {
    let (lim, h) = (t.limits(), t.period_s());
    let predicted_m = t.stopping_distance_m();
    assert_eq!(t.stopping_distance_m(), predicted_m, "the probe leaves no trace");
    let start = t.sample(t.leg, t.now, false);
    let (p0, leg) = (start.p_m, start.leg);
    t.stop();
    assert!(t.is_stopping());
    assert_eq!(t.stopping_distance_m(), predicted_m, "the same profile");
    let mut p = history[history.len().saturating_sub(3)..].to_vec();
    let (mut last, mut path_m) = (start, 0.0);
    for i in 0.. {
        if i == 7 {
            t.stop(); // idempotent: a second Space changes nothing
        }
        let s = t.step();
        let (dp, dv) = (norm(sub(s.p_m, last.p_m)), norm(sub(s.v_m_per_s, last.v_m_per_s)));
        assert!(dp <= lim.speed_m_per_s * h * (1.0 + 1e-9), "jump {dp} m");
        assert!(
            dv <= lim.accel_m_per_s2 * h * (1.0 + 1e-9) + 1e-12,
            "velocity step {dv}"
        );
        assert!(s.jerk_m_per_s3.abs() <= lim.jerk_m_per_s3 * (1.0 + 1e-9));
        assert!(s.accel_m_per_s2.abs() <= lim.accel_m_per_s2 * (1.0 + 1e-9));
        assert!(s.speed_m_per_s >= -1e-12, "no going back: {s:?}");
        assert_eq!(s.leg, leg, "stays on its leg");
        assert!(off_segment_m(s.p_m, points[leg], points[leg + 1]) < 1e-12);
        p.push(s.p_m);
        path_m += dp;
        last = s;
        if s.done {
            break;
        }
    }
    assert_fd_within(&p, lim, h, "stop");
    let travelled_m = norm(sub(last.p_m, p0));
    assert!(
        (travelled_m - predicted_m).abs() < 1e-9,
        "{travelled_m} vs {predicted_m}"
    );
    assert!((path_m - travelled_m).abs() < 1e-12, "no going back");
    assert!(t.is_done() && t.is_stopped() && !t.is_stopping() && t.stopping_distance_m() == 0.0);
    assert_eq!((last.v_m_per_s, last.accel_m_per_s2), ([0.0; 3], 0.0));
    t.stop();
    assert_eq!(t.step(), last, "stays at rest");
}

/// A small deterministic generator (xorshift64*): no dev-dependency for a few random cases.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Log-uniform in [lo, hi].
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        lo * (hi / lo).powf(self.unit())
    }
}

/// Random limits, periods and points in a 1 m box; each run through, and stopped at random periods.
#[test]
fn random_transits_and_stops_keep_to_the_limits() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..300 {
        let limits = Limits {
            speed_m_per_s: rng.log(0.01, 1.0),
            accel_m_per_s2: rng.log(0.1, 10.0),
            jerk_m_per_s3: rng.log(0.5, 200.0),
        };
        let period_s = [0.001, 0.004, 0.005][(rng.unit() * 3.0) as usize % 3];
        let n = 2 + (rng.unit() * 3.0) as usize % 3;
        let points: Vec<[f64; 3]> = (0..n).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        let Ok(mut t) = Transit::plan(&points, limits, period_s) else {
            panic!("{points:?} {limits:?}");
        };
        let stop_at: Vec<u64> = (0..3)
            .map(|_| (rng.unit() * t.duration_s() / period_s) as u64)
            .collect();
        let mut history = vec![t.at(0.0).p_m];
        while !t.is_done() {
            if stop_at.contains(&t.k) {
                check_stop(t.clone(), &points, &history);
            }
            history.push(t.step().p_m);
        }
        assert_fd_within(&history, limits, period_s, "random transit");
        assert_eq!(history.last(), points.last());
    }
}

#[test]
fn stop_before_the_start_and_after_the_end_changes_nothing() {
    let mut t = plan(&UP_ACROSS_DOWN);
    assert_eq!(t.stopping_distance_m(), 0.0);
    t.stop();
    let s = t.step();
    assert!(s.done && t.is_stopped() && s.p_m == UP_ACROSS_DOWN[0]);
    let mut t = plan(&UP_ACROSS_DOWN);
    let end = *run(&mut t).last().unwrap_or(&t.at(0.0));
    t.stop();
    assert!(!t.is_stopped() && t.step() == end);
}

#[test]
fn at_clamps_its_time() {
    let t = plan(&UP_ACROSS_DOWN);
    assert_eq!(t.at(-1.0), t.at(0.0));
    assert_eq!(t.at(f64::NAN), t.at(0.0));
    assert_eq!(t.at(f64::INFINITY).p_m, UP_ACROSS_DOWN[3]);
    assert!(t.at(f64::INFINITY).done && !t.at(0.0).done);
    assert_eq!(t.at(0.0).p_m, UP_ACROSS_DOWN[0]);
}

fn plan_err(points: &[[f64; 3]], limits: Limits, period_s: f64) -> String {
    match Transit::plan(points, limits, period_s) {
        Ok(_) => panic!("{points:?} {limits:?} {period_s} planned"),
        Err(e) => {
            let msg = e.to_string();
            assert_eq!(msg.lines().count(), 1, "one-line message: {msg}");
            msg
        }
    }
}

#[test]
fn bad_limits_and_periods_are_refused_by_name_and_value() {
    let two = &UP_ACROSS_DOWN[..2];
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let shown = format!("{bad:?}");
        for (name, limits) in [
            (
                "speed_m_per_s",
                Limits {
                    speed_m_per_s: bad,
                    ..LIMITS
                },
            ),
            (
                "accel_m_per_s2",
                Limits {
                    accel_m_per_s2: bad,
                    ..LIMITS
                },
            ),
            (
                "jerk_m_per_s3",
                Limits {
                    jerk_m_per_s3: bad,
                    ..LIMITS
                },
            ),
        ] {
            let msg = plan_err(two, limits, PERIOD_S);
            assert!(msg.contains(name) && msg.contains(&shown), "{msg}");
        }
        let msg = plan_err(two, LIMITS, bad);
        assert!(msg.contains("period_s") && msg.contains(&shown), "{msg}");
    }
}

#[test]
fn bad_points_are_refused_with_the_point() {
    let mut points = UP_ACROSS_DOWN;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        points[2][1] = bad;
        let msg = plan_err(&points, LIMITS, PERIOD_S);
        assert!(
            msg.contains("point 2") && msg.contains(&format!("{bad:?}")),
            "{msg}"
        );
    }
    let five = [
        [0.0; 3],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0; 3],
    ];
    let msg = plan_err(&five, LIMITS, PERIOD_S);
    assert!(
        msg.contains("5 points") && msg.contains("4 legs") && msg.contains("at most 3"),
        "{msg}"
    );
    assert!(plan_err(&five[..1], LIMITS, PERIOD_S).contains("got 1"));
    assert!(plan_err(&[], LIMITS, PERIOD_S).contains("got 0"));
    // Finite points too far apart for a finite length.
    let msg = plan_err(&[[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0]], LIMITS, PERIOD_S);
    assert!(msg.contains("leg 0") && msg.contains("inf"), "{msg}");
}

#[test]
fn a_zero_length_plan_is_done_at_once() {
    let p = [0.3, -0.2, 0.1];
    let mut t = plan(&[p, p, p]);
    assert_eq!((t.duration_s(), t.legs().count(), t.progress()), (0.0, 0, 1.0));
    assert!(t.is_done() && t.stopping_distance_m() == 0.0);
    let s = t.step();
    assert!(s.done && s.p_m == p && s.v_m_per_s == [0.0; 3] && s.leg == 0);
    t.stop();
    assert_eq!((t.step(), t.at(1.0), t.elapsed_s()), (s, s, 0.0));
}

#[test]
fn repeated_points_are_skipped() {
    let [a, b, ..] = UP_ACROSS_DOWN;
    let mut t = plan(&[a, a, b, b]);
    assert_eq!(t.legs().map(Leg::index).collect::<Vec<_>>(), [1]);
    assert_eq!(t.duration_s(), plan(&[a, b]).duration_s());
    let samples = run(&mut t);
    assert!(samples.iter().all(|s| s.leg == 1), "named by its first point");
    assert_eq!(samples.last().map(|s| s.p_m), Some(b));
}

/// Far-out but finite inputs: planned or refused with a message, and a planned one steps and stops
/// with finite samples; never a panic.
#[test]
fn extreme_inputs_never_panic() {
    let lengths = [1e-300, 1e-15, 1e-9, 1e-3, 1e3, 1e9, 1e150];
    let scales = [1e-300, 1e-9, 1.0, 1e9, 1e300];
    for &l in &lengths {
        for &sv in &scales {
            for &sa in &scales {
                for &sj in &scales {
                    let limits = Limits {
                        speed_m_per_s: sv,
                        accel_m_per_s2: sa,
                        jerk_m_per_s3: sj,
                    };
                    let points = [[0.0; 3], [l, 0.0, 0.0], [l, l, 0.0]];
                    match Transit::plan(&points, limits, PERIOD_S) {
                        Ok(mut t) => exercise(&mut t),
                        Err(e) => assert_eq!(e.to_string().lines().count(), 1, "{e}"),
                    }
                }
            }
        }
    }
}

fn exercise(t: &mut Transit) {
    for i in 0..300 {
        if i == 150 {
            assert!(t.stopping_distance_m() >= 0.0);
            t.stop();
        }
        let s = t.step();
        let finite = s.p_m.iter().chain(&s.v_m_per_s).all(|x| x.is_finite());
        assert!(finite && t.progress().is_finite(), "{s:?}");
        let _ = t.at(i as f64 * 0.37);
    }
}

#[test]
fn a_transit_can_move_to_the_control_thread() {
    fn is_send<T: Send>() {}
    is_send::<Transit>();
}

/// If Ruckig ever refused a stop (here forced with a zero jerk limit in its input, which it calls a
/// conflict), the tip finishes its current leg instead: rest to rest on the line, within the limits,
/// and the prediction says so.
#[test]
fn a_refused_stop_finishes_the_current_leg() {
    let mut t = plan(&UP_ACROSS_DOWN);
    while t.elapsed_s() < 2.0 {
        t.step();
    }
    let poison = |calc: &mut StopCalc| calc.input.max_jerk[0] = 0.0;
    poison(&mut t.stop_calc);
    poison(&mut t.probe.get_mut().calc);
    let (leg, left_m) = (t.at(2.0).leg, t.left_on_leg_m());
    assert_eq!((leg, t.stopping_distance_m()), (1, left_m));
    let p0 = t.sample(t.leg, t.now, false).p_m;
    t.stop();
    assert!(t.is_stopping() && t.stopping_distance_m() == left_m);
    let mut history = vec![t.at(1.99).p_m, t.at(1.995).p_m, p0];
    while !t.is_done() {
        let s = t.step();
        assert_eq!(s.leg, 1);
        history.push(s.p_m);
    }
    assert_fd_within(&history, LIMITS, PERIOD_S, "fallback");
    assert!(t.is_stopped() && history.last() == Some(&UP_ACROSS_DOWN[2]));
    assert!((norm(sub(UP_ACROSS_DOWN[2], p0)) - left_m).abs() < 1e-12);
    assert!(
        (t.elapsed_s() - (t.legs().nth(1).map_or(0.0, |l| l.start_s() + l.duration_s()))).abs() <= PERIOD_S
    );
}

fn empty() -> Transit {
    match Transit::empty(LIMITS, PERIOD_S) {
        Ok(t) => t,
        Err(e) => panic!("empty failed: {e}"),
    }
}

fn replan(t: &mut Transit, points: &[[f64; 3]]) {
    if let Err(e) = t.replan(points) {
        panic!("replan through {points:?} failed: {e}");
    }
}

/// Step until `t_s` has elapsed (or the transit is done); the positions commanded on the way.
fn step_until(t: &mut Transit, t_s: f64) -> Vec<[f64; 3]> {
    let mut p = Vec::new();
    while t.elapsed_s() < t_s - 1e-9 && !t.is_done() {
        p.push(t.step().p_m);
    }
    p
}

/// `t`, just replanned through `points` into used storage, is `plan`'s transit through them: the same legs
/// and the same samples, bit for bit, fresh (period 0, not stopping, not stopped).
fn assert_same_as_planned(t: &mut Transit, points: &[[f64; 3]]) {
    let mut fresh = plan(points);
    let legs = |t: &Transit| -> Vec<_> {
        t.legs()
            .map(|l| {
                (
                    l.index(),
                    l.from_m(),
                    l.to_m(),
                    l.length_m(),
                    l.start_s(),
                    l.duration_s(),
                )
            })
            .collect()
    };
    assert_eq!((t.duration_s(), legs(t)), (fresh.duration_s(), legs(&fresh)));
    assert_eq!(
        (t.elapsed_s(), t.progress(), t.position_m()),
        (0.0, fresh.progress(), points[0])
    );
    assert!(!t.is_stopping() && !t.is_stopped() && t.is_done() == fresh.is_done());
    assert_eq!(t.stopping_distance_m(), fresh.stopping_distance_m());
    for i in 0..=50 {
        let time_s = t.duration_s() * f64::from(i) / 50.0;
        assert_eq!(t.at(time_s), fresh.at(time_s), "at {time_s} s");
    }
    assert_eq!(run(t), run(&mut fresh), "stepped samples");
}

#[test]
fn empty_is_done_at_the_origin_and_checks_its_limits() {
    let mut t = empty();
    assert!(t.is_done() && !t.is_stopped() && t.legs().count() == 0);
    assert_eq!(
        (t.position_m(), t.duration_s(), t.progress()),
        ([0.0; 3], 0.0, 1.0)
    );
    assert_eq!(t.stopping_distance_m(), 0.0);
    t.stop();
    let s = t.step();
    assert!(s.done && s.p_m == [0.0; 3] && s.v_m_per_s == [0.0; 3] && t.elapsed_s() == 0.0);
    assert_eq!(t.at(1.0), s);
    let slow = Limits {
        speed_m_per_s: 0.0,
        ..LIMITS
    };
    let refused = Transit::empty(slow, PERIOD_S).err();
    assert_eq!(
        refused,
        Some(TransitError::Limit {
            name: "speed_m_per_s",
            value: 0.0
        })
    );
    assert_eq!(refused, Transit::plan(&UP_ACROSS_DOWN, slow, PERIOD_S).err());
    assert!(matches!(Transit::empty(LIMITS, f64::NAN), Err(TransitError::Period(p)) if p.is_nan()));
}

#[test]
fn plan_is_empty_then_replan() {
    let mut t = empty();
    assert!(!t.replan_is_continuous(UP_ACROSS_DOWN[0]), "from the origin");
    replan(&mut t, &UP_ACROSS_DOWN);
    assert_same_as_planned(&mut t, &UP_ACROSS_DOWN);
}

#[test]
fn a_replan_after_a_completed_plan_is_the_plan_of_its_points() {
    let mut t = plan(&UP_ACROSS_DOWN);
    let end = run(&mut t)[..].last().map(|s| s.p_m);
    assert_eq!(Some(t.position_m()), end);
    let mut back = UP_ACROSS_DOWN;
    back.reverse();
    assert!(t.replan_is_continuous(back[0]));
    replan(&mut t, &back);
    assert_same_as_planned(&mut t, &back);
    // Once more from there, through fewer legs (the third slot left over from before is not played).
    replan(&mut t, &UP_ACROSS_DOWN[2..]);
    assert_same_as_planned(&mut t, &UP_ACROSS_DOWN[2..]);
}

/// The abort case: stop mid-leg, then home from the rest point. The stitched history (plan, stop, the
/// new plan) stays within the limits: the new plan starts where and as (at rest) the stop ended.
#[test]
fn a_replan_after_a_stop_goes_on_from_the_rest_point_within_the_limits() {
    let mut t = plan(&UP_ACROSS_DOWN);
    let mut history = vec![t.at(0.0).p_m];
    history.extend(step_until(&mut t, 2.0));
    t.stop();
    while !t.is_done() {
        history.push(t.step().p_m);
    }
    let here = t.position_m();
    assert!(t.is_stopped() && history.last() == Some(&here));
    let home = [
        here,
        [here[0], here[1], 0.45],
        [0.4, -0.1, 0.45],
        UP_ACROSS_DOWN[0],
    ];
    assert!(t.replan_is_continuous(home[0]));
    replan(&mut t, &home);
    assert!(!t.is_stopped() && !t.is_done());
    assert_same_as_planned(&mut t, &home);
    replan(&mut t, &home);
    while !t.is_done() {
        history.push(t.step().p_m);
    }
    assert_fd_within(&history, LIMITS, PERIOD_S, "plan, stop, home");
    assert_eq!(history.last(), Some(&UP_ACROSS_DOWN[0]));
}

/// Mid-move the new plan takes over at once from its own first point, at rest: the commanded speed
/// drops to 0 in one period. Documented as the caller's to avoid, and `replan_is_continuous` says no.
#[test]
fn a_replan_mid_move_replaces_the_plan_at_once() {
    let mut t = plan(&UP_ACROSS_DOWN);
    step_until(&mut t, 2.0);
    let (here, speed) = (t.position_m(), t.at(t.elapsed_s()).speed_m_per_s);
    assert!(speed > 0.1 && !t.replan_is_continuous(here), "{speed}");
    let points = [here, UP_ACROSS_DOWN[2], UP_ACROSS_DOWN[3]];
    replan(&mut t, &points);
    assert_eq!(t.at(0.0).speed_m_per_s, 0.0);
    assert_same_as_planned(&mut t, &points);
    // Mid-stop too.
    let mut t = plan(&UP_ACROSS_DOWN);
    step_until(&mut t, 2.0);
    t.stop();
    t.step();
    assert!(t.is_stopping());
    let points = [t.position_m(), UP_ACROSS_DOWN[0]];
    replan(&mut t, &points);
    assert_same_as_planned(&mut t, &points);
}

/// Transits in every state `replan` may meet: fresh, cruising, stopping, stopped, done, empty.
fn transits_in_every_state() -> Vec<Transit> {
    let mut out = vec![empty(), plan(&UP_ACROSS_DOWN)];
    let mut t = plan(&UP_ACROSS_DOWN);
    step_until(&mut t, 2.0);
    out.push(t.clone());
    t.stop();
    t.step();
    out.push(t.clone());
    while !t.step().done {}
    out.push(t);
    let mut t = plan(&UP_ACROSS_DOWN[1..3]);
    run(&mut t);
    out.push(t);
    out
}

#[test]
fn a_failed_replan_rests_where_the_tip_was_commanded() {
    let [a, b, c, d] = UP_ACROSS_DOWN;
    let bad: [&[[f64; 3]]; 7] = [
        &[a, [0.1, f64::NAN, 0.2], c],
        &[a, b, [f64::INFINITY, 0.0, 0.0]],
        &[a, b, c, d, a],
        &[a],
        &[],
        &[[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0]],
        // Finite, but Ruckig refuses it (see `a_leg_ruckig_cannot_plan_is_refused`).
        &[a, b, [0.4, -0.1, 1e12]],
    ];
    let kind = |points| match Transit::plan(points, LIMITS, PERIOD_S) {
        Ok(_) => "planned",
        Err(TransitError::TooFewPoints(_)) => "few",
        Err(TransitError::TooManyLegs { .. }) => "many",
        Err(TransitError::Point { .. }) => "point",
        Err(TransitError::Length { .. }) => "length",
        Err(TransitError::Planner { .. }) => "ruckig",
        Err(_) => "other",
    };
    let kinds: Vec<&str> = bad.iter().map(|p| kind(p)).collect();
    assert_eq!(
        kinds,
        ["point", "point", "many", "few", "few", "length", "ruckig"]
    );
    for state in transits_in_every_state() {
        for points in bad {
            let mut t = state.clone();
            let here = t.position_m();
            let e = t.replan(points);
            // Debug, not ==: the NaN point.
            let planned = Transit::plan(points, LIMITS, PERIOD_S).err();
            assert!(e.is_err());
            assert_eq!(format!("{:?}", e.err()), format!("{planned:?}"));
            assert!(t.is_done() && !t.is_stopping() && !t.is_stopped() && t.legs().count() == 0);
            assert_eq!((t.position_m(), t.duration_s(), t.elapsed_s()), (here, 0.0, 0.0));
            let s = t.step();
            assert!(s.done && s.p_m == here && s.v_m_per_s == [0.0; 3] && s.accel_m_per_s2 == 0.0);
            assert_eq!((t.at(0.0), t.stopping_distance_m(), t.progress()), (s, 0.0, 1.0));
            // And it plans again from there.
            assert!(t.replan_is_continuous(here));
            replan(&mut t, &[here, a]);
            assert_same_as_planned(&mut t, &[here, a]);
        }
    }
}

/// Ruckig fails on finite legs only far out: a 1e12 m leg at the console's limits is one (its step 1
/// finds no profile within its absolute tolerances). `plan` and `replan` refuse it with a static reason.
#[test]
fn a_leg_ruckig_cannot_plan_is_refused() {
    let points = [[0.0; 3], [0.0, 1e12, 0.0]];
    let msg = plan_err(&points, LIMITS, PERIOD_S);
    assert!(msg.contains("leg 0") && msg.contains("error in step 1"), "{msg}");
    let mut t = plan(&UP_ACROSS_DOWN);
    let e = t.replan(&points);
    assert_eq!(
        e,
        Err(TransitError::Planner {
            leg: 0,
            length_m: 1e12,
            reason: "Calculator error: error in step 1, dof: 0"
        })
    );
    assert!(t.is_done() && t.position_m() == UP_ACROSS_DOWN[0]);
}

#[test]
fn the_error_carries_no_heap_data() {
    fn is_copy<T: Copy>() {}
    is_copy::<TransitError>();
}

#[test]
fn rest_at_drops_the_plan_and_refuses_a_point_that_is_not_finite() {
    let mut t = plan(&UP_ACROSS_DOWN);
    step_until(&mut t, 1.0);
    let p = [0.2, 0.1, 0.5];
    assert_eq!(t.rest_at(p), Ok(()));
    assert!(t.is_done() && t.legs().count() == 0 && t.replan_is_continuous(p));
    assert_eq!((t.step().p_m, t.position_m()), (p, p));
    let nan = [0.0, f64::NAN, 0.0];
    assert!(matches!(
        t.rest_at(nan),
        Err(TransitError::Point { index: 0, .. })
    ));
    assert_eq!(t.position_m(), p, "unchanged");
}

/// Random points (some repeated), replanned one after the other into one transit from wherever the last
/// one was left (run part way, sometimes stopped), each equal to `plan`'s transit through them.
#[test]
fn many_replans_into_one_transit_equal_fresh_plans() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut t = empty();
    for i in 0..200 {
        let n = 2 + (rng.unit() * 3.0) as usize % 3;
        let mut points: Vec<[f64; 3]> = (0..n).map(|_| [rng.unit(), rng.unit(), rng.unit()]).collect();
        points[0] = t.position_m();
        if i % 7 == 0 {
            points[1] = points[0];
        }
        replan(&mut t, &points);
        assert_same_as_planned(&mut t, &points);
        replan(&mut t, &points);
        let until_s = rng.unit() * t.duration_s();
        step_until(&mut t, until_s);
        if i % 3 == 0 {
            t.stop();
            while !t.is_done() {
                t.step();
            }
        }
    }
}

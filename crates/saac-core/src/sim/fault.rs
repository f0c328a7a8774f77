//! Injected feedback faults (`[[sim.fault]]`): they change what the backend reports,
//! never the physics. Fixed-size: the profile's entries are copied in at construction
//! and nothing allocates per period.
//!
//! A fault is active in period `n` while `at <= n·T < at + duration`. Several may overlap;
//! they compose in the order a real sensor path would: delay, then stuck, then NaN or
//! spike on the force, then dropout (which hides everything).

use super::params::{SimFault, SimFaultKind, MAX_DELAY_PERIODS, MAX_SIM_FAULTS};
use crate::control::Feedback;

/// A reading the faults act on: delay and stuck take it whole, NaN and spike its force.
pub trait Reading: Copy {
    /// The reading before any came (what a delay at the start repeats until one has).
    const ZERO: Self;
    fn force_n(&self) -> f64;
    fn set_force_n(&mut self, f_n: f64);
}

impl Reading for Feedback {
    const ZERO: Feedback = Feedback { x_m: 0.0, f_n: 0.0 };
    fn force_n(&self) -> f64 {
        self.f_n
    }
    fn set_force_n(&mut self, f_n: f64) {
        self.f_n = f_n;
    }
}

/// True readings kept for the delay fault: this period's and `MAX_DELAY_PERIODS` before it.
const HISTORY: usize = MAX_DELAY_PERIODS as usize + 1;

/// A time this close to a period boundary (in periods) counts as on it, so that
/// `at = 6.0` with `T = 0.005` starts at period 1200 whatever `6.0 / 0.005` rounds to.
const EDGE_TOLERANCE_PERIODS: f64 = 1e-6;

/// The first period `n` whose control time `n·T` is at or after `t_s`.
pub fn first_period_at(t_s: f64, period_s: f64) -> u64 {
    let n = (t_s / period_s - EDGE_TOLERANCE_PERIODS).ceil();
    // `as` saturates: an enormous time is a fault that never starts (or never ends).
    if n > 0.0 {
        n as u64
    } else {
        0
    }
}

/// One fault in periods: active for `start_n <= n < end_n`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Window {
    kind: SimFaultKind,
    start_n: u64,
    end_n: u64,
    /// Spike: newtons added; delay: periods; others: 0.
    value: f64,
}

impl Window {
    const UNUSED: Window = Window {
        kind: SimFaultKind::Dropout,
        start_n: 0,
        end_n: 0,
        value: 0.0,
    };

    fn active(&self, n: u64) -> bool {
        self.start_n <= n && n < self.end_n
    }
}

/// What the active faults do in one period, together.
#[derive(Debug, Clone, Copy, Default)]
struct Effect {
    dropout: bool,
    spike_n: f64,
    nan: bool,
    stuck: bool,
    delay_periods: u64,
}

/// The profile's faults as period windows, and the little history they need.
#[derive(Debug, Clone)]
pub struct FaultInjector<R: Reading = Feedback> {
    windows: [Window; MAX_SIM_FAULTS],
    len: usize,
    /// Ring of true readings by period, `history[n % HISTORY]`.
    history: [R; HISTORY],
    /// What a stuck sensor repeats: the last reading from before it stuck.
    frozen: Option<R>,
}

impl<R: Reading> FaultInjector<R> {
    /// From a validated profile's list; entries past `MAX_SIM_FAULTS` (which validation
    /// refuses) are ignored rather than allocated for.
    pub fn new(faults: &[SimFault], period_s: f64) -> Self {
        let mut windows = [Window::UNUSED; MAX_SIM_FAULTS];
        let len = faults.len().min(MAX_SIM_FAULTS);
        for (w, f) in windows.iter_mut().zip(faults) {
            let value = f.value.unwrap_or(0.0);
            *w = Window {
                kind: f.kind,
                start_n: first_period_at(f.at, period_s),
                end_n: first_period_at(f.at + f.duration, period_s),
                value: match f.kind {
                    SimFaultKind::Spike => value,
                    SimFaultKind::Delay => value.round().clamp(0.0, f64::from(MAX_DELAY_PERIODS)),
                    _ => 0.0,
                },
            };
        }
        FaultInjector {
            windows,
            len,
            history: [R::ZERO; HISTORY],
            frozen: None,
        }
    }

    fn effect(&self, n: u64) -> Effect {
        let mut e = Effect::default();
        for w in self.windows[..self.len].iter().filter(|w| w.active(n)) {
            match w.kind {
                SimFaultKind::Dropout => e.dropout = true,
                SimFaultKind::Spike => e.spike_n += w.value,
                SimFaultKind::Nan => e.nan = true,
                SimFaultKind::Stuck => e.stuck = true,
                // Whole numbers up to MAX_DELAY_PERIODS (see `new`): the cast is exact.
                SimFaultKind::Delay => e.delay_periods = e.delay_periods.max(w.value as u64),
            }
        }
        e
    }

    /// Whether any fault acts in period `n` (its report may differ from the truth).
    pub fn active(&self, n: u64) -> bool {
        self.windows[..self.len].iter().any(|w| w.active(n))
    }

    /// What the backend reports in period `n` given the true reading; `None` is no fresh
    /// sample. Call once a period, in order: the delay line records every true reading.
    pub fn apply(&mut self, n: u64, truth: R) -> Option<R> {
        let slot = |k: u64| (k % HISTORY as u64) as usize;
        self.history[slot(n)] = truth;
        let e = self.effect(n);
        // Before period 0 there is nothing older than period 0.
        let mut fb = self.history[slot(n.saturating_sub(e.delay_periods))];
        if e.stuck {
            fb = *self.frozen.get_or_insert(fb);
        } else {
            self.frozen = Some(fb);
        }
        if e.nan {
            fb.set_force_n(f64::NAN);
        } else {
            fb.set_force_n(fb.force_n() + e.spike_n);
        }
        (!e.dropout).then_some(fb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.005;

    /// A reading that names its period: x = n mm, f = n N.
    fn truth(n: u64) -> Feedback {
        Feedback {
            x_m: n as f64 * 1e-3,
            f_n: n as f64,
        }
    }

    /// At 0.02 s for 0.015 s: periods 4, 5 and 6 (0.020, 0.025, 0.030 s); 7 is at 0.035 s.
    fn injector(kind: SimFaultKind, value: Option<f64>) -> FaultInjector {
        let f = SimFault {
            kind,
            at: 0.02,
            duration: 0.015,
            value,
        };
        FaultInjector::new(&[f], T)
    }

    /// Reports of periods 0..10.
    fn reports(mut inj: FaultInjector) -> Vec<Option<Feedback>> {
        (0..10).map(|n| inj.apply(n, truth(n))).collect()
    }

    fn untouched_outside_4_to_6(r: &[Option<Feedback>]) {
        for n in (0..4).chain(7..10) {
            assert_eq!(r[n as usize], Some(truth(n)), "period {n}");
        }
    }

    #[test]
    fn edges_in_periods() {
        assert_eq!(first_period_at(0.0, T), 0);
        assert_eq!(first_period_at(-1.0, T), 0);
        assert_eq!(first_period_at(6.0, T), 1200);
        // 0.015 / 0.005 is 2.9999999999999996 in binary: still period 3.
        assert_eq!(first_period_at(0.015, T), 3);
        assert_eq!(first_period_at(0.035, T), 7);
        // Between boundaries: the next period.
        assert_eq!(first_period_at(0.0121, T), 3);
        assert_eq!(first_period_at(f64::INFINITY, T), u64::MAX);
    }

    #[test]
    fn dropout_hides_periods_4_to_6() {
        let r = reports(injector(SimFaultKind::Dropout, None));
        untouched_outside_4_to_6(&r);
        assert_eq!(&r[4..7], &[None, None, None]);
    }

    #[test]
    fn spike_adds_to_the_force_only() {
        let r = reports(injector(SimFaultKind::Spike, Some(50.0)));
        untouched_outside_4_to_6(&r);
        for n in 4..7u64 {
            let want = Feedback {
                x_m: truth(n).x_m,
                f_n: n as f64 + 50.0,
            };
            assert_eq!(r[n as usize], Some(want), "period {n}");
        }
    }

    #[test]
    fn nan_replaces_the_force_only() {
        let r = reports(injector(SimFaultKind::Nan, None));
        untouched_outside_4_to_6(&r);
        for n in 4..7u64 {
            let fb = r[n as usize].expect("fresh");
            assert!(fb.f_n.is_nan(), "period {n}");
            assert_eq!(fb.x_m, truth(n).x_m);
        }
    }

    #[test]
    fn stuck_repeats_period_3_and_stays_fresh() {
        let r = reports(injector(SimFaultKind::Stuck, None));
        untouched_outside_4_to_6(&r);
        assert_eq!(&r[4..7], &[Some(truth(3)); 3]);
    }

    #[test]
    fn stuck_from_the_first_period_repeats_it() {
        let f = SimFault {
            kind: SimFaultKind::Stuck,
            at: 0.0,
            duration: 0.01,
            value: None,
        };
        let mut inj = FaultInjector::new(&[f], T);
        let r: Vec<_> = (0..3).map(|n| inj.apply(n, truth(n))).collect();
        assert_eq!(r, vec![Some(truth(0)), Some(truth(0)), Some(truth(2))]);
    }

    #[test]
    fn delay_of_2_reports_two_periods_back() {
        let r = reports(injector(SimFaultKind::Delay, Some(2.0)));
        untouched_outside_4_to_6(&r);
        assert_eq!(&r[4..7], &[Some(truth(2)), Some(truth(3)), Some(truth(4))]);
    }

    #[test]
    fn delay_at_the_start_reports_period_0() {
        let f = SimFault {
            kind: SimFaultKind::Delay,
            at: 0.0,
            duration: 1.0,
            value: Some(3.0),
        };
        let mut inj = FaultInjector::new(&[f], T);
        let r: Vec<_> = (0..5).map(|n| inj.apply(n, truth(n))).collect();
        let want: Vec<_> = [0, 0, 0, 0, 1].into_iter().map(|n| Some(truth(n))).collect();
        assert_eq!(r, want);
    }

    #[test]
    fn the_longest_delay_wraps_the_ring() {
        let d = u64::from(MAX_DELAY_PERIODS);
        let f = SimFault {
            kind: SimFaultKind::Delay,
            at: 0.0,
            duration: 10.0,
            value: Some(d as f64),
        };
        let mut inj = FaultInjector::new(&[f], T);
        for n in 0..1000 {
            let got = inj.apply(n, truth(n));
            assert_eq!(got, Some(truth(n.saturating_sub(d))), "period {n}");
        }
    }

    #[test]
    fn overlapping_faults_compose() {
        // Delay 1 over periods 4-6 and a 5 N spike over periods 5-7.
        let faults = [
            SimFault {
                kind: SimFaultKind::Delay,
                at: 0.02,
                duration: 0.015,
                value: Some(1.0),
            },
            SimFault {
                kind: SimFaultKind::Spike,
                at: 0.025,
                duration: 0.015,
                value: Some(5.0),
            },
        ];
        let mut inj = FaultInjector::new(&faults, T);
        let r: Vec<_> = (0..9).map(|n| inj.apply(n, truth(n))).collect();
        let spiked = |n: u64| {
            Some(Feedback {
                f_n: n as f64 + 5.0,
                ..truth(n)
            })
        };
        assert_eq!(r[4], Some(truth(3)));
        assert_eq!(r[5], spiked(4));
        assert_eq!(r[6], spiked(5));
        assert_eq!(r[7], spiked(7));
        assert_eq!(r[8], Some(truth(8)));
    }

    #[test]
    fn no_faults_is_the_identity() {
        let mut inj = FaultInjector::new(&[], T);
        for n in 0..200 {
            assert_eq!(inj.apply(n, truth(n)), Some(truth(n)));
        }
    }

    #[test]
    fn a_fault_is_active_in_its_window_only() {
        let inj = injector(SimFaultKind::Stuck, None);
        let active: Vec<u64> = (0..10).filter(|&n| inj.active(n)).collect();
        assert_eq!(active, [4, 5, 6]);
        assert!(!FaultInjector::<Feedback>::new(&[], T).active(0));
    }
}

//! Gain scheduling by phase: the tracking gains take over once TRACKING has held for a
//! dwell, ramped in linearly so that the admittance input `u` changes by a bounded amount
//! each period (the model integrates `u` twice, so `x_c` is continuous either way; the
//! ramp keeps `ẍ_c` from stepping too). They are dropped at once when contact is lost, so
//! that the next approach starts with the base gains. While a polishing task runs they
//! are suspended (ramped back out at the same rate): they are for holding a spot quietly,
//! and a path needs the base gains' bandwidth for the surface's changes (docs/tasks.md).
//! Pure and allocation-free.

use super::params::{Gains, TrackingGains};
use crate::cycle::Phase;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSchedule {
    tracking: Option<TrackingGains>,
    /// 0: the base gains; 1: the tracking gains; between: on the ramp.
    blend: f64,
    /// A task runs: the blend ramps back to the base gains and stays there.
    suspended: bool,
}

impl GainSchedule {
    pub fn new(tracking: Option<TrackingGains>) -> Self {
        GainSchedule {
            tracking,
            blend: 0.0,
            suspended: false,
        }
    }

    /// How far the tracking gains are in (0 to 1).
    pub fn blend(&self) -> f64 {
        self.blend
    }

    /// Whether there is a schedule at all.
    pub fn is_on(&self) -> bool {
        self.tracking.is_some()
    }

    /// No more tracking gains this run (the operator set gains of their own).
    pub fn cancel(&mut self) {
        self.tracking = None;
        self.blend = 0.0;
    }

    /// Suspend the tracking gains (a task runs), or let them back.
    pub fn suspend(&mut self, on: bool) {
        self.suspended = on;
    }

    /// Advance by one period, given the phase and the time spent in it so far (both from
    /// before this period's feedback: the gains of a period are settled before it runs).
    /// Outside TRACKING the blend stays where it is, except in FREE, which drops it.
    pub fn step(&mut self, phase: Phase, in_phase_s: f64, period_s: f64) {
        let Some(t) = &self.tracking else {
            return;
        };
        let step = if t.ramp_s > 0.0 { period_s / t.ramp_s } else { 1.0 };
        if self.suspended {
            self.blend = (self.blend - step).max(0.0);
            return;
        }
        match phase {
            Phase::Free => self.blend = 0.0,
            // Small tolerance so that a dwell of k periods takes exactly k periods.
            Phase::Tracking if in_phase_s + 1e-9 * period_s >= t.dwell_s => {
                self.blend = (self.blend + step).min(1.0);
            }
            Phase::Tracking | Phase::Contact => {}
        }
    }

    /// The gains in force: `base` blended toward the tracking gains.
    pub fn gains(&self, base: &Gains) -> Gains {
        let Some(t) = &self.tracking else {
            return *base;
        };
        if self.blend <= 0.0 {
            return *base;
        }
        let to = t.over(base);
        let w = self.blend;
        let mix = |a: f64, b: f64| a + w * (b - a);
        Gains {
            k_p: mix(base.k_p, to.k_p),
            k_d_s: mix(base.k_d_s, to.k_d_s),
            b_n_s_per_m: mix(base.b_n_s_per_m, to.b_n_s_per_m),
            ..*base
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.005;

    fn base() -> Gains {
        Gains {
            m_kg: 5.0,
            b_n_s_per_m: 600.0,
            k_n_per_m: 1500.0,
            k_p: 5.0,
            k_d_s: 0.2,
            alpha: 1.0,
            beta: 1.0,
        }
    }

    fn sched() -> GainSchedule {
        GainSchedule::new(Some(TrackingGains {
            k_p: Some(2.0),
            k_d_s: Some(0.1),
            b_n_s_per_m: None,
            dwell_s: 0.01,
            ramp_s: 0.02,
        }))
    }

    #[test]
    fn ramps_in_after_the_dwell_and_drops_on_loss_of_contact() {
        let mut s = sched();
        s.step(Phase::Contact, 1.0, T);
        assert_eq!(s.gains(&base()), base());
        // Tracking for 0 and 5 ms: still inside the 10 ms dwell.
        s.step(Phase::Tracking, 0.0, T);
        s.step(Phase::Tracking, 0.005, T);
        assert_eq!(s.blend(), 0.0);
        // 10 ms: the ramp starts, a quarter of the way a period (5 ms of 20 ms).
        s.step(Phase::Tracking, 0.010, T);
        let g = s.gains(&base());
        assert!((g.k_p - 4.25).abs() < 1e-12, "{}", g.k_p); // 5 + 0.25 (2 − 5)
        assert!((g.k_d_s - 0.175).abs() < 1e-12, "{}", g.k_d_s); // 0.2 + 0.25 (0.1 − 0.2)
        assert_eq!(g.b_n_s_per_m, 600.0);
        // Back to CONTACT: the blend holds.
        s.step(Phase::Contact, 0.0, T);
        assert_eq!(s.blend(), 0.25);
        for k in 0..5 {
            s.step(Phase::Tracking, 0.010 + k as f64 * T, T);
        }
        assert_eq!(s.blend(), 1.0);
        let g = s.gains(&base());
        assert_eq!((g.k_p, g.k_d_s), (2.0, 0.1));
        // Contact lost: the base gains at once.
        s.step(Phase::Free, 0.0, T);
        assert_eq!(s.gains(&base()), base());
    }

    #[test]
    fn a_task_ramps_the_tracking_gains_back_out_and_keeps_them_out() {
        let mut s = sched();
        for k in 0..10 {
            s.step(Phase::Tracking, 0.010 + k as f64 * T, T);
        }
        assert_eq!(s.blend(), 1.0);
        // Suspended: back out a quarter a period (the same 20 ms ramp), then the base gains.
        s.suspend(true);
        s.step(Phase::Tracking, 1.0, T);
        assert_eq!(s.blend(), 0.75);
        for _ in 0..3 {
            s.step(Phase::Tracking, 1.0, T);
        }
        assert_eq!(s.gains(&base()), base());
        s.step(Phase::Tracking, 2.0, T);
        assert_eq!(s.blend(), 0.0);
        // Let back: they ramp in again while TRACKING holds.
        s.suspend(false);
        s.step(Phase::Tracking, 2.0, T);
        assert_eq!(s.blend(), 0.25);
    }

    #[test]
    fn no_schedule_and_a_cancelled_one_keep_the_base_gains() {
        let mut none = GainSchedule::new(None);
        none.step(Phase::Tracking, 10.0, T);
        assert_eq!(none.gains(&base()), base());
        let mut s = sched();
        for _ in 0..10 {
            s.step(Phase::Tracking, 1.0, T);
        }
        assert_eq!(s.blend(), 1.0);
        s.cancel();
        assert_eq!(s.gains(&base()), base());
        s.step(Phase::Tracking, 1.0, T);
        assert_eq!(s.blend(), 0.0);
    }
}

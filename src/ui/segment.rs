//! Live metrics of the current segment. A segment starts when the loop starts (or
//! resumes) and at each controller switch or f_d change, so that the figures answer
//! "how did this law, at this force, do" rather than "how did the whole run do".
//! The figures come from the same accumulator as the run report.

use crate::cycle::{ControllerKind, Cycle, Phase};
use crate::metrics::MetricsAccumulator;

/// What started a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    /// The first period of the console.
    Open,
    /// Start or resume of the force loop.
    Start,
    Switch(ControllerKind),
    /// A new force target, N.
    Force(f64),
}

#[derive(Debug, Clone)]
pub struct Segment {
    pub start_t_s: f64,
    pub cause: Cause,
    acc: MetricsAccumulator,
}

/// What the metrics panel shows. Times are from the segment's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// From the segment's start to contact (0 if it started in contact).
    pub t_contact_s: Option<f64>,
    /// From contact to the start of the current stay inside the band; `None` while outside.
    pub t_settle_s: Option<f64>,
    /// Largest `f_e − f_d` after contact.
    pub overshoot_n: f64,
    /// RMS of `e_f` over the periods in contact among the last `rms_window_s` of the
    /// segment (in free space the error is just f_d, which says nothing of tracking).
    pub rms_n: Option<f64>,
    pub rms_window_s: f64,
}

impl Segment {
    pub fn new(start_t_s: f64, cause: Cause, band_frac: f64, period_s: f64) -> Self {
        Segment {
            start_t_s,
            cause,
            // The MSE window is not used here: the RMS is over the recent periods.
            acc: MetricsAccumulator::new([0.0, 0.0], band_frac, period_s),
        }
    }

    pub fn push(&mut self, c: &Cycle) {
        self.acc.push(c);
    }

    /// `recent` is the console's history (the newest cycles, oldest first).
    pub fn figures(&self, recent: &[Cycle], rms_window_s: f64) -> Figures {
        let m = self.acc.finish();
        Figures {
            t_contact_s: m.t_contact_s.map(|t| (t - self.start_t_s).max(0.0)),
            t_settle_s: m.t_settle_s,
            overshoot_n: m.overshoot_n,
            rms_n: self.rms(recent, rms_window_s),
            rms_window_s,
        }
    }

    fn rms(&self, recent: &[Cycle], window_s: f64) -> Option<f64> {
        let last = recent.last()?;
        let from = self.start_t_s.max(last.t_s - window_s);
        let (mut n, mut sum) = (0u64, 0.0);
        for c in recent.iter().rev().take_while(|c| c.t_s >= from) {
            // The measured error, as the report has it; bad samples are faults of their own.
            let e = c.f_d_n - c.f_e_n;
            if e.is_finite() && c.phase != Phase::Free {
                n += 1;
                sum += e * e;
            }
        }
        (n > 0).then(|| (sum / n as f64).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyc(n: u64, f_e: f64, phase: Phase) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.5,
            f_d_n: 10.0,
            f_e_n: f_e,
            phase,
            ..Cycle::default()
        }
    }

    #[test]
    fn figures_by_hand() {
        // Segment from t = 1.0 s. t: 1.0 free, 1.5 contact 4, 2.0: 11 (overshoot 1),
        // 2.5: 9.4 (out of ±0.5), 3.0: 10.2, 3.5: 9.8, 4.0: 10.1 (in band from 3.0).
        let seq = [
            (0.0, Phase::Free),
            (4.0, Phase::Contact),
            (11.0, Phase::Contact),
            (9.4, Phase::Contact),
            (10.2, Phase::Contact),
            (9.8, Phase::Tracking),
            (10.1, Phase::Tracking),
        ];
        let cycles: Vec<Cycle> = seq
            .iter()
            .enumerate()
            .map(|(i, (f, p))| cyc(i as u64 + 2, *f, *p))
            .collect();
        let mut s = Segment::new(1.0, Cause::Open, 0.05, 0.5);
        for c in &cycles {
            s.push(c);
        }
        let f = s.figures(&cycles, 1.0);
        assert_eq!(f.t_contact_s, Some(0.5));
        assert_eq!(f.t_settle_s, Some(1.5));
        assert!((f.overshoot_n - 1.0).abs() < 1e-12);
        // Last 1 s: t = 3.0, 3.5, 4.0 → errors −0.2, 0.2, −0.1.
        let want = ((0.04 + 0.04 + 0.01) / 3.0f64).sqrt();
        assert!((f.rms_n.unwrap() - want).abs() < 1e-12, "{:?}", f.rms_n);
    }

    #[test]
    fn a_segment_that_starts_in_contact_has_contact_at_zero() {
        let mut s = Segment::new(5.0, Cause::Force(12.0), 0.05, 0.5);
        let c = cyc(10, 10.0, Phase::Tracking);
        s.push(&c);
        let f = s.figures(&[c], 2.0);
        assert_eq!(f.t_contact_s, Some(0.0));
        assert_eq!(f.t_settle_s, Some(0.0));
        assert_eq!(f.rms_n, Some(0.0));
    }

    #[test]
    fn no_data_no_figures() {
        let s = Segment::new(0.0, Cause::Open, 0.05, 0.005);
        let f = s.figures(&[], 2.0);
        assert_eq!(f.t_contact_s, None);
        assert_eq!(f.t_settle_s, None);
        assert_eq!(f.rms_n, None);
        // A NaN force is no sample, and neither is a period in free space.
        let c = cyc(0, f64::NAN, Phase::Contact);
        assert_eq!(s.figures(&[c], 2.0).rms_n, None);
        let c = cyc(0, 0.0, Phase::Free);
        assert_eq!(s.figures(&[c], 2.0).rms_n, None);
    }
}

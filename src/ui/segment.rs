//! Live metrics of the segment under way: the same segments as the report at quit and
//! the review (`metrics::segments`), so that the figures answer "how did this law, at
//! this force, do" rather than "how did the whole run do". Outside the loop (a hold, a
//! retract) the panel keeps the last segment's figures.

use crate::cycle::{Cycle, Phase};
use crate::metrics::segments::{Cause, Segmenter};

#[derive(Debug, Clone)]
pub struct LiveSegments {
    seg: Segmenter,
}

/// What the metrics panel shows. Times are from the segment's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    pub cause: Cause,
    pub start_t_s: f64,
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

impl LiveSegments {
    pub fn new(band_frac: f64, period_s: f64, f_d_n: f64) -> Self {
        LiveSegments {
            seg: Segmenter::new(band_frac, period_s, f_d_n),
        }
    }

    /// The loop applied an `fd` command.
    pub fn set_point(&mut self, f_d_n: f64) {
        self.seg.set_point(f_d_n);
    }

    pub fn push(&mut self, c: &Cycle) {
        self.seg.push(c);
    }

    /// The segment shown (under way, else the last one) and what started it.
    pub fn shown_cause(&self) -> Option<(Cause, f64)> {
        match self.seg.open_settling() {
            Some((cause, t0, _)) => Some((cause, t0)),
            None => self.seg.closed().last().map(|g| (g.cause, g.t0_s)),
        }
    }

    /// `recent` is the console's history (the newest cycles, oldest first); `None`
    /// before the loop has first run.
    pub fn figures(&self, recent: &[Cycle], rms_window_s: f64) -> Option<Figures> {
        // The open segment's figures without a pass over its steady window: 30 times a second.
        let (cause, t0, t_contact_s, t_settle_s, overshoot_n, t1) = match self.seg.open_settling() {
            Some((cause, t0, st)) => (
                cause,
                t0,
                st.t_contact_s.map(|t| t - t0),
                st.t_settle_s(),
                st.overshoot_n,
                recent.last().map_or(t0, |c| c.t_s),
            ),
            None => {
                let g = self.seg.closed().last()?;
                (
                    g.cause,
                    g.t0_s,
                    g.t_contact_s,
                    g.t_settle_s,
                    g.overshoot_n,
                    g.t1_s,
                )
            }
        };
        Some(Figures {
            cause,
            start_t_s: t0,
            t_contact_s,
            t_settle_s,
            overshoot_n,
            rms_n: rms(recent, t0.max(t1 - rms_window_s), t1),
            rms_window_s,
        })
    }
}

/// RMS of the measured error over the periods in contact in `[from_s, to_s]`.
fn rms(recent: &[Cycle], from_s: f64, to_s: f64) -> Option<f64> {
    let (mut n, mut sum) = (0u64, 0.0);
    for c in recent
        .iter()
        .rev()
        .skip_while(|c| c.t_s > to_s)
        .take_while(|c| c.t_s >= from_s)
    {
        // The measured error, as the report has it; bad samples are faults of their own.
        let e = c.f_d_n - c.f_e_n;
        if e.is_finite() && c.phase != Phase::Free {
            n += 1;
            sum += e * e;
        }
    }
    (n > 0).then(|| (sum / n as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Mode;

    fn cyc(n: u64, f_e: f64, phase: Phase, mode: Mode) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.5,
            f_d_n: 10.0,
            f_e_n: f_e,
            phase,
            mode,
            ..Cycle::default()
        }
    }

    #[test]
    fn figures_by_hand() {
        // Idle at t = 0.5; the loop runs from t = 1.0: 1.0 free, 1.5 contact 4, 2.0: 11
        // (overshoot 1), 2.5: 9.4 (out of ±0.5), 3.0: 10.2, 3.5: 9.8, 4.0: 10.1 (in band
        // from 3.0).
        let seq = [
            (0.0, Phase::Free, Mode::Idle),
            (0.0, Phase::Free, Mode::Run),
            (4.0, Phase::Contact, Mode::Run),
            (11.0, Phase::Contact, Mode::Run),
            (9.4, Phase::Contact, Mode::Run),
            (10.2, Phase::Contact, Mode::Run),
            (9.8, Phase::Tracking, Mode::Run),
            (10.1, Phase::Tracking, Mode::Run),
        ];
        let cycles: Vec<Cycle> = seq
            .iter()
            .enumerate()
            .map(|(i, (f, p, m))| cyc(i as u64 + 1, *f, *p, *m))
            .collect();
        let mut s = LiveSegments::new(0.05, 0.5, 10.0);
        s.push(&cycles[0]);
        assert_eq!(s.figures(&cycles[..1], 1.0), None);
        for c in &cycles[1..] {
            s.push(c);
        }
        let f = s.figures(&cycles, 1.0).unwrap();
        assert_eq!((f.cause, f.start_t_s), (Cause::Start, 1.0));
        assert_eq!(f.t_contact_s, Some(0.5));
        assert_eq!(f.t_settle_s, Some(1.5));
        assert!((f.overshoot_n - 1.0).abs() < 1e-12);
        // Last 1 s: t = 3.0, 3.5, 4.0 → errors −0.2, 0.2, −0.1.
        let want = ((0.04 + 0.04 + 0.01) / 3.0f64).sqrt();
        assert!((f.rms_n.unwrap() - want).abs() < 1e-12, "{:?}", f.rms_n);
        // A hold ends the segment; the panel keeps its figures, the RMS up to its end.
        let hold = cyc(9, 10.0, Phase::Tracking, Mode::Hold);
        s.push(&hold);
        let mut with_hold = cycles.clone();
        with_hold.push(hold);
        let g = s.figures(&with_hold, 1.0).unwrap();
        assert_eq!((g.t_contact_s, g.t_settle_s), (f.t_contact_s, f.t_settle_s));
        assert!((g.rms_n.unwrap() - want).abs() < 1e-12, "{:?}", g.rms_n);
    }

    #[test]
    fn a_new_target_starts_a_segment_in_contact_at_zero() {
        let mut s = LiveSegments::new(0.05, 0.5, 10.0);
        let a = cyc(9, 10.0, Phase::Tracking, Mode::Run);
        s.push(&a);
        s.set_point(12.0);
        let mut b = cyc(10, 12.0, Phase::Tracking, Mode::Run);
        b.f_d_n = 12.0;
        s.push(&b);
        let f = s.figures(&[a, b], 2.0).unwrap();
        assert_eq!((f.cause, f.start_t_s), (Cause::SetPoint(12.0), 5.0));
        assert_eq!(f.t_contact_s, Some(0.0));
        assert_eq!(f.t_settle_s, Some(0.0));
        assert_eq!(f.rms_n, Some(0.0));
    }

    #[test]
    fn no_sample_no_rms() {
        // A NaN force is no sample, and neither is a period in free space.
        let c = cyc(0, f64::NAN, Phase::Contact, Mode::Run);
        assert_eq!(rms(&[c], 0.0, 1.0), None);
        let c = cyc(0, 0.0, Phase::Free, Mode::Run);
        assert_eq!(rms(&[c], 0.0, 1.0), None);
        assert_eq!(rms(&[], 0.0, 1.0), None);
    }
}

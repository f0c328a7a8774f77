//! A run cut at its controller switches, each piece with its own figures: contact,
//! settling, overshoot, and the error over its steady part: the second half of the time
//! it spent settled, as the paper's 10–20 s is the second half of its runs. (From the
//! settling instant itself the window would still hold the end of the transient.)

use serde::Serialize;

use crate::cycle::{ControllerKind, Cycle};
use crate::metrics::{Metrics, MetricsAccumulator};

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    pub controller: ControllerKind,
    /// Index range into the run's cycles, `[start, end)`.
    pub start: usize,
    pub end: usize,
    pub t0_s: f64,
    pub t1_s: f64,
    /// Contact time from the segment's start (0 if it began in contact).
    pub t_contact_s: Option<f64>,
    /// Settling time from the segment's first contact.
    pub t_settle_s: Option<f64>,
    pub overshoot_n: f64,
    /// Steady window: the second half of `[settled, end]`; absent if it never settled.
    pub steady_s: Option<[f64; 2]>,
    /// A polishing task's segment: its figures are over the periods on the path instead.
    pub on_path: bool,
    pub mse_n2: Option<f64>,
    pub max_abs_error_n: Option<f64>,
}

fn metrics(cycles: &[Cycle], window: [f64; 2], band_frac: f64, period_s: f64) -> Metrics {
    let mut acc = MetricsAccumulator::new(window, band_frac, period_s);
    for c in cycles {
        acc.push(c);
    }
    acc.finish()
}

/// Split at every change of controller.
pub fn segments(cycles: &[Cycle], band_frac: f64, period_s: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=cycles.len() {
        if i < cycles.len() && cycles[i].controller == cycles[start].controller {
            continue;
        }
        let part = &cycles[start..i];
        let (t0, t1) = (part[0].t_s, part[part.len() - 1].t_s);
        // First pass: where it settles; second: the error from there to the end.
        let first = metrics(part, [t0, t1], band_frac, period_s);
        // A task's segment takes its error on the path, whatever the window.
        let on_path = first.window_on_path;
        let steady = first
            .t_settle_from_start_s
            .filter(|_| !on_path)
            .map(|s| [0.5 * (s + t1), t1]);
        let second = if on_path {
            Some(first.clone())
        } else {
            steady.map(|w| metrics(part, w, band_frac, period_s))
        };
        out.push(Segment {
            controller: part[0].controller,
            start,
            end: i,
            t0_s: t0,
            t1_s: t1,
            t_contact_s: first.t_contact_s.map(|t| t - t0),
            t_settle_s: first.t_settle_s,
            overshoot_n: first.overshoot_n,
            steady_s: steady,
            on_path,
            mse_n2: second.as_ref().and_then(|m| m.mse_n2),
            max_abs_error_n: second.as_ref().and_then(|m| m.max_abs_error_n),
        });
        start = i;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Phase;

    fn cyc(n: u64, f_e: f64, c: ControllerKind) -> Cycle {
        let phase = if f_e > 0.5 { Phase::Contact } else { Phase::Free };
        Cycle {
            n,
            t_s: n as f64,
            f_d_n: 10.0,
            f_e_n: f_e,
            controller: c,
            phase,
            ..Cycle::default()
        }
    }

    fn run(seq: &[(f64, ControllerKind)]) -> Vec<Cycle> {
        seq.iter()
            .enumerate()
            .map(|(i, (f, c))| cyc(i as u64, *f, *c))
            .collect()
    }

    #[test]
    fn splits_at_switches_with_figures_by_hand() {
        use ControllerKind::*;
        // t: 0   1   2     3    4     5    | 6    7     8    9    10  (switch to AAC at t = 6)
        // f: 0   5   10.2  9.9  10.3  9.8  | 11   10.1  10   9.6  10.2
        let cycles = run(&[
            (0.0, Saac),
            (5.0, Saac),
            (10.2, Saac),
            (9.9, Saac),
            (10.3, Saac),
            (9.8, Saac),
            (11.0, Aac),
            (10.1, Aac),
            (10.0, Aac),
            (9.6, Aac),
            (10.2, Aac),
        ]);
        let s = segments(&cycles, 0.05, 1e-3); // a short period: no slack at the window ends
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].start, s[0].end, s[1].start, s[1].end), (0, 6, 6, 11));
        // SAAC: contact at 1 s; last out-of-band sample at 1 s, settled from 2 s: 1 s after contact.
        assert_eq!(s[0].t_contact_s, Some(1.0));
        assert_eq!(s[0].t_settle_s, Some(1.0));
        // Settled over [2, 5]: the steady window is its second half, [3.5, 5]: t = 4 and 5.
        assert_eq!(s[0].steady_s, Some([3.5, 5.0]));
        // Errors −0.3, 0.2: MSE (0.09 + 0.04)/2 = 0.065, max 0.3.
        assert!((s[0].mse_n2.unwrap() - 0.065).abs() < 1e-12);
        assert!((s[0].max_abs_error_n.unwrap() - 0.3).abs() < 1e-12);
        assert!((s[0].overshoot_n - 0.3).abs() < 1e-12);
        // AAC began in contact (0 s from its start); out of band at 6 s, settled from 7 s;
        // steady window [8.5, 10]: t = 9 and 10, errors 0.4, −0.2 → MSE 0.1, max 0.4.
        assert_eq!(s[1].t_contact_s, Some(0.0));
        assert_eq!(s[1].t_settle_s, Some(1.0));
        assert!((s[1].overshoot_n - 1.0).abs() < 1e-12);
        assert_eq!(s[1].steady_s, Some([8.5, 10.0]));
        assert!((s[1].mse_n2.unwrap() - 0.1).abs() < 1e-12);
        assert!((s[1].max_abs_error_n.unwrap() - 0.4).abs() < 1e-12);
    }

    #[test]
    fn an_unsettled_segment_has_no_steady_figures() {
        let cycles: Vec<_> = (0..5).map(|i| cyc(i, 20.0, ControllerKind::Ac)).collect();
        let s = segments(&cycles, 0.05, 1e-3); // a short period: no slack at the window ends
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].steady_s, None);
        assert_eq!(s[0].mse_n2, None);
        assert!(segments(&[], 0.05, 1.0).is_empty());
    }
}

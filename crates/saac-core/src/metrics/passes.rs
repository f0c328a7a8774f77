//! Figures for each pass of a polishing task, from the cycles: how long it took, the
//! mean and largest force error, and how often contact was lost.

use serde::{Deserialize, Serialize};

use crate::cycle::{Cycle, Phase};
use crate::task::error_map::on_path;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PassMetrics {
    pub pass: u32,
    pub t_start_s: f64,
    pub duration_s: f64,
    pub mean_abs_error_n: f64,
    pub max_abs_error_n: f64,
    /// Times the phase fell to FREE during the pass.
    pub contact_losses: u32,
}

#[derive(Debug, Clone, Default)]
pub struct PassAccumulator {
    done: Vec<PassMetrics>,
    open: Option<(PassMetrics, u64, f64)>,
    prev_phase: Option<Phase>,
}

impl PassAccumulator {
    pub fn push(&mut self, c: &Cycle, period_s: f64) {
        let lost = c.phase == Phase::Free && self.prev_phase.is_some_and(|p| p != Phase::Free);
        self.prev_phase = Some(c.phase);
        if self.open.as_ref().is_some_and(|(m, _, _)| m.pass != c.pass) {
            self.close();
        }
        if c.pass == 0 {
            return;
        }
        let (m, n, sum) = self.open.get_or_insert((
            PassMetrics {
                pass: c.pass,
                t_start_s: c.t_s,
                duration_s: 0.0,
                mean_abs_error_n: 0.0,
                max_abs_error_n: 0.0,
                contact_losses: 0,
            },
            0,
            0.0,
        ));
        let err = (c.f_d_n - c.f_e_n).abs();
        // The error counts while the tool presses on the path, not while it is off the
        // part (contact lost, an abort's retract): that is a contact loss, counted apart.
        if err.is_finite() && on_path(c) {
            *n += 1;
            *sum += err;
            m.max_abs_error_n = m.max_abs_error_n.max(err);
        }
        m.duration_s += period_s;
        m.contact_losses += u32::from(lost);
    }

    fn close(&mut self) {
        if let Some((mut m, n, sum)) = self.open.take() {
            m.mean_abs_error_n = if n > 0 { sum / n as f64 } else { 0.0 };
            self.done.push(m);
        }
    }

    /// The open pass so far, else the last closed one.
    pub fn last(&self) -> Option<PassMetrics> {
        match &self.open {
            Some((m, n, sum)) => Some(PassMetrics {
                mean_abs_error_n: if *n > 0 { sum / *n as f64 } else { 0.0 },
                ..m.clone()
            }),
            None => self.done.last().cloned(),
        }
    }

    pub fn finish(&self) -> Vec<PassMetrics> {
        let mut copy = self.clone();
        copy.close();
        copy.done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_pass_figures_by_hand() {
        // pass: 0 1 1 1 0 2 2    f_e: 10 9 11 10 10 8 10 (f_d 10); phase free at the 2nd
        // period of pass 1, so its error is left out: pass 1 has |e_f| 1 and 0.
        let seq = [
            (0, 10.0, Phase::Tracking),
            (1, 9.0, Phase::Tracking),
            (1, 11.0, Phase::Free),
            (1, 10.0, Phase::Contact),
            (0, 10.0, Phase::Tracking),
            (2, 8.0, Phase::Tracking),
            (2, 10.0, Phase::Tracking),
        ];
        let mut acc = PassAccumulator::default();
        for (i, (pass, f, ph)) in seq.iter().enumerate() {
            let c = Cycle {
                n: i as u64,
                t_s: i as f64 * 0.5,
                pass: *pass,
                f_d_n: 10.0,
                f_e_n: *f,
                phase: *ph,
                task: crate::cycle::TaskState::Running,
                mode: crate::cycle::Mode::Run,
                ..Cycle::default()
            };
            acc.push(&c, 0.5);
        }
        let p = acc.finish();
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].pass, p[0].t_start_s, p[0].duration_s), (1, 0.5, 1.5));
        assert!((p[0].mean_abs_error_n - 0.5).abs() < 1e-12);
        assert_eq!((p[0].max_abs_error_n, p[0].contact_losses), (1.0, 1));
        assert_eq!(
            (
                p[1].pass,
                p[1].duration_s,
                p[1].max_abs_error_n,
                p[1].contact_losses
            ),
            (2, 1.0, 2.0, 0)
        );
        assert!((p[1].mean_abs_error_n - 1.0).abs() < 1e-12);
    }
}

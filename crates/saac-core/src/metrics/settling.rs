//! Contact, settling and overshoot, fed period by period: one definition for the run's
//! report and for each segment, so that the two cannot read a transient differently.

use crate::cycle::{Cycle, Phase, TaskState};

#[derive(Debug, Clone, Copy)]
pub struct Settling {
    band_frac: f64,
    /// Time of the first period out of free space.
    pub t_contact_s: Option<f64>,
    /// Time of the first sample after the last out-of-band sample since contact.
    pub settled_since_s: Option<f64>,
    /// Largest `f_e − f_d` after contact (0 if the force never exceeded the set-point).
    pub overshoot_n: f64,
}

impl Settling {
    pub fn new(band_frac: f64) -> Self {
        Settling {
            band_frac,
            t_contact_s: None,
            settled_since_s: None,
            overshoot_n: 0.0,
        }
    }

    pub fn push(&mut self, c: &Cycle) {
        // e_f as measured (the raw force, not the last good one the law used).
        let err_n = c.f_d_n - c.f_e_n;
        if self.t_contact_s.is_none() && c.phase != Phase::Free {
            self.t_contact_s = Some(c.t_s);
        }
        // A task's lift-off leaves the set-point on purpose: it is not a loss of settling.
        let lifting = matches!(c.task, TaskState::Lift | TaskState::Done | TaskState::Aborted);
        if self.t_contact_s.is_none() || lifting {
            return;
        }
        // NaN is out of band: a bad sample does not count as settled.
        let in_band = err_n.abs() <= self.band_frac * c.f_d_n.abs();
        if !in_band {
            self.settled_since_s = None;
        } else if self.settled_since_s.is_none() {
            self.settled_since_s = Some(c.t_s);
        }
        if -err_n > self.overshoot_n {
            self.overshoot_n = -err_n;
        }
    }

    /// Settling time measured from contact.
    pub fn t_settle_s(&self) -> Option<f64> {
        Some(self.settled_since_s? - self.t_contact_s?)
    }
}

//! Phase detector: FREE → CONTACT when the force passes `contact_n`; CONTACT → TRACKING
//! when `|e_f|` has stayed within `band_frac · f_d` for `dwell_s`; back to CONTACT when it
//! leaves the band; back to FREE when the force stays below `release_n` for `release_dwell_s`.

use super::params::PhaseParams;
use crate::cycle::Phase;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseDetector {
    params: PhaseParams,
    phase: Phase,
    in_band_s: f64,
    below_release_s: f64,
    /// Time spent in the current phase.
    pub in_phase_s: f64,
}

impl PhaseDetector {
    pub fn new(params: PhaseParams) -> Self {
        PhaseDetector {
            params,
            phase: Phase::Free,
            in_band_s: 0.0,
            below_release_s: 0.0,
            in_phase_s: 0.0,
        }
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Feed one period of good feedback; returns the phase after it.
    pub fn step(&mut self, f_e_n: f64, f_d_n: f64, period_s: f64) -> Phase {
        let p = &self.params;
        let before = self.phase;
        let in_band = (f_d_n - f_e_n).abs() <= p.band_frac * f_d_n.abs();
        self.below_release_s = if f_e_n < p.release_n {
            self.below_release_s + period_s
        } else {
            0.0
        };
        // Small tolerance so that a dwell of k periods takes exactly k periods.
        let eps = 1e-9 * period_s;
        self.phase = match self.phase {
            Phase::Free if f_e_n > p.contact_n => Phase::Contact,
            Phase::Free => Phase::Free,
            _ if self.below_release_s + eps >= p.release_dwell_s && f_e_n < p.release_n => Phase::Free,
            Phase::Tracking if !in_band => Phase::Contact,
            other => other,
        };
        if self.phase == Phase::Contact {
            self.in_band_s = if in_band { self.in_band_s + period_s } else { 0.0 };
            if in_band && self.in_band_s + eps >= p.dwell_s {
                self.phase = Phase::Tracking;
            }
        } else if self.phase != Phase::Tracking {
            self.in_band_s = 0.0;
        }
        if self.phase == before {
            self.in_phase_s += period_s;
        } else {
            self.in_phase_s = 0.0;
        }
        self.phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.005;

    fn det() -> PhaseDetector {
        PhaseDetector::new(PhaseParams {
            contact_n: 0.5,
            release_n: 0.2,
            band_frac: 0.05,
            dwell_s: 0.02,
            release_dwell_s: 0.01,
        })
    }

    #[test]
    fn walks_through_the_phases() {
        let mut d = det();
        assert_eq!(d.step(0.0, 10.0, T), Phase::Free);
        assert_eq!(d.step(0.4, 10.0, T), Phase::Free);
        assert_eq!(d.step(0.6, 10.0, T), Phase::Contact);
        // Inside ±0.5 N of 10 N: 4 periods = 20 ms of dwell needed.
        assert_eq!(d.step(9.6, 10.0, T), Phase::Contact);
        assert_eq!(d.step(10.4, 10.0, T), Phase::Contact);
        assert_eq!(d.step(10.0, 10.0, T), Phase::Contact);
        assert_eq!(d.step(10.0, 10.0, T), Phase::Tracking);
        // Leaves the band: back to contact, and the dwell restarts.
        assert_eq!(d.step(10.6, 10.0, T), Phase::Contact);
        assert_eq!(d.step(10.0, 10.0, T), Phase::Contact);
        // Below release for 10 ms (2 periods) → free.
        assert_eq!(d.step(0.1, 10.0, T), Phase::Contact);
        assert_eq!(d.step(0.1, 10.0, T), Phase::Free);
    }

    #[test]
    fn an_out_of_band_sample_restarts_the_dwell() {
        let mut d = det();
        d.step(1.0, 10.0, T);
        d.step(10.0, 10.0, T);
        d.step(10.0, 10.0, T);
        d.step(10.0, 10.0, T);
        d.step(8.0, 10.0, T);
        for _ in 0..3 {
            assert_eq!(d.step(10.0, 10.0, T), Phase::Contact);
        }
        assert_eq!(d.step(10.0, 10.0, T), Phase::Tracking);
    }

    #[test]
    fn counts_time_in_phase() {
        let mut d = det();
        d.step(0.0, 10.0, T);
        d.step(0.0, 10.0, T);
        assert!((d.in_phase_s - 2.0 * T).abs() < 1e-12);
        d.step(1.0, 10.0, T);
        assert_eq!(d.in_phase_s, 0.0);
    }
}

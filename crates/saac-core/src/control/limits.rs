//! Limits on the position command: acceleration, then speed, then the workspace box.
//! The box is applied last, so it always holds; it only shortens a move, so the speed
//! limit holds too.

use crate::cycle::Faults;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandLimiter {
    x_prev_m: f64,
    v_prev_m_per_s: f64,
    box_m: Option<[f64; 2]>,
    v_max_m_per_s: Option<f64>,
    a_max_m_per_s2: Option<f64>,
}

impl CommandLimiter {
    pub fn new(
        x0_m: f64,
        box_m: Option<[f64; 2]>,
        v_max_m_per_s: Option<f64>,
        a_max_m_per_s2: Option<f64>,
    ) -> Self {
        CommandLimiter {
            x_prev_m: x0_m,
            v_prev_m_per_s: 0.0,
            box_m,
            v_max_m_per_s,
            a_max_m_per_s2,
        }
    }

    /// Change the speed limit (a task's approach limit); `None` lifts it.
    pub fn set_v_max(&mut self, v_max_m_per_s: Option<f64>) {
        self.v_max_m_per_s = v_max_m_per_s;
    }

    pub fn a_max(&self) -> Option<f64> {
        self.a_max_m_per_s2
    }

    /// The last command that went out.
    pub fn last_m(&self) -> f64 {
        self.x_prev_m
    }

    /// The command is `x_m` now, at rest (moved by something else: a transit).
    pub fn place(&mut self, x_m: f64) {
        self.x_prev_m = x_m;
        self.v_prev_m_per_s = 0.0;
    }

    /// Whether `x_m` is inside the workspace box (everywhere without one).
    pub fn in_box(&self, x_m: f64) -> bool {
        self.box_m.is_none_or(|[lo, hi]| x_m >= lo && x_m <= hi)
    }

    /// Whether the acceleration limit keeps the next command moving down whatever is asked.
    pub fn bound_down(&self, period_s: f64) -> bool {
        self.a_max_m_per_s2
            .is_some_and(|a| self.v_prev_m_per_s + a * period_s < 0.0)
    }

    /// Limit a proposed command; returns it and the limits that acted.
    /// `stop` drops the acceleration limit: a hold must never be delayed by it.
    pub fn apply(&mut self, x_prop_m: f64, period_s: f64, stop: bool) -> (f64, Faults) {
        let mut acted = Faults::NONE;
        let mut v = if x_prop_m.is_finite() {
            (x_prop_m - self.x_prev_m) / period_s
        } else {
            0.0
        };
        if let (Some(a), false) = (self.a_max_m_per_s2, stop) {
            let dv = a * period_s;
            let lo = self.v_prev_m_per_s - dv;
            let hi = self.v_prev_m_per_s + dv;
            if v < lo || v > hi {
                v = v.clamp(lo, hi);
                acted.insert(Faults::SPEED_LIMIT);
            }
        }
        if let Some(vm) = self.v_max_m_per_s {
            if v.abs() > vm {
                v = v.clamp(-vm, vm);
                acted.insert(Faults::SPEED_LIMIT);
            }
        }
        let mut x = self.x_prev_m + v * period_s;
        if let Some([lo, hi]) = self.box_m {
            if x < lo || x > hi {
                x = x.clamp(lo, hi);
                acted.insert(Faults::WORKSPACE_LIMIT);
            }
        }
        self.v_prev_m_per_s = (x - self.x_prev_m) / period_s;
        self.x_prev_m = x;
        (x, acted)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.005;

    #[test]
    fn off_passes_through() {
        let mut l = CommandLimiter::new(0.0, None, None, None);
        assert_eq!(l.apply(0.3, T, false), (0.3, Faults::NONE));
    }

    #[test]
    fn speed_limit_by_hand() {
        // v_max = 0.1 m/s, T = 5 ms → at most 0.5 mm a period.
        let mut l = CommandLimiter::new(0.0, None, Some(0.1), None);
        let (x, f) = l.apply(0.01, T, false);
        assert!((x - 0.0005).abs() < 1e-15);
        assert!(f.contains(Faults::SPEED_LIMIT));
        let (x, _) = l.apply(-1.0, T, false);
        assert!((x - 0.0).abs() < 1e-15);
    }

    #[test]
    fn acceleration_limit_by_hand() {
        // a_max = 1 m/s² → Δv ≤ 0.005 m/s a period → first step 25 µm, second 75 µm in total.
        let mut l = CommandLimiter::new(0.0, None, None, Some(1.0));
        let (x1, f) = l.apply(1.0, T, false);
        assert!((x1 - 0.005 * T).abs() < 1e-15);
        assert!(f.contains(Faults::SPEED_LIMIT));
        let (x2, _) = l.apply(1.0, T, false);
        assert!((x2 - (x1 + 0.010 * T)).abs() < 1e-15);
        // A stop ignores the acceleration limit.
        let (x3, f) = l.apply(x2, T, true);
        assert_eq!(x3, x2);
        assert!(f.is_empty());
    }

    #[test]
    fn bound_down_by_hand() {
        // a_max = 1 m/s², T = 5 ms: Δv ≤ 0.005 m/s, so from −0.01 m/s the next command still goes down.
        let mut l = CommandLimiter::new(0.0, None, None, Some(1.0));
        assert!(!l.bound_down(T));
        l.v_prev_m_per_s = -0.01;
        assert!(l.bound_down(T));
        l.v_prev_m_per_s = -0.004;
        assert!(!l.bound_down(T));
        let free = CommandLimiter::new(0.0, None, None, None);
        assert!(!free.bound_down(T));
    }

    #[test]
    fn box_clamps() {
        let mut l = CommandLimiter::new(0.0, Some([-0.1, 0.1]), None, None);
        let (x, f) = l.apply(0.5, T, false);
        assert_eq!(x, 0.1);
        assert!(f.contains(Faults::WORKSPACE_LIMIT));
    }

    #[test]
    fn non_finite_proposal_holds() {
        let mut l = CommandLimiter::new(0.02, None, None, None);
        assert_eq!(l.apply(f64::NAN, T, false).0, 0.02);
        assert_eq!(l.apply(f64::INFINITY, T, false).0, 0.02);
    }
}

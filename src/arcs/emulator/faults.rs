//! `[[arcs.fault]]` as period windows of the emulator's time (`n` servo periods, `n·T`),
//! like the simulator's and the CAN emulator's faults: a fault at `at` starts at the
//! first period `n` with `n·T >= at`.
//!
//! `not_servo` is a window (`at <= n·T < at + duration`); `stall`, `drop` and `garbage`
//! act once, on the first reply at or after `at` (a stall's `duration` is wall time).

use crate::profile::arcs::{ArcsFault, ArcsFaultKind};
use crate::sim::fault::first_period_at;

/// What happens to one reply on the link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkEffect {
    /// Hold the reply back this long (wall time) before sending it.
    pub stall_s: f64,
    /// Random bytes instead of the reply.
    pub garbage: bool,
    /// Close the connection instead of replying.
    pub drop: bool,
}

#[derive(Debug, Clone, Copy)]
struct Window {
    kind: ArcsFaultKind,
    start_n: u64,
    end_n: u64,
    duration_s: f64,
    /// A one-shot fault that has acted.
    spent: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Faults {
    windows: Vec<Window>,
}

impl Faults {
    pub fn new(faults: &[ArcsFault], period_s: f64) -> Faults {
        Faults {
            windows: faults
                .iter()
                .map(|f| Window {
                    kind: f.kind,
                    start_n: first_period_at(f.at, period_s),
                    end_n: first_period_at(f.at + f.duration.max(0.0), period_s),
                    duration_s: f.duration.max(0.0),
                    spent: false,
                })
                .collect(),
        }
    }

    /// Whether servoJoint answers −13 in period `n`.
    pub fn not_servo(&self, n: u64) -> bool {
        self.windows
            .iter()
            .any(|w| w.kind == ArcsFaultKind::NotServo && w.start_n <= n && n < w.end_n)
    }

    /// The link faults due for a reply sent in period `n`; each acts once.
    pub fn link(&mut self, n: u64) -> LinkEffect {
        let mut e = LinkEffect::default();
        for w in self.windows.iter_mut() {
            if w.spent || n < w.start_n {
                continue;
            }
            match w.kind {
                ArcsFaultKind::NotServo => continue,
                ArcsFaultKind::Stall => e.stall_s = e.stall_s.max(w.duration_s),
                ArcsFaultKind::Drop => e.drop = true,
                ArcsFaultKind::Garbage => e.garbage = true,
            }
            w.spent = true;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fault(kind: ArcsFaultKind, at: f64, duration: f64) -> ArcsFault {
        ArcsFault { kind, at, duration }
    }

    #[test]
    fn not_servo_is_a_window_of_periods() {
        // T = 5 ms: 0.1 s is period 20, 0.1 + 0.02 s is period 24.
        let f = Faults::new(&[fault(ArcsFaultKind::NotServo, 0.1, 0.02)], 0.005);
        assert!(!f.not_servo(19));
        assert!(f.not_servo(20));
        assert!(f.not_servo(23));
        assert!(!f.not_servo(24));
    }

    #[test]
    fn link_faults_act_once_from_their_period_on() {
        let mut f = Faults::new(
            &[
                fault(ArcsFaultKind::Garbage, 0.05, 0.0),
                fault(ArcsFaultKind::Stall, 0.1, 0.3),
                fault(ArcsFaultKind::Drop, 0.2, 0.0),
            ],
            0.005,
        );
        assert_eq!(f.link(9), LinkEffect::default());
        assert_eq!(
            f.link(10),
            LinkEffect {
                garbage: true,
                ..LinkEffect::default()
            }
        );
        assert_eq!(f.link(10), LinkEffect::default(), "garbage once");
        // A reply first sent in period 25 still gets the stall that was due at 20.
        assert_eq!(f.link(25).stall_s, 0.3);
        assert_eq!(f.link(26), LinkEffect::default());
        assert!(f.link(40).drop);
        assert!(!f.link(41).drop);
    }
}

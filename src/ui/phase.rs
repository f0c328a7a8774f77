//! The phase the operator sees: the contact phase, overridden by what the command path
//! is doing (a hold, a retract) and by latched faults, which matter more.

use crate::cycle::{Cycle, Mode, Phase};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShownPhase {
    Free,
    Contact,
    Tracking,
    Hold,
    Retract,
    Fault,
}

impl ShownPhase {
    pub const ALL: [ShownPhase; 6] = [
        ShownPhase::Free,
        ShownPhase::Contact,
        ShownPhase::Tracking,
        ShownPhase::Hold,
        ShownPhase::Retract,
        ShownPhase::Fault,
    ];

    /// A latched fault first (the operator must act on it), then the mode, then contact.
    /// Idle (not started) shows FREE: the tool is at its start height.
    pub fn of(c: &Cycle) -> ShownPhase {
        if !c.faults.is_empty() {
            return ShownPhase::Fault;
        }
        match c.mode {
            Mode::Hold => ShownPhase::Hold,
            Mode::Retract => ShownPhase::Retract,
            Mode::Idle | Mode::Run => match c.phase {
                Phase::Free => ShownPhase::Free,
                Phase::Contact => ShownPhase::Contact,
                Phase::Tracking => ShownPhase::Tracking,
            },
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            ShownPhase::Free => "FREE",
            ShownPhase::Contact => "CONTACT",
            ShownPhase::Tracking => "TRACKING",
            ShownPhase::Hold => "HOLD",
            ShownPhase::Retract => "RETRACT",
            ShownPhase::Fault => "FAULT",
        }
    }

    /// As spelt in a key script's `until=` line.
    pub fn parse(s: &str) -> Option<ShownPhase> {
        Self::ALL.into_iter().find(|p| p.label().eq_ignore_ascii_case(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Faults;

    #[test]
    fn faults_then_mode_then_contact() {
        let mut c = Cycle {
            mode: Mode::Run,
            phase: Phase::Tracking,
            ..Cycle::default()
        };
        assert_eq!(ShownPhase::of(&c), ShownPhase::Tracking);
        c.mode = Mode::Idle;
        c.phase = Phase::Free;
        assert_eq!(ShownPhase::of(&c), ShownPhase::Free);
        c.mode = Mode::Hold;
        c.phase = Phase::Contact;
        assert_eq!(ShownPhase::of(&c), ShownPhase::Hold);
        c.mode = Mode::Retract;
        assert_eq!(ShownPhase::of(&c), ShownPhase::Retract);
        c.faults = Faults::FORCE_LIMIT;
        assert_eq!(ShownPhase::of(&c), ShownPhase::Fault);
    }

    #[test]
    fn parses_labels() {
        assert_eq!(ShownPhase::parse("tracking"), Some(ShownPhase::Tracking));
        assert_eq!(ShownPhase::parse("FAULT"), Some(ShownPhase::Fault));
        assert_eq!(ShownPhase::parse("approach"), None);
    }
}

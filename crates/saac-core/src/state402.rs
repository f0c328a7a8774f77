//! The CiA 402 drive state machine (IEC 61800-7-201, CiA 402-2 §6): controlword
//! commands, the transitions they make, and each state's statusword bits. Pure, for both
//! the emulated drive and the master that reads a drive's statusword.

/// Controlword (0x6040) commands, bits 0–3 and 7 (the rest are mode-specific).
pub mod controlword {
    pub const SHUTDOWN: u16 = 0x0006;
    pub const SWITCH_ON: u16 = 0x0007;
    pub const ENABLE_OPERATION: u16 = 0x000F;
    pub const DISABLE_VOLTAGE: u16 = 0x0000;
    pub const QUICK_STOP: u16 = 0x0002;
    /// Bit 7: a rising edge resets a fault.
    pub const FAULT_RESET: u16 = 0x0080;
}

/// Statusword (0x6041) bits outside the state code.
pub mod statusword {
    /// Bit 4: the power stage has voltage.
    pub const VOLTAGE_ENABLED: u16 = 1 << 4;
    /// Bit 9: the drive takes commands over the bus.
    pub const REMOTE: u16 = 1 << 9;
    /// Bit 12 in CSP: the drive follows the target position.
    pub const FOLLOWS_TARGET: u16 = 1 << 12;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State402 {
    NotReadyToSwitchOn,
    SwitchOnDisabled,
    ReadyToSwitchOn,
    SwitchedOn,
    OperationEnabled,
    QuickStopActive,
    FaultReactionActive,
    Fault,
}

/// (mask, value) of each state in the statusword (CiA 402-2 table 30), in the order a
/// reader tries them.
const MASKS: [(State402, u16, u16); 8] = [
    (State402::NotReadyToSwitchOn, 0x4F, 0x00),
    (State402::SwitchOnDisabled, 0x4F, 0x40),
    (State402::ReadyToSwitchOn, 0x6F, 0x21),
    (State402::SwitchedOn, 0x6F, 0x23),
    (State402::OperationEnabled, 0x6F, 0x27),
    (State402::QuickStopActive, 0x6F, 0x07),
    (State402::FaultReactionActive, 0x4F, 0x0F),
    (State402::Fault, 0x4F, 0x08),
];

impl State402 {
    /// The state a statusword shows; `None` for bits no state has.
    pub fn of_statusword(sw: u16) -> Option<State402> {
        MASKS.iter().find(|(_, m, v)| sw & m == *v).map(|(s, _, _)| *s)
    }

    /// The state's bits of the statusword (with voltage enabled from READY on).
    pub fn statusword(self) -> u16 {
        let code = MASKS
            .iter()
            .find(|(s, _, _)| *s == self)
            .map_or(0, |(_, _, v)| *v);
        let powered = matches!(
            self,
            State402::ReadyToSwitchOn
                | State402::SwitchedOn
                | State402::OperationEnabled
                | State402::QuickStopActive
        );
        code | if powered { statusword::VOLTAGE_ENABLED } else { 0 }
    }

    pub fn name(self) -> &'static str {
        match self {
            State402::NotReadyToSwitchOn => "not ready to switch on",
            State402::SwitchOnDisabled => "switch on disabled",
            State402::ReadyToSwitchOn => "ready to switch on",
            State402::SwitchedOn => "switched on",
            State402::OperationEnabled => "operation enabled",
            State402::QuickStopActive => "quick stop active",
            State402::FaultReactionActive => "fault reaction active",
            State402::Fault => "fault",
        }
    }

    /// The state after controlword `cw` (the previous one `prev`, for the fault reset's
    /// rising edge). A command with no transition from here leaves the state as it is.
    pub fn command(self, prev: u16, cw: u16) -> State402 {
        use State402::*;
        let reset_edge = cw & controlword::FAULT_RESET != 0 && prev & controlword::FAULT_RESET == 0;
        if matches!(self, Fault) {
            // Transition 15, on the edge only.
            return if reset_edge { SwitchOnDisabled } else { Fault };
        }
        if matches!(self, NotReadyToSwitchOn | FaultReactionActive) {
            return self;
        }
        if cw & controlword::FAULT_RESET != 0 {
            // Bit 7 high outside FAULT: no command (CiA 402: fault reset takes precedence).
            return self;
        }
        let (so, ev, qs, eo) = (cw & 1 != 0, cw & 2 != 0, cw & 4 != 0, cw & 8 != 0);
        if !ev {
            // Disable voltage: 7, 9, 10, 12.
            return SwitchOnDisabled;
        }
        if !qs {
            // Quick stop: 7, 10 to SWITCH ON DISABLED; 11 from OPERATION ENABLED.
            return match self {
                OperationEnabled | QuickStopActive => QuickStopActive,
                _ => SwitchOnDisabled,
            };
        }
        match (self, so, eo) {
            // Shutdown: 2, 6, 8.
            (SwitchOnDisabled | SwitchedOn | OperationEnabled, false, _) => ReadyToSwitchOn,
            // Switch on: 3; and 5 (disable operation).
            (ReadyToSwitchOn, true, false) | (OperationEnabled, true, false) => SwitchedOn,
            // Switch on + enable operation: 3 then 4 at once, as drives allow.
            (ReadyToSwitchOn | SwitchedOn, true, true) => OperationEnabled,
            // 16: enable operation from quick stop.
            (QuickStopActive, true, true) => OperationEnabled,
            (s, _, _) => s,
        }
    }

    /// The same, for a drive that takes one transition per command, as some do: 0x0F
    /// (switch on and enable operation) from READY TO SWITCH ON does not switch it on;
    /// only 0x07 does, and 0x0F then enables it from SWITCHED ON.
    pub fn command_one_step(self, prev: u16, cw: u16) -> State402 {
        let next = self.command(prev, cw);
        if self == State402::ReadyToSwitchOn && next == State402::OperationEnabled {
            self
        } else {
            next
        }
    }
}

#[cfg(test)]
mod tests {
    use super::controlword as cw;
    use super::State402::*;
    use super::*;

    #[test]
    fn the_masks_give_each_state_and_each_state_its_bits() {
        // Statuswords a drive sends, read by the standard's masks (CiA 402-2 table 30).
        assert_eq!(State402::of_statusword(0x0250), Some(SwitchOnDisabled));
        assert_eq!(State402::of_statusword(0x0231), Some(ReadyToSwitchOn));
        assert_eq!(State402::of_statusword(0x0233), Some(SwitchedOn));
        assert_eq!(State402::of_statusword(0x1237), Some(OperationEnabled));
        assert_eq!(State402::of_statusword(0x0217), Some(QuickStopActive));
        assert_eq!(State402::of_statusword(0x0218), Some(Fault));
        // Every state the masks know.
        for (s, _, _) in MASKS {
            assert_eq!(State402::of_statusword(s.statusword()), Some(s), "{}", s.name());
        }
        assert_eq!(OperationEnabled.statusword() & 0x6F, 0x27);
        assert_eq!(Fault.statusword() & 0x4F, 0x08);
    }

    #[test]
    fn shutdown_switch_on_enable_then_quick_stop_disable_and_fault_reset_on_the_edge() {
        let mut s = SwitchOnDisabled;
        s = s.command(0, cw::SHUTDOWN);
        assert_eq!(s, ReadyToSwitchOn);
        s = s.command(cw::SHUTDOWN, cw::SWITCH_ON);
        assert_eq!(s, SwitchedOn);
        s = s.command(cw::SWITCH_ON, cw::ENABLE_OPERATION);
        assert_eq!(s, OperationEnabled);
        // Switch on from OPERATION ENABLED disables operation (transition 5).
        assert_eq!(s.command(cw::ENABLE_OPERATION, cw::SWITCH_ON), SwitchedOn);
        // Quick stop (transition 11), then enable again (16), then disable voltage (9).
        s = s.command(cw::ENABLE_OPERATION, cw::QUICK_STOP);
        assert_eq!(s, QuickStopActive);
        assert_eq!(s.command(cw::QUICK_STOP, cw::ENABLE_OPERATION), OperationEnabled);
        assert_eq!(s.command(cw::QUICK_STOP, cw::DISABLE_VOLTAGE), SwitchOnDisabled);
        // Enable operation straight from SWITCH ON DISABLED does nothing.
        assert_eq!(
            SwitchOnDisabled.command(0, cw::ENABLE_OPERATION),
            SwitchOnDisabled
        );
        // Fault reset only on a rising edge of bit 7.
        assert_eq!(Fault.command(0, cw::FAULT_RESET), SwitchOnDisabled);
        assert_eq!(Fault.command(cw::FAULT_RESET, cw::FAULT_RESET), Fault);
        assert_eq!(Fault.command(0, cw::ENABLE_OPERATION), Fault);
    }

    #[test]
    fn a_drive_of_one_transition_at_a_time_needs_switch_on_before_enable() {
        // CiA 402-2 transitions 3 then 4: 0x0F from READY TO SWITCH ON does nothing here.
        assert_eq!(
            ReadyToSwitchOn.command_one_step(cw::SHUTDOWN, cw::ENABLE_OPERATION),
            ReadyToSwitchOn
        );
        assert_eq!(
            ReadyToSwitchOn.command_one_step(cw::SHUTDOWN, cw::SWITCH_ON),
            SwitchedOn
        );
        assert_eq!(
            SwitchedOn.command_one_step(cw::SWITCH_ON, cw::ENABLE_OPERATION),
            OperationEnabled
        );
        // Every other transition is the lenient drive's.
        assert_eq!(
            QuickStopActive.command_one_step(cw::QUICK_STOP, cw::ENABLE_OPERATION),
            OperationEnabled
        );
        assert_eq!(
            SwitchOnDisabled.command_one_step(0, cw::SHUTDOWN),
            ReadyToSwitchOn
        );
    }
}

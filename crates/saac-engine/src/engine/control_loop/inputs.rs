//! Where a period's operator commands come from: the E-stop ring, the script and the
//! console's ring. Each is bounded a period, so that a flood cannot stall the loop.

use super::super::{Command, Scheduled};

/// Commands taken from a ring in one period at the most.
pub(super) const MAX_COMMANDS_PER_PERIOD: usize = 16;

pub(super) struct Inputs {
    /// Scripted commands, sorted by time; `next` is the first not yet applied.
    script: Vec<Scheduled>,
    next: usize,
    commands: Option<rtrb::Consumer<Command>>,
    estop: Option<rtrb::Consumer<Command>>,
}

impl Inputs {
    pub fn new(
        script: Vec<Scheduled>,
        commands: Option<rtrb::Consumer<Command>>,
        estop: Option<rtrb::Consumer<Command>>,
    ) -> Self {
        Inputs {
            script,
            next: 0,
            commands,
            estop,
        }
    }

    /// The E-stop ring's last command of this period, if any: taken first, so that no
    /// backlog of other commands delays it, and applied last, so that it wins its period.
    pub fn take_estop(&mut self) -> Option<Command> {
        let ring = self.estop.as_mut()?;
        let mut last = None;
        for _ in 0..MAX_COMMANDS_PER_PERIOD {
            match ring.pop() {
                Ok(cmd) => last = Some(cmd),
                Err(_) => break,
            }
        }
        last
    }

    /// The next scripted command due by the period at `t_s` (within half a period).
    pub fn next_due(&mut self, t_s: f64, period_s: f64) -> Option<Command> {
        let s = self
            .script
            .get(self.next)
            .filter(|s| s.t_s <= t_s + 0.5 * period_s)?;
        self.next += 1;
        Some(s.command)
    }

    /// The console's next command, if any.
    pub fn pop_live(&mut self) -> Option<Command> {
        self.commands.as_mut()?.pop().ok()
    }
}

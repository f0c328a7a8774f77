//! Operator commands as the engine takes them, from the console or from a headless
//! script (`--switch T:CTRL`, `--command T:CMD[=VALUE]`).

use super::task_runner::TaskCommand;
use saac_core::control::params::Gains;
use saac_core::control::{CoreCommand, Refused};
use saac_core::cycle::ControllerKind;
use saac_core::event::{Event, EventKind, Label};

/// One of the live-tunable gains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    M,
    B,
    K,
    Kp,
    Kd,
    Alpha,
    Beta,
}

impl Gain {
    pub const ALL: [(Gain, &'static str); 7] = [
        (Gain::M, "m"),
        (Gain::B, "b"),
        (Gain::K, "k"),
        (Gain::Kp, "kp"),
        (Gain::Kd, "kd"),
        (Gain::Alpha, "alpha"),
        (Gain::Beta, "beta"),
    ];

    pub fn name(self) -> &'static str {
        Gain::ALL.iter().find(|(g, _)| *g == self).map_or("?", |(_, n)| n)
    }

    /// `g` with this gain set to `v`.
    pub fn set(self, mut g: Gains, v: f64) -> Gains {
        match self {
            Gain::M => g.m_kg = v,
            Gain::B => g.b_n_s_per_m = v,
            Gain::K => g.k_n_per_m = v,
            Gain::Kp => g.k_p = v,
            Gain::Kd => g.k_d_s = v,
            Gain::Alpha => g.alpha = v,
            Gain::Beta => g.beta = v,
        }
        g
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    Core(CoreCommand),
    Gain(Gain, f64),
    Mark(Label),
    /// Pause, resume, skip a pass of, or abort the polishing task.
    Task(super::task_runner::TaskCommand),
    /// End the run: hold, then finish the log.
    Stop,
    /// Setting the cell up (the force loop idle): jog the tool by a step in the work
    /// frame (lateral x, y and the height, m), or touch off down the normal.
    Jog([f64; 3]),
    Touch,
}

impl Command {
    /// Name and value for the event log.
    pub fn describe(&self) -> (&'static str, Option<f64>) {
        match *self {
            Command::Core(c) => match c {
                CoreCommand::Start => ("start", None),
                CoreCommand::Hold => ("hold", None),
                CoreCommand::Retract => ("retract", None),
                CoreCommand::SetController(ControllerKind::Ac) => ("controller_ac", None),
                CoreCommand::SetController(ControllerKind::Aac) => ("controller_aac", None),
                CoreCommand::SetController(ControllerKind::Saac) => ("controller_saac", None),
                CoreCommand::SetForce(f) => ("fd", Some(f)),
                CoreCommand::SetGains(_) => ("gains", None),
                CoreCommand::Tare(n) => ("tare", Some(f64::from(n))),
                CoreCommand::ClearFaults => ("clear", None),
            },
            Command::Gain(g, v) => (g.name(), Some(v)),
            Command::Mark(_) => ("mark", None),
            Command::Task(t) => (t.name(), None),
            Command::Stop => ("stop", None),
            Command::Jog(d) => ("jog", Some((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())),
            Command::Touch => ("touch_off", None),
        }
    }
}

/// What the loop made of an operator command at a period boundary, with the command
/// itself: the console matches on it to confirm what it sent. The log writes it as the
/// event `event()` gives, so the log's text does not depend on this type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Confirmation {
    /// The period at which it was applied (or refused).
    pub t_s: f64,
    pub command: Command,
    /// Why it was refused; `None` when it took effect.
    pub refused: Option<Refused>,
}

impl Confirmation {
    /// The event for the log and the event list: `command NAME[=V]`, `refused NAME`, or
    /// a mark's own event.
    pub fn event(&self) -> Event {
        let (name, value) = self.command.describe();
        let kind = match (self.command, self.refused) {
            (Command::Mark(label), _) => EventKind::Mark(label),
            (_, None) => EventKind::Command { name, value },
            (_, Some(_)) => EventKind::Refused { name },
        };
        Event { t_s: self.t_s, kind }
    }

    /// The refusal in a line for the run's warnings: what, when and why (allocates: off
    /// the control thread). `None` when the command took effect.
    pub fn refusal(&self) -> Option<String> {
        let why = self.refused?;
        let (name, value) = self.command.describe();
        let what = value.map_or_else(|| name.to_string(), |v| format!("{name}={v}"));
        Some(format!("refused {what} at {:.3} s: {why}", self.t_s))
    }
}

/// A command due at a control time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheduled {
    pub t_s: f64,
    pub command: Command,
}

/// Default tare length: 0.5 s at 200 Hz.
pub const DEFAULT_TARE_PERIODS: u32 = 100;

fn split_time(s: &str) -> Result<(f64, &str), String> {
    let (t, rest) = s
        .split_once(':')
        .ok_or_else(|| format!("{s:?}: expected T:WHAT"))?;
    let t_s: f64 = t
        .trim()
        .parse()
        .map_err(|_| format!("{s:?}: {t:?} is not a time in seconds"))?;
    if !(t_s.is_finite() && t_s >= 0.0) {
        return Err(format!("{s:?}: time must be >= 0"));
    }
    Ok((t_s, rest.trim()))
}

fn number(s: &str, v: &str) -> Result<f64, String> {
    let x: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("{s:?}: {v:?} is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{s:?}: {v:?} is not finite"))
    }
}

/// `--switch 10:aac`.
pub fn parse_switch(s: &str) -> Result<Scheduled, String> {
    let (t_s, what) = split_time(s)?;
    let k = ControllerKind::parse(what).ok_or_else(|| format!("{s:?}: {what:?} is not ac, aac or saac"))?;
    Ok(Scheduled {
        t_s,
        command: Command::Core(CoreCommand::SetController(k)),
    })
}

/// `--command 12:fd=15`, `15:retract`, `3:tare=200`, `4:kp=4`, `5:mark=first pass`.
pub fn parse_command(s: &str) -> Result<Scheduled, String> {
    let (t_s, what) = split_time(s)?;
    let (name, value) = match what.split_once('=') {
        Some((n, v)) => (n.trim(), Some(v)),
        None => (what, None),
    };
    let core = |c| Ok(Command::Core(c));
    let command = match (name, value) {
        ("start" | "approach", None) => core(CoreCommand::Start),
        ("hold", None) => core(CoreCommand::Hold),
        ("retract", None) => core(CoreCommand::Retract),
        ("stop", None) => Ok(Command::Stop),
        ("pause", None) => Ok(Command::Task(TaskCommand::Pause)),
        ("resume", None) => Ok(Command::Task(TaskCommand::Resume)),
        ("skip", None) => Ok(Command::Task(TaskCommand::Skip)),
        ("abort", None) => Ok(Command::Task(TaskCommand::Abort)),
        ("clear", None) => core(CoreCommand::ClearFaults),
        ("tare", None) => core(CoreCommand::Tare(DEFAULT_TARE_PERIODS)),
        ("tare", Some(v)) => {
            let n: u32 = v
                .trim()
                .parse()
                .map_err(|_| format!("{s:?}: tare takes a number of periods"))?;
            core(CoreCommand::Tare(n))
        }
        ("fd", Some(v)) => core(CoreCommand::SetForce(number(s, v)?)),
        ("ctrl" | "controller", Some(v)) => {
            let k = ControllerKind::parse(v.trim())
                .ok_or_else(|| format!("{s:?}: {v:?} is not ac, aac or saac"))?;
            core(CoreCommand::SetController(k))
        }
        ("mark", Some(v)) => Ok(Command::Mark(Label::new(v))),
        ("mark", None) => Ok(Command::Mark(Label::new(""))),
        (n, Some(v)) => match Gain::ALL.iter().find(|(_, gn)| *gn == n) {
            Some((g, _)) => Ok(Command::Gain(*g, number(s, v)?)),
            None => Err(format!("{s:?}: unknown command {n:?}")),
        },
        (n, None) => Err(format!("{s:?}: unknown command {n:?} (or it needs =VALUE)")),
    }?;
    Ok(Scheduled { t_s, command })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_documented_forms() {
        assert_eq!(
            parse_switch("10:aac").unwrap(),
            Scheduled {
                t_s: 10.0,
                command: Command::Core(CoreCommand::SetController(ControllerKind::Aac))
            }
        );
        assert_eq!(
            parse_command("12:fd=15").unwrap().command,
            Command::Core(CoreCommand::SetForce(15.0))
        );
        assert_eq!(
            parse_command("15:retract").unwrap().command,
            Command::Core(CoreCommand::Retract)
        );
        assert_eq!(
            parse_command("1:tare=50").unwrap().command,
            Command::Core(CoreCommand::Tare(50))
        );
        assert_eq!(
            parse_command("1:kp=4.5").unwrap().command,
            Command::Gain(Gain::Kp, 4.5)
        );
        assert_eq!(
            parse_command("2:mark=pass 1").unwrap().command,
            Command::Mark(Label::new("pass 1"))
        );
        assert_eq!(parse_command("2:stop").unwrap().command, Command::Stop);
    }

    #[test]
    fn rejects_bad_input() {
        for bad in ["aac", "x:aac", "-1:aac", "10:bogus", "nan:aac"] {
            assert!(parse_switch(bad).is_err(), "{bad}");
        }
        for bad in [
            "1:fd",
            "1:fd=abc",
            "1:fd=inf",
            "1:frobnicate",
            "1:tare=-3",
            "1:kp",
        ] {
            assert!(parse_command(bad).is_err(), "{bad}");
        }
    }
}

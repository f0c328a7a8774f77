//! Events: phase changes, switches, faults, operator actions. `Copy` and heap-free so
//! that the control thread can hand them over on a ring; formatted on the writer side.

use crate::cycle::{ControllerKind, Cycle, Faults, Mode, Phase, TaskState};
use crate::device_status::{DriveFault, LinkStatus};

/// Severity, with the numbers of foxglove.Log's `level` enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Debug = 1,
    Info = 2,
    Warning = 3,
    Error = 4,
    Fatal = 5,
}

impl Level {
    pub fn from_foxglove(v: u8) -> Option<Level> {
        Some(match v {
            1 => Level::Debug,
            2 => Level::Info,
            3 => Level::Warning,
            4 => Level::Error,
            5 => Level::Fatal,
            _ => return None,
        })
    }
}

/// A short fixed-size label (for marks), so that an event needs no allocation.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Label {
    len: u8,
    bytes: [u8; Label::CAP],
}

impl Label {
    pub const CAP: usize = 48;

    /// Truncates at a character boundary to fit.
    pub fn new(s: &str) -> Label {
        let mut end = s.len().min(Self::CAP);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        let mut bytes = [0u8; Self::CAP];
        bytes[..end].copy_from_slice(&s.as_bytes()[..end]);
        Label {
            len: end as u8,
            bytes,
        }
    }

    pub fn as_str(&self) -> &str {
        // Built from a &str cut at a char boundary, so always valid UTF-8.
        std::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

impl std::fmt::Debug for Label {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    RunStarted,
    RunEnded,
    PhaseChanged {
        from: Phase,
        to: Phase,
    },
    ModeChanged {
        from: Mode,
        to: Mode,
    },
    ControllerSwitched {
        from: ControllerKind,
        to: ControllerKind,
    },
    /// Faults latched by this period (a latched fault has a reaction: hold, retract, AC).
    FaultRaised(Faults),
    FaultsCleared,
    /// A command limit started to act (box, speed, acceleration): the command was clamped.
    /// A warning; only a run of `safety.limit_hits_to_hold` such periods latches a fault.
    LimitHit(Faults),
    /// An operator command was applied (`name`, optional value).
    Command {
        name: &'static str,
        value: Option<f64>,
    },
    /// An operator command was refused.
    Refused {
        name: &'static str,
    },
    Mark(Label),
    /// Something the program could not do but carries on without (e.g. SCHED_FIFO refused).
    Warning(&'static str),
    /// The link to the cell changed state (connecting, ready, servo on, lost).
    Link(LinkStatus),
    /// A CANopen node's emergency message (CiA 301): its error code and error register.
    /// Code 0 is the node's "error reset".
    Emcy {
        node: u8,
        code: u16,
        register: u8,
    },
    /// A CiA 402 drive did not reach the state it was commanded to in time, left
    /// OPERATION ENABLED, or does not follow its target: it raised `node_fault`.
    DriveFault(DriveFault),
    /// A fault held the tool on the task's path: where it stopped (pass, the distance
    /// along the path, the tool's work-frame x, y), so that the operator knows what is
    /// left to polish.
    TaskHeld {
        pass: u32,
        done_m: f64,
        x_m: f64,
        y_m: f64,
    },
    /// A jog ended with the tool commanded here (work frame: lateral x, y and the height).
    Jogged {
        x_m: f64,
        y_m: f64,
        z_m: f64,
    },
    /// A touch-off found the surface: over lateral (x, y), at height `contact_x_m` (where
    /// the force began), the tool `overtravel_m` past the threshold's height.
    Touched {
        x_m: f64,
        y_m: f64,
        contact_x_m: f64,
        overtravel_m: f64,
    },
    /// A touch-off found nothing within its range: it stopped there.
    NoContact {
        range_m: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub t_s: f64,
    pub kind: EventKind,
}

impl Event {
    pub fn level(&self) -> Level {
        match self.kind {
            // A limit fault latches only on repeated hits, and then holds: an error like the
            // others. The single hit is the LimitHit warning.
            EventKind::FaultRaised(_) | EventKind::Link(LinkStatus::Lost) | EventKind::DriveFault(_) => {
                Level::Error
            }
            EventKind::Emcy { code, .. } if code != 0 => Level::Error,
            EventKind::LimitHit(_)
            | EventKind::Refused { .. }
            | EventKind::Warning(_)
            | EventKind::TaskHeld { .. }
            | EventKind::NoContact { .. } => Level::Warning,
            _ => Level::Info,
        }
    }

    /// The event's short name, the `name` field of foxglove.Log.
    pub fn name(&self) -> &'static str {
        match self.kind {
            EventKind::RunStarted => "run_started",
            EventKind::RunEnded => "run_ended",
            EventKind::PhaseChanged { .. } => "phase",
            EventKind::ModeChanged { .. } => "mode",
            EventKind::ControllerSwitched { .. } => "switch",
            EventKind::FaultRaised(_) => "fault",
            EventKind::FaultsCleared => "faults_cleared",
            EventKind::LimitHit(_) => "limit",
            EventKind::Command { .. } => "command",
            EventKind::Refused { .. } => "refused",
            EventKind::Mark(_) => "mark",
            EventKind::Warning(_) => "warning",
            EventKind::Link(_) => "link",
            EventKind::Emcy { .. } => "emcy",
            EventKind::DriveFault(_) => "drive",
            EventKind::TaskHeld { .. } => "task_held",
            EventKind::Jogged { .. } => "jogged",
            EventKind::Touched { .. } => "touched",
            EventKind::NoContact { .. } => "no_contact",
        }
    }

    /// Human-readable text (allocates: call it off the control thread).
    pub fn message(&self) -> String {
        match self.kind {
            EventKind::RunStarted => "run started".into(),
            EventKind::RunEnded => "run ended".into(),
            EventKind::PhaseChanged { from, to } => format!("phase {} -> {}", from.name(), to.name()),
            EventKind::ModeChanged { from, to } => format!("mode {} -> {}", from.name(), to.name()),
            EventKind::ControllerSwitched { from, to } => format!("controller {from} -> {to}"),
            EventKind::FaultRaised(f) => format!("fault {}", f.names().collect::<Vec<_>>().join(",")),
            EventKind::FaultsCleared => "faults cleared".into(),
            EventKind::LimitHit(f) => format!("limit {}", f.names().collect::<Vec<_>>().join(",")),
            EventKind::Command { name, value: Some(v) } => format!("command {name}={v}"),
            EventKind::Command { name, value: None } => format!("command {name}"),
            EventKind::Refused { name } => format!("refused {name}"),
            EventKind::Mark(l) => format!("mark {}", l.as_str()),
            EventKind::Warning(w) => format!("warning {w}"),
            EventKind::Link(l) => format!("link {}", l.name()),
            EventKind::Emcy { node, code, register } => {
                format!("emcy node {node} code {code:#06x} register {register:#04x}")
            }
            EventKind::DriveFault(d) => format!("drive {d}"),
            EventKind::TaskHeld { pass, done_m, x_m, y_m } => format!(
                "task held on pass {pass} at {:.1} mm along the path (x {:.1} mm, y {:.1} mm in the work frame)",
                done_m * 1e3,
                x_m * 1e3,
                y_m * 1e3
            ),
            EventKind::Jogged { x_m, y_m, z_m } => format!(
                "jogged to ({}, {}, {}) mm in the work frame",
                mm2(x_m),
                mm2(y_m),
                mm2(z_m)
            ),
            EventKind::Touched {
                x_m,
                y_m,
                contact_x_m,
                overtravel_m,
            } => format!(
                "touched off at ({}, {}) mm: the surface {:.3} mm above the work origin, overtravel {:.3} mm",
                mm2(x_m),
                mm2(y_m),
                contact_x_m * 1e3,
                overtravel_m * 1e3
            ),
            EventKind::NoContact { range_m } => {
                format!("no contact within {:.1} mm: stopped there", range_m * 1e3)
            }
        }
    }
}

/// Metres as millimetres to 0.01 mm, with no "-0.00" for a rounding's sign.
fn mm2(v_m: f64) -> String {
    let r = (v_m * 1e5).round() / 100.0;
    format!("{:.2}", if r == 0.0 { 0.0 } else { r })
}

/// The events that the step from `prev` to `cur` shows: derived from the cycles alone,
/// so that a live view and a review of the log find the same ones.
pub fn changes(prev: &Cycle, cur: &Cycle, out: &mut impl FnMut(Event)) {
    let t_s = cur.t_s;
    if prev.phase != cur.phase {
        out(Event {
            t_s,
            kind: EventKind::PhaseChanged {
                from: prev.phase,
                to: cur.phase,
            },
        });
    }
    if prev.mode != cur.mode {
        out(Event {
            t_s,
            kind: EventKind::ModeChanged {
                from: prev.mode,
                to: cur.mode,
            },
        });
    }
    if prev.controller != cur.controller {
        out(Event {
            t_s,
            kind: EventKind::ControllerSwitched {
                from: prev.controller,
                to: cur.controller,
            },
        });
    }
    let new = cur.faults.newly_set(prev.faults);
    if !new.is_empty() {
        out(Event {
            t_s,
            kind: EventKind::FaultRaised(new),
        });
        // Once a hold: the faults that latch behind the first say nothing new of where.
        if on_the_path(prev) && prev.faults.is_empty() {
            let [x_m, y_m] = cur.tool_xy_m();
            out(Event {
                t_s,
                kind: EventKind::TaskHeld {
                    pass: prev.pass,
                    done_m: cur.task_done_m,
                    x_m,
                    y_m,
                },
            });
        }
    }
    if !prev.faults.is_empty() && cur.faults.is_empty() {
        out(Event {
            t_s,
            kind: EventKind::FaultsCleared,
        });
    }
    // Once per run of clamped periods, not once per period: 200 a second would drown the log.
    if prev.limited.is_empty() && !cur.limited.is_empty() {
        out(Event {
            t_s,
            kind: EventKind::LimitHit(cur.limited),
        });
    }
}

/// A task's tool on its path: moving along it, or paused on it.
fn on_the_path(c: &Cycle) -> bool {
    matches!(c.task, TaskState::Running | TaskState::Paused) && c.pass > 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_truncates_at_a_char_boundary() {
        let long = "é".repeat(40); // 80 bytes
        let l = Label::new(&long);
        assert_eq!(l.as_str(), "é".repeat(24));
        assert_eq!(Label::new("pass 1").as_str(), "pass 1");
    }

    #[test]
    fn changes_between_cycles() {
        let a = Cycle::default();
        let mut b = a;
        b.phase = Phase::Contact;
        b.controller = ControllerKind::Aac;
        b.faults = Faults::FORCE_LIMIT;
        let mut got = vec![];
        changes(&a, &b, &mut |e| got.push(e.message()));
        assert_eq!(
            got,
            vec![
                "phase free -> contact",
                "controller saac -> aac",
                "fault force_limit"
            ]
        );
        let mut c = b;
        c.faults = Faults::NONE;
        got.clear();
        changes(&b, &c, &mut |e| got.push(e.message()));
        assert_eq!(got, vec!["faults cleared"]);
    }

    #[test]
    fn a_fault_on_the_path_says_where_the_task_stopped() {
        let mut a = Cycle {
            task: TaskState::Running,
            pass: 2,
            task_done_m: 0.1234,
            lateral_x_m: 0.05,
            lateral_y_m: 0.01,
            ..Cycle::default()
        };
        let mut b = a;
        b.task = TaskState::Paused;
        b.faults = Faults::STALE_FEEDBACK;
        // On an arm, the measured tip (not the set-point) places it.
        b.tip_x_m = 0.0512;
        b.tip_y_m = 0.0098;
        let mut got = vec![];
        changes(&a, &b, &mut |e| got.push((e.level(), e.name(), e.message())));
        assert_eq!(got.len(), 2, "{got:?}");
        assert_eq!(
            got[1],
            (
                Level::Warning,
                "task_held",
                "task held on pass 2 at 123.4 mm along the path (x 51.2 mm, y 9.8 mm in the work frame)"
                    .to_string()
            )
        );
        // Off the path (the approach, a transit): the fault alone.
        a.task = TaskState::Approach;
        a.pass = 0;
        got.clear();
        changes(&a, &b, &mut |e| got.push((e.level(), e.name(), e.message())));
        assert_eq!(got.len(), 1, "{got:?}");
    }

    #[test]
    fn a_limit_warns_once_when_it_starts_to_act() {
        let a = Cycle::default();
        let mut b = a;
        b.limited = Faults::WORKSPACE_LIMIT.union(Faults::SPEED_LIMIT);
        let mut got = vec![];
        changes(&a, &b, &mut |e| got.push((e.level(), e.name(), e.message())));
        assert_eq!(
            got,
            vec![(
                Level::Warning,
                "limit",
                "limit workspace_limit,speed_limit".to_string()
            )]
        );
        // Still clamped, or clamped by another limit: no new event; it ends quietly.
        let mut c = b;
        c.limited = Faults::SPEED_LIMIT;
        got.clear();
        changes(&b, &c, &mut |e| got.push((e.level(), e.name(), e.message())));
        changes(&c, &a, &mut |e| got.push((e.level(), e.name(), e.message())));
        assert!(got.is_empty(), "{got:?}");
        // The latch after repeated hits is an error.
        let mut d = a;
        d.faults = Faults::WORKSPACE_LIMIT;
        changes(&a, &d, &mut |e| got.push((e.level(), e.name(), e.message())));
        assert_eq!(
            got,
            vec![(Level::Error, "fault", "fault workspace_limit".to_string())]
        );
    }
}

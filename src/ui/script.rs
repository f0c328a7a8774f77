//! Scripted driving: a key file (`--keys FILE`) with one step a line, fed through the
//! same keymap as the keyboard. Steps: a key name (`s`, `space`, `enter`, `esc`, `up`,
//! `left`, `pgdn`, `home`, `shift-right`, `ctrl-c`, any single character), `type=TEXT`
//! (its characters), `wait=SECONDS`, and `until=PHASE [timeout=SECONDS]` (wait for the
//! badge to show that phase). `#` starts a comment.

use std::time::{Duration, Instant};

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::phase::ShownPhase;

/// How long an `until=` waits unless told.
pub const DEFAULT_UNTIL_TIMEOUT_S: f64 = 60.0;

#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Key(KeyEvent),
    Wait(Duration),
    Until { phase: ShownPhase, timeout: Duration },
}

/// A key by its script name.
pub fn key_named(name: &str) -> Option<KeyEvent> {
    let code = match name.to_ascii_lowercase().as_str() {
        "space" => KeyCode::Char(' '),
        "enter" | "return" => KeyCode::Enter,
        "esc" | "escape" => KeyCode::Esc,
        "tab" => KeyCode::Tab,
        "backtab" => KeyCode::BackTab,
        "backspace" => KeyCode::Backspace,
        "up" => KeyCode::Up,
        "down" => KeyCode::Down,
        "left" => KeyCode::Left,
        "right" => KeyCode::Right,
        "pgup" | "pageup" => KeyCode::PageUp,
        "pgdn" | "pagedown" => KeyCode::PageDown,
        "home" => KeyCode::Home,
        "end" => KeyCode::End,
        "shift-left" => return Some(KeyEvent::new(KeyCode::Left, KeyModifiers::SHIFT)),
        "shift-right" => return Some(KeyEvent::new(KeyCode::Right, KeyModifiers::SHIFT)),
        "ctrl-c" => return Some(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
        _ => {
            let mut chars = name.chars();
            match (chars.next(), chars.next()) {
                (Some(c), None) => KeyCode::Char(c),
                _ => return None,
            }
        }
    };
    Some(KeyEvent::new(code, KeyModifiers::NONE))
}

fn seconds(line: usize, v: &str) -> Result<Duration, String> {
    let s: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("line {line}: {v:?} is not a number of seconds"))?;
    if !(s.is_finite() && (0.0..=86_400.0).contains(&s)) {
        return Err(format!("line {line}: {v:?} must be 0 to 86400 s"));
    }
    Ok(Duration::from_secs_f64(s))
}

/// The steps of a key file; an error names the line.
pub fn parse(text: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        // A lone "#" is the key; a "#" after a space starts a comment.
        let body = match raw.trim() {
            "#" => "#",
            t if t.starts_with('#') => "",
            t => t.split(" #").next().unwrap_or("").trim(),
        };
        if body.is_empty() {
            continue;
        }
        if let Some(t) = body.strip_prefix("type=") {
            steps.extend(
                t.chars()
                    .map(|c| Step::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE))),
            );
        } else if let Some(v) = body.strip_prefix("wait=") {
            steps.push(Step::Wait(seconds(line, v)?));
        } else if let Some(rest) = body.strip_prefix("until=") {
            let mut words = rest.split_whitespace();
            let name = words.next().unwrap_or("");
            let phase = ShownPhase::parse(name).ok_or_else(|| {
                format!("line {line}: until={name}: not one of free, contact, tracking, hold, retract, fault")
            })?;
            let mut timeout = Duration::from_secs_f64(DEFAULT_UNTIL_TIMEOUT_S);
            for w in words {
                match w.strip_prefix("timeout=") {
                    Some(v) => timeout = seconds(line, v)?,
                    None => return Err(format!("line {line}: {w:?}: expected timeout=SECONDS")),
                }
            }
            steps.push(Step::Until { phase, timeout });
        } else {
            steps.push(Step::Key(
                key_named(body).ok_or_else(|| format!("line {line}: {body:?} is not a key name"))?,
            ));
        }
    }
    Ok(steps)
}

/// What the runner wants done now.
#[derive(Debug, Clone, PartialEq)]
pub enum Poll {
    Press(KeyEvent),
    /// Nothing yet (waiting).
    Pending,
    /// Every step has run.
    Done,
    /// An `until=` did not see its phase in time.
    TimedOut(String),
}

#[derive(Debug, Clone)]
pub struct Runner {
    steps: Vec<Step>,
    next: usize,
    /// When the current wait or until began.
    since: Option<Instant>,
}

impl Runner {
    pub fn new(steps: Vec<Step>) -> Self {
        Runner {
            steps,
            next: 0,
            since: None,
        }
    }

    /// The next thing to do at `now`, with the phase the badge shows.
    pub fn poll(&mut self, now: Instant, phase: Option<ShownPhase>) -> Poll {
        let Some(step) = self.steps.get(self.next) else {
            return Poll::Done;
        };
        let since = *self.since.get_or_insert(now);
        let waited = now.saturating_duration_since(since);
        let poll = match step {
            Step::Key(k) => Poll::Press(*k),
            Step::Wait(d) if waited >= *d => Poll::Pending,
            Step::Wait(_) => return Poll::Pending,
            Step::Until { phase: want, .. } if phase == Some(*want) => Poll::Pending,
            Step::Until { phase: want, timeout } => {
                if waited >= *timeout {
                    Poll::TimedOut(format!(
                        "key script: until={} timed out after {:.0} s",
                        want.label().to_ascii_lowercase(),
                        timeout.as_secs_f64()
                    ))
                } else {
                    return Poll::Pending;
                }
            }
        };
        self.next += 1;
        self.since = None;
        poll
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_form() {
        let steps = parse(
            "# a comment\n\ns\nuntil=tracking timeout=30\nwait=0.5  # half a second\ntype=1.5\nspace\n#\nctrl-c\n",
        )
        .unwrap();
        let key = |c| Step::Key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
        assert_eq!(
            steps,
            vec![
                key('s'),
                Step::Until {
                    phase: ShownPhase::Tracking,
                    timeout: Duration::from_secs(30)
                },
                Step::Wait(Duration::from_millis(500)),
                key('1'),
                key('.'),
                key('5'),
                key(' '),
                key('#'),
                Step::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            ]
        );
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(
            parse("s\nbogus\n").unwrap_err(),
            "line 2: \"bogus\" is not a key name"
        );
        assert!(parse("wait=-1").unwrap_err().starts_with("line 1:"));
        assert!(parse("wait=nan").is_err());
        assert!(parse("until=approach").unwrap_err().contains("until=approach"));
        assert!(parse("until=hold soon").is_err());
    }

    #[test]
    fn runner_waits_and_times_out() {
        let t0 = Instant::now();
        let mut r = Runner::new(vec![
            Step::Wait(Duration::from_secs(1)),
            Step::Key(key_named("s").unwrap()),
            Step::Until {
                phase: ShownPhase::Tracking,
                timeout: Duration::from_secs(5),
            },
        ]);
        assert_eq!(r.poll(t0, None), Poll::Pending);
        assert_eq!(r.poll(t0 + Duration::from_millis(999), None), Poll::Pending);
        assert_eq!(r.poll(t0 + Duration::from_secs(1), None), Poll::Pending);
        assert_eq!(
            r.poll(t0 + Duration::from_secs(1), None),
            Poll::Press(key_named("s").unwrap())
        );
        let t1 = t0 + Duration::from_secs(2);
        assert_eq!(r.poll(t1, Some(ShownPhase::Contact)), Poll::Pending);
        assert!(matches!(
            r.poll(t1 + Duration::from_secs(5), Some(ShownPhase::Contact)),
            Poll::TimedOut(_)
        ));
        assert_eq!(r.poll(t1, None), Poll::Done);
        // An until that sees its phase moves on.
        let mut r = Runner::new(vec![Step::Until {
            phase: ShownPhase::Hold,
            timeout: Duration::from_secs(5),
        }]);
        assert_eq!(r.poll(t0, Some(ShownPhase::Hold)), Poll::Pending);
        assert_eq!(r.poll(t0, Some(ShownPhase::Hold)), Poll::Done);
    }
}

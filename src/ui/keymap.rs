//! Keys to actions, and the one table of keys that the footer and the help overlay show.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::action::Action;
use crate::cycle::ControllerKind;

/// Which keys are live: a form takes characters, a dialog takes yes or no.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Context {
    Main,
    Help,
    Form,
    Confirm,
}

/// One line of the help: the keys, what they do, and a short word for the footer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyHelp {
    pub keys: &'static str,
    pub what: &'static str,
    pub short: &'static str,
}

const fn k(keys: &'static str, short: &'static str, what: &'static str) -> KeyHelp {
    KeyHelp { keys, what, short }
}

/// Every key of the main screen, in the order of the footer (most urgent first).
pub const KEYS: [KeyHelp; 20] = [
    k("Space", "STOP", "E-stop: hold at once (any screen)"),
    k("s", "start", "start / approach the surface"),
    k("h", "hold", "hold the arm where it is"),
    k("r", "retract", "retract to the safe height"),
    k("1 2 3", "AC/AAC/SAAC", "controller AC, AAC, SAAC (bumpless)"),
    k("+ -", "f_d", "f_d up / down by one step"),
    k("f", "type f_d", "type a new f_d"),
    k("g", "gains", "gain editor"),
    k("t", "tare", "tare the force sensor (free space)"),
    k("c", "clear", "clear latched faults"),
    k("m", "mark", "mark an event in the log"),
    k("P", "pause path", "task: pause where it is / resume"),
    k("N", "skip", "task: skip to the next pass"),
    k("X", "abort", "task: abort (retracts)"),
    k("p", "pause", "pause / resume the charts"),
    k("z Z", "zoom", "time window shorter / longer"),
    k("?", "help", "this help"),
    k("q", "quit", "quit (asks in contact, retracts first)"),
    k("L", "review", "quit as q does, then review the logs"),
    k("Esc", "close", "close a form or this help"),
];

/// The action of a key press in a context; `None` for keys that do nothing there.
pub fn action(ctx: Context, key: KeyEvent) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    // The E-stop and Ctrl-C work everywhere (raw mode turns Ctrl-C into a key).
    if key.code == KeyCode::Char(' ') {
        return Some(Action::EStop);
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(key.code, KeyCode::Char('c') | KeyCode::Char('C')).then_some(Action::Quit);
    }
    match ctx {
        Context::Main => main_key(key.code),
        Context::Help => match key.code {
            KeyCode::Esc => Some(Action::ToggleHelp),
            code => main_key(code),
        },
        Context::Form => match key.code {
            KeyCode::Char(c) => Some(Action::Input(c)),
            KeyCode::Backspace => Some(Action::Backspace),
            KeyCode::Enter => Some(Action::Submit),
            KeyCode::Esc => Some(Action::Cancel),
            KeyCode::Up | KeyCode::BackTab => Some(Action::Up),
            KeyCode::Down | KeyCode::Tab => Some(Action::Down),
            _ => None,
        },
        Context::Confirm => match key.code {
            KeyCode::Char('y' | 'Y') | KeyCode::Enter => Some(Action::Submit),
            KeyCode::Char('n' | 'N') | KeyCode::Esc => Some(Action::Cancel),
            _ => None,
        },
    }
}

fn main_key(code: KeyCode) -> Option<Action> {
    let KeyCode::Char(c) = code else {
        return None;
    };
    Some(match c {
        's' => Action::Start,
        'h' => Action::Hold,
        'r' => Action::Retract,
        '1' => Action::Controller(ControllerKind::Ac),
        '2' => Action::Controller(ControllerKind::Aac),
        '3' => Action::Controller(ControllerKind::Saac),
        '+' | '=' => Action::ForceStep(1),
        '-' | '_' => Action::ForceStep(-1),
        'f' => Action::OpenForceEntry,
        'g' => Action::OpenGainEditor,
        't' => Action::Tare,
        'c' => Action::ClearFaults,
        'm' => Action::Mark,
        'P' => Action::TaskPauseResume,
        'N' => Action::TaskSkip,
        'X' => Action::TaskAbort,
        'p' => Action::TogglePause,
        'z' => Action::ZoomIn,
        'Z' => Action::ZoomOut,
        '?' => Action::ToggleHelp,
        'q' | 'Q' => Action::Quit,
        'L' => Action::QuitToReview,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    #[test]
    fn space_holds_from_every_context() {
        for ctx in [Context::Main, Context::Help, Context::Form, Context::Confirm] {
            assert_eq!(
                action(ctx, key(KeyCode::Char(' '))),
                Some(Action::EStop),
                "{ctx:?}"
            );
        }
    }

    #[test]
    fn a_form_takes_characters_not_commands() {
        assert_eq!(
            action(Context::Form, key(KeyCode::Char('1'))),
            Some(Action::Input('1'))
        );
        assert_eq!(
            action(Context::Form, key(KeyCode::Char('q'))),
            Some(Action::Input('q'))
        );
        assert_eq!(
            action(Context::Main, key(KeyCode::Char('1'))),
            Some(Action::Controller(ControllerKind::Ac))
        );
        assert_eq!(action(Context::Main, key(KeyCode::Char('q'))), Some(Action::Quit));
    }

    #[test]
    fn ctrl_c_quits_and_releases_do_nothing() {
        let c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(action(Context::Form, c), Some(Action::Quit));
        let mut r = key(KeyCode::Char('s'));
        r.kind = KeyEventKind::Release;
        assert_eq!(action(Context::Main, r), None);
    }

    #[test]
    fn the_table_names_every_main_key() {
        // Each single-character key of the main screen appears in the help table.
        let listed: String = KEYS.iter().map(|k| k.keys).collect::<Vec<_>>().join(" ");
        for c in "shr123+-fgtcmPNXpzZ?qL".chars() {
            assert!(main_key(KeyCode::Char(c)).is_some(), "{c}");
            assert!(
                listed.split(' ').any(|w| w == c.to_string()),
                "{c} not in the help"
            );
        }
    }
}

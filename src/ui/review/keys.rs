//! The review's keys: one table per screen, which the footer and the help show, and
//! the mapping from a key press to what it asks for.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::ui::keymap::KeyHelp;

/// What a key asks the review for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Act {
    Up,
    Down,
    /// ← →: a hundredth of the window (run view) or a tenth (compare).
    Left,
    Right,
    /// Shift-← →: one period.
    FineLeft,
    FineRight,
    PageUp,
    PageDown,
    Home,
    End,
    ZoomIn,
    ZoomOut,
    WholeRun,
    Focus,
    FocusBack,
    Enter,
    Mark,
    Compare,
    Sort,
    Reverse,
    Help,
    /// The run's task: its path map and passes.
    Task,
    Back,
    /// Ctrl-C: leave at once.
    Quit,
}

/// Which screen is up, for the keys that differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Screen {
    List,
    Run,
    Compare,
}

const fn k(keys: &'static str, short: &'static str, what: &'static str) -> KeyHelp {
    KeyHelp { keys, what, short }
}

pub const LIST_KEYS: [KeyHelp; 8] = [
    k("↑ ↓", "select", "select a log (PgUp PgDn Home End too)"),
    k("Enter", "open", "open the selected log"),
    k("c Space", "mark", "mark / unmark for compare (two at most)"),
    k("C", "compare", "compare the two marked runs or segments"),
    k(
        "s",
        "sort",
        "sort by the next column (start, profile, duration, MSE, faults)",
    ),
    k("r", "reverse", "reverse the order"),
    k("q", "quit", "quit"),
    k("?", "help", "this help"),
];

pub const RUN_KEYS: [KeyHelp; 11] = [
    k(
        "← →",
        "scrub",
        "cursor by 1 % of the window (Shift: by one period)",
    ),
    k("+ -", "zoom", "zoom in / out around the cursor"),
    k("Tab", "focus", "focus chart → events → segments"),
    k(
        "↑ ↓ Enter",
        "jump",
        "select an event or segment; Enter jumps to it",
    ),
    k("q Esc", "back", "back to the list"),
    k("PgUp PgDn", "page", "cursor and window by one window"),
    k("Home End", "ends", "cursor to the start / end of the run"),
    k("0", "whole", "the whole run"),
    k(
        "c Space",
        "mark",
        "mark the run (or the selected segment) for compare",
    ),
    k("C", "compare", "compare the two marks"),
    k("?", "help", "this help"),
];

/// The run view's task key, listed only for a run with a task (a plain run's screen
/// stays as it was).
pub const TASK_KEY: KeyHelp = k(
    "t",
    "task",
    "the task: path map and passes (↑ ↓ Enter a pass; t again: back)",
);

/// The run view's keys, with the task key after Tab for a run with a task.
pub fn run_table(task: bool) -> Vec<KeyHelp> {
    let mut t = RUN_KEYS.to_vec();
    if task {
        t.insert(3, TASK_KEY);
    }
    t
}

pub const COMPARE_KEYS: [KeyHelp; 5] = [
    k("← →", "pan", "pan by a tenth of the window"),
    k("+ -", "zoom", "zoom in / out around the middle"),
    k("0", "whole", "both traces whole"),
    k("?", "help", "this help"),
    k("q Esc", "back", "back"),
];

pub fn table(screen: Screen) -> &'static [KeyHelp] {
    match screen {
        Screen::List => &LIST_KEYS,
        Screen::Run => &RUN_KEYS,
        Screen::Compare => &COMPARE_KEYS,
    }
}

/// The action of a key; `None` for a key that does nothing in review.
pub fn action(key: KeyEvent) -> Option<Act> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let shift = key.modifiers.contains(KeyModifiers::SHIFT);
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(key.code, KeyCode::Char('c' | 'C')).then_some(Act::Quit);
    }
    Some(match key.code {
        KeyCode::Up => Act::Up,
        KeyCode::Down => Act::Down,
        KeyCode::Left if shift => Act::FineLeft,
        KeyCode::Right if shift => Act::FineRight,
        KeyCode::Left => Act::Left,
        KeyCode::Right => Act::Right,
        KeyCode::PageUp => Act::PageUp,
        KeyCode::PageDown => Act::PageDown,
        KeyCode::Home => Act::Home,
        KeyCode::End => Act::End,
        KeyCode::Tab => Act::Focus,
        KeyCode::BackTab => Act::FocusBack,
        KeyCode::Enter => Act::Enter,
        KeyCode::Esc | KeyCode::Backspace => Act::Back,
        KeyCode::Char(c) => match c {
            '+' | '=' => Act::ZoomIn,
            '-' | '_' => Act::ZoomOut,
            '0' => Act::WholeRun,
            'c' | ' ' => Act::Mark,
            'C' => Act::Compare,
            's' => Act::Sort,
            'r' => Act::Reverse,
            't' => Act::Task,
            '?' => Act::Help,
            'q' | 'Q' => Act::Back,
            _ => return None,
        },
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, m: KeyModifiers) -> Option<Act> {
        action(KeyEvent::new(code, m))
    }

    #[test]
    fn arrows_with_and_without_shift() {
        assert_eq!(key(KeyCode::Left, KeyModifiers::NONE), Some(Act::Left));
        assert_eq!(key(KeyCode::Left, KeyModifiers::SHIFT), Some(Act::FineLeft));
        assert_eq!(key(KeyCode::Right, KeyModifiers::SHIFT), Some(Act::FineRight));
        assert_eq!(key(KeyCode::Char('c'), KeyModifiers::CONTROL), Some(Act::Quit));
        assert_eq!(key(KeyCode::Char('c'), KeyModifiers::NONE), Some(Act::Mark));
        assert_eq!(key(KeyCode::Char('C'), KeyModifiers::SHIFT), Some(Act::Compare));
        assert_eq!(key(KeyCode::Char('x'), KeyModifiers::NONE), None);
    }

    #[test]
    fn the_task_key_only_for_a_task_run() {
        assert_eq!(run_table(false), RUN_KEYS.to_vec());
        let t = run_table(true);
        assert_eq!((t.len(), t[3].keys), (RUN_KEYS.len() + 1, "t"));
        assert_eq!(key(KeyCode::Char('t'), KeyModifiers::NONE), Some(Act::Task));
    }

    #[test]
    fn every_table_key_does_something() {
        let tables = [
            table(Screen::List).to_vec(),
            run_table(true),
            table(Screen::Compare).to_vec(),
        ];
        for (screen, t) in [Screen::List, Screen::Run, Screen::Compare].iter().zip(&tables) {
            for h in t {
                for word in h.keys.split(' ') {
                    let code = match word {
                        "↑" => KeyCode::Up,
                        "↓" => KeyCode::Down,
                        "←" => KeyCode::Left,
                        "→" => KeyCode::Right,
                        "PgUp" => KeyCode::PageUp,
                        "PgDn" => KeyCode::PageDown,
                        "Home" => KeyCode::Home,
                        "End" => KeyCode::End,
                        "Enter" => KeyCode::Enter,
                        "Tab" => KeyCode::Tab,
                        "Esc" => KeyCode::Esc,
                        "Space" => KeyCode::Char(' '),
                        w => KeyCode::Char(w.chars().next().unwrap()),
                    };
                    assert!(key(code, KeyModifiers::NONE).is_some(), "{screen:?}: {word}");
                }
            }
        }
    }
}

//! The review's keys: one table per screen, which the footer and the help show and
//! from which a key press is looked up.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use crate::ui::binding::{ch, key, lookup, row, row_also, shifted, Binding, Key};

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
    /// The view as an SVG next to the log.
    Export,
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

/// A row of the review's tables.
pub type KeyHelp = Binding<Act>;

// Rows that more than one screen shows.
const MARK: KeyHelp = row(
    "c Space",
    "mark",
    "mark / unmark for compare (two at most)",
    &[(ch('c'), Act::Mark), (ch(' '), Act::Mark)],
);
const COMPARE: KeyHelp = row(
    "C",
    "compare",
    "compare the two marked runs or segments",
    &[(ch('C'), Act::Compare)],
);
const HELP: KeyHelp = row("?", "help", "this help", &[(ch('?'), Act::Help)]);
const EXPORT: KeyHelp = row(
    "e",
    "export",
    "write this view as SVG next to the log (<log>-<t0>-<t1>.svg)",
    &[(ch('e'), Act::Export)],
);
const ZOOM: [(Key, Act); 2] = [(ch('+'), Act::ZoomIn), (ch('-'), Act::ZoomOut)];
/// `+` and `-` without Shift.
const ZOOM_TOO: [(Key, Act); 2] = [(ch('='), Act::ZoomIn), (ch('_'), Act::ZoomOut)];
const WHOLE: [(Key, Act); 1] = [(ch('0'), Act::WholeRun)];
const BACK: [(Key, Act); 2] = [(ch('q'), Act::Back), (key(KeyCode::Esc), Act::Back)];
const BACK_TOO: [(Key, Act); 2] = [(ch('Q'), Act::Back), (key(KeyCode::Backspace), Act::Back)];
const ARROWS: [(Key, Act); 2] = [(key(KeyCode::Left), Act::Left), (key(KeyCode::Right), Act::Right)];

pub const LIST_KEYS: [KeyHelp; 8] = [
    row_also(
        "↑ ↓",
        "select",
        "select a log (PgUp PgDn Home End too)",
        &[(key(KeyCode::Up), Act::Up), (key(KeyCode::Down), Act::Down)],
        &[
            (key(KeyCode::PageUp), Act::PageUp),
            (key(KeyCode::PageDown), Act::PageDown),
            (key(KeyCode::Home), Act::Home),
            (key(KeyCode::End), Act::End),
        ],
    ),
    row(
        "Enter",
        "open",
        "open the selected log",
        &[(key(KeyCode::Enter), Act::Enter)],
    ),
    MARK,
    COMPARE,
    row(
        "s",
        "sort",
        "sort by the next column (start, profile, duration, MSE, faults)",
        &[(ch('s'), Act::Sort)],
    ),
    row("r", "reverse", "reverse the order", &[(ch('r'), Act::Reverse)]),
    // Back from the list is leaving; Esc does it too, unlisted.
    row_also(
        "q",
        "quit",
        "quit",
        &[(ch('q'), Act::Back)],
        &[(key(KeyCode::Esc), Act::Back)],
    ),
    HELP,
];

pub const RUN_KEYS: [KeyHelp; 12] = [
    row_also(
        "← →",
        "scrub",
        "cursor by 1 % of the window (Shift: by one period)",
        &ARROWS,
        &[
            (shifted(KeyCode::Left), Act::FineLeft),
            (shifted(KeyCode::Right), Act::FineRight),
        ],
    ),
    row_also("+ -", "zoom", "zoom in / out around the cursor", &ZOOM, &ZOOM_TOO),
    row_also(
        "Tab",
        "focus",
        "focus chart → events → segments",
        &[(key(KeyCode::Tab), Act::Focus)],
        &[(key(KeyCode::BackTab), Act::FocusBack)],
    ),
    row(
        "↑ ↓ Enter",
        "jump",
        "select an event or segment; Enter jumps to it",
        &[
            (key(KeyCode::Up), Act::Up),
            (key(KeyCode::Down), Act::Down),
            (key(KeyCode::Enter), Act::Enter),
        ],
    ),
    row_also("q Esc", "back", "back to the list", &BACK, &BACK_TOO),
    row(
        "PgUp PgDn",
        "page",
        "cursor and window by one window",
        &[
            (key(KeyCode::PageUp), Act::PageUp),
            (key(KeyCode::PageDown), Act::PageDown),
        ],
    ),
    row(
        "Home End",
        "ends",
        "cursor to the start / end of the run",
        &[(key(KeyCode::Home), Act::Home), (key(KeyCode::End), Act::End)],
    ),
    row("0", "whole", "the whole run", &WHOLE),
    row(
        "c Space",
        "mark",
        "mark the run (or the selected segment) for compare",
        &[(ch('c'), Act::Mark), (ch(' '), Act::Mark)],
    ),
    row(
        "C",
        "compare",
        "compare the two marks",
        &[(ch('C'), Act::Compare)],
    ),
    EXPORT,
    HELP,
];

/// The run view's task key, listed only for a run with a task (a plain run's screen
/// stays as it was).
pub const TASK_KEY: KeyHelp = row(
    "t",
    "task",
    "the task: path map and passes (↑ ↓ Enter a pass; t again: back)",
    &[(ch('t'), Act::Task)],
);

/// The run view's keys, with the task key after Tab for a run with a task.
pub fn run_table(task: bool) -> Vec<KeyHelp> {
    let mut t = RUN_KEYS.to_vec();
    if task {
        t.insert(3, TASK_KEY);
    }
    t
}

pub const COMPARE_KEYS: [KeyHelp; 6] = [
    row("← →", "pan", "pan by a tenth of the window", &ARROWS),
    row_also("+ -", "zoom", "zoom in / out around the middle", &ZOOM, &ZOOM_TOO),
    row("0", "whole", "both traces whole", &WHOLE),
    EXPORT,
    HELP,
    row_also("q Esc", "back", "back", &BACK, &BACK_TOO),
];

pub fn table(screen: Screen) -> &'static [KeyHelp] {
    match screen {
        Screen::List => &LIST_KEYS,
        Screen::Run => &RUN_KEYS,
        Screen::Compare => &COMPARE_KEYS,
    }
}

/// Every row of every screen. A key asks for the same `Act` on every screen (the test
/// below holds them to it), and each screen's `act` reads it its own way; so a press is
/// looked up in all of them, as before the tables bound keys.
const ALL: [&[KeyHelp]; 4] = [&LIST_KEYS, &RUN_KEYS, &[TASK_KEY], &COMPARE_KEYS];

/// The action of a key; `None` for a key that does nothing in review.
pub fn action(key: KeyEvent) -> Option<Act> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(key.code, KeyCode::Char('c' | 'C')).then_some(Act::Quit);
    }
    lookup(&ALL, &key)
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

    #[test]
    fn a_key_asks_for_one_thing_on_every_screen_and_labels_name_their_keys() {
        let rows = || ALL.iter().flat_map(|t| t.iter());
        for row in rows() {
            assert_eq!(
                row.keys.replace(' ', ""),
                crate::ui::binding::label_of(row),
                "{}",
                row.keys
            );
            for (k, a) in row.bind.iter().chain(row.also) {
                for other in rows() {
                    for (k2, a2) in other.bind.iter().chain(other.also) {
                        assert!(
                            k != k2 || a == a2,
                            "{k:?}: {a:?} in {}, {a2:?} in {}",
                            row.keys,
                            other.keys
                        );
                    }
                }
            }
        }
    }
}

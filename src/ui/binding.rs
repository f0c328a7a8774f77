//! A row of a key table: the keys as the help and the key line print them, what they do,
//! and the presses behind them. Keys are dispatched by looking them up in the very rows
//! the help prints, so a key cannot do one thing and be described as another.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// A press: a key, with or without Shift. For characters Shift is part of the character
/// (`C`, `?`), so it is never asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    pub code: KeyCode,
    pub shift: bool,
}

pub const fn key(code: KeyCode) -> Key {
    Key { code, shift: false }
}

pub const fn ch(c: char) -> Key {
    key(KeyCode::Char(c))
}

pub const fn shifted(code: KeyCode) -> Key {
    Key { code, shift: true }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Binding<A: 'static> {
    /// As shown: the keys of `bind`, in order.
    pub keys: &'static str,
    /// What they do, for the help.
    pub what: &'static str,
    /// A word or two for the key line.
    pub short: &'static str,
    /// The keys the label names, and what each asks for.
    pub bind: &'static [(Key, A)],
    /// Keys that do the same and are not worth a place on screen (`=` for `+`, `Q`).
    pub also: &'static [(Key, A)],
}

/// A row whose keys all show.
pub const fn row<A>(
    keys: &'static str,
    short: &'static str,
    what: &'static str,
    bind: &'static [(Key, A)],
) -> Binding<A> {
    row_also(keys, short, what, bind, &[])
}

/// A row with keys that do the same unshown.
pub const fn row_also<A>(
    keys: &'static str,
    short: &'static str,
    what: &'static str,
    bind: &'static [(Key, A)],
    also: &'static [(Key, A)],
) -> Binding<A> {
    Binding {
        keys,
        what,
        short,
        bind,
        also,
    }
}

impl<A: Copy> Binding<A> {
    fn presses(&self) -> impl Iterator<Item = &(Key, A)> {
        self.bind.iter().chain(self.also)
    }
}

/// What `k` asks for in these tables (searched in order). A shifted non-character key
/// that has no binding of its own does what the plain key does.
pub fn lookup<A: Copy>(tables: &[&[Binding<A>]], k: &KeyEvent) -> Option<A> {
    let shift = k.modifiers.contains(KeyModifiers::SHIFT) && !matches!(k.code, KeyCode::Char(_));
    let presses = || tables.iter().flat_map(|t| t.iter()).flat_map(Binding::presses);
    presses()
        .find(|(p, _)| p.code == k.code && p.shift == shift)
        .or_else(|| presses().find(|(p, _)| p.code == k.code && !p.shift))
        .map(|&(_, a)| a)
}

/// The label a row's `bind` spells, spaces aside (tests check `keys` against it).
#[cfg(test)]
pub fn label_of<A>(b: &Binding<A>) -> String {
    let name = |k: &Key| match k.code {
        KeyCode::Char(' ') => "Space".to_string(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::Up => "↑".into(),
        KeyCode::Down => "↓".into(),
        KeyCode::Left => "←".into(),
        KeyCode::Right => "→".into(),
        KeyCode::PageUp => "PgUp".into(),
        KeyCode::PageDown => "PgDn".into(),
        code => format!("{code:?}"),
    };
    b.bind.iter().map(|(k, _)| name(k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROWS: [Binding<u8>; 2] = [
        Binding {
            keys: "← →",
            what: "",
            short: "",
            bind: &[(key(KeyCode::Left), 1), (key(KeyCode::Right), 2)],
            also: &[(shifted(KeyCode::Left), 3)],
        },
        Binding {
            keys: "c",
            what: "",
            short: "",
            bind: &[(ch('c'), 4)],
            also: &[(ch('C'), 5)],
        },
    ];

    #[test]
    fn shift_picks_its_own_binding_or_the_plain_one() {
        let press = |code, m| lookup(&[&ROWS], &KeyEvent::new(code, m));
        assert_eq!(press(KeyCode::Left, KeyModifiers::NONE), Some(1));
        assert_eq!(press(KeyCode::Left, KeyModifiers::SHIFT), Some(3));
        assert_eq!(press(KeyCode::Right, KeyModifiers::SHIFT), Some(2));
        assert_eq!(press(KeyCode::Char('C'), KeyModifiers::SHIFT), Some(5));
        assert_eq!(press(KeyCode::Up, KeyModifiers::NONE), None);
        assert_eq!(label_of(&ROWS[0]), "←→");
    }
}

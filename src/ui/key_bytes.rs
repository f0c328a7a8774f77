//! Key presses from the bytes a terminal in raw mode sends. The console reads its tty
//! itself (see `input`): the few keys it uses are printable characters, Enter, Esc, Tab,
//! Backspace, the arrows and Ctrl-C; anything else (mouse reports, function keys, Alt
//! combinations) is dropped.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

/// The keys in one read from the tty. A terminal sends an escape sequence in one write,
/// so a lone ESC at the end of a read is the Esc key.
pub fn parse(bytes: &[u8], out: &mut Vec<KeyEvent>) {
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        i += 1;
        match b {
            0x03 => out.push(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            b'\r' | b'\n' => out.push(key(KeyCode::Enter)),
            b'\t' => out.push(key(KeyCode::Tab)),
            0x7f | 0x08 => out.push(key(KeyCode::Backspace)),
            0x1b => match bytes.get(i) {
                None => out.push(key(KeyCode::Esc)),
                Some(b'[') => {
                    // CSI: parameter and intermediate bytes, then one final byte.
                    let start = i + 1;
                    let end = bytes[start..]
                        .iter()
                        .position(|c| (0x40..=0x7e).contains(c))
                        .map_or(bytes.len(), |p| start + p);
                    match bytes.get(end) {
                        Some(b'A') => out.push(key(KeyCode::Up)),
                        Some(b'B') => out.push(key(KeyCode::Down)),
                        Some(b'Z') => out.push(key(KeyCode::BackTab)),
                        _ => {}
                    }
                    i = end + 1;
                }
                Some(b'O') => {
                    match bytes.get(i + 1) {
                        Some(b'A') => out.push(key(KeyCode::Up)),
                        Some(b'B') => out.push(key(KeyCode::Down)),
                        _ => {}
                    }
                    i += 2;
                }
                // Alt + a key: not a key of the console; both bytes are dropped.
                Some(_) => i += 1,
            },
            0x00..=0x1f => {}
            _ => {
                // One UTF-8 character: its length from the lead byte.
                let len = match b {
                    0xc0..=0xdf => 2,
                    0xe0..=0xef => 3,
                    0xf0..=0xf7 => 4,
                    _ => 1,
                };
                let end = (i - 1 + len).min(bytes.len());
                if let Some(c) = std::str::from_utf8(&bytes[i - 1..end])
                    .ok()
                    .and_then(|s| s.chars().next())
                {
                    out.push(key(KeyCode::Char(c)));
                }
                i = end;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(b: &[u8]) -> Vec<KeyEvent> {
        let mut v = Vec::new();
        parse(b, &mut v);
        v
    }

    #[test]
    fn the_keys_of_the_console() {
        let ch = |c| key(KeyCode::Char(c));
        assert_eq!(
            keys(b"s 2+?q"),
            vec![ch('s'), ch(' '), ch('2'), ch('+'), ch('?'), ch('q')]
        );
        assert_eq!(
            keys(b"\r\x7f\t\x1b"),
            vec![
                key(KeyCode::Enter),
                key(KeyCode::Backspace),
                key(KeyCode::Tab),
                key(KeyCode::Esc)
            ]
        );
        assert_eq!(
            keys(b"\x1b[A\x1b[B\x1bOA\x1b[Z"),
            vec![
                key(KeyCode::Up),
                key(KeyCode::Down),
                key(KeyCode::Up),
                key(KeyCode::BackTab)
            ]
        );
        assert_eq!(
            keys(b"\x03"),
            vec![KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)]
        );
        assert_eq!(keys("é".as_bytes()), vec![ch('é')]);
    }

    #[test]
    fn what_is_not_a_key_is_dropped() {
        // F5, a mouse report, Alt-q, a bare control byte, a cut UTF-8 character.
        let ch = |c| key(KeyCode::Char(c));
        assert_eq!(keys(b"\x1b[15~\x1b[<0;10;5M\x1bq\x01s"), vec![ch('s')]);
        assert_eq!(keys(&[0xc3]), vec![]);
        assert_eq!(keys(b"\x1b["), vec![]);
        assert_eq!(keys(&[0xff, b'h']), vec![ch('h')]);
    }
}

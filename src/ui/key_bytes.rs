//! Key presses from the bytes a terminal in raw mode sends. The console and the review
//! read their tty themselves (see `input`): the keys they use are printable characters,
//! Enter, Esc, Tab, Backspace, the arrows (with Shift), Home, End, PgUp, PgDn and
//! Ctrl-C; anything else (mouse reports, function keys, Alt combinations) is dropped.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

/// The cursor keys by their final byte (`ESC [ A`, `ESC O A`, …).
fn cursor_key(f: u8) -> Option<KeyCode> {
    Some(match f {
        b'A' => KeyCode::Up,
        b'B' => KeyCode::Down,
        b'C' => KeyCode::Right,
        b'D' => KeyCode::Left,
        b'H' => KeyCode::Home,
        b'F' => KeyCode::End,
        _ => return None,
    })
}

/// A CSI sequence: `params` (`1;2`: the key's number, then 1 + the modifier bits) and
/// its final byte.
fn csi(params: &[u8], f: u8) -> Option<KeyEvent> {
    let params = std::str::from_utf8(params).ok()?;
    let mut p = params.split(';').map(|n| n.parse::<u8>().ok());
    let number = p.next().flatten();
    let bits = p.next().flatten().map_or(0, |m| m.saturating_sub(1));
    let code = match f {
        b'Z' => KeyCode::BackTab,
        b'~' => match number? {
            1 | 7 => KeyCode::Home,
            4 | 8 => KeyCode::End,
            5 => KeyCode::PageUp,
            6 => KeyCode::PageDown,
            _ => return None,
        },
        f => cursor_key(f)?,
    };
    let mut m = KeyModifiers::NONE;
    for (bit, modifier) in [
        (1, KeyModifiers::SHIFT),
        (2, KeyModifiers::ALT),
        (4, KeyModifiers::CONTROL),
    ] {
        if bits & bit != 0 {
            m |= modifier;
        }
    }
    Some(KeyEvent::new(code, m))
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
                    if let Some(k) = bytes.get(end).and_then(|&f| csi(&bytes[start..end], f)) {
                        out.push(k);
                    }
                    i = end + 1;
                }
                Some(b'O') => {
                    // SS3: the cursor keys of a terminal in application mode.
                    if let Some(code) = bytes.get(i + 1).and_then(|&f| cursor_key(f)) {
                        out.push(key(code));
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
    fn the_keys_of_the_review() {
        use KeyCode::{End, Home, Left, PageDown, PageUp, Right};
        let got = keys(b"\x1b[C\x1bOD\x1b[H\x1b[4~\x1bOF\x1b[5~\x1b[6~");
        let want: Vec<KeyEvent> = [Right, Left, Home, End, End, PageUp, PageDown].map(key).into();
        assert_eq!(got, want);
        // Shift (modifier 2 = 1 + 1) with an arrow: one period at a time.
        assert_eq!(keys(b"\x1b[1;2D"), vec![KeyEvent::new(Left, KeyModifiers::SHIFT)]);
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

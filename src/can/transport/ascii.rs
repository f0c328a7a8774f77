//! The socketcand text protocol (github.com/linux-can/socketcand, doc/protocol.md) in
//! raw mode, pure: messages are `< ... >`; the server greets `< hi >`, the client opens a
//! bus (`< open can0 >`, `< ok >`) and switches to raw mode (`< rawmode >`, `< ok >`); then
//! the client sends `< send ID DLC B0 B1 … >` and the server forwards bus traffic as
//! `< frame ID SECONDS.MICROS HEXDATA >` and errors as `< error CLASS … >`.
//! Ids of 3 hex digits are standard, of 8 extended (not ours).

use crate::can_frame::CanFrame;

/// One parsed message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Msg {
    Hi,
    Ok,
    Open,
    Rawmode,
    /// Server to client: a frame from the bus.
    Frame(CanFrame),
    /// Client to server: a frame to put on the bus.
    Send(CanFrame),
    Error {
        class: u32,
    },
    /// A frame with an extended id.
    Extended,
    /// A message this side has no use for (`echo`, `< error >` of a command, …).
    Other,
    /// Text that is no valid message.
    Malformed,
}

/// Longest message kept; a frame is under 60 bytes.
const MAX_MESSAGE: usize = 256;
const BUFFER: usize = 8192;

/// Bytes from the stream, cut into messages. Fixed-size: nothing allocates per message.
pub struct MessageBuffer {
    buf: Box<[u8; BUFFER]>,
    start: usize,
    end: usize,
}

impl Default for MessageBuffer {
    fn default() -> Self {
        MessageBuffer {
            buf: Box::new([0; BUFFER]),
            start: 0,
            end: 0,
        }
    }
}

impl MessageBuffer {
    /// Room to read into (compacts first).
    pub fn spare(&mut self) -> &mut [u8] {
        if self.start > 0 {
            self.buf.copy_within(self.start..self.end, 0);
            self.end -= self.start;
            self.start = 0;
        }
        &mut self.buf[self.end..]
    }

    /// `n` bytes were read into `spare()`.
    pub fn filled(&mut self, n: usize) {
        self.end = (self.end + n).min(BUFFER);
    }

    /// The next complete message, if one is buffered.
    pub fn next_message(&mut self) -> Option<Msg> {
        let pending = &self.buf[self.start..self.end];
        let Some(open) = pending.iter().position(|&b| b == b'<') else {
            // Nothing but noise between messages: drop it.
            let noise = !pending.iter().all(u8::is_ascii_whitespace);
            self.start = self.end;
            return noise.then_some(Msg::Malformed);
        };
        if open > 0 && !pending[..open].iter().all(u8::is_ascii_whitespace) {
            self.start += open;
            return Some(Msg::Malformed);
        }
        let body = &pending[open + 1..];
        match body.iter().position(|&b| b == b'>') {
            Some(close) => {
                let msg = parse(&body[..close]);
                self.start += open + 1 + close + 1;
                Some(msg)
            }
            None if body.len() > MAX_MESSAGE || self.end - self.start >= BUFFER => {
                // A message that never ends: give it up.
                self.start = self.end;
                Some(Msg::Malformed)
            }
            None => None,
        }
    }
}

fn hex_u32(s: &str) -> Option<u32> {
    (!s.is_empty() && s.len() <= 8)
        .then(|| u32::from_str_radix(s, 16).ok())
        .flatten()
}

/// An id token: standard (3 digits) as `Some(Ok)`, extended (8) as `Some(Err)`.
fn id(token: &str) -> Option<Result<u16, ()>> {
    match token.len() {
        3 => hex_u32(token).and_then(|v| u16::try_from(v).ok()).map(Ok),
        8 => hex_u32(token).map(|_| Err(())),
        _ => None,
    }
}

fn parse(body: &[u8]) -> Msg {
    let Ok(text) = std::str::from_utf8(body) else {
        return Msg::Malformed;
    };
    let mut t = text.split_ascii_whitespace();
    match t.next() {
        Some("hi") => Msg::Hi,
        Some("ok") => Msg::Ok,
        Some("open") => Msg::Open,
        Some("rawmode") => Msg::Rawmode,
        Some("frame") => parse_frame(t).unwrap_or(Msg::Malformed),
        Some("send") => parse_send(t).unwrap_or(Msg::Malformed),
        Some("error") => match t.next().and_then(hex_u32) {
            Some(class) => Msg::Error {
                class: class & 0x1FFF_FFFF,
            },
            None => Msg::Other,
        },
        _ => Msg::Other,
    }
}

fn parse_frame<'a>(mut t: impl Iterator<Item = &'a str>) -> Option<Msg> {
    let id = id(t.next()?)?;
    let _time = t.next()?;
    // The data is one hex string; tolerate it split in bytes.
    let mut data = [0u8; 8];
    let mut n = 0;
    for tok in t {
        if tok.len() % 2 != 0 {
            return None;
        }
        for pair in tok.as_bytes().chunks(2) {
            let s = std::str::from_utf8(pair).ok()?;
            *data.get_mut(n)? = u8::from_str_radix(s, 16).ok()?;
            n += 1;
        }
    }
    match id {
        Ok(id) => CanFrame::new(id, &data[..n]).ok().map(Msg::Frame),
        Err(()) => Some(Msg::Extended),
    }
}

fn parse_send<'a>(mut t: impl Iterator<Item = &'a str>) -> Option<Msg> {
    let id = id(t.next()?)?;
    let dlc = usize::try_from(hex_u32(t.next()?)?).ok()?;
    let mut data = [0u8; 8];
    let mut n = 0;
    for tok in t {
        if tok.len() > 2 {
            return None;
        }
        *data.get_mut(n)? = u8::from_str_radix(tok, 16).ok()?;
        n += 1;
    }
    if n != dlc {
        return None;
    }
    match id {
        Ok(id) => CanFrame::new(id, &data[..n]).ok().map(Msg::Send),
        Err(()) => Some(Msg::Extended),
    }
}

/// A fixed buffer that `write!` fills, for formatting without allocation.
pub struct Line {
    buf: [u8; 96],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Line { buf: [0; 96], len: 0 }
    }
}

impl Line {
    pub fn as_bytes(&self) -> &[u8] {
        &self.buf[..self.len]
    }
}

impl std::fmt::Write for Line {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let b = s.as_bytes();
        let room = self.buf.len() - self.len;
        if b.len() > room {
            return Err(std::fmt::Error);
        }
        self.buf[self.len..self.len + b.len()].copy_from_slice(b);
        self.len += b.len();
        Ok(())
    }
}

/// `< send ID DLC B0 … >`, as python-can's socketcand client writes it.
pub fn send_line(f: &CanFrame) -> Line {
    use std::fmt::Write;
    let mut l = Line::default();
    // A frame is at most 8 bytes: the line always fits.
    let _ = write!(l, "< send {:03X} {}", f.id(), f.dlc());
    for b in f.data() {
        let _ = write!(l, " {b:02x}");
    }
    let _ = write!(l, " >");
    l
}

/// `< frame ID SECONDS.MICROS HEX >`, as socketcand forwards a frame.
pub fn frame_line(f: &CanFrame, t_us: u64) -> Line {
    use std::fmt::Write;
    let mut l = Line::default();
    let _ = write!(
        l,
        "< frame {:03X} {}.{:06} ",
        f.id(),
        t_us / 1_000_000,
        t_us % 1_000_000
    );
    for b in f.data() {
        let _ = write!(l, "{b:02X}");
    }
    let _ = write!(l, " >");
    l
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(b: &mut MessageBuffer, s: &str) {
        let room = b.spare();
        room[..s.len()].copy_from_slice(s.as_bytes());
        b.filled(s.len());
    }

    fn all(b: &mut MessageBuffer) -> Vec<Msg> {
        std::iter::from_fn(|| b.next_message()).collect()
    }

    #[test]
    fn the_handshake_and_frames_parse() {
        let mut b = MessageBuffer::default();
        feed(
            &mut b,
            "< hi >< ok >\n< frame 181 23.424242 4E61BC00010011 >< frame 080 1.0 >",
        );
        let f = CanFrame::new(0x181, &[0x4e, 0x61, 0xbc, 0, 1, 0, 0x11]).unwrap();
        let sync = CanFrame::new(0x080, &[]).unwrap();
        assert_eq!(
            all(&mut b),
            vec![Msg::Hi, Msg::Ok, Msg::Frame(f), Msg::Frame(sync)]
        );
    }

    #[test]
    fn python_cans_send_lines_parse() {
        // python-can: f"< send {id:03X} {dlc:X} {' '.join(f'{x:x}' for x in data)} >"
        let mut b = MessageBuffer::default();
        feed(
            &mut b,
            "< send 080 1 1 >< send 201 4 c0 b4 b3 ff >< send 080 0  >",
        );
        let got = all(&mut b);
        assert_eq!(got[0], Msg::Send(CanFrame::new(0x80, &[1]).unwrap()));
        assert_eq!(
            got[1],
            Msg::Send(CanFrame::new(0x201, &[0xc0, 0xb4, 0xb3, 0xff]).unwrap())
        );
        assert_eq!(got[2], Msg::Send(CanFrame::new(0x80, &[]).unwrap()));
    }

    #[test]
    fn lines_round_trip() {
        let f = CanFrame::new(0x290, &[0xb8, 0x17, 0xfe, 0xa8, 0x61, 0x00, 0x01, 0xf0]).unwrap();
        let mut b = MessageBuffer::default();
        let s = send_line(&f);
        let fr = frame_line(&f, 12_000_345);
        assert_eq!(
            std::str::from_utf8(fr.as_bytes()).unwrap(),
            "< frame 290 12.000345 B817FEA8610001F0 >"
        );
        feed(&mut b, std::str::from_utf8(s.as_bytes()).unwrap());
        feed(&mut b, std::str::from_utf8(fr.as_bytes()).unwrap());
        assert_eq!(all(&mut b), vec![Msg::Send(f), Msg::Frame(f)]);
    }

    #[test]
    fn bad_text_is_malformed_not_a_panic() {
        let mut b = MessageBuffer::default();
        feed(
            &mut b,
            "junk< frame 1X1 1.0 00 >< send 181 3 1 2 >< send 181 9 1 2 3 4 5 6 7 8 9 >< frame 181 1.0 123 >",
        );
        let got = all(&mut b);
        assert_eq!(got, vec![Msg::Malformed; 5]);
        feed(&mut b, "< frame 12345678 1.0 00 >< error 00000040 1.0 >< echo >");
        assert_eq!(
            all(&mut b),
            vec![Msg::Extended, Msg::Error { class: 0x40 }, Msg::Other]
        );
        // An unterminated message waits for the rest, and a runaway one is dropped.
        feed(&mut b, "< frame 181 1.0 ");
        assert_eq!(b.next_message(), None);
        feed(&mut b, &"0".repeat(300));
        assert_eq!(b.next_message(), Some(Msg::Malformed));
    }
}

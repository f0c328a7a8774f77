//! Keys from the terminal (the console's and the review's, see `terminal::Session`), on a
//! thread of their own that reads the tty itself: crossterm's
//! reader loops forever on a hung-up tty (end of file is no event to it), and loses a
//! key that comes with a resize. Here a hang-up, an end of file or a read error ends the
//! thread with `Gone`, and the UI thread goes on to end the run in order. A resize needs
//! no event: the terminal is measured at every frame.
//!
//! The E-stop (Space) and Ctrl-C also push Hold straight to the control thread, on a ring
//! of their own, before the key goes to the UI: a UI stuck in a write to a terminal that
//! does not drain (slow ssh, XOFF, a paused pane) cannot delay the hold.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::key_bytes;
use crate::control::CoreCommand;
use crate::engine::Command;

enum Input {
    /// A key; `held` when this thread already pushed its Hold on the E-stop ring, so the
    /// UI sends none.
    Key { key: KeyEvent, held: bool },
    /// The terminal hung up or failed.
    Gone(String),
}

/// How often the thread looks at its stop flag, ms.
const POLL_MS: i32 = 100;

/// The reader thread; it ends when dropped or when the terminal goes away.
pub struct Reader {
    rx: mpsc::Receiver<Input>,
    stop: Arc<AtomicBool>,
}

impl Reader {
    /// Waits up to `timeout` for a key, then hands `each` every key queued with it, so
    /// that a burst of keys is one frame's work, not a frame each. Whether any came; an
    /// error once the terminal is gone.
    pub fn take(&self, timeout: Duration, mut each: impl FnMut(KeyEvent, bool)) -> std::io::Result<bool> {
        let first = match self.rx.recv_timeout(timeout) {
            Ok(first) => first,
            Err(mpsc::RecvTimeoutError::Timeout) => return Ok(false),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(std::io::Error::other("the key reader ended"));
            }
        };
        for i in std::iter::once(first).chain(self.rx.try_iter()) {
            match i {
                Input::Key { key, held } => each(key, held),
                Input::Gone(why) => return Err(std::io::Error::other(why)),
            }
        }
        Ok(true)
    }
}

impl Drop for Reader {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

enum Ready {
    Readable,
    Timeout,
    HungUp,
}

/// The tty: stdin when it is one, else /dev/tty.
fn open_tty() -> std::io::Result<(libc::c_int, Option<std::fs::File>)> {
    // SAFETY: isatty only inspects the descriptor.
    if unsafe { libc::isatty(0) } == 1 {
        return Ok((0, None));
    }
    let f = std::fs::File::open("/dev/tty")?;
    Ok((std::os::fd::AsRawFd::as_raw_fd(&f), Some(f)))
}

fn wait(fd: libc::c_int, timeout_ms: i32) -> Ready {
    let mut p = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd on the stack for the duration of the call.
    let rc = unsafe { libc::poll(&mut p, 1, timeout_ms) };
    if rc < 0 {
        // EINTR (a signal): look again.
        return Ready::Timeout;
    }
    if p.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
        Ready::HungUp
    } else if p.revents & libc::POLLIN != 0 {
        Ready::Readable
    } else {
        Ready::Timeout
    }
}

/// Space, and Ctrl-C (raw mode makes it a key): they hold at once, whatever the UI does.
pub fn holds(k: &KeyEvent) -> bool {
    match k.code {
        // Any modifiers, as in the keymap.
        KeyCode::Char(' ') => true,
        KeyCode::Char('c' | 'C') => k.modifiers.contains(KeyModifiers::CONTROL),
        _ => false,
    }
}

/// Starts the reader; `estop` is the E-stop ring to the control thread (none: the UI
/// sends every Hold itself).
pub fn spawn(mut estop: Option<rtrb::Producer<Command>>) -> std::io::Result<Reader> {
    let (tx, rx) = mpsc::channel();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let (fd, file) = open_tty()?;
    std::thread::Builder::new()
        .name("saac-keys".into())
        .spawn(move || {
            let _keep_open = file;
            let mut buf = [0u8; 256];
            let mut keys = Vec::new();
            while !flag.load(Ordering::SeqCst) {
                match wait(fd, POLL_MS) {
                    Ready::Timeout => continue,
                    Ready::HungUp => {
                        let _ = tx.send(Input::Gone("the terminal hung up".into()));
                        return;
                    }
                    Ready::Readable => {}
                }
                // SAFETY: reads into a buffer we own, at most its length.
                let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
                if n == 0 {
                    let _ = tx.send(Input::Gone("the terminal closed".into()));
                    return;
                }
                if n < 0 {
                    let e = std::io::Error::last_os_error();
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::Interrupted | std::io::ErrorKind::WouldBlock
                    ) {
                        continue;
                    }
                    let _ = tx.send(Input::Gone(format!("cannot read the terminal: {e}")));
                    return;
                }
                keys.clear();
                key_bytes::parse(&buf[..n as usize], &mut keys);
                for k in keys.drain(..) {
                    // A full ring (a loop that does not drain it) leaves the Hold to the UI.
                    // Before the engine starts the Hold waits there for its first period.
                    let held = holds(&k)
                        && estop
                            .as_mut()
                            .is_some_and(|r| r.push(Command::Core(CoreCommand::Hold)).is_ok());
                    if tx.send(Input::Key { key: k, held }).is_err() {
                        return;
                    }
                }
            }
        })?;
    Ok(Reader { rx, stop })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn space_and_ctrl_c_hold_other_keys_do_not() {
        let key = |c, m| KeyEvent::new(KeyCode::Char(c), m);
        assert!(holds(&key(' ', KeyModifiers::NONE)));
        assert!(holds(&key('c', KeyModifiers::CONTROL)));
        assert!(!holds(&key('c', KeyModifiers::NONE)));
        assert!(!holds(&key('h', KeyModifiers::NONE)));
        assert!(!holds(&KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE)));
    }
}

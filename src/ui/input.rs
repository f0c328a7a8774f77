//! Keys from the terminal, read on a thread of their own. Before each read the tty is
//! polled here: on a hung-up tty crossterm's reader loops forever on end-of-file, so a
//! hang-up must be seen first. Should a hang-up still slip in between, only this thread
//! is caught and the UI thread goes on to end the run in order.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use crossterm::event::{self, Event, KeyEvent};

pub enum Input {
    Key(KeyEvent),
    Resize,
    /// The terminal hung up or failed.
    Gone(String),
}

/// How often the thread looks at its stop flag.
const POLL_MS: i32 = 100;

/// The reader thread; it ends when `stop` is set or the terminal goes away.
pub struct Reader {
    pub rx: mpsc::Receiver<Input>,
    stop: Arc<AtomicBool>,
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

/// The tty crossterm reads: stdin when it is a terminal, else /dev/tty (opened here only
/// to be polled).
fn tty_fd() -> std::io::Result<(libc::c_int, Option<std::fs::File>)> {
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
    // SAFETY: one valid pollfd, on the stack, for the duration of the call.
    let rc = unsafe { libc::poll(&mut p, 1, timeout_ms) };
    if rc < 0 {
        // EINTR (a signal) is a timeout: look again.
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

pub fn spawn() -> std::io::Result<Reader> {
    let (tx, rx) = mpsc::channel();
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let (fd, file) = tty_fd()?;
    std::thread::Builder::new()
        .name("saac-keys".into())
        .spawn(move || {
            let _keep_open = file;
            while !flag.load(Ordering::SeqCst) {
                match wait(fd, POLL_MS) {
                    Ready::Timeout => continue,
                    Ready::HungUp => {
                        let _ = tx.send(Input::Gone("the terminal hung up".into()));
                        return;
                    }
                    Ready::Readable => {}
                }
                // Everything queued now, without blocking.
                loop {
                    match event::poll(Duration::ZERO).and_then(|ready| ready.then(event::read).transpose()) {
                        Ok(None) => break,
                        Ok(Some(Event::Key(k))) => {
                            if tx.send(Input::Key(k)).is_err() {
                                return;
                            }
                        }
                        Ok(Some(Event::Resize(..))) => {
                            let _ = tx.send(Input::Resize);
                        }
                        Ok(Some(_)) => {}
                        Err(e) => {
                            let _ = tx.send(Input::Gone(format!("cannot read the terminal: {e}")));
                            return;
                        }
                    }
                }
            }
        })?;
    Ok(Reader { rx, stop })
}

//! The terminal while the console or the review has it: raw mode, the alternate screen
//! and the key reader (`input`), given back on every way out (a normal exit, an error, a
//! panic of the UI thread, a hung-up terminal).

use std::io::{self, Stdout};
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;
use std::thread::ThreadId;

use crossterm::cursor::{Hide, Show};
use crossterm::execute;
use crossterm::terminal::{disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen};
use ratatui::backend::CrosstermBackend;
use ratatui::Terminal;

use super::input::{self, Reader};
use crate::engine::Command;

pub type Tty = Terminal<CrosstermBackend<Stdout>>;

/// The terminal, entered, with its key reader; dropping it leaves the terminal.
pub struct Session {
    // Fields drop in this order: the reader is told to stop, then the terminal is left.
    keys: Reader,
    term: Entered,
}

impl Session {
    /// Raw mode, the alternate screen and the key reader; the panic hook first, so that a
    /// panic of this thread from here on restores the terminal before its message.
    /// `estop`: the E-stop ring the reader pushes Holds on (the console's; see `input`).
    pub fn enter(estop: Option<rtrb::Producer<Command>>) -> io::Result<Session> {
        install_panic_hook();
        let term = Entered(ManuallyDrop::new(enter()?));
        let keys = input::spawn(estop)?;
        Ok(Session { keys, term })
    }

    /// What a screen's loop needs: the terminal to draw on and the keys.
    pub fn parts(&mut self) -> (&mut Tty, &Reader) {
        (&mut self.term.0, &self.keys)
    }
}

/// The entered terminal; dropping it restores the terminal and lets go of it. ratatui's
/// `Terminal` shows the cursor on drop and `eprintln!`s if it cannot, which panics when
/// stderr is gone too (after SIGHUP): so a terminal whose cursor cannot be shown is
/// forgotten, not dropped.
struct Entered(ManuallyDrop<Tty>);

impl Drop for Entered {
    fn drop(&mut self) {
        let shown = self.0.show_cursor().is_ok();
        restore();
        if shown {
            // SAFETY: the terminal is dropped here, once; nothing uses it after.
            unsafe { ManuallyDrop::drop(&mut self.0) };
        }
    }
}

/// Whether the terminal is in the console's state and needs restoring.
static ENTERED: AtomicBool = AtomicBool::new(false);
/// The thread that draws: only its panic leaves the terminal (another thread's panic
/// ends the run, and the UI then leaves in order).
static UI_THREAD: OnceLock<ThreadId> = OnceLock::new();

/// Put the terminal back. Safe to call at any time, any number of times; errors are
/// ignored (after SIGHUP there is no terminal to put back).
fn restore() {
    if ENTERED.swap(false, Ordering::SeqCst) {
        let _ = disable_raw_mode();
        let _ = execute!(io::stdout(), LeaveAlternateScreen, Show);
    }
}

/// A panic hook that restores the terminal before the message is printed, so that the
/// message is readable and the shell usable. Installed before raw mode is entered.
fn install_panic_hook() {
    let _ = UI_THREAD.set(std::thread::current().id());
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if UI_THREAD.get() == Some(&std::thread::current().id()) {
            restore();
        }
        previous(info);
    }));
}

/// Raw mode, the alternate screen, no cursor.
fn enter() -> io::Result<Tty> {
    enable_raw_mode()?;
    ENTERED.store(true, Ordering::SeqCst);
    let mut out = io::stdout();
    if let Err(e) = execute!(out, EnterAlternateScreen, Hide) {
        restore();
        return Err(e);
    }
    Terminal::new(CrosstermBackend::new(out)).inspect_err(|_| restore())
}

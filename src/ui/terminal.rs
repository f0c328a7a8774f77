//! Entering and leaving the terminal: raw mode and the alternate screen, restored on
//! every way out (a normal exit, an error, a panic of the UI thread).

use std::io::{self, Stdout};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;
use std::thread::ThreadId;

use crossterm::cursor::{Hide, Show};
use crossterm::execute;
use crossterm::terminal::{disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen};
use ratatui::backend::CrosstermBackend;
use ratatui::Terminal;

/// Whether the terminal is in the console's state and needs restoring.
static ENTERED: AtomicBool = AtomicBool::new(false);
/// The thread that draws: only its panic leaves the terminal (another thread's panic
/// ends the run, and the UI then leaves in order).
static UI_THREAD: OnceLock<ThreadId> = OnceLock::new();

/// Put the terminal back. Safe to call at any time, any number of times; errors are
/// ignored (after SIGHUP there is no terminal to put back).
pub fn restore() {
    if ENTERED.swap(false, Ordering::SeqCst) {
        let _ = disable_raw_mode();
        let _ = execute!(io::stdout(), LeaveAlternateScreen, Show);
    }
}

/// Restore the terminal and let go of it. ratatui's `Terminal` shows the cursor on drop
/// and `eprintln!`s if it cannot, which panics when stderr is gone too (after SIGHUP): so
/// a terminal whose cursor cannot be shown is forgotten, not dropped.
pub fn leave<B: ratatui::backend::Backend>(mut t: Terminal<B>) {
    let shown = t.show_cursor().is_ok();
    restore();
    if shown {
        drop(t);
    } else {
        std::mem::forget(t);
    }
}

/// A panic hook that restores the terminal before the message is printed, so that the
/// message is readable and the shell usable. Installed before raw mode is entered.
pub fn install_panic_hook() {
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
pub fn enter() -> io::Result<Terminal<CrosstermBackend<Stdout>>> {
    enable_raw_mode()?;
    ENTERED.store(true, Ordering::SeqCst);
    let mut out = io::stdout();
    if let Err(e) = execute!(out, EnterAlternateScreen, Hide) {
        restore();
        return Err(e);
    }
    Terminal::new(CrosstermBackend::new(out)).inspect_err(|_| restore())
}

//! `saac review`: the review on the terminal (or off-screen for a key script), until
//! the operator quits. Loads run on their own threads; the loop takes in what they have
//! read, draws at most about 30 times a second while a log loads and otherwise only when
//! a key changed something, and restores the terminal on every way out.

use std::io;
use std::path::Path;
use std::time::{Duration, Instant};

use ratatui::backend::{Backend, TestBackend};
use ratatui::Terminal;

use super::Review;
use crate::review::catalog::{self, Status};
use crate::ui::console::screen_text;
use crate::ui::input::Reader;
use crate::ui::script::{Poll, Runner, Step};
use crate::ui::terminal;

/// About 30 frames a second while something loads.
const FRAME: Duration = Duration::from_millis(33);

pub struct ReviewOptions {
    /// A key script (already parsed): each key waits for the loads before it.
    pub script: Option<Vec<Step>>,
    /// Draw off-screen at this size and return the last frame.
    pub offscreen: Option<(u16, u16)>,
}

/// The review for a folder or a file; a file that cannot be opened at all (not there,
/// empty, not MCAP, not a saac log) is one line, and no screen.
pub fn open(path: &Path) -> Result<Review, String> {
    let meta = std::fs::metadata(path).map_err(|e| {
        if path == Path::new("logs") && e.kind() == io::ErrorKind::NotFound {
            "no logs/ folder here: runs write their logs there (or give a folder or a log)".to_string()
        } else {
            format!("{}: {e}", path.display())
        }
    })?;
    if meta.is_dir() {
        return Review::open_dir(path).map_err(|e| format!("{}: {e}", path.display()));
    }
    if let Status::Unreadable(why) = catalog::entry(path).status {
        return Err(format!("{}: {why}", path.display()));
    }
    Review::open_file(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the review until it quits. Returns the last frame of an off-screen run.
pub fn run(review: &mut Review, opts: &ReviewOptions) -> Result<Option<String>, String> {
    let mut script = opts.script.clone().map(Runner::new);
    match opts.offscreen {
        Some((w, h)) => {
            let mut t =
                Terminal::new(TestBackend::new(w, h)).map_err(|e| format!("off-screen terminal: {e}"))?;
            let outcome = drive(review, &mut t, None, &mut script);
            outcome.map(|()| Some(screen_text(t.backend())))
        }
        None => {
            let mut tty =
                terminal::Session::enter(None).map_err(|e| format!("cannot set up the terminal: {e}"))?;
            let (t, keys) = tty.parts();
            let outcome = drive(review, t, Some(keys), &mut script);
            drop(tty);
            outcome.map(|()| None)
        }
    }
}

/// The loop, caught: a panic in it is a message, after the terminal is restored.
fn drive<B: Backend>(
    review: &mut Review,
    t: &mut Terminal<B>,
    keys: Option<&Reader>,
    script: &mut Option<Runner>,
) -> Result<(), String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| ui_loop(review, t, keys, script))) {
        Ok(r) => r,
        Err(p) => Err(format!(
            "the review panicked: {}",
            crate::panic_message::of(&*p).unwrap_or_default()
        )),
    }
}

fn ui_loop<B: Backend>(
    review: &mut Review,
    t: &mut Terminal<B>,
    keys: Option<&Reader>,
    script: &mut Option<Runner>,
) -> Result<(), String> {
    let term = |e: io::Error| format!("terminal: {e}");
    let input = keys.is_some();
    let mut dirty = true;
    let mut next_frame = Instant::now();
    let mut size = t.size().map_err(term)?;
    loop {
        let loading = review.is_loading();
        review.tick();
        let now = Instant::now();
        if dirty || (loading && now >= next_frame) {
            t.draw(|f| f.render_widget(&*review, f.area())).map_err(term)?;
            dirty = false;
            next_frame = now + FRAME;
        }
        // A signal (SIGHUP of a closed terminal when the console installed the handlers).
        if review.wants_quit() || crate::engine::signals::requested().is_some() {
            return Ok(());
        }
        if let Some(keys) = keys {
            let wait = if loading {
                FRAME
            } else {
                Duration::from_millis(250)
            };
            let wait = if script.is_some() {
                Duration::from_millis(10)
            } else {
                wait
            };
            // Everything queued, then one frame: a held key does not pile up frames.
            if keys.take(wait, |k, _| review.press(k)).map_err(term)? {
                dirty = true;
            }
            // A resize is no key: the size is looked at every turn instead.
            let now_size = t.size().map_err(term)?;
            if now_size != size {
                size = now_size;
                dirty = true;
            }
        }
        let Some(runner) = script.as_mut() else {
            if !input {
                // Off-screen without a script: nothing more can happen.
                return Ok(());
            }
            continue;
        };
        // A script's keys act on whole logs, the same on every machine.
        if review.is_loading() {
            if input {
                continue;
            }
            review.wait_loaded();
            dirty = true;
        }
        match runner.poll(Instant::now(), None) {
            Poll::Press(k) => {
                review.press(k);
                dirty = true;
            }
            Poll::Pending => std::thread::sleep(Duration::from_millis(5)),
            Poll::Done => {
                *script = None;
                if !input {
                    // The last frame shows what the last key opened, whole.
                    review.wait_loaded();
                    t.draw(|f| f.render_widget(&*review, f.area())).map_err(term)?;
                    return Ok(());
                }
            }
            Poll::TimedOut(msg) => return Err(msg),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::ui::app::Quit;
    use crate::ui::{keymap, App, AppConfig};
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

    #[test]
    fn l_in_the_console_quits_into_the_review() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
        let (p, _) = crate::profile::load(&path).unwrap();
        let mut app = App::new(AppConfig::from_profile(&p, "sim", None));
        let key = KeyEvent::new(KeyCode::Char('L'), KeyModifiers::SHIFT);
        let a = keymap::action(app.context(), key).unwrap();
        app.update(a);
        // Nothing has moved yet: the quit is at once, and the review is asked for.
        assert!(app.review_after);
        assert_eq!(app.quit_state(), Quit::Exit);
    }
}

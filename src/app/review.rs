//! `saac review`: its arguments to a review on the terminal (the review itself is
//! `ui::review::session`), and the review a console run opens on its way out.

use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;

use super::AppError;
use crate::cli::{parse_size, ReviewArgs};
use crate::ui::review::session::{open, run, ReviewOptions};
use crate::ui::script::{self, Step};

/// `saac review [PATH] [--keys FILE --offscreen WxH]`.
pub fn command(args: &ReviewArgs) -> Result<(), AppError> {
    let usage = |message: String| AppError { message, status: 2 };
    let failed = |message: String| AppError { message, status: 1 };
    let offscreen = args
        .offscreen
        .as_deref()
        .map(parse_size)
        .transpose()
        .map_err(usage)?;
    let script = match &args.keys {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| usage(format!("--keys {}: {e}", path.display())))?;
            let steps = script::parse(&text).map_err(|e| usage(format!("--keys {}: {e}", path.display())))?;
            if steps.iter().any(|s| matches!(s, Step::Until { .. })) {
                return Err(usage(format!(
                    "--keys {}: until= waits for a phase of a live run; the review has none",
                    path.display()
                )));
            }
            Some(steps)
        }
    };
    let path = args.path.clone().unwrap_or_else(|| PathBuf::from("logs"));
    // The file first: a bad one is one line whether or not there is a terminal.
    let mut review = open(&path).map_err(failed)?;
    if offscreen.is_none() && !io::stdout().is_terminal() {
        return Err(usage(
            "the review needs a terminal (or --keys FILE --offscreen 80x24 for a scripted one); \
             `saac report LOG` prints a log's report without one"
                .into(),
        ));
    }
    let opts = ReviewOptions { script, offscreen };
    let screen = run(&mut review, &opts).map_err(failed)?;
    if let Some(s) = screen {
        let _ = io::stdout().lock().write_all(s.as_bytes());
    }
    Ok(())
}

/// After a console run the operator left with L: the review, on that run's log (or the
/// logs folder without one).
pub fn after_console(log: Option<&str>) -> Result<(), AppError> {
    let failed = |message: String| AppError { message, status: 1 };
    let path = PathBuf::from(log.unwrap_or("logs"));
    let mut review = open(&path).map_err(failed)?;
    let opts = ReviewOptions {
        script: None,
        offscreen: None,
    };
    run(&mut review, &opts).map(|_| ()).map_err(failed)
}

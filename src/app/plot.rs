//! `saac plot LOG… --out FILE`: the logs read, the figure built and written; a failure is
//! one line (status 2 for an option, 1 for a log or the output).

use super::AppError;
use crate::cli::{AlignArg, PlotArgs};
use crate::plot::{self, logs, render, Align, Options, PlotError};

fn fail(e: PlotError) -> AppError {
    AppError {
        status: e.status(),
        message: e.to_string(),
    }
}

pub fn command(args: &PlotArgs) -> Result<(), AppError> {
    // The options first: a typo costs no reading of an hour-long log.
    if render::Format::of(&args.out).is_none() {
        return Err(fail(PlotError::Extension(args.out.clone())));
    }
    let window_s = args
        .window
        .as_deref()
        .map(|w| window(w, args.align))
        .transpose()
        .map_err(AppError::usage)?;
    let size_px = args
        .size
        .as_deref()
        .map(render::parse_size)
        .transpose()
        .map_err(fail)?;
    let signals = args
        .signals
        .as_deref()
        .map(plot::signals::parse)
        .transpose()
        .map_err(AppError::usage)?;
    let mut runs = Vec::new();
    for path in &args.logs {
        let run = logs::load(path).map_err(fail)?;
        if let Some(w) = &run.warning {
            eprintln!("warning: {}: {w}", path.display());
        }
        runs.push(run);
    }
    let (title, subtitle) = logs::title(&runs);
    let opts = Options {
        title,
        subtitle,
        window_s,
        align: match args.align {
            AlignArg::Start => Align::Start,
            AlignArg::Contact => Align::Contact,
        },
        signals,
        size_px,
        cursor_s: None,
    };
    let inputs: Vec<_> = runs.iter().map(logs::LoadedRun::input).collect();
    let fig = plot::build(&inputs, &opts).map_err(fail)?;
    plot::write(&fig, &args.out).map_err(fail)?;
    println!("wrote {}", args.out.display());
    Ok(())
}

/// `--window T0:T1`: as `saac report`'s; from contact T0 may be before it (down to −24 h).
fn window(s: &str, align: AlignArg) -> Result<[f64; 2], String> {
    if align == AlignArg::Start {
        return crate::cli::parse_window(s);
    }
    // Shifted by a day, the same bounds hold on [−24 h, 24 h].
    let max = crate::cli::MAX_RUN_S;
    let shifted = s.split_once(':').and_then(|(a, b)| {
        let (a, b): (f64, f64) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
        Some((a, b))
    });
    match shifted {
        Some((a, b)) if a >= -max && a < b && b <= max => Ok([a, b]),
        Some(_) => Err(format!(
            "--window {s:?}: needs -{max} <= T0 < T1 <= {max} s from contact"
        )),
        None => crate::cli::parse_window(s),
    }
}

//! `saac plot`'s side of files: a log read (tolerantly) into what `build` takes, its
//! legend label (file name and controllers) and the figure's title from the metadata.

use std::path::{Path, PathBuf};

use super::build::{EventMark, RunInput};
use super::PlotError;
use crate::cycle::Cycle;
use crate::log::{read_log_parallel, LogContents};
use crate::review::run::{place_events, Settings};
use crate::timefmt::readable_utc;

/// An event's marker label: its message, short (`phase free→contact`).
pub fn event_label(name: &str, message: &str) -> String {
    let text = if message.is_empty() { name } else { message };
    let text = text.replace(" -> ", "→");
    match text.char_indices().nth(32) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text,
    }
}

/// A log, read.
#[derive(Debug, Clone)]
pub struct LoadedRun {
    pub path: PathBuf,
    pub contents: LogContents,
    pub settings: Settings,
    pub events: Vec<EventMark>,
    /// The controllers in the order they ran: `aac`, `aac→saac`.
    pub controllers: String,
    /// What a tolerant read passed over (the caller warns with it).
    pub warning: Option<String>,
}

/// The controllers of a run in the order they ran, each once per stretch.
pub fn controllers(cycles: &[Cycle]) -> String {
    let mut out: Vec<&str> = Vec::new();
    for c in cycles {
        let name = c.controller.name();
        if out.last() != Some(&name) {
            out.push(name);
        }
    }
    out.join("→")
}

/// Reads `path`. A damaged log gives what precedes the damage and a warning; a missing,
/// foreign or empty one is an error of one line naming the file.
pub fn load(path: &Path) -> Result<LoadedRun, PlotError> {
    if path.is_dir() {
        return Err(PlotError::Data(format!(
            "{}: a folder, not a log file",
            path.display()
        )));
    }
    let contents = read_log_parallel(path, true).map_err(|e| PlotError::Data(e.to_string()))?;
    if contents.cycles.is_empty() {
        let why = contents
            .recovered_note
            .as_ref()
            .map_or_else(String::new, |n| format!(" ({n})"));
        return Err(PlotError::Data(format!(
            "{}: the log holds no control periods: nothing to plot{why}",
            path.display()
        )));
    }
    let settings = Settings::of(contents.meta.as_ref());
    let events = place_events(&contents.events, &contents.cycles, &contents.cycle_log_times_ns)
        .into_iter()
        .map(|e| EventMark {
            t_s: e.t_s,
            label: event_label(&e.name, &e.message),
            level: e.level,
        })
        .collect();
    Ok(LoadedRun {
        path: path.to_path_buf(),
        controllers: controllers(&contents.cycles),
        warning: contents.recovered_note.clone(),
        settings,
        events,
        contents,
    })
}

impl LoadedRun {
    pub fn file_name(&self) -> String {
        self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// `a.mcap (aac)`.
    pub fn label(&self) -> String {
        format!("{} ({})", self.file_name(), self.controllers)
    }

    pub fn input(&self) -> RunInput<'_> {
        RunInput {
            label: self.label(),
            cycles: &self.contents.cycles,
            overview: None,
            events: self.events.clone(),
            band_frac: self.settings.band_frac,
            task_toml: self.contents.meta.as_ref().and_then(|m| m.task_toml.as_deref()),
            align_s: None,
        }
    }
}

/// Each distinct value once, in order.
fn distinct(values: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for v in values {
        if !out.contains(&v) {
            out.push(v);
        }
    }
    out
}

/// The title (profiles and controllers) and the line under it (when each run started).
pub fn title(runs: &[LoadedRun]) -> (String, String) {
    let profiles = distinct(runs.iter().map(|r| {
        r.settings
            .profile
            .clone()
            .unwrap_or_else(|| "(no profile)".into())
    }));
    let controllers = distinct(runs.iter().map(|r| r.controllers.clone()));
    let title = format!("{} — {}", profiles.join(", "), controllers.join(" vs "));
    let dates: Vec<String> = runs
        .iter()
        .map(|r| match &r.contents.meta {
            Some(m) => format!("{} started {}", r.file_name(), readable_utc(m.start_epoch_ns)),
            None => format!("{}: no run metadata", r.file_name()),
        })
        .collect();
    (title, dates.join(";  "))
}

//! Review of logged runs: the log browser, a run's view with a cursor over the whole run,
//! and the compare of two runs or segments. The state reads no clock and touches no
//! terminal (the session does), so screens are reproducible; logs load on their own
//! threads and `tick` takes in what they have read.
//!
//! ```text
//! list ──Enter──▶ run ──C──▶ compare        q / Esc: back; q on the list quits
//!   └──────────────C──────────▶ compare
//! ```

mod compare_view;
mod cursor;
mod events_list;
mod export_view;
mod help;
pub mod keys;
mod list_columns;
mod list_view;
mod run_view;
mod runs;
mod screen;
pub mod scrub;
mod segments_table;
pub mod session;
mod signals;
mod task_panel;
mod update;

use std::path::{Path, PathBuf};

use crossterm::event::KeyEvent;

use crate::event::Level;
use crate::review::catalog::{self, Entry, SortKey};
use crate::review::compare::Mark;
use crate::ui::view::time_chart::TimeWindow;
pub use keys::Screen;
use runs::Runs;
use scrub::Scrub;

/// The browser's list of logs.
pub(crate) struct List {
    pub(crate) entries: Vec<Entry>,
    pub(crate) selected: usize,
    pub(crate) sort: SortKey,
    pub(crate) descending: bool,
}

/// Which part of the run view the up/down keys and Enter act on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focus {
    Chart,
    Events,
    Segments,
    /// The task's passes (a task run only).
    Task,
}

pub(crate) struct RunView {
    pub(crate) path: PathBuf,
    pub(crate) scrub: Scrub,
    pub(crate) focus: Focus,
    pub(crate) event: usize,
    pub(crate) segment: usize,
    /// The selected pass of the task's table.
    pub(crate) pass: usize,
}

pub(crate) struct CompareView {
    pub(crate) marks: [Mark; 2],
    /// On the aligned axis; `None`: both traces whole.
    pub(crate) window: Option<TimeWindow>,
}

pub(crate) enum View {
    Run(RunView),
    Compare(CompareView),
}

pub struct Review {
    pub(crate) dir: PathBuf,
    pub(crate) list: List,
    /// The screens over the list, the top one shown.
    pub(crate) stack: Vec<View>,
    pub(crate) runs: Runs,
    /// At most two, oldest first: A and B of a compare.
    pub(crate) marks: Vec<Mark>,
    pub(crate) message: Option<(Level, String)>,
    pub(crate) help: bool,
    pub(crate) quit: bool,
}

impl Review {
    /// The browser on the logs in `dir`.
    pub fn open_dir(dir: &Path) -> std::io::Result<Review> {
        let entries = catalog::scan(dir)?;
        let message = entries
            .is_empty()
            .then(|| (Level::Info, format!("no logs (.mcap) in {}", dir.display())));
        Ok(Review {
            dir: dir.to_path_buf(),
            list: List {
                entries,
                selected: 0,
                sort: SortKey::Start,
                descending: true,
            },
            stack: Vec::new(),
            runs: Runs::default(),
            marks: Vec::new(),
            message,
            help: false,
            quit: false,
        })
    }

    /// The browser on `path`'s folder with `path` open (or, if it cannot be, a line
    /// saying why over the list).
    pub fn open_file(path: &Path) -> std::io::Result<Review> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut r = Review::open_dir(&dir)?;
        r.message = None;
        if let Some(i) = r.list.entries.iter().position(|e| e.path == path) {
            r.list.selected = i;
        }
        r.open(path);
        Ok(r)
    }

    pub fn screen(&self) -> Screen {
        match self.stack.last() {
            None => Screen::List,
            Some(View::Run(_)) => Screen::Run,
            Some(View::Compare(_)) => Screen::Compare,
        }
    }

    /// The line under the screen: an error, a hint.
    pub fn message(&self) -> Option<&str> {
        self.message.as_ref().map(|(_, m)| m.as_str())
    }

    pub fn wants_quit(&self) -> bool {
        self.quit
    }

    /// A log is still loading.
    pub fn is_loading(&self) -> bool {
        self.runs.is_loading()
    }

    pub fn press(&mut self, key: KeyEvent) {
        if let Some(a) = keys::action(key) {
            self.act(a);
        }
    }

    /// Takes in what the loaders have read; call it before each frame.
    pub fn tick(&mut self) {
        let failed = self.runs.tick();
        self.after_loads(failed);
    }

    /// Waits until every load has ended (scripts, tests, the bench).
    pub fn wait_loaded(&mut self) {
        let failed = self.runs.wait();
        self.after_loads(failed);
    }

    /// The task of a loaded run, if it has one.
    pub(crate) fn run_task(&self, path: &Path) -> Option<&crate::review::task::TaskReview> {
        self.runs.get(path)?.finished.as_ref()?.task.as_ref()
    }

    /// The cursor's period in the run view (tests, the bench).
    pub fn cursor(&self) -> Option<usize> {
        match self.stack.last() {
            Some(View::Run(v)) => Some(v.scrub.cursor),
            _ => None,
        }
    }

    /// Periods of the run view's log read so far (tests, the bench).
    pub fn loaded_periods(&self) -> usize {
        match self.stack.last() {
            Some(View::Run(v)) => self.runs.get(&v.path).map_or(0, |r| r.cycles.len()),
            _ => 0,
        }
    }

    /// The run view's window (tests, the bench).
    pub fn window(&self) -> Option<TimeWindow> {
        match self.stack.last() {
            Some(View::Run(v)) => Some(v.scrub.window),
            _ => None,
        }
    }
}

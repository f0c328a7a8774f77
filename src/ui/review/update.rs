//! What each key does to the review's state; nothing else changes it.

use std::path::{Path, PathBuf};

use super::export_view;
use super::keys::Act;
use super::scrub::Scrub;
use super::{CompareView, Focus, Review, RunView, View};
use crate::event::Level;
use crate::review::catalog::{self, SortKey, Status};
use crate::review::compare::{self, Mark};
use crate::review::run::RunData;
use crate::ui::view::time_chart::TimeWindow;

/// Rows a page key moves the list's selection by.
const LIST_PAGE: usize = 10;
/// Compare: ← → pan by this fraction of the window.
const PAN_FRACTION: f64 = 0.1;

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

fn period_of(run: &RunData) -> f64 {
    run.settings().map_or(0.005, |s| s.period_s)
}

impl Review {
    pub fn act(&mut self, a: Act) {
        if a == Act::Quit {
            self.quit = true;
            return;
        }
        if self.help {
            // The help is closed by its own key or Esc; other keys would act unseen.
            if matches!(a, Act::Help | Act::Back) {
                self.help = false;
            }
            return;
        }
        if a == Act::Help {
            self.help = true;
            return;
        }
        match self.stack.last() {
            None => self.list_act(a),
            Some(View::Run(_)) => self.run_act(a),
            Some(View::Compare(_)) => self.compare_act(a),
        }
        self.settle();
    }

    fn note(&mut self, level: Level, text: impl Into<String>) {
        self.message = Some((level, text.into()));
    }

    /// Opens a log in the run view; a file that cannot be opened gets one line.
    pub fn open(&mut self, path: &Path) {
        let entry = self
            .list
            .entries
            .iter()
            .find(|e| e.path == path)
            .cloned()
            .unwrap_or_else(|| catalog::entry(path));
        if let Status::Unreadable(why) = &entry.status {
            self.note(Level::Error, format!("{}: {why}", file_name(path)));
            return;
        }
        self.message = None;
        self.runs.ensure(path, entry.duration_s);
        let extent = self.runs.get(path).map_or((0.0, 0.0), |r| r.extent_s());
        self.stack.push(View::Run(RunView {
            path: path.to_path_buf(),
            scrub: Scrub::new(extent),
            focus: Focus::Chart,
            event: 0,
            segment: 0,
            pass: 0,
        }));
    }

    pub(crate) fn after_loads(&mut self, failed: Vec<(PathBuf, String)>) {
        for (path, why) in failed {
            self.stack.retain(|v| match v {
                View::Run(r) => r.path != path,
                View::Compare(c) => c.marks.iter().all(|m| m.path != path),
            });
            self.marks.retain(|m| m.path != path);
            self.note(Level::Error, format!("{}: {why}", file_name(&path)));
        }
        self.settle();
    }

    /// Keeps the run view's cursor and window valid as the run grows.
    fn settle(&mut self) {
        let Review { stack, runs, .. } = self;
        if let Some(View::Run(v)) = stack.last_mut() {
            if let Some(run) = runs.get(&v.path) {
                v.scrub.settle(&run.cycles, run.extent_s(), period_of(run));
            }
        }
    }

    fn list_act(&mut self, a: Act) {
        let n = self.list.entries.len();
        let sel = &mut self.list.selected;
        match a {
            Act::Up => *sel = sel.saturating_sub(1),
            Act::Down => *sel = (*sel + 1).min(n.saturating_sub(1)),
            Act::PageUp => *sel = sel.saturating_sub(LIST_PAGE),
            Act::PageDown => *sel = (*sel + LIST_PAGE).min(n.saturating_sub(1)),
            Act::Home => *sel = 0,
            Act::End => *sel = n.saturating_sub(1),
            Act::Enter => {
                if let Some(e) = self.list.entries.get(*sel) {
                    let p = e.path.clone();
                    self.open(&p);
                }
            }
            Act::Sort => {
                let i = SortKey::ALL
                    .iter()
                    .position(|k| *k == self.list.sort)
                    .unwrap_or(0);
                let key = SortKey::ALL[(i + 1) % SortKey::ALL.len()];
                // Newest first; the rest smallest (or A) first.
                self.resort(key, key == SortKey::Start);
            }
            Act::Reverse => self.resort(self.list.sort, !self.list.descending),
            Act::Mark => {
                if let Some(e) = self.list.entries.get(*sel) {
                    if let Status::Unreadable(why) = &e.status {
                        let line = format!("{}: cannot be marked: {why}", file_name(&e.path));
                        self.note(Level::Warning, line);
                    } else {
                        let m = Mark {
                            path: e.path.clone(),
                            segment: None,
                        };
                        self.toggle_mark(m);
                    }
                }
            }
            Act::Compare => self.open_compare(),
            Act::Back => self.quit = true,
            _ => {}
        }
    }

    /// Sorts, keeping the selected log selected.
    fn resort(&mut self, key: SortKey, descending: bool) {
        let keep = self.list.entries.get(self.list.selected).map(|e| e.path.clone());
        catalog::sort(&mut self.list.entries, key, descending);
        self.list.sort = key;
        self.list.descending = descending;
        if let Some(p) = keep {
            self.list.selected = self.list.entries.iter().position(|e| e.path == p).unwrap_or(0);
        }
    }

    fn toggle_mark(&mut self, m: Mark) {
        if let Some(i) = self.marks.iter().position(|x| *x == m) {
            self.marks.remove(i);
            self.note(Level::Info, "unmarked");
            return;
        }
        self.marks.push(m);
        if self.marks.len() > 2 {
            self.marks.remove(0);
        }
        let text = if self.marks.len() == 2 {
            "two marked: C compares them"
        } else {
            "marked: mark one more, then C compares"
        };
        self.note(Level::Info, text);
    }

    fn open_compare(&mut self) {
        let [a, b] = match self.marks.as_slice() {
            [a, b] => [a.clone(), b.clone()],
            _ => {
                self.note(Level::Warning, "mark two runs or segments first (c or Space)");
                return;
            }
        };
        for m in [&a, &b] {
            let expected = self
                .list
                .entries
                .iter()
                .find(|e| e.path == m.path)
                .and_then(|e| e.duration_s);
            self.runs.ensure(&m.path, expected);
        }
        self.message = None;
        self.stack.push(View::Compare(CompareView {
            marks: [a, b],
            window: None,
        }));
    }

    fn back(&mut self) {
        self.stack.pop();
        let Review {
            stack, marks, runs, ..
        } = self;
        runs.retain(|p| {
            marks.iter().any(|m| m.path == p)
                || stack.iter().any(|v| match v {
                    View::Run(r) => r.path == p,
                    View::Compare(c) => c.marks.iter().any(|m| m.path == p),
                })
        });
    }

    fn run_act(&mut self, a: Act) {
        let mut mark = None;
        let mut no_task = None;
        {
            let Review { stack, runs, .. } = &mut *self;
            let Some(View::Run(v)) = stack.last_mut() else {
                return;
            };
            let Some(run) = runs.get(&v.path) else {
                return;
            };
            match a {
                Act::Focus | Act::FocusBack => next_focus(v, a == Act::Focus),
                Act::Up | Act::Down => move_selection(v, run, a == Act::Up),
                Act::Enter => show_selected(v, run),
                Act::Task => no_task = toggle_task(v, run),
                Act::Mark => mark = Some(mark_of(v, run)),
                _ => scrub(&mut v.scrub, run, a),
            }
        }
        match a {
            Act::Mark => {
                if let Some(m) = mark {
                    self.toggle_mark(m);
                }
            }
            Act::Compare => self.open_compare(),
            Act::Back => self.back(),
            Act::Export => self.export_run(),
            Act::Task => {
                if let Some(text) = no_task {
                    self.note(Level::Info, text);
                }
            }
            _ => {}
        }
    }

    /// `e` in the run view: its window and cursor as an SVG; the note says where.
    fn export_run(&mut self) {
        let Some(View::Run(v)) = self.stack.last() else {
            return;
        };
        let Some(run) = self.runs.get(&v.path) else {
            return;
        };
        let done = export_view::run_view(run, v.scrub.window, v.scrub.cursor);
        self.exported(done);
    }

    /// `e` in the compare: both sides over its window.
    fn export_compare(&mut self) {
        let Some(View::Compare(v)) = self.stack.last() else {
            return;
        };
        let done = match (
            self.compare_whole(v),
            self.runs.get(&v.marks[0].path),
            self.runs.get(&v.marks[1].path),
        ) {
            (Some(whole), Some(a), Some(b)) => {
                export_view::compare_view([(a, &v.marks[0]), (b, &v.marks[1])], v.window.unwrap_or(whole))
            }
            _ => Err("the runs are still loading: export once they are in".into()),
        };
        self.exported(done);
    }

    fn exported(&mut self, done: Result<PathBuf, String>) {
        match done {
            Ok(p) => self.note(Level::Info, format!("exported {}", p.display())),
            Err(e) => self.note(Level::Error, format!("cannot export: {e}")),
        }
    }

    /// Both traces whole, on the aligned axis; `None` until both runs are in.
    pub(crate) fn compare_whole(&self, v: &CompareView) -> Option<TimeWindow> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for m in &v.marks {
            let run = self.runs.get(&m.path)?;
            let side = compare::side(run, m)?;
            let (a, b) = compare::aligned_span(run, &side)?;
            lo = lo.min(a);
            hi = hi.max(b);
        }
        (lo < hi).then_some(TimeWindow { t0_s: lo, t1_s: hi })
    }

    fn compare_act(&mut self, a: Act) {
        if a == Act::Back {
            return self.back();
        }
        if a == Act::Export {
            return self.export_compare();
        }
        let Some(View::Compare(v)) = self.stack.last() else {
            return;
        };
        let Some(whole) = self.compare_whole(v) else {
            return;
        };
        let w = v.window.unwrap_or(whole);
        let span = w.span_s();
        let mid = 0.5 * (w.t0_s + w.t1_s);
        let new = match a {
            Act::Left | Act::FineLeft => Some(TimeWindow {
                t0_s: w.t0_s - PAN_FRACTION * span,
                t1_s: w.t1_s - PAN_FRACTION * span,
            }),
            Act::Right | Act::FineRight => Some(TimeWindow {
                t0_s: w.t0_s + PAN_FRACTION * span,
                t1_s: w.t1_s + PAN_FRACTION * span,
            }),
            Act::ZoomIn => Some(TimeWindow {
                t0_s: mid - 0.25 * span,
                t1_s: mid + 0.25 * span,
            }),
            Act::ZoomOut if span * 2.0 < whole.span_s() => Some(TimeWindow {
                t0_s: mid - span,
                t1_s: mid + span,
            }),
            Act::ZoomOut | Act::WholeRun | Act::Home => None,
            _ => return,
        };
        if let Some(View::Compare(v)) = self.stack.last_mut() {
            v.window = new;
        }
    }
}

/// The scrub keys: the cursor and the window over the run's periods.
fn scrub(s: &mut Scrub, run: &RunData, a: Act) {
    let c = &run.cycles;
    let extent = run.extent_s();
    let period = period_of(run);
    match a {
        Act::Left => s.step(c, -1.0),
        Act::Right => s.step(c, 1.0),
        Act::FineLeft => s.by_periods(c, -1),
        Act::FineRight => s.by_periods(c, 1),
        Act::PageUp => s.page(c, -1.0),
        Act::PageDown => s.page(c, 1.0),
        Act::Home => s.home(),
        Act::End => s.end(c),
        Act::ZoomIn => s.zoom(c, extent, period, true),
        Act::ZoomOut => s.zoom(c, extent, period, false),
        Act::WholeRun => s.whole_run(),
        _ => {}
    }
}

/// Tab and shift-Tab: chart, events, segments (the task pane is reached with `t`).
fn next_focus(v: &mut RunView, forward: bool) {
    let order = [Focus::Chart, Focus::Events, Focus::Segments];
    let i = order.iter().position(|f| *f == v.focus).unwrap_or(0);
    let step = if forward { 1 } else { 2 };
    v.focus = order[(i + step) % 3];
}

/// Up and down in the focused list; the chart has none.
fn move_selection(v: &mut RunView, run: &RunData, up: bool) {
    let (n_events, n_segments) = run
        .finished
        .as_ref()
        .map_or((0, 0), |f| (f.events.len(), f.segments.len()));
    let task = run.finished.as_ref().and_then(|f| f.task.as_ref());
    let (sel, n) = match v.focus {
        Focus::Chart => return,
        Focus::Events => (&mut v.event, n_events),
        Focus::Segments => (&mut v.segment, n_segments),
        Focus::Task => (&mut v.pass, task.map_or(0, |t| t.passes.len())),
    };
    *sel = if up {
        sel.saturating_sub(1)
    } else {
        (*sel + 1).min(n.saturating_sub(1))
    };
}

/// Enter: the selected event, segment or pass in the chart.
fn show_selected(v: &mut RunView, run: &RunData) {
    let Some(f) = &run.finished else { return };
    let c = &run.cycles;
    let period = period_of(run);
    let s = &mut v.scrub;
    match v.focus {
        Focus::Chart => {}
        Focus::Events => {
            if let Some(e) = f.events.get(v.event) {
                s.jump(c, e.index);
            }
        }
        Focus::Segments => {
            if let Some(g) = f.segments.get(v.segment) {
                let part = c.get(g.start..g.end).unwrap_or(&[]);
                let contact = g
                    .t_contact_s
                    .map_or(0, |t| part.partition_point(|x| x.t_s < g.t0_s + t));
                s.show(c, g.t0_s, g.t1_s.max(g.t0_s + 50.0 * period), g.start + contact);
            }
        }
        Focus::Task => {
            // The pass whole (first to last period), the cursor at its start.
            if let Some(p) = f.task.as_ref().and_then(|t| t.passes.get(v.pass)) {
                let start = c.partition_point(|x| x.t_s < p.t_start_s);
                let end = p.t_start_s + (p.duration_s - period).max(50.0 * period);
                s.show(c, p.t_start_s, end, start);
            }
        }
    }
}

/// `t`: the task pane in or out; without a task, the note saying why.
fn toggle_task(v: &mut RunView, run: &RunData) -> Option<&'static str> {
    let task = run.finished.as_ref().and_then(|f| f.task.as_ref());
    if task.is_none() {
        return Some(if run.is_loaded() {
            "this run has no polishing task"
        } else {
            "the task shows once the log is loaded"
        });
    }
    if v.focus == Focus::Task {
        v.focus = Focus::Chart;
    } else {
        v.focus = Focus::Task;
        // The pass the cursor is in, or the first.
        let pass = run.cycles.get(v.scrub.cursor).map_or(0, |x| x.pass);
        v.pass = task.and_then(|t| t.pass_index(pass)).unwrap_or(v.pass);
    }
    None
}

/// `m`: the run, or the selected segment when the segments have the focus.
fn mark_of(v: &RunView, run: &RunData) -> Mark {
    let n_segments = run.finished.as_ref().map_or(0, |f| f.segments.len());
    let segment = (v.focus == Focus::Segments && n_segments > 0).then_some(v.segment);
    Mark {
        path: v.path.clone(),
        segment,
    }
}

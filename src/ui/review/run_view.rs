//! One run: the live view's force and position charts over a window of the run (the
//! whole of it at first) with a cursor, every signal at the cursor, the events and the
//! segments.
//!
//! ```text
//!  file │ profile │ backend │ controllers │ duration │ loaded │ window
//!  recovered: … (a damaged log)
//! ┌ force ───────────────────┐┌ at the cursor ┐
//! │            │             ││ t, f_d, f_e … │
//! ├ position ────────────────┤│               │   wide: the events under it
//! │            │             ││               │
//! └──────────────────────────┘└───────────────┘
//! ┌ segments (narrow: or events, with Tab) ───┐
//! ```
//!
//! A task run: wide, the path map and the passes under the charts; narrow, `t` puts
//! the map in place of the signals and the passes in place of the segments.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};

use super::cursor;
use super::events_list::EventsList;
use super::list_view::duration;
use super::segments_table::SegmentsTable;
use super::signals::Signals;
use super::task_panel::{path_map, PassesTable};
use super::{Focus, Review, RunView};
use crate::review::run::RunData;
use crate::ui::view::fmt;
use crate::ui::view::force_chart::ForceChart;
use crate::ui::view::position_chart::PositionChart;

/// From this width on the wide layout.
const WIDE: u16 = 120;
/// The band drawn before the profile is known.
const DEFAULT_BAND: f64 = 0.05;

/// Where a run's parts go: the charts, the column beside them and the band under both.
#[derive(Clone, Copy)]
struct RunAreas {
    charts: Rect,
    side: Rect,
    bottom: Rect,
}

impl Review {
    fn header(&self, run: &RunData, area: Rect, buf: &mut Buffer) {
        let entry = self.list.entries.iter().find(|e| e.path == run.path);
        let meta = run.finished.as_ref().and_then(|f| f.meta.as_ref());
        let profile = meta
            .map(|m| m.profile_name.clone())
            .or_else(|| entry.and_then(|e| e.profile.clone()))
            .unwrap_or_else(|| "?".into());
        let backend = meta
            .map(|m| m.backend.clone())
            .or_else(|| entry.and_then(|e| e.backend.clone()))
            .unwrap_or_else(|| "?".into());
        let controllers = match &run.finished {
            Some(f) => std::iter::once(f.metrics.controller.to_string())
                .chain(f.metrics.switches.iter().map(|s| s.to.to_string()))
                .collect::<Vec<_>>()
                .join("→"),
            None => entry.map(|e| e.controllers.join("→")).unwrap_or_default(),
        };
        // While it loads: the length the summary gives.
        let (t0, t1) = run.extent_s();
        let state = match &run.finished {
            Some(_) => Span::raw(format!("{} periods", run.cycles.len())),
            None => {
                let pct = run.percent_loaded();
                Span::styled(
                    format!("loading {pct} % · {} periods", run.cycles.len()),
                    Style::new().fg(Color::Yellow),
                )
            }
        };
        let sep = Span::styled(" │ ", Style::new().fg(Color::DarkGray));
        let spans = vec![
            Span::styled(
                format!(" {}", run.file_name()),
                Style::new().add_modifier(Modifier::BOLD),
            ),
            sep.clone(),
            Span::raw(profile),
            sep.clone(),
            Span::raw(backend),
            sep.clone(),
            Span::raw(controllers),
            sep.clone(),
            Span::raw(duration(Some(t1 - t0))),
            sep,
            state,
        ];
        let mut lines = vec![Line::from(spans)];
        if let Some(note) = self.run_note(run) {
            lines.push(Line::styled(format!(" {note}"), Style::new().fg(Color::Yellow)));
        }
        Paragraph::new(lines).render(area, buf);
    }

    /// What the header's second line says: how much of a damaged log was recovered, or
    /// that the figures use defaults.
    fn run_note(&self, run: &RunData) -> Option<String> {
        let f = run.finished.as_ref()?;
        let parts: Vec<String> = [
            f.recovered_note.as_ref().map(|n| format!("recovered: {n}")),
            f.settings.note.clone(),
        ]
        .into_iter()
        .flatten()
        .collect();
        (!parts.is_empty()).then(|| parts.join("; "))
    }

    pub(crate) fn render_run(&self, v: &RunView, area: Rect, buf: &mut Buffer) {
        let Some(run) = self.runs.get(&v.path) else {
            Paragraph::new(" the log is not loaded").render(area, buf);
            return;
        };
        let wide = area.width >= WIDE;
        let header_h = if self.run_note(run).is_some() { 2 } else { 1 };
        let n_segments = run.finished.as_ref().map_or(1, |f| f.segments.len().max(1)) as u16;
        let bottom_h = if wide { (n_segments.min(5) + 4).max(6) } else { 6 };
        let [header, main, bottom] = Layout::vertical([
            Constraint::Length(header_h),
            Constraint::Min(8),
            Constraint::Length(bottom_h),
        ])
        .areas(area);
        self.header(run, header, buf);

        let side_w = if wide { 48 } else { 30 };
        let [charts, side] =
            Layout::horizontal([Constraint::Min(20), Constraint::Length(side_w)]).areas(main);
        let areas = RunAreas { charts, side, bottom };
        let Some(charts) = self.render_task(v, run, areas, wide, buf) else {
            return;
        };
        self.render_charts(v, run, charts, buf);
        self.render_run_details(v, run, areas, wide, buf);
    }

    /// A task run's path map and passes: wide, under the charts; narrow and focused, in
    /// place of the signals and the segments. Gives the area left to the charts, or `None`
    /// when the narrow task view has drawn the whole run.
    fn render_task(
        &self,
        v: &RunView,
        run: &RunData,
        areas: RunAreas,
        wide: bool,
        buf: &mut Buffer,
    ) -> Option<Rect> {
        let cursor_cycle = run.cycles.get(v.scrub.cursor);
        let task = run.finished.as_ref().and_then(|f| f.task.as_ref());
        let passes = task.map(|t| PassesTable {
            task: t,
            selected: v.pass,
            focused: v.focus == Focus::Task,
            current: cursor_cycle.and_then(|c| t.pass_index(c.pass)),
            wide,
        });
        match (task, passes) {
            (Some(t), Some(passes)) if wide => {
                // The charts' area is as tall as the main one.
                let h = (areas.charts.height * 2 / 5).clamp(8, 16);
                let [charts, row] =
                    Layout::vertical([Constraint::Min(8), Constraint::Length(h)]).areas(areas.charts);
                let [map, table] =
                    Layout::horizontal([Constraint::Min(20), Constraint::Length(66)]).areas(row);
                path_map(t, cursor_cycle).render(map, buf);
                passes.render(table, buf);
                Some(charts)
            }
            (Some(t), Some(passes)) if v.focus == Focus::Task => {
                self.render_charts(v, run, areas.charts, buf);
                path_map(t, cursor_cycle).render(areas.side, buf);
                passes.render(areas.bottom, buf);
                None
            }
            _ => Some(areas.charts),
        }
    }

    /// The signals at the cursor beside the charts; the segments (and, wide, the events)
    /// under them.
    fn render_run_details(&self, v: &RunView, run: &RunData, areas: RunAreas, wide: bool, buf: &mut Buffer) {
        let cursor_cycle = run.cycles.get(v.scrub.cursor);
        let finished = run.finished.as_ref();
        let events = EventsList {
            events: finished.map(|f| f.events.as_slice()),
            selected: v.event,
            focused: v.focus == Focus::Events,
            cursor: v.scrub.cursor,
        };
        let marks = |i: usize| {
            self.marks
                .iter()
                .position(|m| m.path == v.path && m.segment == Some(i))
                .map(|k| if k == 0 { 'A' } else { 'B' })
        };
        let segments = SegmentsTable {
            segments: finished.map(|f| f.segments.as_slice()),
            selected: v.segment,
            focused: v.focus == Focus::Segments,
            marks: &marks,
            wide,
        };
        if wide {
            let [signals, ev] =
                Layout::vertical([Constraint::Length(25), Constraint::Min(3)]).areas(areas.side);
            Signals {
                cycle: cursor_cycle,
                wide: true,
            }
            .render(signals, buf);
            events.render(ev, buf);
            segments.render(areas.bottom, buf);
        } else {
            Signals {
                cycle: cursor_cycle,
                wide: false,
            }
            .render(areas.side, buf);
            if v.focus == Focus::Events {
                events.render(areas.bottom, buf);
            } else {
                segments.render(areas.bottom, buf);
            }
        }
    }

    fn render_charts(&self, v: &RunView, run: &RunData, area: Rect, buf: &mut Buffer) {
        let [force, position] =
            Layout::vertical([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(area);
        let w = v.scrub.window;
        // Braille: two columns of dots a cell.
        let columns = usize::from(area.width) * 2;
        let cycles = run.overview.samples(&run.cycles, w.t0_s, w.t1_s, columns);
        // The window's span on the force chart; the position chart says when it loads.
        let span = format!("{}–{} s", fmt::num(w.t0_s, 1), fmt::num(w.t1_s, 1));
        let loading = (!run.is_loaded()).then_some("loading…");
        ForceChart {
            cycles,
            window: w,
            band_frac: run.settings().map_or(DEFAULT_BAND, |s| s.band_frac),
            note: Some(&span),
        }
        .render(force, buf);
        PositionChart {
            cycles,
            window: w,
            note: loading,
        }
        .render(position, buf);
        if let Some(t) = v.scrub.cursor_t_s(&run.cycles) {
            cursor::draw(buf, force, w, t);
            cursor::draw(buf, position, w, t);
        }
    }
}

//! One logged run as review holds it: the periods (filled as they load), their overview,
//! the events placed on the run's time, the segments and the run's figures.

use std::path::{Path, PathBuf};

use crate::cycle::Cycle;
use crate::log::{LogContents, LoggedEvent, RunMeta};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::profile::{MetricsParams, PhaseParams};
use crate::review::overview::Overview;
use crate::review::segments::{of_log, Segment};
use crate::review::task::TaskReview;

/// What the figures are computed with: from the logged profile, or defaults when the
/// log has none (a killed run that lost its metadata).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub profile: Option<String>,
    pub band_frac: f64,
    pub period_s: f64,
    pub window_s: [f64; 2],
    /// The profile's force target, where the operator's `fd` commands start from (NaN
    /// when unknown: then every command cuts a segment).
    pub f_d_n: f64,
    /// Why the defaults are used, if they are.
    pub note: Option<String>,
}

/// The period when neither the profile nor the metadata gives one: 200 Hz, the cell's.
const FALLBACK_PERIOD_S: f64 = 0.005;

impl Settings {
    pub fn of(meta: Option<&RunMeta>) -> Settings {
        let fallback = |note: String| Settings {
            profile: meta.map(|m| m.profile_name.clone()),
            band_frac: PhaseParams::default().band_frac,
            period_s: meta
                .map(|m| m.period_s)
                .filter(|p| p.is_finite() && *p > 0.0)
                .unwrap_or(FALLBACK_PERIOD_S),
            window_s: MetricsParams::default().window,
            f_d_n: f64::NAN,
            note: Some(note),
        };
        let Some(m) = meta else {
            return fallback("the log has no run metadata: band ±5 %, window 10–20 s".into());
        };
        match crate::profile::parse(&m.profile_resolved_toml, Path::new("(logged profile)")) {
            Ok(p) => Settings {
                profile: Some(p.name.clone()),
                band_frac: p.phase.band_frac,
                period_s: p.control.period_s,
                window_s: p.metrics.window,
                f_d_n: p.set_point.f_d_n,
                note: None,
            },
            Err(_) => fallback("the logged profile does not parse: band ±5 %, window 10–20 s".into()),
        }
    }
}

/// An event with its place in the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunEvent {
    /// The first period logged at or after the event (the period it belongs to).
    pub index: usize,
    pub t_s: f64,
    pub level: u8,
    pub name: String,
    pub message: String,
}

/// Places each event on the period with the same log time (or the next one).
pub fn place_events(events: &[LoggedEvent], cycles: &[Cycle], log_times_ns: &[u64]) -> Vec<RunEvent> {
    let last = cycles.len().min(log_times_ns.len()).saturating_sub(1);
    events
        .iter()
        .map(|e| {
            let index = log_times_ns.partition_point(|t| *t < e.log_time_ns).min(last);
            RunEvent {
                index,
                t_s: cycles.get(index).map_or(0.0, |c| c.t_s),
                level: e.level,
                name: e.name.clone(),
                message: e.message.clone(),
            }
        })
        .collect()
}

/// What is computed once the whole file is read (on the loader's thread).
#[derive(Debug, Clone)]
pub struct Finished {
    pub meta: Option<RunMeta>,
    pub settings: Settings,
    pub events: Vec<RunEvent>,
    pub segments: Vec<Segment>,
    pub metrics: Metrics,
    pub complete: bool,
    pub recovered_note: Option<String>,
    /// The polishing task's map and passes; `None` for a run without one.
    pub task: Option<TaskReview>,
}

impl Finished {
    pub fn of(c: &LogContents) -> Finished {
        let settings = Settings::of(c.meta.as_ref());
        let mut acc = MetricsAccumulator::new(settings.window_s, settings.band_frac, settings.period_s);
        for cy in &c.cycles {
            acc.push(cy);
        }
        let metrics = acc.finish();
        let task_toml = c.meta.as_ref().and_then(|m| m.task_toml.as_deref());
        Finished {
            meta: c.meta.clone(),
            events: place_events(&c.events, &c.cycles, &c.cycle_log_times_ns),
            segments: of_log(c, settings.band_frac, settings.period_s, settings.f_d_n),
            task: TaskReview::of(task_toml, &c.cycles, &metrics.passes, settings.band_frac),
            metrics,
            settings,
            complete: c.complete,
            recovered_note: c.recovered_note.clone(),
        }
    }
}

/// A run being loaded or loaded.
#[derive(Debug, Clone)]
pub struct RunData {
    pub path: PathBuf,
    pub cycles: Vec<Cycle>,
    pub overview: Overview,
    /// File bytes read and the file's length, while loading.
    pub progress: (u64, u64),
    /// Length of the run as the file's summary gives it, to lay out the charts before
    /// the periods are in.
    pub expected_s: Option<f64>,
    pub finished: Option<Finished>,
}

impl RunData {
    pub fn new(path: &Path, expected_s: Option<f64>) -> RunData {
        RunData {
            path: path.to_path_buf(),
            cycles: Vec::new(),
            overview: Overview::new(),
            progress: (0, 0),
            expected_s,
            finished: None,
        }
    }

    /// A whole run at once (tests, the bench).
    pub fn loaded(path: &Path, contents: LogContents) -> RunData {
        let mut r = RunData::new(path, None);
        let finished = Finished::of(&contents);
        r.finish(contents.cycles, finished);
        r
    }

    pub fn append(&mut self, cycles: &[Cycle]) {
        self.overview.extend(cycles);
        self.cycles.extend_from_slice(cycles);
    }

    /// The end of the load: the reader's periods are the truth; those not yet sent along
    /// are added.
    pub fn finish(&mut self, all: Vec<Cycle>, finished: Finished) {
        let k = self.cycles.len();
        // Same length so far and the same last period: a continuation (cycles hold NaN,
        // so `==` on them would not do).
        let continues = all.len() >= k && (k == 0 || all[k - 1].n == self.cycles[k - 1].n);
        if continues {
            let tail = &all[self.cycles.len()..];
            self.overview.extend(tail);
            self.cycles.extend_from_slice(tail);
        } else {
            // Not a continuation (never expected): start over from the reader's periods.
            self.overview = Overview::new();
            self.overview.extend(&all);
            self.cycles = all;
        }
        self.overview.finish();
        self.finished = Some(finished);
    }

    /// How much of the file is read, %.
    pub fn percent_loaded(&self) -> u64 {
        let (read, len) = self.progress;
        (100 * read).checked_div(len).unwrap_or(0)
    }

    pub fn is_loaded(&self) -> bool {
        self.finished.is_some()
    }

    pub fn file_name(&self) -> String {
        self.path.file_name().map_or_else(
            || self.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    /// Time of the first and last period.
    pub fn span_s(&self) -> (f64, f64) {
        match (self.cycles.first(), self.cycles.last()) {
            (Some(a), Some(b)) if a.t_s.is_finite() && b.t_s.is_finite() => (a.t_s, b.t_s),
            _ => (0.0, 0.0),
        }
    }

    /// The time range the charts lay out: the run, or what the summary says it will be.
    pub fn extent_s(&self) -> (f64, f64) {
        let (t0, t1) = self.span_s();
        match self.expected_s {
            Some(d) if !self.is_loaded() && d.is_finite() && d > t1 => (t0, d),
            _ => (t0, t1),
        }
    }

    pub fn settings(&self) -> Option<&Settings> {
        self.finished.as_ref().map(|f| &f.settings)
    }
}

#[cfg(test)]
mod task_tests;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_land_on_their_period() {
        let cycles: Vec<Cycle> = (0..5)
            .map(|n| Cycle {
                n,
                t_s: n as f64 * 0.5,
                ..Cycle::default()
            })
            .collect();
        let times = [100, 200, 300, 400, 500];
        let ev = |t| LoggedEvent {
            log_time_ns: t,
            level: 2,
            name: "x".into(),
            message: "m".into(),
        };
        let placed = place_events(&[ev(50), ev(300), ev(301), ev(9999)], &cycles, &times);
        let at: Vec<(usize, f64)> = placed.iter().map(|e| (e.index, e.t_s)).collect();
        assert_eq!(at, vec![(0, 0.0), (2, 1.0), (3, 1.5), (4, 2.0)]);
        // No periods at all: events still listed, at 0.
        assert_eq!(place_events(&[ev(1)], &[], &[])[0].t_s, 0.0);
    }

    #[test]
    fn settings_without_metadata_use_the_defaults_and_say_so() {
        let s = Settings::of(None);
        assert_eq!((s.band_frac, s.period_s, s.window_s), (0.05, 0.005, [10.0, 20.0]));
        assert!(s.note.unwrap().contains("no run metadata"));
    }
}

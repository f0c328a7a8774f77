//! From runs held in memory (periods, events, the band) and the options to a `Figure`.
//! Nothing here reads a file: `saac plot` loads its logs (`plot::logs`), the review hands
//! over its loaded runs, a simulation its periods.
//!
//! Long windows are drawn from the review's min/max overview (`review::overview`): for
//! each run the raw periods when there are at most 16 a pixel column, else the finest
//! level of buckets that fits, each bucket as its minimum and its maximum, so a spike of
//! one period survives as a bucket's extreme.

use super::chart::{Data, Figure, Marker, Panel, Series, Shade};
use super::signals::{Group, Signal};
use super::{shades, style, task_map, PlotError};
use crate::cycle::{self, Cycle, Phase};
use crate::review::overview::Overview;

/// An event to mark: its run time (not yet aligned), its name, its foxglove level.
#[derive(Debug, Clone, PartialEq)]
pub struct EventMark {
    pub t_s: f64,
    pub label: String,
    pub level: u8,
}

/// One run to draw.
#[derive(Debug, Clone)]
pub struct RunInput<'a> {
    /// The legend's name of the run (`saac plot`: file name and controllers).
    pub label: String,
    /// In time order.
    pub cycles: &'a [Cycle],
    /// The run's overview when the caller has one (the review); else built here.
    pub overview: Option<&'a Overview>,
    pub events: Vec<EventMark>,
    /// The tracking band's half-width as a fraction of f_d.
    pub band_frac: f64,
    /// The run's task as TOML (a log's "task" record): the map's extent and path.
    pub task_toml: Option<&'a str>,
    /// Run time that becomes t = 0, instead of what `Options::align` says.
    pub align_s: Option<f64>,
}

impl<'a> RunInput<'a> {
    /// A run with nothing but its periods (band ±5 %).
    pub fn new(label: impl Into<String>, cycles: &'a [Cycle]) -> RunInput<'a> {
        RunInput {
            label: label.into(),
            cycles,
            overview: None,
            events: Vec::new(),
            band_frac: 0.05,
            task_toml: None,
            align_s: None,
        }
    }
}

/// Where each run's t = 0 is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Align {
    /// Its first period.
    #[default]
    Start,
    /// Its first period out of the free phase (its start if it never touched).
    Contact,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub title: String,
    pub subtitle: String,
    /// On the aligned axis; `None`: every run whole.
    pub window_s: Option<[f64; 2]>,
    pub align: Align,
    /// `None`: every signal some run has data for in the window.
    pub signals: Option<Vec<Signal>>,
    /// `None`: 1200 wide, 240 px a time panel and 400 a map, plus the header.
    pub size_px: Option<(u32, u32)>,
    /// A vertical marker (the review's cursor), on the aligned axis.
    pub cursor_s: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            title: String::new(),
            subtitle: String::new(),
            window_s: None,
            align: Align::Start,
            signals: None,
            size_px: None,
            cursor_s: None,
        }
    }
}

/// The default width, px.
pub const WIDTH_PX: u32 = 1200;

/// Run time that becomes t = 0 for `r`.
pub fn offset_s(r: &RunInput, align: Align) -> Option<f64> {
    if let Some(a) = r.align_s {
        return Some(a);
    }
    let first = r.cycles.first()?;
    Some(match align {
        Align::Start => first.t_s,
        Align::Contact => r
            .cycles
            .iter()
            .find(|c| c.phase != Phase::Free)
            .map_or(first.t_s, |c| c.t_s),
    })
}

fn has_data(s: Signal, cycles: &[Cycle]) -> bool {
    cycles.iter().any(|c| s.value(c).is_finite())
}

/// The figure of `runs` (drawn in that order, the first one's phases shaded).
pub fn build(runs: &[RunInput], opts: &Options) -> Result<Figure, PlotError> {
    if runs.is_empty() {
        return Err(PlotError::Usage("nothing to plot: no run".into()));
    }
    let (offsets, lo, hi) = aligned(runs, opts.align)?;
    let [t0, t1] = opts.window_s.unwrap_or([lo, hi]);
    let windows = windows(runs, &offsets, [t0, t1], [lo, hi], opts.align)?;
    // One period alone still gets a time axis.
    let x_range = if t1 > t0 { [t0, t1] } else { [t0, t0 + 1e-3] };
    let task_maps: Vec<Option<(String, super::chart::Map)>> = runs
        .iter()
        .zip(&windows)
        .map(|(r, w)| task_map::of(r.task_toml, w, r.band_frac))
        .collect();
    let signals = chosen_signals(opts, &windows, &task_maps);
    let time_groups: Vec<Group> = Group::TIME
        .into_iter()
        .filter(|g| signals.iter().any(|s| s.group() == *g))
        .collect();
    let maps = signals.contains(&Signal::TaskMap);
    let n_maps = if maps {
        task_maps.iter().flatten().count()
    } else {
        0
    };
    let (width_px, height_px) = opts.size_px.unwrap_or((
        WIDTH_PX,
        50 + 240 * time_groups.len().max(1) as u32 + 400 * n_maps as u32,
    ));
    // Pixel columns of a time panel's data (less the axis and the legend), a fourth of
    // which is the overview's "columns" of 64 samples: 16 samples a pixel column.
    let columns = (width_px as usize * 3 / 5 / 4).max(1);
    let built = built_overviews(runs);
    let samples = decimated(runs, &built, &offsets, [t0, t1], columns);
    let markers = markers(runs, &offsets, x_range, opts.cursor_s);
    let shades = windows
        .first()
        .map_or_else(Vec::new, |w| shades::phases(w, offsets[0]));
    let mut panels = time_panels(
        runs,
        &offsets,
        &samples,
        &signals,
        &time_groups,
        (&shades, &markers),
    );
    if maps {
        panels.extend(map_panels(runs, task_maps));
    }
    if panels.is_empty() {
        return Err(PlotError::Data(
            "nothing to plot: no run has the signals asked for".into(),
        ));
    }
    Ok(Figure {
        title: opts.title.clone(),
        subtitle: opts.subtitle.clone(),
        x_label: x_label(runs, opts.align),
        x_range,
        shade_title: match runs {
            [_, _, ..] if !shades.is_empty() => format!("phases of {}:", runs[0].label),
            _ => String::new(),
        },
        panels,
        width_px,
        height_px,
    })
}

/// The window `[t0, t1]` (aligned) of each run in its own time; an error when it holds
/// no period of any run (they span `[lo, hi]`).
fn windows<'a>(
    runs: &[RunInput<'a>],
    offsets: &[f64],
    [t0, t1]: [f64; 2],
    [lo, hi]: [f64; 2],
    align: Align,
) -> Result<Vec<&'a [Cycle]>, PlotError> {
    let windows: Vec<&[Cycle]> = runs
        .iter()
        .zip(offsets)
        .map(|(r, off)| cycle::window(r.cycles, t0 + off, t1 + off))
        .collect();
    if windows.iter().all(|w| w.is_empty()) {
        return Err(PlotError::Data(format!(
            "the window {t0}–{t1} s holds no period of any run (they span {lo:.3}–{hi:.3} s{})",
            if align == Align::Contact {
                " from contact"
            } else {
                ""
            }
        )));
    }
    Ok(windows)
}

/// The signals asked for, else every one some run has data for in its window.
fn chosen_signals(
    opts: &Options,
    windows: &[&[Cycle]],
    task_maps: &[Option<(String, super::chart::Map)>],
) -> Vec<Signal> {
    match &opts.signals {
        Some(s) => s.clone(),
        None => Signal::ALL
            .into_iter()
            .filter(|&s| match s {
                Signal::TaskMap => task_maps.iter().any(Option::is_some),
                _ => windows.iter().any(|w| has_data(s, w)),
            })
            .collect(),
    }
}

/// A map panel per run that has a task map.
fn map_panels(runs: &[RunInput], task_maps: Vec<Option<(String, super::chart::Map)>>) -> Vec<Panel> {
    let mut panels = Vec::new();
    for (r, m) in runs.iter().zip(task_maps) {
        if let Some((title, map)) = m {
            let mut p = Panel::new(
                format!("{title} · {}: mean |e_f| where the tool pressed", r.label),
                "lateral y, m",
            );
            p.map = Some(map);
            panels.push(p);
        }
    }
    panels
}

fn x_label(runs: &[RunInput], align: Align) -> String {
    match (align, runs.iter().any(|r| r.align_s.is_some())) {
        (_, true) | (Align::Contact, _) => "time from contact, s".into(),
        (Align::Start, false) => "time, s".into(),
    }
}

/// Each run's offset (run time of its t = 0) and the aligned span of them all.
fn aligned(runs: &[RunInput], align: Align) -> Result<(Vec<f64>, f64, f64), PlotError> {
    let mut offsets = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in runs {
        let (Some(off), Some(first), Some(last)) = (offset_s(r, align), r.cycles.first(), r.cycles.last())
        else {
            return Err(PlotError::Data(format!("{}: no periods to plot", r.label)));
        };
        lo = lo.min(first.t_s - off);
        hi = hi.max(last.t_s - off);
        offsets.push(off);
    }
    Ok((offsets, lo, hi))
}

/// The runs' events in the window, coloured by level (one run) or by run, and the cursor.
fn markers(runs: &[RunInput], offsets: &[f64], x_range: [f64; 2], cursor_s: Option<f64>) -> Vec<Marker> {
    let mut markers = Vec::new();
    for (k, (r, off)) in runs.iter().zip(offsets).enumerate() {
        for e in &r.events {
            let x = e.t_s - off;
            if x >= x_range[0] && x <= x_range[1] {
                let colour = match (runs.len(), e.level >= 3) {
                    (1, true) => style::EVENT_WARN,
                    (1, false) => style::EVENT_INFO,
                    _ => style::lighter(style::run_colour(k)),
                };
                markers.push(Marker {
                    x,
                    label: e.label.clone(),
                    colour,
                });
            }
        }
    }
    if let Some(c) = cursor_s {
        markers.push(Marker {
            x: c,
            label: format!("cursor {c:.3} s"),
            colour: style::CURSOR,
        });
    }
    markers
}

/// The overviews `build` makes for runs that come without one.
fn built_overviews(runs: &[RunInput]) -> Vec<Option<Overview>> {
    runs.iter()
        .map(|r| r.overview.is_none().then(|| Overview::of(r.cycles)))
        .collect()
}

/// Each run's samples of the window `[t0, t1]` (aligned): its overview's min/max buckets,
/// or its raw periods when they are few enough for `columns`.
fn decimated<'a>(
    runs: &[RunInput<'a>],
    built: &'a [Option<Overview>],
    offsets: &[f64],
    [t0, t1]: [f64; 2],
    columns: usize,
) -> Vec<&'a [Cycle]> {
    runs.iter()
        .zip(built)
        .zip(offsets)
        .map(|((r, own), off)| {
            let o = r.overview.or(own.as_ref());
            o.map_or(&[][..], |o| o.samples(r.cycles, t0 + off, t1 + off, columns))
        })
        .collect()
}

/// A panel per group of signals, every run's series in it, the shades and markers on each.
fn time_panels(
    runs: &[RunInput],
    offsets: &[f64],
    samples: &[&[Cycle]],
    signals: &[Signal],
    groups: &[Group],
    (shades, markers): (&[Shade], &[Marker]),
) -> Vec<Panel> {
    let mut panels = Vec::new();
    for &g in groups {
        let (title, y_label) = g.labels();
        let mut p = Panel::new(title, y_label);
        let mut estimates = Vec::new();
        for (k, (r, s)) in runs.iter().zip(samples).enumerate() {
            for &sig in signals.iter().filter(|s| s.group() == g) {
                if sig == Signal::FHat {
                    estimates.push(p.series.len());
                }
                p.series.push(series(sig, r, k, runs.len(), s, offsets[k]));
            }
        }
        fit_force_range(&mut p, &estimates);
        // Asked for, but not in these logs (an arm's joints in a simulator's log): the
        // panel stays, labelled, and says so rather than show a blank grid.
        if p.y_extent().is_none() {
            p.title = format!("{title} (no data in this window)");
        }
        p.shades = shades.to_vec();
        p.markers = markers.to_vec();
        panels.push(p);
    }
    panels
}

/// The force panel's y range follows f_e, f_d and its band: f̂_e = k̂(x̂ − x), which runs
/// far below zero once the tool is off the part, would squash the tracking into a line.
/// So f̂_e (the series at `estimates`) is clipped at the panel's edges instead. A panel
/// of f̂_e alone keeps its own extent.
fn fit_force_range(p: &mut Panel, estimates: &[usize]) {
    if estimates.is_empty() {
        return;
    }
    let measured = p
        .series
        .iter()
        .enumerate()
        .filter(|(i, _)| !estimates.contains(i))
        .map(|(_, s)| s);
    let Some(e) = super::chart::extent(measured) else {
        return;
    };
    let (lo, hi) = super::paint::padded(Some(e));
    p.y_range = Some((lo, hi));
    for &i in estimates {
        if let Data::Line(pts) = &mut p.series[i].data {
            for (_, y) in pts.iter_mut().filter(|(_, y)| y.is_finite()) {
                *y = y.clamp(lo, hi);
            }
        }
    }
}

/// A signal's value as drawn at `c`: f̂_e is 0 out of contact, where no contact force
/// can be negative (it is k̂(x̂ − x), a spring the tool no longer touches).
fn drawn(sig: Signal, c: &Cycle) -> f64 {
    match sig {
        Signal::FHat if c.phase == Phase::Free => 0.0,
        s => s.drawn(c),
    }
}

fn series(sig: Signal, r: &RunInput, k: usize, runs: usize, samples: &[Cycle], off: f64) -> Series {
    let name = match sig {
        Signal::Band => format!("f_d ± {} %", super::paint::tick(r.band_frac * 100.0)),
        s => s.name().to_string(),
    };
    let label = if runs > 1 {
        format!("{name} · {}", r.label)
    } else {
        name
    };
    let data = if sig == Signal::Band {
        let b = r.band_frac;
        Data::Band(
            samples
                .iter()
                .map(|c| {
                    let (a, z) = (c.f_d_n * (1.0 - b), c.f_d_n * (1.0 + b));
                    (c.t_s - off, a.min(z), a.max(z))
                })
                .collect(),
        )
    } else {
        Data::Line(samples.iter().map(|c| (c.t_s - off, drawn(sig, c))).collect())
    };
    Series {
        label,
        data,
        style: style::of(sig, k, runs),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyc(t_s: f64, phase: Phase, f_e_n: f64, f_hat_n: f64) -> Cycle {
        Cycle {
            t_s,
            phase,
            f_e_n,
            f_d_n: 10.0,
            f_hat_n,
            ..Cycle::default()
        }
    }

    fn force_panel(cycles: &[Cycle], signals: Vec<Signal>) -> Panel {
        let opts = Options {
            signals: Some(signals),
            ..Options::default()
        };
        let fig = build(&[RunInput::new("run", cycles)], &opts).expect("a figure");
        fig.panels.into_iter().next().expect("the force panel")
    }

    fn line(p: &Panel, label: &str) -> Vec<f64> {
        let s = p.series.iter().find(|s| s.label == label).expect("the series");
        match &s.data {
            Data::Line(pts) => pts.iter().map(|&(_, y)| y).collect(),
            Data::Band(_) => panic!("{label} is a band"),
        }
    }

    /// A console run that retracts: f̂_e = k̂(x̂ − x) at −125 N off the part.
    #[test]
    fn the_force_panel_follows_f_e_f_d_and_the_band_and_clips_f_hat() {
        let cycles = [
            cyc(0.000, Phase::Free, 0.0, -125.0),
            cyc(0.005, Phase::Contact, 5.0, 30.0),
            cyc(0.010, Phase::Tracking, 10.4, -5.0),
            cyc(0.015, Phase::Tracking, 9.8, 10.0),
            cyc(0.020, Phase::Free, 0.0, -125.0),
        ];
        let p = force_panel(&cycles, vec![Signal::FE, Signal::FD, Signal::Band, Signal::FHat]);
        // f_e spans 0–10.4 N, the band ±5 % of 10 N 9.5–10.5 N: 0–10.5 N, padded by
        // 6 % of 10.5 = 0.63 N each side.
        let (lo, hi) = p.y_range.expect("the force panel sets its range");
        assert!(
            (lo - -0.63).abs() < 1e-12 && (hi - 11.13).abs() < 1e-12,
            "{lo} {hi}"
        );
        // Out of contact 0; in contact clipped at the edges (30 → 11.13, −5 → −0.63).
        let f_hat = line(&p, "f_hat_e");
        let want = [0.0, 11.13, -0.63, 10.0, 0.0];
        assert_eq!(f_hat.len(), want.len());
        for (got, want) in f_hat.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{f_hat:?}");
        }
        // The measured force is drawn as it is.
        assert_eq!(line(&p, "f_e"), [0.0, 5.0, 10.4, 9.8, 0.0]);
    }

    #[test]
    fn f_hat_alone_keeps_its_own_extent() {
        let cycles = [
            cyc(0.000, Phase::Contact, 5.0, 30.0),
            cyc(0.005, Phase::Tracking, 10.0, -5.0),
        ];
        let p = force_panel(&cycles, vec![Signal::FHat]);
        assert_eq!(p.y_range, None);
        assert_eq!(p.y_extent(), Some((-5.0, 30.0)));
    }
}

//! The figures of `saac figures`, as `plot::chart` figures: AAC against SAAC on the same
//! axes, as the paper draws them, with the set-point, its ±band and the true values.

use crate::cycle::{ControllerKind, Cycle};
use crate::plot::chart::{Dash, Data, Figure, Marker, Panel, Rgb, Series, Style};

use super::cases::{Case, S4_ERROR_SPAN_S};
use super::simulate::SimRun;

/// The size of every figure, px: wide enough for 20 s of a 5 ms loop at 2 px a column.
pub const WIDTH_PX: u32 = 960;
pub const HEIGHT_PX: u32 = 420;

const BLACK: Rgb = Rgb(0, 0, 0);
const GREY: Rgb = Rgb(120, 120, 120);

/// AAC blue, SAAC red (and AC green): the same in every figure.
fn colour(c: ControllerKind) -> Rgb {
    match c {
        ControllerKind::Aac => Rgb(31, 119, 180),
        ControllerKind::Saac => Rgb(214, 39, 40),
        ControllerKind::Ac => Rgb(44, 160, 44),
    }
}

fn solid(colour: Rgb) -> Style {
    Style {
        colour,
        width: 2,
        dash: Dash::Solid,
    }
}

fn dashed(colour: Rgb) -> Style {
    Style {
        colour,
        width: 1,
        dash: Dash::Dashed,
    }
}

fn name(c: ControllerKind) -> String {
    c.to_string().to_uppercase()
}

/// `f` of the periods in `span`: the review's min/max overview of them for the figure's
/// width (a paper run's 4000 periods are few enough to be drawn whole).
fn points(r: &SimRun, span: (f64, f64), f: fn(&Cycle) -> f64) -> Vec<(f64, f64)> {
    r.overview
        .samples(&r.cycles, span.0, span.1, WIDTH_PX as usize)
        .iter()
        .map(|c| (c.t_s, f(c)))
        .collect()
}

fn line(r: &SimRun, span: (f64, f64), f: fn(&Cycle) -> f64) -> Data {
    Data::Line(points(r, span, f))
}

fn figure(title: String, subtitle: String, span: (f64, f64), panels: Vec<Panel>) -> Figure {
    Figure {
        title,
        subtitle,
        x_label: "time, s".into(),
        x_range: [span.0, span.1],
        shade_title: String::new(),
        panels,
        width_px: WIDTH_PX,
        height_px: HEIGHT_PX,
    }
}

fn subtitle(case: &Case, runs: &[SimRun]) -> String {
    let seed = runs.first().map_or(0, |r| r.profile.sim.seed);
    format!(
        "profiles/{}, the shipped simulator (seed {seed}); paper: Liu & Li 2023",
        case.profile
    )
}

/// The contact force of each run, the set-point and its ±band; each run's settling as a
/// marker.
pub fn force(case: &Case, runs: &[SimRun]) -> Figure {
    let span = case.force_span_s;
    let mut p = Panel::new("contact force f_e", "force, N");
    if let Some(r) = runs.first() {
        let band = r.profile.phase.band_frac;
        let lo_hi: Vec<(f64, f64, f64)> = points(r, span, |c| c.f_d_n)
            .into_iter()
            .map(|(t, f_d)| (t, f_d * (1.0 - band), f_d * (1.0 + band)))
            .collect();
        p.series.push(Series {
            label: format!("f_d ± {:.0} %", band * 100.0),
            data: Data::Band(lo_hi),
            style: dashed(GREY),
        });
        p.series.push(Series {
            label: "f_d".into(),
            data: line(r, span, |c| c.f_d_n),
            style: dashed(BLACK),
        });
    }
    for r in runs {
        p.series.push(Series {
            label: name(r.controller),
            data: line(r, span, |c| c.f_e_n),
            style: solid(colour(r.controller)),
        });
        if let (Some(c), Some(s)) = (r.metrics.t_contact_s, r.metrics.t_settle_from_start_s) {
            p.markers.push(Marker {
                x: s,
                label: format!(
                    "{} settled {:.2} s (contact {:.2} s)",
                    name(r.controller),
                    s - c,
                    c
                ),
                colour: colour(r.controller),
            });
        }
    }
    figure(
        format!("{}: force, AAC against SAAC", case.title),
        subtitle(case, runs),
        span,
        vec![p],
    )
}

/// k̂_e and x̂_e of each run against the simulator's true k_e(t) and x_e.
pub fn estimates(case: &Case, runs: &[SimRun]) -> Figure {
    let span = case.force_span_s;
    let mut k = Panel::new("stiffness estimate k̂_e", "stiffness, N/m");
    let mut x = Panel::new("rest-position estimate x̂_e", "position, m");
    if let Some(r) = runs.first() {
        let sim = &r.profile.sim;
        let true_k: Vec<(f64, f64)> = points(r, span, |c| c.t_s)
            .into_iter()
            .map(|(t, _)| (t, sim.stiffness.at(t)))
            .collect();
        k.series.push(Series {
            label: "true k_e".into(),
            data: Data::Line(true_k),
            style: dashed(BLACK),
        });
        x.series.push(Series {
            label: "true x_e".into(),
            data: Data::Line(vec![(span.0, sim.x_e_m), (span.1, sim.x_e_m)]),
            style: dashed(BLACK),
        });
    }
    for r in runs {
        k.series.push(Series {
            label: name(r.controller),
            data: line(r, span, |c| c.k_hat_n_per_m),
            style: solid(colour(r.controller)),
        });
        x.series.push(Series {
            label: name(r.controller),
            data: line(r, span, |c| c.x_hat_m),
            style: solid(colour(r.controller)),
        });
    }
    figure(
        format!("{}: estimate convergence", case.title),
        subtitle(case, runs),
        span,
        vec![k, x],
    )
}

/// S4's force error over its steady window, 10–20 s: SAAC's band inside AAC's.
pub fn error(case: &Case, runs: &[SimRun]) -> Figure {
    let span = S4_ERROR_SPAN_S;
    let mut p = Panel::new("force error e_f = f_d − f_e", "force error, N");
    for r in runs {
        let mse = r
            .metrics
            .mse_n2
            .map_or_else(String::new, |m| format!(", MSE {m:.4} N²"));
        let max = r
            .metrics
            .max_abs_error_n
            .map_or_else(String::new, |m| format!(", max |e_f| {m:.3} N"));
        p.series.push(Series {
            label: format!("{}{max}{mse}", name(r.controller)),
            data: line(r, span, |c| c.e_f_n),
            style: solid(colour(r.controller)),
        });
    }
    figure(
        format!("{}: force error over {}–{} s", case.title, span.0, span.1),
        subtitle(case, runs),
        span,
        vec![p],
    )
}

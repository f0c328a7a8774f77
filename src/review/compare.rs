//! Two runs, or two segments, side by side: each one's force trace on a common time axis
//! with t = 0 at its own contact, and its figures.

use std::path::PathBuf;

use crate::cycle::Cycle;
use crate::review::run::RunData;

/// What is marked for a compare: a whole run, or one of its segments.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mark {
    pub path: PathBuf,
    pub segment: Option<usize>,
}

/// The figures a compare puts side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// `name` or `name § 2`.
    pub label: String,
    pub part: String,
    pub profile: String,
    pub controllers: String,
    /// What MSE and max |e_f| are over.
    pub window: String,
    pub t_contact_s: Option<f64>,
    pub t_settle_s: Option<f64>,
    pub overshoot_n: f64,
    pub mse_n2: Option<f64>,
    pub max_abs_error_n: Option<f64>,
    /// MSE against the simulator's true force over the same window (whole runs only).
    pub true_mse_n2: Option<f64>,
}

/// One side of a compare, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Side {
    pub figures: Figures,
    /// Index range of its periods in its run.
    pub range: (usize, usize),
    /// Run time that becomes t = 0: the contact, or the start without one.
    pub align_s: f64,
    pub aligned_at_contact: bool,
}

/// The side for `mark`, from its loaded run; `None` if the run has no such segment or is
/// not loaded.
pub fn side(run: &RunData, mark: &Mark) -> Option<Side> {
    let f = run.finished.as_ref()?;
    let profile = f.settings.profile.clone().unwrap_or_else(|| "?".into());
    let name = run.file_name();
    match mark.segment {
        None => {
            let m = &f.metrics;
            let controllers = std::iter::once(m.controller.to_string())
                .chain(m.switches.iter().map(|s| s.to.to_string()))
                .collect::<Vec<_>>()
                .join("→");
            let (t0, _) = run.span_s();
            Some(Side {
                figures: Figures {
                    label: name,
                    part: "whole run".into(),
                    profile,
                    controllers,
                    window: m.window_text(),
                    t_contact_s: m.t_contact_s,
                    t_settle_s: m.t_settle_s,
                    overshoot_n: m.overshoot_n,
                    mse_n2: m.mse_n2,
                    max_abs_error_n: m.max_abs_error_n,
                    true_mse_n2: m.true_force.map(|t| t.mse_n2),
                },
                range: (0, run.cycles.len()),
                align_s: m.t_contact_s.unwrap_or(t0),
                aligned_at_contact: m.t_contact_s.is_some(),
            })
        }
        Some(i) => {
            let s = f.segments.get(i)?;
            let window = match s.steady_s {
                _ if s.on_path => "the path".into(),
                Some([a, b]) => format!("steady {a:.2}–{b:.2} s"),
                None => "never settled".into(),
            };
            Some(Side {
                figures: Figures {
                    label: format!("{name} § {}", i + 1),
                    part: format!("segment {} ({:.2}–{:.2} s)", i + 1, s.t0_s, s.t1_s),
                    profile,
                    controllers: s.controller.to_string(),
                    window,
                    t_contact_s: s.t_contact_s,
                    t_settle_s: s.t_settle_s,
                    overshoot_n: s.overshoot_n,
                    mse_n2: s.mse_n2,
                    max_abs_error_n: s.max_abs_error_n,
                    true_mse_n2: None,
                },
                range: (s.start, s.end),
                align_s: s.t0_s + s.t_contact_s.unwrap_or(0.0),
                aligned_at_contact: s.t_contact_s.is_some(),
            })
        }
    }
}

/// The span of a side on the aligned axis.
pub fn aligned_span(run: &RunData, side: &Side) -> Option<(f64, f64)> {
    let part = run.cycles.get(side.range.0..side.range.1)?;
    Some((part.first()?.t_s - side.align_s, part.last()?.t_s - side.align_s))
}

/// The samples of both sides in an aligned window, merged in time order, each shifted
/// to the aligned axis and tagged in `n` with its side (0 or 1): one slice for one chart.
/// Drawn from each run's overview, so its length is bounded by `columns`, not the runs.
pub fn merged(sides: [(&RunData, &Side); 2], t0_s: f64, t1_s: f64, columns: usize) -> Vec<Cycle> {
    let mut parts: [Vec<Cycle>; 2] = [Vec::new(), Vec::new()];
    for (tag, (run, side)) in sides.into_iter().enumerate() {
        let Some(part) = run.cycles.get(side.range.0..side.range.1) else {
            continue;
        };
        let (Some(first), Some(last)) = (part.first(), part.last()) else {
            continue;
        };
        // The window in the run's own time, cut to the side's part.
        let a = (t0_s + side.align_s).max(first.t_s);
        let b = (t1_s + side.align_s).min(last.t_s);
        if a.is_nan() || b.is_nan() || a > b {
            continue;
        }
        parts[tag] = run
            .overview
            .samples(&run.cycles, a, b, columns)
            .iter()
            .map(|c| Cycle {
                n: tag as u64,
                t_s: c.t_s - side.align_s,
                ..*c
            })
            .collect();
    }
    let [a, b] = parts;
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let take_a = j >= b.len() || (i < a.len() && a[i].t_s <= b[j].t_s);
        if take_a {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::{ControllerKind, Phase};
    use crate::log::LogContents;

    /// A run whose force steps to 10 N at `contact_s` (0.1 s periods).
    fn run(name: &str, contact_s: f64, controller: ControllerKind) -> RunData {
        let cycles: Vec<Cycle> = (0..100)
            .map(|n| {
                let t = n as f64 * 0.1;
                let touching = t >= contact_s;
                Cycle {
                    n,
                    t_s: t,
                    f_d_n: 10.0,
                    f_e_n: if touching { 10.0 } else { 0.0 },
                    phase: if touching { Phase::Contact } else { Phase::Free },
                    controller,
                    ..Cycle::default()
                }
            })
            .collect();
        let contents = LogContents {
            meta: None,
            cycle_log_times_ns: (0..100).collect(),
            cycles,
            events: vec![],
            complete: true,
            recovered_note: None,
            report_json: None,
            can_frames: vec![],
        };
        RunData::loaded(std::path::Path::new(name), contents)
    }

    #[test]
    fn sides_align_at_contact_and_merge_in_time_order() {
        let a = run("a.mcap", 2.0, ControllerKind::Aac);
        let b = run("b.mcap", 3.5, ControllerKind::Saac);
        let whole = |p: &str| Mark {
            path: p.into(),
            segment: None,
        };
        let sa = side(&a, &whole("a.mcap")).unwrap();
        let sb = side(&b, &whole("b.mcap")).unwrap();
        assert_eq!((sa.align_s, sb.align_s), (2.0, 3.5));
        assert!(sa.aligned_at_contact);
        assert_eq!(sa.figures.controllers, "aac");
        assert_eq!(aligned_span(&a, &sa), Some((-2.0, 7.9)));
        assert_eq!(aligned_span(&b, &sb).map(|s| s.0), Some(-3.5));
        let m = merged([(&a, &sa), (&b, &sb)], -1.0, 1.0, 100);
        // A: run time 1.0..=3.0, B: 2.5..=4.5: 21 periods each (up to float rounding of
        // the ends), merged with time never going back.
        assert!(m.windows(2).all(|w| w[0].t_s <= w[1].t_s));
        let count = |tag| m.iter().filter(|c| c.n == tag).count();
        assert!(
            (20..=21).contains(&count(0)) && (20..=21).contains(&count(1)),
            "{m:?}"
        );
        // Both step to 10 N at aligned t = 0.
        for tag in [0, 1] {
            let first_touch = m.iter().find(|c| c.n == tag && c.f_e_n > 5.0).unwrap();
            assert!(first_touch.t_s.abs() < 1e-9, "{tag}: {}", first_touch.t_s);
        }
    }

    #[test]
    fn a_segment_side_uses_its_own_range_and_figures() {
        let a = run("a.mcap", 2.0, ControllerKind::Aac);
        let s = side(
            &a,
            &Mark {
                path: "a.mcap".into(),
                segment: Some(0),
            },
        )
        .unwrap();
        assert_eq!(s.range, (0, 100));
        assert_eq!(s.figures.label, "a.mcap § 1");
        assert_eq!(s.align_s, 2.0);
        assert!(side(
            &a,
            &Mark {
                path: "a.mcap".into(),
                segment: Some(5)
            }
        )
        .is_none());
    }
}

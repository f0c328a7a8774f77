//! The end-of-run report: the metrics plus where the run came from, as text or JSON.

mod segments_text;

use serde::{Deserialize, Serialize};

use crate::metrics::segments::Segment;
use crate::metrics::Metrics;
pub use segments_text::cause_text;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub profile: String,
    #[serde(flatten)]
    pub metrics: Metrics,
    /// What the run could not do but carried on without (e.g. SCHED_FIFO refused).
    pub warnings: Vec<String>,
    /// The log file, or null with `--no-log`.
    pub log: Option<String>,
    /// The run cut at Start, switches and f_d commands (`metrics::segments`), each with
    /// its figures from its own start. Absent from reports written before it was added.
    #[serde(default)]
    pub segments: Vec<Segment>,
    /// The simulated sensor's noise power, where the cell is the simulator.
    #[serde(default)]
    pub sensor_noise: Option<NoiseFloor>,
}

/// The floor the simulated sensor's noise puts under a sensed MSE.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// `a²/3`: the variance of uniform noise on `[−a, a]`.
    pub uniform_n2: f64,
    /// The same after the sensor's first-order filter sampled once a period (smoothing
    /// factor `c`): `a²/3 · c/(2 − c)`, the variance of white noise through that filter.
    pub filtered_n2: f64,
}

impl NoiseFloor {
    /// The profile's simulated sensor, or `None` for a cell whose force is not simulated.
    pub fn of(p: &crate::profile::Profile) -> Option<NoiseFloor> {
        if !p.cell.is_sim() {
            return None;
        }
        let s = &p.sim.sensor;
        let uniform_n2 = s.noise_n * s.noise_n / 3.0;
        let c = crate::sim::sensor::smoothing(s.cutoff_hz, p.control.period_s);
        Some(NoiseFloor {
            uniform_n2,
            filtered_n2: uniform_n2 * c / (2.0 - c),
        })
    }
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.4} {unit}"))
}

impl Report {
    pub fn to_json(&self) -> String {
        // A report is plain data: serialising it cannot fail.
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
    }

    pub fn to_text(&self) -> String {
        let m = &self.metrics;
        let mut text = String::new();
        let s = &mut text;
        line(s, "profile", self.profile.clone());
        line(s, "controller", m.controller.to_string());
        line(
            s,
            "duration",
            format!("{:.3} s ({} periods)", m.duration_s, m.cycles),
        );
        self.figures_text(s);
        line(s, "k̂_e final", format!("{:.3} N/m", m.k_hat_final));
        line(s, "x̂_e final", format!("{:.6} m", m.x_hat_final));
        line(s, "faults", m.faults_text());
        if !m.switches.is_empty() {
            let sw = m
                .switches
                .iter()
                .map(|w| format!("{}→{} at {:.3} s", w.from, w.to, w.t_s))
                .collect::<Vec<_>>();
            line(s, "switches", sw.join(", "));
        }
        timing_text(s, &m.timing);
        for w in &self.warnings {
            line(s, "warning", w.clone());
        }
        line(s, "log", self.log.clone().unwrap_or_else(|| "none".into()));
        if let Some(t) = m.task_final {
            let how = match t {
                crate::cycle::TaskState::Done => "done".to_string(),
                crate::cycle::TaskState::Aborted => "aborted".to_string(),
                other => format!("not finished ({} at the end of the run)", other.name()),
            };
            s.push_str(&format!("{:<22} {how}\n", "task"));
        }
        s.push_str(&segments_text::table(&self.segments));
        passes_text(s, &m.passes);
        text
    }

    /// The figures over the window, or why there are none for the whole run.
    fn figures_text(&self, s: &mut String) {
        let m = &self.metrics;
        if m.waited_for_start && !m.window_on_path {
            // From t = 0 these would time the wait for Start: the segments below have them.
            line(
                s,
                "window",
                "none: the run waited for Start; figures by segment below".into(),
            );
        } else {
            line(s, "contact at", opt(m.t_contact_s, "s"));
            line(s, "settled after contact", opt(m.t_settle_s, "s"));
            line(s, "settled from start", opt(m.t_settle_from_start_s, "s"));
            line(s, "overshoot", format!("{:.4} N", m.overshoot_n));
            line(
                s,
                "window",
                if m.window_on_path {
                    format!("the path, {} periods", m.window_cycles)
                } else {
                    format!(
                        "[{}, {}] s, {} periods",
                        m.window_s[0], m.window_s[1], m.window_cycles
                    )
                },
            );
            line(s, "MSE", opt(m.mse_n2, "N²"));
            line(s, "mean |e_f|", opt(m.mean_abs_error_n, "N"));
            line(s, "max |e_f|", opt(m.max_abs_error_n, "N"));
            if let Some(t) = &m.true_force {
                line(
                    s,
                    "MSE, true force",
                    format!("{:.4e} N² ({} periods)", t.mse_n2, t.periods),
                );
                line(s, "mean |e|, true force", format!("{:.4} N", t.mean_abs_error_n));
                line(s, "max |e|, true force", format!("{:.4} N", t.max_abs_error_n));
                line(
                    s,
                    "sensor error f_e−f",
                    format!("{:.4e} N² mean square", t.sensor_mse_n2),
                );
            }
            if let Some(n) = &self.sensor_noise {
                line(
                    s,
                    "sensor noise floor",
                    format!(
                        "a²/3 = {:.4e} N², after its filter {:.4e} N²",
                        n.uniform_n2, n.filtered_n2
                    ),
                );
            }
        }
    }
}

fn line(s: &mut String, k: &str, v: String) {
    s.push_str(&format!("{k:<22} {v}\n"));
}

fn timing_text(s: &mut String, t: &crate::metrics::Timing) {
    line(
        s,
        "period error",
        format!(
            "p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            t.period_error_p50_us, t.period_error_p99_us, t.period_error_max_us
        ),
    );
    line(
        s,
        "compute",
        format!(
            "p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            t.compute_p50_us, t.compute_p99_us, t.compute_max_us
        ),
    );
    line(
        s,
        "compute stages p99",
        format!(
            "read {:.1} µs, step {:.1} µs, write {:.1} µs",
            t.read_p99_us, t.step_p99_us, t.write_p99_us
        ),
    );
    line(s, "missed deadlines", t.missed_deadlines.to_string());
    line(
        s,
        "dropped periods",
        format!("log {}, viewers {}", t.dropped, t.viewer_dropped),
    );
}

fn passes_text(s: &mut String, passes: &[crate::metrics::passes::PassMetrics]) {
    if !passes.is_empty() {
        s.push_str("pass   start s   time s   mean |e_f| N   max |e_f| N   contact losses\n");
        for p in passes {
            s.push_str(&format!(
                "{:>4} {:>9.3} {:>8.3} {:>14.4} {:>13.4} {:>16}\n",
                p.pass, p.t_start_s, p.duration_s, p.mean_abs_error_n, p.max_abs_error_n, p.contact_losses
            ));
        }
    }
}

/// `saac report LOG`: the same report, recomputed from the log with the same code.
pub fn from_log(path: &std::path::Path, window_s: Option<[f64; 2]>) -> anyhow::Result<Report> {
    Ok(from_log_full(path, window_s)?.0)
}

/// The report with what it was computed from: the log's contents and its profile.
pub fn from_log_full(
    path: &std::path::Path,
    window_s: Option<[f64; 2]>,
) -> anyhow::Result<(Report, crate::log::LogContents, crate::profile::Profile)> {
    use anyhow::Context;
    let contents = crate::log::read_log(path, true)?;
    if contents.cycles.is_empty() {
        // Figures of no periods would be NaN and zeros. One line: the recovery's note, if
        // any, is why.
        let why = contents
            .recovered_note
            .as_ref()
            .map_or_else(String::new, |n| format!(" ({n})"));
        anyhow::bail!(
            "{}: the log holds no control periods: nothing to report{why}",
            path.display()
        );
    }
    if let Some(note) = &contents.recovered_note {
        eprintln!("warning: {}: {note}", path.display());
    }
    let toml_text = contents
        .meta
        .as_ref()
        .map(|m| m.profile_resolved_toml.clone())
        .with_context(|| format!("{}: the log has no profile metadata", path.display()))?;
    let profile = crate::profile::parse(&toml_text, std::path::Path::new("(logged profile)"))?;
    let window = window_s.unwrap_or(profile.metrics.window);
    let segments = crate::metrics::segments::of_log(
        &contents,
        profile.phase.band_frac,
        profile.control.period_s,
        profile.set_point.f_d_n,
    );
    let mut acc =
        crate::metrics::MetricsAccumulator::new(window, profile.phase.band_frac, profile.control.period_s);
    for c in &contents.cycles {
        acc.push(c);
    }
    let metrics = acc.finish();
    // A refused command and a drive's fault too; of a refusal the log keeps only the name
    // ("refused fd"), not the value and reason the run's own report gives.
    let mut warnings: Vec<String> = contents
        .events
        .iter()
        .filter(|e| ["warning", "refused", "drive"].contains(&e.name.as_str()))
        .map(|e| e.message.clone())
        .collect();
    if let Some(w) = empty_window(&metrics, &contents.cycles) {
        eprintln!("warning: {}: {w}", path.display());
        warnings.push(w);
    }
    let report = Report {
        profile: profile.name.clone(),
        metrics,
        warnings,
        log: Some(path.display().to_string()),
        segments,
        sensor_noise: NoiseFloor::of(&profile),
    };
    Ok((report, contents, profile))
}

/// A time window that holds none of the log's periods (e.g. 30:40 on a 20 s run): its
/// figures are empty, which the report would otherwise show without a word.
fn empty_window(m: &Metrics, cycles: &[crate::cycle::Cycle]) -> Option<String> {
    let (Some(first), Some(last)) = (cycles.first(), cycles.last()) else {
        return None;
    };
    window_missed(m).then(|| {
        format!(
            "the window [{}, {}] s holds no periods: the log's periods run from {:.3} to {:.3} s",
            m.window_s[0], m.window_s[1], first.t_s, last.t_s
        )
    })
}

/// The same for a run's own report: its window missed the whole run.
pub fn empty_window_of_run(m: &Metrics) -> Option<String> {
    (m.cycles > 0 && window_missed(m)).then(|| {
        format!(
            "the window [{}, {}] s holds no periods: the run lasted {:.3} s",
            m.window_s[0], m.window_s[1], m.duration_s
        )
    })
}

/// A fixed window that took no period (a task's window is its path; a console run that
/// waited for Start has none).
fn window_missed(m: &Metrics) -> bool {
    m.window_cycles == 0 && !m.window_on_path && !m.waited_for_start
}

//! One shipped profile run in memory on the simulator, with a given controller: its
//! periods, its events and its metrics. Fast pace, fixed seed: the same on every machine.

use std::path::Path;

use crate::cycle::{ControllerKind, Cycle, Mode};
use crate::engine::build::RunPlan;
use crate::engine::sink::{Store, StoreError};
use crate::engine::{self, Pace};
use crate::event::Event;
use crate::metrics::Metrics;
use crate::profile::{self, Profile};
use crate::review::overview::Overview;

/// A simulated run, whole.
pub struct SimRun {
    pub profile: Profile,
    pub controller: ControllerKind,
    pub cycles: Vec<Cycle>,
    /// The review's min/max overview of `cycles`, for drawing them.
    pub overview: Overview,
    pub events: Vec<Event>,
    pub metrics: Metrics,
}

/// Keeps every period and event in memory (a run of the paper is 20 s: 4000 periods).
#[derive(Default)]
struct Keep {
    cycles: Vec<Cycle>,
    events: Vec<Event>,
}

impl Store for Keep {
    fn cycle(&mut self, c: &Cycle, _log_time_ns: u64) -> Result<(), StoreError> {
        self.cycles.push(*c);
        Ok(())
    }
    fn event(&mut self, e: &Event, _log_time_ns: u64) -> Result<(), StoreError> {
        self.events.push(*e);
        Ok(())
    }
}

/// Why a figure's run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("profile {path}: {reason}")]
    Profile { path: String, reason: String },
    #[error("the simulation of {profile} ({controller}) failed: {source}")]
    Run {
        profile: String,
        controller: ControllerKind,
        #[source]
        source: engine::EngineError,
    },
}

/// Loads `profiles_dir/file`.
pub fn load(profiles_dir: &Path, file: &str) -> Result<Profile, SimError> {
    let path = profiles_dir.join(file);
    profile::load(&path)
        .map(|(p, _)| p)
        .map_err(|e| SimError::Profile {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
}

/// Runs `profile` for its metrics' duration with `controller` from the start.
pub fn run(profile: &Profile, controller: ControllerKind) -> Result<SimRun, SimError> {
    let mut p = profile.clone();
    p.control.controller = controller;
    let periods = (p.metrics.duration_s / p.control.period_s).round() as u64;
    let (spec, sink) = crate::run_setup::settings(&p).build(
        RunPlan {
            backend: Box::new(crate::run_setup::simulator(&p)),
            pace: Pace::Fast,
            periods: Some(periods),
            mode: Mode::Run,
            start_epoch_ns: 0,
        },
        Keep::default(),
    );
    let failed = |source| SimError::Run {
        profile: p.name.clone(),
        controller,
        source,
    };
    let mut out = engine::run(spec, sink).map_err(failed)?;
    if let Some(e) = out.take_failure() {
        return Err(failed(e));
    }
    let metrics = out.sink.metrics.finish();
    let keep = out.sink.downstream;
    Ok(SimRun {
        profile: p,
        controller,
        overview: Overview::of(&keep.cycles),
        cycles: keep.cycles,
        events: keep.events,
        metrics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profiles() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles")
    }

    #[test]
    fn a_run_keeps_every_period_and_its_metrics_match_the_headless_simulation() {
        let p = load(&profiles(), "paper-s1.toml").unwrap();
        let r = run(&p, ControllerKind::Aac).unwrap();
        // 20 s at 5 ms.
        assert_eq!(r.cycles.len() as f64, (p.metrics.duration_s / 0.005).round());
        let mut q = p.clone();
        q.control.controller = ControllerKind::Aac;
        let m = crate::headless::simulate(&q).unwrap();
        assert_eq!(r.metrics.t_contact_s, m.t_contact_s);
        assert_eq!(r.metrics.mse_n2, m.mse_n2);
        // The phase changes are among the events, at the period they happened.
        let contact = r.metrics.t_contact_s.unwrap();
        assert!(r
            .events
            .iter()
            .any(|e| (e.t_s - contact).abs() < 1e-9 && e.name() == "phase"));
    }

    #[test]
    fn a_missing_profile_is_an_error_naming_it() {
        let e = load(&profiles(), "no-such.toml").err().unwrap().to_string();
        assert!(e.contains("no-such.toml"), "{e}");
    }
}

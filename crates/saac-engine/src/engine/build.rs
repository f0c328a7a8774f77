//! The one run builder: the core, the spec, the metrics and the sink of a run, from the
//! run's own settings (taken from the profile once, by `run_setup::settings`). Headless
//! runs, the console, the figures, the timing slice and the sweeps all build here, so a
//! run is put together one way.

use super::sink::{RunSink, Store};
use super::{Pace, RunSpec};
use crate::backend::Backend;
use crate::rt::RtSettings;
use saac_core::control::params::CoreParams;
use saac_core::control::ControlCore;
use saac_core::cycle::Mode;
use saac_core::metrics::segments::Segmenter;
use saac_core::metrics::MetricsAccumulator;

/// What a run needs: the core's parameters, how its metrics are measured, and how its
/// control thread runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    pub core: CoreParams,
    /// The steady-state window of the metrics, s from the start.
    pub metrics_window_s: [f64; 2],
    /// The tracking band, as a fraction of f_d (the metrics' and the segments').
    pub band_frac: f64,
    /// SCHED_FIFO, mlockall, pinning: applied at real-time pace only.
    pub rt: RtSettings,
    /// Settings that load but will not run well, logged at the start.
    pub warnings: Vec<&'static str>,
}

/// Where and how long a run goes.
pub struct RunPlan {
    pub backend: Box<dyn Backend>,
    pub pace: Pace,
    /// `None`: until a Stop command (the console).
    pub periods: Option<u64>,
    /// The core's first mode: `Run` headless, `Idle` in the console (it waits for Start).
    pub mode: Mode,
    /// Wall-clock epoch of the start, for log times (0: log times from the run's start).
    pub start_epoch_ns: u64,
}

impl RunSettings {
    pub fn period_s(&self) -> f64 {
        self.core.control.period_s
    }

    /// The run's metrics, empty.
    pub fn metrics(&self) -> MetricsAccumulator {
        MetricsAccumulator::new(self.metrics_window_s, self.band_frac, self.period_s())
    }

    /// The run's segments (tracking, lost, …) for the report, split by the band around f_d.
    pub fn segmenter(&self) -> Segmenter {
        Segmenter::new(self.band_frac, self.period_s(), self.core.set_point.f_d_n)
    }

    /// The spec: the core in its first mode on the plan's backend.
    pub fn spec(&self, plan: RunPlan) -> RunSpec {
        let core = ControlCore::new(&self.core, plan.mode);
        let mut spec = RunSpec::new(core, plan.backend, plan.pace, plan.periods);
        spec.start_epoch_ns = plan.start_epoch_ns;
        spec.rt = self.rt;
        spec.warnings = self.warnings.clone();
        spec
    }

    /// The spec and a sink into `store` that keeps the metrics.
    pub fn build<D: Store>(&self, plan: RunPlan, store: D) -> (RunSpec, RunSink<D>) {
        (self.spec(plan), RunSink::new(self.metrics(), store))
    }
}

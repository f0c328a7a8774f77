//! A burst of missed deadlines holds a real cell; a simulated one only warns, since its
//! time waits for the loop.

use std::path::Path;
use std::time::Duration;

use saac_console::backend::{Backend, BackendError};
use saac_console::control::{ControlCore, Feedback};
use saac_console::cycle::{Cycle, Faults, Mode};
use saac_console::engine::sink::{RunSink, Store, StoreError};
use saac_console::engine::{self, Pace, RunSpec};
use saac_console::event::{Event, EventKind};
use saac_console::metrics::MetricsAccumulator;
use saac_console::profile::{self, Profile};
use saac_console::sim::Simulator;

/// The simulator, but stalling 12 ms (more than two periods) in three periods in a row
/// from period 100, and claiming to be a real cell when asked to.
struct Stalling {
    sim: Simulator,
    n: u64,
    critical: bool,
}

impl Backend for Stalling {
    fn name(&self) -> &'static str {
        "stalling"
    }
    fn read(&mut self) -> Result<Option<Feedback>, BackendError> {
        if (100..103).contains(&self.n) {
            std::thread::sleep(Duration::from_millis(12));
        }
        self.n += 1;
        self.sim.read()
    }
    fn write(&mut self, x_c_m: f64) -> Result<(), BackendError> {
        self.sim.write(x_c_m)
    }
    fn deadline_critical(&self) -> bool {
        self.critical
    }
}

#[derive(Default)]
struct Keep {
    cycles: Vec<Cycle>,
    warnings: Vec<String>,
}

impl Store for Keep {
    fn cycle(&mut self, c: &Cycle, _: u64) -> Result<(), StoreError> {
        self.cycles.push(*c);
        Ok(())
    }
    fn event(&mut self, e: &Event, _: u64) -> Result<(), StoreError> {
        if let EventKind::Warning(w) = e.kind {
            self.warnings.push(w.to_string());
        }
        Ok(())
    }
}

fn profile() -> Profile {
    profile::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml"))
        .unwrap()
        .0
}

fn run(critical: bool) -> Keep {
    let p = profile();
    let backend = Stalling {
        sim: Simulator::new(&p.sim, p.control.period_s, p.start.x_m),
        n: 0,
        critical,
    };
    let spec = RunSpec::new(
        ControlCore::new(&p.core_params(), Mode::Run),
        Box::new(backend),
        Pace::Realtime,
        Some(200),
    );
    let acc = MetricsAccumulator::new(p.metrics.window, p.phase.band_frac, p.control.period_s);
    engine::run(spec, RunSink::new(acc, Keep::default()))
        .unwrap()
        .sink
        .downstream
}

#[test]
fn a_burst_of_missed_deadlines_holds_a_real_cell_in_the_period_it_is_seen() {
    let k = run(true);
    let n = k
        .cycles
        .iter()
        .position(|c| c.faults.contains(Faults::DEADLINE_MISS))
        .expect("burst detected");
    // Detected once three periods have started more than a period late (on this machine a
    // host stall may make it come sooner, never later than the stalls at 100–102 + 3).
    assert!(n <= 106, "detected at period {n}");
    assert!(
        k.cycles[n..]
            .iter()
            .filter(|c| c.period_error_us > 5000.0)
            .count()
            >= 1
            || n < 100
    );
    assert_eq!(
        k.cycles[n].mode,
        Mode::Hold,
        "the reaction comes in the period of detection"
    );
    let held = k.cycles[n].x_c_m;
    assert!(k.cycles[n..]
        .iter()
        .all(|c| c.x_c_m == held && c.mode == Mode::Hold));
}

#[test]
fn a_simulated_cell_only_warns() {
    let k = run(false);
    assert!(k.cycles.iter().all(|c| !c.faults.contains(Faults::DEADLINE_MISS)));
    assert!(k.cycles.iter().filter(|c| c.period_error_us > 5000.0).count() >= 3);
    assert_eq!(
        k.warnings
            .iter()
            .filter(|w| w.contains("missed-deadline burst"))
            .count(),
        1,
        "{:?}",
        k.warnings
    );
}

//! Every shipped profile runs closed-loop under each adaptive law: it reaches contact,
//! tracks, raises no fault and keeps every signal finite.

use std::path::Path;

use saac_console::control::ControlCore;
use saac_console::cycle::{ControllerKind, Cycle, Mode, Phase};
use saac_console::engine::sink::{RunSink, Store, StoreError};
use saac_console::engine::{self, Pace, RunSpec};
use saac_console::event::Event;
use saac_console::metrics::MetricsAccumulator;
use saac_console::profile;
use saac_console::sim::Simulator;

#[derive(Default)]
struct Keep(Vec<Cycle>);

impl Store for Keep {
    fn cycle(&mut self, c: &Cycle, _: u64) -> Result<(), StoreError> {
        self.0.push(*c);
        Ok(())
    }
    fn event(&mut self, _: &Event, _: u64) -> Result<(), StoreError> {
        Ok(())
    }
}

#[test]
fn every_shipped_profile_runs_and_tracks() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        seen += 1;
        let (mut p, _) = profile::load(&path).unwrap();
        for c in [ControllerKind::Aac, ControllerKind::Saac] {
            p.control.controller = c;
            let periods = (p.metrics.duration_s / p.control.period_s).round() as u64;
            let spec = RunSpec::new(
                ControlCore::new(&p.core_params(), Mode::Run),
                Box::new(Simulator::new(&p.sim, p.control.period_s, p.start.x_m)),
                Pace::Fast,
                Some(periods),
            );
            let acc = MetricsAccumulator::new(p.metrics.window, p.phase.band_frac, p.control.period_s);
            let out = engine::run(spec, RunSink::new(acc, Keep::default())).unwrap();
            let m = out.sink.metrics.finish();
            let name = path.file_name().unwrap().to_string_lossy();
            assert_eq!(m.cycles, periods, "{name} {c}");
            assert!(m.faults.is_empty(), "{name} {c}: {:?}", m.faults);
            assert!(
                m.t_contact_s.is_some() && m.t_settle_s.is_some(),
                "{name} {c}: {m:?}"
            );
            let cycles = out.sink.downstream.0;
            assert!(
                cycles.iter().any(|c| c.phase == Phase::Tracking),
                "{name} {c}: never tracked"
            );
            for y in &cycles {
                for v in [
                    y.f_e_n,
                    y.x_m,
                    y.x_c_m,
                    y.x_d_m,
                    y.e_m,
                    y.k_hat_n_per_m,
                    y.x_hat_m,
                    y.eps_n,
                    y.de_f_n_per_s,
                ] {
                    assert!(v.is_finite(), "{name} {c}: period {} has {v}", y.n);
                }
            }
            // In the window the force stays inside the ±5 % band.
            let max = m.max_abs_error_n.unwrap();
            assert!(
                max <= p.phase.band_frac * p.set_point.f_d_n,
                "{name} {c}: max |e_f| {max}"
            );
        }
    }
    assert!(seen >= 6, "found {seen} profiles");
}

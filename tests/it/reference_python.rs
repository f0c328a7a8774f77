//! The Rust loop against an independent Python transcription of the design note's
//! discrete law (tests/python/reference_sim.py, own parser, own RNG) on the paper cases.

use std::path::Path;
use std::process::Command;

use saac_console::cycle::ControllerKind;
use saac_console::headless;
use saac_console::metrics::Metrics;
use saac_console::profile;

fn rust_metrics(path: &Path, c: ControllerKind) -> Metrics {
    let mut p = profile::load(path).unwrap().0;
    p.control.controller = c;
    headless::simulate(&p).unwrap()
}

fn python_metrics(path: &Path, c: ControllerKind) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/reference_sim.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(path)
        .arg(c.name())
        .output()
        .expect("python3 runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

#[test]
fn rust_matches_the_independent_python_reference_on_every_paper_case() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    for case in ["paper-s1.toml", "paper-s2.toml", "paper-s3.toml", "paper-s4.toml"] {
        let path = dir.join(case);
        for c in ControllerKind::ALL {
            let r = rust_metrics(&path, c);
            let py = python_metrics(&path, c);
            let period = 0.005;
            match (r.t_contact_s, py["t_contact_s"].as_f64()) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= period + 1e-9, "{case} {c}: contact {a} vs {b}")
                }
                (None, None) => {}
                (a, b) => panic!("{case} {c}: contact {a:?} vs {b:?}"),
            }
            match (r.t_settle_s, py["t_settle_s"].as_f64()) {
                (Some(a), Some(b)) => assert!(
                    (a - b).abs() <= 2.0 * period + 1e-9,
                    "{case} {c}: settle {a} vs {b}"
                ),
                (None, None) => {}
                (a, b) => panic!("{case} {c}: settle {a:?} vs {b:?}"),
            }
            // Noise is drawn from different generators: tiny errors differ, real ones agree.
            let (rm, pm) = (r.mse_n2.unwrap(), py["mse_n2"].as_f64().unwrap());
            assert!(close(rm, pm, 0.02, 1e-7), "{case} {c}: MSE {rm} vs {pm}");
            let (ra, pa) = (
                r.mean_abs_error_n.unwrap(),
                py["mean_abs_error_n"].as_f64().unwrap(),
            );
            assert!(close(ra, pa, 0.02, 1e-4), "{case} {c}: mean |e_f| {ra} vs {pa}");
        }
    }
}

//! Each period's record carries the simulator's true contact force (`true_f_n`), the force
//! behind that period's reading: on S1 (no bias, no filter, no delay, uniform noise of
//! amplitude 1e-4 N, Table I) every reading is within 1e-4 N of it, and in contact it is
//! the spring's k_e (x_e − x) for the logged position. A cell without a simulator logs NaN.

use std::path::Path;

use saac_console::cycle::{ControllerKind, Phase};
use saac_console::engine::Pace;
use saac_console::headless::{self, LogChoice, Options};
use saac_console::log::read_log;
use saac_console::profile;

#[test]
fn the_log_carries_the_true_force_behind_each_reading() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let p = profile::parse(&text, &path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("s1.mcap");
    let opts = Options {
        profile_path: path,
        controller: Some(ControllerKind::Saac),
        duration_s: Some(2.0),
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![],
        window_s: None,
        task_path: None,
    };
    headless::run(&opts, p, &text).unwrap();
    let back = read_log(&log, false).unwrap();
    assert!(back.cycles.len() >= 400, "{} periods", back.cycles.len());
    let mut in_contact = 0;
    for c in &back.cycles {
        assert!(c.true_f_n.is_finite(), "period {}", c.n);
        assert!(
            (c.f_e_n - c.true_f_n).abs() <= 1e-4 + 1e-12,
            "period {}: read {} N, true {} N",
            c.n,
            c.f_e_n,
            c.true_f_n
        );
        if c.phase == Phase::Tracking {
            // S1's ideal spring: k_e = 1000 N/m at x_e = −0.27 m (Table I).
            let spring = 1000.0 * (-0.27 - c.x_m);
            assert!((c.true_f_n - spring).abs() < 1e-9, "period {}", c.n);
            in_contact += 1;
        }
    }
    assert!(in_contact > 100, "{in_contact} periods tracking");
}

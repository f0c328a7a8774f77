//! Each period's record carries the simulator's true contact force (`true_f_n`), the force
//! behind that period's reading: on S1 (no bias, no filter, no delay, uniform noise of
//! amplitude 1e-4 N, Table I) every reading is within 1e-4 N of it, and in contact it is
//! the spring's k_e (x_e − x) for the logged position. A cell without a simulator logs NaN.

use std::path::Path;

use saac_console::cycle::{ControllerKind, Phase};
use saac_console::headless;
use saac_console::log::read_log;
use saac_console::pacer::Pace;
use saac_console::profile;
use saac_console::run_setup::{LogChoice, Options};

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

/// The report's true-force figures, checked from the logged periods by this test's own
/// sums, and the sensor's share of the sensed error against the noise floor worked out by
/// hand for spring-plate's sensor (uniform ±0.05 N through a 30 Hz first-order filter
/// sampled at 200 Hz): a²/3 = 8.333e-4 N², smoothing c = T/(T + 1/(2π·30)) = 0.48522,
/// after the filter a²/3 · c/(2 − c) = 2.6692e-4 N².
#[test]
fn the_report_gives_the_true_force_figures_and_the_noise_floor() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut p = profile::parse(&text, &path).unwrap();
    // `run_setup::resolve_profile` applies `--controller`; `run` takes the profile as it is.
    p.control.controller = ControllerKind::Aac;
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("sp.mcap");
    let opts = Options {
        profile_path: path,
        controller: Some(ControllerKind::Aac),
        duration_s: None,
        pace: Pace::Fast,
        log: LogChoice::File(log.clone()),
        script: vec![],
        window_s: None,
        task_path: None,
    };
    let report = headless::run(&opts, p, &text).unwrap().report;
    let noise = report.sensor_noise.expect("a simulated sensor");
    assert!((noise.uniform_n2 - 8.3333e-4).abs() < 1e-7, "{noise:?}");
    assert!((noise.filtered_n2 - 2.6692e-4).abs() < 1e-7, "{noise:?}");

    let t = report.metrics.true_force.expect("true-force figures");
    let back = read_log(&log, false).unwrap();
    let [t0, t1] = report.metrics.window_s;
    let in_window: Vec<_> = back
        .cycles
        .iter()
        .filter(|c| c.t_s >= t0 - 0.0025 && c.t_s <= t1 + 0.0025)
        .collect();
    let n = in_window.len() as f64;
    let mse: f64 = in_window
        .iter()
        .map(|c| (c.f_d_n - c.true_f_n).powi(2))
        .sum::<f64>()
        / n;
    let max = in_window
        .iter()
        .map(|c| (c.f_d_n - c.true_f_n).abs())
        .fold(0.0, f64::max);
    let sensor: f64 = in_window
        .iter()
        .map(|c| (c.f_e_n - c.true_f_n).powi(2))
        .sum::<f64>()
        / n;
    assert_eq!(t.periods, in_window.len() as u64);
    assert!(
        (t.mse_n2 - mse).abs() <= 1e-12 * mse.max(1.0),
        "{} against {mse}",
        t.mse_n2
    );
    assert_eq!(t.max_abs_error_n, max);
    assert!(
        (t.sensor_mse_n2 - sensor).abs() <= 1e-12,
        "{} against {sensor}",
        t.sensor_mse_n2
    );
    // AAC holds the force still: what the sensor adds is its filtered noise, within the
    // sampling scatter of 2400 periods (the filter's correlation widens it to ~6 %).
    let ratio = t.sensor_mse_n2 / noise.filtered_n2;
    assert!((0.85..1.15).contains(&ratio), "sensor error / floor = {ratio}");
    // The true force is tracked more closely than the sensed one shows.
    assert!(t.mse_n2 < report.metrics.mse_n2.unwrap());
    // `saac report` on the log gives the same figures.
    let again = saac_console::report::from_log(&log, None).unwrap();
    assert_eq!(again.metrics.true_force, Some(t));
    assert_eq!(again.sensor_noise, Some(noise));
}

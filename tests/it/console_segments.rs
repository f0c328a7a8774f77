//! The console's report is about the operator's run: driven by a key file (idle, Start,
//! track, quit), its report at quit gives the segment a headless run of the same profile
//! gives, each timed from its own start, although the console's t = 0 is a second of
//! waiting for Start before it. The console runs in real time, so this takes ~10 s.

use crate::common_console;

use std::process::{Command, Stdio};

use common_console::*;
use saac_console::metrics::segments::{Cause, Segment};
use saac_console::report::Report;

/// The report the run wrote into its log.
fn logged_report(log: &std::path::Path) -> Report {
    let back = complete_log(log);
    let json = back.report_json.expect("the log holds the report");
    serde_json::from_str(&json).expect("the report parses")
}

fn show(g: &Segment) -> String {
    format!(
        "{:?} {:.3}–{:.3} s: contact {:?}, settle {:?}, overshoot {:.4}, MSE {:?}, max {:?}",
        g.cause, g.t0_s, g.t1_s, g.t_contact_s, g.t_settle_s, g.overshoot_n, g.mse_n2, g.max_abs_error_n
    )
}

#[test]
fn a_console_run_reports_its_segment_as_a_headless_run_does() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("console.mcap");
    let (p, l, k) = (profile(), log.clone(), keys("start-track-quit.keys"));
    let out = Command::new(BIN)
        .args([
            "--profile".as_ref(),
            p.as_os_str(),
            "--log".as_ref(),
            l.as_os_str(),
        ])
        .args([
            "--keys".as_ref(),
            k.as_os_str(),
            "--offscreen".as_ref(),
            "80x24".as_ref(),
        ])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    // What the console prints at exit: no window from t = 0, the segment instead.
    assert!(stdout.contains("none: the run waited for Start"), "{stdout}");
    assert!(!stdout.contains("\nMSE "), "{stdout}");
    let console = logged_report(&log);
    assert!(console.metrics.waited_for_start);
    assert_eq!(console.metrics.mse_n2, None);
    // One segment, from the Start key to the quit's retract (the wait and the retract are
    // in none).
    assert_eq!(console.segments.len(), 1, "{:#?}", console.segments);
    let c = &console.segments[0];
    assert_eq!(c.cause, Cause::Start);
    assert!(c.t0_s >= 1.0, "{}", show(c));
    assert!(stdout.contains("start"), "{stdout}");

    // The headless run as long as the console's segment (a whole number of periods).
    let length_s = ((c.t1_s - c.t0_s) / T_S).round() * T_S + T_S;
    let duration = format!("{length_s}");
    let out = Command::new(BIN)
        .args(["run", "--headless", "--no-log", "--report", "json", "--profile"])
        .arg(&p)
        .args(["--duration", &duration])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let headless: Report = serde_json::from_slice(&out.stdout).expect("headless report");
    assert!(!headless.metrics.waited_for_start);
    assert_eq!(headless.segments.len(), 1, "{:#?}", headless.segments);
    let h = &headless.segments[0];
    assert_eq!((h.cause, h.t0_s), (Cause::Start, 0.0));
    eprintln!("console:  {}\nheadless: {}", show(c), show(h));

    // Same profile, same plate, same start: the approach is the same to the period. The
    // sensor noise (±0.05 N, seeded) is drawn every period, also while the console waits,
    // so the two runs see different draws of it from the Start on.
    let (tc, th) = (c.t_contact_s.unwrap(), h.t_contact_s.unwrap());
    assert!((tc - th).abs() <= T_S + 1e-9, "contact {tc} vs {th}");
    // Settling ends at the last sample out of the ±0.5 N band, which the tuned SAAC nears
    // slowly: headless over seeds 1–5 it is 0.82–0.87 s, so another draw of the noise
    // moves it by up to some 20 periods (seen: 0.79 s in the console against 0.87 s).
    let (sc, sh) = (c.t_settle_s.unwrap(), h.t_settle_s.unwrap());
    assert!((sc - sh).abs() <= 30.0 * T_S, "settle {sc} vs {sh}");
    assert!((c.overshoot_n - h.overshoot_n).abs() <= 0.1, "overshoot");
    // In the steady window (~3.5 s, ~700 periods) the error is the filtered noise, whose
    // correlation time (30 Hz low-pass: 5 ms) is about a period: the MSE is a mean of
    // some 350 independent squares, which scatters by sqrt(2/350) = 8 % from one draw to
    // another. Within 1.5× either way is over 5 of those: a different draw passes, a
    // window that caught the approach (35 N², 10⁴× more) does not. Seen: 7.4e-4 vs 7.8e-4.
    let (mc, mh) = (c.mse_n2.unwrap(), h.mse_n2.unwrap());
    assert!(mc / mh > 1.0 / 1.5 && mc / mh < 1.5, "MSE {mc} vs {mh}");
    let (xc, xh) = (c.max_abs_error_n.unwrap(), h.max_abs_error_n.unwrap());
    assert!(xc < 0.5 && xh < 0.5, "both stay in the band: {xc}, {xh}");
}

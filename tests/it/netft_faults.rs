//! Each fault of the RDT sensor, played by the emulator, through a whole sim+netft run of
//! paper case S1 (netft.emulated, loopback, realtime): the reaction the engine has for
//! the fault's flag, no later than the staleness limit plus one period after the fault
//! begins, the flag in the period records, its event in the log, and a complete log.
//!
//! Each test has its own loopback address, so they run side by side. Expected values are
//! worked out here from the profile's numbers: T = 5 ms (control.period_s), netft.stale_s
//! = 20 ms, netft.rate_hz = 1 kHz, safety at its defaults (bad_data_hold_s = 0.5 s = 100
//! periods). What the engine does for each flag (src/engine/control_loop.rs, src/control/
//! core.rs, docs/faults.md): a backend fault (STALE_FEEDBACK, NODE_FAULT, BAD_FRAME) is
//! latched and holds in the period it is found; a non-finite force (the device's NaN for a
//! record with a status error) is BAD_FORCE: hold, then retract 100 periods later.

use crate::common_netft;

use common_netft::{profile_text, run, NetftRun, BAD_DATA_HOLD_PERIODS, RATE_HZ, STALE_S, T_S};
use saac_console::cycle::{Faults, Mode, Phase};

/// Faults begin here (s of the emulator's stream), after S1 tracks (from ≈ 2.4 s).
const AT_S: f64 = 3.0;
/// Long enough after AT_S for the bad-data retract (0.5 s) to show.
const DURATION_S: f64 = 3.8;
/// The reaction may come this many periods after the period the fault began in:
/// stale_s / T = 4, plus one.
const REACTION_PERIODS: usize = 5;

fn fault(kind: &str, at_s: f64, duration_s: f64, rate: f64) -> String {
    format!(
        "\n[[netft.fault]]\nkind = \"{kind}\"\nat = {at_s:?}\nduration = {duration_s:?}\nrate = {rate:?}\n"
    )
}

/// The first period of TRACKING, which must come before `before` and last to `until`.
fn assert_tracking(r: &NetftRun, before: usize, until: usize, what: &str) -> usize {
    let first = r
        .log
        .cycles
        .iter()
        .position(|c| c.phase == Phase::Tracking)
        .unwrap_or_else(|| panic!("{what}: never tracked"));
    assert!(first < before, "{what}: tracking only from period {first}");
    for c in &r.log.cycles[first..until] {
        assert_eq!(
            c.phase,
            Phase::Tracking,
            "{what}: tracking lost at period {}",
            c.n
        );
    }
    first
}

/// The fault's flag: first latched in a period within the reaction limit of the fault's
/// start, not before it; the loop clean until then; the event logged in that period.
fn detected(r: &NetftRun, bit: Faults, message: &str, what: &str) -> usize {
    let (lo, hi) = r.fault_window(AT_S);
    let d = r
        .first_with(bit)
        .unwrap_or_else(|| panic!("{what}: {message:?} never latched"));
    eprintln!("{what}: fault starts in periods {lo}..={hi}, latched in {d}");
    assert!(d >= lo, "{what}: latched in period {d}, before the fault ({lo})");
    assert!(
        d <= hi + REACTION_PERIODS,
        "{what}: latched in period {d}, more than stale_s + T after the fault (period {hi} at the latest)"
    );
    r.assert_clean_before(d, what);
    assert_tracking(r, lo, d, what);
    r.assert_event_at(message, d);
    let ev = r.log.events.iter().find(|e| e.message == message).unwrap();
    assert_eq!(ev.level, 4, "{what}: an error");
    d
}

fn assert_mode_from(r: &NetftRun, from: usize, to: usize, mode: Mode, what: &str) {
    for c in &r.log.cycles[from..to] {
        assert_eq!(c.mode, mode, "{what}: period {}", c.n);
    }
}

#[test]
fn one_percent_of_records_dropped_is_counted_and_the_run_keeps_tracking() {
    let address = "127.0.0.21:49152";
    let text = profile_text(address, &fault("drop", 0.0, 100.0, 0.01));
    let r = run("drop", address, &text, DURATION_S);
    let n = r.log.cycles.len();
    let t = assert_tracking(&r, n, n, "drop");
    eprintln!("drop: tracking from period {t}");
    r.assert_clean_before(n, "drop");
    let s = r.stats;
    // Binomial: of the records numbered (taken + lost), 1 % lost, within 5 σ.
    let numbered = (s.records + s.lost) as f64;
    let (mean, sd) = (0.01 * numbered, (numbered * 0.01 * 0.99).sqrt());
    eprintln!("drop: {s:?}, expected lost {mean:.1} ± {sd:.1}");
    // ≈ 1 kHz over the run and its set-up.
    assert!(numbered >= 0.9 * RATE_HZ * DURATION_S, "{s:?}");
    assert!((s.lost as f64 - mean).abs() <= 5.0 * sd, "{s:?}");
    assert_eq!((s.out_of_order, s.bad, s.foreign, s.status_errors), (0, 0, 0, 0));
    // The periods carry the count as it grows.
    let lost: Vec<u64> = r.log.cycles.iter().map(|c| c.sensor_lost).collect();
    assert!(lost.windows(2).all(|w| w[0] <= w[1]), "sensor_lost never falls");
    assert!(*lost.last().unwrap() > 0 && *lost.last().unwrap() <= s.lost);
    // A lost record is no gap in the feedback at 5 per period: nothing held.
    assert!(r.log.cycles.iter().all(|c| c.f_e_n.is_finite()));
}

#[test]
fn reordered_records_are_dropped_and_counted_and_nothing_holds() {
    let address = "127.0.0.22:49152";
    let (at_s, window_s, rate) = (0.5, 3.0, 0.05);
    let text = profile_text(address, &fault("reorder", at_s, window_s, rate));
    let r = run("reorder", address, &text, DURATION_S);
    let n = r.log.cycles.len();
    assert_tracking(&r, n, n, "reorder");
    r.assert_clean_before(n, "reorder");
    let s = r.stats;
    // A hit record is held back and sent after the next one, which is never hit itself:
    // of the 3,000 records in the window, 3000 · p / (1 + p) ≈ 142.9 are reordered.
    let records = window_s * RATE_HZ;
    let mean = records * rate / (1.0 + rate);
    let sd = (records * rate).sqrt();
    eprintln!("reorder: {s:?}, expected out of order {mean:.1} ± {sd:.1}");
    assert!((s.out_of_order as f64 - mean).abs() <= 5.0 * sd, "{s:?}");
    // The record that comes early leaves a gap of one until the late one comes, which is
    // then dropped: each reorder is seen as one lost record as well.
    assert_eq!(s.lost, s.out_of_order, "{s:?}");
    assert_eq!((s.bad, s.foreign, s.status_errors), (0, 0, 0));
}

#[test]
fn duplicated_records_are_dropped_and_counted_and_nothing_holds() {
    let address = "127.0.0.27:49152";
    let (at_s, window_s, rate) = (0.5, 3.0, 0.05);
    let text = profile_text(address, &fault("duplicate", at_s, window_s, rate));
    let r = run("duplicate", address, &text, DURATION_S);
    let n = r.log.cycles.len();
    assert_tracking(&r, n, n, "duplicate");
    r.assert_clean_before(n, "duplicate");
    let s = r.stats;
    // Of the 3,000 records in the window, 5 % sent twice: 150, binomial, within 5 σ; the
    // second copy is at the newest taken, so out of order, and nothing is lost.
    let records = window_s * RATE_HZ;
    let (mean, sd) = (records * rate, (records * rate * (1.0 - rate)).sqrt());
    eprintln!("duplicate: {s:?}, expected out of order {mean:.1} ± {sd:.1}");
    assert!((s.out_of_order as f64 - mean).abs() <= 5.0 * sd, "{s:?}");
    assert_eq!((s.lost, s.bad, s.foreign, s.status_errors), (0, 0, 0, 0), "{s:?}");
}

#[test]
fn a_status_error_is_a_node_fault_and_its_nan_holds_then_retracts() {
    let address = "127.0.0.23:49152";
    let text = profile_text(address, &fault("status", AT_S, 0.05, 1.0));
    let r = run("status", address, &text, DURATION_S);
    let d = detected(&r, Faults::NODE_FAULT, "fault bad_force,node_fault", "status");
    let c = &r.log.cycles;
    // The record in error reaches the law as NaN: BAD_FORCE in the same period.
    assert_eq!(c[d].faults, Faults::NODE_FAULT.union(Faults::BAD_FORCE));
    assert!(c[d].f_e_n.is_nan(), "the log keeps the reading as it came");
    assert!(c[..d].iter().all(|c| c.f_e_n.is_finite()));
    // 50 ms of records in error: 10 periods read one (±1 for the phase of the two clocks).
    let nan_periods = c.iter().filter(|c| c.f_e_n.is_nan()).count();
    assert!((9..=11).contains(&nan_periods), "{nan_periods} periods of NaN");
    // 0.05 s at 1 kHz: 50 records in error, ±1 for where the ticks fall.
    assert!((49..=51).contains(&r.stats.status_errors), "{:?}", r.stats);
    assert_eq!(r.stats.last_status, 0x8000_0000);
    // Hold in the period of detection, for 100 periods; then retract, to the end.
    assert_mode_from(&r, d, d + BAD_DATA_HOLD_PERIODS, Mode::Hold, "status");
    assert_mode_from(&r, d + BAD_DATA_HOLD_PERIODS, c.len(), Mode::Retract, "status");
    r.assert_event_at("mode run -> hold", d);
    r.assert_event_at("mode hold -> retract", d + BAD_DATA_HOLD_PERIODS);
}

#[test]
fn a_status_error_on_one_record_between_two_reads_is_still_a_node_fault() {
    // One record in error (1 ms at 1 kHz) among the five a period brings, half a period
    // off the periods' grid: the newest at the next read is a good one, and the sensor
    // said it all the same.
    let address = "127.0.0.26:49152";
    let at_s = AT_S + 0.5 * T_S;
    let text = profile_text(address, &fault("status", at_s, 0.001, 1.0));
    let r = run("status-once", address, &text, DURATION_S - 0.6);
    assert!((1..=2).contains(&r.stats.status_errors), "{:?}", r.stats);
    let d = r
        .first_with(Faults::NODE_FAULT)
        .unwrap_or_else(|| panic!("a status error went unseen: {:?}", r.stats));
    let (lo, hi) = r.fault_window(at_s);
    eprintln!("status-once: fault starts in periods {lo}..={hi}, latched in {d}");
    assert!(
        (lo..=hi + REACTION_PERIODS).contains(&d),
        "period {d}, fault in {lo}..={hi}"
    );
    r.assert_clean_before(d, "status-once");
    assert_eq!(r.log.cycles[d].mode, Mode::Hold);
    assert!(r
        .log
        .events
        .iter()
        .any(|e| e.message.starts_with("fault ") && e.message.contains("node_fault")));
}

#[test]
fn silence_longer_than_stale_s_is_stale_feedback_and_holds() {
    let address = "127.0.0.24:49152";
    let silence_s = 0.2;
    let text = profile_text(address, &fault("silence", AT_S, silence_s, 1.0));
    let r = run("silence", address, &text, DURATION_S);
    let d = detected(&r, Faults::STALE_FEEDBACK, "fault stale_feedback", "silence");
    let c = &r.log.cycles;
    assert_eq!(c[d].faults, Faults::STALE_FEEDBACK);
    // By the sensor's own clock: the newest record, when the flag latched, was no older
    // than stale_s + T; one period earlier it was not yet older than stale_s.
    let limit_us = (STALE_S + T_S) * 1e6;
    assert!(c[d].sensor_age_us <= limit_us, "age {} µs", c[d].sensor_age_us);
    assert!(
        c[d - 1].sensor_age_us <= STALE_S * 1e6,
        "age {} µs",
        c[d - 1].sensor_age_us
    );
    // The silence lasts 0.2 s: the age reaches that, give or take a record and a period.
    let max_age_us = c.iter().map(|c| c.sensor_age_us).fold(0.0, f64::max);
    assert!(
        ((silence_s - T_S) * 1e6..=(silence_s + 0.001 + T_S) * 1e6).contains(&max_age_us),
        "max age {max_age_us} µs"
    );
    // Held from detection to the end: the stream comes back, the latch stays.
    assert_mode_from(&r, d, c.len(), Mode::Hold, "silence");
    r.assert_event_at("mode run -> hold", d);
    let raised = r
        .log
        .events
        .iter()
        .filter(|e| e.message.starts_with("fault "))
        .count();
    assert_eq!(raised, 1, "one fault event");
    // Silence numbers nothing: no record is lost.
    assert_eq!(r.stats.lost, 0, "{:?}", r.stats);
    assert!(c.iter().all(|c| c.f_e_n.is_finite()));
}

#[test]
fn short_records_are_a_bad_frame_and_hold() {
    let address = "127.0.0.25:49152";
    let short_s = 0.01;
    let text = profile_text(address, &fault("short", AT_S, short_s, 1.0));
    let r = run("short", address, &text, DURATION_S - 0.6);
    let d = detected(&r, Faults::BAD_FRAME, "fault bad_frame", "short");
    let c = &r.log.cycles;
    // 10 ms without a whole record is less than stale_s (20 ms): BAD_FRAME alone.
    assert_eq!(c[d].faults, Faults::BAD_FRAME);
    assert!(c.iter().all(|c| !c.faults.contains(Faults::STALE_FEEDBACK)));
    assert_mode_from(&r, d, c.len(), Mode::Hold, "short");
    r.assert_event_at("mode run -> hold", d);
    // 0.01 s at 1 kHz: 10 short datagrams (±1 for where the ticks fall); each carried a
    // record's number that never came whole, so each is a lost record too.
    assert!((9..=11).contains(&r.stats.bad), "{:?}", r.stats);
    assert_eq!(r.stats.lost, r.stats.bad, "{:?}", r.stats);
    // No garbage reached the law.
    assert!(c.iter().all(|c| c.f_e_n.is_finite()));
}

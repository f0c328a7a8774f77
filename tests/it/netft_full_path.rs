//! The paper's case S1 with its force over RDT: the sensor streams 36-byte records over
//! UDP on loopback at 1 kHz and at 7 kHz, and the arm is the simulator (the run plays
//! the sensor, `netft.emulated`), the ARCS emulator's cabinet (which feeds the RDT
//! emulator its wrench, as `saac emulate` does), the CiA 402 CAN joints or AUBO's joint
//! register protocol on an in-process bus. Each must match S1 on the in-process
//! simulator: the same phases, each change within 5 % of its period number (at least one
//! period), the contact and settling times and the final estimates within 5 %, the figures
//! that S1's sensor noise makes (MSE, mean and max |e_f|: 1e-4 N of noise on an error of
//! that order) within the range the in-process run gives over noise seeds 1 to 5, widened
//! by 5 % (10 % for the max; each RDT record draws its own noise, so the two runs' noise
//! is not the same draw), and
//! every
//! period must have used a record no older than 2 ms, but where the host took the
//! sensor's CPU away: a bare probe thread on that CPU at the sensor threads' priority,
//! in the same run, measures those stalls, and only they may age a record past 2 ms
//! (this machine's host stops a vCPU for up to several ms at random; the control CPU
//! is measured by the period error).
//!
//! The runs are in real time (a stream in wall time has no fast pace): 20 s each, one at
//! a time, as a cell PC runs one console (two at once share the I/O CPU, and each one's
//! sensor thread waits for the other's).

use std::net::{TcpListener, UdpSocket};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use saac_console::arcs::emulator::server::{CellSetup, Emulator};
use saac_console::cycle::ControllerKind;
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};
use saac_console::netft::feed::WrenchFeed;
use saac_console::pacer::{monotonic_ns, sleep_until_ns, Pace};
use saac_console::profile::{self, Profile};

use crate::common_path;
use common_path::{phases, run_s1, Run, S1};
/// The bound on the age of the record a period uses.
const MAX_AGE_US: f64 = 2000.0;

/// S1, with the safe reactions to a late loop or stale feedback widened to 100 ms (and the
/// RDT link's `stale_s` below): this
/// VM's host takes both CPUs away for 15–60 ms several times a minute (the probe below
/// measures it), which is the reactions' own tests' business (tests/it/deadline_burst.rs,
/// tests/it/netft_faults.rs), not this data-path comparison's.
fn s1_text() -> String {
    common_path::s1_text() + "\n[safety]\nstale_periods = 20\nmissed_deadline_burst = 20\n"
}

fn run(text: &str, dir: &Path, name: &str, pace: Pace) -> Run {
    run_s1(text, ControllerKind::Saac, (dir, name), pace, vec![])
}

/// The noise seeds the in-process run is repeated with: the range of its noise's figures.
const SEEDS: u64 = 5;

/// The in-process figures that S1's sensor noise makes, lowest and highest over `SEEDS`
/// seeds: (MSE, mean |e_f|, max |e_f|).
struct NoiseRange {
    lo: [f64; 3],
    hi: [f64; 3],
}

fn noise_figures(m: &saac_console::metrics::Metrics) -> [f64; 3] {
    [
        m.mse_n2.unwrap(),
        m.mean_abs_error_n.unwrap(),
        m.max_abs_error_n.unwrap(),
    ]
}

/// S1 in process: seed 1 (the profile's, compared figure by figure) and the noise range.
fn in_process(base: &str, dir: &Path) -> (Run, NoiseRange) {
    let sim = run(base, dir, "in-process", Pace::Fast);
    let mut range = NoiseRange {
        lo: noise_figures(&sim.metrics),
        hi: noise_figures(&sim.metrics),
    };
    for seed in 2..=SEEDS {
        let text = base.replace("\nseed = 1 ", &format!("\nseed = {seed} "));
        assert_ne!(text, base, "S1 names its seed");
        let other = run(&text, dir, &format!("in-process-seed-{seed}"), Pace::Fast);
        for (k, v) in noise_figures(&other.metrics).into_iter().enumerate() {
            range.lo[k] = range.lo[k].min(v);
            range.hi[k] = range.hi[k].max(v);
        }
    }
    eprintln!(
        "S1 in process over seeds 1-{SEEDS}: MSE {:.4e}-{:.4e} N², mean |e| {:.4e}-{:.4e} N, max |e| {:.4e}-{:.4e} N",
        range.lo[0], range.hi[0], range.lo[1], range.hi[1], range.lo[2], range.hi[2]
    );
    (sim, range)
}

/// The figures of the noise within the in-process range, widened: 5 % for the MSE and the
/// mean |e_f|, 10 % for the max |e_f|, the largest of some 3700 periods' noise-driven
/// errors, which the records' timing widens too (each record reads the force at its own
/// instant, up to a record period before the loop's read). Measured: the max |e_f| over 8
/// RDT runs 1.81e-4 to 2.10e-4 N, in process over seeds 1 to 8 1.95e-4 to 2.07e-4 N.
fn within_noise(what: &str, r: &NoiseRange, got: [f64; 3]) {
    for (k, (name, rel)) in [
        ("mse_n2", 0.05),
        ("mean_abs_error_n", 0.05),
        ("max_abs_error_n", 0.10),
    ]
    .iter()
    .enumerate()
    {
        let (lo, hi) = (r.lo[k] * (1.0 - rel), r.hi[k] * (1.0 + rel));
        assert!(
            (lo..=hi).contains(&got[k]),
            "{what} {name}: {} vs in process over seeds 1-{SEEDS} {}-{} (±{} %)",
            got[k],
            r.lo[k],
            r.hi[k],
            rel * 100.0
        );
    }
}

fn within(what: &str, name: &str, got: f64, want: f64) {
    let err = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        err <= 0.05,
        "{what} {name}: {got} vs in-process {want} ({:.2} %)",
        err * 100.0
    );
}

/// A bare absolute-deadline loop on the sensor's CPU at the sensor threads' priority: its
/// lateness beyond `STALL_NS` is the time the CPU was taken from everything on it.
struct Probe {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<Vec<u64>>,
}

const PROBE_TICK_NS: u64 = 250_000;
const STALL_NS: u64 = 1_000_000;

impl Probe {
    fn start(p: &Profile) -> Probe {
        let place = saac_console::netft::client::placement(&p.realtime);
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            place.apply();
            let mut stalls = Vec::new();
            let mut deadline = monotonic_ns();
            while !flag.load(Ordering::Relaxed) {
                deadline += PROBE_TICK_NS;
                sleep_until_ns(deadline);
                let late = monotonic_ns().saturating_sub(deadline);
                if late > STALL_NS {
                    stalls.push(late);
                    deadline = monotonic_ns();
                }
            }
            stalls
        });
        Probe { stop, thread }
    }

    fn stalls_ns(self) -> Vec<u64> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// A real-time run compared with the in-process one, redone (at most three times) when the
/// comparison fails and the run shows the host taking the CPU away for 5 ms or more (the
/// probe's stall on the sensor's CPU, or the loop's own lateness): that is this VM, not
/// the link under test. A failure without such a stall fails at once.
fn check_realtime(
    what: &str,
    (sim, noise): (&Run, &NoiseRange),
    rate_hz: f64,
    mut attempt: impl FnMut(u32) -> (Run, Vec<u64>),
) {
    for k in 0..4 {
        let (rdt, stalls) = attempt(k);
        let verdict = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            assert_matches(what, (sim, noise), &rdt, rate_hz, &stalls)
        }));
        let Err(why) = verdict else {
            return;
        };
        let stall_ns = stalls.iter().copied().max().unwrap_or(0);
        let late_us = rdt.metrics.timing.period_error_max_us;
        if k == 3 || (stall_ns < 5_000_000 && late_us < 5_000.0) {
            std::panic::resume_unwind(why);
        }
        eprintln!(
            "{what}, attempt {}: failed with the host taking the CPU (probe stall {} µs, loop late {late_us:.0} µs): run again",
            k + 1,
            stall_ns / 1000
        );
    }
}

/// The same run as in process, and every period on a fresh enough record but where a
/// stall of the sensor's CPU explains it.
fn assert_matches(what: &str, (sim, noise): (&Run, &NoiseRange), rdt: &Run, rate_hz: f64, stalls_ns: &[u64]) {
    let (s, c) = (&sim.metrics, &rdt.metrics);
    let ages: Vec<f64> = rdt.log.cycles.iter().map(|c| c.sensor_age_us).collect();
    let max_age = ages.iter().cloned().fold(0.0, f64::max);
    let mean_age = ages.iter().sum::<f64>() / ages.len() as f64;
    let last = rdt.log.cycles.last().unwrap();
    eprintln!(
        "S1 saac, {what} at {rate_hz} Hz: contact {:?} / {:?} s, settle {:?} / {:?} s, overshoot {:.4e} / {:.4e} N, \
         MSE {:.4e} / {:.4e} N², mean |e| {:.4e} / {:.4e} N, max |e| {:.4e} / {:.4e} N, k̂ {:.3} / {:.3}, \
         x̂ {:.6} / {:.6} (in process / RDT); record age mean {mean_age:.0} µs, max {max_age:.0} µs; \
         rate {:.0} Hz, lost {}",
        s.t_contact_s,
        c.t_contact_s,
        s.t_settle_s,
        c.t_settle_s,
        s.overshoot_n,
        c.overshoot_n,
        s.mse_n2.unwrap_or(f64::NAN),
        c.mse_n2.unwrap_or(f64::NAN),
        s.mean_abs_error_n.unwrap_or(f64::NAN),
        c.mean_abs_error_n.unwrap_or(f64::NAN),
        s.max_abs_error_n.unwrap_or(f64::NAN),
        c.max_abs_error_n.unwrap_or(f64::NAN),
        s.k_hat_final,
        c.k_hat_final,
        s.x_hat_final,
        c.x_hat_final,
        last.sensor_rate_hz,
        last.sensor_lost,
    );
    assert!(c.faults.is_empty(), "{what}: faults {:?}", c.faults);
    assert_eq!(c.cycles, s.cycles, "{what}: periods");
    let (ps, pc) = (phases(&sim.log), phases(&rdt.log));
    assert_eq!(
        ps.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        pc.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        "{what}: phase sequence"
    );
    // Contact is a sharp event: within a period. TRACKING is entered when a slowly
    // converging error crosses its band, so a record one period older shifts it by
    // a few periods (a CI run: 474 vs 472): within the 5 %, at least a period.
    for ((_, a), (_, b)) in ps.iter().zip(&pc) {
        let slack = ((*a as f64) * 0.05).ceil().max(1.0) as u64;
        assert!(
            a.abs_diff(*b) <= slack,
            "{what}: phase change at period {a} in process vs {b} (allowed {slack})"
        );
    }
    within(
        what,
        "t_contact_s",
        c.t_contact_s.unwrap(),
        s.t_contact_s.unwrap(),
    );
    within(what, "t_settle_s", c.t_settle_s.unwrap(), s.t_settle_s.unwrap());
    within_noise(what, noise, noise_figures(c));
    within(what, "k_hat_final", c.k_hat_final, s.k_hat_final);
    within(what, "x_hat_final", c.x_hat_final, s.x_hat_final);
    if s.overshoot_n > 1e-3 {
        within(what, "overshoot_n", c.overshoot_n, s.overshoot_n);
    }
    let old: Vec<(u64, f64, f64)> = rdt
        .log
        .cycles
        .iter()
        .filter(|c| c.sensor_age_us > MAX_AGE_US)
        .map(|c| (c.n, c.sensor_age_us, c.period_error_us))
        .collect();
    // A stall of S ns can age the records of at most ceil(S / T) + 1 periods. None may
    // reach the staleness limit: that would have raised STALE_FEEDBACK (no faults, above).
    let period_ns = 5_000_000u64;
    let explained: u64 = stalls_ns.iter().map(|s| s.div_ceil(period_ns) + 1).sum();
    let worst_stall_us = stalls_ns.iter().copied().max().unwrap_or(0) as f64 / 1e3;
    eprintln!(
        "{what}: {} periods on a record older than 2 ms {old:?}; the probe saw {} stalls of the sensor's CPU over 1 ms, the longest {worst_stall_us:.0} µs, which explain up to {explained} periods",
        old.len(),
        stalls_ns.len()
    );
    // A period that woke late itself (its period error) was stalled with its CPU: the
    // host took both vCPUs, and the record's excess age over 2 ms is at most that.
    let unexplained: Vec<_> = old
        .iter()
        .filter(|(_, age_us, late_us)| age_us - MAX_AGE_US > *late_us)
        .collect();
    assert!(
        unexplained.len() as u64 <= explained,
        "{what}: {} periods on a record older than 2 ms beyond their own lateness, only {explained} explained \
         by stalls of the sensor's CPU: {unexplained:?}",
        unexplained.len()
    );
    // The rate is counted over half-second windows: the last one is the stream's.
    assert!(
        (last.sensor_rate_hz - rate_hz).abs() <= 0.1 * rate_hz,
        "{what}: stream rate {} Hz, emulator {rate_hz} Hz",
        last.sensor_rate_hz
    );
}

fn sim_netft(rate_hz: f64) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    let (sim, noise) = in_process(&base, dir.path());
    // Port 0: the run binds a free one and reads the sensor there.
    let text = format!(
        "{base}\n[cell]\nsensor = \"netft\"\n\n[netft]\naddress = \"127.0.0.1:0\"\nemulated = true\nrate_hz = {rate_hz}\nstale_s = 0.1\n"
    );
    check_realtime("simulated arm + RDT", (&sim, &noise), rate_hz, |k| {
        let probe = Probe::start(&profile::parse(&text, Path::new(S1)).unwrap());
        let rdt = run(&text, dir.path(), &format!("rdt-{k}"), Pace::Realtime);
        (rdt, probe.stalls_ns())
    });
}

fn arcs_netft(rate_hz: f64) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    // The twin in process runs its simulator through the cabinet's servoJoint law, as the
    // cabinet does (an `[arcs]` table on the simulator's cell).
    let twin = format!("{base}\n[arcs]\nemulated = true\n");
    let (sim, noise) = in_process(&twin, dir.path());
    check_realtime("ARCS arm + RDT", (&sim, &noise), rate_hz, |k| {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let arcs_port = listener.local_addr().unwrap().port();
        let udp = UdpSocket::bind("127.0.0.1:0").unwrap();
        let rdt_port = udp.local_addr().unwrap().port();
        // The work origin is raised so that S1's start pose is inside the arm's reach. The
        // cabinet's replies come from normal-priority threads; on this VM a few in a row can
        // be late, which is the ARCS link's test, not this one's.
        let text = format!(
            "{base}\n[cell]\narm = \"arcs\"\nsensor = \"netft\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n\
             [arcs]\naddress = \"127.0.0.1:{arcs_port}\"\nemulated = true\nlate_periods = 12\n\n\
             [netft]\naddress = \"127.0.0.1:{rdt_port}\"\nemulated = true\nrate_hz = {rate_hz}\nstale_s = 0.1\n"
        );
        let p = profile::parse(&text, Path::new(S1)).unwrap();
        let n = p.netft.clone().unwrap();
        let (feed, reader) = WrenchFeed::new(&n, [0.0; 6]);
        let cell = CellSetup::new(&p, p.arcs.as_ref().unwrap(), &p.arm).with_rdt(feed);
        let stop = Arc::new(AtomicBool::new(false));
        let arcs = Emulator::start(listener, cell, true, stop.clone()).unwrap();
        // As `saac emulate` plays it: the sensor's thread at the priority the run gives its own.
        let sensor = RdtEmulator::start(udp, reader, EmulatorSetup::played(&n, &p)).unwrap();
        let probe = Probe::start(&p);
        let rdt = run(&text, dir.path(), &format!("arcs-rdt-{k}"), Pace::Realtime);
        let stalls = probe.stalls_ns();
        let end = arcs.wait().unwrap().expect("the console was served");
        let c = sensor.counters();
        assert_eq!(c.requests.load(Ordering::Relaxed), 2, "start, then stop");
        assert_eq!(c.stops.load(Ordering::Relaxed), 1, "the run stopped the stream");
        eprintln!(
            "ARCS: {} servoJoints; RDT: {} records sent",
            end.servo_periods,
            c.sent.load(Ordering::Relaxed)
        );
        (rdt, stalls)
    });
}

/// The joints on an in-process CAN bus (the cell emulator behind it), the force from the
/// RDT sensor the run plays from that cell's wrench; the bus's own F/T node is ignored.
fn can_netft(rate_hz: f64) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    let (sim, noise) = in_process(&base, dir.path());
    // S1's sensor noise is 1e-4 N: the mapping is finer than the shipped one, as in
    // tests/it/can_full_path.rs.
    let text = format!(
        "{base}\n[cell]\narm = \"can\"\nsensor = \"netft\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n\
         [can]\ntransport = \"inproc\"\nemulated = true\nmissing_periods = 20\nposition_rad_per_count = 1e-8\n\
         force_n_per_count = 1e-5\ntorque_nm_per_count = 1e-6\n\n\
         [netft]\naddress = \"127.0.0.1:0\"\nemulated = true\nrate_hz = {rate_hz}\nstale_s = 0.1\n"
    );
    check_realtime("CAN joints + RDT", (&sim, &noise), rate_hz, |k| {
        let probe = Probe::start(&profile::parse(&text, Path::new(S1)).unwrap());
        let rdt = run(&text, dir.path(), &format!("can-rdt-{k}"), Pace::Realtime);
        (rdt, probe.stalls_ns())
    });
}

/// The joints on AUBO's own register protocol (polled, reconstructed from libI5-CAN.so) on
/// an in-process bus, the force over RDT. S1's noise (1e-4 N) is below one count of AUBO's
/// 4096-line encoders (3.2e-6 rad, a few µm at the tool, some mN on S1's spring), so the
/// lines are 100 times finer here, as `position_rad_per_count` is in the CAN test above.
fn aubo_netft(rate_hz: f64) {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let base = s1_text();
    let (sim, noise) = in_process(&base, dir.path());
    let text = format!(
        "{base}\n[cell]\narm = \"can\"\nsensor = \"netft\"\n\n[arm]\nwork_origin_m = [-0.40, -0.12, 0.60]\n\n\
         [can]\nprotocol = \"aubo_joints\"\ntransport = \"inproc\"\nemulated = true\nmissing_periods = 20\n\n\
         [can.aubo]\nencoder_lines = 409600\n\n\
         [netft]\naddress = \"127.0.0.1:0\"\nemulated = true\nrate_hz = {rate_hz}\nstale_s = 0.1\n"
    );
    check_realtime("AUBO joints + RDT", (&sim, &noise), rate_hz, |k| {
        let probe = Probe::start(&profile::parse(&text, Path::new(S1)).unwrap());
        let rdt = run(&text, dir.path(), &format!("aubo-rdt-{k}"), Pace::Realtime);
        (rdt, probe.stalls_ns())
    });
}

#[test]
fn s1_on_aubo_joint_registers_with_rdt_at_1_khz_matches_in_process() {
    aubo_netft(1000.0);
}

#[test]
fn s1_on_can_joints_with_rdt_at_1_khz_matches_in_process() {
    can_netft(1000.0);
}

#[test]
fn s1_on_the_simulated_arm_with_rdt_at_1_khz_matches_in_process() {
    sim_netft(1000.0);
}

#[test]
fn s1_on_the_simulated_arm_with_rdt_at_7_khz_matches_in_process() {
    sim_netft(7000.0);
}

#[test]
fn s1_on_the_arcs_cabinet_with_rdt_at_7_khz_matches_in_process() {
    arcs_netft(7000.0);
}

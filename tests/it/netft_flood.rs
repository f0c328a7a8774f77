//! A flood of garbage at the RDT client's port while a sim+netft run of paper case S1
//! tracks: datagrams of random sizes from another address, a third of them 36 bytes with
//! headers that would pass for the sensor's next records (and say 500 N). The client
//! reads every datagram (its socket is not connected), so each must be counted as foreign
//! and dropped. The law must see only the sensor's forces: in every period the force of
//! S1's spring at the tool's position, worked out here, as in the same run without the
//! flood; and the two runs' traces are the same to the bit for as long as neither misses
//! a sample for the scheduler's reasons.
//!
//! The client's port and its counters come from `netft::client::probe`, which lists the
//! streams this process started (the backend is boxed inside the engine).

use crate::common_netft;

use std::net::UdpSocket;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common_netft::{profile_text, run_in_slot, sensor_addr, NetftRun};
use saac_console::cycle::{Cycle, Phase};
use saac_console::netft::client;
use saac_console::netft::codec::{Record, RECORD_BYTES};

/// S1 tracks from ≈ 2.4 s; the flood covers that and stops before the end, so that the
/// receive task has drained it when the counters are read.
const DURATION_S: f64 = 4.2;
const FLOOD_S: f64 = 3.5;
/// Datagrams a millisecond, then a 1 ms sleep: about 8,000 a second here, eight times the
/// sensor's rate.
const BURST: usize = 10;

/// xorshift64*: the flood is the same every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

/// Flood the client of the sensor at `sensor` from 127.0.0.33 for FLOOD_S once its stream
/// exists; the number of datagrams sent.
fn flood(sensor: &str, stop: &AtomicBool, sent: &AtomicU64) {
    let sensor = sensor_addr(sensor);
    let wait_until = Instant::now() + Duration::from_secs(10);
    let probe = loop {
        if let Some(p) = client::probe(sensor) {
            break p;
        }
        assert!(Instant::now() < wait_until, "the run's stream never started");
        std::thread::sleep(Duration::from_micros(200));
    };
    // Bound to 0.0.0.0: reached on any loopback address.
    let target = std::net::SocketAddr::from(([127, 0, 0, 1], probe.local.port()));
    let socket = UdpSocket::bind("127.0.0.33:0").unwrap();
    let mut rng = Rng(0x5AAC_F100D);
    let mut buf = [0u8; 1472];
    let end = Instant::now() + Duration::from_secs_f64(FLOOD_S);
    while Instant::now() < end && !stop.load(Ordering::Relaxed) {
        for _ in 0..BURST {
            let r = rng.next();
            let len = match r % 3 {
                // Headers that would pass: the sensor's next numbers (as far as the
                // counters tell), status 0, and a force of 500 N the law must never see.
                0 => {
                    let next = probe.counters.records.load(Ordering::Relaxed) + 2 + (r >> 8) % 4;
                    let rec = Record {
                        rdt_sequence: next as u32,
                        ft_sequence: next as u32,
                        status: 0,
                        counts: [0, 0, 500_000_000, 0, 0, 0],
                    };
                    buf[..RECORD_BYTES].copy_from_slice(&rec.encode());
                    RECORD_BYTES
                }
                // Any size, any bytes, including empty datagrams.
                _ => {
                    let len = ((r >> 16) % buf.len() as u64) as usize;
                    for b in &mut buf[..len] {
                        *b = rng.next() as u8;
                    }
                    len
                }
            };
            if socket.send_to(&buf[..len], target).is_ok() {
                sent.fetch_add(1, Ordering::Relaxed);
            }
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// S1 without its sensor noise (1e-4 N): period 0 reads the record the start took or a
/// newer one, by timing, and with noise the two differ and the runs part from there.
fn quiet(address: &str) -> String {
    let text = profile_text(address, "");
    assert!(text.contains("\nnoise_n = 1e-4"));
    text.replace("\nnoise_n = 1e-4", "\nnoise_n = 0.0")
}

fn first_tracking(r: &NetftRun) -> usize {
    r.log
        .cycles
        .iter()
        .position(|c| c.phase == Phase::Tracking)
        .expect("tracks")
}

#[test]
fn a_flood_of_foreign_datagrams_is_counted_and_the_law_never_sees_one() {
    // Held for both runs: the flooder waits for the second run's stream, not for a slot.
    // All of them: the comparison is of the records' timing, and a second cell beside it
    // delays the sensor's records by tens of periods on this 2-core host.
    let _slots = crate::realtime::all_slots();
    let clean_addr = "127.0.0.31:49152";
    let clean = run_in_slot("clean", clean_addr, &quiet(clean_addr), DURATION_S);

    let flood_addr = "127.0.0.32:49152";
    let stop = Arc::new(AtomicBool::new(false));
    let sent = Arc::new(AtomicU64::new(0));
    let flooder = {
        let (stop, sent) = (stop.clone(), sent.clone());
        std::thread::spawn(move || flood(flood_addr, &stop, &sent))
    };
    let flooded = run_in_slot("flood", flood_addr, &quiet(flood_addr), DURATION_S);
    stop.store(true, Ordering::Relaxed);
    flooder.join().unwrap();
    let sent = sent.load(Ordering::Relaxed);
    let s = flooded.stats;
    eprintln!(
        "flood: {sent} datagrams sent; client {s:?}; clean {:?}",
        clean.stats
    );

    // Every datagram came from elsewhere than the sensor: foreign, all of them, and no
    // record of the sensor was lost, late, bad or in error because of them.
    assert!(
        sent as f64 >= 0.5 * 1000.0 * BURST as f64 * FLOOD_S,
        "{sent} sent"
    );
    assert_eq!(s.foreign, sent, "every datagram counted as foreign");
    assert_eq!(
        (s.bad, s.out_of_order, s.status_errors, s.lost),
        (0, 0, 0, 0),
        "{s:?}"
    );
    assert_eq!(clean.stats.foreign, 0);

    // The flood covered the tracking.
    let t = first_tracking(&flooded);
    assert!((t as f64) * 0.005 < FLOOD_S - 0.5, "tracking from period {t}");
    assert!(flooded.log.cycles.iter().all(|c| c.faults.is_empty()));

    // The law saw what it would have seen without the flood: the same force in every
    // period, to the bit (the emulator sends the simulator's force of the last period,
    // which the simulator without noise makes the same in both runs), until one run
    // misses a sample, by the log's own figures: one after a wake-up more than 1 ms late
    // (its command went out so late that no record after it may have come yet); one whose
    // sample is more than 3 ms old (then it may have left before the last command, which
    // went out at most 1 ms after its deadline, 5 ms before this read; or none came and
    // the loop reused the last feedback); or one whose force repeats the last one while
    // the other run's changes. From there the runs part; on loopback that is the
    // scheduler's doing (the tests run without SCHED_FIFO), and it happens without the
    // flood as often as with it.
    let (a, b) = (&clean.log.cycles, &flooded.log.cycles);
    assert_eq!(a.len(), b.len());
    let repeats = |c: &[Cycle], k: usize| c[k].f_e_n.to_bits() == c[k - 1].f_e_n.to_bits();
    let missed = |c: &[Cycle], k: usize| c[k].sensor_age_us > 3000.0 || c[k - 1].period_error_us > 1000.0;
    let same_until = (1..a.len())
        .find(|&k| missed(a, k) || missed(b, k) || repeats(a, k) != repeats(b, k))
        .unwrap_or(a.len());
    let missed = match same_until {
        k if k == a.len() => "none",
        k if missed(a, k) || (!missed(b, k) && repeats(a, k)) => "clean run",
        _ => "flooded run",
    };
    let late_us = |c: &[Cycle]| {
        c.get(same_until.wrapping_sub(1))
            .map(|c| (c.period_error_us, c.compute_us))
    };
    eprintln!(
        "flood: periods 0..{same_until} of {} compared to the bit; first missed sample: {missed} \
         (period before: wake-up late, compute µs: clean {:?}, flooded {:?})",
        a.len(),
        late_us(a),
        late_us(b)
    );
    for (x, y) in a[..same_until].iter().zip(&b[..same_until]) {
        assert_eq!(
            (x.f_e_n.to_bits(), x.x_c_m.to_bits()),
            (y.f_e_n.to_bits(), y.x_c_m.to_bits()),
            "period {}: f_e {} N, x_c {} m flooded; {} N, {} m clean",
            x.n,
            y.f_e_n,
            y.x_c_m,
            x.f_e_n,
            x.x_c_m
        );
        assert_eq!((x.phase, x.mode), (y.phase, y.mode), "period {}", x.n);
    }
    // Period by period, whatever the timing: S1's surface is a massless spring, k_e =
    // 1000 N/m at x_e = -0.27 m, read without noise, and the emulator sends it in counts
    // of 1 µN (counts_per_n = 1e6), so every force the law saw is that spring's at the
    // tool's position of its own period (a fresh sample) or of one a few periods before
    // (a late one: up to 40 periods on a loaded host, where the console's wake-ups are late
    // and the sensor's records with them), to the count. A garbage record's 500 N is none of these. The reading
    // carries the tool's weight, which the cell's gravity compensation takes out again
    // in floating point: what is left of it (1e-14 N) is far below a count.
    let spring = |x_m: f64| {
        let f_n = if x_m < -0.27 { 1000.0 * (-0.27 - x_m) } else { 0.0 };
        f64::from((f_n * 1e6).round() as i32) / 1e6
    };
    const RESIDUE_N: f64 = 1e-9;
    const MAX_AGE_PERIODS: usize = 40;
    for (name, run) in [("clean", a), ("flooded", b)] {
        let mut age_periods = [0usize; MAX_AGE_PERIODS];
        for k in 0..run.len() {
            let age = (0..MAX_AGE_PERIODS.min(k + 1))
                .find(|&j| (run[k].f_e_n - spring(run[k - j].x_m)).abs() < RESIDUE_N)
                .unwrap_or_else(|| {
                    panic!(
                        "{name} period {k}: f_e {} N is no spring force of x_m {} m or before",
                        run[k].f_e_n, run[k].x_m
                    )
                });
            age_periods[age] += 1;
        }
        eprintln!("flood: {name} run: periods whose force is 0, 1, 2, … periods old: {age_periods:?}");
    }
    // Over the whole run, at least: no force outside the clean run's range, give or take
    // 1 N for runs that parted (the flood's records say 500 N).
    let (lo, hi) = a.iter().fold((f64::MAX, f64::MIN), |(lo, hi), c| {
        (lo.min(c.f_e_n), hi.max(c.f_e_n))
    });
    for y in b {
        assert!(
            (lo - 1.0..=hi + 1.0).contains(&y.f_e_n),
            "period {}: f_e {} N, clean run {lo}..{hi} N",
            y.n,
            y.f_e_n
        );
    }
}

//! What the RDT receive task costs at the sensor's top rate: the emulator streams 7,000
//! records a second over loopback, and the CPU time of the client's I/O thread
//! ("saac-netft-io", its thread CPU clock read by tid) is taken as a share of one core
//! over the wall time.
//!
//! Reference, in the same run and in alternating slices (the machine's clock is noisy):
//! a bare blocking loop on a plain thread that receives the same stream on its own
//! socket and decodes it with the same codec. The emulator streams to whoever asked last,
//! so each slice starts with a start request from the side whose turn it is.
//!
//! `cargo bench --features bench --bench netft [-- --quick]`; SAAC_NETFT_BENCH_S sets the seconds of each
//! side (default 10, quick 2).

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use saac_console::io::latest;
use saac_console::io::runtime::Placement;
use saac_console::netft::client::{self, IO_THREAD_NAME};
use saac_console::netft::codec::{RdtCommand, Record, Request};
use saac_console::netft::emulator::{EmulatorSetup, RdtEmulator};
use saac_console::netft::feed::SensedPeriod;
use saac_console::netft::gauges::SensorModel;

const RATE_HZ: f64 = 7000.0;
const SLICE_S: f64 = 0.5;
/// The share of one core the receive task may take.
const BUDGET: f64 = 0.05;

fn cpu_clock_ns(clock: libc::clockid_t) -> Option<u64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec for the call to write.
    let rc = unsafe { libc::clock_gettime(clock, &mut ts) };
    (rc == 0).then(|| ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
}

/// Linux's CPU clock of thread `tid` (MAKE_THREAD_CPUCLOCK(tid, CPUCLOCK_SCHED)).
fn thread_cpu_ns(tid: libc::pid_t) -> u64 {
    cpu_clock_ns((!tid << 3) | 6).unwrap_or(0)
}

/// CPU time of every thread of this process named `name`, summed (ns).
fn threads_cpu_ns(name: &str) -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    let mut total = 0;
    for e in dir.flatten() {
        let comm = std::fs::read_to_string(e.path().join("comm")).unwrap_or_default();
        if comm.trim_end() != name {
            continue;
        }
        if let Some(tid) = e.file_name().to_str().and_then(|s| s.parse::<libc::pid_t>().ok()) {
            total += thread_cpu_ns(tid);
        }
    }
    total
}

/// The reference: a blocking receive loop with the same decode and a newest value.
struct Bare {
    socket: UdpSocket,
    tid: Arc<AtomicI32>,
    records: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Bare {
    fn start() -> Bare {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        let rx = socket.try_clone().expect("clone");
        rx.set_read_timeout(Some(Duration::from_millis(50)))
            .expect("timeout");
        let (tid, records, stop) = (
            Arc::new(AtomicI32::new(0)),
            Arc::new(AtomicU64::new(0)),
            Arc::new(AtomicBool::new(false)),
        );
        let (t, r, s) = (tid.clone(), records.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("bench-bare-rdt".into())
            .spawn(move || {
                // SAFETY: gettid has no arguments and cannot fail.
                t.store(
                    unsafe { libc::syscall(libc::SYS_gettid) } as i32,
                    Ordering::Release,
                );
                let mut buf = [0u8; 2048];
                let mut newest = Record::default();
                while !s.load(Ordering::Relaxed) {
                    if let Ok((n, _)) = rx.recv_from(&mut buf) {
                        if let Ok(rec) = Record::decode(&buf[..n]) {
                            if rec.rdt_sequence.wrapping_sub(newest.rdt_sequence) < u32::MAX / 2 {
                                newest = rec;
                            }
                            r.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
                std::hint::black_box(newest);
            })
            .expect("thread");
        while tid.load(Ordering::Acquire) == 0 {
            std::thread::yield_now();
        }
        Bare {
            socket,
            tid,
            records,
            stop,
            thread: Some(thread),
        }
    }

    fn cpu_ns(&self) -> u64 {
        thread_cpu_ns(self.tid.load(Ordering::Acquire))
    }
}

impl Drop for Bare {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[derive(Default)]
struct Side {
    wall_ns: u64,
    cpu_ns: u64,
    records: u64,
    slices: usize,
}

impl Side {
    fn share(&self) -> f64 {
        self.cpu_ns as f64 / self.wall_ns.max(1) as f64
    }
    fn row(&self, what: &str) {
        let wall_s = self.wall_ns as f64 / 1e9;
        println!(
            "| {what} | {} | {wall_s:.2} | {} | {:.0} | {:.2} | {:.2} | {:.2} |",
            self.slices,
            self.records,
            self.records as f64 / wall_s,
            self.cpu_ns as f64 / 1e6,
            self.cpu_ns as f64 / 1e3 / self.records.max(1) as f64,
            100.0 * self.share(),
        );
    }
}

/// One slice: ask for the stream on `from`, wait a little for it to move over, then take
/// wall time, CPU time and records over SLICE_S.
fn slice(
    from: &UdpSocket,
    emu: SocketAddr,
    cpu: &dyn Fn() -> u64,
    records: &dyn Fn() -> u64,
    side: &mut Side,
) {
    let _ = from.send_to(
        &Request {
            command: RdtCommand::Start,
            count: 0,
        }
        .encode(),
        emu,
    );
    // Records already on the way to the other side land there.
    std::thread::sleep(Duration::from_millis(20));
    let (c0, r0, t0) = (cpu(), records(), Instant::now());
    std::thread::sleep(Duration::from_secs_f64(SLICE_S));
    let (c1, r1, t1) = (cpu(), records(), Instant::now());
    side.wall_ns += (t1 - t0).as_nanos() as u64;
    side.cpu_ns += c1 - c0;
    side.records += r1 - r0;
    side.slices += 1;
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let per_side_s: f64 = std::env::var("SAAC_NETFT_BENCH_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if quick { 2.0 } else { 10.0 });
    let slices = ((per_side_s / SLICE_S).ceil() as usize).max(1);

    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind the emulator");
    let (_feed, source) = latest::cell(SensedPeriod::held([1.0, -2.0, 10.0, 0.1, -0.2, 0.03]));
    let emu = RdtEmulator::start(
        socket,
        source,
        EmulatorSetup {
            rate_hz: RATE_HZ,
            counts_per_n: 1e6,
            counts_per_nm: 1e6,
            faults: vec![],
            seed: 1,
            fifo_priority: None,
            sensor: SensorModel::default(),
        },
    )
    .expect("emulator");
    let addr = emu.addr();
    let stream = match client::start(&addr.to_string(), 2.0, false, Placement::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let bare = Bare::start();

    let client_cpu = || threads_cpu_ns(IO_THREAD_NAME);
    let client_records = || stream.counters.records.load(Ordering::Relaxed);
    let bare_cpu = || bare.cpu_ns();
    let bare_records = || bare.records.load(Ordering::Relaxed);
    let emu_cpu0 = threads_cpu_ns("saac-emulate-rd");
    let t_start = Instant::now();
    let (mut a, mut b) = (Side::default(), Side::default());
    for i in 0..slices {
        // Alternate which goes first, so that neither always follows the other.
        if i % 2 == 0 {
            slice(&stream.socket, addr, &client_cpu, &client_records, &mut a);
            slice(&bare.socket, addr, &bare_cpu, &bare_records, &mut b);
        } else {
            slice(&bare.socket, addr, &bare_cpu, &bare_records, &mut b);
            slice(&stream.socket, addr, &client_cpu, &client_records, &mut a);
        }
    }
    let emu_share =
        (threads_cpu_ns("saac-emulate-rd") - emu_cpu0) as f64 / t_start.elapsed().as_nanos() as f64;
    let _ = client::send(&stream.socket, addr, RdtCommand::Stop, 0);

    println!(
        "RDT receive at {RATE_HZ} Hz over loopback, {SLICE_S} s slices alternating with a bare blocking loop"
    );
    println!();
    println!(
        "| receiver | slices | wall s | records | records/s | cpu ms | cpu µs/record | share of a core % |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    a.row("client (saac-netft-io, tokio)");
    b.row("bare (blocking recv_from)");
    println!();
    let st = stream.counters.snapshot();
    println!(
        "client over bare: {:.2}×; emulator thread {:.1} % of a core over the whole run; client counters {st:?}",
        a.share() / b.share().max(1e-12),
        100.0 * emu_share
    );
    println!(
        "receive task under {:.0} % of a core at {RATE_HZ} Hz ({:.2} µs a record): {}",
        100.0 * BUDGET,
        BUDGET / RATE_HZ * 1e6,
        if a.share() < BUDGET { "yes" } else { "NO" }
    );
}

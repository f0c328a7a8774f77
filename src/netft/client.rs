//! The RDT client: one UDP socket, a tokio task that receives the stream and keeps the
//! newest record (with the kernel's arrival time) in a lock-free newest-value cell, and
//! counts what it had to drop. The task drains the socket each wake and then rests
//! `REST`, so that a 7 kHz stream costs a wake per few records, not one each. The control thread's side is `NetftForce` (`device.rs`).
//!
//! The socket is not `connect`ed: every datagram is read, so that one from another
//! address (a flood, a second sensor) is counted as foreign and dropped rather than
//! silently filtered by the kernel.

use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::io::Interest;

use super::codec::{RdtCommand, Record, Request, RECORD_BYTES};
use super::stamped;
use crate::io::latest::{self, Writer};
use crate::io::runtime::{IoRuntime, Placement};
use crate::pacer::monotonic_ns;
use crate::rt::RtSettings;

pub const IO_THREAD_NAME: &str = "saac-netft-io";

/// The newest record and when it arrived (CLOCK_MONOTONIC, ns).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Received {
    pub record: Record,
    pub recv_ns: u64,
}

/// Counters of the receive task, read by the control thread.
#[derive(Debug, Default)]
pub struct Counters {
    /// Records taken (in order).
    pub records: AtomicU64,
    /// Records the sensor sent that never came: the gaps in `rdt_sequence`.
    pub lost: AtomicU64,
    /// Records at or before the newest one taken (late or repeated): dropped.
    pub out_of_order: AtomicU64,
    /// Datagrams from the sensor's address that are not a record (wrong length).
    pub bad: AtomicU64,
    /// Datagrams from any other address.
    pub foreign: AtomicU64,
    /// Records with a status word that is not 0; the newest such word.
    pub status_errors: AtomicU64,
    pub last_status: AtomicU32,
    /// The socket failed; the task ended.
    pub failed: AtomicBool,
}

/// A snapshot of the counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NetftStats {
    pub records: u64,
    pub lost: u64,
    pub out_of_order: u64,
    pub bad: u64,
    pub foreign: u64,
    pub status_errors: u64,
    pub last_status: u32,
}

impl Counters {
    pub fn snapshot(&self) -> NetftStats {
        let g = |a: &AtomicU64| a.load(Ordering::Relaxed);
        NetftStats {
            records: g(&self.records),
            lost: g(&self.lost),
            out_of_order: g(&self.out_of_order),
            bad: g(&self.bad),
            foreign: g(&self.foreign),
            status_errors: g(&self.status_errors),
            last_status: self.last_status.load(Ordering::Relaxed),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum NetftError {
    #[error("netft.address {0:?} is not a host:port this machine can resolve")]
    Address(String),
    #[error("cannot open a UDP socket for the sensor: {0}")]
    Socket(std::io::Error),
    // `cause`, not `source`: thiserror would make it the `source()` too, and a chain
    // printed with `{:#}` would show the reason twice.
    #[error("cannot send to the sensor at {addr}: {cause}")]
    Send { addr: SocketAddr, cause: std::io::Error },
    #[error("no RDT record from {addr} within {timeout_s} s of the start request: is the sensor on, at that address, and not streaming to another host? (netft.connect_timeout_s)")]
    NoRecord { addr: SocketAddr, timeout_s: f64 },
    #[error("the sensor at {addr} reports status {status:#010x} at start")]
    Status { addr: SocketAddr, status: u32 },
    #[error("cannot start the sensor's I/O thread: {0}")]
    Runtime(String),
}

/// What `start` hands the device: the first record, the newest-value cell's reader, the
/// counters and a socket to send requests with.
pub struct Stream {
    pub first: Received,
    pub newest: latest::Reader<Received>,
    pub counters: Arc<Counters>,
    pub socket: UdpSocket,
    pub addr: SocketAddr,
    /// Ends the receive task when dropped.
    pub rt: IoRuntime,
}

/// A stream as seen from outside the backend that owns it: the sensor's address, the
/// local address its records come to, and the receive task's counters. The counters are
/// not in the period records (only `sensor_lost` is), and the backend is boxed inside
/// the engine, so a test of a whole run finds them here.
#[derive(Debug, Clone)]
pub struct StreamProbe {
    pub sensor: SocketAddr,
    pub local: SocketAddr,
    pub counters: Arc<Counters>,
}

/// Streams started in this process, newest last; a few are kept (a console reconnecting
/// all day must not grow this).
static PROBES: Mutex<Vec<StreamProbe>> = Mutex::new(Vec::new());
const PROBES_KEPT: usize = 16;

fn register(p: StreamProbe) {
    // A panic elsewhere with the lock held leaves the list as it was: still usable.
    let mut v = PROBES.lock().unwrap_or_else(|e| e.into_inner());
    if v.len() >= PROBES_KEPT {
        v.remove(0);
    }
    v.push(p);
}

/// The newest stream started in this process from the sensor at `sensor`, if any.
pub fn probe(sensor: SocketAddr) -> Option<StreamProbe> {
    let v = PROBES.lock().unwrap_or_else(|e| e.into_inner());
    v.iter().rev().find(|p| p.sensor == sensor).cloned()
}

pub fn resolve(address: &str) -> Result<SocketAddr, NetftError> {
    address
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| NetftError::Address(address.to_string()))
}

pub fn send(socket: &UdpSocket, addr: SocketAddr, command: RdtCommand, count: u32) -> Result<(), NetftError> {
    socket
        .send_to(&Request { command, count }.encode(), addr)
        .map(|_| ())
        .map_err(|source| NetftError::Send { addr, cause: source })
}

/// Wait (before the run, blocking) for the next record from `addr`, until `deadline`.
fn first_record(socket: &UdpSocket, addr: SocketAddr, deadline: Instant) -> Option<Record> {
    let mut buf = [0u8; 64];
    loop {
        let left = deadline.checked_duration_since(Instant::now())?;
        let _ = socket.set_read_timeout(Some(left.max(Duration::from_millis(1))));
        match socket.recv_from(&mut buf) {
            Ok((n, from)) if from == addr => {
                if let Ok(r) = Record::decode(&buf[..n]) {
                    return Some(r);
                }
            }
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return None
            }
            Err(_) => return None,
        }
    }
}

/// Ask the sensor to stream (unlimited) and wait for its first record; then hand the
/// socket to the receive task. `bias`: send the software bias first and take the first
/// record that follows it. `placement`: the receive thread's (see `placement`).
pub fn start(address: &str, timeout_s: f64, bias: bool, placement: Placement) -> Result<Stream, NetftError> {
    let addr = resolve(address)?;
    let local: SocketAddr = if addr.is_ipv4() {
        "0.0.0.0:0"
            .parse()
            .map_err(|_| NetftError::Address(address.into()))?
    } else {
        "[::]:0"
            .parse()
            .map_err(|_| NetftError::Address(address.into()))?
    };
    let socket = UdpSocket::bind(local).map_err(NetftError::Socket)?;
    let deadline = Instant::now() + Duration::from_secs_f64(timeout_s);
    send(&socket, addr, RdtCommand::Start, 0)?;
    let no_record = || NetftError::NoRecord { addr, timeout_s };
    let mut first = first_record(&socket, addr, deadline).ok_or_else(no_record)?;
    if bias {
        send(&socket, addr, RdtCommand::Bias, 0)?;
        // Records already in flight were measured before the bias: skip a few, then the
        // stream is biased (ATI applies it from the next sample).
        for _ in 0..8 {
            first = first_record(&socket, addr, deadline).ok_or_else(no_record)?;
        }
    }
    if first.status != 0 {
        let _ = send(&socket, addr, RdtCommand::Stop, 0);
        return Err(NetftError::Status {
            addr,
            status: first.status,
        });
    }
    let first = Received {
        record: first,
        recv_ns: monotonic_ns(),
    };
    let (writer, newest) = latest::cell(first);
    let counters = Arc::new(Counters::default());
    let rt =
        IoRuntime::placed(IO_THREAD_NAME, 1, placement).map_err(|e| NetftError::Runtime(e.to_string()))?;
    let task_socket = socket.try_clone().map_err(NetftError::Socket)?;
    task_socket.set_nonblocking(true).map_err(NetftError::Socket)?;
    let task_counters = counters.clone();
    let last = first.record.rdt_sequence;
    if let Ok(local) = socket.local_addr() {
        register(StreamProbe {
            sensor: addr,
            local,
            counters: counters.clone(),
        });
    }
    rt.handle().spawn(async move {
        match tokio::net::UdpSocket::from_std(task_socket) {
            Ok(s) => receive(s, addr, writer, task_counters, last).await,
            Err(_) => task_counters.failed.store(true, Ordering::Release),
        }
    });
    Ok(Stream {
        first,
        newest,
        counters,
        socket,
        addr,
        rt,
    })
}

/// The priority of the sensor's threads (the receive task; an emulated sensor's stream)
/// below the control thread's: the stream is the law's input, so a busy I/O CPU must not
/// age it, but the control thread comes first. Off the control CPU either way.
pub const BELOW_CONTROL: i32 = 10;

/// Where the receive thread runs for a run with real-time settings `rt`.
pub fn placement(rt: &RtSettings) -> Placement {
    Placement {
        avoid_cpu: rt.cpu,
        fifo_priority: rt.fifo_priority.map(|p| (p - BELOW_CONTROL).max(1)),
    }
}

/// Where a record stands against the newest taken, by `rdt_sequence` (mod 2^32).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// Newer, after `lost` missing ones.
    Next { lost: u32 },
    /// The same or older: late or repeated.
    Old,
}

pub fn order(last: u32, seq: u32) -> Order {
    let d = seq.wrapping_sub(last);
    if d == 0 || d > u32::MAX / 2 {
        Order::Old
    } else {
        Order::Next { lost: d - 1 }
    }
}

/// On a stream whose records come closer than `FAST_INTERVAL_NS` (faster than 2.5 kHz,
/// by the kernel's stamps) the task rests this long after each drain before it looks
/// again: at 7 kHz one wake then takes about seven records instead of one (a record's
/// CPU is mostly the wake-up), and a record waits at most this long, its age still
/// counted from its stamp. A slower stream (1 kHz) is read as each record comes.
const REST: Duration = Duration::from_micros(1000);
const FAST_INTERVAL_NS: f64 = 400_000.0;

async fn receive(
    socket: tokio::net::UdpSocket,
    sensor: SocketAddr,
    mut newest: Writer<Received>,
    c: Arc<Counters>,
    mut last: u32,
) {
    let fd = socket.as_raw_fd();
    // Without the kernel's stamps, a record's arrival is when the task read it.
    let stamps = stamped::enable(fd).is_ok();
    let mut buf = [0u8; 2048];
    let (mut last_arrival_ns, mut interval_ns) = (monotonic_ns(), 1e6);
    loop {
        if socket.readable().await.is_err() {
            c.failed.store(true, Ordering::Release);
            return;
        }
        let offset_ns = stamped::realtime_minus_monotonic_ns();
        let mut taken = None;
        loop {
            let d = match socket.try_io(Interest::READABLE, || stamped::recv(fd, &mut buf)) {
                Ok(d) => d,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                // ICMP port unreachable from an earlier send: not the stream's end.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => continue,
                Err(_) => {
                    c.failed.store(true, Ordering::Release);
                    return;
                }
            };
            let recv_ns = match d.arrival_realtime_ns.filter(|_| stamps) {
                Some(t) => u64::try_from(i128::from(t) - offset_ns).unwrap_or(0),
                None => monotonic_ns(),
            };
            let bytes = &buf[..d.len.min(buf.len())];
            if let Some(r) = take(bytes, d.len, d.from, sensor, &c, &mut last, recv_ns) {
                // The stream's interval, smoothed over about eight records.
                let dt_ns = recv_ns.saturating_sub(last_arrival_ns) as f64;
                interval_ns += (dt_ns.min(1e9) - interval_ns) / 8.0;
                last_arrival_ns = recv_ns;
                taken = Some(r);
            }
        }
        if let Some(r) = taken {
            newest.publish(r);
        }
        if interval_ns < FAST_INTERVAL_NS {
            // This runtime holds this task alone: resting its thread delays nothing else.
            std::thread::sleep(REST);
        }
    }
}

/// One datagram: counted, and a record in order if it is one.
fn take(
    bytes: &[u8],
    len: usize,
    from: Option<SocketAddr>,
    sensor: SocketAddr,
    c: &Counters,
    last: &mut u32,
    recv_ns: u64,
) -> Option<Received> {
    if from != Some(sensor) {
        c.foreign.fetch_add(1, Ordering::Relaxed);
        return None;
    }
    let record = match Record::decode(bytes) {
        Ok(r) if len == RECORD_BYTES => r,
        _ => {
            c.bad.fetch_add(1, Ordering::Relaxed);
            return None;
        }
    };
    match order(*last, record.rdt_sequence) {
        Order::Old => {
            c.out_of_order.fetch_add(1, Ordering::Relaxed);
            return None;
        }
        Order::Next { lost } => {
            c.lost.fetch_add(u64::from(lost), Ordering::Relaxed);
            *last = record.rdt_sequence;
        }
    }
    if record.status != 0 {
        c.status_errors.fetch_add(1, Ordering::Relaxed);
        c.last_status.store(record.status, Ordering::Relaxed);
    }
    c.records.fetch_add(1, Ordering::Relaxed);
    Some(Received { record, recv_ns })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_gaps_are_lost_records_and_old_ones_are_out_of_order() {
        assert_eq!(order(10, 11), Order::Next { lost: 0 });
        assert_eq!(order(10, 14), Order::Next { lost: 3 });
        assert_eq!(order(10, 10), Order::Old);
        assert_eq!(order(10, 9), Order::Old);
        // Across the wrap of the 32-bit counter.
        assert_eq!(order(u32::MAX, 0), Order::Next { lost: 0 });
        assert_eq!(order(u32::MAX - 1, 1), Order::Next { lost: 2 });
        assert_eq!(order(1, u32::MAX), Order::Old);
    }
}

//! The RDT sensor as the control thread sees it: each period, the newest record from the
//! receive task, scaled to N and N·m and turned from the sensor's frame into the
//! flange's. Never waits on the socket; every fault is typed:
//! - no record for `netft.stale_s` → STALE_FEEDBACK;
//! - a status word that is not 0 → NODE_FAULT;
//! - a datagram from the sensor that is not a record → BAD_FRAME;
//! - the socket failed → LINK_LOST.
//!
//! Lost (sequence gaps), out-of-order and foreign datagrams are counted only: the
//! staleness limit catches a stream that is really gone.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use super::client::{self, Counters, NetftError, NetftStats, Received, Stream};
use super::codec::{wrench_of, RdtCommand};
use super::mount::Mount;
use crate::cycle::Faults;
use crate::device::{ForceDevice, LinkStatus, SensorHealth};
use crate::io::latest;
use crate::io::runtime::{IoRuntime, Placement};
use crate::pacer::monotonic_ns;
use crate::profile::netft::{NetftParams, NetftTare};

/// The rate is counted over windows of this length.
const RATE_WINDOW_NS: u64 = 500_000_000;

pub struct NetftForce {
    newest: latest::Reader<Received>,
    counters: Arc<Counters>,
    socket: std::net::UdpSocket,
    addr: std::net::SocketAddr,
    counts_per_n: f64,
    counts_per_nm: f64,
    mount: Mount,
    stale_ns: u64,
    last_seq: u64,
    last_recv_ns: u64,
    /// Latched per episode, so the fault is raised once until the stream is good again.
    stale_raised: bool,
    bad_seen: u64,
    status_seen: u64,
    faults: Faults,
    health: SensorHealth,
    rate_window: (u64, u64),
    stopped: bool,
    /// Last: ends the receive task after the fields above are gone.
    _rt: IoRuntime,
}

impl NetftForce {
    /// Start the stream (and the sensor's own bias, if the profile asks for it); the first
    /// record is the device's first wrench. Before the run: this waits.
    pub fn start(p: &NetftParams, placement: Placement) -> Result<(NetftForce, [f64; 6]), NetftError> {
        let s = client::start(
            &p.address,
            p.connect_timeout_s,
            p.tare == NetftTare::Sensor,
            placement,
        )?;
        Ok(Self::from_stream(s, p))
    }

    fn from_stream(s: Stream, p: &NetftParams) -> (NetftForce, [f64; 6]) {
        let now = monotonic_ns();
        let dev = NetftForce {
            newest: s.newest,
            counters: s.counters,
            socket: s.socket,
            addr: s.addr,
            counts_per_n: p.counts_per_n,
            counts_per_nm: p.counts_per_nm,
            mount: Mount::new(p.sensor_rpy_rad, p.sensor_xyz_m),
            stale_ns: (p.stale_s * 1e9) as u64,
            last_seq: 0,
            last_recv_ns: s.first.recv_ns,
            stale_raised: false,
            bad_seen: 0,
            status_seen: 0,
            faults: Faults::NONE,
            health: SensorHealth::default(),
            rate_window: (now, 0),
            stopped: false,
            _rt: s.rt,
        };
        let first = dev.scaled(&s.first);
        (dev, first)
    }

    fn scaled(&self, r: &Received) -> [f64; 6] {
        self.mount
            .into_flange(wrench_of(&r.record.counts, self.counts_per_n, self.counts_per_nm))
    }

    pub fn stats(&self) -> NetftStats {
        self.counters.snapshot()
    }

    fn update_rate(&mut self, now_ns: u64) {
        let (t0, n0) = self.rate_window;
        let dt = now_ns.saturating_sub(t0);
        if dt >= RATE_WINDOW_NS {
            let n = self.counters.records.load(Ordering::Relaxed);
            self.health.rate_hz = (n - n0) as f64 / (dt as f64 / 1e9);
            self.rate_window = (now_ns, n);
        }
    }
}

impl ForceDevice for NetftForce {
    fn name(&self) -> &'static str {
        "netft"
    }

    fn wrench(&mut self) -> Option<[f64; 6]> {
        let now = monotonic_ns();
        self.update_rate(now);
        let bad = self.counters.bad.load(Ordering::Relaxed);
        if bad != self.bad_seen {
            self.bad_seen = bad;
            self.faults.insert(Faults::BAD_FRAME);
        }
        // Every record in error counts, not only the newest at this read: at 7 kHz a
        // period brings 35 records and only one of them is the newest.
        let status_errors = self.counters.status_errors.load(Ordering::Relaxed);
        if status_errors != self.status_seen {
            self.status_seen = status_errors;
            self.faults.insert(Faults::NODE_FAULT);
        }
        self.health.lost = self.counters.lost.load(Ordering::Relaxed);
        let s = self.newest.newest();
        if s.seq == self.last_seq {
            let age = now.saturating_sub(self.last_recv_ns);
            self.health.age_us = age as f64 / 1e3;
            if age > self.stale_ns && !self.stale_raised {
                self.stale_raised = true;
                self.faults.insert(Faults::STALE_FEEDBACK);
            }
            return None;
        }
        self.last_seq = s.seq;
        self.last_recv_ns = s.value.recv_ns;
        self.stale_raised = false;
        self.health.age_us = now.saturating_sub(s.value.recv_ns) as f64 / 1e3;
        if s.value.record.status != 0 {
            // Raised above too, unless this record came after the count was read. A
            // sensor in error measures nothing to trust.
            self.faults.insert(Faults::NODE_FAULT);
            return Some([f64::NAN; 6]);
        }
        Some(self.scaled(&s.value))
    }

    fn take_faults(&mut self) -> Faults {
        if self.counters.failed.load(Ordering::Acquire) {
            self.faults.insert(Faults::LINK_LOST);
        }
        std::mem::take(&mut self.faults)
    }

    fn link(&self) -> LinkStatus {
        if self.counters.failed.load(Ordering::Acquire) {
            LinkStatus::Lost
        } else {
            LinkStatus::Ready
        }
    }

    fn health(&self) -> Option<SensorHealth> {
        Some(self.health)
    }

    fn shutdown(&mut self) {
        if !self.stopped {
            self.stopped = true;
            // One datagram; a sensor that misses it stops on its own when nobody asks.
            let _ = client::send(&self.socket, self.addr, RdtCommand::Stop, 0);
        }
    }
}

impl Drop for NetftForce {
    fn drop(&mut self) {
        self.shutdown();
    }
}

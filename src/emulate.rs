//! `saac emulate`: every device of a profile's cell, played from the simulator where the
//! profile says they are: the AUBO cabinet's ARCS server (TCP), the CAN bus (socketcand
//! over TCP) and the RDT force sensor (UDP). Beside the arm's device (an ARCS cabinet, a
//! CAN cell) the RDT sensor reads the wrench of that device's client (one simulator for
//! the whole cell); beside the simulated arm it reads the simulator at the start pose.

use std::io::Write;
use std::net::{SocketAddr, TcpListener, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use crate::arm::period_wrench::PeriodWrench;
use crate::arm::trace::ForceTrace;
use crate::cli::EmulateArgs;
use crate::engine::signals;
use crate::io::latest;
use crate::netft::emulator::{EmulatorSetup, RdtEmulator};
use crate::netft::feed::{SensedPeriod, WrenchFeed};
use crate::pacer::{monotonic_ns, sleep_until_ns};
use crate::profile::arcs::ArcsParams;
use crate::profile::arm::{ArmKind, SensorKind};
use crate::profile::netft::{NetftParams, RATE_RANGE_HZ};
use crate::profile::{self, Profile, ProfileError};
use crate::sim::Simulator;

#[derive(Debug)]
pub enum EmulateError {
    Profile(ProfileError),
    /// The command line or the profile does not make a cell to play.
    Usage(String),
    Runtime(String),
}

/// A device `saac emulate` plays for the profile's cell.
enum Device {
    Arcs(ArcsParams),
    Can,
    Rdt(NetftParams),
}

impl Device {
    fn name(&self) -> &'static str {
        match self {
            Device::Arcs(_) => "ARCS",
            Device::Can => "CAN",
            Device::Rdt(_) => "RDT",
        }
    }
}

/// Every device of the profile's cell that has a table: the ARCS cabinet, the CAN bus,
/// the RDT sensor. A profile whose `[cell]` names the simulator may carry an [arcs] or a
/// [can] table for `saac emulate`; the RDT sensor is played when the cell's sensor is it.
fn devices(p: &Profile) -> Vec<(Device, String)> {
    let c = &p.cell;
    let mut v = Vec::new();
    if let Some(a) = &p.arcs {
        if c.is_sim() || c.arm == ArmKind::Arcs || c.sensor == SensorKind::Arcs {
            v.push((Device::Arcs(a.clone()), a.address.clone()));
        }
    }
    if let Some(can) = &p.can {
        if c.is_sim() || c.arm == ArmKind::Can || c.sensor == SensorKind::Can {
            v.push((Device::Can, can.address.clone()));
        }
    }
    if let Some(n) = &p.netft {
        if c.sensor == SensorKind::Netft {
            v.push((Device::Rdt(n.clone()), n.address.clone()));
        }
    }
    v
}

enum Socket {
    Tcp(TcpListener),
    Udp(UdpSocket),
}

/// Every address first: one that cannot be had stops the command before any serving.
fn bind(d: &Device, addr: &str, what: &str) -> Result<(Socket, SocketAddr), EmulateError> {
    let cannot = |e: std::io::Error| EmulateError::Usage(format!("{what} {addr}: cannot listen: {e}"));
    let (s, local) = match d {
        Device::Rdt(_) => {
            let s = UdpSocket::bind(addr).map_err(cannot)?;
            let local = s.local_addr();
            (Socket::Udp(s), local)
        }
        _ => {
            let l = TcpListener::bind(addr).map_err(cannot)?;
            let local = l.local_addr();
            (Socket::Tcp(l), local)
        }
    };
    let local =
        local.map_err(|e| EmulateError::Runtime(format!("cannot read the listening address: {e}")))?;
    Ok((s, local))
}

/// What a served device hands back: with `--once`, its last state as JSON.
type DeviceEnd = Result<Option<String>, String>;

pub fn run(args: EmulateArgs) -> Result<(), EmulateError> {
    let (mut p, _) = profile::load(&args.profile).map_err(EmulateError::Profile)?;
    p.truth = profile::truth::Truth::parse(
        args.part_pose.as_deref(),
        args.payload.as_deref(),
        args.sensor_offsets.as_deref(),
    )
    .map_err(EmulateError::Usage)?;
    let devices = devices(&p);
    check_args(&args, devices.len())?;
    let bound = bind_all(&args, devices)?;
    if let Err(e) = signals::install(false) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM: {e}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, ends) = mpsc::channel::<(&'static str, DeviceEnd)>();
    // The RDT sensor's wrench, fed by the ARCS cabinet when there is one.
    let mut rdt = bound.iter().find_map(|(d, _, _)| match d {
        Device::Rdt(n) => Some(WrenchFeed::new(n, [0.0; 6])),
        _ => None,
    });
    // The arm's device feeds the sensor; without one the simulator at rest does.
    let feeder = bound.iter().find_map(|(d, _, _)| match (d, p.cell.arm) {
        (Device::Arcs(_), ArmKind::Arcs) => Some("the ARCS cabinet's wrench"),
        (Device::Can, ArmKind::Can) => Some("the CAN cell's wrench"),
        _ => None,
    });
    let mut s = Serving {
        p: &p,
        args: &args,
        stop: &stop,
        tx: &tx,
        out: std::io::stdout(),
        shown: args.profile.display().to_string(),
    };
    let mut others = 0usize;
    for (d, socket, local) in bound {
        match (d, socket) {
            (Device::Arcs(a), Socket::Tcp(listener)) => {
                s.start_arcs(&a, listener, local, rdt.as_ref().map(|(feed, _)| feed))?;
                others += 1;
            }
            (Device::Can, Socket::Tcp(listener)) => {
                s.start_can(listener, local, rdt.as_ref().map(|(feed, _)| feed))?;
                others += 1;
            }
            (Device::Rdt(n), Socket::Udp(socket)) => {
                let Some((feed, reader)) = rdt.take() else {
                    return Err(EmulateError::Runtime("the RDT sensor has no wrench feed".into()));
                };
                s.start_rdt(&n, socket, local, (feed, reader), feeder)?;
            }
            (d, _) => {
                return Err(EmulateError::Runtime(format!(
                    "{}: wrong kind of socket",
                    d.name()
                )))
            }
        }
    }
    let mut out = s.out;
    let _ = out.flush();
    drop(tx);
    wait_for_ends(&ends, &stop, others, args.once, &mut out)
}

/// The command line's own checks, before any address is bound.
fn check_args(args: &EmulateArgs, devices: usize) -> Result<(), EmulateError> {
    if devices == 0 {
        return Err(EmulateError::Usage(format!(
            "{}: saac emulate needs an [arcs] table, a [can] table or (with cell.sensor = \"netft\") a \
             [netft] table for the cell it plays",
            args.profile.display()
        )));
    }
    if args.listen.is_some() && devices > 1 {
        return Err(EmulateError::Usage(format!(
            "--listen: {} plays {} devices; each listens at the profile's address",
            args.profile.display(),
            devices
        )));
    }
    if let Some(r) = args.rdt_rate_hz {
        if !(RATE_RANGE_HZ[0]..=RATE_RANGE_HZ[1]).contains(&r) {
            return Err(EmulateError::Usage(format!(
                "--rdt-rate-hz {r}: must be {} to {}",
                RATE_RANGE_HZ[0], RATE_RANGE_HZ[1]
            )));
        }
    }
    Ok(())
}

/// Every device's socket, at `--listen` or the profile's address.
fn bind_all(
    args: &EmulateArgs,
    devices: Vec<(Device, String)>,
) -> Result<Vec<(Device, Socket, SocketAddr)>, EmulateError> {
    let mut bound = Vec::new();
    for (d, addr) in devices {
        let addr = args.listen.clone().unwrap_or(addr);
        let what = if args.listen.is_some() {
            "--listen".to_owned()
        } else {
            format!("{}'s address", d.name())
        };
        let (s, local) = bind(&d, &addr, &what)?;
        bound.push((d, s, local));
    }
    Ok(bound)
}

/// What starting each device needs: the profile, the flags, where ends go, the output.
struct Serving<'a> {
    p: &'a Profile,
    args: &'a EmulateArgs,
    stop: &'a Arc<AtomicBool>,
    tx: &'a mpsc::Sender<(&'static str, DeviceEnd)>,
    // Written, not printed: a reader that has gone away is no reason to panic.
    out: std::io::Stdout,
    shown: String,
}

impl Serving<'_> {
    fn start_arcs(
        &mut self,
        a: &ArcsParams,
        listener: TcpListener,
        local: SocketAddr,
        rdt: Option<&WrenchFeed>,
    ) -> Result<(), EmulateError> {
        let p = self.p;
        let mut cell = crate::arcs::emulator::CellSetup::new(p, a, &p.arm);
        if let (Some(feed), ArmKind::Arcs) = (rdt, p.cell.arm) {
            cell = cell.with_rdt(feed.clone());
        }
        let e = crate::arcs::emulator::Emulator::start(listener, cell, self.args.once, self.stop.clone())
            .map_err(EmulateError::Runtime)?;
        let how = match a.transport {
            crate::profile::arcs::ArcsTransport::Tcp => "TCP, the SDK's framing and login".to_owned(),
            crate::profile::arcs::ArcsTransport::Websocket => format!("WebSocket ws://{local}/, no login"),
        };
        let shown = &self.shown;
        let _ = writeln!(self.out, "saac emulate: ARCS on {local} ({how}; profile {shown})");
        spawn("saac-arcs-wait", self.tx.clone(), "ARCS", move || e.wait())
    }

    fn start_can(
        &mut self,
        listener: TcpListener,
        local: SocketAddr,
        rdt: Option<&WrenchFeed>,
    ) -> Result<(), EmulateError> {
        let p = self.p;
        let bus = p.can.as_ref().map_or("can0", |c| c.bus.as_str()).to_owned();
        let shown = &self.shown;
        let _ = writeln!(
            self.out,
            "saac emulate: CAN on {local} (socketcand, bus {bus}; profile {shown})"
        );
        let feed = match (rdt, p.cell.arm) {
            (Some(feed), ArmKind::Can) => Some(feed.clone()),
            _ => None,
        };
        let (p, once, flag) = (p.clone(), self.args.once, self.stop.clone());
        spawn("saac-can-emu", self.tx.clone(), "CAN", move || {
            let stopped = || flag.load(Ordering::Relaxed);
            crate::can::emulator::run_server_with(&listener, &p, once, &stopped, feed)
        })
    }

    /// `feeder` names the arm's device that feeds the sensor; without one the simulator
    /// holds the arm at the start pose.
    fn start_rdt(
        &mut self,
        n: &NetftParams,
        socket: UdpSocket,
        local: SocketAddr,
        (feed, reader): (WrenchFeed, latest::Reader<SensedPeriod>),
        feeder: Option<&str>,
    ) -> Result<(), EmulateError> {
        let runtime = |e: String| EmulateError::Runtime(e);
        let p = self.p;
        let mut setup = EmulatorSetup::played(n, p);
        if let Some(r) = self.args.rdt_rate_hz {
            setup.rate_hz = r;
        }
        let rate_hz = setup.rate_hz;
        let e = RdtEmulator::start(socket, reader, setup)
            .map_err(|e| runtime(format!("cannot play the RDT sensor: {e}")))?;
        let source = feeder.unwrap_or("the simulator at the start pose");
        let shown = &self.shown;
        let _ = writeln!(
            self.out,
            "saac emulate: RDT on {local} (UDP, {rate_hz} Hz, {} counts/N, {} counts/N·m; {source}; \
             profile {shown})",
            n.counts_per_n, n.counts_per_nm
        );
        if feeder.is_none() {
            let (p, flag) = (p.clone(), self.stop.clone());
            std::thread::Builder::new()
                .name("saac-emulate-sim".into())
                .spawn(move || hold_at_start(&p, &feed, &flag))
                .map_err(|e| runtime(format!("cannot start the simulator's thread: {e}")))?;
        }
        let (once, flag) = (self.args.once, self.stop.clone());
        spawn("saac-rdt-wait", self.tx.clone(), "RDT", move || {
            Ok(serve_rdt(e, once, &flag))
        })
    }
}

/// Until a signal, or with --once until every device has served its client (the RDT
/// sensor, beside others, until they have). `others` counts the devices other than it.
fn wait_for_ends(
    ends: &mpsc::Receiver<(&'static str, DeviceEnd)>,
    stop: &AtomicBool,
    mut others: usize,
    once: bool,
    out: &mut std::io::Stdout,
) -> Result<(), EmulateError> {
    let mut failure = None;
    loop {
        if signals::requested().is_some() {
            stop.store(true, Ordering::Relaxed);
        }
        match ends.recv_timeout(Duration::from_millis(50)) {
            Ok((name, end)) => {
                match end {
                    Ok(Some(j)) => {
                        let _ = writeln!(out, "{j}");
                        let _ = out.flush();
                    }
                    Ok(None) => {}
                    Err(e) => {
                        failure.get_or_insert(format!("{name}: {e}"));
                        stop.store(true, Ordering::Relaxed);
                    }
                }
                if name != "RDT" {
                    others -= 1;
                    if others == 0 && once {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
    }
    match failure {
        Some(e) => Err(EmulateError::Runtime(e)),
        None => Ok(()),
    }
}

/// A thread that runs `serve` and hands its end (as JSON) to the main loop.
fn spawn<S, F>(
    thread: &str,
    tx: mpsc::Sender<(&'static str, DeviceEnd)>,
    name: &'static str,
    serve: F,
) -> Result<(), EmulateError>
where
    S: serde::Serialize,
    F: FnOnce() -> Result<Option<S>, String> + Send + 'static,
{
    std::thread::Builder::new()
        .name(thread.into())
        .spawn(move || {
            let r = serve().and_then(|s| {
                s.map(|s| serde_json::to_string(&s).map_err(|e| e.to_string()))
                    .transpose()
            });
            let _ = tx.send((name, r));
        })
        .map(|_| ())
        .map_err(|e| EmulateError::Runtime(format!("cannot start a thread: {e}")))
}

/// What the RDT sensor did, printed at the end of `--once`.
#[derive(serde::Serialize)]
struct RdtEnd {
    device: &'static str,
    sent: u64,
    requests: u64,
    bad_requests: u64,
    biases: u64,
    stops: u64,
}

/// Serve until `stop`; with `once` alone, until the client has stopped its stream.
fn serve_rdt(e: RdtEmulator, once: bool, stop: &AtomicBool) -> Option<RdtEnd> {
    let c = e.counters();
    let ended = || stop.load(Ordering::Relaxed) || (once && c.stops.load(Ordering::Relaxed) > 0);
    while !ended() {
        std::thread::sleep(Duration::from_millis(20));
    }
    let end = RdtEnd {
        device: "RDT",
        sent: c.sent.load(Ordering::Relaxed),
        requests: c.requests.load(Ordering::Relaxed),
        bad_requests: c.bad_requests.load(Ordering::Relaxed),
        biases: c.biases.load(Ordering::Relaxed),
        stops: c.stops.load(Ordering::Relaxed),
    };
    // Dropping the emulator ends its thread.
    drop(e);
    once.then_some(end)
}

/// Beside the simulated arm (no cabinet moves it), the sensor reads the simulator held at
/// the start height: its true contact force there, along the flange's z, a period at a
/// time (the sensor adds its own noise, record by record).
fn hold_at_start(p: &Profile, feed: &WrenchFeed, stop: &AtomicBool) {
    let mut sim = Simulator::new(&p.sim, p.control.period_s, p.start.x_m);
    let period_ns = (p.control.period_s * 1e9) as u64;
    let mut deadline_ns = monotonic_ns();
    while !stop.load(Ordering::Relaxed) {
        sim.advance(p.start.x_m);
        let along_z = PeriodWrench {
            base: [0.0; 6],
            per_newton: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            force: ForceTrace::constant(sim.true_force_n()),
            true_force: true,
        };
        feed.publish_period(&along_z, p.control.period_s, 0.0);
        deadline_ns += period_ns;
        sleep_until_ns(deadline_ns);
    }
}

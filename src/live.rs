//! `--live`: the run's channels served live over the Foxglove WebSocket protocol v1
//! (docs/live.md). The control thread pushes every record into one more viewer ring; a
//! task on the live view's own I/O runtime drains it every few ms, encodes each record
//! with the log's encoders and hands the messages to each client's bounded queue. A
//! client that stops reading is dropped, never waited for.
//!
//! - `protocol`: the messages, pure;
//! - `topics`: the channels (the log's topics and schemas) and a record's messages;
//! - `fanout`: the clients, their subscriptions and queues;
//! - `drain`: the ring drain;
//! - `handshakes`: the pending handshakes, capped by address;
//! - `server`: the accept loop and a client's task.

pub mod drain;
pub mod fanout;
pub mod handshakes;
pub mod protocol;
pub mod server;
pub mod topics;

use std::collections::BTreeMap;
use std::net::{SocketAddr, TcpListener, ToSocketAddrs};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::engine::Record;
use crate::io::runtime::IoRuntime;

/// `--live` with no address.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// The live view's ring: 40 s of periods at 200 Hz, 2 s with a CAN run's frames.
pub const RING_CAPACITY: usize = 8192;
/// Clients at once; one more is closed with a reason (WebSocket code 1013, try again).
pub const MAX_CLIENTS: usize = 8;
/// How long the end of a run waits for the drain to send the ring's last records.
const FINISH_WAIT: Duration = Duration::from_millis(300);

/// Where the server's lines go (a dropped client): stderr, or the console's note line.
pub type Notes = Arc<dyn Fn(String) + Send + Sync>;

/// Notes to stderr (a headless run), from a thread of their own: a stderr pipe that
/// stops taking lines blocks that thread, never the drain.
pub fn stderr_notes() -> Notes {
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let printer = std::thread::Builder::new()
        .name("saac-live-notes".into())
        .spawn(move || {
            for line in rx {
                eprintln!("{line}");
            }
        });
    let tx = std::sync::Mutex::new(tx);
    Arc::new(move |line| {
        match (&printer, tx.lock()) {
            (Ok(_), Ok(tx)) => {
                let _ = tx.send(line);
            }
            // No thread: the line is still said, at the drain's risk.
            _ => eprintln!("{line}"),
        }
    })
}

#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error("--live {addr}: not an address and port (e.g. {DEFAULT_ADDR}; port 0 = any free port)")]
    Address { addr: String },
    #[error("--live {addr}: cannot listen: {cause}")]
    Bind { addr: String, cause: std::io::Error },
    #[error("the live view cannot start its I/O thread: {0}")]
    Runtime(std::io::Error),
}

/// The address `--live` gives (a host name resolves to its first address).
pub fn parse_addr(text: &str) -> Result<SocketAddr, LiveError> {
    text.to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| LiveError::Address { addr: text.into() })
}

/// The warning for an address others can reach, if it is one.
pub fn exposure_warning(addr: SocketAddr) -> Option<String> {
    (!addr.ip().is_loopback()).then(|| {
        format!(
            "warning: --live {addr} is not loopback: anyone who can reach this port sees the run \
             (no authentication, no encryption)"
        )
    })
}

/// Listens on `text` (before the run starts, so that a taken port fails at once).
pub fn bind(text: &str) -> Result<TcpListener, LiveError> {
    let addr = parse_addr(text)?;
    let bind_err = |cause| LiveError::Bind {
        addr: text.into(),
        cause,
    };
    let l = TcpListener::bind(addr).map_err(bind_err)?;
    l.set_nonblocking(true).map_err(bind_err)?;
    Ok(l)
}

/// What the server tells its clients of the run.
pub struct Setup {
    /// serverInfo's `name`.
    pub name: String,
    /// serverInfo's `metadata` (the log's "saac" record).
    pub metadata: BTreeMap<String, String>,
    pub session_id: String,
    /// Serve `/can/tx` and `/can/rx` (the profile logs its frames).
    pub can_frames: bool,
    /// The control thread's CPU, which the server's thread keeps off.
    pub avoid_cpu: Option<usize>,
    pub notes: Notes,
}

/// A running live view; dropping it stops it.
pub struct LiveServer {
    rt: IoRuntime,
    addr: SocketAddr,
    fanout: fanout::Fanout,
    drain: Option<tokio::task::JoinHandle<u64>>,
}

impl LiveServer {
    /// Starts serving on `listener`; the producer is the ring for `RunSpec::frame_viewers`.
    pub fn start(
        listener: TcpListener,
        setup: Setup,
    ) -> Result<(LiveServer, rtrb::Producer<Record>), LiveError> {
        let addr = listener.local_addr().map_err(LiveError::Runtime)?;
        let rt = IoRuntime::new("saac-live", 1, setup.avoid_cpu).map_err(LiveError::Runtime)?;
        let channels = topics::channels(setup.can_frames);
        let hello = Arc::new(server::Hello {
            server_info: protocol::server_info(&setup.name, &setup.metadata, &setup.session_id),
            advertise: protocol::advertise(&channels),
            max_clients: MAX_CLIENTS,
        });
        let last_channel = channels.iter().map(|c| c.id).max().unwrap_or(0);
        let fanout = fanout::Fanout::new(MAX_CLIENTS, last_channel, setup.notes);
        let listener = {
            let _guard = rt.handle().enter();
            tokio::net::TcpListener::from_std(listener).map_err(LiveError::Runtime)?
        };
        let (producer, consumer) = rtrb::RingBuffer::<Record>::new(RING_CAPACITY);
        rt.handle()
            .spawn(server::accept_loop(listener, fanout.clone(), hello));
        let drain = rt.handle().spawn(drain::run(consumer, fanout.clone()));
        Ok((
            LiveServer {
                rt,
                addr,
                fanout,
                drain: Some(drain),
            },
            producer,
        ))
    }

    /// The bound address (the real port when 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The line that says where to connect: `live: ws://ADDR`.
    pub fn url_line(&self) -> String {
        format!("live: ws://{}", self.addr)
    }

    pub fn clients(&self) -> usize {
        self.fanout.len()
    }

    /// After the run (its ring's producer dropped): the ring's last records out, the
    /// clients' queues sent, then every client closed. Waits `FINISH_WAIT` at most.
    pub fn finish(mut self) {
        let deadline = Instant::now() + FINISH_WAIT;
        if let Some(d) = self.drain.take() {
            // The timer is made inside the runtime (it needs its time driver).
            let _ = self
                .rt
                .block_on(async move { tokio::time::timeout(FINISH_WAIT, d).await });
        }
        while Instant::now() < deadline && self.fanout.queued() > 0 {
            std::thread::sleep(Duration::from_millis(5));
        }
        self.fanout.close_all();
        // Each client's task sends its last messages and its close frame (giving the close
        // up after 200 ms); the runtime goes once they are done, or at the deadline.
        let deadline = Instant::now() + FINISH_WAIT;
        while Instant::now() < deadline && self.fanout.serving() > 0 {
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

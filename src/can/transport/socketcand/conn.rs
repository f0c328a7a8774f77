//! The socket side of a socketcand connection, on a tokio task of an I/O thread: the
//! handshake, then a reader that parses the text (`ascii`) into the event ring and a
//! writer that drains the frame ring whenever the doorbell rings. Everything is bounded:
//! the parser's fixed buffer (a runaway message is `Malformed`), both rings, one batch
//! of text per write.

use std::net::SocketAddr;
use std::sync::atomic::{fence, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use rtrb::{Consumer, Producer};
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio::time::Instant;

use super::wake::Wake;
use super::{ConnectError, Inbound, Outbound, Role, Socketcand};
use crate::can::transport::ascii::{frame_line, send_line, MessageBuffer, Msg};
use crate::can::transport::{BusEvent, TransportError};
use crate::io::doorbell;

/// The server's whole handshake (`< hi >` to the second `< ok >`) must fit in this.
const SERVER_HANDSHAKE: Duration = Duration::from_secs(5);
/// Text gathered for one write, at most (plus one line): about 100 frames.
const WRITE_BATCH_BYTES: usize = 4096;
/// How long the reader pauses while the control side has not made room in a full ring;
/// TCP holds back what the peer sends meanwhile.
const FULL_RING_PAUSE: Duration = Duration::from_millis(1);
/// After a failed `accept` (out of descriptors, say), before the next one.
const ACCEPT_ERROR_PAUSE: Duration = Duration::from_millis(10);

/// The task's ends of the two rings and of the hand-offs.
pub(super) struct TaskEnd {
    pub events: Producer<Inbound>,
    pub frames: Consumer<Outbound>,
    pub bell: doorbell::Listener,
    pub wake: Arc<Wake>,
    /// Never sent on: dropped when the task is over, which the control side waits for.
    pub _done: mpsc::SyncSender<()>,
}

/// Bus traffic in a message, as this side sees it; `None`: no bus traffic (a second
/// `< hi >`, an `< echo >`, a server's frame sent to a server).
fn event_of(role: Role, m: Msg) -> Option<BusEvent> {
    match (role, m) {
        (Role::Client, Msg::Frame(f)) | (Role::Server, Msg::Send(f)) => Some(BusEvent::Frame(f)),
        (Role::Client, Msg::Error { class }) => Some(BusEvent::Error { class }),
        (_, Msg::Extended) => Some(BusEvent::Foreign),
        (_, Msg::Malformed) => Some(BusEvent::Malformed),
        _ => None,
    }
}

/// Read once into the parser's buffer; an end of stream is `Closed`.
async fn fill<R: AsyncRead + Unpin>(rd: &mut R, buf: &mut MessageBuffer) -> Result<(), TransportError> {
    let room = buf.spare();
    if room.is_empty() {
        // Not reached: the parser gives up a message before it fills the buffer.
        return Err(TransportError::Protocol("receive buffer full"));
    }
    let n = rd.read(room).await?;
    if n == 0 {
        return Err(TransportError::Closed);
    }
    buf.filled(n);
    Ok(())
}

async fn next_msg<R: AsyncRead + Unpin>(rd: &mut R, buf: &mut MessageBuffer) -> Result<Msg, TransportError> {
    loop {
        if let Some(m) = buf.next_message() {
            return Ok(m);
        }
        fill(rd, buf).await?;
    }
}

async fn expect<R: AsyncRead + Unpin>(
    rd: &mut R,
    buf: &mut MessageBuffer,
    want: Msg,
    deadline: Instant,
) -> Result<(), String> {
    match tokio::time::timeout_at(deadline, next_msg(rd, buf)).await {
        Ok(Ok(m)) if m == want => Ok(()),
        Ok(Ok(m)) => Err(format!("expected {want:?}, got {m:?}")),
        Ok(Err(e)) => Err(e.to_string()),
        Err(_) => Err(format!("no {want:?} in time")),
    }
}

async fn client_handshake(
    stream: &mut TcpStream,
    buf: &mut MessageBuffer,
    bus: &str,
    deadline: Instant,
) -> Result<(), String> {
    expect(stream, buf, Msg::Hi, deadline).await?;
    let open = format!("< open {bus} >");
    stream
        .write_all(open.as_bytes())
        .await
        .map_err(|e| e.to_string())?;
    expect(stream, buf, Msg::Ok, deadline)
        .await
        .map_err(|w| format!("{w} (after {open})"))?;
    stream
        .write_all(b"< rawmode >")
        .await
        .map_err(|e| e.to_string())?;
    expect(stream, buf, Msg::Ok, deadline)
        .await
        .map_err(|w| format!("{w} (after < rawmode >)"))
}

async fn server_handshake(stream: &mut TcpStream, buf: &mut MessageBuffer) -> Result<(), String> {
    let deadline = Instant::now() + SERVER_HANDSHAKE;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    stream.write_all(b"< hi >").await.map_err(|e| e.to_string())?;
    // Whatever bus the client names: the emulator has one.
    expect(stream, buf, Msg::Open, deadline).await?;
    stream.write_all(b"< ok >").await.map_err(|e| e.to_string())?;
    expect(stream, buf, Msg::Rawmode, deadline).await?;
    stream.write_all(b"< ok >").await.map_err(|e| e.to_string())
}

/// The client's task: connect, handshake (reported through `ready`), then the traffic.
pub(super) async fn client(
    sock: SocketAddr,
    addr: String,
    bus: String,
    timeout: Duration,
    end: TaskEnd,
    ready: mpsc::SyncSender<Result<(), ConnectError>>,
) {
    let connected = match tokio::time::timeout(timeout, TcpStream::connect(sock)).await {
        Ok(r) => r,
        Err(_) => Err(std::io::Error::new(
            std::io::ErrorKind::TimedOut,
            "connection timed out",
        )),
    };
    let mut stream = match connected {
        Ok(s) => s,
        Err(source) => {
            let _ = ready.send(Err(ConnectError::Connect { addr, cause: source }));
            return;
        }
    };
    let mut buf = MessageBuffer::default();
    let deadline = Instant::now() + timeout;
    let shaken = match stream.set_nodelay(true) {
        Ok(()) => client_handshake(&mut stream, &mut buf, &bus, deadline).await,
        Err(e) => Err(e.to_string()),
    };
    if let Err(what) = shaken {
        let _ = ready.send(Err(ConnectError::Handshake { addr, what }));
        return;
    }
    if ready.send(Ok(())).is_err() {
        // Nobody waits for this connection any more.
        return;
    }
    traffic(stream, buf, Role::Client, end).await;
}

/// The emulator's accept loop: one client at a time, each handshaken and handed to the
/// cell's thread through `sessions`, its traffic run here until it ends. A refused client
/// goes to `sessions` as its error text. Ends once nobody takes sessions.
pub(super) async fn accept_loop(
    listener: tokio::net::TcpListener,
    sessions: mpsc::Sender<Result<Socketcand, String>>,
) {
    loop {
        let mut stream = match listener.accept().await {
            Ok((s, _)) => s,
            Err(e) => {
                if sessions.send(Err(e.to_string())).is_err() {
                    return;
                }
                tokio::time::sleep(ACCEPT_ERROR_PAUSE).await;
                continue;
            }
        };
        let mut buf = MessageBuffer::default();
        let shaken = server_handshake(&mut stream, &mut buf).await;
        // The rings only once the client is in: a refused one leaves nothing to tidy.
        let session = shaken.and_then(|()| Socketcand::pair().map_err(|e| e.to_string()));
        let (conn, end) = match session {
            Ok(p) => p,
            Err(e) => {
                drop(stream);
                if sessions.send(Err(e)).is_err() {
                    return;
                }
                continue;
            }
        };
        let run = traffic(stream, buf, Role::Server, end);
        if let Err(back) = sessions.send(Ok(conn)) {
            // Drop the task's end first, so that the connection's drop does not wait for it.
            drop(run);
            drop(back);
            return;
        }
        run.await;
    }
}

/// The connection after the handshake, until the peer closes, an I/O error, or the
/// control side hangs up (then what it queued is written first).
async fn traffic(mut stream: TcpStream, mut buf: MessageBuffer, role: Role, mut end: TaskEnd) {
    let started = std::time::Instant::now();
    let (mut rd, mut wr) = stream.split();
    let result = tokio::select! {
        r = read_loop(&mut rd, &mut buf, role, &mut end.events, &end.wake) => r,
        r = write_loop(&mut wr, role, started, &mut end.frames, &mut end.bell) => r,
    };
    if let Err(e) = result {
        // The reader always leaves this one slot free.
        let _ = end.events.push(Inbound::End(e));
    }
    end.wake.notify();
}

async fn read_loop<R: AsyncRead + Unpin>(
    rd: &mut R,
    buf: &mut MessageBuffer,
    role: Role,
    events: &mut Producer<Inbound>,
    wake: &Wake,
) -> Result<(), TransportError> {
    loop {
        while let Some(m) = buf.next_message() {
            let Some(e) = event_of(role, m) else {
                continue;
            };
            // One slot stays free for the end marker.
            while events.slots() < 2 {
                if events.is_abandoned() {
                    // The control side hung up: the writer finishes the connection.
                    return std::future::pending().await;
                }
                wake.notify();
                tokio::time::sleep(FULL_RING_PAUSE).await;
            }
            let _ = events.push(Inbound::Event(e));
        }
        // One wake-up per read, not per event.
        wake.notify();
        fill(rd, buf).await?;
    }
}

fn format_line(o: Outbound, role: Role, started: std::time::Instant, out: &mut Vec<u8>) {
    use std::io::Write;
    let t_us = u64::try_from(started.elapsed().as_micros()).unwrap_or(u64::MAX);
    match (o, role) {
        (Outbound::Frame(f), Role::Client) => out.extend_from_slice(send_line(&f).as_bytes()),
        (Outbound::Frame(f), Role::Server) => out.extend_from_slice(frame_line(&f, t_us).as_bytes()),
        // Only a server sends error frames; writing to a Vec cannot fail.
        (Outbound::Error { class }, _) => {
            let _ = write!(
                out,
                "< error {class:08X} {}.{:06} >",
                t_us / 1_000_000,
                t_us % 1_000_000
            );
        }
    }
}

async fn write_loop<W: AsyncWrite + Unpin>(
    wr: &mut W,
    role: Role,
    started: std::time::Instant,
    frames: &mut Consumer<Outbound>,
    bell: &mut doorbell::Listener,
) -> Result<(), TransportError> {
    let mut out = Vec::with_capacity(WRITE_BATCH_BYTES + 128);
    loop {
        // Looked at before draining, so that whatever was queued before the hang-up is
        // written.
        let hung_up = frames.is_abandoned();
        if hung_up {
            // Pairs with the producer's drop (rtrb's note on `is_abandoned`).
            fence(Ordering::Acquire);
        }
        out.clear();
        while out.len() < WRITE_BATCH_BYTES {
            match frames.pop() {
                Ok(o) => format_line(o, role, started, &mut out),
                Err(_) => break,
            }
        }
        if !out.is_empty() {
            wr.write_all(&out).await?;
            continue;
        }
        if hung_up {
            let _ = wr.shutdown().await;
            return Ok(());
        }
        bell.wait().await?;
    }
}

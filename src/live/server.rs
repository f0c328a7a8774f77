//! The accept loop and one task a client: the handshake (the subprotocol or a 400), the
//! serverInfo and advertise, then the client's queue to its socket and its ops from it.

use std::net::SocketAddr;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tokio::net::{TcpListener, TcpStream};
use tokio_tungstenite::tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tokio_tungstenite::tungstenite::http::{HeaderValue, StatusCode};
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
use tokio_tungstenite::tungstenite::protocol::{CloseFrame, WebSocketConfig};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::WebSocketStream;

use super::fanout::{ClientEnd, Fanout};
use super::handshakes::{Evicted, Pending, Place};
use super::protocol::{self, ClientOp, StatusLevel, SUBPROTOCOLS};

/// A client message (subscribe, unsubscribe) is small; anything bigger is refused.
pub const MAX_CLIENT_MESSAGE_BYTES: usize = 64 * 1024;
/// A connection that has not finished its handshake by then is closed (a real client
/// takes ms, even over a network); with the caps in `handshakes`, a flood holds little.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_millis(1500);
/// After a failed accept (out of descriptors and the like): a pause, not a spin.
const ACCEPT_RETRY: Duration = Duration::from_millis(50);
/// How long a close frame may take to go out to a client that is being dropped.
const CLOSE_TIMEOUT: Duration = Duration::from_millis(200);
/// The kernel's send buffer a client gets: a client that stops reading fills it and
/// then its queue within seconds, instead of megabytes of loopback buffers later.
const SOCKET_SEND_BUFFER_BYTES: libc::c_int = 64 * 1024;

/// What every client is told first.
pub struct Hello {
    pub server_info: String,
    pub advertise: String,
    pub max_clients: usize,
}

/// Never ends: an accept error (EMFILE, a connection reset while queued) is waited out.
pub async fn accept_loop(listener: TcpListener, fanout: Fanout, hello: std::sync::Arc<Hello>) {
    let pending = Pending::default();
    loop {
        let (stream, addr) = match listener.accept().await {
            Ok(s) => s,
            Err(_) => {
                tokio::time::sleep(ACCEPT_RETRY).await;
                continue;
            }
        };
        let (place, evicted) = pending.admit(addr.ip());
        let _ = stream.set_nodelay(true);
        small_send_buffer(&stream);
        let (fanout, hello) = (fanout.clone(), hello.clone());
        tokio::spawn(async move { serve(stream, addr, fanout, &hello, place, evicted).await });
    }
}

fn small_send_buffer(stream: &TcpStream) {
    use std::os::fd::AsRawFd;
    let v = SOCKET_SEND_BUFFER_BYTES;
    // SAFETY: setsockopt on an open socket with a c_int value of the right size; a
    // refusal leaves the default buffer.
    unsafe {
        libc::setsockopt(
            stream.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_SNDBUF,
            (&v as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        );
    }
}

fn config() -> WebSocketConfig {
    WebSocketConfig::default()
        .max_message_size(Some(MAX_CLIENT_MESSAGE_BYTES))
        .max_frame_size(Some(MAX_CLIENT_MESSAGE_BYTES))
}

/// Selects one of our subprotocols, or refuses the upgrade with a 400 saying which it
/// needs (as the Foxglove SDK's server does).
#[allow(clippy::result_large_err)] // tungstenite's callback type
fn choose_subprotocol(req: &Request, mut res: Response) -> Result<Response, ErrorResponse> {
    let offered = req
        .headers()
        .get_all("sec-websocket-protocol")
        .iter()
        .filter_map(|h| h.to_str().ok());
    if let Some(chosen) = protocol::choose_subprotocol(offered) {
        res.headers_mut()
            .insert("sec-websocket-protocol", HeaderValue::from_static(chosen));
        return Ok(res);
    }
    let mut refusal = ErrorResponse::new(Some(format!(
        "saac live view: the client must offer the WebSocket subprotocol {}\n",
        SUBPROTOCOLS.join(" or ")
    )));
    *refusal.status_mut() = StatusCode::BAD_REQUEST;
    Err(refusal)
}

async fn serve(
    stream: TcpStream,
    addr: SocketAddr,
    fanout: Fanout,
    hello: &Hello,
    place: Place,
    evicted: Evicted,
) {
    let handshake =
        tokio_tungstenite::accept_hdr_async_with_config(stream, choose_subprotocol, Some(config()));
    let done = tokio::select! {
        r = tokio::time::timeout(HANDSHAKE_TIMEOUT, handshake) => r,
        // A newer connection from the same address took this place: drop this one.
        _ = evicted => return,
    };
    // A wrong subprotocol, garbage instead of HTTP, a silent peer: nothing to serve.
    let Ok(Ok(mut ws)) = done else {
        return;
    };
    drop(place);
    let Some(end) = fanout.join(addr) else {
        let reason = format!(
            "saac live view: {} clients connected already; try later",
            hello.max_clients
        );
        close(&mut ws, CloseCode::Again, reason).await;
        return;
    };
    let id = end.id;
    client(&mut ws, end, &fanout, hello).await;
    fanout.leave(id);
}

async fn close(ws: &mut WebSocketStream<TcpStream>, code: CloseCode, reason: String) {
    let frame = CloseFrame {
        code,
        reason: reason.into(),
    };
    let _ = tokio::time::timeout(CLOSE_TIMEOUT, ws.close(Some(frame))).await;
}

/// Sends `m`, unless the client is kicked first; false when the client is gone.
async fn send(ws: &mut WebSocketStream<TcpStream>, kick: &tokio::sync::Notify, m: Message) -> bool {
    tokio::select! {
        r = ws.send(m) => r.is_ok(),
        _ = kick.notified() => false,
    }
}

async fn client(ws: &mut WebSocketStream<TcpStream>, mut end: ClientEnd, fanout: &Fanout, hello: &Hello) {
    let kick = end.kick.clone();
    for m in [&hello.server_info, &hello.advertise] {
        if !send(ws, &kick, Message::text(m.as_str())).await {
            return;
        }
    }
    loop {
        tokio::select! {
            _ = kick.notified() => {
                // Dropped by the fan-out: its queue was full.
                close(ws, CloseCode::Away, "saac live view: closed by the server".into()).await;
                return;
            }
            m = end.next() => {
                // The queue closed and is empty: the run ended.
                let Some(m) = m else {
                    close(ws, CloseCode::Away, "saac live view: the run ended".into()).await;
                    return;
                };
                if !send(ws, &kick, m).await {
                    return;
                }
            }
            incoming = ws.next() => {
                // A close, an oversized or broken frame, a reset: the client is gone.
                let Some(Ok(m)) = incoming else { return };
                let reply = match m {
                    Message::Text(t) => reply_to(fanout, end.id, t.as_str()),
                    Message::Binary(_) => Some(protocol::status(
                        StatusLevel::Warning,
                        "binary client messages (client publishing, service calls) are not supported",
                    )),
                    Message::Close(_) => return,
                    // Pings are answered by tungstenite itself.
                    _ => None,
                };
                if let Some(r) = reply {
                    if !send(ws, &kick, Message::text(r)).await {
                        return;
                    }
                }
            }
        }
    }
}

/// The status to answer a client's text message with, if any.
pub fn reply_to(fanout: &Fanout, id: u64, text: &str) -> Option<String> {
    match protocol::parse_client(text) {
        Err(why) => Some(protocol::status(
            StatusLevel::Error,
            &format!("bad message: {why}"),
        )),
        Ok(ClientOp::Unknown(op)) => Some(protocol::status(
            StatusLevel::Warning,
            &format!("op {op:?} is not supported (this server only takes subscribe and unsubscribe)"),
        )),
        Ok(ClientOp::Subscribe(subs)) => {
            let refused: Vec<String> = subs
                .into_iter()
                .filter_map(|s| fanout.subscribe(id, s).err().map(|e| e.to_string()))
                .collect();
            (!refused.is_empty())
                .then(|| protocol::status(StatusLevel::Error, &format!("subscribe: {}", refused.join("; "))))
        }
        Ok(ClientOp::Unsubscribe(ids)) => {
            let unknown: Vec<String> = ids
                .into_iter()
                .filter(|&s| !fanout.unsubscribe(id, s))
                .map(|s| s.to_string())
                .collect();
            (!unknown.is_empty()).then(|| {
                protocol::status(
                    StatusLevel::Warning,
                    &format!("unsubscribe: no subscription {}", unknown.join(", ")),
                )
            })
        }
    }
}

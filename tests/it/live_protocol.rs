//! The live view's server against a tokio-tungstenite client, in process: the
//! subprotocol, bad client messages, subscribe and unsubscribe, the client cap, oversized
//! frames and peers that break off, and `--live`'s errors from the command line.

use crate::common_cli;

use std::collections::BTreeMap;
use std::io::Read;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use saac_console::cycle::Cycle;
use saac_console::engine::Record;
use saac_console::live::{self, LiveServer, Setup};
use saac_console::log::encode::CycleEncoder;
use serde_json::Value;
use tokio::io::AsyncWriteExt;
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
use tokio_tungstenite::tungstenite::{Error as WsError, Message};
use tokio_tungstenite::WebSocketStream;

type Ws = WebSocketStream<TcpStream>;

struct Served {
    server: LiveServer,
    ring: rtrb::Producer<Record>,
    notes: Arc<Mutex<Vec<String>>>,
    n: u64,
}

fn serve() -> Served {
    let notes = Arc::new(Mutex::new(Vec::new()));
    let n = notes.clone();
    let listener = live::bind("127.0.0.1:0").unwrap();
    let (server, ring) = LiveServer::start(
        listener,
        Setup {
            name: "test".into(),
            metadata: BTreeMap::from([("profile_name".into(), "t".into())]),
            session_id: "1".into(),
            can_frames: false,
            avoid_cpu: None,
            notes: Arc::new(move |s| n.lock().unwrap().push(s)),
        },
    )
    .unwrap();
    Served {
        server,
        ring,
        notes,
        n: 0,
    }
}

impl Served {
    fn url(&self) -> String {
        format!("ws://{}", self.server.addr())
    }

    /// One period into the ring, as the control thread pushes it.
    fn push_cycle(&mut self) -> u64 {
        self.n += 1;
        let r = Record::Cycle {
            cycle: Cycle {
                n: self.n,
                ..Cycle::default()
            },
            log_time_ns: 1_000_000 + self.n,
        };
        self.ring.push(r).unwrap();
        self.n
    }
}

async fn connect_with(url: &str, protocol: Option<&str>) -> Result<Ws, WsError> {
    connect_selecting(url, protocol).await.map(|(ws, _)| ws)
}

/// A client's handshake, and the subprotocol the server selected.
async fn connect_selecting(url: &str, protocol: Option<&str>) -> Result<(Ws, Option<String>), WsError> {
    let mut req = url.into_client_request().unwrap();
    if let Some(p) = protocol {
        req.headers_mut()
            .insert("sec-websocket-protocol", HeaderValue::from_str(p).unwrap());
    }
    let host = url.trim_start_matches("ws://");
    let stream = TcpStream::connect(host).await.unwrap();
    let (ws, res) = tokio_tungstenite::client_async(req, stream).await?;
    let selected = res
        .headers()
        .get("sec-websocket-protocol")
        .map(|v| v.to_str().unwrap().to_string());
    Ok((ws, selected))
}

/// A client that offered the subprotocol, past serverInfo and advertise.
async fn client(url: &str) -> (Ws, Value, Value) {
    let mut ws = connect_with(url, Some("foxglove.websocket.v1")).await.unwrap();
    let info = next_json(&mut ws).await;
    let adv = next_json(&mut ws).await;
    (ws, info, adv)
}

async fn next(ws: &mut Ws) -> Message {
    tokio::time::timeout(Duration::from_secs(5), ws.next())
        .await
        .expect("a message within 5 s")
        .expect("the stream is open")
        .expect("a message")
}

async fn next_json(ws: &mut Ws) -> Value {
    match next(ws).await {
        Message::Text(t) => serde_json::from_str(t.as_str()).unwrap(),
        other => panic!("a text message, got {other:?}"),
    }
}

async fn send_text(ws: &mut Ws, text: &str) {
    ws.send(Message::text(text.to_string())).await.unwrap();
}

/// Nothing arrives within `ms`.
async fn quiet(ws: &mut Ws, ms: u64) -> bool {
    tokio::time::timeout(Duration::from_millis(ms), ws.next())
        .await
        .is_err()
}

fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
}

#[test]
fn a_client_without_the_subprotocol_is_refused_with_400() {
    let s = serve();
    rt().block_on(async {
        for offered in [None, Some("foxglove.websocket.v2"), Some("json, x")] {
            match connect_with(&s.url(), offered).await {
                Err(WsError::Http(res)) => {
                    assert_eq!(res.status(), 400, "{offered:?}");
                    let body = String::from_utf8_lossy(res.body().as_deref().unwrap_or_default()).to_string();
                    assert!(body.contains("foxglove.websocket.v1"), "{body}");
                    assert!(body.contains("foxglove.sdk.v1"), "{body}");
                }
                other => panic!("{offered:?}: refused with 400, got {:?}", other.map(|_| ())),
            }
        }
        // Offered among others, it is chosen.
        let ws = connect_with(&s.url(), Some("other, foxglove.websocket.v1"))
            .await
            .unwrap();
        drop(ws);
    });
}

#[test]
fn server_info_then_advertise_with_the_logs_topics() {
    let s = serve();
    rt().block_on(async {
        let (_ws, info, adv) = client(&s.url()).await;
        assert_eq!(info["op"], "serverInfo");
        assert_eq!(info["name"], "test");
        assert_eq!(info["capabilities"], serde_json::json!([]));
        assert_eq!(info["sessionId"], "1");
        assert_eq!(info["metadata"]["profile_name"], "t");
        assert_eq!(adv["op"], "advertise");
        let topics: Vec<(u64, &str, &str)> = adv["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["id"].as_u64().unwrap(),
                    c["topic"].as_str().unwrap(),
                    c["schemaName"].as_str().unwrap(),
                )
            })
            .collect();
        assert_eq!(
            topics,
            [
                (1, "/saac/cycle", "saac.Cycle"),
                (2, "/saac/event", "foxglove.Log")
            ]
        );
        assert_eq!(
            adv["channels"][0]["schema"].as_str().unwrap(),
            saac_console::log::schema::cycle_schema_text()
        );
    });
}

#[test]
fn bad_messages_get_a_status_and_the_connection_stays() {
    let mut s = serve();
    rt().block_on(async {
        let (mut ws, _, _) = client(&s.url()).await;
        for (text, level) in [
            ("{not json", 2),
            ("[1, 2]", 2),
            (r#"{"op": "subscribe", "subscriptions": "all"}"#, 2),
            (
                r#"{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99}]}"#,
                2,
            ),
            (r#"{"op": "getParameters", "parameterNames": []}"#, 1),
            (r#"{"op": "unsubscribe", "subscriptionIds": [42]}"#, 1),
        ] {
            send_text(&mut ws, text).await;
            let st = next_json(&mut ws).await;
            assert_eq!(st["op"], "status", "{text}");
            assert_eq!(st["level"], level, "{text}: {st}");
            assert!(!st["message"].as_str().unwrap().is_empty());
        }
        ws.send(Message::binary(vec![0x01, 0, 0, 0, 0])).await.unwrap();
        assert_eq!(next_json(&mut ws).await["level"], 1);
        // Still served.
        send_text(
            &mut ws,
            r#"{"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]}"#,
        )
        .await;
        tokio::time::sleep(Duration::from_millis(50)).await;
        s.push_cycle();
        assert!(matches!(next(&mut ws).await, Message::Binary(_)));
        // A subscription id twice, or a channel twice: refused with an error.
        send_text(
            &mut ws,
            r#"{"op":"subscribe","subscriptions":[{"id":3,"channelId":2}]}"#,
        )
        .await;
        assert_eq!(next_json(&mut ws).await["level"], 2);
    });
}

#[test]
fn subscribe_gets_the_logs_bytes_and_unsubscribe_stops_them() {
    let mut s = serve();
    rt().block_on(async {
        let (mut ws, _, _) = client(&s.url()).await;
        // Before any subscription nothing comes.
        s.push_cycle();
        assert!(quiet(&mut ws, 100).await);
        send_text(
            &mut ws,
            r#"{"op":"subscribe","subscriptions":[{"id":77,"channelId":1}]}"#,
        )
        .await;
        tokio::time::sleep(Duration::from_millis(50)).await;
        let n = s.push_cycle();
        let Message::Binary(b) = next(&mut ws).await else {
            panic!("Message Data");
        };
        assert_eq!(b[0], 0x01);
        assert_eq!(u32::from_le_bytes(b[1..5].try_into().unwrap()), 77);
        assert_eq!(u64::from_le_bytes(b[5..13].try_into().unwrap()), 1_000_000 + n);
        let mut log = Vec::new();
        CycleEncoder::new().encode(
            &Cycle {
                n,
                ..Cycle::default()
            },
            &mut log,
        );
        assert_eq!(&b[13..], &log[..]);
        send_text(&mut ws, r#"{"op":"unsubscribe","subscriptionIds":[77]}"#).await;
        tokio::time::sleep(Duration::from_millis(50)).await;
        for _ in 0..5 {
            s.push_cycle();
        }
        assert!(quiet(&mut ws, 200).await, "nothing after unsubscribe");
    });
}

#[test]
fn the_ninth_client_is_closed_with_a_reason_and_a_freed_place_is_taken() {
    let s = serve();
    rt().block_on(async {
        let mut clients = Vec::new();
        for _ in 0..live::MAX_CLIENTS {
            clients.push(client(&s.url()).await.0);
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
        assert_eq!(s.server.clients(), 8);
        let mut ninth = connect_with(&s.url(), Some("foxglove.websocket.v1"))
            .await
            .unwrap();
        match next(&mut ninth).await {
            Message::Close(Some(f)) => {
                assert_eq!(f.code, CloseCode::Again);
                assert!(f.reason.as_str().contains("8 clients"), "{}", f.reason);
            }
            other => panic!("a close, got {other:?}"),
        }
        let mut first = clients.remove(0);
        first.close(None).await.unwrap();
        drop(first);
        tokio::time::sleep(Duration::from_millis(100)).await;
        let (_again, info, _) = client(&s.url()).await;
        assert_eq!(info["op"], "serverInfo");
    });
}

#[test]
fn an_oversized_frame_garbage_and_a_cut_frame_end_only_their_connection() {
    let mut s = serve();
    rt().block_on(async {
        let (mut ok, _, _) = client(&s.url()).await;
        send_text(
            &mut ok,
            r#"{"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]}"#,
        )
        .await;
        // 1 MiB of text: over the 64 KiB limit, the server ends that connection.
        let (mut big, _, _) = client(&s.url()).await;
        let _ = big.send(Message::text("x".repeat(1 << 20))).await;
        let end = tokio::time::timeout(Duration::from_secs(5), async {
            loop {
                match big.next().await {
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return,
                    Some(Ok(_)) => {}
                }
            }
        })
        .await;
        assert!(end.is_ok(), "the oversized client was closed");
        // Not HTTP at all.
        let mut junk = TcpStream::connect(s.server.addr()).await.unwrap();
        junk.write_all(b"\x00\xffGARBAGE\r\n\r\n").await.unwrap();
        // A client that sends half a frame and goes.
        let (cut, _, _) = client(&s.url()).await;
        let mut raw = cut.into_inner();
        // A masked text frame announcing 100 bytes, with 3 of them.
        raw.write_all(&[0x81, 0x80 | 100, 1, 2, 3, 4, b'a', b'b', b'c'])
            .await
            .unwrap();
        drop(raw);
        drop(junk);
        tokio::time::sleep(Duration::from_millis(100)).await;
        s.push_cycle();
        assert!(matches!(next(&mut ok).await, Message::Binary(_)));
        assert_eq!(s.server.clients(), 1);
    });
    assert!(s.notes.lock().unwrap().is_empty());
}

#[test]
fn the_end_of_the_run_sends_the_last_records_and_closes() {
    let mut s = serve();
    let rt = rt();
    let mut ws = rt.block_on(async {
        let (mut ws, _, _) = client(&s.url()).await;
        send_text(
            &mut ws,
            r#"{"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]}"#,
        )
        .await;
        tokio::time::sleep(Duration::from_millis(50)).await;
        ws
    });
    for _ in 0..50 {
        s.push_cycle();
    }
    let Served { server, ring, .. } = s;
    // The control thread ends: its producer goes.
    drop(ring);
    server.finish();
    rt.block_on(async {
        let mut data = 0;
        loop {
            match ws.next().await {
                Some(Ok(Message::Binary(_))) => data += 1,
                Some(Ok(Message::Close(f))) => {
                    assert_eq!(f.map(|f| f.code), Some(CloseCode::Away));
                    break;
                }
                other => panic!("data then a close, got {other:?}"),
            }
        }
        assert_eq!(data, 50);
    });
}

#[test]
fn a_taken_port_and_a_bad_address_are_one_line_errors_before_the_run() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let o = common_cli::saac(&[
        "run",
        "--headless",
        "--duration",
        "1",
        "--no-log",
        "--live",
        &addr,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("--live {addr}: cannot listen:")), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(o.stdout.is_empty(), "no run, no report");
    let o = common_cli::saac(&["run", "--headless", "--no-log", "--live", "nowhere"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--live nowhere: not an address and port"), "{err}");
}

#[test]
fn a_non_loopback_address_warns_and_the_bound_port_is_printed() {
    let o = common_cli::saac(&[
        "run",
        "--headless",
        "--duration",
        "0.5",
        "--no-log",
        "--live",
        "0.0.0.0:0",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("anyone who can reach this port sees the run"),
        "{err}"
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("live: ws://0.0.0.0:"))
        .unwrap_or_else(|| panic!("{err}"));
    let port: u16 = line.rsplit(':').next().unwrap().parse().unwrap();
    assert_ne!(port, 0);
    // Loopback: no warning.
    let o = common_cli::saac(&[
        "run",
        "--headless",
        "--duration",
        "0.5",
        "--no-log",
        "--live",
        "127.0.0.1:0",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("warning"), "{err}");
    assert!(
        err.lines().any(|l| l.starts_with("live: ws://127.0.0.1:")),
        "{err}"
    );
}

/// Half-open handshakes: a partial request head, never finished.
const FLOOD: usize = 100;
const PARTIAL_HEAD: &[u8] = b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n";

fn half_open(addr: std::net::SocketAddr) -> std::net::TcpStream {
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    std::io::Write::write_all(&mut s, PARTIAL_HEAD).unwrap();
    s.set_nonblocking(true).unwrap();
    s
}

/// Whether the server has closed `s` (EOF or reset); a real read, not a cached readiness.
fn closed_by_server(s: &mut std::net::TcpStream) -> bool {
    let mut buf = [0u8; 256];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return true,
            // An answer to a half request would be a bug, but it is not a close.
            Ok(_) => continue,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return false,
            Err(_) => return true,
        }
    }
}

/// A viewer's connect, handshake and serverInfo, retried as a viewer would: (attempts,
/// time to serverInfo). Gives up after 12 s.
async fn served_viewer(url: &str) -> (u32, Duration, Ws) {
    let t0 = Instant::now();
    let mut attempts = 0;
    loop {
        attempts += 1;
        let tried = tokio::time::timeout(Duration::from_secs(6), async {
            let mut ws = connect_with(url, Some("foxglove.websocket.v1")).await.ok()?;
            match ws.next().await {
                Some(Ok(Message::Text(t))) if t.as_str().contains("\"serverInfo\"") => Some(ws),
                _ => None,
            }
        })
        .await;
        if let Ok(Some(ws)) = tried {
            return (attempts, t0.elapsed(), ws);
        }
        assert!(
            t0.elapsed() < Duration::from_secs(12),
            "no viewer served within 12 s"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[test]
fn a_flood_of_half_open_handshakes_does_not_lock_a_viewer_out_and_is_closed() {
    let s = serve();
    let addr = s.server.addr();
    let t0 = Instant::now();
    let mut flood: Vec<_> = (0..FLOOD).map(|_| half_open(addr)).collect();
    let (attempts, to_served, ws) = rt().block_on(served_viewer(&s.url()));
    let open_then = flood.iter_mut().map(closed_by_server).filter(|&c| !c).count();
    eprintln!(
        "flood of {FLOOD} half-open handshakes: viewer served in {} ms ({attempts} attempt(s)); \
         {open_then} of them still open then",
        to_served.as_millis()
    );
    assert_eq!(attempts, 1, "the viewer was refused first");
    // Well under the handshake timeout: nobody waited for the flood to time out.
    assert!(to_served < Duration::from_millis(1000), "{to_served:?}");
    assert!(open_then >= 1, "the flood was over before the viewer was served");
    // The server closes every one: over the address's cap at once, the rest at the
    // handshake timeout, all within 3 s.
    let mut closed_at = vec![None; FLOOD];
    while closed_at.iter().any(Option::is_none) && t0.elapsed() < Duration::from_secs(3) {
        for (c, at) in flood.iter_mut().zip(closed_at.iter_mut()) {
            if at.is_none() && closed_by_server(c) {
                *at = Some(t0.elapsed());
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let closed: Vec<Duration> = closed_at.iter().flatten().copied().collect();
    assert_eq!(closed.len(), FLOOD, "closed by the server within 3 s");
    let at_once = closed.iter().filter(|&&d| d < Duration::from_millis(500)).count();
    let last = closed.iter().max().copied().unwrap_or_default();
    eprintln!(
        "{at_once} closed within 500 ms, the last at {} ms",
        last.as_millis()
    );
    // 4 pending an address: at least the other 96 go at once (the newest closes the oldest).
    assert!(at_once >= FLOOD - 4, "{at_once}");
    // The still pending ones went at the timeout (1.5 s), not before.
    assert!(last > Duration::from_millis(1000), "{last:?}");
    // The viewer is still served.
    drop(ws);
    drop(s);
}

#[test]
fn a_client_offering_only_foxglove_sdk_v1_is_served_under_that_name() {
    let mut s = serve();
    rt().block_on(async {
        let (mut ws, selected) = connect_selecting(&s.url(), Some("foxglove.sdk.v1"))
            .await
            .unwrap();
        assert_eq!(selected.as_deref(), Some("foxglove.sdk.v1"));
        let info = next_json(&mut ws).await;
        assert_eq!(info["op"], "serverInfo");
        assert_eq!(info["sessionId"], "1");
        let adv = next_json(&mut ws).await;
        let topics: Vec<&str> = adv["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["topic"].as_str().unwrap())
            .collect();
        assert_eq!(topics, ["/saac/cycle", "/saac/event"]);
        // The same Message Data as under foxglove.websocket.v1.
        send_text(
            &mut ws,
            r#"{"op":"subscribe","subscriptions":[{"id":5,"channelId":1}]}"#,
        )
        .await;
        tokio::time::sleep(Duration::from_millis(50)).await;
        let n = s.push_cycle();
        let Message::Binary(b) = next(&mut ws).await else {
            panic!("Message Data");
        };
        assert_eq!((b[0], u32::from_le_bytes(b[1..5].try_into().unwrap())), (0x01, 5));
        assert_eq!(u64::from_le_bytes(b[5..13].try_into().unwrap()), 1_000_000 + n);
        // Both offered, in either order: foxglove.websocket.v1, whose spec is followed.
        for offer in [
            "foxglove.sdk.v1, foxglove.websocket.v1",
            "foxglove.websocket.v1, foxglove.sdk.v1",
        ] {
            let (_ws, selected) = connect_selecting(&s.url(), Some(offer)).await.unwrap();
            assert_eq!(selected.as_deref(), Some("foxglove.websocket.v1"), "{offer}");
        }
    });
}

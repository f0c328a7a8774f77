//! The live view of a CAN run that logs its frames (`can.log_frames`): `/can/tx` and
//! `/can/rx` are advertised with the log's schema, and every frame a tokio-tungstenite
//! client gets is the log's message of the same topic and log time, byte for byte. The
//! cell is `saac emulate`'s CiA 402 joints on socketcand, in real time for 3 s.

use crate::common_emulate;

use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;
use tokio_tungstenite::tungstenite::Message;

type Live = Vec<(String, u64, Vec<u8>)>;

/// Subscribes to every channel and reads to the end of the run: (topic, log time, payload).
async fn collect(url: &str) -> (Vec<(u64, String, String)>, Live) {
    let mut req = url.into_client_request().unwrap();
    req.headers_mut().insert(
        "sec-websocket-protocol",
        HeaderValue::from_static("foxglove.websocket.v1"),
    );
    let stream = TcpStream::connect(url.trim_start_matches("ws://")).await.unwrap();
    let (mut ws, _) = tokio_tungstenite::client_async(req, stream).await.unwrap();
    let mut texts = Vec::new();
    while texts.len() < 2 {
        if let Some(Ok(Message::Text(t))) = ws.next().await {
            texts.push(serde_json::from_str::<serde_json::Value>(t.as_str()).unwrap());
        }
    }
    let channels: Vec<(u64, String, String)> = texts[1]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["id"].as_u64().unwrap(),
                c["topic"].as_str().unwrap().to_string(),
                c["schemaName"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // Subscription id = 100 + channel id.
    let subs: Vec<_> = channels
        .iter()
        .map(|(id, _, _)| serde_json::json!({"id": 100 + id, "channelId": id}))
        .collect();
    let sub = serde_json::json!({"op": "subscribe", "subscriptions": subs}).to_string();
    ws.send(Message::text(sub)).await.unwrap();
    let topic: BTreeMap<u64, String> = channels.iter().map(|(id, t, _)| (100 + id, t.clone())).collect();
    let mut live = Vec::new();
    let read = async {
        while let Some(Ok(m)) = ws.next().await {
            if let Message::Binary(b) = m {
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap()) as u64;
                let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
                live.push((topic[&sub].clone(), t, b[13..].to_vec()));
            }
        }
    };
    tokio::time::timeout(Duration::from_secs(60), read)
        .await
        .expect("the run ends");
    (channels, live)
}

fn logged(path: &Path) -> BTreeSet<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.to_vec())
        })
        .collect()
}

#[test]
fn a_can_runs_frames_are_served_live_as_the_log_has_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let emu = common_emulate::Once::start(&root.join("profiles/aubo-i5-emulated.toml"));
    let text = std::fs::read_to_string(root.join("profiles/aubo-i5-emulated.toml"))
        .unwrap()
        .replace(
            "extends = \"base/",
            concat!("extends = \"", env!("CARGO_MANIFEST_DIR"), "/profiles/base/"),
        )
        .replace("127.0.0.1:29536", &format!("127.0.0.1:{}", emu.port));
    assert!(text.contains("log_frames = true"));
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("emulated.toml");
    std::fs::write(&profile, text).unwrap();
    let log = dir.path().join("can.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_saac"))
        .args(["run", "--headless", "--pace", "realtime", "--duration", "3"])
        .args(["--live", "127.0.0.1:0", "--report", "json", "--log"])
        .arg(&log)
        .arg("--profile")
        .arg(&profile)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = Vec::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(a) = line.strip_prefix("live: ws://") {
                let _ = tx.send(format!("ws://{a}"));
            }
            all.push(line);
        }
        all
    });
    let url = rx.recv_timeout(Duration::from_secs(30)).expect("the live line");
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let (channels, live) = rt.block_on(collect(&url));
    let out = child.wait_with_output().unwrap();
    let err = reader.join().unwrap().join("\n");
    assert!(out.status.success(), "{err}");
    let _ = emu.held();

    let names: Vec<(&str, &str)> = channels
        .iter()
        .map(|(_, t, s)| (t.as_str(), s.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("/saac/cycle", "saac.Cycle"),
            ("/saac/event", "foxglove.Log"),
            ("/can/tx", "saac.CanFrame"),
            ("/can/rx", "saac.CanFrame")
        ]
    );
    let log = logged(&log);
    let count = |topic: &str| live.iter().filter(|(t, _, _)| t == topic).count();
    let (tx_n, rx_n, cycles) = (count("/can/tx"), count("/can/rx"), count("/saac/cycle"));
    eprintln!("live: {cycles} cycles, {tx_n} tx and {rx_n} rx frames");
    // Several frames a period each way (SYNC, RPDOs out; TPDOs back).
    assert!(cycles > 100, "{cycles} cycles");
    assert!(
        tx_n > 2 * cycles && rx_n > 2 * cycles,
        "{tx_n} tx, {rx_n} rx for {cycles} periods"
    );
    for m in &live {
        assert!(
            log.contains(m),
            "{} at {} is not the log's: {}",
            m.0,
            m.1,
            String::from_utf8_lossy(&m.2)
        );
    }
}

//! The ARCS client over the WebSocket transport (port 9012, one JSON text frame a message,
//! integer ids, positional params, no login: as AUBO's ROS 2 node speaks it):
//! - against the emulator in process: the connect sequence and the servo loop;
//! - against hand-written WebSocket servers that break the protocol (a binary frame, an
//!   oversized frame, a close in the middle of a reply, garbage), in the connect sequence
//!   and in the loop: each one clear error line, or a lost link with its reason, the fault
//!   the loop holds on;
//! - PyPI `websocket-client`, the library AUBO's node uses, sending the driver's own
//!   message shapes to `saac emulate` and getting JSON-RPC answers.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use saac_console::arcs::client::{connect, ArcsArm, ArcsForce, ConnectError, Connected, LostReason};
use saac_console::arcs::codec::{self, method};
use saac_console::arcs::emulator::{CellSetup, Emulator};
use saac_console::cycle::Faults;
use saac_console::device::{ArmDevice, ForceDevice, LinkStatus};
use saac_console::profile::arcs::{ArcsParams, ArcsTransport};
use saac_console::profile::arm::ArmParams;
use serde_json::{json, Value};
use tokio_tungstenite::tungstenite::{self, Message};

const BIN: &str = env!("CARGO_BIN_EXE_saac");
const PERIOD_S: f64 = 0.005;
const Q0: [f64; 6] = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];

fn params(addr: &str) -> ArcsParams {
    ArcsParams {
        transport: ArcsTransport::Websocket,
        address: addr.to_owned(),
        max_message_bytes: 4096,
        ..ArcsParams::default()
    }
}

type Ws = tungstenite::WebSocket<TcpStream>;

/// A WebSocket server for one client on a thread, running `f` after the upgrade.
fn serve_ws(f: impl FnOnce(Ws) + Send + 'static) -> (String, JoinHandle<()>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let h = std::thread::spawn(move || {
        let (s, _) = l.accept().unwrap();
        s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        let ws = tungstenite::accept(s).unwrap();
        f(ws);
    });
    (addr, h)
}

/// The next request the client sent, or `None` at its end.
fn request(ws: &mut Ws) -> Option<codec::Request> {
    loop {
        match ws.read() {
            Ok(Message::Text(t)) => return Some(codec::parse_request(t.as_bytes()).unwrap()),
            Ok(Message::Close(_)) | Err(_) => return None,
            Ok(_) => {}
        }
    }
}

/// A well-behaved cabinet's answer; round `k` is the number of servoJoints so far.
fn answer(r: &codec::Request, k: u64) -> Value {
    match method::split_robot(&r.method).1 {
        method::INTERFACE_VERSION => json!(24000),
        method::ROBOT_NAMES => json!(["rob1"]),
        method::AXIS_NAMES => json!([]),
        method::JOINT_POSITIONS => {
            let mut q = Q0;
            q[2] += 1e-4 * k as f64;
            json!(q)
        }
        method::TCP_FORCE => json!([0.0, 0.0, 7.8, 0.0, 0.0, 0.0]),
        method::SET_SERVO_MODE | method::SERVO_JOINT => json!(0),
        other => panic!("unexpected method {other}"),
    }
}

fn reply(ws: &mut Ws, r: &codec::Request, k: u64) {
    let body = codec::encode_result(r.id.as_ref(), &answer(r, k));
    ws.send(Message::text(String::from_utf8(body).unwrap())).unwrap();
}

/// What a broken server does at the first request of `method` (after `after` of them).
#[derive(Clone, Copy)]
enum Breakage {
    Binary,
    Oversized,
    /// The first bytes of a text frame, then the TCP connection closes.
    CutFrame,
    /// A first fragment of a text message, then a close frame.
    CloseInFragment,
    /// Bytes that are no WebSocket frame.
    Garbage,
}

fn misbehave(ws: &mut Ws, b: Breakage) {
    match b {
        Breakage::Binary => ws.send(Message::binary(vec![1u8, 2, 3])).unwrap(),
        Breakage::Oversized => ws.send(Message::text("x".repeat(10_000))).unwrap(),
        Breakage::CutFrame => {
            // FIN text frame of 100 bytes, only 10 of them sent.
            let s = ws.get_mut();
            s.write_all(&[0x81, 100]).unwrap();
            s.write_all(b"{\"id\":2,\"j").unwrap();
            let _ = s.shutdown(std::net::Shutdown::Both);
        }
        Breakage::CloseInFragment => {
            let s = ws.get_mut();
            // A text frame without FIN (more to come), then a close frame (1000).
            s.write_all(&[0x01, 8]).unwrap();
            s.write_all(b"{\"id\":2,").unwrap();
            s.write_all(&[0x88, 2, 0x03, 0xE8]).unwrap();
            s.flush().unwrap();
        }
        Breakage::Garbage => {
            let s = ws.get_mut();
            // 0x8F: a final frame of the reserved opcode 0xF, a breach at its header.
            s.write_all(b"\x8f\x05junk!not a websocket frame\r\n").unwrap();
            s.flush().unwrap();
        }
    }
}

/// A server that answers until the `nth` request of `at` (0: the first), and breaks there.
fn breaks_at(at: &'static str, nth: u64, b: Breakage) -> (String, JoinHandle<()>) {
    serve_ws(move |mut ws| {
        let (mut seen, mut servo) = (0u64, 0u64);
        while let Some(r) = request(&mut ws) {
            if method::split_robot(&r.method).1 == method::SERVO_JOINT {
                servo += 1;
            }
            if method::split_robot(&r.method).1 == at {
                if seen == nth {
                    misbehave(&mut ws, b);
                    // Keep the socket until the client leaves.
                    while request(&mut ws).is_some() {}
                    return;
                }
                seen += 1;
            }
            reply(&mut ws, &r, servo);
        }
    })
}

fn connect_err(addr: &str) -> ConnectError {
    match connect(&params(addr), PERIOD_S, None) {
        Ok(_) => panic!("connected to a bad server at {addr}"),
        Err(e) => e,
    }
}

// ---- the connect sequence ----

#[test]
fn the_connect_sequence_is_aubos_nodes_shapes_with_no_login() {
    let (tx, rx) = std::sync::mpsc::channel();
    let (addr, h) = serve_ws(move |mut ws| {
        while let Some(r) = request(&mut ws) {
            let _ = tx.send((r.id.clone(), r.method.clone(), r.params.clone()));
            reply(&mut ws, &r, 0);
        }
    });
    let c = connect(&params(&addr), PERIOD_S, None).unwrap();
    assert_eq!(c.initial.q_rad, Q0);
    assert_eq!(c.cabinet.robot, "rob1");
    drop(c);
    h.join().unwrap();
    let seen: Vec<_> = rx.try_iter().collect();
    let methods: Vec<_> = seen.iter().map(|(_, m, _)| m.as_str()).collect();
    assert_eq!(
        methods[..5],
        [
            "SystemInfo.getInterfaceVersionCode",
            "getRobotNames",
            "getAxisNames",
            "rob1.RobotState.getJointPositions",
            "rob1.RobotState.getTcpForce",
        ]
    );
    for (i, (id, m, p)) in seen.iter().take(5).enumerate() {
        assert_eq!(*id, Some(codec::RpcId::Number(i as i64 + 1)), "{m}");
        assert_eq!(*p, json!([]), "{m}");
    }
}

#[test]
fn a_binary_frame_in_the_connect_sequence_is_the_wrong_protocol() {
    let (addr, h) = breaks_at(method::INTERFACE_VERSION, 0, Breakage::Binary);
    let e = connect_err(&addr);
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    assert!(e.to_string().contains("a binary frame of 3 bytes"), "{e}");
    h.join().unwrap();
}

#[test]
fn an_oversized_frame_in_the_connect_sequence_is_too_large() {
    let (addr, h) = breaks_at(method::ROBOT_NAMES, 0, Breakage::Oversized);
    let e = connect_err(&addr);
    assert!(
        matches!(e, ConnectError::TooLarge { max_bytes: 4096, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("arcs.max_message_bytes"), "{e}");
    h.join().unwrap();
}

#[test]
fn a_connection_cut_in_the_middle_of_a_reply_says_what_was_waited_for() {
    let (addr, h) = breaks_at(method::AXIS_NAMES, 0, Breakage::CutFrame);
    let e = connect_err(&addr);
    let s = e.to_string();
    assert!(!s.contains('\n'), "{s}");
    assert!(
        matches!(
            e,
            ConnectError::Closed {
                stage: "waiting for the axis names",
                ..
            }
        ) || matches!(e, ConnectError::Io { .. } | ConnectError::WrongProtocol { .. }),
        "{e:?}"
    );
    h.join().unwrap();
}

#[test]
fn a_server_that_is_no_websocket_fails_the_handshake() {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let h = std::thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        let mut buf = [0u8; 1024];
        let _ = s.read(&mut buf);
        s.write_all(b"SOF\x01\x00\x00\x00\x02{}garbage\r\n\r\n").unwrap();
    });
    let e = connect_err(&addr);
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    assert!(e.to_string().contains("the WebSocket handshake failed"), "{e}");
    h.join().unwrap();
}

// ---- the servo loop ----

/// Spin until `f` holds, at most 2 s (a test's loop stands in for the engine's period).
fn until(what: &str, mut f: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(
            t0.elapsed() < Duration::from_secs(2),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_micros(200));
    }
}

/// One period: a target, then (until the link is lost) its state.
fn period(arm: &mut ArcsArm, force: &mut ArcsForce, k: u64) {
    let mut q = Q0;
    q[2] += 1e-4 * k as f64;
    arm.command(&q);
    until("the round's state or the loss", || {
        (arm.answered() && force.answered()) || arm.link() == LinkStatus::Lost
    });
}

/// Three good periods, then the server breaks at the 4th servoJoint: the link is lost
/// for both devices with `why`, each raises LINK_LOST once, and commands after it go
/// nowhere without blocking.
fn loop_breaks(b: Breakage, why: &[LostReason]) {
    let (addr, h) = breaks_at(method::SERVO_JOINT, 3, b);
    let Connected {
        mut arm, mut force, ..
    } = connect(&params(&addr), PERIOD_S, None).unwrap();
    for k in 1..=3 {
        period(&mut arm, &mut force, k);
        assert_eq!(arm.link(), LinkStatus::ServoOn, "period {k}");
        assert_eq!(arm.take_faults(), Faults::NONE, "period {k}");
    }
    let mut q = Q0;
    q[2] += 4e-4;
    arm.command(&q);
    until("the link lost", || arm.link() == LinkStatus::Lost);
    assert_eq!(force.link(), LinkStatus::Lost);
    assert_eq!(arm.take_faults(), Faults::LINK_LOST);
    assert_eq!(force.take_faults(), Faults::LINK_LOST);
    let lost = arm.stats().lost;
    assert!(lost.is_some_and(|r| why.contains(&r)), "{lost:?}");
    for _ in 0..50 {
        arm.command(&q);
    }
    drop((arm, force));
    h.join().unwrap();
}

#[test]
fn a_binary_frame_in_the_loop_loses_the_link_as_a_websocket_breach() {
    loop_breaks(Breakage::Binary, &[LostReason::WebSocket]);
}

#[test]
fn an_oversized_frame_in_the_loop_loses_the_link_as_too_large() {
    loop_breaks(Breakage::Oversized, &[LostReason::TooLarge]);
}

#[test]
fn a_close_in_the_middle_of_a_reply_loses_the_link() {
    loop_breaks(
        Breakage::CutFrame,
        &[LostReason::Closed, LostReason::Io, LostReason::WebSocket],
    );
    loop_breaks(
        Breakage::CloseInFragment,
        &[LostReason::Closed, LostReason::WebSocket],
    );
}

#[test]
fn garbage_in_the_loop_loses_the_link_as_a_websocket_breach() {
    loop_breaks(Breakage::Garbage, &[LostReason::WebSocket]);
}

// ---- the emulator over the WebSocket ----

fn emulated() -> (Emulator, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-arcs-ws-emulated.toml");
    let p = saac_console::profile::load(&path).unwrap().0;
    let arcs = p.arcs.clone().unwrap();
    assert_eq!(arcs.transport, ArcsTransport::Websocket);
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let cell = CellSetup::new(&p, &arcs, &ArmParams { ..p.arm });
    let e = Emulator::start(l, cell, true, Arc::new(AtomicBool::new(false))).unwrap();
    (e, addr)
}

#[test]
fn the_client_drives_the_emulated_cabinet_over_the_websocket() {
    let (emu, addr) = emulated();
    let mut p = params(&addr);
    p.emulated = true;
    p.max_message_bytes = 1 << 20;
    let Connected {
        mut arm,
        mut force,
        initial,
        ..
    } = connect(&p, PERIOD_S, None).unwrap();
    let q0 = initial.q_rad;
    for k in 0..50 {
        arm.command(&q0);
        // In lockstep each read waits for the state answering the command.
        assert!(arm.joints().is_some(), "period {k}: no joints");
        assert!(force.wrench().is_some(), "period {k}: no wrench");
    }
    assert_eq!(arm.take_faults(), Faults::NONE);
    assert_eq!(arm.link(), LinkStatus::ServoOn);
    arm.shutdown();
    drop((arm, force));
    let end = emu.wait().unwrap().expect("served");
    assert_eq!(end.servo_periods, 50);
    assert!(!end.servo_mode, "servo mode left on");
}

// ---- AUBO's node's own client library ----

/// PyPI websocket-client (what aubo_client_node.py imports); without it the test fails
/// (`saac_peer_websocket_client` has it ignored where there was none when it was built).
#[test]
#[cfg_attr(
    not(saac_peer_websocket_client),
    ignore = "needs PyPI websocket-client (pip install websocket-client, as .ci/run does); then touch build.rs"
)]
fn aubos_driver_shapes_from_websocket_client_get_json_rpc_answers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut emu = Command::new(BIN)
        .args(["emulate", "--listen", "127.0.0.1:0", "--once", "--profile"])
        .arg(root.join("profiles/aubo-i5-arcs-ws-emulated.toml"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(emu.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    assert!(first.contains("WebSocket ws://127.0.0.1:"), "{first:?}");
    let port = first
        .split_whitespace()
        .find_map(|w| w.strip_prefix("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {first:?}"))
        .to_owned();
    let peer = Command::new("python3")
        .arg(root.join("tests/python/aubo_ws_peer.py"))
        .args(["--port", &port, "--steps", "40"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&peer.stdout).to_string();
    assert!(
        peer.status.success(),
        "aubo_ws_peer.py: {text}{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    let seen: Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(seen["ok"], true, "the peer's own checks: {seen}");
    // Every reply carried the request's integer id and a result.
    assert_eq!(seen["ids_match"], true, "{seen}");
    assert_eq!(seen["robot_names"], json!(["rob1"]));
    assert_eq!(seen["servo_mode_on"], 0);
    // The emulator's own end: the servoJoints it took, and the joints the peer read last.
    let t0 = Instant::now();
    while emu.try_wait().unwrap().is_none() {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "saac emulate did not exit"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut rest = String::new();
    out.read_to_string(&mut rest).unwrap();
    let held: Value = serde_json::from_str(rest.trim()).unwrap();
    // The 40 of the ramp and the peer's 300 holding it.
    assert_eq!(held["servo_periods"], 340);
    let (h, s) = (&held["joints_rad"], &seen["q_end"]);
    for i in 0..6 {
        let (a, b) = (h[i].as_f64().unwrap(), s[i].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12, "joint {}: emulator {a}, peer {b}", i + 1);
    }
}

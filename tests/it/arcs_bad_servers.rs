//! The ARCS client against hand-written servers on 127.0.0.1: each broken one must give
//! one clear error line (no panic, no hang), and a scripted good one drives the servo
//! loop through late periods, an error code and a dropped connection.

use crate::common_alloc;

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use saac_console::arcs::client::{connect, ArcsArm, ArcsForce, ConnectError, Connected, LostReason};
use saac_console::arcs::codec::{
    self, encode_error, encode_result, frame, method, parse_incoming, servo_code, Decoder, Incoming, RpcId,
    LOGIN_ACCEPTED, LOGIN_REFUSED,
};
use saac_console::cycle::Faults;
use saac_console::device::{ArmDevice, ForceDevice, LinkStatus};
use saac_console::profile::arcs::ArcsParams;
use serde_json::json;

const PERIOD_S: f64 = 0.005;
const Q0: [f64; 6] = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];

fn params(addr: &str) -> ArcsParams {
    ArcsParams {
        address: addr.to_owned(),
        ..ArcsParams::default()
    }
}

/// A listener on a free port and its address.
fn listen() -> (TcpListener, String) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let a = l.local_addr().unwrap().to_string();
    (l, a)
}

/// Serve one connection on a thread with `f`.
fn serve_once(f: impl FnOnce(TcpStream) + Send + 'static) -> (String, JoinHandle<()>) {
    let (l, addr) = listen();
    let h = std::thread::spawn(move || {
        if let Ok((s, _)) = l.accept() {
            f(s);
        }
    });
    (addr, h)
}

/// The next body the client sent, or `None` at its end.
fn read_body(s: &mut TcpStream, d: &mut Decoder) -> Option<Vec<u8>> {
    let mut buf = [0u8; 4096];
    loop {
        if let Some(b) = d.next_body().unwrap() {
            return Some(b);
        }
        match s.read(&mut buf) {
            Ok(0) | Err(_) => return None,
            Ok(n) => d.push(&buf[..n]),
        }
    }
}

fn read_request(s: &mut TcpStream, d: &mut Decoder) -> Option<Incoming> {
    read_body(s, d).map(|b| parse_incoming(&b).unwrap())
}

/// Wait for the client to close (so the server's bytes are not cut by our close).
fn drain(mut s: TcpStream) {
    let mut buf = [0u8; 4096];
    let _ = s.set_read_timeout(Some(Duration::from_secs(10)));
    while matches!(s.read(&mut buf), Ok(n) if n > 0) {}
}

fn connect_err(addr: &str) -> ConnectError {
    match connect(&params(addr), PERIOD_S, None) {
        Ok(_) => panic!("connected to a bad server at {addr}"),
        Err(e) => e,
    }
}

/// One reply of a well-behaved cabinet to a request of the connect sequence.
fn connect_reply(id: Option<&RpcId>, m: &str) -> Option<Vec<u8>> {
    let v = match method::split_robot(m).1 {
        method::INTERFACE_VERSION => json!(24),
        method::ROBOT_NAMES => json!(["rob1"]),
        method::AXIS_NAMES => json!(["shoulder", "upperArm", "foreArm", "wrist1", "wrist2", "wrist3"]),
        method::JOINT_POSITIONS => json!(Q0),
        method::TCP_FORCE => json!([0.0, 1.0, 2.0, 3.0, 4.0, 5.0]),
        _ => return None,
    };
    Some(frame(&encode_result(id, &v)))
}

// ---- servers that break the connect sequence ----

#[test]
fn a_refused_port_says_refused_and_asks_whether_arcs_runs() {
    let (l, addr) = listen();
    drop(l);
    let e = connect_err(&addr);
    assert_eq!(e, ConnectError::Refused { addr: addr.clone() });
    assert_eq!(
        e.to_string(),
        format!("connection refused at {addr}: is the cabinet on and ARCS running?")
    );
}

#[test]
fn a_server_that_never_answers_times_out_at_the_first_request() {
    // Accepted by the kernel's backlog, never read, never answered.
    let (_l, addr) = listen();
    let e = connect_err(&addr);
    assert_eq!(
        e,
        ConnectError::Timeout {
            addr: addr.clone(),
            timeout_s: 2.0,
            stage: "waiting for the interface version"
        }
    );
    let s = e.to_string();
    assert!(
        s.starts_with("timed out after 2 s (arcs.connect_timeout_s)"),
        "{s}"
    );
}

#[test]
fn garbage_bytes_are_the_wrong_protocol() {
    let (addr, h) = serve_once(|mut s| {
        let mut d = Decoder::new(1 << 20);
        read_body(&mut s, &mut d);
        s.write_all(&[0xde, 0xad, 0xbe, 0xef, 0x00, 0x01, 0x02, 0x03, 0x04])
            .unwrap();
        drain(s);
    });
    let e = connect_err(&addr);
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "{addr} does not speak the ARCS protocol (wrong framing: byte 0 is 0xde, not the frame magic \
             \"SOF\\x01\"): is it the cabinet's port 30004?"
        )
    );
    h.join().unwrap();
}

#[test]
fn an_http_server_is_the_wrong_framing() {
    let (addr, h) = serve_once(|mut s| {
        s.write_all(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            .unwrap();
        drain(s);
    });
    let e = connect_err(&addr);
    let s = e.to_string();
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    assert!(s.contains("wrong framing: byte 0 is 0x48"), "{s}");
    h.join().unwrap();
}

#[test]
fn a_framed_body_that_is_not_json_rpc_is_the_wrong_protocol() {
    let (addr, h) = serve_once(|mut s| {
        let mut d = Decoder::new(1 << 20);
        read_body(&mut s, &mut d);
        s.write_all(&frame(b"<html>hello</html>")).unwrap();
        drain(s);
    });
    let e = connect_err(&addr);
    let s = e.to_string();
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    assert!(
        s.contains("the reply to SystemInfo.getInterfaceVersionCode: not JSON"),
        "{s}"
    );
    h.join().unwrap();
}

#[test]
fn a_reply_with_the_wrong_id_names_both_ids() {
    let (addr, h) = serve_once(|mut s| {
        let mut d = Decoder::new(1 << 20);
        read_body(&mut s, &mut d);
        s.write_all(&frame(br#"{"id":"999","jsonrpc":"2.0","result":24}"#))
            .unwrap();
        drain(s);
    });
    let e = connect_err(&addr);
    assert_eq!(
        e,
        ConnectError::WrongId {
            addr: addr.clone(),
            expected: "\"1\"".into(),
            got: "\"999\"".into()
        }
    );
    assert!(e
        .to_string()
        .contains("answered request id \"1\" with id \"999\""));
    h.join().unwrap();
}

#[test]
fn a_reply_declaring_10_mb_is_refused_from_its_header_alone() {
    // Only the header and a few bytes come: a client that waited for the 10 MB body would
    // time out instead of saying "too large".
    let (addr, h) = serve_once(|mut s| {
        let mut d = Decoder::new(1 << 20);
        read_body(&mut s, &mut d);
        let mut head = b"SOF\x01".to_vec();
        head.extend_from_slice(&10_000_000u32.to_be_bytes());
        head.extend_from_slice(b"{\"id\":\"1\"");
        s.write_all(&head).unwrap();
        drain(s);
    });
    let e = connect_err(&addr);
    assert_eq!(
        e,
        ConnectError::TooLarge {
            addr: addr.clone(),
            declared_bytes: 10_000_000,
            max_bytes: 1 << 20
        }
    );
    assert!(e.to_string().starts_with("message too large from"), "{e}");
    h.join().unwrap();
}

/// A server that answers the connect sequence until `stop_at` (a method), where it
/// answers with `answer` instead.
fn connect_until(stop_at: &'static str, answer: Vec<u8>) -> (String, JoinHandle<()>) {
    serve_once(move |mut s| {
        let mut d = Decoder::new(1 << 20);
        while let Some(inc) = read_request(&mut s, &mut d) {
            let (id, m, is_login) = match inc {
                Incoming::Login(_) => (None, "__login__".to_owned(), true),
                Incoming::Request(r) => (r.id, r.method, false),
            };
            if m == stop_at {
                s.write_all(&answer).unwrap();
                break;
            }
            let reply = if is_login {
                frame(LOGIN_ACCEPTED)
            } else {
                connect_reply(id.as_ref(), &m).unwrap()
            };
            s.write_all(&reply).unwrap();
        }
        drain(s);
    })
}

#[test]
fn a_refused_login_names_the_user() {
    let (addr, h) = connect_until("__login__", frame(b"__login__\n-1\n"));
    let e = connect_err(&addr);
    assert_eq!(
        e,
        ConnectError::LoginRefused {
            addr: addr.clone(),
            user: "aubo".into(),
            reason: "code -1".into()
        }
    );
    h.join().unwrap();
}

#[test]
fn a_cabinet_without_robots_says_so() {
    let (addr, h) = connect_until(
        method::ROBOT_NAMES,
        frame(&encode_result(Some(&RpcId::Text("2".into())), &json!([]))),
    );
    let e = connect_err(&addr);
    assert_eq!(e, ConnectError::NoRobot { addr: addr.clone() });
    assert_eq!(
        e.to_string(),
        format!("no robot at {addr}: getRobotNames gave an empty list")
    );
    h.join().unwrap();
}

#[test]
fn an_error_reply_in_the_sequence_names_the_method_and_the_error() {
    let (addr, h) = connect_until(
        "rob1.RobotState.getTcpForce",
        frame(&encode_error(
            Some(&RpcId::Text("5".into())),
            -32601,
            "Method not found",
        )),
    );
    let e = connect_err(&addr);
    assert_eq!(
        e.to_string(),
        format!("{addr} refused rob1.RobotState.getTcpForce: error -32601: Method not found")
    );
    h.join().unwrap();
}

#[test]
fn a_server_closing_during_the_login_says_when() {
    let (addr, h) = serve_once(|mut s| {
        let mut d = Decoder::new(1 << 20);
        let r = read_request(&mut s, &mut d);
        assert!(matches!(r, Some(Incoming::Request(_))));
        s.write_all(&frame(br#"{"id":"1","jsonrpc":"2.0","result":24}"#))
            .unwrap();
        let login = read_request(&mut s, &mut d);
        assert!(matches!(login, Some(Incoming::Login(ref l)) if l.user == "aubo"));
    });
    let e = connect_err(&addr);
    assert_eq!(
        e,
        ConnectError::Closed {
            addr: addr.clone(),
            stage: "waiting for the login reply"
        }
    );
    h.join().unwrap();
}

#[test]
fn a_login_answered_with_garbage_is_the_wrong_protocol_not_a_login() {
    // Framed, but neither the SDK's `__login__` reply nor JSON.
    let (addr, h) = connect_until("__login__", frame(b"\x07\x00garbage\xff\xfe"));
    let e = connect_err(&addr);
    assert!(matches!(e, ConnectError::WrongProtocol { .. }), "{e:?}");
    let s = e.to_string();
    assert!(
        s.contains("a login reply that is neither __login__ nor JSON"),
        "{s}"
    );
    assert!(!s.contains('\n'), "{s}");
    h.join().unwrap();
    // Unframed bytes in place of the login reply: the framing is wrong.
    let (addr, h) = connect_until("__login__", b"HTTP/1.1 400 Bad Request\r\n\r\n".to_vec());
    let e = connect_err(&addr);
    assert!(e.to_string().contains("wrong framing"), "{e}");
    h.join().unwrap();
}

#[test]
fn the_sdks_refusal_is_a_refused_login() {
    let (addr, h) = connect_until("__login__", frame(LOGIN_REFUSED));
    let e = connect_err(&addr);
    assert_eq!(
        e.to_string(),
        format!(
            "login refused at {addr} for user \"aubo\": the cabinet answered FAILED (check arcs.user and \
             arcs.password)"
        )
    );
    h.join().unwrap();
}

// ---- a scripted cabinet for the servo loop ----

/// What the scripted cabinet does, by round (the n-th `getJointPositions` after connect).
#[derive(Default, Clone)]
struct Script {
    /// Rounds whose state replies are held back and sent after the next answered round's.
    withhold: Vec<u64>,
    /// A round whose servoJoint answers −13.
    not_servo_at: Option<u64>,
    /// Close the connection on this round's `getJointPositions`.
    close_at: Option<u64>,
    /// Answer this round's `getJointPositions` with an id never asked.
    wrong_id_at: Option<u64>,
    /// Sleep this long before answering each round (a slow cabinet).
    delay: Duration,
}

/// What the cabinet saw.
#[derive(Default, Debug)]
struct Seen {
    /// `setServoMode` params in order (true: on).
    servo_mode: Vec<bool>,
    /// servoJoint count at each setServoMode, to place them in time.
    servo_joints: u64,
    servo_mode_at: Vec<u64>,
    /// The client closed its side.
    eof: bool,
}

/// The wrench the cabinet reports for a round: independent of the client.
fn wrench_of(round: u64) -> [f64; 6] {
    [round as f64, 1.0, 2.0, 3.0, 4.0, 5.0]
}

/// The joint targets the test commands in a round.
fn target_of(round: u64) -> [f64; 6] {
    let d = round as f64 * 1e-4;
    [Q0[0] + d, Q0[1] - d, Q0[2] + d, Q0[3], Q0[4], Q0[5] + 2.0 * d]
}

fn scripted(script: Script) -> (String, Arc<Mutex<Seen>>, JoinHandle<()>) {
    let seen = Arc::new(Mutex::new(Seen::default()));
    let seen2 = seen.clone();
    let (addr, h) = serve_once(move |mut s| {
        // Replies go out one write each: without this, Nagle holds the second of a round
        // for the client's delayed ACK (40 ms a round).
        s.set_nodelay(true).unwrap();
        let mut d = Decoder::new(1 << 20);
        let mut q = Q0;
        // getJointPositions seen: the connect's is round 0.
        let mut round: Option<u64> = None;
        let mut held: VecDeque<Vec<u8>> = VecDeque::new();
        while let Some(inc) = read_request(&mut s, &mut d) {
            let r = match inc {
                Incoming::Login(_) => {
                    s.write_all(&frame(LOGIN_ACCEPTED)).unwrap();
                    continue;
                }
                Incoming::Request(r) => r,
            };
            let id = r.id.as_ref();
            let name = method::split_robot(&r.method).1;
            let now = round.unwrap_or(0);
            let reply = match name {
                method::SET_SERVO_MODE => {
                    let on = r.params["enable"].as_bool().unwrap();
                    let mut seen = seen2.lock().unwrap();
                    seen.servo_mode.push(on);
                    let at = seen.servo_joints;
                    seen.servo_mode_at.push(at);
                    frame(&encode_result(id, &0))
                }
                method::SERVO_JOINT => {
                    let p: codec::ServoJoint = serde_json::from_value(r.params.clone()).unwrap();
                    assert_eq!(p.t, PERIOD_S);
                    seen2.lock().unwrap().servo_joints += 1;
                    let next = now + 1;
                    let code = if script.not_servo_at == Some(next) {
                        servo_code::NOT_SERVO_MODE
                    } else {
                        q = p.q;
                        servo_code::OK
                    };
                    frame(&encode_result(id, &code))
                }
                method::JOINT_POSITIONS => {
                    let n = round.map_or(0, |r| r + 1);
                    round = Some(n);
                    if script.close_at == Some(n) {
                        break;
                    }
                    if n > 0 && !script.delay.is_zero() {
                        std::thread::sleep(script.delay);
                    }
                    let wrong = RpcId::Text("123456789".into());
                    let rid = if script.wrong_id_at == Some(n) {
                        Some(&wrong)
                    } else {
                        id
                    };
                    frame(&encode_result(rid, &json!(q)))
                }
                method::TCP_FORCE => frame(&encode_result(id, &json!(wrench_of(now)))),
                _ => connect_reply(id, &r.method).unwrap(),
            };
            let state = matches!(name, method::JOINT_POSITIONS | method::TCP_FORCE);
            if state && script.withhold.contains(&round.unwrap_or(0)) {
                held.push_back(reply);
                continue;
            }
            s.write_all(&reply).unwrap();
            if name == method::TCP_FORCE {
                while let Some(b) = held.pop_front() {
                    s.write_all(&b).unwrap();
                }
            }
        }
        seen2.lock().unwrap().eof = true;
    });
    (addr, seen, h)
}

fn connected(addr: &str, emulated: bool) -> Connected {
    let mut p = params(addr);
    p.emulated = emulated;
    match connect(&p, PERIOD_S, None) {
        Ok(c) => c,
        Err(e) => panic!("{e}"),
    }
}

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

/// One period of the engine: read, then command round `k`; then, unless the round is
/// withheld, wait for its state (so an in-time round is in time on any machine).
fn period(arm: &mut ArcsArm, force: &mut ArcsForce, k: u64, withheld: bool) {
    arm.command(&target_of(k));
    if !withheld {
        until("the round's state", || arm.answered() && force.answered());
    }
}

#[test]
fn the_loop_reads_the_state_answering_each_command_and_counts_late_periods_until_late() {
    let script = Script {
        withhold: vec![11, 14, 15, 16],
        ..Script::default()
    };
    let (addr, seen, h) = scripted(script.clone());
    let Connected {
        mut arm,
        mut force,
        initial,
        cabinet,
    } = connected(&addr, false);
    assert_eq!(initial.q_rad, Q0);
    assert_eq!(initial.wrench, wrench_of(0));
    assert_eq!(cabinet.robot, "rob1");
    assert_eq!(cabinet.interface_version, 24);
    assert_eq!(arm.link(), LinkStatus::Ready);
    // The connect's state was handed over with `initial`: nothing new yet.
    assert_eq!(arm.joints(), None);
    assert_eq!(force.wrench(), None);

    for k in 1..=10 {
        if k > 1 {
            assert_eq!(arm.joints(), Some(target_of(k - 1)), "period {k}");
            assert_eq!(force.wrench(), Some(wrench_of(k - 1)), "period {k}");
        }
        period(&mut arm, &mut force, k, false);
    }
    assert_eq!(arm.link(), LinkStatus::ServoOn);
    assert_eq!(arm.joints(), Some(target_of(10)));
    assert_eq!(force.wrench(), Some(wrench_of(10)));
    period(&mut arm, &mut force, 11, true);
    // Period 12: round 11's state is held back: late, not yet a fault.
    assert_eq!(arm.joints(), None);
    assert_eq!(force.wrench(), None);
    assert_eq!(arm.take_faults(), Faults::NONE);
    period(&mut arm, &mut force, 12, false);
    // Round 11's replies came after round 12's: late replies, not published over 12's.
    until("round 11's late replies", || arm.stats().late_replies == 2);
    assert_eq!(arm.joints(), Some(target_of(12)));
    assert_eq!(force.wrench(), Some(wrench_of(12)));
    let st = arm.stats();
    assert_eq!((st.late_periods, st.late_force_periods), (1, 1));

    // Three late periods in a row (arcs.late_periods = 3): late, and a fault hold.
    period(&mut arm, &mut force, 13, false);
    for k in 14..=16 {
        let _ = arm.joints();
        let _ = force.wrench();
        if k > 14 {
            assert_eq!(arm.take_faults(), Faults::NONE, "period {k}");
        }
        period(&mut arm, &mut force, k, true);
    }
    assert_eq!(arm.joints(), None);
    assert_eq!(force.wrench(), None);
    assert_eq!(arm.take_faults(), Faults::LATE);
    assert_eq!(force.take_faults(), Faults::LATE);
    assert_eq!(arm.take_faults(), Faults::NONE, "reported once");
    let st = arm.stats();
    assert_eq!((st.late_periods, st.late_force_periods), (4, 4));
    // The hold turned servo mode off; the targets after it are not sent.
    period(&mut arm, &mut force, 17, false);
    until("servo mode off", || arm.link() == LinkStatus::Ready);
    period(&mut arm, &mut force, 18, false);
    {
        let seen = seen.lock().unwrap();
        assert_eq!(seen.servo_mode, vec![true, false]);
        assert_eq!(
            seen.servo_joints,
            16,
            "rounds 17 and 18 sent no target: {seen:?} {:?}",
            arm.stats()
        );
    }
    assert_eq!(arm.stats().lost, None);

    arm.shutdown();
    drop((arm, force));
    h.join().unwrap();
    assert!(seen.lock().unwrap().eof);
}

#[test]
fn a_not_in_servo_mode_code_is_a_device_error_with_a_fault_hold_until_rearmed() {
    let (addr, seen, h) = scripted(Script {
        not_servo_at: Some(5),
        ..Script::default()
    });
    let Connected {
        mut arm, mut force, ..
    } = connected(&addr, false);
    for k in 1..=4 {
        period(&mut arm, &mut force, k, false);
    }
    assert_eq!(arm.take_faults(), Faults::NONE);
    period(&mut arm, &mut force, 5, false);
    assert_eq!(arm.take_faults(), Faults::DEVICE_ERROR);
    let st = arm.stats();
    assert_eq!(st.code_not_servo, 1);
    assert_eq!(
        (st.code_limit, st.code_queue_full, st.code_other, st.rpc_errors),
        (0, 0, 0, 0)
    );
    period(&mut arm, &mut force, 6, false);
    until("servo mode off", || arm.link() == LinkStatus::Ready);
    arm.rearm();
    period(&mut arm, &mut force, 7, false);
    until("servo mode on again", || arm.link() == LinkStatus::ServoOn);
    arm.shutdown();
    drop((arm, force));
    h.join().unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.servo_mode, vec![true, false, true, false]);
    // On at 0, off after round 5's refusal (round 6's target was dropped), on again before
    // round 7's target, off at shutdown.
    assert_eq!(seen.servo_mode_at, vec![0, 5, 5, 6]);
}

#[test]
fn a_closed_connection_is_link_lost_for_both_devices() {
    let (addr, _seen, h) = scripted(Script {
        close_at: Some(3),
        ..Script::default()
    });
    let Connected {
        mut arm, mut force, ..
    } = connected(&addr, false);
    period(&mut arm, &mut force, 1, false);
    period(&mut arm, &mut force, 2, false);
    period(&mut arm, &mut force, 3, true);
    until("the link lost", || arm.link() == LinkStatus::Lost);
    assert_eq!(force.link(), LinkStatus::Lost);
    assert_eq!(arm.take_faults(), Faults::LINK_LOST);
    assert_eq!(force.take_faults(), Faults::LINK_LOST);
    assert_eq!(arm.stats().lost, Some(LostReason::Closed));
    // Commands after the loss go nowhere and do not block.
    for k in 4..=100 {
        arm.command(&target_of(k));
    }
    drop((arm, force));
    h.join().unwrap();
}

#[test]
fn a_reply_with_an_unknown_id_in_the_loop_is_a_protocol_fault() {
    let (addr, _seen, h) = scripted(Script {
        wrong_id_at: Some(2),
        ..Script::default()
    });
    let Connected {
        mut arm, mut force, ..
    } = connected(&addr, false);
    period(&mut arm, &mut force, 1, false);
    period(&mut arm, &mut force, 2, true);
    until("the link lost", || arm.link() == LinkStatus::Lost);
    assert_eq!(arm.take_faults(), Faults::LINK_LOST);
    assert_eq!(arm.stats().lost, Some(LostReason::UnknownId));
    drop((arm, force));
    h.join().unwrap();
}

#[test]
fn in_lockstep_with_an_emulator_each_read_waits_for_its_state() {
    // A slow cabinet (20 ms a round, four periods): without lockstep every period would be
    // late; with it, none is, and each read has the state answering the command before.
    let (addr, _seen, h) = scripted(Script {
        delay: Duration::from_millis(20),
        ..Script::default()
    });
    let Connected {
        mut arm, mut force, ..
    } = connected(&addr, true);
    for k in 1..=10u64 {
        if k > 1 {
            assert_eq!(arm.joints(), Some(target_of(k - 1)), "period {k}");
            assert_eq!(force.wrench(), Some(wrench_of(k - 1)), "period {k}");
        }
        arm.command(&target_of(k));
    }
    let st = arm.stats();
    assert_eq!((st.late_periods, st.late_force_periods), (0, 0));
    assert_eq!(arm.take_faults(), Faults::NONE);
    drop((arm, force));
    h.join().unwrap();
}

#[test]
fn shutdown_turns_servo_mode_off_then_closes_and_drop_does_the_same() {
    for explicit in [true, false] {
        let (addr, seen, h) = scripted(Script::default());
        let Connected {
            mut arm, mut force, ..
        } = connected(&addr, false);
        period(&mut arm, &mut force, 1, false);
        if explicit {
            arm.shutdown();
        }
        drop(arm);
        h.join().unwrap();
        let s = seen.lock().unwrap();
        assert_eq!(s.servo_mode, vec![true, false], "explicit: {explicit}");
        assert!(s.eof);
        drop(force);
    }
}

#[test]
fn a_value_that_is_no_error_object_at_login_is_accepted() {
    // The login reply's format is unknown: a JSON reply with result 0 is as good as the
    // SDK's text one.
    let (addr, h) = connect_until("__login__", frame(br#"{"id":null,"jsonrpc":"2.0","result":0}"#));
    // That server stops answering after the login: the next step times out, which shows
    // the login itself was accepted.
    let mut p = params(&addr);
    p.connect_timeout_s = 0.5;
    let e = match connect(&p, PERIOD_S, None) {
        Ok(_) => panic!("connected"),
        Err(e) => e,
    };
    assert!(
        matches!(
            e,
            ConnectError::Timeout {
                stage: "waiting for the robot's names",
                ..
            }
        ),
        "{e:?}"
    );
    h.join().unwrap();
}

#[test]
fn the_control_thread_does_not_allocate_per_period() {
    // Late periods up to a fault hold, an error code and its hold, a rearm: all of it
    // pops, pushes and atomics on this thread.
    let (addr, _seen, h) = scripted(Script {
        withhold: vec![20, 21, 22],
        not_servo_at: Some(40),
        ..Script::default()
    });
    let Connected {
        mut arm, mut force, ..
    } = connected(&addr, false);
    period(&mut arm, &mut force, 1, false);
    let (n, faults) = common_alloc::allocations(|| {
        let mut faults = Faults::NONE;
        for k in 2..=60 {
            let _ = arm.joints();
            let _ = force.wrench();
            faults.insert(arm.take_faults().union(force.take_faults()));
            if k == 30 {
                arm.rearm();
            }
            let _ = arm.link();
            period(&mut arm, &mut force, k, (20..=22).contains(&k));
        }
        faults
    });
    assert_eq!(n, 0, "allocations on the control thread");
    assert_eq!(faults, Faults::LATE.union(Faults::DEVICE_ERROR));
    drop((arm, force));
    h.join().unwrap();
}

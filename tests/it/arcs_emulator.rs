//! The emulated ARCS cabinet on loopback, in process, against a plain client written
//! here with the codec: the SDK's connect sequence, the servo loop, a bad client of each
//! kind followed by a good one, a second client sharing the cabinet with the one that
//! drives it, and the link faults at their times.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use saac_console::arcs::codec::{self, Decoder};
use saac_console::arcs::emulator::{CellSetup, Emulator};
use saac_console::profile::arcs::{ArcsFault, ArcsFaultKind, ArcsParams};
use saac_console::profile::arm::ArmParams;
use serde_json::{json, Value};

fn setup(faults: &[ArcsFault]) -> CellSetup {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/spring-plate.toml");
    let p = saac_console::profile::load(&path).unwrap().0;
    let arcs = ArcsParams {
        fault: faults.to_vec(),
        max_message_bytes: 4096,
        ..ArcsParams::default()
    };
    CellSetup::new(&p, &arcs, &ArmParams::default())
}

fn start(faults: &[ArcsFault], once: bool) -> Emulator {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    Emulator::start(l, setup(faults), once, Arc::new(AtomicBool::new(false))).unwrap()
}

struct Client {
    s: TcpStream,
    d: Decoder,
    n: u64,
}

impl Client {
    fn connect(e: &Emulator) -> Client {
        let s = TcpStream::connect(e.local_addr()).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        Client {
            s,
            d: Decoder::new(1 << 20),
            n: 0,
        }
    }

    fn send(&mut self, body: &[u8]) {
        self.s.write_all(&codec::frame(body)).unwrap();
    }

    /// The next body, or `None` if the emulator closed the connection.
    fn body(&mut self) -> Option<Vec<u8>> {
        let mut buf = [0u8; 4096];
        loop {
            if let Some(b) = self.d.next_body().unwrap() {
                return Some(b);
            }
            match self.s.read(&mut buf) {
                Ok(0) => return None,
                Ok(n) => self.d.push(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return None,
                Err(e) => panic!("{e}"),
            }
        }
    }

    fn call(&mut self, method: &str, params: Option<Value>) -> Result<Value, i64> {
        self.n += 1;
        let id = codec::RpcId::Text(format!("c{}", self.n));
        self.send(&codec::encode_request(&id, method, params.as_ref()));
        let r = codec::parse_reply(&self.body().expect("closed")).unwrap();
        assert_eq!(r.id, Some(id));
        r.outcome.map_err(|e| e.code)
    }

    fn hello(&mut self) {
        assert_eq!(
            self.call("SystemInfo.getInterfaceVersionCode", None),
            Ok(json!(24000))
        );
        self.send(&codec::encode_login("aubo", "123456"));
        assert_eq!(self.body().unwrap(), codec::LOGIN_ACCEPTED);
        assert_eq!(self.call("getRobotNames", None), Ok(json!(["rob1"])));
    }

    fn joints(&mut self) -> [f64; 6] {
        codec::f64_6(&self.call("rob1.RobotState.getJointPositions", None).unwrap()).unwrap()
    }

    fn servo(&mut self, q: &[f64; 6]) -> Result<Value, i64> {
        self.call(
            "rob1.MotionControl.servoJoint",
            Some(json!({"q": q, "a": 0.0, "v": 0.0, "t": 0.005, "lookahead_time": 0.05, "gain": 150.0})),
        )
    }
}

/// The connection is closed by the other side within a few seconds.
fn closed(s: &mut TcpStream) -> bool {
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut buf = [0u8; 256];
    loop {
        match s.read(&mut buf) {
            Ok(0) => return true,
            Ok(_) => continue,
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return true,
            Err(_) => return false,
        }
    }
}

#[test]
fn a_client_drives_the_servo_loop_and_the_emulator_holds_what_it_said() {
    let e = start(&[], true);
    let mut c = Client::connect(&e);
    c.hello();
    let q0 = c.joints();
    assert_eq!(c.servo(&q0), Ok(json!(-13)), "not in servo mode yet");
    assert_eq!(
        c.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true}))),
        Ok(json!(0))
    );
    let mut q = q0;
    for _ in 0..50 {
        q[2] += 0.001;
        assert_eq!(c.servo(&q), Ok(json!(0)));
    }
    let back = c.joints();
    assert!((back[2] - q0[2]).abs() > 0.01, "joint 3 moved: {back:?}");
    let w = codec::f64_6(&c.call("rob1.RobotState.getTcpForce", None).unwrap()).unwrap();
    assert_eq!(c.call("rob1.RobotState.getRobotModeType", None), Err(-32601));
    drop(c);
    let end = e.wait().unwrap().expect("the client's end");
    assert_eq!(end.servo_periods, 50);
    assert_eq!(end.refused, 1);
    assert_eq!(end.joints_rad, back);
    assert_eq!(end.wrench, w);
    assert_eq!(end.joint_targets_rad, q);
}

#[test]
fn bad_clients_are_closed_and_the_next_one_is_served() {
    let e = start(&[], false);
    // Wrong framing: an HTTP request.
    let mut bad = TcpStream::connect(e.local_addr()).unwrap();
    bad.write_all(b"GET / HTTP/1.1\r\n\r\n").unwrap();
    assert!(closed(&mut bad), "wrong framing closes");
    // A message above max_message_bytes (4096): refused at its header.
    let mut big = TcpStream::connect(e.local_addr()).unwrap();
    big.write_all(b"SOF\x01\x00\x10\x00\x00").unwrap();
    assert!(closed(&mut big), "an oversized message closes");
    // An early close in the middle of a message.
    let mut half = TcpStream::connect(e.local_addr()).unwrap();
    half.write_all(b"SOF\x01\x00\x00\x00\x40{\"id\"").unwrap();
    drop(half);
    // A body that is no JSON gets an error reply and the connection stays.
    let mut c = Client::connect(&e);
    c.send(b"{no json");
    let r = codec::parse_reply(&c.body().unwrap()).unwrap();
    assert_eq!(r.outcome.map_err(|e| e.code), Err(-32700));
    c.hello();
    drop(c);
    let mut c = Client::connect(&e);
    c.hello();
    drop(c);
    assert!(e.stop().unwrap().is_none());
}

#[test]
fn a_second_client_shares_the_cabinet_and_reads_it_but_only_the_first_drives() {
    let e = start(&[], false);
    let mut first = Client::connect(&e);
    first.hello();
    assert_eq!(
        first.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true}))),
        Ok(json!(0))
    );
    let mut q = first.joints();
    for _ in 0..20 {
        q[2] += 0.001;
        assert_eq!(first.servo(&q), Ok(json!(0)));
    }
    // A second client (AUBO's SDK beside the console) reads the same arm ...
    let mut second = Client::connect(&e);
    second.hello();
    assert_eq!(second.joints(), first.joints());
    // ... and cannot drive it while the first has servo mode.
    assert_eq!(
        second.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true}))),
        Ok(json!(-1))
    );
    assert_eq!(second.servo(&q), Ok(json!(-13)));
    assert_eq!(first.servo(&q), Ok(json!(0)));
    // Once the first has gone, its servo mode went with it: the second may take over.
    drop(first);
    let t0 = Instant::now();
    while second.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true}))) != Ok(json!(0)) {
        assert!(
            t0.elapsed() < Duration::from_secs(5),
            "the first's servo mode never ended"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Its first target is where the joints are (the servo lags the first's last target).
    let here = second.joints();
    assert_eq!(second.servo(&here), Ok(json!(0)));
    drop(second);
    // With nobody left, the next client gets a fresh cabinet, at the start pose.
    std::thread::sleep(Duration::from_millis(300));
    let mut again = Client::connect(&e);
    again.hello();
    assert_ne!(again.joints(), q);
}

fn fault(kind: ArcsFaultKind, at: f64, duration: f64) -> ArcsFault {
    ArcsFault { kind, at, duration }
}

#[test]
fn link_faults_act_at_their_times() {
    // T = 5 ms: garbage for the 4th servoJoint's reply, a 0.3 s stall for the 8th's, a
    // close at the 12th.
    let e = start(
        &[
            fault(ArcsFaultKind::Garbage, 0.02, 0.0),
            fault(ArcsFaultKind::Stall, 0.04, 0.3),
            fault(ArcsFaultKind::Drop, 0.06, 0.0),
        ],
        true,
    );
    let mut c = Client::connect(&e);
    c.hello();
    let q = c.joints();
    c.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true})))
        .unwrap();
    for k in 1..=3 {
        assert_eq!(c.servo(&q), Ok(json!(0)), "{k}");
    }
    // The 4th: random bytes, unframed, instead of the reply.
    c.send(&codec::encode_request(
        &codec::RpcId::Text("g".into()),
        "rob1.MotionControl.servoJoint",
        Some(&json!({"q": q})),
    ));
    let mut junk = [0u8; 8];
    c.s.read_exact(&mut junk).unwrap();
    assert_ne!(&junk[..4], b"SOF\x01");
    // A fresh stream from the next reply on: the client resynchronises on its own.
    let rest = {
        c.s.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
        let mut b = [0u8; 128];
        let n = c.s.read(&mut b).unwrap_or(0);
        c.s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        n
    };
    assert!(rest < 64);
    c.d = Decoder::new(1 << 20);
    for k in 5..=7 {
        assert_eq!(c.servo(&q), Ok(json!(0)), "{k}");
    }
    let t0 = Instant::now();
    assert_eq!(c.servo(&q), Ok(json!(0)), "8");
    let held = t0.elapsed();
    assert!(held >= Duration::from_millis(290), "stalled {held:?}");
    for k in 9..=11 {
        assert_eq!(c.servo(&q), Ok(json!(0)), "{k}");
    }
    c.send(&codec::encode_request(
        &codec::RpcId::Text("d".into()),
        "rob1.MotionControl.servoJoint",
        Some(&json!({"q": q})),
    ));
    assert_eq!(c.body(), None, "the 12th: closed");
    let end = e.wait().unwrap().unwrap();
    assert_eq!(end.servo_periods, 12);
}

#[test]
fn not_servo_answers_minus_13_over_the_wire() {
    let e = start(&[fault(ArcsFaultKind::NotServo, 0.01, 0.01)], true);
    let mut c = Client::connect(&e);
    c.hello();
    let q = c.joints();
    c.call("rob1.MotionControl.setServoMode", Some(json!({"enable": true})))
        .unwrap();
    let codes: Vec<i64> = (0..6).map(|_| c.servo(&q).unwrap().as_i64().unwrap()).collect();
    // Periods 2 and 3 (t = 0.01 and 0.015 s) are inside the window.
    assert_eq!(codes, vec![0, 0, -13, -13, 0, 0]);
    drop(c);
    assert_eq!(e.wait().unwrap().unwrap().refused, 2);
}

/// `saac emulate` on a profile whose cell is the simulator but that carries both an
/// [arcs] and a [can] table: both devices are served, each at its own address, one line
/// each; `--listen` is refused there (which device would it be for?).
#[test]
fn saac_emulate_serves_every_device_of_the_profile_at_its_address() {
    use std::io::BufRead;
    use std::process::{Command, Stdio};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(root.join("profiles/spring-plate.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("both.toml");
    let text = format!(
        "{base}\n[arcs]\naddress = \"127.0.0.1:0\"\nemulated = true\n\n[can]\ntransport = \"socketcand\"\n\
         address = \"127.0.0.1:0\"\nemulated = true\n"
    );
    std::fs::write(&path, text).unwrap();
    let bin = env!("CARGO_BIN_EXE_saac");

    let refused = Command::new(bin)
        .args(["emulate", "--listen", "127.0.0.1:0", "--profile"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--listen"));

    let mut emu = Command::new(bin)
        .args(["emulate", "--profile"])
        .arg(&path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut out = std::io::BufReader::new(emu.stdout.take().unwrap());
    let mut lines = Vec::new();
    for _ in 0..2 {
        let mut l = String::new();
        out.read_line(&mut l).unwrap();
        lines.push(l);
    }
    assert!(
        lines[0].starts_with("saac emulate: ARCS on 127.0.0.1:"),
        "{lines:?}"
    );
    assert!(
        lines[1].starts_with("saac emulate: CAN on 127.0.0.1:"),
        "{lines:?}"
    );
    // The ARCS one answers (the interface version: the one call before a login).
    let addr = lines[0].split_whitespace().nth(4).unwrap();
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    s.write_all(&codec::frame(&codec::encode_request::<Value>(
        &codec::RpcId::Text("1".into()),
        "SystemInfo.getInterfaceVersionCode",
        None,
    )))
    .unwrap();
    let mut d = Decoder::new(1 << 16);
    let mut buf = [0u8; 512];
    let body = loop {
        if let Some(b) = d.next_body().unwrap() {
            break b;
        }
        let n = s.read(&mut buf).unwrap();
        assert!(n > 0, "closed");
        d.push(&buf[..n]);
    };
    assert_eq!(codec::parse_reply(&body).unwrap().outcome, Ok(json!(24000)));
    let _ = emu.kill();
    let _ = emu.wait();
}

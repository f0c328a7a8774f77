//! The socketcand transport keeps its socket on a tokio task: the thread that uses it
//! (the control thread, the emulator's cell) waits on rings, never on the peer. `recv`
//! returns at its deadline while the peer is silent, `send` returns at once while the peer
//! reads nothing (and reports a full ring instead of hanging), a connection that ends
//! does so after what it delivered, a runaway line is `Malformed` and bounded, and the
//! caller's side allocates nothing.

use crate::common_alloc;

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use saac_console::can::transport::socketcand::{Server, Socketcand};
use saac_console::can::transport::{BusEvent, Transport, TransportError};
use saac_console::can_frame::CanFrame;

/// Read one byte at a time until the text read ends with `want` (so nothing after it is
/// taken).
fn read_until(s: &mut TcpStream, want: &[u8]) {
    let mut got = Vec::new();
    let mut b = [0u8; 1];
    while !got.ends_with(want) {
        assert_eq!(s.read(&mut b).unwrap(), 1, "the client hung up; read {got:?}");
        got.push(b[0]);
    }
}

/// A socketcand server written by hand: the handshake, then `after` with the socket.
fn fake_server(after: impl FnOnce(TcpStream) + Send + 'static) -> (String, thread::JoinHandle<()>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let t = thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        s.write_all(b"< hi >").unwrap();
        read_until(&mut s, b"< open can0 >");
        s.write_all(b"< ok >").unwrap();
        read_until(&mut s, b"< rawmode >");
        s.write_all(b"< ok >").unwrap();
        after(s);
    });
    (addr, t)
}

/// Scheduling noise allowed on top of a wait: a loaded two-core machine preempts a thread
/// for milliseconds (the I/O thread the doorbell wakes may take the sender's CPU). A wait
/// on the silent or stuck peer itself would last forever.
const SLACK: Duration = Duration::from_millis(200);

fn connect(addr: &str) -> Socketcand {
    Socketcand::connect(addr, "can0", Duration::from_secs(5)).unwrap()
}

fn frame(id: u16, data: &[u8]) -> CanFrame {
    CanFrame::new(id, data).unwrap()
}

#[test]
fn recv_returns_at_its_deadline_while_the_peer_is_silent() {
    let (release, hold) = mpsc::channel::<()>();
    let (addr, server) = fake_server(move |s| {
        // Silent, and reading nothing, until the test is over.
        let _ = hold.recv();
        drop(s);
    });
    let mut c = connect(&addr);
    for wait_ms in [0u64, 1, 5, 20, 50] {
        let wait = Duration::from_millis(wait_ms);
        let t0 = Instant::now();
        assert_eq!(c.recv(t0 + wait), Ok(None));
        let took = t0.elapsed();
        assert!(took >= wait, "returned early: {took:?} for {wait:?}");
        assert!(took < wait + SLACK, "returned late: {took:?} for {wait:?}");
    }
    // Typically within a fraction of a millisecond of the deadline.
    let mut late: Vec<Duration> = (0..21)
        .map(|_| {
            let deadline = Instant::now() + Duration::from_millis(2);
            assert_eq!(c.recv(deadline), Ok(None));
            Instant::now() - deadline
        })
        .collect();
    late.sort();
    eprintln!("late by {:?} (median), {:?} (max)", late[10], late[20]);
    assert!(
        late[10] < Duration::from_millis(2),
        "median lateness {:?}",
        late[10]
    );
    release.send(()).unwrap();
    server.join().unwrap();
    assert_eq!(
        c.recv(Instant::now() + Duration::from_secs(2)),
        Err(TransportError::Closed)
    );
}

/// Send `f` until the ring is full, give the writer time to empty it into the kernel's
/// socket buffers, and again, until those are full too and the ring stays full. Returns
/// the frames queued and the slowest `send`.
fn send_until_stuck(c: &mut Socketcand, f: &CanFrame) -> (u64, Duration) {
    let t0 = Instant::now();
    let mut slowest = Duration::ZERO;
    let mut sent = 0u64;
    let mut timed_send = |c: &mut Socketcand| {
        let t = Instant::now();
        let r = c.send(f);
        slowest = slowest.max(t.elapsed());
        r
    };
    loop {
        while timed_send(c).is_ok() {
            sent += 1;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "{sent} frames and the writer still gets them out"
        );
        thread::sleep(Duration::from_millis(10));
        match timed_send(c) {
            Ok(()) => sent += 1,
            Err(e) => {
                assert_eq!(e, TransportError::Protocol("send ring full"));
                return (sent, slowest);
            }
        }
    }
}

#[test]
fn send_does_not_wait_for_a_peer_that_reads_nothing() {
    let (release, hold) = mpsc::channel::<()>();
    let (addr, server) = fake_server(move |s| {
        let _ = hold.recv();
        drop(s);
    });
    let mut c = connect(&addr);
    let f = frame(0x201, &[1, 2, 3, 4]);
    let t0 = Instant::now();
    let (sent, slowest) = send_until_stuck(&mut c, &f);
    assert!(sent >= 1024, "only {sent} frames before the ring was full");
    assert!(slowest < SLACK, "a send took {slowest:?}");
    eprintln!(
        "{sent} frames queued in {:?} before the ring stayed full; slowest send {slowest:?}",
        t0.elapsed()
    );

    // Still a full ring, still at once; and recv still keeps its deadline.
    let t = Instant::now();
    assert_eq!(c.send(&f), Err(TransportError::Protocol("send ring full")));
    assert!(t.elapsed() < SLACK);
    let t = Instant::now();
    assert_eq!(c.recv(t + Duration::from_millis(5)), Ok(None));
    assert!(t.elapsed() < Duration::from_millis(5) + SLACK);

    // Dropping it gives the stuck writer a bounded time, no more.
    let t = Instant::now();
    drop(c);
    assert!(
        t.elapsed() < Duration::from_secs(3),
        "drop took {:?}",
        t.elapsed()
    );
    release.send(()).unwrap();
    server.join().unwrap();
}

#[test]
fn a_closed_connection_ends_after_the_events_it_delivered() {
    let (addr, server) = fake_server(|mut s| {
        s.write_all(
            b"< frame 181 0.000100 0102030405060708 >< frame 182 0.000200 0A >\
              < error 00000040 0.000300 >< frame 183 0.000400 >",
        )
        .unwrap();
        // Then hang up.
    });
    let mut c = connect(&addr);
    server.join().unwrap();
    // Let the task see the end of the stream before anything is taken.
    thread::sleep(Duration::from_millis(100));
    let soon = || Instant::now() + Duration::from_secs(2);
    assert_eq!(
        c.recv(soon()),
        Ok(Some(BusEvent::Frame(frame(0x181, &[1, 2, 3, 4, 5, 6, 7, 8]))))
    );
    assert_eq!(c.recv(soon()), Ok(Some(BusEvent::Frame(frame(0x182, &[0x0a])))));
    assert_eq!(c.recv(soon()), Ok(Some(BusEvent::Error { class: 0x40 })));
    assert_eq!(c.recv(soon()), Ok(Some(BusEvent::Frame(frame(0x183, &[])))));
    assert_eq!(c.recv(soon()), Err(TransportError::Closed));
    assert_eq!(
        c.recv(Instant::now()),
        Err(TransportError::Closed),
        "it stays closed"
    );
    assert_eq!(c.send(&frame(0x080, &[1])), Err(TransportError::Closed));
}

#[test]
fn a_runaway_line_is_malformed_and_the_link_goes_on() {
    let (release, hold) = mpsc::channel::<()>();
    let (addr, server) = fake_server(move |mut s| {
        let mut text = b"< frame 181 1.0 ".to_vec();
        text.extend(std::iter::repeat_n(b'0', 100_000));
        text.extend(b" >< frame 185 2.0 0102 >");
        s.write_all(&text).unwrap();
        let _ = hold.recv();
    });
    let mut c = connect(&addr);
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut malformed = 0;
    loop {
        match c.recv(deadline) {
            Ok(Some(BusEvent::Malformed)) => malformed += 1,
            Ok(Some(BusEvent::Frame(f))) => {
                assert_eq!(f, frame(0x185, &[1, 2]));
                break;
            }
            other => panic!("{other:?} after {malformed} malformed"),
        }
    }
    // Each buffer's worth of the runaway text is given up, never kept.
    assert!((1..=100).contains(&malformed), "{malformed} malformed events");
    release.send(()).unwrap();
    server.join().unwrap();
}

#[test]
fn dropping_the_client_writes_what_it_queued() {
    let (got_tx, got_rx) = mpsc::channel();
    let (addr, server) = fake_server(move |mut s| {
        let mut rest = String::new();
        s.read_to_string(&mut rest).unwrap();
        got_tx.send(rest).unwrap();
    });
    let mut c = connect(&addr);
    // The console's last frame: NMT stop to all nodes.
    c.send(&frame(0x000, &[0x02, 0x00])).unwrap();
    drop(c);
    server.join().unwrap();
    assert_eq!(got_rx.recv().unwrap(), "< send 000 2 02 00 >");
}

#[test]
fn the_server_side_does_not_wait_for_a_client_that_reads_nothing() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = Server::start(&listener).unwrap();
    let mut client = TcpStream::connect(addr).unwrap();
    read_until(&mut client, b"< hi >");
    client.write_all(b"< open can0 >").unwrap();
    read_until(&mut client, b"< ok >");
    client.write_all(b"< rawmode >").unwrap();
    read_until(&mut client, b"< ok >");
    let mut conn = server.next(Duration::from_secs(5)).unwrap().unwrap();
    let f = frame(0x181, &[0; 7]);
    let (sent, slowest) = send_until_stuck(&mut conn, &f);
    assert!(sent >= 1024, "only {sent} frames before the ring was full");
    assert!(slowest < SLACK, "a send took {slowest:?}");
    let t = Instant::now();
    assert_eq!(conn.recv(t + Duration::from_millis(5)), Ok(None));
    assert!(t.elapsed() < Duration::from_millis(5) + SLACK);
    drop(conn);
    drop(client);
}

/// One frame out and its echo back.
fn round_trip(c: &mut Socketcand, i: u8) {
    c.send(&frame(0x200, &[i, 1, 2, 3])).unwrap();
    let deadline = Instant::now() + Duration::from_secs(2);
    loop {
        match c.recv(deadline) {
            Ok(Some(BusEvent::Frame(f))) if f == frame(0x201, &[i, 1, 2, 3]) => return,
            Ok(Some(_)) => {}
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn the_callers_side_does_not_allocate() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = Server::start(&listener).unwrap();
    // An echo on the server's side: each frame back with its id + 1.
    let echo = thread::spawn(move || {
        let mut s = server.next(Duration::from_secs(5)).unwrap().unwrap();
        loop {
            match s.recv(Instant::now() + Duration::from_secs(5)) {
                Ok(Some(BusEvent::Frame(f))) => s.send(&frame(f.id() + 1, f.data())).unwrap(),
                Ok(_) => {}
                Err(_) => return,
            }
        }
    });
    let mut c = connect(&addr);
    for i in 0..20 {
        round_trip(&mut c, i);
    }
    let (n, ()) = common_alloc::allocations(|| {
        for i in 0..500u32 {
            round_trip(&mut c, (i % 256) as u8);
            // An empty look too, as the backend drains before each SYNC.
            let _ = c.recv(Instant::now());
        }
    });
    assert_eq!(n, 0, "allocations on the caller's side");
    drop(c);
    echo.join().unwrap();
}

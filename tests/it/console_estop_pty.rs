//! The E-stop does not wait for the screen: the console runs on a pty whose output is
//! stopped (XOFF, as `tcflow(TCOOFF)` does), so every write of the UI blocks; a Space
//! written into the pty must still hold the loop within a few periods. Prints the figure.

use crate::common_console;

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common_console::{complete_log, live_log, profile, wait_until, BIN, T_S};
use saac_console::cycle::Mode;
use saac_console::log::LogContents;
use saac_console::timefmt::now_epoch_ns;

/// The figure: the Hold applies within 2 periods of the key byte. The median of
/// the rounds must meet it.
const DESIGN_PERIODS: u64 = 2;
/// Every round, generous for this shared 2-core VM, whose host steals tens of ms at times.
const MAX_PERIODS: u64 = 20;
const ROUNDS: usize = 5;

fn openpty() -> (OwnedFd, OwnedFd) {
    let mut master = -1;
    let mut slave = -1;
    let ws = libc::winsize {
        ws_row: 24,
        ws_col: 80,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    // SAFETY: two writable ints for the descriptors, no name buffer, default termios, a
    // valid winsize on the stack.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            &ws,
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: openpty just returned these descriptors; nothing else owns them.
    unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) }
}

/// Stop (XOFF) or restart the pty's output, as a terminal's flow control does.
fn flow(slave: &OwnedFd, action: libc::c_int) {
    // SAFETY: tcflow on a descriptor we own.
    let rc = unsafe { libc::tcflow(slave.as_raw_fd(), action) };
    assert_eq!(rc, 0, "tcflow: {}", std::io::Error::last_os_error());
}

/// Wait until the console's output has stopped growing: its UI thread is blocked.
fn wait_stalled(count: &AtomicU64) -> u64 {
    let t0 = Instant::now();
    let mut last = count.load(Ordering::SeqCst);
    let mut stable_since = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(50));
        let now = count.load(Ordering::SeqCst);
        if now != last {
            last = now;
            stable_since = Instant::now();
        } else if stable_since.elapsed() > Duration::from_millis(500) {
            return now;
        }
        assert!(t0.elapsed() < Duration::from_secs(10), "the output never stopped");
    }
}

/// Each round: start (or resume) with the terminal flowing, so the hold stops a moving
/// arm; stop the terminal until the UI is blocked in a write; then Space. Returns when
/// each Space was written.
fn rounds(log: &Path, slave: &OwnedFd, keys: &mut File, count: &AtomicU64) -> Vec<u64> {
    let mut written_ns = Vec::new();
    for round in 1..=ROUNDS {
        keys.write_all(b"s").unwrap();
        // The loop runs again: this round's start and a period run after it, flushed.
        wait_until("the round's start in the log", 30, || {
            live_log(log).is_some_and(|l| {
                events(&l, "command start") >= round && l.cycles.last().is_some_and(|c| c.mode == Mode::Run)
            })
        });
        flow(slave, libc::TCOOFF);
        let stalled = wait_stalled(count);
        written_ns.push(now_epoch_ns());
        keys.write_all(b" ").unwrap();
        // The hold reaches the log while the terminal is still stopped.
        wait_until("the round's hold in the log", 30, || {
            live_log(log).is_some_and(|l| events(&l, "command hold") >= round)
        });
        assert_eq!(
            count.load(Ordering::SeqCst),
            stalled,
            "the UI wrote while the pty was stopped: the test did not block it"
        );
        flow(slave, libc::TCOON);
        wait_until("the UI's output after XON", 30, || {
            count.load(Ordering::SeqCst) > stalled
        });
    }
    written_ns
}

fn events(log: &LogContents, message: &str) -> usize {
    log.events.iter().filter(|e| e.message == message).count()
}

#[test]
fn space_holds_while_the_terminal_is_blocked() {
    let dir = tempfile::tempdir().unwrap();
    let log_path = dir.path().join("estop.mcap");
    let (master, slave) = openpty();
    let mut child = Command::new(BIN)
        .arg("--profile")
        .arg(profile())
        .arg("--log")
        .arg(&log_path)
        .env("TERM", "xterm-256color")
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();

    // Drain the screen on a thread, counting bytes: a count that stops is a blocked UI.
    let count = Arc::new(AtomicU64::new(0));
    let mut reader = File::from(master.try_clone().unwrap());
    let counted = Arc::clone(&count);
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while let Ok(n) = reader.read(&mut buf) {
            if n == 0 {
                break;
            }
            counted.fetch_add(n as u64, Ordering::SeqCst);
        }
    });
    let mut keys = File::from(master);
    wait_until("the console's first draw", 30, || {
        count.load(Ordering::SeqCst) > 0
    });
    let written_ns = rounds(&log_path, &slave, &mut keys, &count);
    // SAFETY: plain syscall on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let mut status = None;
    wait_until("the console's end on SIGTERM", 30, || {
        status = child.try_wait().unwrap();
        status.is_some()
    });
    let status = status.unwrap();
    let mut err = String::new();
    let _ = child.stderr.take().map(|mut e| e.read_to_string(&mut err));
    assert_eq!(status.code(), Some(128 + libc::SIGTERM), "stderr: {err}");

    let log = complete_log(&log_path);
    let holds: Vec<u64> = log
        .events
        .iter()
        .filter(|e| e.message == "command hold")
        .map(|e| e.log_time_ns)
        .collect();
    // The reader pushed each Hold; the UI sent no second one.
    assert_eq!(holds.len(), ROUNDS, "{:#?}", log.events);
    let times = &log.cycle_log_times_ns;
    let mut periods = Vec::new();
    for (hold_ns, written_ns) in holds.iter().zip(&written_ns) {
        let hold_at = times
            .iter()
            .position(|t| t == hold_ns)
            .expect("the hold event's period");
        // The first period that began after the byte was written.
        let written_at = times
            .iter()
            .position(|t| t >= written_ns)
            .expect("a period after the write");
        assert!(hold_ns >= written_ns, "held before the key was written");
        assert_eq!(log.cycles[hold_at].mode, Mode::Hold);
        let n = (hold_at - written_at) as u64 + 1;
        println!(
            "E-stop with a blocked terminal: {:.2} ms from the byte to the hold, in period {n} \
             after it ({} ms each)",
            (hold_ns - written_ns) as f64 / 1e6,
            T_S * 1e3
        );
        periods.push(n);
    }
    periods.sort_unstable();
    let median = periods[periods.len() / 2];
    assert!(median <= DESIGN_PERIODS, "median {median} periods: {periods:?}");
    let worst = periods[periods.len() - 1];
    assert!(worst <= MAX_PERIODS, "worst {worst} periods: {periods:?}");
}

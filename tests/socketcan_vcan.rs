//! SocketCAN end to end on a virtual bus (`vcan0`). Runs only where the kernel has CAN and
//! the interface is up (`modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up`);
//! elsewhere it says why it did not run, and passes.

use std::path::Path;
use std::time::{Duration, Instant};

use saac_console::can::transport::socketcan::SocketCan;
use saac_console::can::transport::{BusEvent, Transport};
use saac_console::can_frame::CanFrame;

fn vcan0_missing() -> Option<String> {
    if !Path::new("/sys/class/net/vcan0").exists() {
        return Some(
            "no vcan0 interface on this machine (a kernel without CAN support has no AF_CAN and no vcan; \
             where it has: modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up)"
                .into(),
        );
    }
    None
}

#[test]
fn frames_cross_vcan0_and_reads_time_out() {
    if let Some(why) = vcan0_missing() {
        eprintln!("socketcan_vcan: NOT RUN: {why}");
        return;
    }
    let mut a = SocketCan::open("vcan0").expect("open vcan0");
    let mut b = SocketCan::open("vcan0").expect("open vcan0 again");
    let f = CanFrame::new(0x181, &[0x4e, 0x61, 0xbc, 0, 1, 0, 0x11]).unwrap();
    a.send(&f).unwrap();
    let got = b.recv(Instant::now() + Duration::from_secs(1)).unwrap();
    assert_eq!(got, Some(BusEvent::Frame(f)));
    let t0 = Instant::now();
    assert_eq!(b.recv(t0 + Duration::from_millis(20)).unwrap(), None);
    assert!(t0.elapsed() >= Duration::from_millis(19));
}

#[test]
fn a_missing_interface_is_a_clear_error() {
    let e = SocketCan::open("nocan7").err().expect("no such interface");
    assert!(e.starts_with("cannot open SocketCAN interface nocan7: "), "{e}");
}

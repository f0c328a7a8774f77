//! SocketCAN end to end on a virtual bus (`vcan0`). Runs only where the kernel has CAN and
//! the interface is up (`modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up`)
//! when it is built (build.rs); elsewhere, CI included (a container cannot make one), it is
//! ignored.

use std::time::{Duration, Instant};

use saac_console::can::transport::socketcan::SocketCan;
use saac_console::can::transport::{BusEvent, Transport};
use saac_console::can_frame::CanFrame;

#[test]
#[cfg_attr(
    not(saac_vcan),
    ignore = "needs a vcan0 interface (modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up); then touch build.rs"
)]
fn frames_cross_vcan0_and_reads_time_out() {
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

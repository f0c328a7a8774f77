//! AUBO's joint register protocol (`can.protocol = "aubo_joints"`, reconstructed from
//! `libI5-CAN.so`, unconfirmed on hardware) against the emulated joints on an in-process
//! bus, with the force from the emulated RDT sensor: the frames byte by byte, the set-up's
//! refusal of a joint whose encoder is not the profile's, the enable on Start, and a joint
//! that stops answering.

use std::path::Path;

use saac_console::backend::Backend;
use saac_console::can::protocol::{CanMap, Message};
use saac_console::can_frame::CanFrame;
use saac_console::cell::open_can;
use saac_console::cycle::{Faults, Mode};
use saac_console::device::LinkStatus;
use saac_console::pacer::Pace;
use saac_console::profile::{self, Profile};

fn profile(extra: &str) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-joints-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        .replace("address = \"127.0.0.1:49152\"", "address = \"127.0.0.1:0\"")
        + extra;
    profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn register_frames_byte_by_byte() {
    let p = profile("");
    let m = CanMap::new(p.can.as_ref().unwrap());
    // Read joint 3's actual position (0x14), 4 bytes: id 3, DLC 3.
    let r = Message::RegisterRead {
        joint: 2,
        register: 0x14,
        bytes: 4,
    };
    let f = m.encode(&r).unwrap();
    assert_eq!((f.id(), f.data()), (0x003, &[0x01, 0x14, 0x04][..]));
    // Its reply from 0x103: 0x01, 0x14, then -123456 little-endian (struct.pack('<i', -123456)
    // = c0 1d fe ff).
    let reply = CanFrame::new(0x103, &[0x01, 0x14, 0xC0, 0x1D, 0xFE, 0xFF]).unwrap();
    assert_eq!(
        m.decode(&reply),
        Ok(Message::RegisterReply {
            joint: 2,
            command: 0x01,
            register: 0x14,
            value: -123_456,
            bytes: 4
        })
    );
    // The target (0x36) written without acknowledge (0x03): id 6, DLC 6.
    let w = Message::RegisterWrite {
        joint: 5,
        register: 0x36,
        ack: false,
        value: 1_000_000,
        bytes: 4,
    };
    let f = m.encode(&w).unwrap();
    assert_eq!(
        (f.id(), f.data()),
        (0x006, &[0x03, 0x36, 0x40, 0x42, 0x0F, 0x00][..])
    );
    // A write acknowledge echoes D0/D1 with DLC 3.
    let ack = CanFrame::new(0x101, &[0x02, 0x0A, 0x00]).unwrap();
    assert!(matches!(
        m.decode(&ack),
        Ok(Message::RegisterReply {
            joint: 0,
            command: 0x02,
            register: 0x0A,
            ..
        })
    ));
    // Scaling: 4 × 121 × 4096 counts a turn on joint 1, 4 × 101 × 4096 on joint 4.
    let c1 = m.position_counts(0, std::f64::consts::TAU).unwrap();
    let c4 = m.position_counts(3, std::f64::consts::TAU).unwrap();
    assert_eq!((c1, c4), (1_982_464, 1_654_784));
    // A read of 5 bytes, a reply of none: refused.
    assert!(m
        .decode(&CanFrame::new(0x003, &[0x01, 0x14, 0x05]).unwrap())
        .is_err());
    assert!(m.decode(&CanFrame::new(0x103, &[0x01, 0x14]).unwrap()).is_err());
}

#[test]
fn a_joint_whose_encoder_is_not_the_profile_s_is_refused() {
    // The console thinks 2048 lines; the emulated joints have 4096.
    let p = profile("");
    let mut console = p.clone();
    console.can.as_mut().unwrap().aubo.encoder_lines = 2048;
    // The emulator plays its own profile: a cell whose joints the console misjudges.
    let bus = saac_console::can::emulator::spawn_inproc(&p).unwrap();
    let e = saac_console::cell::open_can::connect(bus, &console, true)
        .err()
        .expect("refused");
    assert!(
        e.starts_with("CAN: AUBO joint 1 (id 1): encoder lines (register 0x24) are 4096, can.aubo.encoder_lines is 2048"),
        "{e}"
    );
}

#[test]
fn the_joints_are_enabled_on_start_and_a_silent_joint_is_missing() {
    let p = profile("\n[[emulator.fault]]\nkind = \"lost\"\nnode = 3\nat = 1.0\nduration = 10.0\n");
    let mut b = open_can::cell(&p, Pace::Fast).unwrap();
    let period = |b: &mut dyn Backend| {
        b.read().unwrap();
        b.write(p.start.x_m).unwrap();
    };
    b.mode(Mode::Idle, false);
    for _ in 0..5 {
        period(&mut b);
    }
    assert_eq!(b.link(), Some(LinkStatus::Ready), "not enabled before Start");
    b.mode(Mode::Run, false);
    // The enable write (0x0A, acknowledged) goes out with the next writes; the acks come
    // with the next polls.
    period(&mut b);
    period(&mut b);
    assert_eq!(b.link(), Some(LinkStatus::ServoOn));
    assert!(b.take_faults().is_empty());
    // From 1 s (period 200) joint 3's replies are lost: node_missing after 3 periods.
    let mut seen = Faults::NONE;
    for _ in 0..200 {
        period(&mut b);
        seen.insert(b.take_faults());
    }
    assert_eq!(seen, Faults::NODE_MISSING);
}

/// docs/can.md's budget for the register protocol at 1 Mbit/s, a period: six target writes
/// (DLC 6), six position reads (DLC 3) and their replies (DLC 6), one error read (DLC 3)
/// and its reply (DLC 4). By hand 6·95 + 6·71 + 6·95 + 71 + 79 = 1716 bits nominal and
/// 6·115 + 6·85 + 6·115 + 85 + 95 = 2070 worst case: 1.72 and 2.07 ms of the 5 ms period.
#[test]
fn the_register_protocol_s_period_budget_at_1_mbit() {
    let p = profile("");
    let m = CanMap::new(p.can.as_ref().unwrap());
    let mut frames = Vec::new();
    for joint in 0..6 {
        let msgs = [
            Message::RegisterWrite {
                joint,
                register: 0x36,
                ack: false,
                value: 1,
                bytes: 4,
            },
            Message::RegisterRead {
                joint,
                register: 0x14,
                bytes: 4,
            },
            Message::RegisterReply {
                joint,
                command: 0x01,
                register: 0x14,
                value: 1,
                bytes: 4,
            },
        ];
        frames.extend(msgs.iter().map(|x| m.encode(x).unwrap()));
    }
    frames.push(
        m.encode(&Message::RegisterRead {
            joint: 0,
            register: 0x04,
            bytes: 2,
        })
        .unwrap(),
    );
    frames.push(
        m.encode(&Message::RegisterReply {
            joint: 0,
            command: 0x01,
            register: 0x04,
            value: 0,
            bytes: 2,
        })
        .unwrap(),
    );
    let nominal: u32 = frames.iter().map(CanFrame::wire_bits_nominal).sum();
    let worst: u32 = frames.iter().map(CanFrame::wire_bits_worst).sum();
    assert_eq!((frames.len(), nominal, worst), (20, 1716, 2070));
}

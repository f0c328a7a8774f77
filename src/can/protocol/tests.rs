//! Frames checked byte by byte against values packed by hand (Python's `struct`, see the
//! comments), then round trips and arbitrary bytes as properties.

use proptest::prelude::*;

use super::*;
use crate::profile::can::{CanParams, JointProtocol};

/// The project's own mapping, whose joint frames these tests pack by hand.
fn map(order: ByteOrder) -> CanMap {
    CanMap::new(&CanParams {
        byte_order: order,
        protocol: JointProtocol::Saac,
        ..CanParams::default()
    })
}

#[test]
fn cia402_pdos_and_a_sync_without_the_counter_byte_by_byte() {
    let m = CanMap::new(&CanParams::default());
    // struct.pack('<Hi', 0x000F, 123456) = 0f 00 40 e2 01 00, on 0x200 + node 3.
    let f = m
        .encode(&Message::DriveTarget {
            joint: 2,
            controlword: 0x000F,
            counts: 123_456,
        })
        .unwrap();
    assert_eq!(
        (f.id(), f.data()),
        (0x203, &[0x0F, 0x00, 0x40, 0xE2, 0x01, 0x00][..])
    );
    // struct.pack('<Hi', 0x1237, -2) = 37 12 fe ff ff ff, from 0x180 + node 6.
    let t = frame(0x186, &[0x37, 0x12, 0xFE, 0xFF, 0xFF, 0xFF]);
    assert_eq!(
        m.decode(&t),
        Ok(Message::DriveActual {
            joint: 5,
            statusword: 0x1237,
            counts: -2
        })
    );
    // CiA 301's SYNC with 0x1019 = 0: COB-ID 0x080, no data.
    let s = m.encode(&Message::Sync { counter: 7 }).unwrap();
    assert_eq!((s.id(), s.dlc()), (0x080, 0));
    assert!(
        m.decode(&frame(0x080, &[7])).is_err(),
        "a counter where none is set"
    );
    assert!(m.decode(&frame(0x186, &[0; 7])).is_err(), "a TPDO1 a byte long");
}

fn frame(id: u16, data: &[u8]) -> CanFrame {
    CanFrame::new(id, data).unwrap()
}

#[test]
fn a_joint_tpdo_byte_by_byte() {
    // struct.pack('<iHB', 12345678, 1, 17) = 4e 61 bc 00 01 00 11; '>iHB': 00 bc 61 4e 00 01 11
    let m = Message::JointActual {
        joint: 2,
        counts: 12_345_678,
        status: joint_status::ENABLED,
        counter: 17,
    };
    let le = map(ByteOrder::Little);
    assert_eq!(
        le.encode(&m).unwrap(),
        frame(0x183, &[0x4e, 0x61, 0xbc, 0x00, 0x01, 0x00, 0x11])
    );
    let be = map(ByteOrder::Big);
    assert_eq!(
        be.encode(&m).unwrap(),
        frame(0x183, &[0x00, 0xbc, 0x61, 0x4e, 0x00, 0x01, 0x11])
    );
    assert_eq!(le.position_rad(0, 12_345_678), Some(1.2345678));
}

#[test]
fn a_joint_rpdo_byte_by_byte() {
    // -0.5 rad at 1e-7 rad: struct.pack('<i', -5000000) = c0 b4 b3 ff
    let m = map(ByteOrder::Little);
    let counts = m.position_counts(0, -0.5).unwrap();
    assert_eq!(counts, -5_000_000);
    let f = m.encode(&Message::JointTarget { joint: 5, counts }).unwrap();
    assert_eq!(f, frame(0x206, &[0xc0, 0xb4, 0xb3, 0xff]));
}

#[test]
fn a_wrench_tpdo_byte_by_byte() {
    // Fz = -12.5 N at 1e-4 N: -125000 as 24 bits = b8 17 fe (LE), fe 17 b8 (BE);
    // Tx = 0.25 N·m at 1e-5 N·m: 25000 = a8 61 00.
    let m = map(ByteOrder::Little);
    let (c, sat) = m.wrench_counts([0.0, 0.0, -12.5, 0.25, 0.0, 0.0]);
    assert!(!sat);
    assert_eq!(c, [0, 0, -125_000, 25_000, 0, 0]);
    let f = m
        .encode(&Message::Wrench {
            part: 1,
            counts: [c[2], c[3]],
            status: ft_status::OK,
            counter: 240,
        })
        .unwrap();
    assert_eq!(f, frame(0x290, &[0xb8, 0x17, 0xfe, 0xa8, 0x61, 0x00, 0x01, 0xf0]));
    let be = map(ByteOrder::Big).encode(&Message::Wrench {
        part: 1,
        counts: [c[2], c[3]],
        status: 1,
        counter: 240,
    });
    assert_eq!(
        be.unwrap(),
        frame(0x290, &[0xfe, 0x17, 0xb8, 0x00, 0x61, 0xa8, 0x01, 0xf0])
    );
}

#[test]
fn cia301_frames() {
    let m = map(ByteOrder::Big);
    assert_eq!(
        m.encode(&Message::Sync { counter: 1 }).unwrap(),
        frame(0x080, &[1])
    );
    let nmt = Message::Nmt {
        command: NmtCommand::Start,
        node: 0,
    };
    assert_eq!(m.encode(&nmt).unwrap(), frame(0x000, &[0x01, 0x00]));
    let hb = Message::Heartbeat {
        node: 16,
        state: NmtState::Operational,
    };
    assert_eq!(m.encode(&hb).unwrap(), frame(0x710, &[0x05]));
    // EMCY stays little-endian under a big-endian PDO mapping.
    let emcy = Message::Emcy {
        node: 3,
        code: 0x8130,
        register: 0x11,
    };
    assert_eq!(
        m.encode(&emcy).unwrap(),
        frame(0x083, &[0x30, 0x81, 0x11, 0, 0, 0, 0, 0])
    );
    assert_eq!(
        m.decode(&frame(0x083, &[0x30, 0x81, 0x11, 9, 9, 9, 9, 9])),
        Ok(emcy)
    );
}

#[test]
fn bad_frames_are_errors() {
    let m = map(ByteOrder::Little);
    assert_eq!(m.decode(&frame(0x555, &[])), Err(DecodeError::UnknownId(0x555)));
    assert_eq!(
        m.decode(&frame(0x181, &[0; 6])),
        Err(DecodeError::Length {
            id: 0x181,
            expected: 7,
            got: 6
        })
    );
    assert!(matches!(
        m.decode(&frame(0x080, &[0])),
        Err(DecodeError::Value { .. })
    ));
    assert!(matches!(
        m.decode(&frame(0x080, &[241])),
        Err(DecodeError::Value { .. })
    ));
    assert!(matches!(
        m.decode(&frame(0x701, &[0x42])),
        Err(DecodeError::Value { .. })
    ));
    assert!(matches!(
        m.decode(&frame(0x000, &[0x07, 0])),
        Err(DecodeError::Value { .. })
    ));
    assert!(matches!(
        m.decode(&frame(0x000, &[0x01, 99])),
        Err(DecodeError::Value { .. })
    ));
    assert_eq!(
        m.encode(&Message::JointTarget { joint: 6, counts: 0 }),
        Err(EncodeError::Joint(6))
    );
    assert_eq!(
        m.encode(&Message::Heartbeat {
            node: 99,
            state: NmtState::Operational
        }),
        Err(EncodeError::Node(99))
    );
}

#[test]
fn markers_and_saturation() {
    let m = map(ByteOrder::Little);
    assert_eq!(m.position_rad(0, POSITION_INVALID), None);
    assert_eq!(m.position_counts(0, f64::NAN), None);
    assert_eq!(m.position_counts(0, 1e3), None, "beyond ±214 rad");
    let (c, sat) = m.wrench_counts([f64::NAN, 1e4, -1e4, 0.0, 0.0, 0.0]);
    assert!(sat);
    assert_eq!(&c[..3], &[I24_INVALID, I24_MAX, -I24_MAX]);
    let w = m.wrench_from_counts(c);
    assert!(w[0].is_nan());
    assert!((w[1] - 838.8607).abs() < 1e-9);
}

#[test]
fn the_sync_counter_wraps_at_240() {
    assert_eq!(next_sync_counter(1), 2);
    assert_eq!(next_sync_counter(240), 1);
    assert_eq!(next_sync_counter(0), 1);
}

fn any_message() -> impl Strategy<Value = Message> {
    let node = prop::sample::select(vec![1u8, 2, 3, 4, 5, 6, 16]);
    prop_oneof![
        (1u8..=240).prop_map(|counter| Message::Sync { counter }),
        (0usize..6, any::<i32>()).prop_map(|(joint, counts)| Message::JointTarget { joint, counts }),
        (0usize..6, any::<i32>(), any::<u16>(), any::<u8>()).prop_map(|(joint, counts, status, counter)| {
            Message::JointActual {
                joint,
                counts,
                status,
                counter,
            }
        }),
        (
            0usize..3,
            -(1i32 << 23)..(1 << 23),
            -(1i32 << 23)..(1 << 23),
            any::<u8>(),
            any::<u8>()
        )
            .prop_map(|(part, a, b, status, counter)| Message::Wrench {
                part,
                counts: [a, b],
                status,
                counter
            }),
        (
            node.clone(),
            prop::sample::select(vec![
                NmtState::BootUp,
                NmtState::Stopped,
                NmtState::Operational,
                NmtState::PreOperational
            ])
        )
            .prop_map(|(node, state)| Message::Heartbeat { node, state }),
        (
            prop::sample::select(vec![0u8, 1, 6, 16]),
            prop::sample::select(vec![
                NmtCommand::Start,
                NmtCommand::Stop,
                NmtCommand::PreOperational,
                NmtCommand::ResetNode,
                NmtCommand::ResetCommunication
            ])
        )
            .prop_map(|(node, command)| Message::Nmt { command, node }),
        any::<u8>().prop_map(|counter| Message::EndOfAnswers { counter }),
        (node, any::<u16>(), any::<u8>()).prop_map(|(node, code, register)| Message::Emcy {
            node,
            code,
            register
        }),
    ]
}

proptest! {
    #[test]
    fn every_message_round_trips(m in any_message(), big in any::<bool>()) {
        let map = map(if big { ByteOrder::Big } else { ByteOrder::Little });
        let f = map.encode(&m).unwrap();
        prop_assert_eq!(map.decode(&f), Ok(m));
    }

    /// Whatever arrives, decoding answers (no panic), and what it accepts it would send
    /// back byte for byte (EMCY's vendor bytes aside, which the console ignores).
    #[test]
    fn arbitrary_frames_decode_or_are_refused(id in 0u16..0x800, data in prop::collection::vec(any::<u8>(), 0..=8), big in any::<bool>()) {
        let map = map(if big { ByteOrder::Big } else { ByteOrder::Little });
        let f = CanFrame::new(id, &data).unwrap();
        if let Ok(m) = map.decode(&f) {
            let back = map.encode(&m).unwrap();
            prop_assert_eq!(back.id(), f.id());
            prop_assert_eq!(back.dlc(), f.dlc());
            let keep = if matches!(m, Message::Emcy { .. }) { 3 } else { 8 };
            prop_assert_eq!(&back.data()[..keep.min(f.dlc())], &f.data()[..keep.min(f.dlc())]);
        }
    }

    /// Physical values survive the scaling to within half a count.
    #[test]
    fn scaling_round_trips(q in -3.05f64..3.05, w in prop::array::uniform6(-500.0f64..500.0)) {
        let m = map(ByteOrder::Little);
        let back = m.position_rad(0, m.position_counts(0, q).unwrap()).unwrap();
        prop_assert!((back - q).abs() <= 0.5e-7 + 1e-15);
        let w = [w[0], w[1], w[2], w[3] / 10.0, w[4] / 10.0, w[5] / 10.0];
        let (c, sat) = m.wrench_counts(w);
        prop_assert!(!sat);
        let back = m.wrench_from_counts(c);
        for i in 0..6 {
            let half = if i < 3 { 0.5e-4 } else { 0.5e-5 };
            prop_assert!((back[i] - w[i]).abs() <= half * (1.0 + 1e-9));
        }
    }
}

/// One period's frames as the console and the cell send them.
pub(crate) fn one_period(m: &CanMap) -> Vec<CanFrame> {
    let mut v = vec![m.encode(&Message::Sync { counter: 7 }).unwrap()];
    for joint in 0..JOINTS {
        v.push(m.encode(&Message::JointTarget { joint, counts: 123 }).unwrap());
        v.push(
            m.encode(&Message::JointActual {
                joint,
                counts: 123,
                status: 1,
                counter: 7,
            })
            .unwrap(),
        );
    }
    for part in 0..FT_FRAMES {
        v.push(
            m.encode(&Message::Wrench {
                part,
                counts: [1, 2],
                status: 1,
                counter: 7,
            })
            .unwrap(),
        );
    }
    v
}

/// docs/can.md's period budget: 1 SYNC (1 byte), 6 RPDOs (4), 6 joint TPDOs (7), 3 F/T
/// TPDOs (8): by hand 55 + 6·79 + 6·103 + 3·111 = 1480 bits nominal and
/// 65 + 6·95 + 6·125 + 3·135 = 1790 bits worst case, 1.48 ms and 1.79 ms at 1 Mbit/s.
#[test]
fn the_period_budget_at_1_mbit() {
    let frames = one_period(&map(ByteOrder::Little));
    assert_eq!(frames.len(), 16);
    let nominal: u32 = frames.iter().map(CanFrame::wire_bits_nominal).sum();
    let worst: u32 = frames.iter().map(CanFrame::wire_bits_worst).sum();
    assert_eq!((nominal, worst), (1480, 1790));
}

/// docs/can.md's period budget with CiA 402 drives: 1 SYNC (no data), 6 RPDO1s (6 bytes),
/// 6 TPDO1s (6), 3 F/T TPDOs (8): by hand 47 + 6·95 + 6·95 + 3·111 = 1520 bits nominal and
/// 55 + 6·115 + 6·115 + 3·135 = 1840 bits worst case, 1.52 ms and 1.84 ms at 1 Mbit/s.
#[test]
fn the_cia402_period_budget_at_1_mbit() {
    let m = CanMap::new(&CanParams::default());
    let mut frames = vec![m.encode(&Message::Sync { counter: 7 }).unwrap()];
    for joint in 0..JOINTS {
        let t = Message::DriveTarget {
            joint,
            controlword: 0x0F,
            counts: 123,
        };
        let a = Message::DriveActual {
            joint,
            statusword: 0x1237,
            counts: 123,
        };
        frames.push(m.encode(&t).unwrap());
        frames.push(m.encode(&a).unwrap());
    }
    for part in 0..FT_FRAMES {
        let w = Message::Wrench {
            part,
            counts: [1, 2],
            status: 1,
            counter: 7,
        };
        frames.push(m.encode(&w).unwrap());
    }
    assert_eq!(frames.len(), 16);
    let nominal: u32 = frames.iter().map(CanFrame::wire_bits_nominal).sum();
    let worst: u32 = frames.iter().map(CanFrame::wire_bits_worst).sum();
    assert_eq!((nominal, worst), (1520, 1840));
}

//! profiles/aubo-i5.dbc describes the frames of the default `[can]` mapping (CiA 402
//! joints), profiles/saac-mapping.dbc those of the project's own (`protocol = "saac"`):
//! every message the console or the cell sends has a DBC message with its id and length,
//! and the DBC's scale factors are the mapping's. (tests/python/can_peer.py decodes real
//! frames with the first.)

use std::collections::BTreeMap;
use std::path::Path;

use saac_console::can::protocol::{CanMap, Message, NmtCommand, NmtState, FT_FRAMES, JOINTS};
use saac_console::profile::can::{CanParams, JointProtocol};

/// id → (message name, DLC).
type Messages = BTreeMap<u32, (String, usize)>;
/// (message name, signal name) → scale factor.
type Factors = BTreeMap<(String, String), f64>;

/// `BO_ id name: dlc sender` and `SG_ name : … (factor,offset)` lines.
fn dbc(file: &str) -> (Messages, Factors) {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles").join(file)).unwrap();
    let mut msgs = BTreeMap::new();
    let mut factors = BTreeMap::new();
    let mut current = String::new();
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.first() {
            Some(&"BO_") => {
                let id: u32 = t[1].parse().unwrap();
                current = t[2].trim_end_matches(':').to_string();
                msgs.insert(id, (current.clone(), t[3].parse().unwrap()));
            }
            Some(&"SG_") => {
                let factor = line.split('(').nth(1).unwrap().split(',').next().unwrap();
                factors.insert((current.clone(), t[1].to_string()), factor.parse().unwrap());
            }
            _ => {}
        }
    }
    (msgs, factors)
}

fn saac() -> CanParams {
    CanParams {
        protocol: JointProtocol::Saac,
        ..CanParams::default()
    }
}

/// The messages every mapping has: NMT, the sensor, heartbeats and EMCY, the emulator's.
fn common(map: &CanMap) -> Vec<Message> {
    let mut all = vec![
        Message::EndOfAnswers { counter: 1 },
        Message::Nmt {
            command: NmtCommand::Start,
            node: 0,
        },
    ];
    for part in 0..FT_FRAMES {
        all.push(Message::Wrench {
            part,
            counts: [0, 0],
            status: 0,
            counter: 1,
        });
    }
    for node in map.nodes() {
        all.push(Message::Heartbeat {
            node,
            state: NmtState::Operational,
        });
        all.push(Message::Emcy {
            node,
            code: 0,
            register: 0,
        });
    }
    all
}

fn all_in(file: &str, c: &CanParams, mut all: Vec<Message>, extra_ids: &[u32]) {
    let map = CanMap::new(c);
    let (msgs, _) = dbc(file);
    all.extend(common(&map));
    for m in &all {
        let f = map.encode(m).unwrap();
        let (name, dlc) = msgs
            .get(&u32::from(f.id()))
            .unwrap_or_else(|| panic!("{file}: {m:?}: id {:#05x} not in the DBC", f.id()));
        assert_eq!(*dlc, f.dlc(), "{file}: {name}");
    }
    for id in extra_ids {
        assert_eq!(msgs.get(id).map(|m| m.1), Some(8), "{file}: SDO {id:#05x}");
    }
    assert_eq!(
        msgs.len(),
        all.len() + extra_ids.len(),
        "{file}: the DBC has no other messages"
    );
}

#[test]
fn every_frame_of_the_default_mapping_is_in_the_dbc() {
    let mut all = vec![Message::Sync { counter: 1 }];
    for joint in 0..JOINTS {
        all.push(Message::DriveTarget {
            joint,
            controlword: 0x0F,
            counts: 0,
        });
        all.push(Message::DriveActual {
            joint,
            statusword: 0x1237,
            counts: 0,
        });
    }
    // SDO request and response of each drive (set-up; the console's own SDO client).
    let sdo: Vec<u32> = (1..=6).flat_map(|n| [0x600 + n, 0x580 + n]).collect();
    all_in("aubo-i5.dbc", &CanParams::default(), all, &sdo);
}

#[test]
fn every_frame_of_the_saac_mapping_is_in_its_dbc() {
    let mut all = vec![Message::Sync { counter: 1 }];
    for joint in 0..JOINTS {
        all.push(Message::JointTarget { joint, counts: 0 });
        all.push(Message::JointActual {
            joint,
            counts: 0,
            status: 0,
            counter: 1,
        });
    }
    all_in("saac-mapping.dbc", &saac(), all, &[]);
}

#[test]
fn the_dbcs_scale_as_the_mappings() {
    let c = CanParams::default();
    for (file, target, actual, signal_t, signal_a) in [
        (
            "aubo-i5.dbc",
            "RPDO1",
            "TPDO1",
            "TargetPosition",
            "PositionActual",
        ),
        ("saac-mapping.dbc", "Target", "Actual", "Position", "Position"),
    ] {
        let (_, f) = dbc(file);
        let get = |m: &str, s: &str| {
            *f.get(&(m.to_string(), s.to_string()))
                .unwrap_or_else(|| panic!("{file}: no {m}.{s}"))
        };
        for j in 1..=6 {
            assert_eq!(get(&format!("J{j}_{target}"), signal_t), c.position_rad_per_count);
            assert_eq!(get(&format!("J{j}_{actual}"), signal_a), c.position_rad_per_count);
        }
        for (m, s) in [("FT_TPDO1", "Fx"), ("FT_TPDO1", "Fy"), ("FT_TPDO2", "Fz")] {
            assert_eq!(get(m, s), c.force_n_per_count, "{s}");
        }
        for (m, s) in [("FT_TPDO2", "Tx"), ("FT_TPDO3", "Ty"), ("FT_TPDO3", "Tz")] {
            assert_eq!(get(m, s), c.torque_nm_per_count, "{s}");
        }
    }
}

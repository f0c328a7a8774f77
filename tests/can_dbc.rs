//! profiles/aubo-i5.dbc describes the frames of the default `[can]` mapping: every message
//! the console or the cell sends has a DBC message with its id and length, and the DBC's
//! scale factors are the mapping's. (tests/python/can_peer.py decodes real frames with it.)

use std::collections::BTreeMap;
use std::path::Path;

use saac_console::can::protocol::{CanMap, Message, NmtCommand, NmtState, FT_FRAMES, JOINTS};
use saac_console::profile::can::CanParams;

/// id → (message name, DLC).
type Messages = BTreeMap<u32, (String, usize)>;
/// (message name, signal name) → scale factor.
type Factors = BTreeMap<(String, String), f64>;

/// `BO_ id name: dlc sender` and `SG_ name : … (factor,offset)` lines.
fn dbc() -> (Messages, Factors) {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5.dbc")).unwrap();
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

#[test]
fn every_frame_of_the_default_mapping_is_in_the_dbc() {
    let c = CanParams::default();
    let map = CanMap::new(&c);
    let (msgs, _) = dbc();
    let mut all = vec![
        Message::Sync { counter: 1 },
        Message::EndOfAnswers { counter: 1 },
        Message::Nmt {
            command: NmtCommand::Start,
            node: 0,
        },
    ];
    for joint in 0..JOINTS {
        all.push(Message::JointTarget { joint, counts: 0 });
        all.push(Message::JointActual {
            joint,
            counts: 0,
            status: 0,
            counter: 1,
        });
    }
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
    for m in &all {
        let f = map.encode(m).unwrap();
        let (name, dlc) = msgs
            .get(&u32::from(f.id()))
            .unwrap_or_else(|| panic!("{m:?}: id {:#05x} not in the DBC", f.id()));
        assert_eq!(*dlc, f.dlc(), "{name}");
    }
    assert_eq!(msgs.len(), all.len(), "the DBC has no other messages");
}

#[test]
fn the_dbc_scales_as_the_mapping() {
    let c = CanParams::default();
    let (_, f) = dbc();
    let get = |m: &str, s: &str| f[&(m.to_string(), s.to_string())];
    for j in 1..=6 {
        assert_eq!(get(&format!("J{j}_Target"), "Position"), c.position_rad_per_count);
        assert_eq!(get(&format!("J{j}_Actual"), "Position"), c.position_rad_per_count);
    }
    for (m, s) in [("FT_TPDO1", "Fx"), ("FT_TPDO1", "Fy"), ("FT_TPDO2", "Fz")] {
        assert_eq!(get(m, s), c.force_n_per_count, "{s}");
    }
    for (m, s) in [("FT_TPDO2", "Tx"), ("FT_TPDO3", "Ty"), ("FT_TPDO3", "Tz")] {
        assert_eq!(get(m, s), c.torque_nm_per_count, "{s}");
    }
}

//! An independent CANopen master: PyPI `canopen` (through python-can's socketcand
//! interface) drives `saac emulate`'s CiA 402 joint (tests/python/canopen_peer.py). It
//! loads the shipped EDS, reads 0x1000 and 0x1018 by SDO, finds every readable object of
//! the EDS as the drive serves it, brings the drive to OPERATION ENABLED with
//! `BaseNode402`, sets CSP, and sends SYNC without a counter at 200 Hz for 2 s with the
//! target in RPDO1. Every SYNC must be answered with a TPDO, and the drive must follow the
//! target. Ignored where `canopen` was missing when it was built (build.rs), except on
//! CI, where a missing one fails it.

use std::path::Path;
use std::process::Command;

use crate::common_emulate;

use common_emulate::{json, Once};

#[test]
#[cfg_attr(
    not(saac_peer_canopen),
    ignore = "needs python3 with canopen (pip install canopen); then touch build.rs"
)]
fn python_canopen_enables_a_drive_and_it_follows_csp_targets_on_sync_without_a_counter() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The shipped emulated cell: its joints are CiA 402 drives.
    let emu = Once::start(&root.join("profiles/aubo-i5-emulated.toml"));
    let port = emu.port.as_str();

    let peer = Command::new("python3")
        .arg(root.join("tests/python/canopen_peer.py"))
        .args(["--host", "127.0.0.1", "--port", port, "--node", "1", "--eds"])
        .arg(root.join("profiles/cia402-joint.eds"))
        .output()
        .unwrap();
    let peer_out = String::from_utf8_lossy(&peer.stdout).to_string();
    assert!(
        peer.status.success(),
        "canopen_peer.py failed: {peer_out}{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    let held = emu.held();
    let v = json(peer_out.trim());

    // Identity by SDO: CiA 402 servo drive (0x00020192), the emulator's product code, the
    // node id as serial number, and the name by a segmented upload.
    let id = &v["identity"];
    assert_eq!(id["device_type"], 0x0002_0192);
    assert_eq!(id["vendor_id"], 0);
    assert_eq!(id["product_code"], 0x5AAC_0402u32);
    assert_eq!(id["revision"], 0x0001_0000);
    assert_eq!(id["serial"], 1);
    assert_eq!(id["name"], "saac emulated CiA 402 joint");
    assert!(v["eds_checked"].as_u64().unwrap() >= 40, "{}", v["eds_checked"]);
    assert_eq!(v["eds_mismatched"], serde_json::json!([]), "EDS against SDO");
    assert_eq!(v["missing_abort"], 0x0602_0000, "object does not exist");
    // The F/T node by SDO: CiA 404, TPDO1 at 0x190 with Fx, Fy (24 bits), status, count.
    let ft = &v["sensor"];
    assert_eq!(ft["device_type"], 0x0194);
    assert_eq!(ft["product_code"], 0x5AAC_0404u32);
    assert_eq!(ft["tpdo1_cob_id"], 0x190);
    assert_eq!(
        ft["tpdo1_map"],
        serde_json::json!([0x2100_0118u32, 0x2100_0218u32, 0x2101_0008u32, 0x2102_0008u32])
    );
    // The PDO mapping canopen read back by SDO.
    assert_eq!(v["rpdo1"], serde_json::json!([["0x6040", 16], ["0x607a", 32]]));
    assert_eq!(v["tpdo1"], serde_json::json!([["0x6041", 16], ["0x6064", 32]]));
    assert_eq!(v["supported_modes"].as_u64().unwrap() & 0x80, 0x80);
    assert_eq!(v["op_mode"], "CYCLIC SYNCHRONOUS POSITION");
    assert_eq!(v["states"][1], "OPERATION ENABLED", "{}", v["states"]);
    assert_eq!(v["final_state"], "OPERATION ENABLED");

    // Every SYNC (no data) answered: one TPDO each, and about 2.2 s of them at 200 Hz.
    let records = v["records"].as_array().unwrap();
    let syncs = held["syncs"].as_u64().unwrap();
    assert_eq!(records.len() as u64, syncs, "a TPDO for every SYNC");
    assert!(syncs >= 300, "only {syncs} SYNCs in 2.2 s at 200 Hz");

    // The drive follows: once enabled, the position never goes down on the way up, ends at
    // the final target, and is never behind the target by more than a few periods' steps.
    let enabled: Vec<(f64, i64)> = records
        .iter()
        .filter(|r| r[1].as_u64().unwrap() & 0x6F == 0x27)
        .map(|r| (r[0].as_f64().unwrap(), r[2].as_i64().unwrap()))
        .collect();
    assert!(
        enabled.len() as u64 >= syncs / 2,
        "{} enabled of {syncs}",
        enabled.len()
    );
    assert!(
        enabled.windows(2).all(|w| w[1].1 >= w[0].1),
        "the position went back on a rising target"
    );
    let (start, last) = (v["start"].as_i64().unwrap(), v["final_target"].as_i64().unwrap());
    assert_eq!(last - start, 20_000, "the move");
    let final_pos = v["final_position"].as_i64().unwrap();
    assert!(
        (final_pos - last).abs() <= 1,
        "ends at {final_pos}, target {last}"
    );
    let sent: Vec<(f64, i64)> = v["sent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s[0].as_f64().unwrap(), s[1].as_i64().unwrap()))
        .collect();
    // The target sent up to each record: the drive may lag it by the RPDO's own period and
    // one SYNC (the RPDO acts at the next SYNC), and python's and the host's stalls (8.5 steps seen
    // here on an idle machine): 40 is loose, the monotone rise and the end are the sharp checks.
    let step = 20_000.0 * std::f64::consts::PI / (2.0 * 360.0);
    let mut worst = 0i64;
    for (t, pos) in &enabled {
        let target = sent
            .iter()
            .take_while(|(ts, _)| ts <= t)
            .last()
            .map_or(start, |s| s.1);
        worst = worst.max(target - pos);
        assert!(
            (target - pos) as f64 <= 40.0 * step + 1.0,
            "at {t}: position {pos}, target {target}"
        );
        assert!(*pos <= last + 1, "past the target: {pos}");
    }
    eprintln!(
        "canopen: {} SYNCs answered, {} enabled; worst lag behind the target {worst} counts (a period's step is {step:.0})",
        syncs,
        enabled.len()
    );
}

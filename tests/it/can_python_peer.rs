//! An independent peer: python-can's socketcand client (PyPI python-can) connects to
//! `saac emulate`, enables the CiA 402 drives, sends SYNC and RPDOs and receives TPDOs;
//! cantools encodes and decodes them with
//! profiles/aubo-i5.dbc (tests/python/can_peer.py). What it decoded must be what the
//! emulator holds (printed by `--once` when the client leaves). Ignored where the
//! packages were missing when it was built (build.rs), except on CI (.ci/run installs
//! them), where a missing one fails it.

use std::path::Path;
use std::process::Command;

use crate::common_emulate;

use common_emulate::{json, Once};

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
#[cfg_attr(
    not(saac_peer_python_can),
    ignore = "needs python3 with can and cantools (pip install python-can cantools); then touch build.rs"
)]
fn python_can_and_cantools_read_what_the_emulator_holds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let emu = Once::start(&root.join("profiles/aubo-i5-emulated.toml"));
    let port = emu.port.as_str();

    let peer = Command::new("python3")
        .arg(root.join("tests/python/can_peer.py"))
        .args(["--host", "127.0.0.1", "--port", port, "--dbc"])
        .arg(root.join("profiles/aubo-i5.dbc"))
        .output()
        .unwrap();
    let peer_out = String::from_utf8_lossy(&peer.stdout).to_string();
    assert!(
        peer.status.success(),
        "can_peer.py failed: {peer_out}{}",
        String::from_utf8_lossy(&peer.stderr)
    );

    // The emulator exits once the client has gone; bounded wait.
    let held = emu.held();
    let seen = json(peer_out.trim());

    // Three to enable the drives (state, shutdown, enable), 60 to move and settle.
    assert_eq!(held["syncs"], 63, "63 SYNCs answered");
    assert_eq!(held["counter"], seen["counter"]);
    for (what, tol) in [("joints_rad", 1e-12), ("wrench", 1e-9)] {
        let (h, s) = (floats(&held[what]), floats(&seen[what]));
        assert_eq!(h.len(), 6);
        for (i, (a, b)) in h.iter().zip(&s).enumerate() {
            assert!((a - b).abs() <= tol, "{what}[{i}]: emulator {a}, cantools {b}");
        }
    }
}

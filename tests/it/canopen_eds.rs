//! The shipped EDS (`profiles/cia402-joint.eds`) is the emulated drive's dictionary as
//! `eds::write` gives it. `SAAC_WRITE_EDS=1 cargo test --test it canopen_eds::` writes it anew
//! after a change to `src/canopen/drive_od.rs`; python `canopen` reads the same file in
//! tests/it/canopen_python_peer.rs and checks it against the drive by SDO.

use std::path::Path;

use saac_console::canopen::drive_od::{eds_text, EDS_PATH};

#[test]
fn the_shipped_eds_is_the_drive_s_dictionary() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(EDS_PATH);
    let want = eds_text();
    if std::env::var("SAAC_WRITE_EDS").is_ok_and(|v| v == "1") {
        std::fs::write(&path, &want).unwrap();
    }
    let got = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        got == want,
        "{EDS_PATH} is not the drive's dictionary: SAAC_WRITE_EDS=1 cargo test --test it canopen_eds:: writes it"
    );
    // What a CANopen tool needs of a CiA 402 CSP drive, in the file itself.
    for line in [
        "[1000]\nParameterName=Device type\nObjectType=0x7\nDataType=0x0007\nAccessType=const\nDefaultValue=0x00020192",
        "[1600sub1]\nParameterName=Mapping entry 1\nObjectType=0x7\nDataType=0x0007\nAccessType=rw\nDefaultValue=0x60400010",
        "[1A00sub2]\nParameterName=Mapping entry 2\nObjectType=0x7\nDataType=0x0007\nAccessType=rw\nDefaultValue=0x60640020",
        "[1800sub1]\nParameterName=COB-ID used by PDO\nObjectType=0x7\nDataType=0x0007\nAccessType=rw\nDefaultValue=$NODEID+0x180",
        "[6502]\nParameterName=Supported drive modes\nObjectType=0x7\nDataType=0x0007\nAccessType=ro\nDefaultValue=0x00000080",
    ] {
        assert!(got.contains(line), "no {line:?}");
    }
}

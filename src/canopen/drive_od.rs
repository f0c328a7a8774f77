//! The object dictionary of the emulated CiA 402 joint drive: the CiA 301 communication
//! objects and the CiA 402 objects of cyclic synchronous position. `profiles/cia402-joint.eds`
//! is this dictionary written out (`eds::write`; a test keeps the two the same).

use super::eds::{self, Sheet};
use super::od::{Access, DataType, Dictionary, ObjectKind, SubDef};
use super::pdo::{Mapped, RPDO_COMM, RPDO_MAP, TPDO_COMM, TPDO_MAP};

/// CiA 402 drive profile (0x192), servo drive (type 0x02 in bits 16–23).
pub const DEVICE_TYPE: u32 = 0x0002_0192;
/// No CiA vendor id is claimed: the emulator is nobody's product.
pub const VENDOR_ID: u32 = 0x0000_0000;
pub const PRODUCT_CODE: u32 = 0x5AAC_0402;
pub const REVISION: u32 = 0x0001_0000;
/// 0x6502 bit 7: cyclic synchronous position.
pub const SUPPORTS_CSP: u32 = 1 << 7;
/// 0x6060 value of cyclic synchronous position.
pub const MODE_CSP: i8 = 8;

/// The data sheet's defaults; a run gives the drive the profile's.
pub const EDS_HEARTBEAT_MS: u16 = 100;
pub const EDS_STEP_LIMIT: u32 = 100_000;
/// Where the shipped data sheet is, from the crate's root.
pub const EDS_PATH: &str = "profiles/cia402-joint.eds";
/// Entries whose value is the node id plus a constant.
const NODE_RELATIVE: [(u16, u8); 4] = [(0x1014, 0), (0x1018, 4), (0x1400, 1), (0x1800, 1)];

/// The EDS of the drive (`profiles/cia402-joint.eds`).
pub fn eds_text() -> String {
    let node = 1;
    let sheet = Sheet {
        file_name: "cia402-joint.eds",
        description: "saac-console emulated AUBO-i5 joint drive, CiA 402 cyclic synchronous position",
        vendor_name: "saac-console (emulated, no CiA vendor id)",
        vendor_number: VENDOR_ID,
        product_name: "saac emulated CiA 402 joint",
        product_number: PRODUCT_CODE,
        revision: REVISION,
        node,
        node_relative: &NODE_RELATIVE,
        rpdos: 1,
        tpdos: 1,
    };
    eds::write(&sheet, &dictionary(node, EDS_HEARTBEAT_MS, EDS_STEP_LIMIT))
}

/// The one RPDO: controlword and target position.
pub const RPDO1: [Mapped; 2] = [Mapped::new(0x6040, 0, 16), Mapped::new(0x607A, 0, 32)];
/// The one TPDO: statusword and position actual value.
pub const TPDO1: [Mapped; 2] = [Mapped::new(0x6041, 0, 16), Mapped::new(0x6064, 0, 32)];

fn sub(sub: u8, name: &'static str, data_type: DataType, access: Access, value: i64) -> SubDef {
    SubDef::new(sub, name, data_type, access, value)
}

fn mapping(index: u16, name: &'static str, items: &[Mapped], od: &mut Dictionary) {
    const NAMES: [&str; 8] = [
        "Mapping entry 1",
        "Mapping entry 2",
        "Mapping entry 3",
        "Mapping entry 4",
        "Mapping entry 5",
        "Mapping entry 6",
        "Mapping entry 7",
        "Mapping entry 8",
    ];
    let subs: Vec<SubDef> = NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let v = items.get(i).map_or(0, |m| i64::from(m.entry()));
            sub(i as u8 + 1, n, DataType::U32, Access::ReadWrite, v)
        })
        .collect();
    od.record(index, name, ObjectKind::Record, Access::ReadWrite, &subs);
    // Sub 0 is the number mapped, not the highest subindex.
    od.set(index, 0, items.len() as i64);
}

/// The dictionary of the drive at `node`, producing heartbeats every `heartbeat_ms`; a
/// target more than `step_limit` counts from the last one (or from the position, when
/// enabling) is a fault.
pub fn dictionary(node: u8, heartbeat_ms: u16, step_limit: u32) -> Dictionary {
    let mut od = Dictionary::default();
    communication_objects(&mut od, node, heartbeat_ms);
    pdo_objects(&mut od, node);
    drive_objects(&mut od, step_limit);
    od
}

/// CiA 301's communication objects: identity, SYNC, EMCY, heartbeats.
fn communication_objects(od: &mut Dictionary, node: u8, heartbeat_ms: u16) {
    use Access::*;
    use DataType::*;
    od.var(0x1000, "Device type", U32, Const, i64::from(DEVICE_TYPE), false);
    od.var(0x1001, "Error register", U8, ReadOnly, 0, true);
    od.var(0x1005, "COB-ID SYNC", U32, ReadWrite, 0x80, false);
    od.var(0x1006, "Communication cycle period", U32, ReadWrite, 0, false);
    od.var(
        0x1014,
        "COB-ID EMCY",
        U32,
        ReadWrite,
        0x80 + i64::from(node),
        false,
    );
    od.string(0x1008, "Manufacturer device name", "saac emulated CiA 402 joint");
    od.record(
        0x1016,
        "Consumer heartbeat time",
        ObjectKind::Array,
        ReadOnly,
        &[sub(1, "Consumer heartbeat time 1", U32, ReadWrite, 0)],
    );
    od.var(
        0x1017,
        "Producer heartbeat time",
        U16,
        ReadWrite,
        i64::from(heartbeat_ms),
        false,
    );
    od.identity(VENDOR_ID, PRODUCT_CODE, REVISION, u32::from(node));
    od.var(
        0x1019,
        "Synchronous counter overflow value",
        U8,
        ReadWrite,
        0,
        false,
    );
}

/// RPDO1 and TPDO1: their COB-IDs at the node, and their mappings.
fn pdo_objects(od: &mut Dictionary, node: u8) {
    use Access::*;
    use DataType::*;
    let comm = |cob: u16| {
        [
            sub(
                1,
                "COB-ID used by PDO",
                U32,
                ReadWrite,
                i64::from(cob) + i64::from(node),
            ),
            sub(2, "Transmission type", U8, ReadWrite, 1),
        ]
    };
    od.record(
        RPDO_COMM,
        "RPDO1 communication parameter",
        ObjectKind::Record,
        ReadOnly,
        &comm(0x200),
    );
    mapping(RPDO_MAP, "RPDO1 mapping parameter", &RPDO1, od);
    od.record(
        TPDO_COMM,
        "TPDO1 communication parameter",
        ObjectKind::Record,
        ReadOnly,
        &comm(0x180),
    );
    mapping(TPDO_MAP, "TPDO1 mapping parameter", &TPDO1, od);
}

/// CiA 402's drive objects, and the step guard (manufacturer-specific).
fn drive_objects(od: &mut Dictionary, step_limit: u32) {
    use Access::*;
    use DataType::*;
    od.var(0x603F, "Error code", U16, ReadOnly, 0, true);
    od.var(0x6040, "Controlword", U16, ReadWrite, 0, true);
    od.var(0x6041, "Statusword", U16, ReadOnly, 0, true);
    od.var(0x6060, "Modes of operation", I8, ReadWrite, 0, true);
    od.var(0x6061, "Modes of operation display", I8, ReadOnly, 0, true);
    od.var(0x6064, "Position actual value", I32, ReadOnly, 0, true);
    od.var(0x606C, "Velocity actual value", I32, ReadOnly, 0, true);
    od.var(0x607A, "Target position", I32, ReadWrite, 0, true);
    od.record(
        0x60C2,
        "Interpolation time period",
        ObjectKind::Record,
        ReadOnly,
        &[
            sub(1, "Interpolation time period value", U8, ReadWrite, 1),
            sub(2, "Interpolation time index", I8, ReadWrite, -3),
        ],
    );
    // Manufacturer-specific: the emulated servo is the simulator, so the drive guards the
    // command, not its own following error.
    od.var(
        0x2001,
        "Largest target step per SYNC",
        U32,
        ReadWrite,
        i64::from(step_limit),
        false,
    );
    od.var(
        0x6502,
        "Supported drive modes",
        U32,
        ReadOnly,
        i64::from(SUPPORTS_CSP),
        false,
    );
}

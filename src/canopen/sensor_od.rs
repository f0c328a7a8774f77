//! The object dictionary of the F/T sensor node on the cell's bus: CiA 301 identity and
//! the mapping of its three TPDOs (Fx Fy | Fz Tx | Ty Tz, each with the status and the SYNC
//! count), so that a tool or the console can read by SDO what the frames carry. The
//! values are manufacturer objects: 0x2100.1–6 the wrench in counts (INTEGER24), 0x2101
//! the status, 0x2102 the SYNC count.

use super::od::{Access, DataType, Dictionary, ObjectKind, SubDef};
use super::pdo::{Mapped, TPDO_COMM, TPDO_MAP};

/// CiA 404 (measuring devices, 0x194).
pub const DEVICE_TYPE: u32 = 0x0000_0194;
pub const PRODUCT_CODE: u32 = 0x5AAC_0404;
pub const WRENCH: u16 = 0x2100;
pub const STATUS: u16 = 0x2101;
pub const SYNC_COUNT: u16 = 0x2102;

/// The three TPDOs' mappings, as the frames lay them out (little-endian).
pub fn tpdos() -> [[Mapped; 4]; 3] {
    let w = |sub: u8| Mapped::new(WRENCH, sub, 24);
    let tail = [Mapped::new(STATUS, 0, 8), Mapped::new(SYNC_COUNT, 0, 8)];
    [
        [w(1), w(2), tail[0], tail[1]],
        [w(3), w(4), tail[0], tail[1]],
        [w(5), w(6), tail[0], tail[1]],
    ]
}

fn sub(sub: u8, name: &'static str, data_type: DataType, access: Access, value: i64, pdo: bool) -> SubDef {
    let d = SubDef::new(sub, name, data_type, access, value);
    if pdo {
        d.mappable()
    } else {
        d
    }
}

/// The sensor at `node`, its TPDOs at `bases[k]` + node.
pub fn dictionary(node: u8, heartbeat_ms: u16, bases: [u16; 3]) -> Dictionary {
    use Access::*;
    use DataType::*;
    let mut od = Dictionary::default();
    od.var(0x1000, "Device type", U32, Const, i64::from(DEVICE_TYPE), false);
    od.var(0x1001, "Error register", U8, ReadOnly, 0, true);
    od.string(0x1008, "Manufacturer device name", "saac emulated F/T sensor");
    od.var(
        0x1017,
        "Producer heartbeat time",
        U16,
        ReadOnly,
        i64::from(heartbeat_ms),
        false,
    );
    od.identity(0, PRODUCT_CODE, 0x0001_0000, u32::from(node));
    const MAP_NAMES: [&str; 4] = [
        "Mapping entry 1",
        "Mapping entry 2",
        "Mapping entry 3",
        "Mapping entry 4",
    ];
    for (k, (m, base)) in tpdos().iter().zip(bases).enumerate() {
        let k16 = k as u16;
        od.record(
            TPDO_COMM + k16,
            "TPDO communication parameter",
            ObjectKind::Record,
            ReadOnly,
            &[
                sub(
                    1,
                    "COB-ID used by PDO",
                    U32,
                    ReadOnly,
                    i64::from(base) + i64::from(node),
                    false,
                ),
                sub(2, "Transmission type", U8, ReadOnly, 1, false),
            ],
        );
        let subs: Vec<SubDef> = m
            .iter()
            .zip(MAP_NAMES)
            .enumerate()
            .map(|(i, (e, n))| sub(i as u8 + 1, n, U32, ReadOnly, i64::from(e.entry()), false))
            .collect();
        od.record(
            TPDO_MAP + k16,
            "TPDO mapping parameter",
            ObjectKind::Record,
            ReadOnly,
            &subs,
        );
    }
    let names = ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"];
    let wrench: Vec<SubDef> = names
        .iter()
        .enumerate()
        .map(|(i, n)| sub(i as u8 + 1, n, I24, ReadOnly, 0, true))
        .collect();
    od.record(WRENCH, "Wrench, counts", ObjectKind::Array, ReadOnly, &wrench);
    od.var(STATUS, "Status", U8, ReadOnly, 0, true);
    od.var(SYNC_COUNT, "SYNC count", U8, ReadOnly, 0, true);
    od
}

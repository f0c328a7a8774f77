//! An electronic data sheet (CiA 306, EDS 4.0) written from a node's dictionary, so that
//! CANopen tools (python `canopen`, CANopen configurators) know the node. Values that
//! depend on the node id are written `$NODEID+…`, as CiA 306 allows.

use std::fmt::Write;

use super::od::{DataType, Dictionary, Entry, ObjectKind};

/// Who the data sheet is of.
pub struct Sheet<'a> {
    pub file_name: &'a str,
    pub description: &'a str,
    pub vendor_name: &'a str,
    pub vendor_number: u32,
    pub product_name: &'a str,
    pub product_number: u32,
    pub revision: u32,
    /// The node the dictionary was built for, and the entries whose value is it plus a
    /// constant.
    pub node: u8,
    pub node_relative: &'a [(u16, u8)],
    pub rpdos: u8,
    pub tpdos: u8,
}

const MANDATORY: [u16; 3] = [0x1000, 0x1001, 0x1018];

fn value(e: &Entry, relative: bool, node: u8) -> String {
    let raw = {
        let mut b = [0u8; 8];
        let n = e.value.len().min(8);
        b[..n].copy_from_slice(&e.value[..n]);
        u64::from_le_bytes(b)
    };
    match e.data_type {
        DataType::VisibleString => String::from_utf8_lossy(&e.value).into_owned(),
        _ if relative => format!("$NODEID+0x{:X}", raw.saturating_sub(u64::from(node))),
        DataType::I8 => (e.value[0] as i8).to_string(),
        DataType::I16 => i16::from_le_bytes([e.value[0], e.value[1]]).to_string(),
        DataType::I24 => {
            ((i32::from_le_bytes([e.value[0], e.value[1], e.value[2], 0]) << 8) >> 8).to_string()
        }
        DataType::I32 => i32::from_le_bytes([e.value[0], e.value[1], e.value[2], e.value[3]]).to_string(),
        DataType::U8 => raw.to_string(),
        DataType::U16 | DataType::U32 => format!("0x{raw:0width$X}", width = e.value.len() * 2),
    }
}

fn entry(out: &mut String, section: &str, e: &Entry, relative: bool, node: u8) {
    let _ = writeln!(out, "[{section}]");
    let _ = writeln!(out, "ParameterName={}", e.name);
    let _ = writeln!(out, "ObjectType=0x7");
    let _ = writeln!(out, "DataType=0x{:04X}", e.data_type.code());
    let _ = writeln!(out, "AccessType={}", e.access.eds());
    let _ = writeln!(out, "DefaultValue={}", value(e, relative, node));
    let _ = writeln!(out, "PDOMapping={}", u8::from(e.pdo));
    let _ = writeln!(out);
}

fn list(out: &mut String, section: &str, items: &[u16]) {
    let _ = writeln!(out, "[{section}]");
    let _ = writeln!(out, "SupportedObjects={}", items.len());
    for (i, x) in items.iter().enumerate() {
        let _ = writeln!(out, "{}=0x{x:04X}", i + 1);
    }
    let _ = writeln!(out);
}

/// The EDS text of `od`.
pub fn write(s: &Sheet, od: &Dictionary) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "; {}\n; Written by saac-console from the emulated drive's object dictionary\n\
         ; (src/canopen/drive_od.rs); tests/it/canopen_eds.rs keeps the two the same.\n\n",
        s.description
    );
    let _ = write!(
        out,
        "[FileInfo]\nFileName={}\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\nDescription={}\nCreatedBy=saac-console\n\n",
        s.file_name, s.description
    );
    let _ = write!(
        out,
        "[DeviceInfo]\nVendorName={}\nVendorNumber=0x{:08X}\nProductName={}\nProductNumber=0x{:08X}\n\
         RevisionNumber=0x{:08X}\nBaudRate_10=0\nBaudRate_20=0\nBaudRate_50=0\nBaudRate_125=0\n\
         BaudRate_250=0\nBaudRate_500=0\nBaudRate_800=0\nBaudRate_1000=1\nSimpleBootUpMaster=0\n\
         SimpleBootUpSlave=1\nGranularity=8\nDynamicChannelsSupported=0\nGroupMessaging=0\n\
         NrOfRXPDO={}\nNrOfTXPDO={}\nLSS_Supported=0\n\n",
        s.vendor_name, s.vendor_number, s.product_name, s.product_number, s.revision, s.rpdos, s.tpdos
    );
    let _ = write!(out, "[DummyUsage]\nDummy0001=0\nDummy0002=0\nDummy0003=0\nDummy0004=0\nDummy0005=0\nDummy0006=0\nDummy0007=0\n\n");
    let indexes: Vec<u16> = od.objects().map(|(i, _)| i).collect();
    let optional: Vec<u16> = indexes
        .iter()
        .copied()
        .filter(|i| (!MANDATORY.contains(i) && *i < 0x2000) || *i >= 0x6000)
        .collect();
    let manufacturer: Vec<u16> = indexes
        .iter()
        .copied()
        .filter(|i| (0x2000..0x6000).contains(i))
        .collect();
    list(&mut out, "MandatoryObjects", &MANDATORY);
    list(&mut out, "OptionalObjects", &optional);
    list(&mut out, "ManufacturerObjects", &manufacturer);
    for (index, obj) in od.objects() {
        let rel = |sub: u8| s.node_relative.contains(&(index, sub));
        match obj.kind {
            ObjectKind::Var => {
                if let Some((_, e)) = od.subs(index).next() {
                    entry(&mut out, &format!("{index:04X}"), e, rel(0), s.node);
                }
            }
            ObjectKind::Array | ObjectKind::Record => {
                let subs: Vec<_> = od.subs(index).collect();
                let _ = write!(
                    out,
                    "[{index:04X}]\nParameterName={}\nObjectType=0x{:X}\nSubNumber={}\n\n",
                    obj.name,
                    obj.kind.code(),
                    subs.len()
                );
                for (sub, e) in subs {
                    entry(&mut out, &format!("{index:04X}sub{sub:X}"), e, rel(sub), s.node);
                }
            }
        }
    }
    out
}

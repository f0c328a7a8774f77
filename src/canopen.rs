//! CANopen (CiA 301) and the CiA 402 drive profile: the object dictionary a node serves,
//! the SDO protocol that reads and writes it, PDOs by their mapping objects, NMT, the
//! CiA 402 state machine, and the emulated joint drive built from them. Pure: CAN ids and
//! data bytes in, frames out; no I/O, and nothing from the rest of the crate.

pub mod drive;
pub mod drive_od;
pub mod eds;
pub mod nmt;
pub mod od;
pub mod pdo;
pub mod sdo;
pub mod sdo_server;
pub mod sensor_od;
// The CiA 402 states are the drive faults' vocabulary, in the core with them.
pub use saac_core::state402;

/// A frame a node sends: an 11-bit id and up to 8 data bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Frame {
    pub id: u16,
    pub len: u8,
    pub data: [u8; 8],
}

impl Frame {
    pub fn new(id: u16, data: &[u8]) -> Frame {
        let len = data.len().min(8);
        let mut d = [0u8; 8];
        d[..len].copy_from_slice(&data[..len]);
        Frame {
            id,
            len: len as u8,
            data: d,
        }
    }

    pub fn data(&self) -> &[u8] {
        &self.data[..usize::from(self.len)]
    }
}

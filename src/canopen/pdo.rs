//! PDOs by their mapping objects (CiA 301 §7.4.7): a mapping entry is
//! `index << 16 | subindex << 8 | bits`, and a PDO's data is the mapped values, in order,
//! little-endian. Communication parameters: sub 1 the COB-ID (bit 31: not valid), sub 2 the
//! transmission type (1–240: every that many SYNCs). Pure, over a node's dictionary.

use super::od::Dictionary;

pub const RPDO_COMM: u16 = 0x1400;
pub const RPDO_MAP: u16 = 0x1600;
pub const TPDO_COMM: u16 = 0x1800;
pub const TPDO_MAP: u16 = 0x1A00;
/// COB-ID bit 31: the PDO does not exist / is not valid.
pub const NOT_VALID: u32 = 1 << 31;

/// One mapped object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mapped {
    pub index: u16,
    pub sub: u8,
    pub bits: u8,
}

impl Mapped {
    pub const fn new(index: u16, sub: u8, bits: u8) -> Mapped {
        Mapped { index, sub, bits }
    }

    pub fn entry(self) -> u32 {
        (u32::from(self.index) << 16) | (u32::from(self.sub) << 8) | u32::from(self.bits)
    }

    pub fn of_entry(e: u32) -> Mapped {
        Mapped {
            index: (e >> 16) as u16,
            sub: (e >> 8) as u8,
            bits: e as u8,
        }
    }
}

/// Up to 8 objects of a PDO's mapping, as its mapping object holds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Mapping {
    len: usize,
    items: [Option<Mapped>; 8],
}

impl Mapping {
    pub fn of(items: &[Mapped]) -> Mapping {
        let mut m = Mapping::default();
        for (slot, i) in m.items.iter_mut().zip(items) {
            *slot = Some(*i);
        }
        m.len = items.len().min(8);
        m
    }

    pub fn items(&self) -> impl Iterator<Item = Mapped> + '_ {
        self.items[..self.len].iter().flatten().copied()
    }

    /// Bytes of the PDO; `None` if an item is not whole bytes or it exceeds 8 bytes.
    pub fn bytes(&self) -> Option<usize> {
        let mut n = 0usize;
        for m in self.items() {
            if m.bits % 8 != 0 || m.bits == 0 {
                return None;
            }
            n += usize::from(m.bits / 8);
        }
        (n <= 8).then_some(n)
    }

    /// The mapping that mapping object `map_index` holds now.
    pub fn read(od: &Dictionary, map_index: u16) -> Mapping {
        let n = od.u32(map_index, 0).unwrap_or(0).min(8) as u8;
        let items: Vec<Mapped> = (1..=n)
            .filter_map(|s| od.u32(map_index, s))
            .map(Mapped::of_entry)
            .collect();
        Mapping::of(&items)
    }
}

/// A PDO's communication parameters as its object holds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Comm {
    pub cob_id: u16,
    pub valid: bool,
    pub transmission: u8,
}

impl Comm {
    pub fn read(od: &Dictionary, comm_index: u16) -> Option<Comm> {
        let raw = od.u32(comm_index, 1)?;
        Some(Comm {
            cob_id: (raw & 0x7FF) as u16,
            valid: raw & NOT_VALID == 0,
            transmission: od.u32(comm_index, 2)? as u8,
        })
    }

    /// Sent (TPDO) or applied (RPDO) at SYNC number `syncs` (counting from 1).
    pub fn on_sync(&self, syncs: u64) -> bool {
        match self.transmission {
            0 => true,
            n @ 1..=240 => syncs % u64::from(n) == 0,
            _ => false,
        }
    }
}

/// The data of a TPDO from the dictionary's values; `None` for a mapping that does not
/// pack (a missing object, or more than 8 bytes).
pub fn pack(od: &Dictionary, m: &Mapping) -> Option<([u8; 8], usize)> {
    let mut d = [0u8; 8];
    let mut at = 0usize;
    for item in m.items() {
        let n = usize::from(item.bits / 8);
        let v = &od.get(item.index, item.sub)?.value;
        if v.len() != n || at + n > 8 {
            return None;
        }
        d[at..at + n].copy_from_slice(v);
        at += n;
    }
    Some((d, at))
}

/// Write an RPDO's data into the dictionary; false (and nothing written) if its length
/// is not the mapping's.
pub fn unpack(od: &mut Dictionary, m: &Mapping, data: &[u8]) -> bool {
    if m.bytes() != Some(data.len()) {
        return false;
    }
    let mut at = 0usize;
    for item in m.items() {
        let n = usize::from(item.bits / 8);
        if !od.set_bytes(item.index, item.sub, &data[at..at + n]) {
            return false;
        }
        at += n;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canopen::od::{Access, DataType};

    #[test]
    fn a_mapping_entry_packs_index_sub_and_bits() {
        // CiA 301's own example form: 0x6041 sub 0, 16 bits → 0x60410010.
        assert_eq!(Mapped::new(0x6041, 0, 16).entry(), 0x6041_0010);
        assert_eq!(Mapped::of_entry(0x607A_0020), Mapped::new(0x607A, 0, 32));
    }

    #[test]
    fn statusword_and_position_pack_little_endian_and_a_short_rpdo_is_refused() {
        let mut od = Dictionary::default();
        od.var(
            0x6041,
            "Statusword",
            DataType::U16,
            Access::ReadOnly,
            0x1237,
            true,
        );
        od.var(
            0x6064,
            "Position actual value",
            DataType::I32,
            Access::ReadOnly,
            -2,
            true,
        );
        let m = Mapping::of(&[Mapped::new(0x6041, 0, 16), Mapped::new(0x6064, 0, 32)]);
        let (d, n) = pack(&od, &m).unwrap();
        assert_eq!(&d[..n], &[0x37, 0x12, 0xFE, 0xFF, 0xFF, 0xFF]);
        od.var(0x6040, "Controlword", DataType::U16, Access::ReadWrite, 0, true);
        od.var(
            0x607A,
            "Target position",
            DataType::I32,
            Access::ReadWrite,
            0,
            true,
        );
        let r = Mapping::of(&[Mapped::new(0x6040, 0, 16), Mapped::new(0x607A, 0, 32)]);
        assert!(!unpack(&mut od, &r, &[0x0F, 0, 1, 0, 0]));
        assert_eq!(od.u32(0x6040, 0), Some(0));
        assert!(unpack(&mut od, &r, &[0x0F, 0, 0x10, 0x27, 0, 0]));
        assert_eq!((od.u32(0x6040, 0), od.i32(0x607A, 0)), (Some(0x0F), Some(10_000)));
    }
}

//! An object dictionary: entries by (index, subindex), each with its bytes and access.

use std::collections::BTreeMap;

use super::sdo::abort;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    ReadOnly,
    WriteOnly,
    ReadWrite,
    /// Read-only and fixed for the node's life (identity, device type).
    Const,
}

impl Access {
    pub fn readable(self) -> bool {
        !matches!(self, Access::WriteOnly)
    }
    pub fn writable(self) -> bool {
        matches!(self, Access::WriteOnly | Access::ReadWrite)
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub access: Access,
    /// Little-endian, as on the wire; its length is the object's size.
    pub value: Vec<u8>,
}

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Dictionary {
    entries: BTreeMap<(u16, u8), Entry>,
}

impl Dictionary {
    pub fn insert(&mut self, index: u16, sub: u8, access: Access, value: &[u8]) {
        self.entries.insert(
            (index, sub),
            Entry {
                access,
                value: value.to_vec(),
            },
        );
    }

    pub fn get(&self, index: u16, sub: u8) -> Option<&Entry> {
        self.entries.get(&(index, sub))
    }

    /// The bytes of a readable entry, or the SDO abort code that says why not.
    pub fn read(&self, index: u16, sub: u8) -> Result<&[u8], u32> {
        let e = self.lookup(index, sub)?;
        if e.access.readable() {
            Ok(&e.value)
        } else {
            Err(abort::WRITE_ONLY)
        }
    }

    /// Write a writable entry of exactly its size, or the abort code that says why not.
    pub fn write(&mut self, index: u16, sub: u8, value: &[u8]) -> Result<(), u32> {
        let e = self.lookup(index, sub)?;
        if !e.access.writable() {
            return Err(abort::READ_ONLY);
        }
        if value.len() != e.value.len() {
            return Err(if value.len() > e.value.len() {
                abort::TOO_LONG
            } else {
                abort::TOO_SHORT
            });
        }
        if let Some(e) = self.entries.get_mut(&(index, sub)) {
            e.value.copy_from_slice(value);
        }
        Ok(())
    }

    fn lookup(&self, index: u16, sub: u8) -> Result<&Entry, u32> {
        match self.entries.get(&(index, sub)) {
            Some(e) => Ok(e),
            None if self.entries.range((index, 0)..=(index, u8::MAX)).next().is_some() => {
                Err(abort::NO_SUBINDEX)
            }
            None => Err(abort::NO_OBJECT),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_object_a_missing_subindex_read_only_and_a_wrong_size_each_have_their_code() {
        let mut d = Dictionary::default();
        d.insert(0x1000, 0, Access::Const, &0x0002_0192u32.to_le_bytes());
        d.insert(0x6060, 0, Access::ReadWrite, &[0]);
        assert_eq!(d.read(0x1000, 0), Ok(&[0x92, 0x01, 0x02, 0x00][..]));
        assert_eq!(d.read(0x2000, 0), Err(0x0602_0000));
        assert_eq!(d.read(0x1000, 1), Err(0x0609_0011));
        assert_eq!(d.write(0x1000, 0, &[0; 4]), Err(0x0601_0002));
        assert_eq!(d.write(0x6060, 0, &[8, 0]), Err(0x0607_0012));
        assert_eq!(d.write(0x6060, 0, &[8]), Ok(()));
        assert_eq!(d.read(0x6060, 0), Ok(&[8][..]));
    }
}

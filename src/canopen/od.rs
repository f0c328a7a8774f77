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

impl Access {
    /// The EDS `AccessType` (CiA 306).
    pub fn eds(self) -> &'static str {
        match self {
            Access::ReadOnly => "ro",
            Access::WriteOnly => "wo",
            Access::ReadWrite => "rw",
            Access::Const => "const",
        }
    }
}

/// The CiA 301 basic data types this project's nodes use, with their codes (table 44).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    I8,
    I16,
    I24,
    I32,
    U8,
    U16,
    U32,
    VisibleString,
}

impl DataType {
    pub fn code(self) -> u16 {
        match self {
            DataType::I8 => 0x0002,
            DataType::I16 => 0x0003,
            DataType::I24 => 0x0010,
            DataType::I32 => 0x0004,
            DataType::U8 => 0x0005,
            DataType::U16 => 0x0006,
            DataType::U32 => 0x0007,
            DataType::VisibleString => 0x0009,
        }
    }

    /// Bytes of a value (a string: none fixed).
    pub fn size(self) -> Option<usize> {
        match self {
            DataType::I8 | DataType::U8 => Some(1),
            DataType::I16 | DataType::U16 => Some(2),
            DataType::I24 => Some(3),
            DataType::I32 | DataType::U32 => Some(4),
            DataType::VisibleString => None,
        }
    }

    fn of_len(len: usize) -> DataType {
        match len {
            1 => DataType::U8,
            2 => DataType::U16,
            4 => DataType::U32,
            _ => DataType::VisibleString,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub access: Access,
    /// Little-endian, as on the wire; its length is the object's size.
    pub value: Vec<u8>,
    pub data_type: DataType,
    pub name: &'static str,
    /// May be mapped into a PDO.
    pub pdo: bool,
}

/// One subindex of a record or array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SubDef {
    pub sub: u8,
    pub name: &'static str,
    pub data_type: DataType,
    pub access: Access,
    pub value: i64,
    pub pdo: bool,
}

impl SubDef {
    /// A subindex that is not PDO-mappable.
    pub fn new(sub: u8, name: &'static str, data_type: DataType, access: Access, value: i64) -> SubDef {
        SubDef {
            sub,
            name,
            data_type,
            access,
            value,
            pdo: false,
        }
    }

    /// The same, mappable into a PDO.
    pub fn mappable(self) -> SubDef {
        SubDef { pdo: true, ..self }
    }
}

/// How an index holds its entries (CiA 306 `ObjectType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectKind {
    /// One value at subindex 0 (0x7).
    Var,
    /// Subindex 0 counts the entries after it (0x8 array, 0x9 record).
    Array,
    Record,
}

impl ObjectKind {
    pub fn code(self) -> u8 {
        match self {
            ObjectKind::Var => 0x7,
            ObjectKind::Array => 0x8,
            ObjectKind::Record => 0x9,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Object {
    pub name: &'static str,
    pub kind: ObjectKind,
}

#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Dictionary {
    entries: BTreeMap<(u16, u8), Entry>,
    objects: BTreeMap<u16, Object>,
}

impl Dictionary {
    /// An entry with the type its length suggests (tests and simple nodes).
    pub fn insert(&mut self, index: u16, sub: u8, access: Access, value: &[u8]) {
        self.objects.entry(index).or_insert(Object {
            name: "",
            kind: ObjectKind::Var,
        });
        self.entries.insert(
            (index, sub),
            Entry {
                access,
                value: value.to_vec(),
                data_type: DataType::of_len(value.len()),
                name: "",
                pdo: false,
            },
        );
    }

    /// A variable at subindex 0.
    pub fn var(
        &mut self,
        index: u16,
        name: &'static str,
        t: DataType,
        access: Access,
        value: i64,
        pdo: bool,
    ) {
        self.objects.insert(
            index,
            Object {
                name,
                kind: ObjectKind::Var,
            },
        );
        self.put(index, 0, name, t, access, value, pdo);
    }

    /// A record or array: subindex 0 (the number of entries, with access `sub0`: a PDO
    /// mapping's is writable) then `subs`.
    pub fn record(
        &mut self,
        index: u16,
        name: &'static str,
        kind: ObjectKind,
        sub0: Access,
        subs: &[SubDef],
    ) {
        self.objects.insert(index, Object { name, kind });
        let highest = subs.iter().map(|s| s.sub).max().unwrap_or(0);
        self.put(
            index,
            0,
            "Highest sub-index supported",
            DataType::U8,
            sub0,
            i64::from(highest),
            false,
        );
        for s in subs {
            self.put(index, s.sub, s.name, s.data_type, s.access, s.value, s.pdo);
        }
    }

    /// The identity object 0x1018 (CiA 301): vendor, product, revision, serial number.
    pub fn identity(&mut self, vendor: u32, product: u32, revision: u32, serial: u32) {
        let sub = |sub: u8, name: &'static str, value: u32| SubDef {
            sub,
            name,
            data_type: DataType::U32,
            access: Access::ReadOnly,
            value: i64::from(value),
            pdo: false,
        };
        self.record(
            0x1018,
            "Identity object",
            ObjectKind::Record,
            Access::ReadOnly,
            &[
                sub(1, "Vendor-ID", vendor),
                sub(2, "Product code", product),
                sub(3, "Revision number", revision),
                sub(4, "Serial number", serial),
            ],
        );
    }

    /// A visible string at subindex 0.
    pub fn string(&mut self, index: u16, name: &'static str, value: &str) {
        self.objects.insert(
            index,
            Object {
                name,
                kind: ObjectKind::Var,
            },
        );
        self.entries.insert(
            (index, 0),
            Entry {
                access: Access::Const,
                value: value.as_bytes().to_vec(),
                data_type: DataType::VisibleString,
                name,
                pdo: false,
            },
        );
    }

    #[allow(clippy::too_many_arguments)]
    fn put(
        &mut self,
        index: u16,
        sub: u8,
        name: &'static str,
        t: DataType,
        access: Access,
        value: i64,
        pdo: bool,
    ) {
        let bytes = value.to_le_bytes();
        let len = t.size().unwrap_or(0);
        self.entries.insert(
            (index, sub),
            Entry {
                access,
                value: bytes[..len].to_vec(),
                data_type: t,
                name,
                pdo,
            },
        );
    }

    /// Every entry of the indexes `lo..=hi` back to its value in `defaults` (an NMT
    /// reset: communication objects 0x1000–0x1FFF, or all).
    pub fn reset_from(&mut self, defaults: &Dictionary, lo: u16, hi: u16) {
        for ((i, s), e) in defaults.entries.range((lo, 0)..=(hi, u8::MAX)) {
            self.entries.insert((*i, *s), e.clone());
        }
    }

    pub fn objects(&self) -> impl Iterator<Item = (u16, &Object)> {
        self.objects.iter().map(|(i, o)| (*i, o))
    }

    /// The entries of `index`, by subindex.
    pub fn subs(&self, index: u16) -> impl Iterator<Item = (u8, &Entry)> {
        self.entries
            .range((index, 0)..=(index, u8::MAX))
            .map(|((_, s), e)| (*s, e))
    }

    /// A value read as an unsigned number (little-endian, up to 4 bytes); `None` if absent.
    pub fn u32(&self, index: u16, sub: u8) -> Option<u32> {
        let v = &self.entries.get(&(index, sub))?.value;
        let mut b = [0u8; 4];
        let n = v.len().min(4);
        b[..n].copy_from_slice(&v[..n]);
        Some(u32::from_le_bytes(b))
    }

    /// A value read as a signed number of its own size.
    pub fn i32(&self, index: u16, sub: u8) -> Option<i32> {
        let v = &self.entries.get(&(index, sub))?.value;
        Some(match v.len() {
            1 => i32::from(v[0] as i8),
            2 => i32::from(i16::from_le_bytes([v[0], v[1]])),
            4 => i32::from_le_bytes([v[0], v[1], v[2], v[3]]),
            _ => return None,
        })
    }

    /// Set a value the node itself owns (whatever its access), cut or padded to its size;
    /// false if there is no such entry.
    pub fn set(&mut self, index: u16, sub: u8, value: i64) -> bool {
        match self.entries.get_mut(&(index, sub)) {
            Some(e) => {
                let n = e.value.len().min(8);
                e.value[..n].copy_from_slice(&value.to_le_bytes()[..n]);
                true
            }
            None => false,
        }
    }

    /// Write raw bytes of exactly the entry's size, whatever its access (a PDO's data).
    pub fn set_bytes(&mut self, index: u16, sub: u8, value: &[u8]) -> bool {
        match self.entries.get_mut(&(index, sub)) {
            Some(e) if e.value.len() == value.len() => {
                e.value.copy_from_slice(value);
                true
            }
            _ => false,
        }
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

//! Checks that the length fields inside a record fit in it, before mcap's parser trusts
//! them: it slices by them (an attachment too short for its CRC panics) and reserves
//! memory by them. Records outside chunks have no CRC of their own, so a damaged file
//! can carry any value there.

use mcap::records::op;

struct Fields<'a> {
    rest: &'a [u8],
}

impl<'a> Fields<'a> {
    fn take(&mut self, n: u64) -> Option<&'a [u8]> {
        let n = usize::try_from(n).ok()?;
        if n > self.rest.len() {
            return None;
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Some(head)
    }

    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    /// A u32 length and that many bytes (strings, schema data).
    fn bytes(&mut self) -> Option<()> {
        let n = self.u32()?;
        self.take(u64::from(n)).map(|_| ())
    }

    /// A string map: a u32 byte length, then key/value strings filling it exactly.
    fn string_map(&mut self) -> Option<()> {
        let n = self.u32()?;
        let mut inner = Fields {
            rest: self.take(u64::from(n))?,
        };
        while !inner.rest.is_empty() {
            inner.bytes()?;
            inner.bytes()?;
        }
        Some(())
    }
}

impl Fields<'_> {
    fn schema(&mut self) -> Option<()> {
        self.take(2)?; // id
        self.bytes()?; // name
        self.bytes()?; // encoding
        self.bytes() // data
    }

    fn channel(&mut self) -> Option<()> {
        self.take(4)?; // id, schema id
        self.bytes()?; // topic
        self.bytes()?; // message encoding
        self.string_map()
    }

    fn metadata(&mut self) -> Option<()> {
        self.bytes()?; // name
        self.string_map()
    }

    fn attachment(&mut self) -> Option<()> {
        self.take(16)?; // log and create time
        self.bytes()?; // name
        self.bytes()?; // media type
        let n = self.u64()?;
        self.take(n)?;
        self.take(4).map(|_| ()) // crc
    }
}

/// Whether `body` holds the fields its `opcode` says, each within bounds. Only the
/// records the reader parses with variable-length fields are checked.
pub fn fits(opcode: u8, body: &[u8]) -> bool {
    let mut f = Fields { rest: body };
    match opcode {
        op::SCHEMA => f.schema().is_some(),
        op::CHANNEL => f.channel().is_some(),
        op::METADATA => f.metadata().is_some(),
        op::ATTACHMENT => f.attachment().is_some(),
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn string(s: &str) -> Vec<u8> {
        let mut v = (s.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(s.as_bytes());
        v
    }

    fn metadata(name: &str, key: &str, value: &str) -> Vec<u8> {
        let mut map = string(key);
        map.extend(string(value));
        let mut v = string(name);
        v.extend((map.len() as u32).to_le_bytes());
        v.extend(map);
        v
    }

    #[test]
    fn a_well_formed_metadata_record_fits() {
        assert!(fits(op::METADATA, &metadata("saac", "pace", "fast")));
    }

    #[test]
    fn lengths_past_the_end_do_not_fit() {
        let mut m = metadata("saac", "pace", "fast");
        m[0] = 200; // name length 200 in a 30-byte record
        assert!(!fits(op::METADATA, &m));
        let good = metadata("saac", "pace", "fast");
        assert!(!fits(op::METADATA, &good[..good.len() - 1]));
        // Huge lengths are refused without reserving anything.
        let mut huge = good.clone();
        huge[..4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(!fits(op::METADATA, &huge));
    }

    #[test]
    fn an_attachment_needs_room_for_its_crc() {
        let mut a = vec![0u8; 16];
        a.extend(string("p.toml"));
        a.extend(string("application/toml"));
        a.extend(3u64.to_le_bytes());
        a.extend(b"x=1");
        assert!(!fits(op::ATTACHMENT, &a));
        a.extend(0u32.to_le_bytes());
        assert!(fits(op::ATTACHMENT, &a));
    }

    #[test]
    fn other_records_are_not_checked() {
        assert!(fits(op::MESSAGE, &[]));
    }
}

//! One classic CAN 2.0A data frame: an 11-bit identifier and 0–8 data bytes. `Copy` and
//! heap-free, so that the control thread can keep, compare and log frames freely.

/// Largest 11-bit identifier.
pub const MAX_STANDARD_ID: u16 = 0x7FF;

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    #[error("CAN id {0:#x} is not an 11-bit identifier")]
    Id(u32),
    #[error("{0} data bytes: a classic CAN frame carries at most 8")]
    Length(usize),
}

/// A frame a cell sent (`rx = false`) or received, for the log's `/can/tx`, `/can/rx`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoggedFrame {
    pub rx: bool,
    pub frame: CanFrame,
    /// Monotonic time since the link connected.
    pub t_us: u64,
}

#[derive(Clone, Copy, PartialEq, Eq, Default)]
pub struct CanFrame {
    id: u16,
    len: u8,
    data: [u8; 8],
}

impl CanFrame {
    pub fn new(id: u16, data: &[u8]) -> Result<CanFrame, FrameError> {
        if id > MAX_STANDARD_ID {
            return Err(FrameError::Id(u32::from(id)));
        }
        if data.len() > 8 {
            return Err(FrameError::Length(data.len()));
        }
        let mut bytes = [0u8; 8];
        bytes[..data.len()].copy_from_slice(data);
        Ok(CanFrame {
            id,
            // At most 8: checked above.
            len: data.len() as u8,
            data: bytes,
        })
    }

    pub fn id(&self) -> u16 {
        self.id
    }

    /// The data length code (0–8).
    pub fn dlc(&self) -> usize {
        usize::from(self.len)
    }

    pub fn data(&self) -> &[u8] {
        &self.data[..self.dlc()]
    }

    /// Bits on the wire without stuff bits: SOF, 11-bit id, RTR, IDE, r0, DLC (19), the
    /// data, CRC and its delimiter (16), ACK slot and delimiter (2), EOF (7) and the
    /// interframe space (3).
    pub fn wire_bits_nominal(&self) -> u32 {
        47 + 8 * self.len as u32
    }

    /// Bits on the wire with the most stuff bits possible: one after every 4 bits of the
    /// stuffed part (SOF to the end of the CRC: 34 + 8n bits), the first stuff bit
    /// counting towards the next run.
    pub fn wire_bits_worst(&self) -> u32 {
        let stuffed = 34 + 8 * self.len as u32;
        self.wire_bits_nominal() + (stuffed - 1) / 4
    }
}

impl std::fmt::Debug for CanFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:03X}#", self.id)?;
        for b in self.data() {
            write!(f, "{b:02X}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_checked() {
        assert_eq!(CanFrame::new(0x800, &[]), Err(FrameError::Id(0x800)));
        assert_eq!(CanFrame::new(0x1, &[0; 9]), Err(FrameError::Length(9)));
        let f = CanFrame::new(0x7FF, &[1, 2, 3]).unwrap();
        assert_eq!((f.id(), f.dlc(), f.data()), (0x7FF, 3, &[1u8, 2, 3][..]));
        assert_eq!(format!("{f:?}"), "7FF#010203");
    }

    /// The textbook figures for classic frames with 11-bit ids: 47 + 8n bits nominal,
    /// 135 bits for 8 bytes worst case (e.g. Davis et al., "Controller Area Network (CAN)
    /// schedulability analysis", 2007: 8n + 47 + ⌊(34 + 8n − 1)/4⌋).
    #[test]
    fn wire_bits_match_the_textbook() {
        let eight = CanFrame::new(1, &[0; 8]).unwrap();
        assert_eq!(eight.wire_bits_nominal(), 111);
        assert_eq!(eight.wire_bits_worst(), 135);
        let empty = CanFrame::new(1, &[]).unwrap();
        assert_eq!(empty.wire_bits_nominal(), 47);
        assert_eq!(empty.wire_bits_worst(), 55);
    }
}

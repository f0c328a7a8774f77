//! The RDT (Raw Data Transfer) wire format of ATI Net F/T, Axia and OnRobot HEX sensors:
//! an 8-byte request to the sensor, a 36-byte record from it, both big-endian
//! (ATI Net F/T manual 9620-05, RDT; PyPI `NetFT` packs `!HHI` and unpacks `!IIIiiiiii`).

/// The sensor listens on this UDP port.
pub const RDT_PORT: u16 = 49152;
/// First field of every request.
pub const REQUEST_HEADER: u16 = 0x1234;
pub const REQUEST_BYTES: usize = 8;
pub const RECORD_BYTES: usize = 36;

/// What a request asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RdtCommand {
    Stop,
    /// High-speed real-time streaming: `count` records, 0 for unlimited.
    Start,
    Buffered,
    MultiUnit,
    ResetThresholdLatch,
    /// Software bias: the sensor zeroes its output at the current load.
    Bias,
    /// OnRobot HEX: the filter, and the rate.
    Filter,
    Rate,
}

impl RdtCommand {
    pub const ALL: [RdtCommand; 8] = [
        RdtCommand::Stop,
        RdtCommand::Start,
        RdtCommand::Buffered,
        RdtCommand::MultiUnit,
        RdtCommand::ResetThresholdLatch,
        RdtCommand::Bias,
        RdtCommand::Filter,
        RdtCommand::Rate,
    ];

    pub fn code(self) -> u16 {
        match self {
            RdtCommand::Stop => 0x0000,
            RdtCommand::Start => 0x0002,
            RdtCommand::Buffered => 0x0003,
            RdtCommand::MultiUnit => 0x0004,
            RdtCommand::ResetThresholdLatch => 0x0041,
            RdtCommand::Bias => 0x0042,
            RdtCommand::Filter => 0x0081,
            RdtCommand::Rate => 0x0082,
        }
    }

    pub fn from_code(code: u16) -> Option<RdtCommand> {
        RdtCommand::ALL.into_iter().find(|c| c.code() == code)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Request {
    pub command: RdtCommand,
    /// Records to send; 0 = until stopped. The emulator also reads it as the rate or the
    /// filter setting of the OnRobot commands.
    pub count: u32,
}

/// Why a datagram is not a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum BadRequest {
    #[error("a request is {REQUEST_BYTES} bytes, this one {0}")]
    Length(usize),
    #[error("a request starts with 0x1234, this one with {0:#06x}")]
    Header(u16),
    #[error("unknown command {0:#06x}")]
    Command(u16),
}

impl Request {
    pub fn encode(&self) -> [u8; REQUEST_BYTES] {
        let mut b = [0u8; REQUEST_BYTES];
        b[0..2].copy_from_slice(&REQUEST_HEADER.to_be_bytes());
        b[2..4].copy_from_slice(&self.command.code().to_be_bytes());
        // The count is a plain big-endian u32 (ROS netft_rdt_driver gets this wrong).
        b[4..8].copy_from_slice(&self.count.to_be_bytes());
        b
    }

    pub fn decode(b: &[u8]) -> Result<Request, BadRequest> {
        let b: &[u8; REQUEST_BYTES] = b.try_into().map_err(|_| BadRequest::Length(b.len()))?;
        let header = u16::from_be_bytes([b[0], b[1]]);
        if header != REQUEST_HEADER {
            return Err(BadRequest::Header(header));
        }
        let code = u16::from_be_bytes([b[2], b[3]]);
        let command = RdtCommand::from_code(code).ok_or(BadRequest::Command(code))?;
        Ok(Request {
            command,
            count: u32::from_be_bytes([b[4], b[5], b[6], b[7]]),
        })
    }
}

/// One record: the sequence numbers, the status word and the wrench in counts
/// `[Fx, Fy, Fz, Tx, Ty, Tz]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Record {
    /// Counts every record the sensor sent (wraps at 2^32).
    pub rdt_sequence: u32,
    /// The sensor's internal sample counter.
    pub ft_sequence: u32,
    /// 0 when healthy; any other value is an error the sensor reports.
    pub status: u32,
    pub counts: [i32; 6],
}

/// A datagram from the sensor's address that is not a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a record is {RECORD_BYTES} bytes, this datagram {0}")]
pub struct BadRecord(pub usize);

impl Record {
    pub fn encode(&self) -> [u8; RECORD_BYTES] {
        let mut b = [0u8; RECORD_BYTES];
        b[0..4].copy_from_slice(&self.rdt_sequence.to_be_bytes());
        b[4..8].copy_from_slice(&self.ft_sequence.to_be_bytes());
        b[8..12].copy_from_slice(&self.status.to_be_bytes());
        for (i, c) in self.counts.iter().enumerate() {
            b[12 + 4 * i..16 + 4 * i].copy_from_slice(&c.to_be_bytes());
        }
        b
    }

    pub fn decode(b: &[u8]) -> Result<Record, BadRecord> {
        let b: &[u8; RECORD_BYTES] = b.try_into().map_err(|_| BadRecord(b.len()))?;
        let u = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        let mut counts = [0i32; 6];
        for (k, c) in counts.iter_mut().enumerate() {
            *c = u(12 + 4 * k) as i32;
        }
        Ok(Record {
            rdt_sequence: u(0),
            ft_sequence: u(4),
            status: u(8),
            counts,
        })
    }
}

/// Wrench in N and N·m from counts, with the sensor's calibration.
pub fn wrench_of(counts: &[i32; 6], counts_per_n: f64, counts_per_nm: f64) -> [f64; 6] {
    let mut w = [0.0; 6];
    for (i, (o, c)) in w.iter_mut().zip(counts).enumerate() {
        *o = f64::from(*c) / if i < 3 { counts_per_n } else { counts_per_nm };
    }
    w
}

/// Counts of a wrench, rounded to the nearest count and saturated at the i32 range (a
/// sensor clips at its range; it never wraps).
pub fn counts_of(w: &[f64; 6], counts_per_n: f64, counts_per_nm: f64) -> [i32; 6] {
    let mut c = [0i32; 6];
    for (i, (o, v)) in c.iter_mut().zip(w).enumerate() {
        let x = (v * if i < 3 { counts_per_n } else { counts_per_nm }).round();
        // `as` saturates and maps NaN to 0.
        *o = x as i32;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_is_the_netft_packing() {
        // struct.pack('!HHI', 0x1234, 2, 0) and ('!HHI', 0x1234, 2, 1000), by hand.
        let start = Request {
            command: RdtCommand::Start,
            count: 0,
        };
        assert_eq!(start.encode(), [0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0]);
        let some = Request {
            command: RdtCommand::Start,
            count: 1000,
        };
        assert_eq!(some.encode(), [0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x03, 0xE8]);
        assert_eq!(Request::decode(&some.encode()), Ok(some));
        for c in RdtCommand::ALL {
            let r = Request { command: c, count: 7 };
            assert_eq!(Request::decode(&r.encode()), Ok(r));
        }
    }

    #[test]
    fn bad_requests_are_refused_with_the_reason() {
        assert_eq!(Request::decode(&[0x12, 0x34, 0, 2]), Err(BadRequest::Length(4)));
        assert_eq!(
            Request::decode(&[0x43, 0x21, 0, 2, 0, 0, 0, 0]),
            Err(BadRequest::Header(0x4321))
        );
        assert_eq!(
            Request::decode(&[0x12, 0x34, 0, 9, 0, 0, 0, 0]),
            Err(BadRequest::Command(9))
        );
    }

    #[test]
    fn a_record_is_the_netft_unpacking() {
        // struct.pack('!IIIiiiiii', 1, 2, 0, -1, 2, -300000, 4, 5, -6), by hand.
        let r = Record {
            rdt_sequence: 1,
            ft_sequence: 2,
            status: 0,
            counts: [-1, 2, -300_000, 4, 5, -6],
        };
        let b = r.encode();
        assert_eq!(&b[0..12], &[0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0]);
        assert_eq!(&b[12..16], &[0xFF, 0xFF, 0xFF, 0xFF]);
        // -300000 = 0xFFFB6C20
        assert_eq!(&b[20..24], &[0xFF, 0xFB, 0x6C, 0x20]);
        assert_eq!(Record::decode(&b), Ok(r));
        assert_eq!(Record::decode(&b[..35]), Err(BadRecord(35)));
        assert_eq!(Record::decode(&[0u8; 37]), Err(BadRecord(37)));
    }

    #[test]
    fn counts_scale_by_the_calibration() {
        // OnRobot HEX: 10,000 counts/N and 100,000 counts/N·m.
        let w = wrench_of(&[10_000, -25_000, 123_456, 100_000, 0, -50_000], 1e4, 1e5);
        assert_eq!(w, [1.0, -2.5, 12.3456, 1.0, 0.0, -0.5]);
        assert_eq!(
            counts_of(&w, 1e4, 1e5),
            [10_000, -25_000, 123_456, 100_000, 0, -50_000]
        );
        // Clipped, never wrapped; NaN is no count.
        let c = counts_of(&[1e12, -1e12, f64::NAN, 0.0, 0.0, 0.0], 1e4, 1e5);
        assert_eq!(&c[..3], &[i32::MAX, i32::MIN, 0]);
    }
}

//! SDO frames (CiA 301 §7.2.4): the 8 data bytes of a request (client → server, COB-ID
//! 0x600 + node) and of a response (server → client, 0x580 + node). Expedited transfers
//! carry up to 4 bytes in the initiate frame; segmented ones 7 bytes a segment, with a
//! toggle bit that alternates.

/// SDO abort codes (CiA 301 table 22), the ones this project gives or expects.
pub mod abort {
    pub const TOGGLE: u32 = 0x0503_0000;
    pub const TIMEOUT: u32 = 0x0504_0000;
    pub const BAD_COMMAND: u32 = 0x0504_0001;
    /// Attempt to read a write-only object.
    pub const WRITE_ONLY: u32 = 0x0601_0001;
    /// Attempt to write a read-only object.
    pub const READ_ONLY: u32 = 0x0601_0002;
    pub const NO_OBJECT: u32 = 0x0602_0000;
    /// Data type does not match: the length of the service parameter does not match.
    pub const LENGTH: u32 = 0x0607_0010;
    pub const TOO_LONG: u32 = 0x0607_0012;
    pub const TOO_SHORT: u32 = 0x0607_0013;
    pub const NO_SUBINDEX: u32 = 0x0609_0011;
    /// Value range of parameter exceeded (a mode the drive does not have).
    pub const VALUE_RANGE: u32 = 0x0609_0030;
    /// Data cannot be transferred because of the present device state.
    pub const DEVICE_STATE: u32 = 0x0800_0022;
    /// General error.
    pub const GENERAL: u32 = 0x0800_0000;
}

/// Up to 7 data bytes of a segment, or up to 4 of an expedited transfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes {
    len: u8,
    data: [u8; 7],
}

impl Bytes {
    /// At most 7 bytes (the rest are cut).
    pub fn new(b: &[u8]) -> Bytes {
        let len = b.len().min(7);
        let mut data = [0; 7];
        data[..len].copy_from_slice(&b[..len]);
        Bytes { len: len as u8, data }
    }

    pub fn as_slice(&self) -> &[u8] {
        &self.data[..usize::from(self.len)]
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// Write: expedited with its 1–4 bytes, or the start of a segmented one of `size`.
    InitiateDownload {
        index: u16,
        sub: u8,
        expedited: Option<Bytes>,
        size: Option<u32>,
    },
    DownloadSegment {
        toggle: bool,
        data: Bytes,
        last: bool,
    },
    InitiateUpload {
        index: u16,
        sub: u8,
    },
    UploadSegment {
        toggle: bool,
    },
    Abort {
        index: u16,
        sub: u8,
        code: u32,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response {
    InitiateDownload {
        index: u16,
        sub: u8,
    },
    DownloadSegment {
        toggle: bool,
    },
    /// The value in the answer (1–4 bytes), or the size of a segmented upload to come.
    InitiateUpload {
        index: u16,
        sub: u8,
        expedited: Option<Bytes>,
        size: Option<u32>,
    },
    UploadSegment {
        toggle: bool,
        data: Bytes,
        last: bool,
    },
    Abort {
        index: u16,
        sub: u8,
        code: u32,
    },
}

/// Why 8 bytes are no SDO frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadSdo {
    /// Not 8 bytes (CiA 301 SDOs always have DLC 8).
    Length(usize),
    /// A command specifier this side does not take.
    Command(u8),
}

fn multiplexer(b: &mut [u8; 8], index: u16, sub: u8) {
    b[1..3].copy_from_slice(&index.to_le_bytes());
    b[3] = sub;
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// byte 0 and data of an initiate frame: expedited (n, e, s bits) or segmented (size).
fn initiate(b: &mut [u8; 8], head: u8, expedited: Option<Bytes>, size: Option<u32>) {
    match expedited {
        Some(d) => {
            let d = &d.as_slice()[..d.as_slice().len().min(4)];
            b[0] = head | ((4 - d.len() as u8) << 2) | 0x03;
            b[4..4 + d.len()].copy_from_slice(d);
        }
        None => {
            b[0] = head | u8::from(size.is_some());
            if let Some(s) = size {
                b[4..8].copy_from_slice(&s.to_le_bytes());
            }
        }
    }
}

/// Expedited: its bytes (4 − n with the size bit, else all 4) and, with the size bit,
/// their count; segmented: the size, if indicated.
fn parse_initiate(b: &[u8]) -> (Option<Bytes>, Option<u32>) {
    let (e, s) = (b[0] & 0x02 != 0, b[0] & 0x01 != 0);
    if e {
        let len = if s { 4 - usize::from((b[0] >> 2) & 0x03) } else { 4 };
        (Some(Bytes::new(&b[4..4 + len])), s.then_some(len as u32))
    } else {
        (None, s.then(|| u32_at(b, 4)))
    }
}

fn segment(b: &mut [u8; 8], head: u8, toggle: bool, data: Bytes, last: bool) {
    let d = data.as_slice();
    let n = 7 - d.len() as u8;
    b[0] = head | (u8::from(toggle) << 4) | (n << 1) | u8::from(last);
    b[1..1 + d.len()].copy_from_slice(d);
}

fn parse_segment(b: &[u8]) -> (bool, Bytes, bool) {
    let n = usize::from((b[0] >> 1) & 0x07);
    (b[0] & 0x10 != 0, Bytes::new(&b[1..8 - n]), b[0] & 0x01 != 0)
}

fn abort_frame(index: u16, sub: u8, code: u32) -> [u8; 8] {
    let mut b = [0u8; 8];
    b[0] = 0x80;
    multiplexer(&mut b, index, sub);
    b[4..8].copy_from_slice(&code.to_le_bytes());
    b
}

fn index_sub(b: &[u8]) -> (u16, u8) {
    (u16::from_le_bytes([b[1], b[2]]), b[3])
}

impl Request {
    pub fn encode(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        match *self {
            Request::InitiateDownload {
                index,
                sub,
                expedited,
                size,
            } => {
                multiplexer(&mut b, index, sub);
                initiate(&mut b, 0x20, expedited, size);
            }
            Request::DownloadSegment { toggle, data, last } => segment(&mut b, 0x00, toggle, data, last),
            Request::InitiateUpload { index, sub } => {
                b[0] = 0x40;
                multiplexer(&mut b, index, sub);
            }
            Request::UploadSegment { toggle } => b[0] = 0x60 | (u8::from(toggle) << 4),
            Request::Abort { index, sub, code } => b = abort_frame(index, sub, code),
        }
        b
    }

    pub fn decode(b: &[u8]) -> Result<Request, BadSdo> {
        if b.len() != 8 {
            return Err(BadSdo::Length(b.len()));
        }
        let (index, sub) = index_sub(b);
        Ok(match b[0] >> 5 {
            0 => {
                let (toggle, data, last) = parse_segment(b);
                Request::DownloadSegment { toggle, data, last }
            }
            1 => {
                let (expedited, size) = parse_initiate(b);
                Request::InitiateDownload {
                    index,
                    sub,
                    expedited,
                    size,
                }
            }
            2 => Request::InitiateUpload { index, sub },
            3 => Request::UploadSegment {
                toggle: b[0] & 0x10 != 0,
            },
            4 => Request::Abort {
                index,
                sub,
                code: u32_at(b, 4),
            },
            _ => return Err(BadSdo::Command(b[0])),
        })
    }
}

impl Response {
    pub fn encode(&self) -> [u8; 8] {
        let mut b = [0u8; 8];
        match *self {
            Response::InitiateDownload { index, sub } => {
                b[0] = 0x60;
                multiplexer(&mut b, index, sub);
            }
            Response::DownloadSegment { toggle } => b[0] = 0x20 | (u8::from(toggle) << 4),
            Response::InitiateUpload {
                index,
                sub,
                expedited,
                size,
            } => {
                multiplexer(&mut b, index, sub);
                initiate(&mut b, 0x40, expedited, size);
            }
            Response::UploadSegment { toggle, data, last } => segment(&mut b, 0x00, toggle, data, last),
            Response::Abort { index, sub, code } => b = abort_frame(index, sub, code),
        }
        b
    }

    pub fn decode(b: &[u8]) -> Result<Response, BadSdo> {
        if b.len() != 8 {
            return Err(BadSdo::Length(b.len()));
        }
        let (index, sub) = index_sub(b);
        Ok(match b[0] >> 5 {
            0 => {
                let (toggle, data, last) = parse_segment(b);
                Response::UploadSegment { toggle, data, last }
            }
            1 => Response::DownloadSegment {
                toggle: b[0] & 0x10 != 0,
            },
            2 => {
                let (expedited, size) = parse_initiate(b);
                Response::InitiateUpload {
                    index,
                    sub,
                    expedited,
                    size,
                }
            }
            3 => Response::InitiateDownload { index, sub },
            4 => Response::Abort {
                index,
                sub,
                code: u32_at(b, 4),
            },
            _ => return Err(BadSdo::Command(b[0])),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expedited_frames_are_the_cia_301_bytes() {
        // Write 0x6060:0 = 8 (one byte): 0x2F = ccs 1, n = 3, e, s.
        let w = Request::InitiateDownload {
            index: 0x6060,
            sub: 0,
            expedited: Some(Bytes::new(&[8])),
            size: Some(1),
        };
        assert_eq!(w.encode(), [0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0]);
        assert_eq!(Request::decode(&w.encode()), Ok(w));
        // Four bytes: 0x23; two: 0x2B.
        let four = Request::InitiateDownload {
            index: 0x1006,
            sub: 0,
            expedited: Some(Bytes::new(&5000u32.to_le_bytes())),
            size: Some(4),
        };
        assert_eq!(four.encode(), [0x23, 0x06, 0x10, 0x00, 0x88, 0x13, 0, 0]);
        let two = Request::InitiateDownload {
            index: 0x6040,
            sub: 0,
            expedited: Some(Bytes::new(&[0x0F, 0x00])),
            size: Some(2),
        };
        assert_eq!(two.encode()[0], 0x2B);
        // Read 0x1000:0: 0x40; its answer 0x43 with 0x00020192 little-endian.
        assert_eq!(
            Request::InitiateUpload {
                index: 0x1000,
                sub: 0
            }
            .encode(),
            [0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0]
        );
        let r = Response::InitiateUpload {
            index: 0x1000,
            sub: 0,
            expedited: Some(Bytes::new(&0x0002_0192u32.to_le_bytes())),
            size: Some(4),
        };
        assert_eq!(r.encode(), [0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00]);
        assert_eq!(Response::decode(&r.encode()), Ok(r));
        assert_eq!(
            Response::InitiateDownload {
                index: 0x6060,
                sub: 0
            }
            .encode(),
            [0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0]
        );
    }

    #[test]
    fn segmented_frames_and_aborts_are_the_cia_301_bytes() {
        // Upload of 10 bytes: initiate answer 0x41 with the size, then segments.
        let r = Response::InitiateUpload {
            index: 0x1008,
            sub: 0,
            expedited: None,
            size: Some(10),
        };
        assert_eq!(r.encode(), [0x41, 0x08, 0x10, 0x00, 10, 0, 0, 0]);
        assert_eq!(Request::UploadSegment { toggle: false }.encode()[0], 0x60);
        assert_eq!(Request::UploadSegment { toggle: true }.encode()[0], 0x70);
        // 7 bytes, not last, toggle 0: 0x00; the last 3 bytes, toggle 1: 0x10 | n=4 << 1 | c.
        let s1 = Response::UploadSegment {
            toggle: false,
            data: Bytes::new(b"saac-co"),
            last: false,
        };
        assert_eq!(s1.encode(), [0x00, b's', b'a', b'a', b'c', b'-', b'c', b'o']);
        let s2 = Response::UploadSegment {
            toggle: true,
            data: Bytes::new(b"nso"),
            last: true,
        };
        assert_eq!(s2.encode(), [0x19, b'n', b's', b'o', 0, 0, 0, 0]);
        assert_eq!(Response::decode(&s2.encode()), Ok(s2));
        // Abort 0x2000:0, object does not exist.
        let a = Response::Abort {
            index: 0x2000,
            sub: 0,
            code: abort::NO_OBJECT,
        };
        assert_eq!(a.encode(), [0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06]);
        assert_eq!(Request::decode(&[0x40, 0, 0]), Err(BadSdo::Length(3)));
        assert_eq!(
            Request::decode(&[0xE0, 0, 0, 0, 0, 0, 0, 0]),
            Err(BadSdo::Command(0xE0))
        );
    }
}

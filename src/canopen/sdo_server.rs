//! A node's SDO server: one transfer at a time over its dictionary, expedited or
//! segmented, with the abort codes CiA 301 gives for a missing object, a wrong size,
//! read-only, and a toggle bit that did not alternate.

use super::od::Dictionary;
use super::sdo::{abort, BadSdo, Bytes, Request, Response};

#[derive(Debug, Clone, Default, PartialEq, Eq)]
enum Transfer {
    #[default]
    Idle,
    Upload {
        index: u16,
        sub: u8,
        data: Vec<u8>,
        sent: usize,
        toggle: bool,
    },
    Download {
        index: u16,
        sub: u8,
        size: Option<u32>,
        data: Vec<u8>,
        toggle: bool,
    },
}

#[derive(Debug, Clone, Default)]
pub struct SdoServer {
    transfer: Transfer,
}

impl SdoServer {
    /// The response to one request's 8 bytes; none to a client's abort.
    pub fn handle(&mut self, od: &mut Dictionary, frame: &[u8]) -> Option<[u8; 8]> {
        let r = match Request::decode(frame) {
            Ok(r) => r,
            Err(BadSdo::Length(_) | BadSdo::Command(_)) => return Some(self.abort(0, 0, abort::BAD_COMMAND)),
        };
        let response = match r {
            Request::InitiateUpload { index, sub } => self.upload(od, index, sub),
            Request::UploadSegment { toggle } => self.upload_segment(toggle),
            Request::InitiateDownload {
                index,
                sub,
                expedited,
                size,
            } => self.download(od, index, sub, expedited, size),
            Request::DownloadSegment { toggle, data, last } => self.download_segment(od, toggle, data, last),
            Request::Abort { .. } => {
                self.transfer = Transfer::Idle;
                return None;
            }
        };
        Some(response.encode())
    }

    fn abort(&mut self, index: u16, sub: u8, code: u32) -> [u8; 8] {
        self.transfer = Transfer::Idle;
        Response::Abort { index, sub, code }.encode()
    }

    fn aborted(&mut self, index: u16, sub: u8, code: u32) -> Response {
        self.transfer = Transfer::Idle;
        Response::Abort { index, sub, code }
    }

    fn upload(&mut self, od: &Dictionary, index: u16, sub: u8) -> Response {
        let data = match od.read(index, sub) {
            Ok(d) => d.to_vec(),
            Err(code) => return self.aborted(index, sub, code),
        };
        if data.len() <= 4 {
            self.transfer = Transfer::Idle;
            return Response::InitiateUpload {
                index,
                sub,
                expedited: Some(Bytes::new(&data)),
                size: Some(data.len() as u32),
            };
        }
        let size = data.len() as u32;
        self.transfer = Transfer::Upload {
            index,
            sub,
            data,
            sent: 0,
            toggle: false,
        };
        Response::InitiateUpload {
            index,
            sub,
            expedited: None,
            size: Some(size),
        }
    }

    fn upload_segment(&mut self, toggle: bool) -> Response {
        let Transfer::Upload {
            index,
            sub,
            data,
            sent,
            toggle: want,
        } = &mut self.transfer
        else {
            return self.aborted(0, 0, abort::BAD_COMMAND);
        };
        let (index, sub) = (*index, *sub);
        if toggle != *want {
            return self.aborted(index, sub, abort::TOGGLE);
        }
        let end = (*sent + 7).min(data.len());
        let chunk = Bytes::new(&data[*sent..end]);
        let last = end == data.len();
        *sent = end;
        *want = !*want;
        if last {
            self.transfer = Transfer::Idle;
        }
        Response::UploadSegment {
            toggle,
            data: chunk,
            last,
        }
    }

    fn download(
        &mut self,
        od: &mut Dictionary,
        index: u16,
        sub: u8,
        expedited: Option<Bytes>,
        size: Option<u32>,
    ) -> Response {
        match expedited {
            Some(d) => {
                // Without the size bit all four bytes came: take the object's own size.
                let bytes = match (size, od.get(index, sub)) {
                    (None, Some(e)) if e.value.len() <= 4 => &d.as_slice()[..e.value.len()],
                    _ => d.as_slice(),
                };
                match od.write(index, sub, bytes) {
                    Ok(()) => {
                        self.transfer = Transfer::Idle;
                        Response::InitiateDownload { index, sub }
                    }
                    Err(code) => self.aborted(index, sub, code),
                }
            }
            None => {
                // Refuse at once what the object will refuse at the end.
                let writable = match od.get(index, sub) {
                    Some(e) => e.access.writable(),
                    None => {
                        let code = od.read(index, sub).err().unwrap_or(abort::NO_OBJECT);
                        return self.aborted(index, sub, code);
                    }
                };
                if !writable {
                    return self.aborted(index, sub, abort::READ_ONLY);
                }
                self.transfer = Transfer::Download {
                    index,
                    sub,
                    size,
                    data: Vec::new(),
                    toggle: false,
                };
                Response::InitiateDownload { index, sub }
            }
        }
    }

    fn download_segment(&mut self, od: &mut Dictionary, toggle: bool, chunk: Bytes, last: bool) -> Response {
        let Transfer::Download {
            index,
            sub,
            size,
            data,
            toggle: want,
        } = &mut self.transfer
        else {
            return self.aborted(0, 0, abort::BAD_COMMAND);
        };
        let (index, sub, size) = (*index, *sub, *size);
        if toggle != *want {
            return self.aborted(index, sub, abort::TOGGLE);
        }
        data.extend_from_slice(chunk.as_slice());
        *want = !*want;
        if !last {
            return Response::DownloadSegment { toggle };
        }
        let data = std::mem::take(data);
        if size.is_some_and(|s| s as usize != data.len()) {
            return self.aborted(index, sub, abort::LENGTH);
        }
        self.transfer = Transfer::Idle;
        match od.write(index, sub, &data) {
            Ok(()) => Response::DownloadSegment { toggle },
            Err(code) => self.aborted(index, sub, code),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canopen::od::Access;

    fn od() -> Dictionary {
        let mut d = Dictionary::default();
        d.insert(0x1000, 0, Access::Const, &0x0002_0192u32.to_le_bytes());
        d.insert(0x1008, 0, Access::Const, b"saac-cia402");
        d.insert(0x6060, 0, Access::ReadWrite, &[0]);
        d.insert(0x2001, 0, Access::ReadWrite, &[0; 10]);
        d
    }

    #[test]
    fn an_expedited_read_and_write_answer_as_cia_301_says() {
        let (mut s, mut d) = (SdoServer::default(), od());
        assert_eq!(
            s.handle(&mut d, &[0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0]),
            Some([0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00])
        );
        assert_eq!(
            s.handle(&mut d, &[0x2F, 0x60, 0x60, 0x00, 8, 0, 0, 0]),
            Some([0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0])
        );
        assert_eq!(d.read(0x6060, 0), Ok(&[8][..]));
        // Without the size bit (0x22): the object's one byte is taken.
        assert!(s.handle(&mut d, &[0x22, 0x60, 0x60, 0x00, 1, 0, 0, 0]).is_some());
        assert_eq!(d.read(0x6060, 0), Ok(&[1][..]));
    }

    #[test]
    fn a_segmented_read_gives_seven_bytes_a_segment_with_the_toggle() {
        let (mut s, mut d) = (SdoServer::default(), od());
        // 11 bytes: the size, then 7 and 4.
        assert_eq!(
            s.handle(&mut d, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]),
            Some([0x41, 0x08, 0x10, 0x00, 11, 0, 0, 0])
        );
        assert_eq!(
            s.handle(&mut d, &[0x60, 0, 0, 0, 0, 0, 0, 0]),
            Some([0x00, b's', b'a', b'a', b'c', b'-', b'c', b'i'])
        );
        // n = 3 unused, last: 0x10 | 3 << 1 | 1 = 0x17.
        assert_eq!(
            s.handle(&mut d, &[0x70, 0, 0, 0, 0, 0, 0, 0]),
            Some([0x17, b'a', b'4', b'0', b'2', 0, 0, 0])
        );
    }

    #[test]
    fn a_segmented_write_collects_its_segments_and_checks_the_size() {
        let (mut s, mut d) = (SdoServer::default(), od());
        assert_eq!(
            s.handle(&mut d, &[0x21, 0x01, 0x20, 0x00, 10, 0, 0, 0]),
            Some([0x60, 0x01, 0x20, 0x00, 0, 0, 0, 0])
        );
        assert_eq!(
            s.handle(&mut d, &[0x00, 1, 2, 3, 4, 5, 6, 7]),
            Some([0x20, 0, 0, 0, 0, 0, 0, 0])
        );
        // 3 bytes, n = 4, last, toggle 1: 0x19; answered 0x30.
        assert_eq!(
            s.handle(&mut d, &[0x19, 8, 9, 10, 0, 0, 0, 0]),
            Some([0x30, 0, 0, 0, 0, 0, 0, 0])
        );
        assert_eq!(d.read(0x2001, 0), Ok(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10][..]));
        // A size that the segments do not make: 0x06070010.
        s.handle(&mut d, &[0x21, 0x01, 0x20, 0x00, 10, 0, 0, 0]);
        assert_eq!(
            s.handle(&mut d, &[0x0B, 1, 2, 0, 0, 0, 0, 0]),
            Some([0x80, 0x01, 0x20, 0x00, 0x10, 0x00, 0x07, 0x06])
        );
    }

    #[test]
    fn refusals_carry_their_abort_codes() {
        let (mut s, mut d) = (SdoServer::default(), od());
        let code = |f: Option<[u8; 8]>| f.map(|b| u32::from_le_bytes([b[4], b[5], b[6], b[7]]));
        // Missing object, missing subindex, read-only, wrong size.
        assert_eq!(
            code(s.handle(&mut d, &[0x40, 0x00, 0x30, 0, 0, 0, 0, 0])),
            Some(0x0602_0000)
        );
        assert_eq!(
            code(s.handle(&mut d, &[0x40, 0x00, 0x10, 1, 0, 0, 0, 0])),
            Some(0x0609_0011)
        );
        assert_eq!(
            code(s.handle(&mut d, &[0x23, 0x00, 0x10, 0, 1, 2, 3, 4])),
            Some(0x0601_0002)
        );
        assert_eq!(
            code(s.handle(&mut d, &[0x2B, 0x60, 0x60, 0, 8, 0, 0, 0])),
            Some(0x0607_0012)
        );
        // A toggle that does not alternate.
        s.handle(&mut d, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]);
        assert_eq!(
            code(s.handle(&mut d, &[0x70, 0, 0, 0, 0, 0, 0, 0])),
            Some(0x0503_0000)
        );
        // A segment with no transfer, an unknown command, a short frame.
        assert_eq!(
            code(s.handle(&mut d, &[0x60, 0, 0, 0, 0, 0, 0, 0])),
            Some(0x0504_0001)
        );
        assert_eq!(
            code(s.handle(&mut d, &[0xE0, 0, 0, 0, 0, 0, 0, 0])),
            Some(0x0504_0001)
        );
        assert_eq!(code(s.handle(&mut d, &[0x40, 0, 0x10])), Some(0x0504_0001));
        // The client's abort is not answered.
        assert_eq!(s.handle(&mut d, &[0x80, 0, 0x10, 0, 0, 0, 0, 0]), None);
    }
}

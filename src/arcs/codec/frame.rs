//! The framing of every ARCS message, both ways: `S` `O` `F` 0x01, the body's length as a
//! u32 big-endian, the body. The decoder takes bytes as they arrive and yields whole
//! bodies; it refuses a wrong magic at its first wrong byte and a declared length above
//! its bound as soon as the header is in, so an oversized body is never buffered.

/// The four bytes that open every frame.
pub const MAGIC: [u8; 4] = *b"SOF\x01";
/// Magic plus the length.
pub const HEADER_LEN: usize = 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// Not the ARCS framing (garbage, or another protocol such as HTTP).
    #[error("wrong framing: byte {at} is 0x{got:02x}, not the frame magic \"SOF\\x01\"")]
    BadMagic { at: usize, got: u8 },
    #[error("message too large: {declared_bytes} bytes declared, at most {max_bytes} accepted")]
    TooLarge { declared_bytes: u32, max_bytes: u32 },
}

/// Append the frame of `body` to `out`.
pub fn encode_frame(body: &[u8], out: &mut Vec<u8>) {
    out.reserve(HEADER_LEN + body.len());
    out.extend_from_slice(&MAGIC);
    // A body above 4 GiB cannot be framed; no caller comes near (bodies are bounded).
    out.extend_from_slice(&(body.len().min(u32::MAX as usize) as u32).to_be_bytes());
    out.extend_from_slice(body);
}

/// The frame of `body`.
pub fn frame(body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + body.len());
    encode_frame(body, &mut out);
    out
}

/// Incremental decoder of a byte stream into bodies.
#[derive(Debug)]
pub struct Decoder {
    buf: Vec<u8>,
    /// Where the next frame starts in `buf` (consumed bytes are dropped lazily).
    start: usize,
    max_body_bytes: u32,
    /// A decoder that failed stays failed: the stream has lost its framing.
    failed: Option<FrameError>,
}

impl Decoder {
    /// Bodies up to `max_body_bytes`.
    pub fn new(max_body_bytes: u32) -> Decoder {
        Decoder {
            buf: Vec::new(),
            start: 0,
            max_body_bytes,
            failed: None,
        }
    }

    /// Bytes as they came off the socket.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.failed.is_some() {
            return;
        }
        if self.start > 0 && self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        } else if self.start > 4096 && self.start * 2 > self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes pushed and not yet returned as a body.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }

    /// The next whole body, `None` if more bytes are needed, or the framing error (then
    /// and for good).
    pub fn next_body(&mut self) -> Result<Option<Vec<u8>>, FrameError> {
        if let Some(e) = self.failed {
            return Err(e);
        }
        let avail = &self.buf[self.start..];
        // Check the magic byte by byte: garbage fails at once, not after 8 bytes.
        for (i, (&got, &want)) in avail.iter().zip(MAGIC.iter()).enumerate() {
            if got != want {
                return Err(self.fail(FrameError::BadMagic { at: i, got }));
            }
        }
        if avail.len() < HEADER_LEN {
            return Ok(None);
        }
        let declared = u32::from_be_bytes([avail[4], avail[5], avail[6], avail[7]]);
        if declared > self.max_body_bytes {
            return Err(self.fail(FrameError::TooLarge {
                declared_bytes: declared,
                max_bytes: self.max_body_bytes,
            }));
        }
        let end = HEADER_LEN + declared as usize;
        if avail.len() < end {
            return Ok(None);
        }
        let body = avail[HEADER_LEN..end].to_vec();
        self.start += end;
        Ok(Some(body))
    }

    fn fail(&mut self, e: FrameError) -> FrameError {
        self.failed = Some(e);
        self.buf = Vec::new();
        self.start = 0;
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `{"id":"1","jsonrpc":"2.0","result":24}` framed, written out by hand: 38 bytes of
    /// body, so the length is 00 00 00 26.
    const REPLY_24: &[u8] = b"SOF\x01\x00\x00\x00\x26{\"id\":\"1\",\"jsonrpc\":\"2.0\",\"result\":24}";

    #[test]
    fn a_body_is_framed_with_the_magic_and_a_big_endian_length() {
        let body = br#"{"id":"1","jsonrpc":"2.0","result":24}"#;
        assert_eq!(body.len(), 38);
        assert_eq!(frame(body), REPLY_24);
        assert_eq!(frame(b""), b"SOF\x01\x00\x00\x00\x00");
        let long = vec![b'x'; 0x0001_0203];
        assert_eq!(&frame(&long)[..8], b"SOF\x01\x00\x01\x02\x03");
    }

    #[test]
    fn bytes_arriving_one_at_a_time_give_the_body_once_it_is_whole() {
        let mut d = Decoder::new(1024);
        for (i, b) in REPLY_24.iter().enumerate() {
            assert_eq!(d.next_body(), Ok(None), "byte {i}");
            d.push(&[*b]);
        }
        assert_eq!(d.next_body().unwrap().unwrap(), &REPLY_24[8..]);
        assert_eq!(d.next_body(), Ok(None));
        assert_eq!(d.buffered(), 0);
    }

    #[test]
    fn two_frames_in_one_read_and_a_split_third_give_three_bodies_in_order() {
        let mut bytes = Vec::new();
        bytes.extend_from_slice(b"SOF\x01\x00\x00\x00\x01a");
        bytes.extend_from_slice(b"SOF\x01\x00\x00\x00\x02bc");
        bytes.extend_from_slice(b"SOF\x01\x00\x00\x00\x00");
        bytes.extend_from_slice(b"SOF\x01\x00\x00");
        let mut d = Decoder::new(16);
        d.push(&bytes);
        assert_eq!(d.next_body().unwrap().unwrap(), b"a");
        assert_eq!(d.next_body().unwrap().unwrap(), b"bc");
        assert_eq!(d.next_body().unwrap().unwrap(), b"");
        assert_eq!(d.next_body(), Ok(None));
        d.push(b"\x00\x03xyz");
        assert_eq!(d.next_body().unwrap().unwrap(), b"xyz");
    }

    #[test]
    fn a_wrong_magic_fails_at_its_first_wrong_byte_and_for_good() {
        let mut d = Decoder::new(1024);
        d.push(b"GE");
        assert_eq!(d.next_body(), Err(FrameError::BadMagic { at: 0, got: b'G' }));
        d.push(REPLY_24);
        assert_eq!(d.next_body(), Err(FrameError::BadMagic { at: 0, got: b'G' }));

        let mut d = Decoder::new(1024);
        d.push(b"SOF\x02");
        assert_eq!(d.next_body(), Err(FrameError::BadMagic { at: 3, got: 2 }));
    }

    #[test]
    fn a_declared_length_above_the_bound_fails_with_only_the_header_in() {
        let mut d = Decoder::new(1 << 20);
        // 10 MB = 0x0098_9680.
        d.push(b"SOF\x01\x00\x98\x96\x80");
        assert_eq!(
            d.next_body(),
            Err(FrameError::TooLarge {
                declared_bytes: 10_000_000,
                max_bytes: 1 << 20
            })
        );
        d.push(&[0u8; 4096]);
        assert_eq!(d.buffered(), 0, "nothing more is kept after the error");
        // The bound itself is allowed.
        let mut d = Decoder::new(3);
        d.push(b"SOF\x01\x00\x00\x00\x03abc");
        assert_eq!(d.next_body().unwrap().unwrap(), b"abc");
    }

    #[test]
    fn the_buffer_is_compacted_over_a_long_stream() {
        let mut d = Decoder::new(64);
        let f = frame(&[7u8; 50]);
        for _ in 0..10_000 {
            d.push(&f[..30]);
            d.push(&f[30..]);
            assert_eq!(d.next_body().unwrap().unwrap().len(), 50);
        }
        assert!(d.buf.capacity() < 16 * 1024, "capacity {}", d.buf.capacity());
    }
}

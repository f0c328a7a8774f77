//! One TCP connection to the cabinet with its frame decoder: send whole frames, receive
//! whole bodies. `fill` is cancel-safe (one `read`), so the loop can select on it.

use std::io;
use std::os::fd::AsRawFd;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use crate::arcs::codec::{Decoder, FrameError};

const READ_CHUNK_BYTES: usize = 16 * 1024;

#[derive(Debug)]
pub(crate) enum WireError {
    Closed,
    Io(io::Error),
    Frame(FrameError),
}

pub(crate) struct Wire {
    stream: TcpStream,
    decoder: Decoder,
    chunk: Vec<u8>,
}

impl Wire {
    pub fn new(stream: TcpStream, max_message_bytes: u32) -> Wire {
        Wire {
            stream,
            decoder: Decoder::new(max_message_bytes),
            chunk: vec![0; READ_CHUNK_BYTES],
        }
    }

    /// Read what has arrived (at least one byte) into the decoder.
    pub async fn fill(&mut self) -> Result<(), WireError> {
        match self.stream.read(&mut self.chunk).await {
            Ok(0) => Err(WireError::Closed),
            Ok(n) => {
                self.quick_ack();
                self.decoder.push(&self.chunk[..n]);
                Ok(())
            }
            Err(e) => Err(WireError::Io(e)),
        }
    }

    /// Acknowledge at once rather than after Linux's delayed-ACK timer (~40 ms): a
    /// cabinet that writes a period's replies one by one with Nagle on would otherwise
    /// hold the second one back until our ACK, every period. The kernel leaves quick-ACK
    /// mode by itself, so it is asked again after each read.
    fn quick_ack(&self) {
        let one: libc::c_int = 1;
        // SAFETY: setsockopt reads one c_int from a live local for the descriptor the
        // stream owns; a failure only leaves delayed ACKs on.
        let _ = unsafe {
            libc::setsockopt(
                self.stream.as_raw_fd(),
                libc::IPPROTO_TCP,
                libc::TCP_QUICKACK,
                (&one as *const libc::c_int).cast(),
                std::mem::size_of::<libc::c_int>() as libc::socklen_t,
            )
        };
    }

    /// A whole body already received, if any.
    pub fn next_body(&mut self) -> Result<Option<Vec<u8>>, WireError> {
        self.decoder.next_body().map_err(WireError::Frame)
    }

    /// The next body, reading as needed.
    pub async fn recv(&mut self) -> Result<Vec<u8>, WireError> {
        loop {
            if let Some(b) = self.next_body()? {
                return Ok(b);
            }
            self.fill().await?;
        }
    }

    /// Frames already encoded.
    pub async fn write_all(&mut self, bytes: &[u8]) -> Result<(), WireError> {
        self.stream.write_all(bytes).await.map_err(WireError::Io)
    }

    /// Close our side (the cabinet sees the end of the stream).
    pub async fn close(&mut self) {
        let _ = self.stream.shutdown().await;
    }
}
